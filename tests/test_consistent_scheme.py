"""The consistent scheme's parts, each against what it must reproduce."""
import numpy as np
import pytest

from conftest import ROOT
from mpsflow.api import make_run
from mpsflow.config import validate
from mpsflow.kernel import lattice_constants
from mpsflow.neighbors import CellGrid
from mpsflow.operators import divergence
from mpsflow.particles import FLUID
from mpsflow.shifting import (concentration, lattice_concentration, shift_coefficient,
                              shift_particles)


def _block(n=24, l0=1e-6, jitter=0.0, seed=0):
    xs = (np.arange(n) + 0.5) * l0
    x, y = np.meshgrid(xs, xs)
    x, y = x.ravel().copy(), y.ravel().copy()
    if jitter:
        rng = np.random.default_rng(seed)
        x += rng.uniform(-jitter, jitter, x.size) * l0
        y += rng.uniform(-jitter, jitter, y.size) * l0
    return x, y, l0


def _interior(x, y, l0, n, radius=5):
    c = 0.5 * n * l0
    return np.flatnonzero(np.hypot(x - c, y - c) < radius * l0).astype(np.int64)


def test_corrected_divergence_is_exact_for_a_linear_velocity_off_the_lattice():
    """Shear and strain on a block jittered by 0.2 l0: the lattice form misreads du/dy as
    divergence by several per cent of the shear rate; the moment-matrix form is exact."""
    x, y, l0 = _block(jitter=0.2)
    re = 2.0 * l0
    rs, nb = CellGrid(-l0, 26 * l0, -l0, 26 * l0, re + 0.5 * l0, False).build(x, y)
    n0 = lattice_constants(2.0)[0]
    rows = _interior(x, y, l0, 24)
    shear = 1e3
    u = shear * y + 0.3 * shear * x  # du/dx = 0.3 shear, du/dy = shear
    v = -0.3 * shear * y + 0.1 * shear * x  # dv/dy = -0.3 shear: divergence-free
    lattice = divergence(u, v, x, y, rs, nb, re, n0, False, 0.0, rows, False)
    corrected = divergence(u, v, x, y, rs, nb, re, n0, False, 0.0, rows, True)
    assert np.abs(corrected).max() < 1e-9 * shear
    assert np.sqrt(np.mean(lattice**2)) > 0.01 * shear  # the case discriminates


def test_concentration_reads_one_particle_per_l0_squared_on_the_lattice():
    x, y, l0 = _block()
    support = 2.7 * l0
    rs, nb = CellGrid(-l0, 26 * l0, -l0, 26 * l0, support + 0.5 * l0, False).build(x, y)
    rows = _interior(x, y, l0, 24)
    c = concentration(x, y, rows, rs, nb, support, l0, False, 0.0)
    assert np.allclose(c, lattice_concentration(2.7), rtol=1e-12)
    assert lattice_concentration(2.7) == pytest.approx(1.0, abs=0.01)  # W integrates to 1


def _shift(x, y, l0, phase, u=None, n=24):
    support = 2.7 * l0
    rs, nb = CellGrid(-l0, 26 * l0, -l0, 26 * l0, support + 0.5 * l0, False).build(x, y)
    rows = _interior(x, y, l0, n, radius=8)
    kind = np.full(x.size, FLUID, np.int8)
    u = np.zeros(x.size) if u is None else u
    coef = shift_coefficient(support, 0.01, 0.2 * l0 / 0.01)  # Courant 0.2
    return rows, shift_particles(x, y, u, np.zeros(x.size), kind, phase, rows, rs, nb,
                                 support, l0, coef, 1e3, False, 0.0)


def test_shifting_moves_particles_back_towards_the_lattice():
    """A block jittered by 0.15 l0: one shift moves interior particles towards their
    lattice sites (the displacement falls), never by more than 0.1 l0; on the lattice
    itself nothing moves."""
    x0, y0, l0 = _block()
    x, y, _ = _block(jitter=0.15, seed=1)
    phase = np.ones(x.size, np.int8)
    rows, (dx, dy, _, _, _) = _shift(x, y, l0, phase)
    before = np.hypot(x[rows] - x0[rows], y[rows] - y0[rows])
    after = np.hypot(x[rows] + dx - x0[rows], y[rows] + dy - y0[rows])
    assert np.mean(after) < 0.85 * np.mean(before)
    assert np.hypot(dx, dy).max() <= 0.1 * l0 * (1 + 1e-12)
    rows, (dx, dy, _, _, _) = _shift(x0, y0, l0, phase)
    assert np.abs(dx).max() < 1e-12 * l0 and np.abs(dy).max() < 1e-12 * l0


def test_shifting_never_moves_a_particle_across_the_interface():
    """Phase 1 below y = 12 l0, phase 2 above, jittered: particles with a neighbour of the
    other phase shift only along the (flat) interface; the velocity moves with the
    particle to first order (u = shear y gets du = shear dy)."""
    x, y, l0 = _block(jitter=0.15, seed=2)
    phase = np.where(y < 12 * l0, 1, 2).astype(np.int8)
    shear = 100.0
    rows, (dx, dy, du, _, _) = _shift(x, y, l0, phase, u=shear * y)
    near = np.abs(y[rows] - 12 * l0) < 0.8 * l0
    assert near.sum() > 10
    assert np.abs(dy[near]).max() < 0.2 * np.abs(dx[near]).max() + 1e-3 * l0
    far = np.abs(y[rows] - 12 * l0) > 3 * l0
    assert np.abs(dy[far]).max() > 0.01 * l0  # away from it, shifting goes across too
    assert np.allclose(du, shear * dy, rtol=0.05, atol=1e-3 * shear * l0)


def _startup_profile(scheme, steps):
    """Mean u per row of the periodic channel started from rest, at t = T."""
    W, rows, mu = 1e-4, 20, 1e-3
    T = 0.3 * W**2 / (np.pi**2 * mu / 1000.0)
    cfg = validate({"scene": "periodic", "W": W, "w_over_l0": rows, "h1_inlet": 0.5,
                    "u_mean": 0.01, "scheme": scheme, "dt": T / steps, "max_steps": steps,
                    "t_end": 1.0, "steady_tol": 1e-12, "progress_interval": 1e6,
                    "viscous_tol": 1e-12, "pressure_tol": 1e-12, "threads": 2})
    run = make_run(cfg)
    run.advance(progress=False)
    sim = run.sim
    fluid = sim.kind == FLUID
    row = np.floor(sim.y[fluid] / (W / rows)).astype(int)
    return np.bincount(row, weights=sim.u[fluid]) / np.bincount(row)


@pytest.mark.slow
@pytest.mark.parametrize("scheme, low, high", [("consistent", 3.2, 5.0), ("paper", 1.6, 2.6)])
def test_time_order_of_the_viscous_step(scheme, low, high):
    """Start-up of the periodic channel at three time steps: the change from halving dt
    falls fourfold with BDF2 (second order) and twofold with backward Euler."""
    a, b, c = (_startup_profile(scheme, n) for n in (100, 200, 400))
    ratio = np.linalg.norm(a - b) / np.linalg.norm(b - c)
    assert low < ratio < high


def test_mac_reference_matches_the_stream_function_solution():
    """One fluid: the primitive-variable MAC solve and the stream-function solve of the
    same channel give the same interface streamline (measured 6e-6 W at 20 rows)."""
    from mpsflow.reference.stream_function import solve_channel, streamline_height
    from mpsflow.reference.mac import solve

    W = 1e-4
    mac = solve(W, 2 * W, 0.3, 0.01, 0.01, 1e-3, 1e-3, 1000.0, 20)
    psi = solve_channel(W, 2 * W, 0.3, 0.01, 0.01, 1e-6, 20)
    h = np.interp(mac.x_faces, psi.x, streamline_height(psi))
    assert np.abs(mac.interface - h).max() < 2e-5 * W


def test_two_fluid_reference_develops_to_the_exact_height():
    """mu1 = 10 mu2, Q1/Q2 = 0.4185 from h1_in = 0.7: the interface falls to the exact
    developed 0.50025 W, closer on the finer grid."""
    from mpsflow.exact import interface_height
    from mpsflow.reference.mac import solve

    W, U, q, h_in = 1e-4, 0.01, 0.4185, 0.7
    u1, u2 = q / (1 + q) * U / h_in, U / (1 + q) / (1 - h_in)
    exact = interface_height(q, 10.0)
    errors = []
    for rows in (10, 20):
        sol = solve(W, 3 * W, h_in, u1, u2, 1e-2, 1e-3, 1000.0, rows)
        assert sol.interface[0] == pytest.approx(h_in * W)
        errors.append(abs(sol.interface[-1] / W - exact))
    assert errors[1] < 0.002 and errors[1] < errors[0]


def test_mean_pressure_force_interpolation_is_bilinear_and_relaxation_settles():
    """Inside the grid F is read exactly for a bilinear field; a kick held fixed drives F
    to share / (1 - share) of its force (the bound that keeps a singular corner finite)."""
    from mpsflow.pressure_force import RELAXATION, SHARE, MeanPressureForce
    l0, W = 1e-6, 10e-6
    force = MeanPressureForce(20 * l0, W, l0)
    xc = (np.arange(20) + 0.5) * l0
    yc = (np.arange(10) + 0.5) * l0
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    force.field[0] = 3.0 + X / l0 + 2.0 * Y / l0
    force.field[1] = -X * Y / l0**2
    rng = np.random.default_rng(1)
    x = rng.uniform(0.5 * l0, 19.5 * l0, 200)
    y = rng.uniform(0.5 * l0, 9.5 * l0, 200)
    rows = np.arange(200, dtype=np.int64)
    fx, fy = force.at(x, y, rows)
    assert np.allclose(fx, 3.0 + x / l0 + 2.0 * y / l0)
    assert np.allclose(fy, -x * y / l0**2)
    force.field[:] = 0.0
    xs = np.repeat(xc, 10)
    ys = np.tile(yc, 20)
    rows = np.arange(xs.size, dtype=np.int64)
    dt, kick = 1e-4, 2e-3
    for _ in range(int(10 / (RELAXATION * (1 - SHARE)))):
        force.update(xs, ys, rows, np.full(xs.size, kick), np.zeros(xs.size), dt, True)
    expected = SHARE / (1 - SHARE) * 1.5 * kick / dt
    assert np.allclose(force.field[0], expected, rtol=1e-3)
    assert np.allclose(force.field[1], 0.0)


def test_mean_force_share_holds_the_viscous_phase_residual_and_keeps_the_paper_problems():
    """The paper's problems build their mean pressure force with SHARE to the bit (their
    runs are what they were); where the more viscous phase's nu dt / l0^2 is large (mu1 /
    mu2 = 100, either phase the viscous one) the share rises until the residual
    splitting error (1 - s) nu dt / l0^2 is RESIDUAL_LIMIT."""
    import yaml

    from mpsflow.pressure_force import RESIDUAL_LIMIT, SHARE

    def built(path, **keys):
        with open(path) as f:
            cfg = validate({**yaml.safe_load(f), **keys, "progress_interval": 1e6})
        sim = make_run(cfg).sim
        nu = max(cfg["mu1"] / cfg["rho1"], cfg["mu2"] / cfg["rho2"])
        return sim.mean_force.share, nu * sim.dt / sim.scene.l0**2

    for case, keys in (("problem1", {}), ("problem2", {"h1_inlet": 0.3}), ("problem3", {})):
        share, _ = built(ROOT / "config" / "cases" / f"{case}.yaml", **keys)
        assert share == SHARE
    for keys in ({"mu1": 0.1}, {"mu2": 0.1, "mu1": 1e-3}):
        share, diffusion = built(ROOT / "config" / "cases" / "flow_rate.yaml",
                                 u1_inlet=0.01, u2_inlet=0.01, **keys)
        assert diffusion > 300
        assert share > 0.98
        assert (1 - share) * diffusion == pytest.approx(RESIDUAL_LIMIT, rel=1e-12)


@pytest.mark.slow
def test_mean_pressure_force_carries_its_share_of_the_developed_pressure_gradient():
    """In the developed part of a coarse channel the prediction's mean pressure force is
    SHARE of -dp/dx / rho of the exact solution, and has no mean across the channel.
    With the BDF2 weight of the kick wrong (1 instead of 3/2) it reads 0.71 of -dp/dx."""
    from mpsflow.pressure_force import SHARE
    cfg = validate({"scene": "channel", "W": 1e-4, "L": 2e-4, "w_over_l0": 16,
                    "h1_inlet": 0.3, "u1_inlet": 0.01, "u2_inlet": 0.01, "threads": 2,
                    "progress_interval": 1e6})
    run = make_run(cfg)
    for _ in range(800):  # 3.4 flow-through times, 8 relaxation times of the share
        run.sim.step()
    field = run.sim.mean_force.field
    g = run.scene.exact.G / cfg["rho1"]
    developed = slice(int(1.2 * 16), int(1.8 * 16))
    assert field[0, developed].mean() / g == pytest.approx(SHARE, rel=0.05)
    assert abs(field[1, developed].mean() / g) < 0.02


def test_density_term_relaxes_at_one_rate_in_time_below_the_default_step():
    """The consistent scheme's density weight falls with the step below Courant 0.2, so
    gamma / dt (its rate in time) stays the default step's; at that step and above it
    is the scheme's weight to the bit (the default runs are unchanged).  The paper's
    schemes keep their weight at every step."""
    from mpsflow.config import KEYS
    from mpsflow.schemes import SCHEMES
    from mpsflow.timescales import time_step

    consistent = SCHEMES["consistent"]
    l0, velocity = 1.6e-6, 0.01
    default_courant = KEYS["courant"].default
    assert default_courant == consistent.density_weight_courant
    dt0 = time_step({"dt": None, "courant": default_courant, "viscosity": "implicit"},
                    type("Scene", (), {"l0": l0, "reference_velocity": velocity})())
    assert consistent.density_term_weight(dt0, l0, velocity) == consistent.density_weight
    rates = [consistent.density_term_weight(f * dt0, l0, velocity) / (f * dt0)
             for f in (0.01, 0.09, 0.25, 0.5)]
    assert np.allclose(rates, consistent.density_weight / dt0, rtol=1e-12)
    for f in (1.5, 2.0):
        assert consistent.density_term_weight(f * dt0, l0, velocity) == consistent.density_weight
    paper = SCHEMES["paper"]
    assert paper.density_term_weight(0.01 * dt0, l0, velocity) == paper.density_weight
