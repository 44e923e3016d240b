"""The Snakemake workflow end to end on the coarse test configuration."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from conftest import ROOT
from mpsflow.config import ConfigError
from mpsflow.studies.cases import cases, check_workflow_config, format_value

pytestmark = pytest.mark.slow  # simulations or subprocesses of seconds each

SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent)) or "snakemake"
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def test_case_names_are_stable():
    assert format_value(0.1 + 0.2) == "0.3"
    assert format_value(12500) == "12500"
    assert format_value(0.4185) == "0.4185"
    import yaml

    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    names = [c.name for c in cases(config)]
    assert "particles_20000" in names and "h1_inlet_0.7" in names and "mu_ratio_10" in names
    mu = [c for c in cases(config) if c.study == "properties"][0]
    assert dict(mu.overrides)["mu1"] == pytest.approx(1e-2)
    # every group of extra targets reaches the cases, the convergence study's too
    assert [c.name for c in cases(config) if c.study == "convergence_problem3"] == [
        "particles_20000", "particles_32000"]


def snakemake(*args, cwd):
    return subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), *args], cwd=cwd,
                          capture_output=True, text=True, env=ENV, timeout=1200)


def test_dry_run_lists_jobs(tmp_path):
    res = snakemake("-n", "--configfile", str(ROOT / "config" / "config.yaml"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr + res.stdout
    out = res.stdout + res.stderr
    assert "simulate" in out and "gather" in out and "figure" in out
    assert "sweep_case" not in out  # the sweep is its own target, not the main job's


def test_the_sweep_target_runs_every_drawn_case(tmp_path):
    import yaml

    spec = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["sweep"]
    assert spec["cases"] >= 200 and spec["steps"] >= 300
    res = snakemake("-n", "sweep", "--configfile", str(ROOT / "config" / "config.yaml"),
                    cwd=tmp_path)
    assert res.returncode == 0, res.stderr + res.stdout
    counts = dict(line.split()[:2] for line in res.stdout.splitlines()
                  if line.split()[:1] in (["sweep_case"], ["gather_sweep"]))
    assert counts == {"sweep_case": str(spec["cases"]), "gather_sweep": "1"}


GOOD_STUDY = ("studies:\n  resolution:\n    base: config/cases/problem1.yaml\n"
              "    parameter: particles\n    values: [20000]\n")
# (workflow configuration, text the one-line message must hold)
BAD_WORKFLOW = [
    ("threads: 0\n" + GOOD_STUDY, "'threads'"),
    ("threads: two\n" + GOOD_STUDY, "'threads'"),
    ("threads: 1000\n" + GOOD_STUDY, "'threads'"),
    ("studies: {}\n", "'studies'"),  # empty study list
    ("studdies: {}\n" + GOOD_STUDY, "studdies"),  # misspelt key
    ("studies:\n  resolution:\n    parameter: particles\n    values: [1]\n", "base"),
    (GOOD_STUDY.replace("[20000]", "[]"), "values"),
    (GOOD_STUDY.replace("[20000]", "[-20000]"), "values.0"),
    (GOOD_STUDY.replace("[20000]", "[abc]"), "values.0"),
    (GOOD_STUDY.replace("particles\n", "particels\n"), "parameter"),
    (GOOD_STUDY.replace("problem1.yaml", "problem1.txt"), "base"),
    (GOOD_STUDY + "    colour: red\n", "colour"),
    (GOOD_STUDY.replace("[20000]", "[20]"), "particles"),  # too few rows across W
    ("overrides: {courant: 9}\n" + GOOD_STUDY, "courant"),
    ("overrides: {viscosty: explicit}\n" + GOOD_STUDY, "viscosty"),
    (GOOD_STUDY + "    fixed: {mu2: -1}\n", "mu2"),
    (GOOD_STUDY + "    fixed: {L: 1.0e-5}\n", "L"),  # channel shorter than W and its buffer
    (GOOD_STUDY.replace("particles\n", "h1_inlet\n").replace("[20000]", "[1.5]"),
     "h1_inlet"),
    (GOOD_STUDY.replace("problem1.yaml", "missing.yaml"), "missing.yaml"),
    ("overrides: []\n" + GOOD_STUDY, "overrides"),
    ("reference_rows: {two_fluid: [20, 40, 100]}\n" + GOOD_STUDY, "reference_rows.two_fluid"),
    ("reference_rows: {one_fluid: [20, 40]}\n" + GOOD_STUDY, "one_fluid"),
]


@pytest.mark.parametrize("text, key", BAD_WORKFLOW)
def test_bad_workflow_config_is_rejected(text, key):
    """What the Snakefile calls before any job (check_workflow_config), in this process;
    the workflow as a process: the test below."""
    import yaml

    with pytest.raises(ConfigError) as err:
        check_workflow_config(yaml.safe_load(text), ROOT)
    message = str(err.value)
    assert "\n" not in message and key in message, message


@pytest.mark.parametrize("index", [0, 12, 18, 20])  # schema, case, missing file, grids
def test_bad_workflow_config_stops_the_workflow(tmp_path, index):
    text, key = BAD_WORKFLOW[index]
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    res = snakemake("-c1", "--configfile", str(bad), cwd=tmp_path)
    assert res.returncode == 2, res.stderr + res.stdout
    lines = [ln for ln in (res.stderr + res.stdout).strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and key in lines[0] and "error" in lines[0], lines
    assert "Traceback" not in res.stderr
    assert not (tmp_path / "results").exists() and not (tmp_path / "logs").exists()


def test_bad_case_file_is_rejected(tmp_path):
    case = tmp_path / "case.yaml"
    case.write_text("scene: [channel\n")  # malformed YAML in a case file
    bad = tmp_path / "bad.yaml"
    bad.write_text(GOOD_STUDY.replace("config/cases/problem1.yaml", str(case)))
    res = snakemake("-c1", "--configfile", str(bad), cwd=tmp_path)
    assert res.returncode == 2 and "YAML" in res.stderr and str(case) in res.stderr


def test_malformed_workflow_yaml_stops_before_any_job(tmp_path):
    """Snakemake reads --configfile itself, before the Snakefile runs: its own message
    and exit code 1 (not 2) are what a malformed workflow configuration gets."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("studies: [resolution\n")
    res = snakemake("-c1", "--configfile", str(bad), cwd=tmp_path)
    assert res.returncode == 1 and "not valid JSON or YAML" in res.stderr
    assert not (tmp_path / "results").exists()


def test_coarse_workflow_end_to_end(tmp_path):
    res = snakemake("-c2", "--configfile", str(ROOT / "config" / "test.yaml"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    for study, param in (("resolution", "particles"), ("inlet_height", "h1_inlet"),
                         ("properties", "mu_ratio")):
        ds = xr.open_dataset(tmp_path / "results" / f"{study}.nc")
        assert param in ds.coords
        for name, var in ds.variables.items():
            assert var.attrs.get("units") and var.attrs.get("long_name"), (study, name)
        assert np.all(np.isfinite(ds["wall_time_s"].values))
        assert "velocity_x_exact" in ds and "interface_height_exact" in ds
    ref = xr.open_dataset(tmp_path / "results" / "resolution.nc")
    assert np.all(np.isfinite(ref["interface_deviation_reference"].values))
    stab = xr.open_dataset(tmp_path / "results" / "stability.nc")
    assert set(stab["viscosity"].values) == {"implicit", "explicit"}
    assert stab["channel_outcome"].dims == ("channel_inlet_velocity", "channel_courant")
    assert stab["outcome"].dtype.kind == "i" and stab["outcome"].attrs["flag_meanings"]
    speed = xr.open_dataset(tmp_path / "results" / "speed_accuracy.nc")
    assert speed["diverged"].sel({"method": "consistent"}).values.tolist() == [0, 0]
    assert np.all(np.isfinite(speed["interface_deviation_reference"]
                              .sel({"method": "consistent"}).values))
    assert speed["wall_time_s"].sel({"method": "paper_pnd"}).values[0] > 0
    props = xr.open_dataset(tmp_path / "results" / "properties.nc")
    assert np.all(np.isfinite(props["interface_deviation_reference"].values))  # two-fluid
    assert np.all(np.isfinite(props["interface_flatness_reference"].values))
    assert np.all(props["slowest_mode_decay_rate"].values > 0)  # from the reference files
    summary = (tmp_path / "results" / "summary.md").read_text()
    assert "| resolution | particles = 500 |" in summary and "✓" in summary
    assert "reference's own interface max - min" in summary
    assert "slowest downstream mode" in summary and ", monotone |" in summary  # problem 3
    # every gathered dataset passes the CF checker
    from test_cf import cf_findings

    for path in sorted((tmp_path / "results").glob("*.nc")):
        scored, possible, findings = cf_findings(path)
        assert findings == [] and scored == possible, (path.name, findings)
    for fig in ("fig5", "fig6", "fig7", "fig8", "fig9", "stability", "speed_accuracy"):
        for ext in ("png", "pdf"):
            path = tmp_path / "results" / "figures" / f"{fig}.{ext}"
            assert path.exists() and path.stat().st_size > 1000, path
    # a second run has nothing to do
    again = snakemake("-c2", "-n", "--configfile", str(ROOT / "config" / "test.yaml"),
                      cwd=tmp_path)
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr
    # the report: every figure with its caption, and the validation table
    report = snakemake("--report", "results/report.html", "--configfile",
                       str(ROOT / "config" / "test.yaml"), cwd=tmp_path)
    assert report.returncode == 0, report.stderr[-2000:]
    assert (tmp_path / "results" / "report.html").stat().st_size > 100_000
    # a change to the plotting reruns the figures only; to the solver, the simulations
    # and the stability scans.
    # Snakemake reruns a job whose input's content changed, so the test reads which
    # rules take each module as an input, from the forced dry run's job listing
    dry = snakemake("-n", "-F", "--configfile", str(ROOT / "config" / "test.yaml"),
                    cwd=tmp_path)
    takes = {}
    for block in dry.stdout.split("\nrule ")[1:]:
        rule, _, body = block.partition(":")
        inputs = next((line for line in body.splitlines() if line.strip().startswith("input:")),
                      "")
        for module in ("plots.py", "step.py", "studies/gather.py"):
            if f"mpsflow/{module}" in inputs:
                takes.setdefault(module, set()).add(rule.strip())
    assert takes["plots.py"] and all(r.startswith("figure_") for r in takes["plots.py"])
    assert "simulate" in takes["step.py"]
    assert not any(r.startswith("figure_") or r == "summary" for r in takes["step.py"])
    # a stability scan runs the solver: the solver's modules rerun it, the gathering's not
    assert {"stability_scan", "stability_channel"} <= takes["step.py"]
    assert not any(r.startswith("stability_") for r in takes["studies/gather.py"])


def test_killed_workflow_resumes_and_completes(tmp_path):
    """SIGKILL to Snakemake and its jobs mid-run: no NetCDF file is left at an output path;
    after `--unlock` (Snakemake's own remedy for a lock left by a kill) `snakemake -c2`
    completes, the killed job continuing from its checkpoint."""
    import signal
    import time

    cfg = tmp_path / "kill.yaml"
    cfg.write_text("threads: 1\noverrides: {L: 2.0e-4, steady_tol: 0.005, "
                   "checkpoint_interval: 0.5}\nreference_rows: {one_fluid: [20, 40, 80]}\n"
                   "studies:\n  inlet_height:\n"
                   "    base: config/cases/problem2.yaml\n    parameter: h1_inlet\n"
                   "    values: [0.3]\n    fixed: {particles: 1500}\n")
    proc = subprocess.Popen([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), "-c2", "--configfile",
                             str(cfg)], cwd=tmp_path, env=ENV, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    runs = tmp_path / "results" / "runs" / "inlet_height"
    checkpoint = runs / "h1_inlet_0.3.nc.checkpoint"
    deadline = time.time() + 300
    while not checkpoint.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.1)
    assert proc.poll() is None, "the workflow ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    assert not list(runs.glob("*.nc"))
    assert snakemake("--unlock", "--configfile", str(cfg), cwd=tmp_path).returncode == 0
    res = snakemake("-c2", "--configfile", str(cfg), cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    log = (tmp_path / "logs" / "simulate" / "inlet_height" / "h1_inlet_0.3.log").read_text()
    assert "resuming from step" in log
    ds = xr.open_dataset(tmp_path / "results" / "inlet_height.nc")
    assert np.all(np.isfinite(ds["interface_height_developed"].values))
    assert not checkpoint.exists()
