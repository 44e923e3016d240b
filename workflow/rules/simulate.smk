rule warm_cache:
    """Compile the numba kernels once, before any simulation job starts."""
    input:
        code=code_of("warm_cache"),
    output:
        touch("results/.numba_cache_ready"),
    log:
        "logs/warm_cache.log",
    threads: 1
    script:
        "../scripts/warm_cache.py"


rule simulate:
    input:
        base=lambda wc: CASES[(wc.study, wc.case)].base,
        cache="results/.numba_cache_ready",
        code=code_of("simulate"),
    output:
        "results/runs/{study}/{case}.nc",
    log:
        "logs/simulate/{study}/{case}.log",
    benchmark:
        "benchmarks/simulate/{study}/{case}.tsv"
    params:
        case=lambda wc: CASES[(wc.study, wc.case)],
    priority: lambda wc: cost_priority(expected_particle_steps(CONFIGS[(wc.study, wc.case)]))
    threads: config.get("threads", 2)
    resources:
        runtime=lambda wc: job_runtime(expected_particle_steps(CONFIGS[(wc.study, wc.case)])),
        mem_mb=lambda wc: job_memory(CONFIGS[(wc.study, wc.case)]),
    script:
        "../scripts/simulate.py"
