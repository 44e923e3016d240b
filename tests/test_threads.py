"""A user's plain channel on 1, 2 and 4 threads: it runs (on 2 threads it used to stop
at its first step, its Gauss-Seidel strips exactly one coupling radius wide) and every
thread count writes the same numbers."""
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from conftest import ROOT

pytestmark = pytest.mark.slow  # three runs of seconds each, in subprocesses

# 2 W channel, 3,000 particles: W / l0 = 39 and x_min..x_max spans 66 coupling radii
CASE = ("scene: channel\nW: 1.0e-4\nL: 2.0e-4\nparticles: 3000\nh1_inlet: 0.5\n"
        "u1_inlet: 0.01\nu2_inlet: 0.01\nmu1: 2.0e-3\nmu2: 1.0e-3\nmax_steps: 150\n")


def test_the_crash_case_runs_and_writes_the_same_numbers_on_1_2_and_4_threads(tmp_path):
    case = tmp_path / "case.yaml"
    case.write_text(CASE)
    # numba starts at most NUMBA_NUM_THREADS threads: ask for 4 whatever the cores
    env = {**os.environ, "PYTHONPATH": str(ROOT), "NUMBA_NUM_THREADS": "4"}
    runs = {}
    for threads in (1, 2, 4):
        out = tmp_path / f"threads_{threads}.nc"
        proc = subprocess.run([sys.executable, "-m", "mpsflow", "run", str(case), "--out",
                               str(out), "--threads", str(threads)], env=env,
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert f"; {threads} threads" in proc.stderr  # the run used them
        runs[threads] = xr.load_dataset(out)
    one = runs[1]
    assert one.attrs["n_steps"] == 150
    for threads in (2, 4):
        other = runs[threads]
        assert set(other.data_vars) == set(one.data_vars)
        for name in one.data_vars:
            np.testing.assert_array_equal(other[name].values, one[name].values,
                                          err_msg=f"{name} on {threads} threads")
