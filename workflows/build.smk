# The engine, the machine it runs on, and the cell geometry of the paper's Fig. 2.

import glob


def engine_sources():
    """Everything the engine build reads; a change rebuilds it and reruns what depends on it."""
    if config["engine"]["binary"]:
        return [repo_path(config["engine"]["binary"])]
    out = []
    for pat in ("**/*.c", "**/*.h", "**/Makefile", "**/*.mk"):
        out += glob.glob(os.path.join(REPO, "engine", pat), recursive=True)
    return sorted(p for p in out if "/bin/" not in p and "/build/" not in p)


rule build_engine:
    """Build engine/bin/hdmd (or take the configured binary) and pin a copy for this run,
    so a rebuild in the source tree during a long run cannot mix two engines."""
    input:
        engine_sources(),
    output:
        ENGINE,
    params:
        binary=repo_path(config["engine"]["binary"]) if config["engine"]["binary"] else "",
        make_args=config["engine"]["make_args"],
        engine_dir=os.path.join(REPO, "engine"),
    log:
        "results/logs/build_engine.log",
    threads: 2
    resources:
        mem_mb=2000,
        runtime=20,
    shell:
        """
        if [ -n "{params.binary}" ]; then src="{params.binary}"; else
          make -C {params.engine_dir} -j{threads} {params.make_args} > {log} 2>&1 \
            || {{ echo "engine build failed, see {log}:" >&2; tail -n 30 {log} >&2; exit 1; }}
          src={params.engine_dir}/bin/hdmd
        fi
        cp "$src" {output}.tmp && chmod +x {output}.tmp && mv {output}.tmp {output}
        {output} version >> {log} 2>&1 || true
        """


rule machine_info:
    """CPU model, cores, memory, OS, compiler, Python packages, repository revision."""
    input:
        engine=ENGINE,
    output:
        "results/machine.json",
    params:
        repo=REPO,
    log:
        "results/logs/machine_info.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "{PY} {SCRIPTS}/machine_info.py --engine {input.engine} --repo {params.repo} "
        "--out {output} 2> {log}"


rule geometry:
    """The engine's own offset lists for the Fig. 2 disk (`hdmd geometry`), for one
    host rule: symmetric (the engine's default) or sparse (the paper's), dense."""
    input:
        engine=ENGINE,
    output:
        "results/geometry/d{diameter}-{hosts}.json",
    wildcard_constraints:
        hosts="symmetric|dense|sparse",
    params:
        r0=config["figures"]["fig2_r0"],
    log:
        "results/logs/geometry_d{diameter}-{hosts}.log",
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "{input.engine} geometry --diameter {wildcards.diameter} --r0 {params.r0} "
        "--hosts {wildcards.hosts} --out {output} > {log} 2>&1"
