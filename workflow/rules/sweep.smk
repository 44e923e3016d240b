# The case-space sweep (config/config.yaml `sweep`): `snakemake -c2 sweep` runs every
# drawn case through `mpsflow run` and tables the outcomes into results/sweep.csv and
# results/sweep.md.  Not part of the main job.
SWEEP = config.get("sweep") or {}
SWEEP_CASES = (draw_cases(SWEEP["cases"], SWEEP["seed"], SWEEP["steps"]) if SWEEP else [])


rule sweep_case:
    """One drawn case, run as a user runs it; its outcome as one JSON row."""
    input:
        cache="results/.numba_cache_ready",
        # the case runs through the command line: all of its code, not only the script's
        code=import_closure(BASEDIR, ["mpsflow/cli.py", "mpsflow/studies/sweep.py"]),
    output:
        row="results/sweep/{index}.json",
        case="results/sweep/{index}.yaml",
    log:
        "logs/sweep/{index}.log",
    benchmark:
        "benchmarks/sweep/{index}.tsv"
    params:
        case=lambda wc: SWEEP_CASES[int(wc.index)],
        timeout=SWEEP.get("timeout_s", 1800),
    wildcard_constraints:
        index="[0-9]+",
    # the case's own thread count (Snakemake gives a job no more than the cores)
    threads: lambda wc: SWEEP_CASES[int(wc.index)]["threads"]
    script:
        "../scripts/sweep_case.py"


rule gather_sweep:
    input:
        rows=expand("results/sweep/{index}.json", index=range(len(SWEEP_CASES))),
        code=code_of("gather_sweep"),
    output:
        table="results/sweep.csv",
        summary="results/sweep.md",
    log:
        "logs/gather/sweep.log",
    params:
        seed=SWEEP.get("seed"),
    script:
        "../scripts/gather_sweep.py"


rule sweep:
    localrule: True
    input:
        "results/sweep.csv",
        "results/sweep.md",
