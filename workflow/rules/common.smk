import sys
from pathlib import Path

from mpsflow.config import ConfigError
from mpsflow.plots import FIGURES
from mpsflow.studies import check_cases, has_grid_reference

BASEDIR = Path(workflow.basedir)
# base case files are named relative to the repository, wherever the workflow runs;
# every case is validated here, before any job starts
try:
    CHECKED = check_cases(config, root=BASEDIR)
except ConfigError as err:
    print(f"mpsflow workflow: error: {err}", file=sys.stderr)
    sys.exit(2)
CASES = {(c.study, c.name): c for c, _ in CHECKED}
# studies whose every case is one fluid get the steady grid Navier-Stokes reference
REFERENCED = {study for study in config["studies"]
              if all(has_grid_reference(cfg) for c, cfg in CHECKED if c.study == study)}


wildcard_constraints:
    study="[a-z_]+",
    case="[a-z0-9_]+_[0-9][0-9.e+-]*",


def study_runs(wildcards):
    return [c.path for c in CASES.values() if c.study == wildcards.study]


def study_references(wildcards):
    if wildcards.study not in REFERENCED:
        return []
    return [c.path.replace("results/runs", "results/reference") for c in CASES.values()
            if c.study == wildcards.study]


# datasets this configuration produces: its studies, and the stability maps if asked for
DATASETS = list(config["studies"]) + (["stability"] if config.get("stability") else [])


def figure_targets():
    return [f"results/figures/{name}.png" for name, (study, _) in FIGURES.items()
            if study in DATASETS]
