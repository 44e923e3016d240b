"""Two-level preconditioner for the pressure equation of a long channel.

With the Dirichlet condition only at the outlet, the slowest modes of the pressure
matrix span the whole channel length and Jacobi-preconditioned CG needs hundreds of
iterations a step (measured: about 500 at 2e4 particles).  Those modes are
smooth, so a coarse Cartesian grid represents them: the residual is summed over the
particles in each grid cell (restriction P^T), a 5-point Poisson problem on the grid is
solved exactly (a cosine transform across, tridiagonal solves along), and the correction
is injected back to the particles (P).  Wrapped in damped-Jacobi smoothing before and after, it is a
symmetric V-cycle of two levels, used as the preconditioner of CG.

The grid operator is the piecewise-constant Galerkin product P^T A P of a continuum
Laplacian: each cell holds hx hy / l0^2 particles, so
    (A_c p)_c = (1 / (rho l0^2)) [hy/hx (2p_c - p_E - p_W) + hx/hy (2p_c - p_N - p_S)],
with Neumann faces at the walls and the upstream end and a Dirichlet face at x = L.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .linalg import REDUCTION_BLOCKS, ordered_sum, reduction_block, row_dot, spmv, vdot

SMOOTHING_WEIGHT = 2.0 / 3.0


@njit(parallel=True, cache=True)
def cell_of(x, y, rows, x0, y0, hx, hy, nx, ny):
    out = np.empty(rows.size, np.int64)
    for a in prange(rows.size):
        i = rows[a]
        cx = min(max(int((x[i] - x0) / hx), 0), nx - 1)
        cy = min(max(int((y[i] - y0) / hy), 0), ny - 1)
        out[a] = cy * nx + cx
    return out


@njit(cache=True)
def _restrict(r, cells, ncells):
    out = np.zeros(ncells)
    for a in range(r.size):
        out[cells[a]] += r[a]
    return out


@njit(parallel=True, cache=True)
def _residual(indptr, indices, data, r, z, out_r):
    """out_r = r - A z."""
    for i in prange(r.size):
        out_r[i] = r[i] - row_dot(indptr, indices, data, z, i)


@njit(parallel=True, cache=True)
def _jacobi_residual(indptr, indices, data, inv_diag, r, z, omega, out_r):
    """out_r = r - A z, then z += omega D^-1 out_r (in place)."""
    n = r.size
    for i in prange(n):
        out_r[i] = r[i] - row_dot(indptr, indices, data, z, i)
    for i in prange(n):
        z[i] += omega * inv_diag[i] * out_r[i]


class CoarseGrid:
    """The coarse Poisson problem, solved exactly by a transform across the channel and
    tridiagonal solves along it.

    Neumann faces at both walls (y) and at the upstream end, a Dirichlet face at x = L:
    the eigenvectors across are the DCT-II modes, and for each of them the problem along
    the channel is tridiagonal; its LU factors are computed once.  All of it runs inside
    the numba CG loop (`pcg_two_level`): no Python call per iteration.
    """

    def __init__(self, x_lo, x_hi, y_lo, y_hi, l0, rho_ref, spacing=2.0):
        self.nx = nx = max(2, int(np.ceil((x_hi - x_lo) / (spacing * l0))))
        self.ny = ny = max(2, int(np.ceil((y_hi - y_lo) / (spacing * l0))))
        self.hx = (x_hi - x_lo) / nx
        self.hy = (y_hi - y_lo) / ny
        self.x0, self.y0 = x_lo, y_lo
        self.ax, self.ay = ax, ay = self.hy / self.hx, self.hx / self.hy
        self.scale = scale = 1.0 / (rho_ref * l0**2)
        # orthonormal DCT-II basis across: modes[c, m] = value of mode m in cell row c
        c = np.arange(ny)
        modes = np.cos(np.pi * (c[:, None] + 0.5) * c[None, :] / ny)
        modes /= np.linalg.norm(modes, axis=0)
        self.modes = np.ascontiguousarray(modes)
        ky = 2 - 2 * np.cos(np.pi * c / ny)
        # along: ax (2 p_c - p_W - p_E) with a Neumann ghost upstream (p_W = p_c) and a
        # Dirichlet ghost at the outlet (p_E = -p_c); per mode a shift ay ky[m]
        diag = np.full((ny, nx), 2.0 * ax) + ay * ky[:, None]
        diag[:, 0] -= ax
        diag[:, -1] += ax
        self.off = -ax * scale
        self.pivot, self.lower = _tridiagonal_factors(diag * scale, self.off)

    def solve(self, rhs_cells):
        """Exact solution of A_c p = rhs on the grid (cells numbered row by row in y)."""
        return coarse_solve(np.ascontiguousarray(rhs_cells, dtype=float), self.modes,
                            self.pivot, self.lower, self.off)

    def apply_operator(self, p):
        """A_c p by the 5-point stencil with its ghost cells (the tests check solve)."""
        g = p.reshape(self.ny, self.nx)
        ext = np.pad(g, 1, mode="edge")  # Neumann ghosts everywhere ...
        ext[1:-1, -1] = -g[:, -1]  # ... but a Dirichlet face at the outlet
        lap = (self.ax * (2 * g - ext[1:-1, :-2] - ext[1:-1, 2:])
               + self.ay * (2 * g - ext[:-2, 1:-1] - ext[2:, 1:-1]))
        return lap.ravel() * self.scale

    def cells(self, x, y, unknown_rows):
        return cell_of(x, y, unknown_rows, self.x0, self.y0, self.hx, self.hy,
                       self.nx, self.ny)

    def solve_pressure(self, indptr, indices, data, b, x, tol, maxiter, px, py,
                       unknown_rows):
        """CG on M p = b preconditioned by the two-level cycle; x (the guess) in place.
        Returns (iterations, relative residual)."""
        return pcg_two_level(indptr, indices, data, b, x, tol, maxiter,
                             self.cells(px, py, unknown_rows), self.modes, self.pivot,
                             self.lower, self.off, SMOOTHING_WEIGHT)


def _tridiagonal_factors(diag, off):
    """Thomas-algorithm factors of the symmetric tridiagonal rows (diag[m], off)."""
    nx = diag.shape[1]
    pivot = np.empty_like(diag)
    lower = np.empty_like(diag)
    pivot[:, 0] = diag[:, 0]
    lower[:, 0] = 0.0
    for k in range(1, nx):
        lower[:, k] = off / pivot[:, k - 1]
        pivot[:, k] = diag[:, k] - lower[:, k] * off
    return pivot, lower


@njit(parallel=True, cache=True)
def coarse_solve(rhs, modes, pivot, lower, off):
    """Transform across (modes^T), one tridiagonal solve per mode along, transform back.

    Each mode (and each cell row of the back transform) is its own loop iteration, so
    the work splits across threads without shared writes."""
    ny, nx = pivot.shape
    f = rhs.reshape(ny, nx)
    g = np.zeros((ny, nx))
    for m in prange(ny):  # g[m] = sum_c modes[c, m] f[c], then the solve along
        for c in range(ny):
            w = modes[c, m]
            for k in range(nx):
                g[m, k] += w * f[c, k]
        for k in range(1, nx):  # forward elimination
            g[m, k] -= lower[m, k] * g[m, k - 1]
        g[m, nx - 1] /= pivot[m, nx - 1]
        for k in range(nx - 2, -1, -1):  # back substitution
            g[m, k] = (g[m, k] - off * g[m, k + 1]) / pivot[m, k]
    out = np.zeros((ny, nx))
    for c in prange(ny):
        for m in range(ny):
            w = modes[c, m]
            for k in range(nx):
                out[c, k] += w * g[m, k]
    return out.ravel()


@njit(cache=True)
def _apply_two_level(indptr, indices, data, inv_diag, r, z, scratch, cells, ncells, modes,
                     pivot, lower, off, omega):
    """z = M^-1 r: damped Jacobi, exact coarse correction, damped Jacobi (symmetric)."""
    _scaled(r, inv_diag, omega, z)
    _residual(indptr, indices, data, r, z, scratch)
    correction = coarse_solve(_restrict(scratch, cells, ncells), modes, pivot, lower, off)
    _prolong(correction, cells, z)
    _jacobi_residual(indptr, indices, data, inv_diag, r, z, omega, scratch)


@njit(parallel=True, cache=True)
def _scaled(r, inv_diag, omega, out):
    for i in prange(r.size):
        out[i] = omega * inv_diag[i] * r[i]


@njit(parallel=True, cache=True)
def _prolong(correction, cells, z):
    for a in prange(z.size):
        z[a] += correction[cells[a]]


@njit(cache=True)
def pcg_two_level(indptr, indices, data, b, x, tol, maxiter, cells, modes, pivot, lower,
                  off, omega):
    """CG preconditioned by the two-level cycle, all in numba; x in place.

    Dot products go through numba, not BLAS: OpenBLAS threads left spinning after a
    call were measured to slow the numba kernels on the same two cores threefold.
    """
    n = b.size
    ncells = pivot.size
    inv_diag = np.empty(n)
    for i in range(n):
        inv_diag[i] = 1.0 / data[indptr[i]]  # the diagonal is stored first in each row
    r = np.empty(n)
    _residual(indptr, indices, data, b, x, r)
    bnorm = max(np.sqrt(vdot(b, b)), 1e-300)
    res = np.sqrt(vdot(r, r)) / bnorm
    if res <= tol:
        return 0, res
    z = np.empty(n)
    scratch = np.empty(n)
    _apply_two_level(indptr, indices, data, inv_diag, r, z, scratch, cells, ncells, modes,
                     pivot, lower, off, omega)
    p = z.copy()
    rz = vdot(r, z)
    q = np.empty(n)
    it = 0
    while it < maxiter and res > tol:
        spmv(indptr, indices, data, p, q)
        alpha = rz / vdot(p, q)
        rr = _axpy_pair(x, r, p, q, alpha)
        it += 1
        res = np.sqrt(rr) / bnorm
        if res <= tol:
            break
        _apply_two_level(indptr, indices, data, inv_diag, r, z, scratch, cells, ncells,
                         modes, pivot, lower, off, omega)
        rz_new = vdot(r, z)
        _direction1(p, z, rz_new / rz)
        rz = rz_new
    return it, res


@njit(parallel=True, cache=True)
def _axpy_pair(x, r, p, q, alpha):
    """x += alpha p, r -= alpha q; returns r . r (in fixed blocks: linalg's module)."""
    n = x.size
    parts = np.empty(REDUCTION_BLOCKS)
    for blk in prange(REDUCTION_BLOCKS):
        lo, hi = reduction_block(n, blk)
        rr = 0.0
        for i in range(lo, hi):
            x[i] += alpha * p[i]
            ri = r[i] - alpha * q[i]
            r[i] = ri
            rr += ri * ri
        parts[blk] = rr
    return ordered_sum(parts)


@njit(parallel=True, cache=True)
def _direction1(p, z, beta):
    for i in prange(p.size):
        p[i] = z[i] + beta * p[i]
