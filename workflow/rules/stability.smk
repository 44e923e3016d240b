rule stability_scan:
    """One viscosity scheme over the Courant / diffusion-number / viscosity-ratio maps."""
    input:
        cache="results/.numba_cache_ready",
    output:
        "results/stability/{scheme}.nc",
    conda:
        "../envs/mpsflow.yaml"
    log:
        "logs/stability/{scheme}.log",
    benchmark:
        "benchmarks/stability/{scheme}.tsv"
    params:
        spec=lambda wc: config["stability"],
    wildcard_constraints:
        scheme="implicit|explicit",
    priority: lambda wc: cost_priority(stability_particle_steps(config["stability"]))
    threads: 1
    script:
        "../scripts/stability_scan.py"


rule gather_stability:
    input:
        expand("results/stability/{scheme}.nc",
               scheme=config.get("stability", {}).get("schemes", [])),
    output:
        "results/stability.nc",
    conda:
        "../envs/mpsflow.yaml"
    log:
        "logs/gather/stability.log",
    script:
        "../scripts/gather_stability.py"
