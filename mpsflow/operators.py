"""MPS particle-interaction operators, each one equation of the paper (Section 2.2).

All take the CSR neighbour list of neighbors.py; `n0` and `lam` are the reference number
density and lambda of the perfect lattice (kernel.lattice_constants), d = 2.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import weight
from .neighbors import separation

DIM = 2.0


@njit(parallel=True, cache=True)
def number_density(x, y, row_start, neighbours, re, periodic, period):
    """Eq. (2.4): n_i = sum_{j != i} w(|r_j - r_i|)."""
    n = x.size
    out = np.zeros(n)
    for i in prange(n):
        s = 0.0
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            s += weight(np.sqrt(dx * dx + dy * dy), re)
        out[i] = s
    return out


@njit(parallel=True, cache=True)
def gradient(f, has_value, x, y, row_start, neighbours, re, n0, periodic, period, rows,
             use_minimum, corrected=False, pair_w=None):
    """Eqs. (2.7)-(2.8): (grad f)_i = d/n0 sum_j (f_j - f*_i) r_ij / |r_ij|^2 w_ij.

    use_minimum: f*_i is the minimum of f over i and its neighbours within re (Eq. 2.8),
    which keeps the pairwise forces repulsive; otherwise f*_i = f_i (Eq. B.2).  Only
    particles with has_value take part (dummy wall particles carry no pressure).
    Evaluated for the particle indices in `rows`.

    corrected: d/n0 I becomes the inverse of the particle's own moment matrix
    C_i = sum_j w_ij r_ij r_ij^T / |r_ij|^2 (n0/d I on the lattice), so that a linear f
    is differentiated exactly on any arrangement.  Why: d/n0 is right only on the
    lattice; the compressed wall rows of the developed channel (4.7 % above one
    particle per l0^2) read a streamwise pressure force 4.5 % above -G/rho with it.
    A matrix whose determinant is under a tenth of the lattice's keeps d/n0.
    pair_w: the weight of each list entry at these positions, if already computed.
    """
    m = rows.size
    gx = np.zeros(m)
    gy = np.zeros(m)
    lattice_det = (n0 / DIM) ** 2
    for a in prange(m):
        i = rows[a]
        # one pass: sum_j (f_j - f*) e_j = sum_j f_j e_j - f* sum_j e_j, with f* the
        # minimum over the same neighbours, found on the way
        fmin = f[i]
        sfx = 0.0
        sfy = 0.0
        s1x = 0.0
        s1y = 0.0
        cxx = 0.0
        cxy = 0.0
        cyy = 0.0
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            if not has_value[j]:
                continue
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            r2 = dx * dx + dy * dy
            if pair_w is None:
                w = weight(np.sqrt(r2), re)
            else:  # the weights of this list at these positions, computed before
                w = pair_w[k]
            if w > 0.0:
                wr = w / r2
                sfx += f[j] * wr * dx
                sfy += f[j] * wr * dy
                s1x += wr * dx
                s1y += wr * dy
                if use_minimum and f[j] < fmin:
                    fmin = f[j]
                if corrected:
                    cxx += wr * dx * dx
                    cxy += wr * dx * dy
                    cyy += wr * dy * dy
        sx = sfx - fmin * s1x
        sy = sfy - fmin * s1y
        det = cxx * cyy - cxy * cxy
        if corrected and det > 0.1 * lattice_det:
            gx[a] = (cyy * sx - cxy * sy) / det
            gy[a] = (cxx * sy - cxy * sx) / det
        else:
            gx[a] = DIM / n0 * sx
            gy[a] = DIM / n0 * sy
    return gx, gy


@njit(parallel=True, cache=True)
def laplacian(f, x, y, row_start, neighbours, re, n0, lam, periodic, period, rows):
    """Eq. (2.11): (lap f)_i = 2d/(n0 lambda) sum_j (f_j - f_i) w_ij."""
    m = rows.size
    out = np.zeros(m)
    for a in prange(m):
        i = rows[a]
        s = 0.0
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            s += (f[j] - f[i]) * weight(np.sqrt(dx * dx + dy * dy), re)
        out[a] = 2.0 * DIM / (n0 * lam) * s
    return out


def divergence(u, v, x, y, row_start, neighbours, re, n0, periodic, period, rows,
               corrected=False):
    """MPS divergence, the dot product form of Eq. (2.6) averaged as in Eq. (2.7):
    (div u)_i = d/n0 sum_j (u_j - u_i) . r_ij / |r_ij|^2 w_ij  (used by the mixed source).

    corrected: the trace of B_i C_i^-1, with B_i = sum_j w_ij (u_j - u_i) r_ij^T / |r_ij|^2
    and C_i the moment matrix of `gradient`: exact for a linear velocity on any
    arrangement.  Why: in shear flow the lattice form reads du/dy times the off-diagonal
    moment sum_j w dx dy / r^2, which a sheared arrangement does not average to zero.

    Computed by `number_density_divergence`, the pass the solver takes."""
    return number_density_divergence(u, v, x, y, row_start, neighbours, re, n0, periodic,
                                     period, rows, corrected)[1]


@njit(parallel=True, cache=True)
def number_density_divergence(u, v, x, y, row_start, neighbours, re, n0, periodic, period,
                              rows, corrected):
    """`number_density` of every particle and `divergence` of the particles in rows, from
    one pass over the pairs (the mixed source needs both at r*; the number density's
    sums are those of `number_density`, in the same order).

    Also returns the pairs of the list that lie within re, with their weights, as a CSR
    list (near_start, near, near_w): the pressure matrix and gradient at the same
    positions take it.  Why: the list reaches re plus a skin, and 40 % of its entries
    (19.6 against 12 neighbours a particle on the lattice at re = 2 l0) weigh nothing."""
    n = x.size
    dens = np.zeros(n)
    div_all = np.zeros(n)
    pair_w = np.empty(neighbours.size)
    near_count = np.zeros(n + 1, np.int64)
    wanted = np.zeros(n, np.bool_)
    for a in range(rows.size):
        wanted[rows[a]] = True
    lattice_det = (n0 / DIM) ** 2
    for i in prange(n):
        s_n = 0.0
        s = 0.0
        bxx = 0.0
        bxy = 0.0
        byx = 0.0
        byy = 0.0
        cxx = 0.0
        cxy = 0.0
        cyy = 0.0
        count = 0
        want = wanted[i]
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            r2 = dx * dx + dy * dy
            w = weight(np.sqrt(r2), re)
            pair_w[k] = w
            s_n += w
            if w > 0.0:
                count += 1
            if want and w > 0.0:
                du = u[j] - u[i]
                dv = v[j] - v[i]
                s += (du * dx + dv * dy) / r2 * w
                if corrected:
                    wr = w / r2
                    bxx += wr * du * dx
                    bxy += wr * du * dy
                    byx += wr * dv * dx
                    byy += wr * dv * dy
                    cxx += wr * dx * dx
                    cxy += wr * dx * dy
                    cyy += wr * dy * dy
        dens[i] = s_n
        near_count[i + 1] = count
        if want:
            det = cxx * cyy - cxy * cxy
            if corrected and det > 0.1 * lattice_det:
                div_all[i] = (bxx * cyy - bxy * cxy - byx * cxy + byy * cxx) / det
            else:
                div_all[i] = DIM / n0 * s
    out = np.empty(rows.size)
    for a in range(rows.size):
        out[a] = div_all[rows[a]]
    for i in range(n):
        near_count[i + 1] += near_count[i]
    near = np.empty(near_count[n], neighbours.dtype)
    near_w = np.empty(near_count[n])
    for i in prange(n):
        c = near_count[i]
        for k in range(row_start[i], row_start[i + 1]):
            if pair_w[k] > 0.0:
                near[c] = neighbours[k]
                near_w[c] = pair_w[k]
                c += 1
    return dens, out, near_count, near, near_w
