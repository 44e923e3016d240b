"""Two-level preconditioner for the pressure equation of a long channel.

With the Dirichlet condition only at the outlet, the slowest modes of the pressure
matrix span the whole channel length and Jacobi-preconditioned CG needs hundreds of
iterations a step (measured: about 500 at 2e4 particles; NOTES: 336).  Those modes are
smooth, so a coarse Cartesian grid represents them: the residual is summed over the
particles in each grid cell (restriction P^T), a 5-point Poisson problem on the grid is
solved exactly by fast cosine transforms, and the correction is injected back to
the particles (P).  Wrapped in damped-Jacobi smoothing before and after, it is a
symmetric V-cycle of two levels, used as the preconditioner of CG.

The grid operator is the piecewise-constant Galerkin product P^T A P of a continuum
Laplacian: each cell holds hx hy / l0^2 particles, so
    (A_c p)_c = (1 / (rho l0^2)) [hy/hx (2p_c - p_E - p_W) + hx/hy (2p_c - p_N - p_S)],
with Neumann faces at the walls and the upstream end and a Dirichlet face at x = L.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange
from scipy.fft import dct, idct

from .linalg import spmv, vdot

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
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += data[k] * z[indices[k]]
        out_r[i] = r[i] - s


@njit(parallel=True, cache=True)
def _jacobi_residual(indptr, indices, data, inv_diag, r, z, omega, out_r):
    """out_r = r - A z, then z += omega D^-1 out_r (in place)."""
    n = r.size
    for i in prange(n):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += data[k] * z[indices[k]]
        out_r[i] = r[i] - s
    for i in prange(n):
        z[i] += omega * inv_diag[i] * out_r[i]


class CoarseGrid:
    """The coarse Poisson problem, solved exactly by fast cosine transforms.

    Neumann faces at both walls (y) and at the upstream end, a Dirichlet face at x = L:
    the eigenvectors are DCT-II modes across the channel and DCT-IV modes along it, so
    one solve is four small transforms (measured 0.26 ms against 0.47 ms for a sparse LU
    solve on the 159 x 33 grid of problem 1).
    """

    def __init__(self, x_lo, x_hi, y_lo, y_hi, l0, rho_ref, spacing=2.0):
        self.nx = max(2, int(np.ceil((x_hi - x_lo) / (spacing * l0))))
        self.ny = max(2, int(np.ceil((y_hi - y_lo) / (spacing * l0))))
        self.hx = (x_hi - x_lo) / self.nx
        self.hy = (y_hi - y_lo) / self.ny
        self.x0, self.y0 = x_lo, y_lo
        self.ax, self.ay = ax, ay = self.hy / self.hx, self.hx / self.hy
        self.scale = scale = 1.0 / (rho_ref * l0**2)
        kx = 2 - 2 * np.cos(np.pi * (np.arange(self.nx) + 0.5) / self.nx)  # DCT-IV
        ky = 2 - 2 * np.cos(np.pi * np.arange(self.ny) / self.ny)  # DCT-II
        self.eigenvalues = scale * (ax * kx[None, :] + ay * ky[:, None])  # (ny, nx)

    def solve(self, rhs_cells):
        f = rhs_cells.reshape(self.ny, self.nx)
        f = dct(dct(f, type=2, axis=0, norm="ortho"), type=4, axis=1, norm="ortho")
        f /= self.eigenvalues
        f = idct(idct(f, type=4, axis=1, norm="ortho"), type=2, axis=0, norm="ortho")
        return f.ravel()

    def apply_operator(self, p):
        """A_c p by the 5-point stencil with its ghost cells (the tests check solve)."""
        g = p.reshape(self.ny, self.nx)
        ext = np.pad(g, 1, mode="edge")  # Neumann ghosts everywhere ...
        ext[1:-1, -1] = -g[:, -1]  # ... but a Dirichlet face at the outlet
        lap = (self.ax * (2 * g - ext[1:-1, :-2] - ext[1:-1, 2:])
               + self.ay * (2 * g - ext[:-2, 1:-1] - ext[2:, 1:-1]))
        return lap.ravel() * self.scale

    def preconditioner(self, indptr, indices, data, x, y, unknown_rows):
        """M^-1 as a function of the residual for the current matrix and positions."""
        cells = cell_of(x, y, unknown_rows, self.x0, self.y0, self.hx, self.hy,
                        self.nx, self.ny)
        ncells = self.nx * self.ny
        inv_diag = 1.0 / data[indptr[:-1]]  # diagonal is stored first in each row
        omega = SMOOTHING_WEIGHT
        scratch = np.empty(unknown_rows.size)

        def apply(r):
            z = omega * inv_diag * r
            _residual(indptr, indices, data, r, z, scratch)
            z += self.solve(_restrict(scratch, cells, ncells))[cells]
            _jacobi_residual(indptr, indices, data, inv_diag, r, z, omega, scratch)
            return z

        return apply


def pcg_preconditioned(indptr, indices, data, b, x, tol, maxiter, apply_m):
    """CG with a Python-level preconditioner (the coarse-grid V-cycle); x in place.

    Dot products go through numba, not BLAS: OpenBLAS threads left spinning after a
    call were measured to slow the numba kernels on the same two cores threefold.
    """
    r = np.empty_like(b)
    spmv(indptr, indices, data, x, r)
    r = b - r
    bnorm = max(np.sqrt(vdot(b, b)), 1e-300)
    res = np.sqrt(vdot(r, r)) / bnorm
    if res <= tol:
        return 0, res
    z = apply_m(r)
    p = z.copy()
    rz = vdot(r, z)
    q = np.empty_like(b)
    it = 0
    while it < maxiter and res > tol:
        spmv(indptr, indices, data, p, q)
        alpha = rz / vdot(p, q)
        x += alpha * p
        r -= alpha * q
        it += 1
        res = np.sqrt(vdot(r, r)) / bnorm
        if res <= tol:
            break
        z = apply_m(r)
        rz_new = vdot(r, z)
        p *= rz_new / rz
        p += z
        rz = rz_new
    return it, res
