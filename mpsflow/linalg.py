"""Sparse linear algebra in numba: CSR and 2 x 2 block-CSR products, and
Jacobi-preconditioned CG (the pressure of the periodic box).  The implicit viscous
step's CG with symmetric Gauss-Seidel is gauss_seidel.py.

Written in numba rather than calling scipy.sparse.linalg.cg because scipy's
per-iteration Python overhead dominated at 2e4 unknowns (a scipy SpMV is 0.26 ms,
a CG iteration about 0.4 ms).  The viscous solves take u and v as one system of 2n
unknowns (in the channel their residual is measured against the norm of both: the
cross-stream velocity is about 30 times smaller than the streamwise one).

Row products sum into two accumulators, even and odd entries: one sum waits on the
latency of each floating-point add (a row of 12-22 entries is one chain), two halve
the chain (measured on the pressure matrix at 2e4, one thread: 219 against 373 us a
product; four accumulators 297 us).

Every sum over all rows (dot products, norms) is taken in REDUCTION_BLOCKS fixed blocks
of rows, each summed in index order, and the blocks' sums then added in order: numba's
own prange reduction splits the rows by thread, so its rounding, and with it every
iterate of a solve, would change with the thread count.  Fixed blocks make a run's
numbers the same on any number of threads.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def row_dot(indptr, indices, data, x, i):
    """(A x)_i for CSR A, summed in two interleaved partial sums (see the module)."""
    lo = indptr[i]
    hi = indptr[i + 1]
    s0 = 0.0
    s1 = 0.0
    k = lo
    while k + 1 < hi:
        s0 += data[k] * x[indices[k]]
        s1 += data[k + 1] * x[indices[k + 1]]
        k += 2
    if k < hi:
        s0 += data[k] * x[indices[k]]
    return s0 + s1


@njit(parallel=True, cache=True)
def spmv(indptr, indices, data, x, out):
    for i in prange(out.size):
        out[i] = row_dot(indptr, indices, data, x, i)


REDUCTION_BLOCKS = 64  # the most threads a reduction shares out among


@njit(cache=True, inline="always")
def reduction_block(n, b):
    """Rows [lo, hi) of block b of REDUCTION_BLOCKS over n rows."""
    return n * b // REDUCTION_BLOCKS, n * (b + 1) // REDUCTION_BLOCKS


@njit(cache=True, inline="always")
def ordered_sum(parts):
    """The blocks' partial sums added in block order (a plain loop: numba leaves it
    serial)."""
    s = 0.0
    for k in range(parts.size):
        s += parts[k]
    return s


@njit(parallel=True, cache=True)
def vdot(a, b):
    n = a.size
    parts = np.empty(REDUCTION_BLOCKS)
    for blk in prange(REDUCTION_BLOCKS):
        lo, hi = reduction_block(n, blk)
        s = 0.0
        for i in range(lo, hi):
            s += a[i] * b[i]
        parts[blk] = s
    return ordered_sum(parts)


@njit(parallel=True, cache=True)
def _spmv_dot(indptr, indices, data, p, q):
    """q = A p; returns p . q."""
    n = p.size
    parts = np.empty(REDUCTION_BLOCKS)
    for blk in prange(REDUCTION_BLOCKS):
        lo, hi = reduction_block(n, blk)
        d = 0.0
        for i in range(lo, hi):
            s = row_dot(indptr, indices, data, p, i)
            q[i] = s
            d += p[i] * s
        parts[blk] = d
    return ordered_sum(parts)


@njit(parallel=True, cache=True)
def _update(x, r, z, p, q, alpha, inv_diag):
    """x += alpha p, r -= alpha q, z = D^-1 r; returns (r . z, r . r)."""
    n = x.size
    parts = np.empty((2, REDUCTION_BLOCKS))
    for blk in prange(REDUCTION_BLOCKS):
        lo, hi = reduction_block(n, blk)
        rz = 0.0
        rr = 0.0
        for i in range(lo, hi):
            x[i] += alpha * p[i]
            ri = r[i] - alpha * q[i]
            r[i] = ri
            zi = ri * inv_diag[i]
            z[i] = zi
            rz += ri * zi
            rr += ri * ri
        parts[0, blk] = rz
        parts[1, blk] = rr
    return ordered_sum(parts[0]), ordered_sum(parts[1])


@njit(parallel=True, cache=True)
def _direction(p, z, beta):
    for i in prange(p.size):
        p[i] = z[i] + beta * p[i]


@njit(cache=True)
def pcg(indptr, indices, data, b, x, tol, maxiter, singular):
    """Solve A x = b for symmetric positive (semi)definite A, in place from the guess x,
    by Jacobi-preconditioned CG (the pressure of the periodic box; the channel's takes
    the two-level preconditioner, coarse_grid.py).  singular: A has the constant null
    vector (a closed periodic box): b is projected onto the range and x returned with
    zero mean.  Returns (iterations, relative residual); the caller decides what a
    failed solve means.
    """
    n = b.size
    if singular:
        b = b - b.mean()
    inv_diag = np.ones(n)
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i and data[k] != 0.0:
                inv_diag[i] = 1.0 / data[k]
    r = np.empty(n)
    _spmv_dot(indptr, indices, data, x, r)
    r = b - r
    bnorm = max(np.sqrt(np.sum(b * b)), 1e-300)
    z = r * inv_diag
    p = z.copy()
    q = np.empty(n)
    rz = np.sum(r * z)
    res = np.sqrt(np.sum(r * r)) / bnorm
    it = 0
    while it < maxiter and res > tol:
        pq = _spmv_dot(indptr, indices, data, p, q)
        alpha = rz / pq if pq != 0.0 else 0.0
        rz_new, rr = _update(x, r, z, p, q, alpha, inv_diag)
        beta = rz_new / rz if rz != 0.0 else 0.0
        rz = rz_new
        _direction(p, z, beta)
        it += 1
        res = np.sqrt(rr) / bnorm
    if singular:
        x -= x.mean()
    return it, res


@njit(parallel=True, cache=True)
def block_spmv(indptr, indices, bxx, bxy, byy, p, out):
    """out = A p for the 2 x 2 block matrix (both of shape (n, 2))."""
    for i in prange(p.shape[0]):
        out[i, 0], out[i, 1] = entries_times(indices, bxx, bxy, byy, True, p, indptr[i],
                                             indptr[i + 1])


@njit(cache=True, inline="always")
def entries_times(idx, A, C, E, coupled, v, lo, hi):
    """Entries lo..hi of a row times v (n, 2): 2 x 2 blocks (A, C, E) if coupled, else
    the scalar A on both columns."""
    sx = 0.0
    sy = 0.0
    for k in range(lo, hi):
        j = idx[k]
        if coupled:
            sx += A[k] * v[j, 0] + C[k] * v[j, 1]
            sy += C[k] * v[j, 0] + E[k] * v[j, 1]
        else:
            sx += A[k] * v[j, 0]
            sy += A[k] * v[j, 1]
    return sx, sy
