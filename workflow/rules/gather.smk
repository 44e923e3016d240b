rule gather:
    input:
        runs=study_runs,
        benchmarks=lambda wc: [benchmark_of(p) for p in study_runs(wc)],
        references=study_references,
        code=code_of("gather"),
    output:
        "results/{study}.nc",
    wildcard_constraints:
        study="|".join(STUDIES),
    log:
        "logs/gather/{study}.log",
    params:
        parameter=lambda wc: STUDIES[wc.study]["parameter"],
        values=lambda wc: STUDIES[wc.study]["values"],
    script:
        "../scripts/gather.py"


rule gather_speed_accuracy:
    input:
        runs=[c.path for c in SPEED_ACCURACY_CASES],
        benchmarks=[benchmark_of(c.path) for c in SPEED_ACCURACY_CASES],
        references=[f"results/reference/{SPEED_ACCURACY}/{c.name}.nc"
                    for c in speed_accuracy_reference_cases(config, root=BASEDIR)],
        code=code_of("gather_speed_accuracy"),
    output:
        f"results/{SPEED_ACCURACY}.nc",
    log:
        f"logs/gather/{SPEED_ACCURACY}.log",
    params:
        cases=SPEED_ACCURACY_CASES,
        reference_values=[c.value for c in speed_accuracy_reference_cases(config, root=BASEDIR)],
        default_method=config.get(SPEED_ACCURACY, {}).get("default_method", ""),
    script:
        "../scripts/gather_speed_accuracy.py"


rule summary:
    """The validation table of every case against its targets (mpsflow/targets.py)."""
    input:
        studies=expand("results/{study}.nc", study=list(config["studies"])),
        stability="results/stability.nc" if config.get("stability") else [],
        speed_accuracy=f"results/{SPEED_ACCURACY}.nc" if config.get(SPEED_ACCURACY) else [],
        code=code_of("summary"),
    output:
        md="results/summary.md",
        json="results/summary.json",
        html=report("results/summary.html", caption="../report/summary.rst",
                    category="Validation"),
    log:
        "logs/summary.log",
    params:
        parameters={study: spec["parameter"] for study, spec in config["studies"].items()},
        title="Validation summary",
    script:
        "../scripts/summary.py"


# The extra targets (config/config.yaml says what each runs): `snakemake -c2 <group>`
# makes results/<group>.md from its studies.
for _group in STUDY_GROUPS[1:]:
    if config.get(_group):

        rule:
            name:
                _group
            localrule: True
            input:
                f"results/{_group}.md",

        rule:
            name:
                f"{_group}_summary"
            input:
                studies=expand("results/{study}.nc", study=list(config[_group])),
                code=code_of("summary"),
            output:
                md=f"results/{_group}.md",
                json=f"results/{_group}.json",
            log:
                f"logs/{_group}.log",
            params:
                parameters={study: spec["parameter"] for study, spec in config[_group].items()},
                title=f"{_group.capitalize()} summary",
            script:
                "../scripts/summary.py"
