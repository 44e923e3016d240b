"""MPS kernel: weight function and the reference constants of a perfect lattice."""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def weight(r, re):
    """Eq. (2.5): w(r) = re/r - 1 for 0 < r < re, else 0."""
    if r >= re or r <= 0.0:
        return 0.0
    return re / r - 1.0


def lattice_constants(re_over_l0: float):
    """n0 (Eq. 2.4) and lambda (Eq. 2.10) of an interior particle of a square lattice.

    Lengths in units of l0: lambda is returned in l0^2 and must be scaled by l0^2.
    Also returns the neighbour offsets and weights (for the von Neumann analysis).
    """
    reach = int(np.ceil(re_over_l0)) + 1
    offsets, weights = [], []
    for i in range(-reach, reach + 1):
        for j in range(-reach, reach + 1):
            r = float(np.hypot(i, j))
            if (i, j) != (0, 0) and r < re_over_l0:
                offsets.append((i, j))
                weights.append(re_over_l0 / r - 1.0)
    w = np.array(weights)
    r2 = np.array([i * i + j * j for i, j in offsets], dtype=float)
    n0 = float(w.sum())
    lam = float((w * r2).sum() / w.sum())
    return n0, lam, offsets, w
