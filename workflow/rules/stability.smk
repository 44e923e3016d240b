rule stability_scan:
    """One viscosity time integration over the periodic Courant / diffusion-number /
    viscosity-ratio maps."""
    input:
        cache="results/.numba_cache_ready",
        code=code_of("stability_scan"),
    output:
        "results/stability/{viscosity}.nc",
    log:
        "logs/stability/{viscosity}.log",
    benchmark:
        "benchmarks/stability/{viscosity}.tsv"
    params:
        spec=lambda wc: config["stability"],
    wildcard_constraints:
        viscosity="implicit|explicit",
    priority: lambda wc: cost_priority(stability_particle_steps(config["stability"]))
    threads: 1
    script:
        "../scripts/stability_scan.py"


rule stability_channel:
    """The developing channel over inlet velocity and Courant number (default scheme)."""
    input:
        cache="results/.numba_cache_ready",
        code=code_of("stability_channel"),
    output:
        "results/stability/channel.nc",
    log:
        "logs/stability/channel.log",
    benchmark:
        "benchmarks/stability/channel.tsv"
    params:
        spec=lambda wc: config["stability"]["channel"],
    priority: lambda wc: cost_priority(channel_stability_particle_steps(config["stability"]["channel"]))
    threads: 1
    script:
        "../scripts/stability_channel.py"


rule gather_stability:
    input:
        periodic=expand("results/stability/{viscosity}.nc",
                        viscosity=config.get("stability", {}).get("viscosities", [])),
        channel=("results/stability/channel.nc"
                 if config.get("stability", {}).get("channel") else []),
        code=code_of("gather_stability"),
    output:
        "results/stability.nc",
    log:
        "logs/gather/stability.log",
    script:
        "../scripts/gather_stability.py"
