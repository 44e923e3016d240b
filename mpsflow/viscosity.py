"""Viscous term: the MPS Laplacian (2.11) applied to velocity, implicit or explicit, and
where the viscosities differ the Newtonian stress (stress_operator), which couples u and v.

The viscous operator is written as K u, with K symmetric positive definite:
    (K u)_i = sum_j c_ij (u_i - u_j),   c_ij = 2d/(n0 lambda) mu_ij w_ij,
mu_ij the harmonic mean 2 mu_i mu_j / (mu_i + mu_j) between unlike particles.
Unknowns are the fluid particles.  Wall and dummy particles carry the mirrored fluid
velocity u_j = -f_ij u_i (f_ij = distance of j behind the wall plane over distance of i
in front of it), which puts the no-slip plane exactly on y = 0 and y = W (second
order: 0.04 % RMSEP at W/l0 = 50 on a lattice); this adds c_ij (1 + f_ij) to the
diagonal only.
Inlet buffer particles carry the mirrored plug, u_j = U_j + g_ij (U_j - u_i) (g_ij =
distance of j behind the inlet plane over distance of i in front of it, capped as f_ij):
the plug is imposed on x = 0 as the mirror imposes no-slip on y = 0, adding
c_ij (1 + g_ij) to the diagonal and c_ij (1 + g_ij) U_j to the known term.  Taken at
the buffer particles' own velocity the plug sat on them, half an l0 and more upstream of
the plane, and the flow developed ahead of the grid reference (docs/design.md section
3).  Outlet buffer particles carry their own (frozen) velocity.

In the consistent scheme the streamwise no-slip is put on the velocity at the end of the
step, not on the prediction: the pressure step that follows adds each particle its kick
k_i = -dt (dp/dx)_i / rho_i, so the ghosts carry u_j = -f_ij u_i - (1 + f_ij) k_i, with
k_i the running mean of the particle's kick (`wall_kick`, relaxed by the solver's
KICK_AVERAGING each step; zero in the paper's scheme, which leaves the plain mirror).
Why: the steady viscous balance of a projection method holds for the prediction
u* = u - k, and with a wall velocity of zero on u* every particle, the wall layer
included, ends the step k faster than the viscous solution: a wall slip of dt G / rho
(problem 1 at 2e4: 0.017 u_max).  The wall-normal velocity keeps the plain mirror: the
pressure, not the viscous term, holds particles off the plates.

Upstream of the inlet plane (x < inlet_x) wall and dummy particles carry the plug
velocity of the buffer row beside them: the plug is imposed at x = 0, so no wall
friction acts on the fluid before it.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .isotropy import isotropy_factor, lattice_isotropy, shear_moments
from .kernel import lattice_constants, weight
from .neighbors import separation
from .particles import DUMMY, FLUID, INFLOW, OUTFLOW, WALL

DIM = 2.0
MAX_MIRROR_FACTOR = 6.0


@njit(cache=True, inline="always")
def mirror_factor(yi, yj, W, l0):
    """f_ij of the antisymmetric wall velocity u_j = -f_ij u_i for a wall particle j."""
    if yj < 0.0:
        di, dj = yi, -yj
    else:
        di, dj = W - yi, yj - W
    di = max(di, 0.25 * l0)
    return min(dj / di, MAX_MIRROR_FACTOR)


@njit(cache=True, inline="always")
def inlet_mirror_factor(xi, xj, inlet_x, l0):
    """g_ij of the mirrored plug u_j = U_j + g_ij (U_j - u_i), j in the inlet buffer."""
    return min((inlet_x - xj) / max(xi - inlet_x, 0.25 * l0), MAX_MIRROR_FACTOR)


@njit(cache=True, inline="always")
def neighbour_role(kind, x, y, mu, i, j, W, l0, inlet_x):
    """What neighbour j is to fluid particle i's viscous row: (role, mu_ij, g), role
    FLUID, WALL (the mirrored no-slip; also DUMMY) or INFLOW (a particle carrying its
    own velocity: the buffers, and the walls upstream of the inlet plane, which carry
    the plug), mu_ij the pair's viscosity (the harmonic mean; the wall takes mu_i) and g
    the factor on its weight (1 + the wall's or the inlet's mirror factor)."""
    kj = kind[j]
    if kj == FLUID:
        return FLUID, 2.0 * mu[i] * mu[j] / (mu[i] + mu[j]), 1.0
    if (kj == WALL or kj == DUMMY) and x[j] >= inlet_x:
        return WALL, mu[i], 1.0 + mirror_factor(y[i], y[j], W, l0)
    g = 1.0
    if kj == INFLOW:  # not the upstream walls: they keep the plug
        g += inlet_mirror_factor(x[i], x[j], inlet_x, l0)
    return INFLOW, 2.0 * mu[i] * mu[j] / (mu[i] + mu[j]), g


@njit(parallel=True, cache=True)
def row_sums(x, y, kind, fluid_rows, row_start, neighbours, re, periodic, period):
    """One pass over each fluid row's neighbours: the row pointer of its operator
    (diagonal plus one entry per fluid neighbour with w > 0) and its moment
    S_i = sum_j w_ij r_ij^2."""
    m = fluid_rows.size
    moment = np.empty(m)
    counts = np.zeros(m + 1, np.int64)
    for a in prange(m):
        i = fluid_rows[a]
        c = 1
        s = 0.0
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            r2 = dx * dx + dy * dy
            w = weight(np.sqrt(r2), re)
            s += w * r2
            # the same test as the fills: a pair at r = re after rounding, or two
            # coincident particles, has w = 0 and gets no entry there either
            if kind[j] == FLUID and w > 0.0:
                c += 1
        counts[a + 1] = c
        moment[a] = s
    for a in range(m):
        counts[a + 1] += counts[a]
    return counts, moment


@njit(parallel=True, cache=True)
def viscous_operator(x, y, u, v, kind, mu, fluid_index, fluid_rows, row_start, neighbours,
                     re, n0, lam, W, l0, periodic, period, local_norm, wall_kick, inlet_x,
                     mass):
    """Assemble diag(mass) + K (CSR, diagonal first in each row) over the fluid particles
    (mass: rho / dt of each row for the implicit step, zeros for K alone), and the
    known part (kx, ky) = sum over buffer neighbours of c_ij (1 + g_ij) u_j (g_ij = 0 at
    the outlet) and over wall neighbours of -c_ij (1 + f_ij) k_i (k_i = wall_kick[i],
    see the module).

    local_norm: Eq. (2.11)'s 2d/(n0 lambda) becomes 2d/S with S = sum_j w_ij r_ij^2 of
    the particle itself (for a pair of fluid particles the mean of their two S, which
    keeps K symmetric): the Laplacian of |r - r_i|^2 is then exactly 2d on any
    arrangement, where the lattice's n0 lambda is right only on the lattice (measured:
    a disordered neighbourhood at the channel's density sums to several per cent more,
    an effective viscosity that differs between an ordered and a sheared phase)."""
    m = fluid_rows.size
    counts, moment = row_sums(x, y, kind, fluid_rows, row_start, neighbours, re, periodic,
                              period)
    if not local_norm:
        moment[:] = n0 * lam
    indices = np.empty(counts[m], np.uint32)
    data = np.empty(counts[m])
    kx = np.zeros(m)
    ky = np.zeros(m)
    for a in prange(m):
        i = fluid_rows[a]
        pos = counts[a] + 1
        diag = 0.0
        coef_i = 2.0 * DIM / moment[a]
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            w = weight(np.sqrt(dx * dx + dy * dy), re)
            if w <= 0.0:
                continue
            role, mu_ij, g = neighbour_role(kind, x, y, mu, i, j, W, l0, inlet_x)
            if role == FLUID:
                cij = 4.0 * DIM / (moment[a] + moment[fluid_index[j]]) * mu_ij * w
                indices[pos] = fluid_index[j]
                data[pos] = -cij
                pos += 1
                diag += cij
            else:
                cij = coef_i * mu_ij * w * g
                diag += cij
                if role == WALL:
                    kx[a] -= cij * wall_kick[i]
                else:
                    kx[a] += cij * u[j]
                    ky[a] += cij * v[j]
        indices[counts[a]] = a
        data[counts[a]] = diag + mass[a]
    return counts, indices, data, kx, ky


def explicit_limit(re_lap_over_l0: float, mu_ratio: float = 1.0, rows: int = 12,
                   cols: int = 16) -> float:
    """Largest stable nu dt / l0^2 of explicit viscosity, walls included (nu the larger
    phase's).

    Forward Euler on rho du/dt = -K u is stable while dt lambda_max(K) / rho <= 2.
    K is built on a lattice strip between two mirrored walls (the stencil the solver
    uses), so the bound includes the larger near-wall diagonal c_ij (1 + f_ij); the
    interior von Neumann value is limits.explicit_diffusion_limit.
    With mu_ratio = mu_min / mu_max < 1 the strip holds the more viscous phase under
    stress_operator's blocks, mu_min c_ij I + (mu_max - mu_min) t_ij e e^T, whose e e^T
    part also stiffens compression: the limit falls from 0.385 to 0.178 at mu_ratio 0.1
    and 0.168 at 0.01 (re = 2 l0).  Lengths in l0, mu_max = 1.
    """
    n0, lam, offsets, weights = lattice_constants(re_lap_over_l0)
    coef = 2.0 * DIM / (n0 * lam)
    iso = lattice_isotropy(offsets, weights)
    shear = sum(w * (ox * oy) ** 2 / (ox * ox + oy * oy)
                * isotropy_factor(iso, ox / np.hypot(ox, oy), oy / np.hypot(ox, oy))
                for (ox, oy), w in zip(offsets, weights))
    tcoef = 2.0 / shear
    reach = int(np.ceil(re_lap_over_l0))
    n = rows * cols
    K = np.zeros((2 * n, 2 * n))
    for a in range(rows):
        for b in range(cols):
            i = a * cols + b
            yi = a + 0.5
            ii = slice(2 * i, 2 * i + 2)
            for dy in range(-reach, reach + 1):
                for dx in range(-reach, reach + 1):
                    r = np.hypot(dx, dy)
                    if r == 0 or r >= re_lap_over_l0:
                        continue
                    w = re_lap_over_l0 / r - 1.0
                    e = np.array([dx, dy]) / r
                    phi = isotropy_factor(iso, e[0], e[1])
                    block = (mu_ratio * coef * w * np.eye(2)
                             + (1.0 - mu_ratio) * tcoef * w * phi * np.outer(e, e))
                    yj = yi + dy
                    if 0 < yj < rows:
                        j = (a + dy) * cols + (b + dx) % cols
                        K[ii, ii] += block
                        K[ii, slice(2 * j, 2 * j + 2)] -= block
                    else:
                        if yj < 0:
                            di, dj = yi, -yj
                        else:
                            di, dj = rows - yi, yj - rows
                        f = min(dj / max(di, 0.25), MAX_MIRROR_FACTOR)
                        K[ii, ii] += block * (1.0 + f)
    lam_max = np.linalg.eigvalsh(K).max()
    return 2.0 / lam_max


@njit(parallel=True, cache=True)
def stress_operator(x, y, u, v, kind, mu, fluid_index, fluid_rows, row_start, neighbours,
                    re, W, l0, periodic, period, wall_kick, inlet_x, mass, mu_min):
    """The Newtonian stress, div(mu (grad u + grad u^T)), as diag(mass) + K with 2 x 2
    blocks coupling u and v (block CSR: row pointer, column, and the blocks' xx, xy, yy
    parts; diagonal first in each row), and the known part (kx, ky) as in
    viscous_operator.

    Each pair's block is mu_min c_ij I + (mu_ij - mu_min) phi_ij t_ij e e^T (e the pair's
    unit vector, phi_ij its isotropy factor, below): the Laplacian of the less viscous
    phase everywhere, and the excess viscosity through the pair's e e^T.  Summed over an
    isotropic neighbourhood, (d + 2) e e^T reads lap(u) + 2 grad(div u), and with the
    pair viscosity it reads
    div((mu - mu_min)(grad u + grad u^T + (div u) I)): the transpose stress
    grad(mu) . (grad u)^T the Laplacian form lacks where the viscosity jumps.  The
    divergence parts act on the prediction only, and the pressure step removes them.
    Where mu is uniform the blocks are viscous_operator's c_ij I.

    Normalisation: c_ij as in viscous_operator (local moment S = sum w r^2), and
    t_ij = 2 / Q with Q = sum_j phi_i w_ij r_ij^2 e_x^2 e_y^2 (the mean of the pair's two):
    the e e^T part then reads simple shear, u = u(y), exactly on each particle's own
    neighbourhood.  With the isotropic 2 (d + 2) / S it would read it 9 % low on the
    lattice (Q = 0.828 against S / 8 = 0.914 at re = 2 l0), and the more viscous phase's
    developed profile was off (problem 3, 2 W channel: RMSEP 0.90 against 0.29 %).

    Isotropy: the e e^T part reads second derivatives through the neighbourhood's fourth
    moments sum w r^2 e e e e, and the square lattice that the inlet feeds in holds them
    anisotropically (sum w r^2 e_x^4 = 2.83 against 3 Q = 2.49 at re = 2 l0): an extra
    0.41 (mu_ij - mu_min) (d2u/dx2, d2v/dy2), and the normal-stress jump of an extension
    across the interface read 1.207 times its value.  Each pair's weight therefore
    carries phi_ij, the mean of its two particles' 1 + c_0 cos 4t + c_1 sin 4t
    (isotropy.py), which takes the fourth angular harmonic out of each neighbourhood:
    on the lattice phi = 1 - 0.093 cos 4t, and the jump reads 1.0019 times its value.
    Behind the inlet, where the arrangement is still the lattice, the less viscous layer
    had run fast and the interface had moved ahead of the reference (docs/design.md
    section 3 has the measurements)."""
    m = fluid_rows.size
    counts, moment = row_sums(x, y, kind, fluid_rows, row_start, neighbours, re, periodic,
                              period)
    shear, iso = shear_moments(x, y, fluid_rows, row_start, neighbours, re, periodic,
                               period)
    indices = np.empty(counts[m], np.uint32)
    bxx = np.empty(counts[m])
    bxy = np.empty(counts[m])
    byy = np.empty(counts[m])
    kx = np.zeros(m)
    ky = np.zeros(m)
    for a in prange(m):
        i = fluid_rows[a]
        pos = counts[a] + 1
        dxx = 0.0
        dxy = 0.0
        dyy = 0.0
        coef_i = 2.0 * DIM / moment[a]
        tcoef_i = 2.0 / shear[a]
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            r = np.sqrt(dx * dx + dy * dy)
            w = weight(r, re)
            if w <= 0.0:
                continue
            ex = dx / r
            ey = dy / r
            role, mu_ij, g = neighbour_role(kind, x, y, mu, i, j, W, l0, inlet_x)
            phi = isotropy_factor(iso[a], ex, ey)
            if role == FLUID:
                b = fluid_index[j]
                lap = 4.0 * DIM / (moment[a] + moment[b]) * w
                ten = 4.0 / (shear[a] + shear[b]) * w
                phi = 0.5 * (phi + isotropy_factor(iso[b], ex, ey))  # symmetric K
            else:
                f = w * g
                lap = coef_i * f
                ten = tcoef_i * f
            ten *= (mu_ij - mu_min) * phi
            cxx = lap * mu_min + ten * ex * ex
            cxy = ten * ex * ey
            cyy = lap * mu_min + ten * ey * ey
            dxx += cxx
            dxy += cxy
            dyy += cyy
            if role == FLUID:
                indices[pos] = b
                bxx[pos] = -cxx
                bxy[pos] = -cxy
                byy[pos] = -cyy
                pos += 1
            elif role == WALL:
                kx[a] -= cxx * wall_kick[i]
                ky[a] -= cxy * wall_kick[i]
            else:
                kx[a] += cxx * u[j] + cxy * v[j]
                ky[a] += cxy * u[j] + cyy * v[j]
        p0 = counts[a]
        indices[p0] = a
        bxx[p0] = dxx + mass[a]
        bxy[p0] = dxy
        byy[p0] = dyy + mass[a]
    return counts, indices, bxx, bxy, byy, kx, ky
