"""Faults: a run killed with SIGKILL leaves no NetCDF file, and resumes from its checkpoint
to the same result as a run that was never interrupted; a blow-up inside a step is
reported with its cause, not as a crash of the pressure solve."""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr

from conftest import ROOT
from mpsflow.api import make_run
from mpsflow.config import validate
from mpsflow.health import SimulationDiverged, detect_isolated

pytestmark = pytest.mark.slow  # simulations or subprocesses of seconds each

ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
# a coarse developing channel that runs a fixed number of steps (about 5 s on one thread)
CASE = [str(ROOT / "config" / "cases" / "problem1.yaml"), "--threads", "1",
        "--set", "particles=null", "--set", "w_over_l0=16", "--set", "L=2e-4",
        "--set", "max_steps=1500", "--set", "steady_tol=1e-9"]


def mpsflow(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "mpsflow", "run", *args], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def test_sigkill_then_resume_equals_uninterrupted(tmp_path):
    reference = tmp_path / "reference.nc"
    ref = mpsflow(*CASE, "--out", str(reference), "--set", "checkpoint_interval=0")
    assert ref.wait(timeout=300) == 0, ref.stderr.read()

    out = tmp_path / "killed.nc"
    checkpoint = tmp_path / "killed.nc.checkpoint"
    proc = mpsflow(*CASE, "--out", str(out), "--set", "checkpoint_interval=0.3")
    deadline = time.time() + 120
    while not checkpoint.exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)
    assert proc.poll() is None, "the run ended before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists()  # atomic write: no NetCDF file at the output path
    assert checkpoint.exists()

    resumed = mpsflow(*CASE, "--out", str(out), "--set", "checkpoint_interval=0.3", "--resume")
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    step = int(err.split("resuming from step ")[1].split()[0])
    assert 0 < step < 1500
    assert not checkpoint.exists()  # removed once the result is written
    a, b = xr.load_dataset(reference), xr.load_dataset(out)
    assert a.attrs["n_steps"] == b.attrs["n_steps"] == 1500
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    for key in ("velocity_rmsep", "interface_error", "t_final", "particles_created"):
        assert a.attrs[key] == b.attrs[key], key


def test_checkpoint_of_another_configuration_is_not_resumed(tmp_path, caplog):
    from mpsflow.api import checkpoint_path, make_run, run_case
    from mpsflow.checkpoint import save_checkpoint
    from mpsflow.config import validate

    base = {"scene": "periodic", "w_over_l0": 12, "max_steps": 30, "progress_interval": 1e6}
    out = tmp_path / "run.nc"
    run = make_run(validate({**base, "mu1": 2e-3}))
    run.advance(progress=False)
    save_checkpoint(run, checkpoint_path(out))
    result = run_case(validate(base), out, progress=False, resume=True).result
    assert "another configuration" in caplog.text
    fresh = run_case(validate(base), None, progress=False).result
    np.testing.assert_array_equal(result.u, fresh.u)  # started afresh, not from mu1 = 2e-3
    assert not checkpoint_path(out).exists()


def test_diverging_run_leaves_no_checkpoint(tmp_path):
    out = tmp_path / "diverged.nc"
    # a 25-step periodic run with a time step of 1 s: far beyond any limit of the
    # method, which the configuration check does not know of for implicit viscosity
    proc = mpsflow(str(ROOT / "config" / "periodic.yaml"), "--out", str(out),
                   "--set", "w_over_l0=20", "--set", "dt=0.5", "--set", "max_steps=25",
                   "--set", "checkpoint_interval=1e-6")
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 3, err
    assert "diverged" in err
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("fault, kind", [("nan", "nan"), ("fast", "velocity_blow_up")])
def test_a_blow_up_within_a_step_is_reported_with_its_cause(fault, kind):
    """One particle's velocity made non-finite, or fast enough to carry it 20 W in a step:
    without the check of the prediction, its empty pressure row stopped the solve with a
    ZeroDivisionError."""
    sim = make_run(validate({"scene": "channel", "W": 1e-4, "L": 2e-4, "w_over_l0": 16,
                             "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01,
                             "threads": 1, "progress_interval": 1e6})).sim
    for _ in range(3):
        sim.step()
    i = sim.fluid_rows[sim.fluid_rows.size // 2]
    if fault == "nan":
        sim.u[i] = np.nan
    else:
        sim.v[i] = 20 * sim.scene.W / sim.dt
    with pytest.raises(SimulationDiverged) as err:
        sim.step()
    assert err.value.kind == kind and err.value.step == 4
    assert "predicted velocity" in str(err.value) or "|u*|" in str(err.value)


def test_a_particle_without_neighbours_is_named():
    x = np.array([0.0, 1e-6, 5e-5])
    y = np.array([0.0, 0.0, 3e-5])
    n_star = np.array([1.0, 1.0, 0.0])
    message, kind = detect_isolated(x, y, n_star, np.array([0, 1, 2]))
    assert kind == "number_density_collapse" and "1 particles" in message
    assert "x = 5e-05 m" in message
    assert detect_isolated(x, y, n_star, np.array([0, 1])) is None
