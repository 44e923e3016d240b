# mpsflow: the paper's Section 4 studies, from config/config.yaml to results/.
import sys
from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")
sys.path.insert(0, str(Path(workflow.basedir)))  # mpsflow from this checkout
from mpsflow.config import ConfigError  # noqa: E402
from mpsflow.studies.cases import check_workflow_config  # noqa: E402


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


# A bad value stops the workflow before any job: one line naming the key, exit code 2.
# CHECKED: every case with its validated configuration (workflow/rules/common.smk).
try:
    CHECKED = check_workflow_config(config, Path(workflow.basedir))
except ConfigError as err:
    print(f"mpsflow workflow: error: {err}", file=sys.stderr)
    sys.exit(2)


include: "workflow/rules/common.smk"


# light jobs run where Snakemake runs, on a cluster too
localrules: all, gather, gather_stability, gather_speed_accuracy, summary, gather_sweep
include: "workflow/rules/simulate.smk"
include: "workflow/rules/reference.smk"
include: "workflow/rules/stability.smk"
include: "workflow/rules/gather.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/sweep.smk"


rule all:
    input:
        expand("results/{dataset}.nc", dataset=DATASETS),
        figure_targets(),
        "results/summary.md",
    default_target: True
