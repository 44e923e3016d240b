"""Sparse linear algebra in numba: CSR matrix-vector product and Jacobi-preconditioned CG.

Written in numba rather than calling scipy.sparse.linalg.cg because the per-iteration
Python overhead of scipy dominated at 2e4 unknowns (NOTES: SpMV 0.26 ms, CG iteration
about 0.4 ms); see `mpsflow bench` for the measured step cost.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True)
def spmv(indptr, indices, data, x, out):
    for i in prange(out.size):
        s = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            s += data[k] * x[indices[k]]
        out[i] = s


@njit(parallel=True, cache=True)
def _dot(a, b):
    s = 0.0
    for i in prange(a.size):
        s += a[i] * b[i]
    return s


@njit(cache=True)
def pcg(indptr, indices, data, b, x, tol, maxiter, singular):
    """Solve A x = b for symmetric positive (semi)definite A, in place from the guess x.

    singular: A has the constant null vector (a closed periodic box); b is projected
    onto the range and x is returned with zero mean.  Returns (iterations, relative
    residual); the caller decides what a failed solve means.
    """
    n = b.size
    if singular:
        b = b - b.mean()
    diag = np.ones(n)
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i and data[k] != 0.0:
                diag[i] = data[k]
    r = np.empty(n)
    spmv(indptr, indices, data, x, r)
    for i in range(n):
        r[i] = b[i] - r[i]
    bnorm = np.sqrt(_dot(b, b))
    if bnorm == 0.0:
        x[:] = 0.0
        return 0, 0.0
    z = r / diag
    p = z.copy()
    rz = _dot(r, z)
    q = np.empty(n)
    it = 0
    res = np.sqrt(_dot(r, r)) / bnorm
    while it < maxiter and res > tol:
        spmv(indptr, indices, data, p, q)
        alpha = rz / _dot(p, q)
        for i in range(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * q[i]
        for i in range(n):
            z[i] = r[i] / diag[i]
        rz_new = _dot(r, z)
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = z[i] + beta * p[i]
        it += 1
        res = np.sqrt(_dot(r, r)) / bnorm
    if singular:
        x -= x.mean()
    return it, res
