import sys
from pathlib import Path

sys.path.insert(0, str(Path(workflow.basedir)))

from mpsflow.plots import FIGURES
from mpsflow.studies import cases

BASEDIR = Path(workflow.basedir)
# base case files are named relative to the repository, wherever the workflow runs
CASES = {(c.study, c.name): c for c in cases(config, root=BASEDIR)}


wildcard_constraints:
    study="[a-z_]+",
    case="[a-z0-9_]+_[0-9][0-9.e+-]*",


def study_runs(wildcards):
    return [c.path for c in CASES.values() if c.study == wildcards.study]


def figure_targets():
    return [f"results/figures/{name}.png" for name, (study, _) in FIGURES.items()
            if study in config["studies"]]
