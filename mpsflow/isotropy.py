"""Fourth-moment isotropy of a particle's neighbourhood, for the e e^T part of the
Newtonian stress (viscosity.stress_operator).

A pair operator sum_j m_j e e^T (u_j - u_i) reads second derivatives through the
neighbourhood's fourth moments sum_j w r^2 e e e e.  An isotropic neighbourhood holds
them as Q (delta delta + delta delta + delta delta); the square lattice that the inlet
feeds in does not (sum w r^2 e_x^4 = 2.83 against 3 Q = 2.49 at re = 2 l0), and the
difference is the fourth angular harmonic of the weights m_j = w_ij r_ij^2.  Each
particle gets a factor phi_i(t) = 1 + c_0 cos 4t + c_1 sin 4t on its pairs' weights that
takes that harmonic out (on the lattice phi = 1 - 0.093 cos 4t).  The second harmonic,
which the neighbourhood's second moments carry too, is left as the Laplacian leaves it.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from .kernel import weight
from .neighbors import separation

ISOTROPY_DAMPING = 0.1  # of isotropy_coefficients, relative to the neighbourhood's sum ...
ISOTROPY_MAX = 0.3  # ... and the most |c| it gives: phi stays within 0.7-1.3


@njit(cache=True, inline="always")
def fourth_harmonics(ex, ey):
    """cos 4t, sin 4t of the direction (ex, ey) = (cos t, sin t)."""
    c2 = ex * ex - ey * ey
    s2 = 2.0 * ex * ey
    return c2 * c2 - s2 * s2, 2.0 * s2 * c2


@njit(cache=True)
def isotropy_coefficients(g00, g01, g11, h0, h1, total):
    """The (c_0, c_1) of phi(t) = 1 + c_0 cos 4t + c_1 sin 4t that takes the fourth
    angular harmonic out of a neighbourhood's weights, sum_j m_j phi(t_j) h(t_j) = 0
    with m_j = w_ij r_ij^2 and h = fourth_harmonics (g = sum_j m_j h h^T, the Gram
    matrix; (h0, h1) = sum_j m_j h; total = sum_j m_j), as damped least squares,
    (g^2 + (ISOTROPY_DAMPING total)^2) c = -g (h0, h1).  Why damped: near the lattice
    one harmonic is nearly absent (sin 4t is, on the square lattice itself), and its
    coefficient, a ratio of two small sums, swung phi below zero on a lattice jittered
    by 0.05 l0; damped, the lattice's harmonic falls from 0.094 to 0.0009 of the total.
    Where few neighbours carry the harmonic, |c| is capped at ISOTROPY_MAX (the
    lattice's is 0.093), so that no pair's weight is more than reshaped."""
    eps2 = (ISOTROPY_DAMPING * total) ** 2
    a = g00 * g00 + g01 * g01 + eps2
    b = g00 * g01 + g01 * g11
    d = g01 * g01 + g11 * g11 + eps2
    r0 = g00 * h0 + g01 * h1
    r1 = g01 * h0 + g11 * h1
    det = a * d - b * b
    if det <= 0.0:
        return 0.0, 0.0
    c0 = -(d * r0 - b * r1) / det
    c1 = -(a * r1 - b * r0) / det
    size = np.sqrt(c0 * c0 + c1 * c1)
    if size > ISOTROPY_MAX:
        c0 *= ISOTROPY_MAX / size
        c1 *= ISOTROPY_MAX / size
    return c0, c1


@njit(cache=True, inline="always")
def isotropy_factor(coef, ex, ey):
    """phi = 1 + c_0 cos 4t + c_1 sin 4t of one particle's isotropy coefficients."""
    c4, s4 = fourth_harmonics(ex, ey)
    return 1.0 + coef[0] * c4 + coef[1] * s4


@njit(parallel=True, cache=True)
def shear_moments(x, y, fluid_rows, row_start, neighbours, re, periodic, period):
    """stress_operator's normalisation of each fluid row: its isotropy coefficients
    (m x 2, isotropy_coefficients over m_j = w_ij r_ij^2) and
    Q_i = sum_j phi_i(t_j) w_ij r_ij^2 e_x^2 e_y^2."""
    m = fluid_rows.size
    q_sum = np.zeros(m)
    iso = np.zeros((m, 2))
    for a in prange(m):
        i = fluid_rows[a]
        g00 = 0.0
        g01 = 0.0
        g11 = 0.0
        h0 = 0.0
        h1 = 0.0
        total = 0.0
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            r2 = dx * dx + dy * dy
            r = np.sqrt(r2)
            w = weight(r, re)
            if w > 0.0:
                c4, s4 = fourth_harmonics(dx / r, dy / r)
                m_j = w * r2
                total += m_j
                h0 += m_j * c4
                h1 += m_j * s4
                g00 += m_j * c4 * c4
                g01 += m_j * c4 * s4
                g11 += m_j * s4 * s4
        c0, c1 = isotropy_coefficients(g00, g01, g11, h0, h1, total)
        q = 0.0
        for k in range(row_start[i], row_start[i + 1]):
            j = neighbours[k]
            dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
            r2 = dx * dx + dy * dy
            r = np.sqrt(r2)
            w = weight(r, re)
            if w > 0.0:
                c4, s4 = fourth_harmonics(dx / r, dy / r)
                q += (1.0 + c0 * c4 + c1 * s4) * w * dx * dx * dy * dy / r2
        q_sum[a] = q
        iso[a, 0] = c0
        iso[a, 1] = c1
    return q_sum, iso


def lattice_isotropy(offsets, weights) -> np.ndarray:
    """isotropy_coefficients of an interior particle of the square lattice (offsets in
    l0 and their weights, kernel.lattice_constants)."""
    g = np.zeros((2, 2))
    h = np.zeros(2)
    total = 0.0
    for (ox, oy), w in zip(offsets, weights):
        r = np.hypot(ox, oy)
        harm = np.array(fourth_harmonics(ox / r, oy / r))
        g += w * r * r * np.outer(harm, harm)
        h += w * r * r * harm
        total += w * r * r
    return np.array(isotropy_coefficients(g[0, 0], g[0, 1], g[1, 1], h[0], h[1], total))
