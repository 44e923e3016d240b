# mpsflow: the paper's Section 4 studies, from config/config.yaml to results/.
from snakemake.utils import min_version, validate

min_version("9.0")


configfile: "config/config.yaml"


validate(config, "workflow/schemas/config.schema.yaml")


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/gather.smk"
include: "workflow/rules/figures.smk"


rule all:
    input:
        expand("results/{study}.nc", study=list(config["studies"])),
        figure_targets(),
    default_target: True
