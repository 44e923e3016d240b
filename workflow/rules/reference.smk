rule grid_reference:
    """Steady grid Navier-Stokes solution of a channel case on successive grids."""
    input:
        base=lambda wc: REFERENCE_CASES[(wc.study, wc.case)].base,
        code=code_of("grid_reference"),
    output:
        "results/reference/{study}/{case}.nc",
    log:
        "logs/reference/{study}/{case}.log",
    benchmark:
        "benchmarks/reference/{study}/{case}.tsv"
    params:
        case=lambda wc: REFERENCE_CASES[(wc.study, wc.case)],
        rows=config.get("reference_rows", {}),
    threads: 1
    script:
        "../scripts/grid_reference.py"
