from pathlib import Path

from mpsflow.api import expected_particle_steps
from mpsflow.plots import FIGURES
from mpsflow.studies.cases import (SPEED_ACCURACY, STUDY_GROUPS, all_studies,
                                   has_grid_reference, speed_accuracy_reference_cases)
from mpsflow.studies.channel_stability import (
    expected_particle_steps as channel_stability_particle_steps)
from mpsflow.studies.sources import import_closure, script_code
from mpsflow.studies.stability import expected_particle_steps as stability_particle_steps
from mpsflow.studies.sweep import draw_cases

BASEDIR = Path(workflow.basedir)


def code_of(script):
    """The package modules a rule's script runs (mpsflow/studies/sources.py): a change to
    one reruns exactly the results whose script imports it."""
    return script_code(BASEDIR, f"workflow/scripts/{script}.py")


# CHECKED (the Snakefile): every case, validated before any job starts; base case files
# are named relative to the repository, wherever the workflow runs
CASES = {(c.study, c.name): c for c, _ in CHECKED}
CONFIGS = {(c.study, c.name): cfg for c, cfg in CHECKED}
# studies whose every case is one fluid get the steady grid Navier-Stokes reference
STUDIES = all_studies(config)  # the main job's, and those of the extra targets
REFERENCED = {study for study in STUDIES
              if all(has_grid_reference(cfg) for c, cfg in CHECKED if c.study == study)}
# the grid references: one per case of those studies, and one per resolution of the
# speed-accuracy study (its reference depends on the inlet rows, not on the method)
REFERENCE_CASES = {(c.study, c.name): c for c in CASES.values() if c.study in REFERENCED}
REFERENCE_CASES.update({(c.study, c.name): c
                        for c in speed_accuracy_reference_cases(config, root=BASEDIR)})
SPEED_ACCURACY_CASES = [c for c in CASES.values() if c.study == SPEED_ACCURACY]


# microseconds a particle-step costs on one core (measured about 2.5 for the channel), with
# room: a cluster job asks for three times the estimate, at least 10 minutes
SECONDS_PER_PARTICLE_STEP = 3e-6


def job_runtime(particle_steps):
    """Minutes of a cluster job for its estimated cost."""
    return max(10, int(3 * particle_steps * SECONDS_PER_PARTICLE_STEP / 60) + 1)


def job_memory(cfg):
    """MB of a cluster job: about 3 kB a particle, and the interpreter."""
    return int(800 + 0.003 * cfg["particles"] if cfg["particles"] else 800 + 0.003 * 4e4)


def cost_priority(particle_steps):
    """Snakemake priority of a job: its expected cost in 1e5 particle-steps, so that the
    costliest jobs start first and the longest does not run alone at the end (measured:
    problem 3, 600 s, started last and ran alone for the final minutes)."""
    return int(particle_steps // 1e5)


wildcard_constraints:
    study="[a-z][a-z0-9_]*",
    case="[a-z0-9_]+_[0-9][0-9.e+-]*",


def study_runs(wildcards):
    return [c.path for c in CASES.values() if c.study == wildcards.study]


def study_references(wildcards):
    if wildcards.study not in REFERENCED:
        return []
    return [c.path.replace("results/runs", "results/reference") for c in CASES.values()
            if c.study == wildcards.study]


# datasets this configuration produces: its studies, and the stability maps if asked for
DATASETS = (list(config["studies"]) + (["stability"] if config.get("stability") else [])
            + ([SPEED_ACCURACY] if config.get(SPEED_ACCURACY) else []))


def benchmark_of(run_path):
    return run_path.replace("results/runs", "benchmarks/simulate").replace(".nc", ".tsv")


def figure_targets():
    return [f"results/figures/{name}.png" for name, (study, _) in FIGURES.items()
            if study in DATASETS]
