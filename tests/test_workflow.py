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
from mpsflow.studies import cases, format_value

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


def snakemake(*args, cwd):
    return subprocess.run([SNAKEMAKE, "-s", str(ROOT / "Snakefile"), *args], cwd=cwd,
                          capture_output=True, text=True, env=ENV, timeout=1200)


def test_dry_run_lists_jobs(tmp_path):
    res = snakemake("-n", "--configfile", str(ROOT / "config" / "config.yaml"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr + res.stdout
    out = res.stdout + res.stderr
    assert "simulate" in out and "gather" in out and "figure" in out


def test_bad_workflow_config_is_rejected(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("studies:\n  resolution:\n    base: config/cases/problem1_n20000.yaml\n"
                   "    parameter: particles\n    values: []\n")
    res = snakemake("-n", "--configfile", str(bad), cwd=tmp_path)
    assert res.returncode != 0
    assert "values" in (res.stdout + res.stderr)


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
    for fig in ("fig5", "fig6", "fig7", "fig8", "fig9"):
        for ext in ("png", "pdf"):
            path = tmp_path / "results" / "figures" / f"{fig}.{ext}"
            assert path.exists() and path.stat().st_size > 1000, path
    # a second run has nothing to do
    again = snakemake("-c2", "-n", "--configfile", str(ROOT / "config" / "test.yaml"),
                      cwd=tmp_path)
    assert again.returncode == 0
    assert "Nothing to be done" in again.stdout + again.stderr
