# Repeats at the optimum (Table 1: five seeds, i.e. five independent initial states)
# and the N-scaling runs (fixed scale / cell factor, several seeds per N).


rule repeat_run:
    input:
        engine=ENGINE,
        state="results/states/{t1pop}/seed{seed}.xyz",
        optimum="results/optimum/{t1pop}/{variant}.json",
    output:
        "results/repeats/{t1pop}/{variant}/seed{seed}.json",
    log:
        "results/logs/repeats/{t1pop}/{variant}/seed{seed}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=lambda w: 30 + int(T1["repeats"]["target_seconds"] * 5 // 60),
        timing=1,
    params:
        py=PY,
        scripts=SCRIPTS,
        warmup_factor=config["warmup_factor"],
        max_wall=lambda w: T1["repeats"]["max_wall_seconds"],
        progress=config["progress_seconds"],
    shell:
        "{params.py} {params.scripts}/run_engine.py --engine {input.engine} --state {input.state} "
        "--variant {wildcards.variant} --optimum {input.optimum} "
        "--warmup-factor {params.warmup_factor} "
        "--max-wall {params.max_wall} --progress {params.progress} "
        "--phase repeat --population {wildcards.t1pop} --rep {wildcards.seed} "
        "--summary {output} --log {log}"


rule scaling_run:
    input:
        engine=ENGINE,
        state="results/states/{scpop}/seed{seed}.xyz",
    output:
        "results/scaling/{scpop}/{variant}/seed{seed}.json",
    log:
        "results/logs/scaling/{scpop}/{variant}/seed{seed}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=scaling_mem_mb,
        runtime=lambda w: 30 + int(SC["max_wall_seconds"] // 60),
        timing=1,
    params:
        py=PY,
        scripts=SCRIPTS,
        value=scaling_value,
        collisions=lambda w: scaling_collisions(w.scpop),
        warmup_factor=config["warmup_factor"],
        max_wall=lambda w: SC["max_wall_seconds"],
        progress=config["progress_seconds"],
        # not an output: it must survive a failed (killed) job, so that the rerun
        # resumes from it; the engine removes it when the run completes
        checkpoint="results/checkpoints/scaling/{scpop}/{variant}/seed{seed}.ckpt",
        checkpoint_every=lambda w: SC["checkpoint_every"],
    shell:
        "{params.py} {params.scripts}/run_engine.py --engine {input.engine} --state {input.state} "
        "--variant {wildcards.variant} --value {params.value} "
        "--collisions {params.collisions} --warmup-factor {params.warmup_factor} "
        "--max-wall {params.max_wall} --progress {params.progress} "
        "--phase scaling --population {wildcards.scpop} --rep {wildcards.seed} "
        "--checkpoint {params.checkpoint} --checkpoint-every {params.checkpoint_every} "
        "--summary {output} --log {log} --state-bytes"
