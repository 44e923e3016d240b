"""The case-space sweep: what it draws, how it classifies, and a fresh sample of cases
run as a user runs them, none of which may end outside the three outcomes."""
import os
import time

import numpy as np
import pytest
import xarray as xr

from mpsflow.config import resolution, validate
from mpsflow.studies.sweep import (SPACE, THREADS, classify, draw_cases, run_one,
                                   sweep_row, write_table)


def test_drawn_cases_lie_in_the_space_and_repeat_for_a_seed():
    cases = draw_cases(400, seed=3)
    assert cases == draw_cases(400, seed=3) and cases != draw_cases(400, seed=4)
    for case in cases:
        cfg = validate(dict(case))  # every drawn case is valid input
        assert SPACE.width[0] <= case["W"] <= SPACE.width[1]
        assert resolution(cfg)[1] >= SPACE.min_rows - 1  # rounding of the rows
        assert SPACE.particles[0] <= case["particles"] <= SPACE.particles[1]
        assert SPACE.inlet_height[0] <= case["h1_inlet"] <= SPACE.inlet_height[1]
        assert 0.0099 <= case["mu1"] / case["mu2"] <= 101
        assert 0.099 <= case["rho1"] / case["rho2"] <= 10.1
        if case["scene"] == "channel":
            assert 0.99 <= case["L"] / case["W"] <= 20.01
            assert 0.9e-4 / 2.3 <= case["u1_inlet"] <= 0.2 * 2.3
    assert {c["scheme"] for c in cases} == {"consistent", "paper", "paper_pnd"}
    assert {c["threads"] for c in cases} == set(THREADS)
    assert {c["scene"] for c in cases} == {"channel", "periodic"}


def test_outcomes_are_classified_from_exit_code_stderr_and_file(tmp_path):
    out = tmp_path / "run.nc"
    assert classify(2, "mpsflow: error: config key 'W': must be ...", out, False)[
        "outcome"] == "refused"
    assert classify(3, "mpsflow: error: simulation diverged at step 4 (t = 1 s): wall "
                       "penetration; no output written", out, False)["outcome"] == "diverged"
    for code, err in ((1, "Traceback (most recent call last):\n  ...\nValueError: x"),
                      (4, "mpsflow: error: case c.yaml: unexpected ValueError at step 1"),
                      (3, "Traceback (most recent call last):\nsimulation diverged"),
                      (-9, ""), (0, "")):
        assert classify(code, err, out, False)["outcome"] == "fault", (code, err)
    assert classify(None, "", out, True)["outcome"] == "fault"
    # a file with a NaN is a fault, a finite one a verdict
    ds = xr.Dataset({"u": ("x", np.array([1.0, np.nan]))}, attrs={"steady": 0})
    ds.to_netcdf(out, encoding={"u": {"_FillValue": None}})
    assert classify(0, "", out, False)["outcome"] == "fault"
    xr.Dataset({"u": ("x", np.array([1.0, 2.0]))},
               attrs={"steady": 1, "n_steps": 300}).to_netcdf(out)
    assert classify(0, "", out, False)["outcome"] == "steady"
    assert classify(3, "mpsflow: error: simulation diverged", out, False)["outcome"] == (
        "fault")  # a diverged run must not leave a file


def test_the_table_counts_every_outcome(tmp_path):
    cases = draw_cases(4, seed=1)
    results = [{"exit_code": 0, "outcome": "time_limit", "message": ""},
               {"exit_code": 2, "outcome": "refused", "message": "mpsflow: error: config "
                "key 'courant': must be in (0, 0.2]"},
               {"exit_code": 3, "outcome": "diverged", "message": "mpsflow: error: "
                "simulation diverged at step 5 (t = 1 s): wall penetration: 3 fluid"},
               {"exit_code": 4, "outcome": "fault", "message": "exit 4: boom"}]
    rows = [sweep_row(i, c, r) for i, (c, r) in enumerate(zip(cases, results))]
    write_table(rows, tmp_path / "sweep.csv", tmp_path / "sweep.md", seed=1)
    table = (tmp_path / "sweep.csv").read_text().splitlines()
    assert len(table) == 5 and table[0].startswith("case,scene,scheme,threads")
    md = (tmp_path / "sweep.md").read_text()
    assert "| all | 0 | 1 | 1 | 1 | 1 |" in md
    assert "- case 3: exit 4: boom" in md
    assert "1 x wall penetration" in md and "1 x config key 'courant'" in md


# the sample's steps: the sweep's 300 would take the sample 7 minutes; a fault at setup
# or at the end of a run (the kinds the sweep has found) shows at any length
SAMPLE_STEPS = 40


@pytest.mark.slow
def test_a_fresh_sample_of_cases_each_ends_in_a_verdict_a_divergence_or_a_refusal(
        tmp_path):
    """20 cases drawn afresh on every run (the seed is printed, to rerun a failure), each
    run by `mpsflow run` at its own thread count."""
    seed = int(os.environ.get("MPSFLOW_SWEEP_SEED", time.time_ns() % 2**32))
    print(f"sweep sample seed {seed} (MPSFLOW_SWEEP_SEED={seed} reruns it)")
    faults = []
    for index, case in enumerate(draw_cases(20, seed, steps=SAMPLE_STEPS)):
        row = run_one(case, tmp_path / f"{index}.yaml", tmp_path / f"{index}.log",
                      timeout=600)
        if row["outcome"] == "fault":
            faults.append(f"case {index} {case}: {row['message']}")
    assert not faults, f"seed {seed}:\n" + "\n".join(faults)
