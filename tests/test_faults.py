"""Faults: a run killed with SIGKILL leaves no NetCDF file, and resumes from its checkpoint
to the same result as a run that was never interrupted; checkpoints are data, refused
for another configuration or version, detected when damaged; a blow-up inside a step is
reported with its cause, not as a crash of the pressure solve; any other error inside a
run exits 4 with one line and its traceback in a log."""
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


# a small channel: every part of a run with state (boundary, monitor, coarse grid, mean
# pressure force) exists in it
SMALL_CHANNEL = {"scene": "channel", "W": 1e-4, "L": 2e-4, "w_over_l0": 16, "h1_inlet": 0.3,
                 "mu1": 2e-3, "u1_inlet": 0.01, "u2_inlet": 0.01, "max_steps": 60,
                 "steady_tol": 1e-9, "threads": 1, "progress_interval": 1e6}


def _run_saving_at(cfg, step, path):
    """Run cfg to its end, saving a checkpoint to path when the step count is `step`."""
    from mpsflow.checkpoint import save_checkpoint

    run = make_run(cfg)
    result = run.advance(progress=False, checkpoint=(
        lambda r: r.sim.step_count == step and save_checkpoint(r, path), 0.0))
    return result


def test_a_checkpoint_continues_as_the_run_would_have(tmp_path):
    from mpsflow.checkpoint import load_checkpoint

    cfg = validate(dict(SMALL_CHANNEL))
    path = tmp_path / "run.nc.checkpoint"
    straight = _run_saving_at(cfg, 25, path)
    resumed_run = load_checkpoint(path, cfg, make_run)
    assert resumed_run.sim.step_count == 25
    resumed = resumed_run.advance(progress=False)
    assert resumed.n_steps == straight.n_steps == 60
    for name in ("x", "y", "u", "v", "p", "kind", "phase", "entered"):
        np.testing.assert_array_equal(getattr(resumed, name), getattr(straight, name), name)
    assert resumed.counters == straight.counters


def test_a_checkpoint_is_data_and_runs_no_code(tmp_path, caplog):
    """The checkpoint is an npz archive numpy reads without pickle; a pickle put in its
    place is not loaded, so the code it carries never runs."""
    import pickle
    import zipfile

    from mpsflow.checkpoint import load_checkpoint

    cfg = validate(dict(SMALL_CHANNEL, max_steps=5))
    path = tmp_path / "run.nc.checkpoint"
    _run_saving_at(cfg, 5, path)
    assert zipfile.is_zipfile(path)
    with np.load(path, allow_pickle=False) as archive:
        for name in archive.files:
            assert archive[name].dtype != object
    marker = tmp_path / "code_ran"

    class Payload:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    path.write_bytes(pickle.dumps({"format": 10, "run": Payload()}))
    assert load_checkpoint(path, cfg, make_run) is None
    assert not marker.exists()
    assert "a pickle of an older mpsflow" in caplog.text


def test_checkpoint_of_another_configuration_is_refused_in_one_line(tmp_path, caplog):
    from mpsflow.api import checkpoint_path, run_case
    from mpsflow.checkpoint import save_checkpoint

    base = {"scene": "periodic", "w_over_l0": 12, "max_steps": 30, "progress_interval": 1e6}
    out = tmp_path / "run.nc"
    run = make_run(validate({**base, "mu1": 2e-3}))
    run.advance(progress=False)
    save_checkpoint(run, checkpoint_path(out))
    result = run_case(validate(base), out, progress=False, resume=True).result
    refusals = [r.getMessage() for r in caplog.records if "refused" in r.getMessage()]
    assert len(refusals) == 1 and "another configuration (keys mu1 differ)" in refusals[0]
    assert "\n" not in refusals[0]
    fresh = run_case(validate(base), None, progress=False).result
    np.testing.assert_array_equal(result.u, fresh.u)  # started afresh, not from mu1 = 2e-3
    assert not checkpoint_path(out).exists()


def test_checkpoint_of_another_version_is_refused(tmp_path, caplog, monkeypatch):
    import mpsflow.checkpoint as checkpoint

    cfg = validate(dict(SMALL_CHANNEL, max_steps=5))
    path = tmp_path / "run.nc.checkpoint"
    _run_saving_at(cfg, 5, path)
    assert checkpoint.load_checkpoint(path, cfg, make_run) is not None
    monkeypatch.setattr(checkpoint, "code_digest", lambda: "0" * 64)  # edited source
    assert checkpoint.load_checkpoint(path, cfg, make_run) is None
    assert "refused" in caplog.text and "other source code" in caplog.text
    monkeypatch.setattr(checkpoint, "__version__", "0.0.0")
    assert checkpoint.load_checkpoint(path, cfg, make_run) is None
    assert "refused" in caplog.text and "this is mpsflow 0.0.0" in caplog.text


@pytest.mark.parametrize("damage", ["truncated", "flipped", "empty"])
def test_a_damaged_checkpoint_is_detected_and_the_run_starts_afresh(tmp_path, caplog,
                                                                     damage):
    from mpsflow.api import checkpoint_path, run_case

    cfg = validate(dict(SMALL_CHANNEL, max_steps=20))
    out = tmp_path / "run.nc"
    path = checkpoint_path(out)
    _run_saving_at(cfg, 10, path)
    data = bytearray(path.read_bytes())
    if damage == "truncated":
        data = data[: len(data) // 2]
    elif damage == "flipped":  # one byte inside the first array's data
        data[len(data) // 3] ^= 0x40
    else:
        data = bytearray()
    path.write_bytes(bytes(data))
    result = run_case(cfg, out, progress=False, resume=True).result
    assert "damaged" in caplog.text and "starting afresh" in caplog.text
    assert "resuming" not in caplog.text
    fresh = run_case(cfg, None, progress=False).result
    np.testing.assert_array_equal(result.u, fresh.u)
    assert result.n_steps == 20


def test_an_unexpected_error_inside_a_run_exits_4_naming_case_step_and_log(
        tmp_path, monkeypatch, capsys):
    """A fault of mpsflow (here a ValueError at step 5, as the pressure solve raised on
    2 threads) is one line naming the case, the step and the log of its traceback;
    exit 4; nothing at the output path."""
    from mpsflow import cli
    from mpsflow.step import Simulation

    step = Simulation.step

    def failing_step(self):
        if self.step_count == 5:
            raise ValueError("an injected fault")
        return step(self)

    monkeypatch.setattr(Simulation, "step", failing_step)
    case = tmp_path / "case.yaml"
    case.write_text("scene: channel\nW: 1.0e-4\nL: 2.0e-4\nw_over_l0: 16\nh1_inlet: 0.3\n"
                    "u1_inlet: 0.01\nu2_inlet: 0.01\nmax_steps: 20\n")
    out = tmp_path / "out" / "run.nc"
    code = cli.main(["run", str(case), "--out", str(out), "--threads", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 4
    last = err[-1]
    assert last.startswith("mpsflow: error: case ") and str(case) in last
    assert "ValueError at step 5" in last and "an injected fault" in last
    log = cli.error_log_path(out)
    assert str(log) in last
    assert "Traceback (most recent call last)" in log.read_text()
    assert "an injected fault" in log.read_text()
    assert not out.exists()
    assert not any("Traceback" in line for line in err)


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


def test_a_channel_stopped_before_its_first_averaging_interval_still_writes_its_file(
        tmp_path):
    """A run shorter than a quarter window (here 3 steps) has averaged nothing yet: its
    steps so far are its one interval (the sweep found IndexError at the end of such a
    run)."""
    from mpsflow.api import run_case

    out = tmp_path / "short.nc"
    cfg = validate(dict(SMALL_CHANNEL, max_steps=3))
    outcome = run_case(cfg, out, progress=False)
    assert outcome.result.n_steps == 3 and not outcome.scalars["steady"]
    ds = xr.load_dataset(out, mask_and_scale=False)
    for name, var in ds.data_vars.items():
        if np.issubdtype(var.dtype, np.floating):
            assert np.isfinite(var.values).all(), name
