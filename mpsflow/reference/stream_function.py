"""Grid reference for the developing channel: steady 2D Navier-Stokes on a uniform grid.

With equal properties the two liquids are one fluid, and the interface is the streamline
that leaves the inlet at h1_in W.  The steady Navier-Stokes equations in stream function
psi and vorticity omega (u = d psi/dy, v = -d psi/dx, omega = dv/dx - du/dy),

    laplace(psi) = -omega,        u d omega/dx + v d omega/dy = nu laplace(omega),

are discretised with second-order central differences (the cell Peclet number U h / nu
is far below 2 at Re = U W / nu of order 1, so no upwinding is needed) and solved as one
sparse linear system in (psi, omega) per Picard iteration on the convecting velocity
(scipy SuperLU, its factorisation reused across iterations: lu.py).

Boundary conditions, the same scene as the MPS channel:
- walls y = 0, W: psi = 0 and psi = Q (no flow through them), omega from Thom's formula
  (no slip, second order in the wall distance);
- inlet x = 0: the plug profile of the inlet buffer, psi = integral of u_in dy, v = 0;
  omega from the same Thom-type formula in x (v = 0 at the inlet plane);
- outlet x = L: d psi/dx = d omega/dx = 0 (second-order one-sided), fully developed flow.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .lu import NearbySystems


@dataclass
class GridSolution:
    x: np.ndarray  # (nx + 1,) node positions, m
    y: np.ndarray  # (ny + 1,)
    psi: np.ndarray  # (nx + 1, ny + 1) stream function, m2 s-1
    omega: np.ndarray  # vorticity, s-1
    interface_flow: float  # psi of the interface streamline (Q1), m2 s-1
    iterations: int
    change: float  # last relative Picard change


def inlet_stream_function(y, W, h1_inlet, u1, u2):
    """psi_in(y) = integral_0^y u_in dy of the plug inlet: u1 below h1_in W, u2 above."""
    hW = h1_inlet * W
    return np.where(y <= hW, u1 * y, u1 * hW + u2 * (y - hW))


def solve_channel(W, L, h1_inlet, u1, u2, nu, rows, tol=1e-8, max_iterations=30):
    """Steady developing channel on a grid of `rows` cells across W (square cells).

    Solved in units of W and the mean inlet velocity (the matrix then holds numbers of
    order one to rows^2, which the sparse LU needs), returned in SI units."""
    U = h1_inlet * u1 + (1 - h1_inlet) * u2
    sol = _solve_scaled(1.0, L / W, h1_inlet, u1 / U, u2 / U, nu / (U * W), rows, tol,
                        max_iterations)
    sol.x, sol.y = sol.x * W, sol.y * W
    sol.psi *= U * W
    sol.omega *= U / W
    sol.interface_flow *= U * W
    return sol


def _solve_scaled(W, L, h1_inlet, u1, u2, nu, rows, tol, max_iterations):
    ny = int(rows)
    h = W / ny
    nx = max(2, int(round(L / h)))
    hx = L / nx
    x = np.arange(nx + 1) * hx
    y = np.arange(ny + 1) * h
    n_nodes = (nx + 1) * (ny + 1)
    node = np.arange(n_nodes).reshape(nx + 1, ny + 1)
    P, O = node, node + n_nodes  # unknown numbers of psi and omega
    psi_in = inlet_stream_function(y, W, h1_inlet, u1, u2)
    Q = float(psi_in[-1])
    I, J = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1), indexing="ij")
    wall = (J == 0) | (J == ny)
    inlet = (I == 0) & ~wall
    outlet = (I == nx) & ~wall
    inner = ~(wall | inlet | outlet)
    ii, jj = I[inner], J[inner]
    # fixed part of the matrix: everything except the convection of vorticity
    rows_, cols_, vals = [], [], []

    def add(r, c, v):
        rows_.append(np.ravel(r))
        cols_.append(np.ravel(c))
        vals.append(np.broadcast_to(v, np.shape(np.ravel(r))).astype(float))

    rhs = np.zeros(2 * n_nodes)
    # psi: Dirichlet on walls and inlet, Neumann at the outlet, Poisson inside
    wi, wj = I[wall], J[wall]
    add(P[wi, wj], P[wi, wj], 1.0)
    rhs[P[wi, wj]] = np.where(wj == 0, 0.0, Q)
    add(P[0, 1:ny], P[0, 1:ny], 1.0)
    rhs[P[0, 1:ny]] = psi_in[1:ny]
    oj = np.arange(1, ny)
    add(P[nx, oj], P[nx, oj], 3.0)
    add(P[nx, oj], P[nx - 1, oj], -4.0)
    add(P[nx, oj], P[nx - 2, oj], 1.0)
    cx, cy = 1.0 / hx**2, 1.0 / h**2
    r = P[ii, jj]
    add(r, P[ii + 1, jj], cx)
    add(r, P[ii - 1, jj], cx)
    add(r, P[ii, jj + 1], cy)
    add(r, P[ii, jj - 1], cy)
    add(r, P[ii, jj], -2 * (cx + cy))
    add(r, O[ii, jj], 1.0)
    # omega on the walls (Thom): omega_w = -2 (psi_1 - psi_w) / h^2, psi_w fixed above
    wi_in = np.arange(1, nx)
    for j_wall, j_in in ((0, 1), (ny, ny - 1)):
        rw = O[wi_in, j_wall]
        add(rw, O[wi_in, j_wall], 1.0)
        add(rw, P[wi_in, j_in], 2.0 / h**2)
        add(rw, P[wi_in, j_wall], -2.0 / h**2)
    # corners are used by no stencil
    for ci, cj in ((0, 0), (0, ny), (nx, 0), (nx, ny)):
        add(O[ci, cj], O[ci, cj], 1.0)
    # omega at the inlet: omega = -(psi_yy + psi_xx), psi_xx by Thom with psi_x = -v = 0
    ij = np.arange(1, ny)
    psi_yy = (psi_in[2:] - 2 * psi_in[1:-1] + psi_in[:-2]) / h**2
    rI = O[0, ij]
    add(rI, O[0, ij], 1.0)
    add(rI, P[1, ij], 2.0 / hx**2)
    add(rI, P[0, ij], -2.0 / hx**2)
    rhs[rI] = -psi_yy
    # omega at the outlet: zero streamwise gradient
    add(O[nx, oj], O[nx, oj], 3.0)
    add(O[nx, oj], O[nx - 1, oj], -4.0)
    add(O[nx, oj], O[nx - 2, oj], 1.0)
    # viscous part of the vorticity equation inside
    r = O[ii, jj]
    add(r, O[ii + 1, jj], nu * cx)
    add(r, O[ii - 1, jj], nu * cx)
    add(r, O[ii, jj + 1], nu * cy)
    add(r, O[ii, jj - 1], nu * cy)
    add(r, O[ii, jj], -2 * nu * (cx + cy))
    fixed = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows_), np.concatenate(cols_))),
                          shape=(2 * n_nodes, 2 * n_nodes)).tocsr()

    psi = np.outer(np.ones(nx + 1), psi_in)  # plug everywhere: the first convection field
    change, it = math.inf, 0
    systems, sol = NearbySystems(), None
    for it in range(1, max_iterations + 1):
        u = (psi[ii, jj + 1] - psi[ii, jj - 1]) / (2 * h)
        v = -(psi[ii + 1, jj] - psi[ii - 1, jj]) / (2 * hx)
        conv = sp.coo_matrix((np.concatenate([-u / (2 * hx), u / (2 * hx),
                                              -v / (2 * h), v / (2 * h)]),
                              (np.concatenate([r, r, r, r]),
                               np.concatenate([O[ii + 1, jj], O[ii - 1, jj],
                                               O[ii, jj + 1], O[ii, jj - 1]]))),
                             shape=fixed.shape).tocsr()
        sol = systems.solve(fixed + conv, rhs, x0=sol)
        new_psi = sol[:n_nodes].reshape(nx + 1, ny + 1)
        change = float(np.abs(new_psi - psi).max() / Q)
        psi = new_psi
        if change < tol:
            break
    omega = sol[n_nodes:].reshape(nx + 1, ny + 1)
    return GridSolution(x=x, y=y, psi=psi, omega=omega,
                        interface_flow=float(inlet_stream_function(h1_inlet * W, W, h1_inlet,
                                                                   u1, u2)),
                        iterations=it, change=change)


def streamline_height(sol: GridSolution, value=None) -> np.ndarray:
    """Height of the streamline psi = value (default: the interface, Q1) at every x node,
    by linear interpolation of psi between nodes (psi grows monotonically with y)."""
    value = sol.interface_flow if value is None else value
    out = np.empty(sol.x.size)
    for i in range(sol.x.size):
        out[i] = np.interp(value, sol.psi[i], sol.y)
    return out


def velocity_profile(sol: GridSolution, x_station: float) -> np.ndarray:
    """u(y) = d psi / dy at x_station (central differences, linear in x between nodes)."""
    u = np.gradient(sol.psi, sol.y, axis=1, edge_order=2)
    u[:, 0] = u[:, -1] = 0.0  # no slip
    xs = np.clip(x_station, sol.x[0], sol.x[-1])
    return np.array([np.interp(xs, sol.x, u[:, j]) for j in range(sol.y.size)])
