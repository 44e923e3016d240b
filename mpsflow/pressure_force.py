"""The mean pressure force, carried into the viscous prediction (incremental projection).

A projection step that leaves the pressure out of the prediction solves, in steady
flow, nu lap(u*) = grad p / rho for the prediction u* = u + dt grad p / rho, not for the
end-of-step velocity u: the steady state carries a splitting error nu dt lap(grad p) / rho,
first order in dt.  It is large where the pressure gradient varies over a few l0, as
behind the inlet: there nu dt / l0^2 is about 10 at Courant 0.2 in the paper's problems,
and the kick of the pressure step reaches 0.29 u_max a step by the walls (0.017 u_max in
the developed flow).

So the prediction carries a mean pressure force F (per unit mass), and the pressure
equation, unchanged, solves for the increment over it.  F lives on a grid of l0 cells
(cloud-in-cell weights both ways) and relaxes each step towards SHARE of the mean
pressure force it sees, F + c k / dt, with k the cell's mean kick of the increment and
c = 3/2 with BDF2 (whose prediction takes 2/3 of a force), else 1.  Why Eulerian and
smooth: a particle's own running mean of its kick lags along its path (behind the inlet
by 4 l0, where the kick changes threefold in 2 l0), and the raw kick of the last step
holds particle-scale noise 50 times its mean that the prediction would un-damp (that
form of the incremental projection diverged within 20 steps).

Why a share and not all of it: where the plug meets a wall (and where the two inlet
velocities meet) the pressure of the continuum is singular, and carried whole, F at
those cells grows without bound (problem 1, 2 W channel: 2.1 -> 9.7 u_max / dt over
1,500 steps, still rising), over-driving the flow beside them.  With a share s < 1, F
settles at s/(1 - s) of the kick's force and a fraction 1 - s of the splitting error
remains.  Scan on the 2 W channels (one thread, against the grid references), stations
0.1 / 0.25 W in % of u_max for problems 1 and 2 (h1_inlet 0.3), 0.1 / 0.5 W and the
interface against the reference for problem 3, with the pressure source reading the
walls at rest (update.divergence_velocities): s = 0.8 1.10 / 0.55, 1.57 / 0.74 and
1.97 / 1.11 %, 0.0041 W; s = 0.9 0.89 / 0.51, 1.28 / 0.73 and 1.61 / 0.88 %, 0.0033 W;
s = 1 0.78 / 0.54 % (problem 1) and 1.52 / 0.50 %, 0.0063 W (problem 3: its interface
rises too fast behind the inlet).  So s = 0.9.  While the source read the upstream
walls at the plug, the inlet corners' spurious convergence made an inlet error that the
splitting error partly offset, and the scan peaked at 0.8 (s = 1: problem 1 2.15 /
0.68 %; docs/design.md section 3).  The 1 - s left is a splitting error nu / nu_min
times larger in a more viscous phase (section 3's open point, mu1/mu2 = 100).

Only the channel carries F.  The periodic box has no mean pressure gradient, so no
splitting error to remove, and with F it clustered at Courant 0.5-1 where it had run
(periodic stability map: at Courant 0.5 and diffusion number 0.5, at 1.0 and 0.6, 3
and 100).
"""
from __future__ import annotations

import numpy as np
from numba import njit

RELAXATION = 0.05  # F's relaxation, per step
SHARE = 0.9  # the share of the mean pressure force that F carries (module docstring)


@njit(cache=True, inline="always")
def _cell(x, y, h, nx, ny):
    """Lower-left cell centre of a point and the bilinear weights of it and of the cells
    right, above and above right (clamped to the outer cell centres: constant beyond
    them)."""
    fx = x / h - 0.5
    fy = y / h - 0.5
    ix = int(np.floor(fx))
    iy = int(np.floor(fy))
    tx = fx - ix
    ty = fy - iy
    if ix < 0:
        ix, tx = 0, 0.0
    elif ix >= nx - 1:
        ix, tx = nx - 2, 1.0
    if iy < 0:
        iy, ty = 0, 0.0
    elif iy >= ny - 1:
        iy, ty = ny - 2, 1.0
    return ix, iy, (1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty


@njit(cache=True)
def interpolate(field, x, y, rows, h):
    """F at the particles of rows."""
    nx, ny = field.shape[1], field.shape[2]
    fx = np.empty(rows.size)
    fy = np.empty(rows.size)
    for k in range(rows.size):
        i = rows[k]
        ix, iy, w00, w10, w01, w11 = _cell(x[i], y[i], h, nx, ny)
        fx[k] = (w00 * field[0, ix, iy] + w10 * field[0, ix + 1, iy]
                 + w01 * field[0, ix, iy + 1] + w11 * field[0, ix + 1, iy + 1])
        fy[k] = (w00 * field[1, ix, iy] + w10 * field[1, ix + 1, iy]
                 + w01 * field[1, ix, iy + 1] + w11 * field[1, ix + 1, iy + 1])
    return fx, fy


@njit(cache=True)
def relax(field, x, y, rows, kick_x, kick_y, h, rate, share, kick_force):
    """F += rate (share (F + kick_force k) - F), k each cell's weighted mean kick (zero in
    a cell with less than a quarter particle's weight)."""
    nx, ny = field.shape[1], field.shape[2]
    sx = np.zeros((nx, ny))
    sy = np.zeros((nx, ny))
    sw = np.zeros((nx, ny))
    for k in range(rows.size):
        i = rows[k]
        ix, iy, w00, w10, w01, w11 = _cell(x[i], y[i], h, nx, ny)
        for cx, cy, w in ((ix, iy, w00), (ix + 1, iy, w10), (ix, iy + 1, w01),
                          (ix + 1, iy + 1, w11)):
            sx[cx, cy] += w * kick_x[k]
            sy[cx, cy] += w * kick_y[k]
            sw[cx, cy] += w
    for a in range(nx):
        for b in range(ny):
            kx = ky = 0.0
            if sw[a, b] > 0.25:
                kx = sx[a, b] / sw[a, b]
                ky = sy[a, b] / sw[a, b]
            field[0, a, b] += rate * (share * kick_force * kx - (1.0 - share) * field[0, a, b])
            field[1, a, b] += rate * (share * kick_force * ky - (1.0 - share) * field[1, a, b])


class MeanPressureForce:
    """F on the centres of l0 cells over a channel's fluid region (0 <= x <= x_hi,
    0 <= y <= W)."""

    def __init__(self, x_hi: float, W: float, l0: float):
        self.h = l0
        self.field = np.zeros((2, max(2, int(round(x_hi / l0))), max(2, int(round(W / l0)))))

    def at(self, x, y, rows):
        """(F_x, F_y) at the particles of rows."""
        return interpolate(self.field, x, y, rows, self.h)

    def update(self, x, y, rows, kick_x, kick_y, dt: float, bdf2: bool):
        """Relax F by this step's kicks of rows (at their end-of-step positions)."""
        kick_force = (1.5 if bdf2 else 1.0) / dt
        relax(self.field, x, y, rows, kick_x, kick_y, self.h, RELAXATION, SHARE, kick_force)
