import sys
from pathlib import Path

from mpsflow.config import ConfigError
from mpsflow.plots import FIGURES
from mpsflow.studies import check_cases

BASEDIR = Path(workflow.basedir)
# base case files are named relative to the repository, wherever the workflow runs;
# every case is validated here, before any job starts
try:
    CASES = {(c.study, c.name): c for c in check_cases(config, root=BASEDIR)}
except ConfigError as err:
    print(f"mpsflow workflow: error: {err}", file=sys.stderr)
    sys.exit(2)


wildcard_constraints:
    study="[a-z_]+",
    case="[a-z0-9_]+_[0-9][0-9.e+-]*",


def study_runs(wildcards):
    return [c.path for c in CASES.values() if c.study == wildcards.study]


def figure_targets():
    return [f"results/figures/{name}.png" for name, (study, _) in FIGURES.items()
            if study in config["studies"]]
