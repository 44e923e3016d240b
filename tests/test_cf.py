"""CF compliance of the per-run and gathered NetCDF files, checked by the IOOS
compliance-checker (test extra) against CF-1.8."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT
from mpsflow.api import run_case
from mpsflow.config import validate
from mpsflow.output import write_atomic
from mpsflow.studies.gather import gather

pytestmark = pytest.mark.slow  # simulations or subprocesses of seconds each

# a test extra: `pip install -e '.[test]'` puts it beside the interpreter
CHECKER = shutil.which("compliance-checker", path=str(Path(sys.executable).parent)) \
    or "compliance-checker"


def cf_findings(path) -> tuple[int, int, list]:
    res = subprocess.run([CHECKER, "--test", "cf:1.8", "-f", "json", "-o", "-", str(path)],
                         capture_output=True, text=True, timeout=300)
    report = json.loads(res.stdout[res.stdout.index("{"):])["cf:1.8"]
    findings = [f"{m['name']}: {msg}" for m in report["all_priorities"] for msg in m["msgs"]]
    return report["scored_points"], report["possible_points"], findings


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cf")
    paths = {}
    for w in (12, 16):
        paths[f"periodic_{w}"] = d / f"periodic_{w}.nc"
        run_case(validate({"scene": "periodic", "w_over_l0": w, "progress_interval": 1e6}),
                 paths[f"periodic_{w}"], progress=False)
    paths["channel"] = d / "channel.nc"
    run_case(validate({"scene": "channel", "L": 1.5e-4, "w_over_l0": 12, "steady_tol": 0.05,
                       "u1_inlet": 0.01, "u2_inlet": 0.01, "progress_interval": 1e6}),
             paths["channel"], progress=False)
    # the paper's own source term in the coarse channel blows up within 100 steps: a study
    # of the extra targets records that as the case's outcome
    paths["diverged"] = d / "diverged.nc"
    run_case(validate({"scene": "channel", "L": 2e-4, "w_over_l0": 16, "scheme": "paper_pnd",
                       "u1_inlet": 0.01, "u2_inlet": 0.01, "progress_interval": 1e6}),
             paths["diverged"], progress=False, record_divergence=True)
    paths["gathered_diverged"] = d / "gathered_diverged.nc"
    write_atomic(gather([paths["channel"], paths["diverged"]], "w_over_l0", [12, 16]),
                 paths["gathered_diverged"])
    paths["gathered"] = d / "gathered.nc"
    write_atomic(gather([paths["periodic_12"], paths["periodic_16"]], "w_over_l0", [12, 16]),
                 paths["gathered"])
    paths["reference"] = d / "reference.nc"
    from mpsflow.reference.dataset import reference_dataset

    write_atomic(reference_dataset(validate({"scene": "channel", "w_over_l0": 12}),
                                   rows=(10, 20)), paths["reference"])
    return paths


@pytest.mark.parametrize("name", ["periodic_12", "channel", "gathered", "gathered_diverged",
                                  "reference"])
def test_netcdf_passes_cf_checker(files, name):
    scored, possible, findings = cf_findings(files[name])
    assert findings == [] and scored == possible, findings


def test_a_diverged_run_is_gathered_and_summarised_as_its_outcome(files):
    import numpy as np
    import xarray as xr

    from mpsflow.health import DIVERGENCE_CAUSES
    from mpsflow.studies.summary import case_rows, markdown

    ds = xr.load_dataset(files["gathered_diverged"])
    assert ds["diverged"].values.tolist() == [0, 1]
    assert np.isfinite(ds["interface_height"].values[0]).any()
    assert np.isnan(ds["interface_height"].values[1]).all()  # no flow stored for it
    assert 0 < ds["steps_run"].values[1] < 100
    rows = case_rows(ds, "w_over_l0", "extra")
    assert rows[0]["diverged"] is None and rows[1]["diverged"] in DIVERGENCE_CAUSES
    assert not rows[1]["all_met"]
    table = markdown({"cases": rows, "targets": {}})
    assert table.count("**diverged**") == 1


def test_provenance_names_the_commit_a_run_started_from(tmp_path):
    """A commit made while a run goes on is not the code it ran: the file names the
    commit the process saw when it imported mpsflow.  A git on PATH that reads HEAD from
    a file stands in for the checkout; the process moves HEAD before it runs."""
    import os

    import xarray as xr

    head = tmp_path / "head"
    head.write_text("a" * 40 + "\n")
    fake = tmp_path / "bin" / "git"
    fake.parent.mkdir()
    fake.write_text(f'#!/bin/sh\ncase "$*" in *rev-parse*) cat {head};; esac\n')
    fake.chmod(0o755)
    out = tmp_path / "p.nc"
    code = ("import pathlib; from mpsflow.api import run_case; from mpsflow.config import validate;"
            f"pathlib.Path({str(head)!r}).write_text('b' * 40);"
            "run_case(validate({'w_over_l0': 12, 'max_steps': 5, 'progress_interval': 1e6}),"
            f" {str(out)!r}, progress=False)")
    env = {**os.environ, "PYTHONPATH": str(ROOT),
           "PATH": f"{fake.parent}{os.pathsep}{os.environ['PATH']}"}
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    with xr.open_dataset(out) as ds:
        assert ds.attrs["git_commit"] == "a" * 40 and ds.attrs["git_dirty"] == 0
