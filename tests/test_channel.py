"""Developing channel at coarse resolution: accounting, flux balance, surfaces, interface."""
import numpy as np
import pytest

from mpsflow.api import make_simulation, run_case
from mpsflow.config import validate
from mpsflow.particles import FLUID, INFLOW, OUTFLOW

COARSE = {"scene": "channel", "W": 1e-4, "L": 2e-4, "w_over_l0": 16, "progress_interval": 1e6,
          "steady_tol": 0.01, "threads": 2}


@pytest.fixture(scope="module")
def problem1_coarse():
    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01})
    return run_case(cfg, None, progress=False)


def test_particle_accounting_balances_exactly(problem1_coarse):
    _, fields, attrs, _ = problem1_coarse
    s = fields["series"]
    present = (np.asarray(s["n_fluid"][1]) + np.asarray(s["n_inflow"][1])
               + np.asarray(s["n_outflow"][1]))
    created = np.asarray(s["particles_created"][1])
    removed = np.asarray(s["particles_removed"][1])
    # present(t) - created(t) + removed(t) is the initial count at every sample
    assert np.all(present - created + removed == present[0] - created[0] + removed[0])
    assert attrs["particles_created"] > 0 and attrs["particles_removed"] > 0


def test_inflow_and_outflow_balance(problem1_coarse):
    _, fields, attrs, _ = problem1_coarse
    s = fields["series"]
    t = np.asarray(s["sample_time"][1])
    interval = np.diff(t)[-1]
    l0 = attrs["l0"]
    # particles through each plane over the final window (the last four intervals)
    n_in = sum(np.asarray(s[f"inflow_rate_{k}"][1])[-4:].sum() for k in (1, 2)) * interval / l0**2
    n_out = sum(np.asarray(s[f"outflow_rate_{k}"][1])[-4:].sum() for k in (1, 2)) * interval / l0**2
    # exact up to whole particles still between the planes: 0.5 % plus 3 particles
    assert abs(n_out - n_in) <= 0.005 * n_in + 3
    q_in = np.mean(fields["series"]["inflow_rate_1"][1]) + np.mean(fields["series"]["inflow_rate_2"][1])
    assert q_in == pytest.approx(0.01 * 1e-4, rel=0.02)


def test_no_free_surface_inside_the_closed_channel(problem1_coarse):
    _, _, attrs, _ = problem1_coarse
    assert attrs["interior_surface_particles_max"] == 0


def test_interface_rises_towards_developed_height(problem1_coarse):
    result, fields, attrs, _ = problem1_coarse
    h = fields["interface_height"] / 1e-4
    developed = attrs["interface_height_developed"] / 1e-4
    assert h[:2].mean() < developed - 0.01  # it rises from the inlet ...
    assert developed > 0.34  # ... towards 0.363 W
    assert attrs["steady"] == 1


def test_interface_falls_when_inlet_is_high():
    cfg = validate({**COARSE, "h1_inlet": 0.7, "q_ratio": 1.0, "u_mean": 0.01})
    _, fields, attrs, _ = run_case(cfg, None, progress=False)
    assert attrs["interface_height_exact"] / 1e-4 == pytest.approx(0.5, abs=0.02)
    assert attrs["interface_height_developed"] / 1e-4 < 0.6


def test_buffers_and_kinds_stay_consistent():
    cfg = validate({**COARSE, "h1_inlet": 0.5, "max_steps": 60})
    sim = make_simulation(cfg)
    sim.run(progress=False)
    fluid = sim.kind == FLUID
    assert np.all((sim.x[fluid] >= 0) & (sim.x[fluid] < sim.scene.L))
    assert np.all(sim.x[sim.kind == INFLOW] < 0)
    assert np.all(sim.x[sim.kind == OUTFLOW] >= sim.scene.L)
    assert np.all((sim.y[fluid] > 0) & (sim.y[fluid] < sim.scene.W))


def test_particles_conserved_and_outside_walls_every_step():
    """created - removed = change of the particle count after every single step, and no
    fluid particle ever lies inside a wall (y outside (0, W)) or outside the channel."""
    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01,
                    "max_steps": 10**6})
    sim = make_simulation(cfg)
    moving = lambda: int(np.count_nonzero(np.isin(sim.kind, (FLUID, INFLOW, OUTFLOW))))
    initial = moving()
    boundary = sim.boundary
    for _ in range(600):  # about 1.3 flow-through times of the 2 W channel
        sim.step()
        assert moving() - initial == boundary.created - boundary.removed
        fluid = sim.kind == FLUID
        assert np.all((sim.y[fluid] > 0) & (sim.y[fluid] < sim.scene.W))
        assert np.all((sim.x[fluid] >= 0) & (sim.x[fluid] < sim.scene.L))
    assert boundary.created > 0 and boundary.removed > 0


def test_same_configuration_same_file(tmp_path):
    """Two runs of one configuration at the same thread count write identical data."""
    import xarray as xr

    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01,
                    "max_steps": 300, "threads": 2})
    paths = [tmp_path / "a.nc", tmp_path / "b.nc"]
    for p in paths:
        run_case(cfg, p, progress=False)
    a, b = (xr.load_dataset(p) for p in paths)
    assert set(a.data_vars) == set(b.data_vars) and len(a.data_vars) > 10
    for name in a.data_vars:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert a.attrs["configuration"] == b.attrs["configuration"]
    assert a.attrs["threads"] == b.attrs["threads"] == 2
