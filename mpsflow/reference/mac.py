"""Two-fluid grid reference: steady Navier-Stokes with a sharp interface on a MAC grid.

In steady stratified flow the liquid-liquid interface is a streamline: the one that
leaves the inlet at h1_in W and carries the lower phase's flow rate, psi = Q1.  So the
developing two-layer flow is the steady solution of

    rho (u . grad) u = -grad p + div(mu (grad u + grad u^T)),    div u = 0,

with mu = mu1 below that streamline and mu2 above it, found by iterating: solve with the
viscosity field of the current interface, trace the streamline psi = Q1 in the new
velocity field, move the interface there, repeat until it stops moving.  Densities are
equal (the paper's problem 3), so no buoyancy or density jump appears.

Discretisation: primitive variables on a staggered (MAC) grid of square cells, second
order central differences (the cell Peclet number U h / nu is far below 2 at the
Reynolds numbers of the paper, so no upwinding is needed), the stress in divergence
form with the viscosity of each cell (and of each corner for the shear stress) the
harmonic mean over the part of it below and above the interface: exact for the shear
across a flat interface.  Each Picard iteration is one sparse solve (SuperLU, its
factorisation reused across iterations: lu.py).

Boundary conditions, those of the MPS channel: plug inlet (u = u1 below h1_in W, u2
above, v = 0) at x = 0; no slip at y = 0 and W; at the outlet x = L zero streamwise
gradients of u and v and p = 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .lu import NearbySystems


@dataclass
class MacSolution:
    x_faces: np.ndarray  # (nx + 1,) x of the u faces, m
    y_cells: np.ndarray  # (ny,) y of the u faces (cell centres), m
    u: np.ndarray  # (nx + 1, ny) streamwise velocity on the u faces, m s-1
    interface: np.ndarray  # (nx + 1,) interface height at the u faces, m
    iterations: int
    change: float  # last change of the interface, in W


def _harmonic(lo, hi, h_int, mu1, mu2):
    """Viscosity of the segments [lo, hi] (arrays) split at h_int: harmonic mean."""
    f = np.clip((h_int - lo) / np.maximum(hi - lo, 1e-300), 0.0, 1.0)
    return 1.0 / (f / mu1 + (1.0 - f) / mu2)


def _index_grid(i, j):
    """Every pair (i, j) of the two index ranges, as two flat arrays."""
    I, J = np.meshgrid(i, j, indexing="ij")
    return I.ravel(), J.ravel()


def interface_from_velocity(u, h, q1):
    """Height of the streamline psi = q1 on every u-face column (psi = sum u dy)."""
    nx1, ny = u.shape
    psi = np.zeros((nx1, ny + 1))
    psi[:, 1:] = np.cumsum(u, axis=1) * h
    y = np.arange(ny + 1) * h
    return np.array([np.interp(q1, psi[i], y) for i in range(nx1)])


def solve(W, L, h1_inlet, u1, u2, mu1, mu2, rho, rows, tol=1e-7, max_iterations=60,
          relax=0.7):
    """Steady two-fluid channel on `rows` cells across W; returned in SI units."""
    U = h1_inlet * u1 + (1 - h1_inlet) * u2
    scale_mu = rho * U * W
    sol = _solve_scaled(L / W, h1_inlet, u1 / U, u2 / U, mu1 / scale_mu, mu2 / scale_mu,
                        rows, tol, max_iterations, relax)
    sol.x_faces = sol.x_faces * W
    sol.y_cells = sol.y_cells * W
    sol.u = sol.u * U
    sol.interface = sol.interface * W
    return sol


def _solve_scaled(length, h_in, u1, u2, mu1, mu2, ny, tol, max_iterations, relax):
    h = 1.0 / ny
    nx = max(2, int(round(length / h)))
    yc = (np.arange(ny) + 0.5) * h
    u_in = np.where(yc < h_in, u1, u2)
    # a cell row straddling h_in carries its flow-weighted plug (exact inlet flux)
    lo, hi = np.arange(ny) * h, (np.arange(ny) + 1) * h
    f = np.clip((h_in - lo) / h, 0.0, 1.0)
    u_in = f * u1 + (1 - f) * u2
    q1 = h_in * u1
    nu_ = nx * ny  # u unknowns: faces i = 1..nx
    nv_ = nx * (ny - 1)  # v unknowns: faces j = 1..ny-1
    n_total = nu_ + nv_ + nx * ny

    def iu(i, j):
        return (i - 1) * ny + j

    def iv(i, j):
        return nu_ + i * (ny - 1) + (j - 1)

    def ip(i, j):
        return nu_ + nv_ + i * ny + j

    u = np.tile(u_in, (nx + 1, 1))  # (nx + 1, ny), face 0 is the inlet
    v = np.zeros((nx, ny + 1))
    interface = np.full(nx + 1, h_in)
    change = math.inf
    systems, x = NearbySystems(), None
    for it in range(1, max_iterations + 1):
        h_cells = 0.5 * (interface[1:] + interface[:-1])
        mu_c = _harmonic(lo[None, :], hi[None, :], h_cells[:, None], mu1, mu2)  # (nx, ny)
        yn = np.arange(ny + 1) * h
        mu_n = _harmonic(np.maximum(yn - 0.5 * h, 0.0)[None, :],
                         np.minimum(yn + 0.5 * h, 1.0)[None, :], interface[:, None], mu1,
                         mu2)  # (nx + 1, ny + 1) corners
        rows_, cols_, vals_ = [], [], []
        rhs = np.zeros(n_total)

        def add(r, c, val):
            r, c, val = np.broadcast_arrays(r, c, val)
            rows_.append(r.ravel())
            cols_.append(c.ravel())
            vals_.append(val.ravel().astype(float))

        def u_term(r, i, j, coef):
            """coef * u(i, j) for arrays of rows r and faces (i, j): the inlet known,
            no-slip ghosts below/above, and a zero-gradient ghost past the outlet."""
            r, i, j, coef = (a.ravel() for a in np.broadcast_arrays(r, i, j, coef))
            ghost = (j < 0) | (j >= ny)
            coef = np.where(ghost, -coef, coef)
            j = np.clip(j, 0, ny - 1)
            i = np.minimum(i, nx)
            inlet = i == 0
            np.subtract.at(rhs, r[inlet], coef[inlet] * u_in[j[inlet]])
            add(r[~inlet], iu(i[~inlet], j[~inlet]), coef[~inlet])

        def v_term(r, i, j, coef):
            """coef * v(i, j): zero on the walls, mirrored at the inlet (v = 0 on
            x = 0), zero-gradient past the outlet."""
            r, i, j, coef = (a.ravel() for a in np.broadcast_arrays(r, i, j, coef))
            coef = np.where(i < 0, -coef, coef)
            i = np.minimum(np.maximum(i, 0), nx - 1)
            inside = (j > 0) & (j < ny)
            add(r[inside], iv(i[inside], j[inside]), coef[inside])

        def shear(r, i, j, sign):
            """sign * tau_xy(node i, j) / h as terms of u and v."""
            m = mu_n[i, j] * sign / (h * h)
            u_term(r, i, j, m)
            u_term(r, i, j - 1, -m)
            v_term(r, i, j, m)
            v_term(r, i - 1, j, -m)

        # u momentum on the faces i = 1..nx, j = 0..ny-1
        I, J = _index_grid(np.arange(1, nx + 1), np.arange(ny))
        R = iu(I, J)
        # normal stress: cells i - 1 (left) and i (right, a ghost past the outlet)
        a = I < nx
        m = 2 * mu_c[I[a], J[a]] / (h * h)
        u_term(R[a], I[a] + 1, J[a], m)
        u_term(R[a], I[a], J[a], -m)
        m = 2 * mu_c[I - 1, J] / (h * h)
        u_term(R, I, J, -m)
        u_term(R, I - 1, J, m)
        shear(R, I, J + 1, 1.0)
        shear(R, I, J, -1.0)
        add(R[a], ip(I[a], J[a]), -1.0 / h)
        add(R, ip(I - 1, J), 1.0 / h)  # p = 0 past the outlet
        ubar = u[I, J]
        right = np.minimum(I, nx - 1)
        vbar = 0.25 * (v[I - 1, J] + v[I - 1, J + 1] + v[right, J] + v[right, J + 1])
        u_term(R, I + 1, J, -ubar / (2 * h))
        u_term(R, I - 1, J, ubar / (2 * h))
        u_term(R, I, J + 1, -vbar / (2 * h))
        u_term(R, I, J - 1, vbar / (2 * h))
        # v momentum on the faces i = 0..nx-1, j = 1..ny-1
        I, J = _index_grid(np.arange(nx), np.arange(1, ny))
        R = iv(I, J)
        shear(R, I + 1, J, 1.0)
        shear(R, I, J, -1.0)
        m = 2 * mu_c[I, J] / (h * h)
        v_term(R, I, J + 1, m)
        v_term(R, I, J, -m)
        m = 2 * mu_c[I, J - 1] / (h * h)
        v_term(R, I, J, -m)
        v_term(R, I, J - 1, m)
        add(R, ip(I, J), -1.0 / h)
        add(R, ip(I, J - 1), 1.0 / h)
        vbar = v[I, J]
        ubar = 0.25 * (u[I, J - 1] + u[I + 1, J - 1] + u[I, J] + u[I + 1, J])
        v_term(R, I + 1, J, -ubar / (2 * h))
        v_term(R, I - 1, J, ubar / (2 * h))
        v_term(R, I, J + 1, -vbar / (2 * h))
        v_term(R, I, J - 1, vbar / (2 * h))
        # continuity in the cells, scaled by h
        I, J = _index_grid(np.arange(nx), np.arange(ny))
        R = ip(I, J)
        u_term(R, I + 1, J, 1.0)
        u_term(R, I, J, -1.0)
        v_term(R, I, J + 1, 1.0)
        v_term(R, I, J, -1.0)
        A = sp.csc_matrix((np.concatenate(vals_), (np.concatenate(rows_),
                                                   np.concatenate(cols_))),
                          shape=(n_total, n_total))
        x = systems.solve(A, rhs, x0=x)
        u_new = u.copy()
        u_new[1:] = x[:nu_].reshape(nx, ny)
        v_new = np.zeros_like(v)
        v_new[:, 1:ny] = x[nu_:nu_ + nv_].reshape(nx, ny - 1)
        traced = interface_from_velocity(u_new, h, q1)
        traced[0] = h_in
        change = float(np.abs(traced - interface).max())
        du = float(np.abs(u_new - u).max())
        u, v = u_new, v_new
        interface = interface + relax * (traced - interface)
        if change < tol and du < tol:
            break
    return MacSolution(x_faces=np.arange(nx + 1) * h, y_cells=yc, u=u, interface=interface,
                       iterations=it, change=change)
