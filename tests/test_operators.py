"""MPS operators on a perfect lattice: exact for the fields they must reproduce."""
import numpy as np
import pytest

from mpsflow.kernel import lattice_constants, weight
from mpsflow.neighbors import CellGrid
from mpsflow.operators import divergence, gradient, laplacian, number_density


def lattice(n=21, l0=1e-6):
    xs = (np.arange(n) + 0.5) * l0
    x, y = np.meshgrid(xs, xs)
    return x.ravel().copy(), y.ravel().copy(), l0


@pytest.fixture(params=[2.0, 2.1, 3.1])
def setup(request):
    re_over = request.param
    x, y, l0 = lattice()
    re = re_over * l0
    grid = CellGrid(0.0, 21 * l0, 0.0, 21 * l0, re + 0.45 * l0, False)
    rs, nb = grid.build(x, y)
    n0, lam, _, _ = lattice_constants(re_over)
    centre = np.hypot(x - 10.5 * l0, y - 10.5 * l0)
    interior = np.flatnonzero(centre < 5 * l0).astype(np.int64)
    return dict(x=x, y=y, l0=l0, re=re, rs=rs, nb=nb, n0=n0, lam=lam * l0**2, rows=interior)


def test_weight_function():
    assert weight(1.0, 2.0) == pytest.approx(1.0)
    assert weight(2.0, 2.0) == 0.0
    assert weight(3.0, 2.0) == 0.0


def test_number_density_is_n0_inside(setup):
    s = setup
    n = number_density(s["x"], s["y"], s["rs"], s["nb"], s["re"], False, 0.0)
    assert np.allclose(n[s["rows"]], s["n0"], rtol=1e-13)


def test_laplacian_of_quadratic_is_exact(setup):
    s = setup
    x, y, l0 = s["x"], s["y"], s["l0"]
    f = 3 * (x / l0) ** 2 + 5 * (y / l0) ** 2 + 2 * (x / l0) * (y / l0) + 7 * x / l0 - 1
    lap = laplacian(f, x, y, s["rs"], s["nb"], s["re"], s["n0"], s["lam"], False, 0.0, s["rows"])
    assert np.allclose(lap * l0**2, 16.0, rtol=1e-12)


def test_gradient_of_linear_is_exact(setup):
    s = setup
    x, y, l0 = s["x"], s["y"], s["l0"]
    f = 4.0 * x / l0 - 2.5 * y / l0 + 9.0
    has = np.ones(x.size, np.bool_)
    for use_minimum in (True, False):
        gx, gy = gradient(f, has, x, y, s["rs"], s["nb"], s["re"], s["n0"], False, 0.0,
                          s["rows"], use_minimum)
    # Eq. (2.8)'s f* shifts every difference by f_i - f*_i, whose weighted first
    # moment vanishes on a symmetric lattice: the gradient stays exact.
        assert np.allclose(gx * l0, 4.0, rtol=1e-12)
        assert np.allclose(gy * l0, -2.5, rtol=1e-12)


def test_corrected_gradient_is_exact_off_the_lattice():
    """On a jittered or compressed arrangement the lattice's d/n0 misreads a linear field
    (by several per cent); the moment-matrix form is exact, and on the lattice both agree."""
    rng = np.random.default_rng(3)
    l0 = 1e-6
    for jitter, squeeze in ((0.2, 1.0), (0.0, 0.96)):
        x, y, _ = lattice()
        y = y * squeeze
        x = x + rng.uniform(-jitter, jitter, x.size) * l0
        y = y + rng.uniform(-jitter, jitter, y.size) * l0
        re = 2.0 * l0
        rs, nb = CellGrid(-l0, 22 * l0, -l0, 22 * l0, re + 0.5 * l0, False).build(x, y)
        n0 = lattice_constants(2.0)[0]
        rows = np.flatnonzero(np.hypot(x - 10.5 * l0, y - 10.5 * l0) < 5 * l0).astype(np.int64)
        f = 4.0 * x / l0 - 2.5 * y / l0 + 9.0
        has = np.ones(x.size, np.bool_)
        gx, gy = gradient(f, has, x, y, rs, nb, re, n0, False, 0.0, rows, False, True)
        assert np.allclose(gx * l0, 4.0, rtol=1e-10) and np.allclose(gy * l0, -2.5, rtol=1e-10)
        gx_lattice, _ = gradient(f, has, x, y, rs, nb, re, n0, False, 0.0, rows, False, False)
        assert np.abs(gx_lattice * l0 / 4.0 - 1.0).max() > 0.02
    x, y, _ = lattice()
    rs, nb = CellGrid(-l0, 22 * l0, -l0, 22 * l0, 2.5 * l0, False).build(x, y)
    rows = np.flatnonzero(np.hypot(x - 10.5 * l0, y - 10.5 * l0) < 5 * l0).astype(np.int64)
    f = np.sin(x / (3 * l0)) * y / l0
    a = gradient(f, has, x, y, rs, nb, 2.0 * l0, n0, False, 0.0, rows, True, True)
    b = gradient(f, has, x, y, rs, nb, 2.0 * l0, n0, False, 0.0, rows, True, False)
    assert np.allclose(a, b, rtol=1e-10, atol=1e-12 * np.abs(b).max())


def test_divergence_of_linear_field(setup):
    s = setup
    x, y, l0 = s["x"], s["y"], s["l0"]
    u = 2.0 * x / l0 + y / l0
    v = 3.0 * y / l0 - x / l0
    d = divergence(u, v, x, y, s["rs"], s["nb"], s["re"], s["n0"], False, 0.0, s["rows"])
    assert np.allclose(d * l0, 5.0, rtol=1e-12)


def test_neighbour_list_matches_brute_force():
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 20, 400)
    y = rng.uniform(0, 10, 400)
    radius = 2.5
    for periodic in (False, True):
        grid = CellGrid(0.0, 20.0, 0.0, 10.0, radius, periodic)
        rs, nb = grid.build(x, y)
        for i in range(0, 400, 37):
            dx = x - x[i]
            if periodic:
                dx = (dx + 10.0) % 20.0 - 10.0
            r = np.hypot(dx, y - y[i])
            expected = set(np.flatnonzero((r < radius) & (np.arange(400) != i)))
            assert set(nb[rs[i]:rs[i + 1]]) == expected


def test_matrices_have_no_unset_entries_for_coincident_or_edge_pairs():
    """A pair at r = re (after rounding) or two coincident particles have w = 0: the
    counting and filling passes of the matrix kernels must agree on them (they did not,
    which left uninitialised column indices and crashed the pressure solve)."""
    from mpsflow.neighbors import CellGrid
    from mpsflow.particles import FLUID
    from mpsflow.pressure import poisson_matrix
    from mpsflow.viscosity import viscous_operator

    re = 2.0e-6
    x = np.array([5e-6, 5e-6, 5e-6 + re, 5e-6 + np.nextafter(re, 0), 6e-6])
    y = np.full(x.size, 5e-6)
    n = x.size
    grid = CellGrid(0.0, 2e-5, 0.0, 2e-5, re * 1.25, False)
    row_start, nbrs = grid.build(x, y)
    idx = np.arange(n, dtype=np.int64)
    ptr, ind, data = poisson_matrix(x, y, np.ones(n), idx, idx, np.zeros(n, np.bool_),
                                    row_start, nbrs, re, 1.0, 1.0, False, 0.0)
    assert ind.min() >= 0 and ind.max() < n and np.isfinite(data).all()
    for a in range(n):  # M = -Laplacian: each row sums to zero
        assert abs(data[ptr[a]:ptr[a + 1]].sum()) <= 1e-9 * abs(data[ptr[a]])
    kind = np.full(n, FLUID, np.int8)
    ptr, ind, data, _, _ = viscous_operator(x, y, np.zeros(n), np.zeros(n), kind, np.ones(n),
                                            idx, idx, row_start, nbrs, re, 1.0, 1.0, 1.0,
                                            1e-6, False, 0.0, False, np.zeros(n), -np.inf,
                                            np.zeros(n))
    assert ind.min() >= 0 and ind.max() < n and np.isfinite(data).all()


def test_free_surface_found_and_interior_left_alone():
    """Eq. (2.19) with the centroid check on a block jittered by 0.2 l0 with a free top: every
    top-row particle below beta n0 is marked, no interior particle is."""
    from mpsflow.pressure import surface_particles

    rng = np.random.default_rng(0)
    X, Y = np.meshgrid(np.arange(40) + 0.5, np.arange(20) + 0.5)
    x = X.ravel() + rng.uniform(-0.2, 0.2, X.size)
    y = Y.ravel() + rng.uniform(-0.2, 0.2, X.size)
    re = 2.0
    n0 = lattice_constants(re)[0]
    rs, nb = CellGrid(0.0, 40.0, -5.0, 25.0, re + 0.5, False).build(x, y)
    n = number_density(x, y, rs, nb, re, False, 0.0)
    marked = surface_particles(n, np.ones(x.size, np.bool_), 0.95, n0, x, y, rs, nb, re,
                               1.0, False, 0.0)
    away_from_sides = (X.ravel() > 3) & (X.ravel() < 37)
    top = away_from_sides & (Y.ravel() == 19.5)
    interior = away_from_sides & (Y.ravel() > 3) & (Y.ravel() < 16)
    assert np.all(marked[top & (n < 0.95 * n0)])
    assert top.sum() - np.count_nonzero(n[top] < 0.95 * n0) <= 3  # beta itself misses few
    assert not marked[interior].any()
    assert np.count_nonzero(n[interior] < 0.95 * n0) > 10  # interior voids were there


def _viscous_rows(x, y, l0, re_over, local_norm):
    """K of the viscous operator (all particles fluid, mu = 1) and the interior rows."""
    from mpsflow.particles import FLUID
    from mpsflow.viscosity import viscous_operator

    n = x.size
    re = re_over * l0
    span = x.max() + l0
    grid = CellGrid(-l0, span + l0, -l0, span + l0, re + 0.5 * l0, False)
    rs, nb = grid.build(x, y)
    n0, lam, _, _ = lattice_constants(re_over)
    idx = np.arange(n, dtype=np.int64)
    ptr, ind, data, _, _ = viscous_operator(
        x, y, np.zeros(n), np.zeros(n), np.full(n, FLUID, np.int8), np.ones(n), idx, idx,
        rs, nb, re, n0, lam * l0**2, 1e3 * span, l0, False, 0.0, local_norm, np.zeros(n),
        -np.inf, np.zeros(n))
    centre = 0.5 * (x.max() + x.min())
    interior = np.flatnonzero(np.hypot(x - centre, y - centre) < 5 * l0)
    return ptr, ind, data, interior


@pytest.mark.parametrize("re_over", [2.7, 3.1])
def test_local_laplacian_normalisation(re_over):
    """On a lattice the local normalisation changes nothing; on a jittered block its
    Laplacian of r^2 (exactly 2d) errs by less than half as much as with the lattice's
    n0 lambda (measured 1.5 % against 4.1 % rms at 2.7 l0; what remains comes from the mean
    of two particles' S that keeps K symmetric)."""
    x, y, l0 = lattice(25)
    lat = _viscous_rows(x, y, l0, re_over, False)
    loc = _viscous_rows(x, y, l0, re_over, True)
    rows = lat[3]
    for a in rows:
        s = slice(lat[0][a], lat[0][a + 1])
        assert np.allclose(loc[2][s], lat[2][s], rtol=1e-12)
    rng = np.random.default_rng(3)
    xj = x + rng.uniform(-0.25, 0.25, x.size) * l0
    yj = y + rng.uniform(-0.25, 0.25, y.size) * l0
    errors = {}
    for local_norm in (False, True):
        ptr, ind, data, rows = _viscous_rows(xj, yj, l0, re_over, local_norm)
        err = []
        for a in rows:  # -(K f)_a for f = |r - r_a|^2 is the Laplacian of f at r_a
            s = slice(ptr[a], ptr[a + 1])
            f = (xj[ind[s]] - xj[a]) ** 2 + (yj[ind[s]] - yj[a]) ** 2
            err.append(-(data[s] * f).sum() - 4.0)
        errors[local_norm] = np.sqrt(np.mean(np.square(err))) / 4.0
    assert errors[True] < 0.5 * errors[False]
    assert errors[False] > 0.01  # the jitter is enough to show the lattice constant's error


@pytest.mark.parametrize("offset", [0.5, 0.3])
def test_inlet_buffer_imposes_the_plug_on_the_inlet_plane(offset):
    """Next to the inlet buffer the viscous operator sees the plug mirrored about x = 0:
    a field linear in x through the plug velocity at x = 0 is harmonic, so (K u - k)
    vanishes on the rows that reach into the buffer, for phases of the buffer lattice
    against the plane where no mirror factor is capped.  With the buffer at its own velocity (the plug on the buffer
    particles) those rows read a x_j summed over their buffer neighbours instead."""
    from mpsflow.particles import FLUID, INFLOW
    from mpsflow.viscosity import viscous_operator

    l0, re = 1e-6, 2.0e-6
    cols = np.arange(-6, 10) + offset  # buffer columns at x < 0, fluid at x > 0
    X, Y = np.meshgrid(cols * l0, (np.arange(15) + 0.5) * l0)
    x, y = X.ravel().copy(), Y.ravel().copy()
    kind = np.where(x < 0, INFLOW, FLUID).astype(np.int8)
    U, slope = 0.01, 300.0  # m/s, 1/s
    u = np.where(kind == FLUID, U + slope * x, U)
    fluid = np.flatnonzero(kind == FLUID).astype(np.int64)
    index = np.full(x.size, -1, np.int64)
    index[fluid] = np.arange(fluid.size)
    rs, nb = CellGrid(-7 * l0, 11 * l0, -l0, 16 * l0, re + 0.5 * l0, False).build(x, y)
    n0, lam, _, _ = lattice_constants(2.0)
    ptr, ind, data, kx, _ = viscous_operator(
        x, y, u, np.zeros(x.size), kind, np.ones(x.size), index, fluid, rs, nb, re, n0,
        lam * l0**2, 1.0, l0, False, 0.0, True, np.zeros(x.size), 0.0, np.zeros(fluid.size))
    ku = np.array([(data[ptr[a]:ptr[a + 1]] * u[fluid][ind[ptr[a]:ptr[a + 1]]]).sum()
                   for a in range(fluid.size)])
    xf, yf = x[fluid], y[fluid]
    rows = (xf < re) & (yf > 3 * l0) & (yf < 12 * l0)  # reach into the buffer, not the edges
    scale = np.abs(kx[rows]).max()  # the buffer's own term, c (1 + g) U
    assert rows.sum() >= 8 and scale > 0
    assert np.abs(ku[rows] - kx[rows]).max() <= 1e-9 * scale


def _stress_rows(x, y, l0, mu, mu_min):
    """The Newtonian stress operator's blocks (all particles fluid, no walls)."""
    from mpsflow.particles import FLUID
    from mpsflow.viscosity import stress_operator

    n = x.size
    re = 2.0 * l0
    span = x.max() + l0
    rs, nb = CellGrid(-l0, span + l0, -l0, span + l0, re + 0.5 * l0, False).build(x, y)
    idx = np.arange(n, dtype=np.int64)
    return stress_operator(x, y, np.zeros(n), np.zeros(n), np.full(n, FLUID, np.int8), mu,
                           idx, idx, rs, nb, re, 1e3 * span, l0, False, 0.0, np.zeros(n),
                           -np.inf, np.zeros(n), mu_min)


def test_newtonian_stress_is_the_laplacian_for_one_viscosity():
    """Where mu is uniform the stress operator's blocks are the local Laplacian's c_ij I."""
    x, y, l0 = lattice(25)
    rng = np.random.default_rng(5)
    x = x + rng.uniform(-0.2, 0.2, x.size) * l0
    y = y + rng.uniform(-0.2, 0.2, y.size) * l0
    ptr, ind, data, _ = _viscous_rows(x, y, l0, 2.0, True)
    sptr, sind, bxx, bxy, byy, _, _ = _stress_rows(x, y, l0, np.ones(x.size), 1.0)
    assert np.array_equal(ptr, sptr) and np.array_equal(ind, sind)
    assert np.allclose(bxx, data, rtol=1e-12) and np.allclose(byy, data, rtol=1e-12)
    assert np.abs(bxy).max() <= 1e-12 * np.abs(data).max()


def _block_force(ptr, ind, bxx, bxy, byy, u, v):
    """-(K u) of the block operator: the viscous force on each particle."""
    fx = np.array([-(bxx[ptr[a]:ptr[a + 1]] * u[ind[ptr[a]:ptr[a + 1]]]
                     + bxy[ptr[a]:ptr[a + 1]] * v[ind[ptr[a]:ptr[a + 1]]]).sum()
                   for a in range(u.size)])
    fy = np.array([-(bxy[ptr[a]:ptr[a + 1]] * u[ind[ptr[a]:ptr[a + 1]]]
                     + byy[ptr[a]:ptr[a + 1]] * v[ind[ptr[a]:ptr[a + 1]]]).sum()
                   for a in range(u.size)])
    return fx, fy


def test_newtonian_stress_carries_the_transpose_stress_across_a_viscosity_jump():
    """v = g x across a flat interface, mu1 below and mu2 above: the Newtonian stress
    pulls the fluid along x with a force (mu2 - mu1) g per unit length of interface,
    from d/dy (mu dv/dx); the Laplacian form has none (u = 0).  On the lattice the sum
    over a block across the interface is exact to rounding with the shear normalisation
    (with the isotropic 2 (d + 2) / S it would read 9 % low), and simple shear u = gamma y
    is balanced: no net force on the block's interior particles away from the jump."""
    x, y, l0 = lattice(31)
    mid = 15.5 * l0
    mu1, mu2, g = 10.0, 1.0, 1e4
    mu = np.where(y < mid, mu1, mu2)
    ptr, ind, bxx, bxy, byy, _, _ = _stress_rows(x, y, l0, mu, min(mu1, mu2))
    u, v = np.zeros(x.size), g * x
    force_x, _ = _block_force(ptr, ind, bxx, bxy, byy, u, v)
    block = (np.abs(x - 15.5 * l0) < 5 * l0) & (np.abs(y - mid) < 6 * l0)
    width = 9 * l0  # columns 11-19
    total = force_x[block].sum() * l0**2
    assert total == pytest.approx((mu2 - mu1) * g * width, rel=1e-9)
    # the force sits at the jump: the rows two and more away from it feel none
    far = block & (np.abs(y - mid) > 2.5 * l0)
    assert np.abs(force_x[far]).max() <= 1e-9 * abs(mu2 - mu1) * g / l0
    # simple shear, continuous stress: u = gamma y below, mu1 / mu2 gamma (y - mid) above
    gamma = 1e4
    u = np.where(y < mid, gamma * (y - mid), mu1 / mu2 * gamma * (y - mid))
    fx, _ = _block_force(ptr, ind, bxx, bxy, byy, u, np.zeros(x.size))
    assert np.abs(fx[far]).max() <= 1e-9 * mu1 * gamma / l0


def test_newtonian_stress_reads_the_normal_stress_jump_of_an_extension():
    """u = e x, v = -e y across a flat jump from mu1 to mu2: the normal stress 2 mu dv/dy
    jumps by -2 (mu2 - mu1) e, the force per unit length of interface, and the
    interior rows feel none.  The e e^T part reads normal stresses through the fourth
    moments of the neighbourhood, which the square lattice does not hold isotropically
    (sum w r^2 e_x^4 = 2.83 against 3 sum w r^2 e_x^2 e_y^2 = 2.49 at re = 2 l0): without
    the isotropy factor the force read 1.207 times the jump, with it 1.0019."""
    x, y, l0 = lattice(31)
    mid = 15.5 * l0
    mu1, mu2, e = 0.1, 1.0, 1e4
    mu = np.where(y < mid, mu1, mu2)
    ptr, ind, bxx, bxy, byy, _, _ = _stress_rows(x, y, l0, mu, min(mu1, mu2))
    fx, fy = _block_force(ptr, ind, bxx, bxy, byy, e * x, -e * y)
    block = (np.abs(x - 15.5 * l0) < 5 * l0) & (np.abs(y - mid) < 6 * l0)
    width = 9 * l0  # columns 11-19
    jump = -2 * (mu2 - mu1) * e * width
    assert fy[block].sum() * l0**2 == pytest.approx(jump, rel=3e-3)
    assert np.abs(fx[block]).max() <= 1e-9 * (mu2 - mu1) * e / l0
    far = block & (np.abs(y - mid) > 2.5 * l0)
    assert np.abs(fy[far]).max() <= 1e-9 * (mu2 - mu1) * e / l0


def test_isotropy_factor_removes_the_fourth_harmonic():
    """Each particle's own factor phi_i takes the fourth angular harmonic out of the
    weights m_j phi_i(t_j) (m_j = w_ij r_ij^2): on the lattice it is 1 - 0.093 cos 4t
    (re = 2 l0), and the fourth moments become those of an isotropic neighbourhood,
    sum w r^2 phi e_x^4 = 3 sum w r^2 phi e_x^2 e_y^2, to 0.2 %; on a jittered lattice the
    damped, capped solve removes most of each particle's harmonic and keeps phi within
    0.7-1.3."""
    from mpsflow.isotropy import (fourth_harmonics, isotropy_coefficients, isotropy_factor,
                                  lattice_isotropy, shear_moments)

    _, _, offsets, weights = lattice_constants(2.0)
    coef = lattice_isotropy(offsets, weights)
    assert coef[0] == pytest.approx(-0.0929, abs=1e-4) and abs(coef[1]) < 1e-12
    off = np.array(offsets, dtype=float)
    e = off / np.hypot(off[:, 0], off[:, 1])[:, None]
    mphi = weights * (off ** 2).sum(1) * np.array([isotropy_factor(coef, a, b) for a, b in e])
    fourth, mixed = (mphi * e[:, 0] ** 4).sum(), (mphi * e[:, 0] ** 2 * e[:, 1] ** 2).sum()
    assert fourth == pytest.approx(3 * mixed, rel=2e-3)
    x, y, l0 = lattice(15)
    rng = np.random.default_rng(11)
    x = x + rng.uniform(-0.12, 0.12, x.size) * l0
    y = y + rng.uniform(-0.12, 0.12, y.size) * l0
    re = 2.0 * l0
    rs, nb = CellGrid(-l0, 16 * l0, -l0, 16 * l0, re + 0.5 * l0, False).build(x, y)
    _, iso = shear_moments(x, y, np.arange(x.size, dtype=np.int64), rs, nb, re, False, 0.0)
    interior = np.flatnonzero((np.abs(x - 7.5 * l0) < 4 * l0) & (np.abs(y - 7.5 * l0) < 4 * l0))
    before, after, lowest = [], [], np.inf
    for i in interior:
        js = nb[rs[i]:rs[i + 1]]
        dx, dy = x[js] - x[i], y[js] - y[i]
        r = np.hypot(dx, dy)
        m = np.array([weight(rr, re) for rr in r]) * r * r
        h = np.array([fourth_harmonics(a, b) for a, b in zip(dx / r, dy / r)])
        phi = np.array([isotropy_factor(iso[i], a, b) for a, b in zip(dx / r, dy / r)])
        before.append(np.abs(m @ h).max() / m.sum())
        after.append(np.abs((m * phi) @ h).max() / m.sum())
        lowest = min(lowest, phi[m > 0].min())
        g, hs = (m[:, None] * h).T @ h, m @ h
        assert np.allclose(isotropy_coefficients(g[0, 0], g[0, 1], g[1, 1], hs[0], hs[1],
                                                 m.sum()), iso[i])
    assert np.median(after) < 0.5 * np.median(before)
    assert lowest >= 0.7 - 1e-12  # |c| <= ISOTROPY_MAX


def test_coupled_solve_matches_a_dense_solve():
    """The implicit system of the Newtonian stress (mass + K, u and v coupled across a
    viscosity jump of 100 on a jittered block) solved by CG with block symmetric Gauss-Seidel
    equals numpy's dense solve, and K is symmetric."""
    from mpsflow.gauss_seidel import pcg_sgs, strips_along

    x, y, l0 = lattice(15)
    rng = np.random.default_rng(7)
    x = x + rng.uniform(-0.2, 0.2, x.size) * l0
    y = y + rng.uniform(-0.2, 0.2, y.size) * l0
    mu = np.where(y < 7.5 * l0, 100.0, 1.0)
    n = x.size
    from mpsflow.particles import FLUID
    from mpsflow.viscosity import stress_operator

    re = 2.0 * l0
    rs, nb = CellGrid(-l0, 16 * l0, -l0, 16 * l0, re + 0.5 * l0, False).build(x, y)
    idx = np.arange(n, dtype=np.int64)
    mass = np.full(n, 1e3 / 1e-6)
    ptr, ind, bxx, bxy, byy, _, _ = stress_operator(
        x, y, np.zeros(n), np.zeros(n), np.full(n, FLUID, np.int8), mu, idx, idx, rs, nb, re,
        1e3, l0, False, 0.0, np.zeros(n), -np.inf, mass, 1.0)
    A = np.zeros((2 * n, 2 * n))
    for a in range(n):
        for k in range(ptr[a], ptr[a + 1]):
            b = ind[k]
            A[2 * a, 2 * b] += bxx[k]
            A[2 * a, 2 * b + 1] += bxy[k]
            A[2 * a + 1, 2 * b] += bxy[k]
            A[2 * a + 1, 2 * b + 1] += byy[k]
    assert np.allclose(A, A.T, rtol=0, atol=1e-9 * np.abs(A).max())
    assert np.abs(A[0::2, 1::2]).max() > 1e-3 * np.abs(A).max()  # u and v are coupled
    rhs = rng.normal(size=(n, 2))
    sol = np.zeros((n, 2))
    strip, n_strips = strips_along(x, -l0, 16 * l0, re)
    assert n_strips > 3  # the sweeps run strips of one colour at once
    it, res = pcg_sgs(ptr, ind, bxx, bxy, byy, rhs, sol, 1e-10, 1000, True, strip, n_strips)
    assert res <= 1e-10 and it < 1000
    assert np.allclose(sol.ravel(), np.linalg.solve(A, rhs.ravel()), rtol=1e-7, atol=0)
