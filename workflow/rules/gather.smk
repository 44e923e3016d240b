rule gather:
    input:
        runs=study_runs,
        benchmarks=lambda wc: [p.replace("results/runs", "benchmarks/simulate").replace(".nc", ".tsv")
                               for p in study_runs(wc)],
        references=study_references,
    output:
        "results/{study}.nc",
    wildcard_constraints:
        study="|".join(config["studies"]),
    conda:
        "../envs/mpsflow.yaml"
    log:
        "logs/gather/{study}.log",
    params:
        parameter=lambda wc: config["studies"][wc.study]["parameter"],
        values=lambda wc: config["studies"][wc.study]["values"],
    script:
        "../scripts/gather.py"
