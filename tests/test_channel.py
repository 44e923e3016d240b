"""Developing channel at coarse resolution: accounting, flux balance, surfaces, interface."""
import numpy as np
import pytest

from mpsflow.api import make_run, run_case
from mpsflow.config import validate
from mpsflow.particles import FLUID, INFLOW, OUTFLOW

pytestmark = pytest.mark.slow  # simulations or subprocesses of seconds each

COARSE = {"scene": "channel", "W": 1e-4, "L": 2e-4, "w_over_l0": 16, "progress_interval": 1e6,
          "steady_tol": 0.01, "threads": 2}


@pytest.fixture(scope="module")
def problem1_coarse():
    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01})
    return run_case(cfg, None, progress=False)


@pytest.fixture(scope="module")
def problem1_coarse_long():
    # two flow-through times: at 16 rows the density control needs more than one to
    # refill the channel after the start-up (content 3 % low at one, 1.6 % at two)
    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01,
                    "min_time": 0.04})
    return run_case(cfg, None, progress=False)


def test_particle_accounting_balances_exactly(problem1_coarse):
    s, attrs = problem1_coarse.series, problem1_coarse.scalars
    present = (np.asarray(s["n_fluid"]) + np.asarray(s["n_inflow"])
               + np.asarray(s["n_outflow"]))
    created = np.asarray(s["particles_created"])
    removed = np.asarray(s["particles_removed"])
    # present(t) - created(t) + removed(t) is the initial count at every sample
    assert np.all(present - created + removed == present[0] - created[0] + removed[0])
    assert attrs["particles_created"] > 0 and attrs["particles_removed"] > 0


def test_every_interval_keeps_the_interface_the_window_mean_is_made_of(problem1_coarse_long):
    f, s, attrs = (problem1_coarse_long.fields, problem1_coarse_long.series,
                   problem1_coarse_long.scalars)
    h_k, n_k = f["interface_height_interval"], f["interface_samples_interval"]
    assert h_k.shape == n_k.shape == (len(s["sample_time"]), f["x"].size)
    # the last four intervals, weighted by their samples, are the window's mean
    last = slice(-4, None)
    window = (np.nansum(h_k[last] * n_k[last], axis=0) / n_k[last].sum(axis=0))
    assert np.allclose(window, f["interface_height"], rtol=0, atol=1e-12 * 1e-4)
    # the long mean begins when the state is the run's own (one flow-through time here,
    # 0.02 s) and spans more than the window in this two-flow-through-time run
    assert 0.02 <= attrs["interface_long_mean_from"] < s["sample_time"][-5]
    assert np.isfinite(attrs["interface_flatness_long_mean"])


def test_inflow_and_outflow_balance(problem1_coarse_long):
    s, attrs = problem1_coarse_long.series, problem1_coarse_long.scalars
    # the plug delivers U W exactly: the measured inflow rate must say so at every
    # interval after the first, and the outflow must match it over the final window
    q_in = np.asarray(s["inflow_rate_1"]) + np.asarray(s["inflow_rate_2"])
    assert np.allclose(q_in[1:], 0.01 * 1e-4, rtol=0.005)
    # 16 rows: the channel content still moves by about 1 % of what passes in a window
    # (measured 1.3 %); at 2e4 particles the same measure is about 0.3 %
    assert attrs["flow_balance_error"] <= 0.02


def test_crossing_progress_removes_the_column_staircase():
    from mpsflow.monitors import crossing_progress

    # 8 rows of plug flow crossing x = 0 together; counted crossings jump by 8 per
    # column, counts plus progress grow linearly with time
    l0, u, rows = 1.0, 1.0, 8
    base = np.repeat(-np.arange(12) * l0, rows) - 0.3 * l0
    phase = np.ones(base.size, np.int8)
    totals, counted = [], []
    for t in np.linspace(0.0, 3.0, 31):
        x = base + u * t
        kind = np.where(x >= 0.0, FLUID, INFLOW).astype(np.int8)
        crossed = np.count_nonzero(kind == FLUID)
        totals.append(crossed + crossing_progress(x, kind, phase, l0, 100.0)[0])
        counted.append(crossed)
    assert np.allclose(np.diff(totals), rows * u * 0.1 / l0)
    assert np.ptp(np.diff(counted)) == rows  # what counting alone gives


def test_no_free_surface_inside_the_closed_channel(problem1_coarse):
    assert problem1_coarse.scalars["interior_surface_particles_max"] == 0


def test_interface_rises_towards_developed_height(problem1_coarse):
    fields, attrs = problem1_coarse.fields, problem1_coarse.scalars
    h = fields["interface_height"] / 1e-4
    developed = attrs["interface_height_developed"] / 1e-4
    assert h[:2].mean() < developed - 0.01  # it rises from the inlet ...
    assert developed > 0.34  # ... towards 0.363 W
    assert attrs["steady"] == 1


def test_interface_falls_when_inlet_is_high():
    cfg = validate({**COARSE, "h1_inlet": 0.7, "q_ratio": 1.0, "u_mean": 0.01})
    attrs = run_case(cfg, None, progress=False).scalars
    assert attrs["interface_height_exact"] / 1e-4 == pytest.approx(0.5, abs=0.02)
    assert attrs["interface_height_developed"] / 1e-4 < 0.6


def test_buffers_and_kinds_stay_consistent():
    cfg = validate({**COARSE, "h1_inlet": 0.5, "max_steps": 60})
    run = make_run(cfg)
    run.advance(progress=False)
    sim = run.sim
    fluid = sim.kind == FLUID
    assert np.all((sim.x[fluid] >= 0) & (sim.x[fluid] < sim.scene.L))
    assert np.all(sim.x[sim.kind == INFLOW] < 0)
    assert np.all(sim.x[sim.kind == OUTFLOW] >= sim.scene.L)
    assert np.all((sim.y[fluid] > 0) & (sim.y[fluid] < sim.scene.W))


def test_outlet_extension_moves_the_outlet_past_L():
    """outlet_extension = 0.5 W: fluid fills x < L + 8 l0 (W/l0 = 16), the outlet buffer
    starts there, and particles still leave and are accounted for."""
    cfg = validate({**COARSE, "h1_inlet": 0.5, "max_steps": 200, "outlet_extension": 0.5})
    run = make_run(cfg)
    sim, sc = run.sim, run.scene
    assert sc.outlet.x == pytest.approx(sc.L + 8 * sc.l0)
    initial = int(np.count_nonzero(np.isin(sim.kind, (FLUID, INFLOW, OUTFLOW))))
    run.advance(progress=False)
    fluid = sim.kind == FLUID
    assert np.any(sim.x[fluid] > sc.L + 4 * sc.l0)
    assert np.all(sim.x[fluid] < sc.outlet.x)
    assert np.all(sim.x[sim.kind == OUTFLOW] >= sc.outlet.x)
    moving = int(np.count_nonzero(np.isin(sim.kind, (FLUID, INFLOW, OUTFLOW))))
    assert moving - initial == sim.boundary.created - sim.boundary.removed
    assert sim.boundary.removed > 0


def test_particles_conserved_and_outside_walls_every_step():
    """created - removed = change of the particle count after every single step, and no
    fluid particle ever lies inside a wall (y outside (0, W)) or outside the channel."""
    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01,
                    "max_steps": 10**6})
    sim = make_run(cfg).sim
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


def test_time_averaged_interface_is_the_phase_1_area_fraction():
    """The output h(x) is W times the phase-1 share of all particle samples in a bin
    over the window.  Here phase 1 lies on a lattice of columns one l0 apart (one
    particle per row in each l0 bin, always), phase 2 on one 1.45 l0 apart (0 or 1 per
    row and bin): each particle stands for l0^2, so the area fraction of phase 1 is
    known, while the per-step fraction swings with the phase-2 count.  The mean of the
    per-step fractions is then biased high; the ratio of the summed counts is not."""
    from types import SimpleNamespace

    from mpsflow.timescales import steady_window

    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01})
    run = make_run(cfg)
    monitor, sc = run.monitor, run.scene
    l0, W, L = sc.l0, sc.W, sc.L
    rows1 = 5
    # phase 2: 16 rows of 22 particles over the 11 l0 x 32 l0 strip above, each also
    # standing for l0^2 (x spacing 1.45 l0)
    n1, n2, rows2 = int(round(L / l0)), 22, 16
    assert np.isclose((L / n2) * (W - rows1 * l0) / rows2, l0**2)
    y1 = (np.arange(rows1) + 0.5) * l0
    y2 = rows1 * l0 + (np.arange(rows2) + 0.5) * (W - rows1 * l0) / rows2
    x0 = np.concatenate([np.tile(np.arange(n1) * L / n1, rows1),
                         np.tile(np.arange(n2) * L / n2, rows2)])
    y = np.concatenate([np.repeat(y1, n1), np.repeat(y2, n2)])
    phase = np.concatenate([np.ones(rows1 * n1), np.full(rows2 * n2, 2)]).astype(np.int8)
    area_fraction = rows1 * l0 / W  # each row of either phase fills its strip evenly
    # each row advects at its own speed, many spacings per window
    window = steady_window(cfg, sc)
    row = np.concatenate([np.repeat(np.arange(rows1), n1),
                          rows1 + np.repeat(np.arange(rows2), n2)])
    celerity = 41.3 * l0 / window * (0.5 + np.sqrt(2) * row / (rows1 + rows2))
    from mpsflow.boundary import Events
    from mpsflow.monitors import ChannelMonitor

    fake = SimpleNamespace(x=x0.copy(), y=y, u=celerity, phase=phase, t=0.0,
                           kind=np.full(x0.size, FLUID, np.int8), n_star=np.ones(x0.size),
                           surface_mask=np.zeros(x0.size, np.bool_))
    window = steady_window(cfg, sc)
    monitor = ChannelMonitor(sc, window)
    monitor.begin(fake)
    dt, steps = window / 1000, 3000
    per_step = []
    for step in range(steps):
        fake.t = step * dt
        fake.x = (x0 + celerity * fake.t) % L
        monitor.record(fake, Events())
        if step >= steps - 1000:
            ph1 = np.histogram(fake.x[phase == 1], monitor.x_edges)[0]
            per_step.append(ph1 / np.histogram(fake.x, monitor.x_edges)[0])
    h = monitor.averaged()[0] / W
    mean_of_ratios = np.mean(per_step, axis=0)
    assert np.abs(mean_of_ratios - area_fraction).min() > 0.003  # the case discriminates
    assert np.abs(h - area_fraction).max() < 0.001


def test_developed_error_is_measured_where_the_particles_are():
    """Particles in layers 0.3 l0 above the bin centres, each moving at the exact
    velocity of its own height: the method has no error, and the RMSEP must say so.
    Against the exact velocity at the bin centres it would read the profile's slope
    times the offset as error."""
    from types import SimpleNamespace

    from mpsflow.boundary import Events
    from mpsflow.diagnostics import channel_diagnostics
    from mpsflow.timescales import steady_window

    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01})
    run = make_run(cfg)
    monitor, sc = run.monitor, run.scene
    l0, L = sc.l0, sc.L
    cols = int(round(L / l0))
    y = np.repeat((np.arange(sc.rows) + 0.8) * l0, cols)
    x0 = np.tile((np.arange(cols) + 0.5) * l0, sc.rows)
    u = sc.exact.velocity(y)
    phase = np.where(y < sc.exact.interface_height, 1, 2).astype(np.int8)
    fake = SimpleNamespace(x=x0.copy(), y=y, u=u, phase=phase, t=0.0,
                           kind=np.full(x0.size, FLUID, np.int8), n_star=np.ones(x0.size),
                           surface_mask=np.zeros(x0.size, np.bool_),
                           entered=np.zeros(x0.size, np.bool_))
    window = steady_window(cfg, sc)
    monitor.begin(fake)
    for step in range(1200):
        fake.t = step * window / 250
        fake.x = (x0 + u * fake.t) % L
        monitor.record(fake, Events())
    with np.errstate(divide="ignore", invalid="ignore"):  # no particle crosses a plane
        fields, scalars, _ = channel_diagnostics(fake, sc, monitor, valid_from=0.0)
    assert scalars["velocity_rmsep"] < 1e-6
    assert scalars["velocity_rmsep_bin_centre"] > 0.01  # what the bin centres would say
    assert np.allclose(fields["y_sample_mean"][-1], (np.arange(sc.rows) + 0.8) * l0)


def _wall_bin_error(fields):
    """Developed-station error of the bins next to the two plates, in u_max."""
    u = np.asarray(fields["velocity_x"])[-1]
    exact = np.asarray(fields["velocity_x_exact_at_samples"])[-1]
    u_max = np.nanmax(np.asarray(fields["velocity_x_exact"]))
    return (u[0] - exact[0]) / u_max, (u[-1] - exact[-1]) / u_max


def test_wall_slip_is_the_pressure_kick_and_the_consistent_scheme_removes_it(problem1_coarse):
    """The projection's steady viscous balance holds for the prediction u* = u - k, so with
    no-slip on u* (the paper's scheme) every particle ends the step faster by the kick
    k = dt G / rho: the wall layer slips by that much.  The consistent scheme's ghosts put
    no-slip on u."""
    result, fields, attrs = (problem1_coarse.result, problem1_coarse.fields,
                             problem1_coarse.scalars)
    kick = result.dt * attrs["pressure_gradient"] / 1000.0
    u_max = np.nanmax(np.asarray(fields["velocity_x_exact"]))
    slip = kick / u_max  # 0.067 at 16 rows
    assert all(abs(e) < 0.2 * slip for e in _wall_bin_error(fields))
    # the paper's scheme settles slowly at 16 rows, and its wall bins swing by several
    # per cent of u_max from window to window: at the coarse tolerance alone it may stop
    # after 1.5 flow-through times (0.34 of the kick there); three read 0.61
    cfg = validate({**COARSE, "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01,
                    "scheme": "paper", "min_time": 0.06})
    paper_fields = run_case(cfg, None, progress=False).fields
    assert all(0.5 * slip < e < 1.5 * slip for e in _wall_bin_error(paper_fields))


def test_fluid_behind_the_inlet_keeps_the_lattice_density():
    """The pressure source's divergence reads the walls at rest
    (update.divergence_velocities).  Read at the plug they carry upstream of the inlet
    plane, they showed the fluid at the inlet corners a convergence it did not have, and
    the pressure emptied the fluid behind the inlet: 0.93 particles per l0^2 over its
    first 2 l0 at 20 rows, against 0.98 with the walls at rest."""
    cfg = validate({**COARSE, "w_over_l0": 20, "h1_inlet": 0.3, "u1_inlet": 0.01,
                    "u2_inlet": 0.01})
    sim = make_run(cfg).sim
    l0, W = sim.scene.l0, sim.scene.W
    counts = []
    for step in range(400):
        sim.step()
        if step >= 200:
            counts.append(np.count_nonzero((sim.kind == FLUID) & (sim.x < 2 * l0)))
    assert np.mean(counts) * l0 * l0 / (2 * l0 * W) > 0.97
