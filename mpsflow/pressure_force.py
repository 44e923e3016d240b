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
(cloud-in-cell weights both ways) and relaxes each step towards a share s of the mean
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
0.68 %; docs/design.md section 3).

Why the share rises in a very viscous phase: the 1 - s left is a splitting error of
relative size (1 - s) D, D = nu dt / l0^2 of the most viscous phase.  Problem 3 (mu1 =
10 mu2) carries D = 66 at the paper's 2e4 particles (52 on its 2 W channel), so 6.6 at
the scan's s = 0.9, and more share does not serve it: on its 2 W channel s = 0.95 /
0.98 / 0.99 moved the interface
just behind the inlet up by 0.0015 / 0.0022 / 0.0030 W and read 0.0044 / 0.0056 /
0.0052 W against the reference (0.0033 W at 0.9).  At mu1/mu2 = 100 and 1 cm/s D is 335
(12,500 particles), the residual 34, and the interface rose too fast behind the inlet:
on the 2 W channel 0.0273 / 0.0196 / 0.0107 / 0.0064 W above the reference at most over
0.1-1.5 W (paired 0.05 W bins, as the summaries read it) with s = 0.9 / 0.95 / 0.98 /
0.99 (the scan's table: docs/design.md section 3).  So s is 0.9 until (1 - s) D would exceed
problem 3's 6.6 (RESIDUAL_LIMIT), and beyond that rises to hold it there
(mean_force_share): the paper's problems keep s = 0.9 (D = 7-9 in problems 1 and 2).
On a case that set nothing here (mu1/mu2 = 100 at 0.5 cm/s, h1_inlet 0.6: D = 794, s =
0.992; 2 W channel) the interface over 0.1-1 W came within 0.0035 W of the reference,
against 0.0198 W at s = 0.9, and the stations at 0.25 / 0.5 W read 0.45 / 0.37 against
2.18 / 2.33 % of u_max.

Only the channel carries F.  The periodic box has no mean pressure gradient, so no
splitting error to remove, and with F it clustered at Courant 0.5-1 where it had run
(periodic stability map: at Courant 0.5 and diffusion number 0.5, at 1.0 and 0.6, 3
and 100).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .timescales import kinematic_viscosities

RELAXATION = 0.05  # F's relaxation, per step
SHARE = 0.9  # the share of the mean pressure force that F carries (module docstring) ...
RESIDUAL_LIMIT = 6.6  # ... up to a residual (1 - share) nu dt / l0^2 of this, then more


def mean_force_share(cfg: dict, dt: float, l0: float) -> float:
    """The share F carries: SHARE, or more where the most viscous phase's diffusion
    number nu dt / l0^2 would leave a residual splitting error over RESIDUAL_LIMIT."""
    _, nu_max = kinematic_viscosities(cfg)
    residual_share = RESIDUAL_LIMIT * l0**2 / (nu_max * dt)
    return SHARE if residual_share >= 1.0 - SHARE else 1.0 - residual_share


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

    def __init__(self, x_hi: float, W: float, l0: float, share: float = SHARE):
        self.h = l0
        self.share = share
        self.field = np.zeros((2, max(2, int(round(x_hi / l0))), max(2, int(round(W / l0)))))

    def at(self, x, y, rows):
        """(F_x, F_y) at the particles of rows."""
        return interpolate(self.field, x, y, rows, self.h)

    def update(self, x, y, rows, kick_x, kick_y, dt: float, bdf2: bool):
        """Relax F by this step's kicks of rows (at their end-of-step positions)."""
        kick_force = (1.5 if bdf2 else 1.0) / dt
        relax(self.field, x, y, rows, kick_x, kick_y, self.h, RELAXATION, self.share,
              kick_force)
