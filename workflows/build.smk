# The engine, the machine it runs on, and the cell geometry of the paper's Fig. 2.


rule build_engine:
    """Build engine/bin/hdmd (or take the configured binary) and pin a copy for this run,
    so a rebuild in the source tree during a long run cannot mix two engines.  With a
    `tradeoff` section: all three precisions from one build (make all-precisions; a
    configured binary B brings B-float and B-longdouble beside it)."""
    input:
        engine_sources(),
    output:
        engine=ENGINE,
        others=ENGINES[1:],  # float and long double: with a tradeoff section
    log:
        "results/logs/build_engine.log",
    conda:
        CONDA_ENV
    threads: 2
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        binary=repo_path(config["engine"]["binary"]) if config["engine"]["binary"] else "",
        make_args=config["engine"]["make_args"] + (" all-precisions" if TO else ""),
        suffixes="-float -longdouble" if TO else "",
        engine_dir=lambda w: os.path.join(REPO, "engine"),
    shell:
        """
        if [ -n "{params.binary}" ]; then src="{params.binary}"; else
            make -C {params.engine_dir} -j{threads} {params.make_args} >{log} 2>&1 \
                || {{ echo "engine build failed, see {log}:" >&2; tail -n 30 {log} >&2; exit 1; }}
            src={params.engine_dir}/bin/hdmd
        fi
        for suffix in "" {params.suffixes}; do
            [ -x "$src$suffix" ] || {{ echo "build_engine: no engine $src$suffix" >&2; exit 1; }}
            cp "$src$suffix" {output.engine}$suffix.tmp && chmod +x {output.engine}$suffix.tmp \
                && mv {output.engine}$suffix.tmp {output.engine}$suffix
        done
        {output.engine} version >>{log} 2>&1 || true
        """


rule machine_info:
    """CPU model, cores, memory, OS, compiler, Python packages, repository revision."""
    input:
        engine=ENGINE,
    output:
        "results/machine.json",
    log:
        "results/logs/machine_info.log",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        py=PY,
        scripts=SCRIPTS,
        repo=lambda w: REPO,
    shell:
        "{params.py} {params.scripts}/machine_info.py --engine {input.engine} --repo {params.repo} "
        "--out {output} 2> {log}"


rule geometry:
    """The engine's own offset lists for the Fig. 2 disk (`hdmd geometry`), for one
    host rule: symmetric (the engine's default) or sparse (the paper's), dense."""
    input:
        engine=ENGINE,
    output:
        "results/geometry/d{diameter}-{hosts}.json",
    log:
        "results/logs/geometry_d{diameter}-{hosts}.log",
    wildcard_constraints:
        hosts="symmetric|dense|sparse",
    conda:
        CONDA_ENV
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    params:
        r0=config["figures"]["fig2_r0"],
    shell:
        "{input.engine} geometry --diameter {wildcards.diameter} --r0 {params.r0} "
        "--hosts {wildcards.hosts} --out {output} > {log} 2>&1"
