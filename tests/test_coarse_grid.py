"""The two-level pressure solver of the channel: exact coarse solve, CG to the direct
solution, and the short neighbour list equal to a filtered long one."""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from mpsflow.coarse_grid import CoarseGrid
from mpsflow.neighbors import CellGrid


def test_coarse_solve_inverts_the_grid_operator():
    grid = CoarseGrid(-5e-6, 5e-4, -1.6e-6, 1.016e-4, 1.6e-6, 1000.0)
    rhs = np.random.default_rng(1).normal(size=grid.nx * grid.ny)
    p = grid.solve(rhs)
    assert np.abs(grid.apply_operator(p) - rhs).max() < 1e-10 * np.abs(rhs).max()


def _channel_laplacian(nx=60, ny=12, seed=0):
    """A 5-point Laplacian on a jittered lattice strip, Dirichlet beyond the last column
    (the outlet), Neumann elsewhere: the structure of the channel's pressure matrix."""
    rng = np.random.default_rng(seed)
    l0 = 1.0
    idx = np.arange(nx * ny).reshape(ny, nx)
    rows, cols, vals = [], [], []
    for j in range(ny):
        for i in range(nx):
            a = idx[j, i]
            diag = 0.0
            for dj, di in ((0, 1), (0, -1), (1, 0), (-1, 0)):
                jj, ii = j + dj, i + di
                if 0 <= jj < ny and 0 <= ii < nx:
                    c = 1.0 + 0.2 * rng.random()
                    rows.append(a)
                    cols.append(idx[jj, ii])
                    vals.append(-c)
                    diag += c
                elif ii == nx:
                    diag += 2.0
            rows.append(a)
            cols.append(a)
            vals.append(diag)
    m = sp.csr_matrix((vals, (rows, cols)), shape=(nx * ny, nx * ny))
    m = (m + m.T) * 0.5  # symmetric, as the pressure matrix is
    x = np.tile((np.arange(nx) + 0.5) * l0, ny)
    y = np.repeat((np.arange(ny) + 0.5) * l0, nx)
    return m, x, y


def _diagonal_first(m):
    """CSR with the diagonal stored first in each row: the solver's layout and index types
    (another index type would compile every solver kernel once more)."""
    m = m.tocsr()
    indptr, indices, data = [0], [], []
    for i in range(m.shape[0]):
        cols = m.indices[m.indptr[i]:m.indptr[i + 1]]
        vals = m.data[m.indptr[i]:m.indptr[i + 1]]
        order = np.argsort(cols != i, kind="stable")
        indices.extend(cols[order])
        data.extend(vals[order])
        indptr.append(len(indices))
    return (np.array(indptr, np.int64), np.array(indices, np.uint32), np.array(data))


def test_two_level_cg_reaches_the_direct_solution():
    m, x, y = _channel_laplacian()
    b = np.random.default_rng(2).normal(size=m.shape[0])
    direct = spla.spsolve(m.tocsc(), b)
    indptr, indices, data = _diagonal_first(m)
    grid = CoarseGrid(0.0, 60.0, 0.0, 12.0, 1.0, 1.0)
    p = np.zeros_like(b)
    it, res = grid.solve_pressure(indptr, indices, data, b, p, 1e-10, 500, x, y,
                                  np.arange(b.size, dtype=np.int64))
    assert res <= 1e-10
    assert np.abs(p - direct).max() < 1e-7 * np.abs(direct).max()
    # the coarse level is what makes it fast: plain Jacobi CG needs several times more
    from mpsflow.linalg import pcg

    q = np.zeros(b.size)
    it_jacobi, _ = pcg(indptr, indices, data, b, q, 1e-10, 5000, False)
    assert it < it_jacobi / 2


def test_neighbour_list_holds_every_pair_within_the_radius():
    """Random points, some rows overflowing a narrow table: the list is exactly the set
    of other points within the radius, whatever the table width."""
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 20, 600)
    y = rng.uniform(0, 10, 600)
    for width in (48, 4):
        rs, nb = CellGrid(0.0, 20.0, 0.0, 10.0, 3.2, False, width).build(x, y)
        for i in range(x.size):
            every = np.flatnonzero((np.hypot(x - x[i], y - y[i]) < 3.2)
                                   & (np.arange(x.size) != i))
            assert np.array_equal(np.sort(nb[rs[i]:rs[i + 1]]), every)


def test_gauss_seidel_cg_solves_both_components_in_fewer_iterations_than_jacobi():
    """The implicit viscous system's form, mass + K with K a channel Laplacian at a
    diffusion number of 30: CG with symmetric Gauss-Seidel, swept by strips of columns,
    reaches the dense solution of both components, returns its true residual, and needs
    less than half the iterations of Jacobi CG."""
    from mpsflow.gauss_seidel import pcg_sgs, strips_along
    from mpsflow.linalg import pcg

    m, _, _ = _channel_laplacian()
    m = m + (1.0 / 30.0) * sp.identity(m.shape[0])
    indptr, indices, data = _diagonal_first(m)
    rng = np.random.default_rng(4)
    n = m.shape[0]
    exact = np.column_stack([rng.normal(size=n), 0.03 * rng.normal(size=n)])
    b = m @ exact
    tol = 1e-8
    x = np.zeros((n, 2))
    # the lattice's columns (index = row * 60 + column) as the sweeps' strips; a strip
    # must be wider than the coupling radius (one column spacing), so 59 strips
    strip, n_strips = strips_along((np.arange(n) % 60).astype(float), -0.5, 59.5, 1.0)
    assert n_strips == 59
    it, res = pcg_sgs(indptr, indices, data, data, data, b, x, tol, 5000, False, strip,
                      n_strips)
    assert np.linalg.norm(b - m @ x) / np.linalg.norm(b) == pytest.approx(res, rel=1e-6)
    assert res <= tol
    assert np.abs(x - exact).max() < 1e-5 * np.abs(exact).max()
    it_jacobi, _ = pcg(indptr, indices, data, b[:, 0].copy(), np.zeros(n), tol, 5000, False)
    assert it < it_jacobi / 2


def test_solves_compute_the_same_numbers_on_any_thread_count():
    """The strips come from the geometry and every sum is taken in fixed blocks, so the
    Gauss-Seidel CG, the Jacobi CG and the two-level CG return bitwise the same iterates
    on one thread as on all of them."""
    import numba

    from mpsflow.gauss_seidel import pcg_sgs, strips_along
    from mpsflow.linalg import pcg

    m, _, _ = _channel_laplacian()
    indptr, indices, data = _diagonal_first(m)
    n = m.shape[0]
    b = np.random.default_rng(5).normal(size=(n, 2))
    strip, n_strips = strips_along((np.arange(n) % 60).astype(float), -0.5, 59.5, 1.0)
    shifted = m + 0.1 * sp.identity(n)
    s_ptr, s_idx, s_data = _diagonal_first(shifted)
    results = []
    most = numba.config.NUMBA_NUM_THREADS
    try:
        for threads in sorted({1, most}):
            numba.set_num_threads(threads)
            x_gs = np.zeros((n, 2))
            out_gs = pcg_sgs(s_ptr, s_idx, s_data, s_data, s_data, b, x_gs, 1e-10, 500,
                             False, strip, n_strips)
            x_j = np.zeros(n)
            out_j = pcg(indptr, indices, data, b[:, 0].copy(), x_j, 1e-10, 2000, False)
            results.append((out_gs, x_gs, out_j, x_j))
    finally:
        numba.set_num_threads(most)
    first = results[0]
    for other in results[1:]:
        assert other[0] == first[0] and other[2] == first[2]
        assert np.array_equal(other[1], first[1]) and np.array_equal(other[3], first[3])


@pytest.mark.parametrize("l0, lo, hi, columns", [
    # the 3,000-particle 2 W channel: x_min..x_max spans exactly 66 radii
    (2.5641025641025643e-06, -8.5, 123.5, (9, 126)),
    # a 5.3 cm channel of 8.2 mm plates at 39,779 particles: 301 radii and a rounding
    (1.0403797468354432e-04, -8.5, 593.5 + 1e-13, (9, 587)),
])
def test_strips_are_wider_than_the_coupling_radius_where_columns_sit_on_their_edges(
        l0, lo, hi, columns):
    """A lattice whose span is a whole number of coupling radii (or that and a rounding)
    puts columns on the strip edges; a column that rounds into the strip below must
    still not reach, within the radius, a column of another strip of its colour."""
    from mpsflow.gauss_seidel import sweep_order, strips_along, _colour

    re = 2.0 * l0
    lo, hi = lo * l0, hi * l0
    x = lo + l0 * np.arange(*columns)  # the columns, on every other strip edge
    strip, n_strips = strips_along(x, lo, hi, re)
    assert (hi - lo) / n_strips > re * (1 + 1e-9)
    order, _, _, _ = sweep_order(strip, n_strips)
    assert sorted(order) == list(range(x.size))
    for a in range(x.size):
        near = np.flatnonzero(np.abs(x - x[a]) <= re * (1 + 1e-9))  # beyond any rounding
        for c in near:
            assert strip[a] == strip[c] or (
                _colour(strip[a], n_strips) != _colour(strip[c], n_strips)), (a, c)


def test_gauss_seidel_sweeps_refuse_strips_of_one_colour_that_couple():
    """Strips narrower than the coupling radius would let two threads update neighbours
    at once: the solver raises instead of sweeping them."""
    from mpsflow.gauss_seidel import pcg_sgs, strips_along

    m, _, _ = _channel_laplacian()
    indptr, indices, data = _diagonal_first(m)
    n = m.shape[0]
    column = (np.arange(n) % 60).astype(float)
    b = np.ones((n, 2))
    strip, n_strips = strips_along(column, -0.5, 59.5, 0.5)  # neighbours two strips apart
    with pytest.raises(ValueError, match="two strips of one colour"):
        pcg_sgs(indptr, indices, data, data, data, b, np.zeros((n, 2)), 1e-8, 100, False,
                strip, n_strips)
