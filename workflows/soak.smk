# The soak (docs/SOAK.md): one long checkpointed run per Table 1 row, the physics
# checks (independent overlap grid, energy drift) at every checkpoint.  A target of
# its own, not part of `all`:
#
#   .venv/bin/snakemake soak --cores 2 --configfile configs/soak.yaml


rule soak_run:
    input:
        engine=ENGINE,
        state="results/states/{soakpop}/seed{seed}.xyz",
    output:
        "results/soak/{soakpop}/seed{seed}.json",
    log:
        "results/logs/soak/{soakpop}/seed{seed}.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=1000,
        # ~1 M collisions per second and core, the dense row slower: generous
        runtime=lambda w: 30 + int(soak_collisions(w) / 2e5 / 60),
    params:
        py=PY,
        scripts=SCRIPTS,
        collisions=soak_collisions,
        every=lambda w: SK["checkpoint_every"],
        method=lambda w: SK["method"],
        scale=lambda w: SK["scale"],
        max_overlap=lambda w: SK["max_overlap"],
        max_drift=lambda w: SK["max_drift"],
        # not an output: it survives a killed job, whose rerun goes on from it
        checkpoint="results/checkpoints/soak/{soakpop}/seed{seed}.ckpt",
    shell:
        "{params.py} {params.scripts}/soak.py --engine {input.engine} --state {input.state} "
        "--method {params.method} --scale {params.scale} --collisions {params.collisions} "
        "--checkpoint-every {params.every} --checkpoint {params.checkpoint} "
        "--max-overlap {params.max_overlap} --max-drift {params.max_drift} "
        "--population {wildcards.soakpop} --out {output} --log {log}"


rule soak_table:
    input:
        lambda w: [f"results/soak/{p}/seed{SK['seed']}.json" for p in SK["populations"]],
    output:
        "results/soak.csv",
    log:
        "results/logs/soak/table.log",
    localrule: True
    conda:
        CONDA_ENV
    params:
        py=PY,
        scripts=SCRIPTS,
    shell:
        "{params.py} {params.scripts}/soak.py --table {input} {output} 2> {log}"


rule soak:
    input:
        soak_targets(),
