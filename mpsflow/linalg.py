"""Sparse linear algebra in numba: CSR products and a Jacobi-preconditioned block CG.

Written in numba rather than calling scipy.sparse.linalg.cg because scipy's
per-iteration Python overhead dominated at 2e4 unknowns (a scipy SpMV is 0.26 ms,
a CG iteration about 0.4 ms).  Each iteration is three fused parallel
loops; several right-hand sides with one matrix (the two velocity components of the
implicit viscous step) share every pass over the matrix.

Row products sum into two accumulators, even and odd entries: one sum waits on the
latency of each floating-point add (a row of 12-22 entries is one chain), two halve
the chain (measured on the pressure matrix at 2e4, one thread: 219 against 373 us a
product; four accumulators 297 us).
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


@njit(cache=True, inline="always")
def row_dot2(indptr, indices, data, p, i):
    """(A p)_i for both columns of p (n, 2), two partial sums per column."""
    lo = indptr[i]
    hi = indptr[i + 1]
    a0 = 0.0
    a1 = 0.0
    b0 = 0.0
    b1 = 0.0
    k = lo
    while k + 1 < hi:
        j = indices[k]
        jj = indices[k + 1]
        a0 += data[k] * p[j, 0]
        b0 += data[k] * p[j, 1]
        a1 += data[k + 1] * p[jj, 0]
        b1 += data[k + 1] * p[jj, 1]
        k += 2
    if k < hi:
        j = indices[k]
        a0 += data[k] * p[j, 0]
        b0 += data[k] * p[j, 1]
    return a0 + a1, b0 + b1


@njit(parallel=True, cache=True)
def spmv(indptr, indices, data, x, out):
    for i in prange(out.size):
        out[i] = row_dot(indptr, indices, data, x, i)


@njit(parallel=True, cache=True)
def vdot(a, b):
    s = 0.0
    for i in prange(a.size):
        s += a[i] * b[i]
    return s


@njit(parallel=True, cache=True)
def _spmv_block_dot(indptr, indices, data, p, q, pq):
    """q = A p for the (one or two) columns of p, and pq[c] = p[:, c] . q[:, c]."""
    n, m = p.shape
    d0 = 0.0
    d1 = 0.0
    for i in prange(n):
        if m == 2:
            s0, s1 = row_dot2(indptr, indices, data, p, i)
            q[i, 1] = s1
            d1 += p[i, 1] * s1
        else:
            s0 = row_dot(indptr, indices, data, p[:, 0], i)
        q[i, 0] = s0
        d0 += p[i, 0] * s0
    pq[0] = d0
    if m == 2:
        pq[1] = d1


@njit(parallel=True, cache=True)
def _update(x, r, z, p, q, alpha, inv_diag, rz, rr):
    n, m = x.shape
    rz0 = 0.0
    rz1 = 0.0
    rr0 = 0.0
    rr1 = 0.0
    for i in prange(n):
        x[i, 0] += alpha[0] * p[i, 0]
        ri = r[i, 0] - alpha[0] * q[i, 0]
        r[i, 0] = ri
        zi = ri * inv_diag[i]
        z[i, 0] = zi
        rz0 += ri * zi
        rr0 += ri * ri
        if m == 2:
            x[i, 1] += alpha[1] * p[i, 1]
            ri = r[i, 1] - alpha[1] * q[i, 1]
            r[i, 1] = ri
            zi = ri * inv_diag[i]
            z[i, 1] = zi
            rz1 += ri * zi
            rr1 += ri * ri
    rz[0] = rz0
    rr[0] = rr0
    if m == 2:
        rz[1] = rz1
        rr[1] = rr1


@njit(parallel=True, cache=True)
def _direction(p, z, beta):
    n, m = p.shape
    for i in prange(n):
        for c in range(m):
            p[i, c] = z[i, c] + beta[c] * p[i, c]


@njit(cache=True)
def pcg(indptr, indices, data, b, x, tol, maxiter, singular, shared_norm=False):
    """Solve A X = B for symmetric positive (semi)definite A, in place from the guess X.

    b, x have shape (n, m): m right-hand sides iterated together, each with its own
    CG coefficients.  singular: A has the constant null vector (a closed periodic box):
    B is projected onto the range and X returned with zero mean.  shared_norm: the
    columns are components of one vector field and each residual is measured against
    the norm of all of B (the cross-stream velocity of a channel is about 30 times
    smaller than the streamwise one; measured against its own norm it needed 20.6
    iterations where the streamwise component needed 16.2, at W/l0 = 40).  Returns
    (iterations, worst relative residual); the caller decides what a failed solve means.
    """
    n, m = b.shape
    if m > 2:
        raise ValueError("pcg takes one or two right-hand sides")
    b = b.copy()
    if singular:
        for c in range(m):
            b[:, c] -= b[:, c].mean()
    inv_diag = np.ones(n)
    for i in range(n):
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i and data[k] != 0.0:
                inv_diag[i] = 1.0 / data[k]
    r = np.empty((n, m))
    _spmv_block_dot(indptr, indices, data, x, r, np.empty(m))
    r = b - r
    bnorm = np.empty(m)
    for c in range(m):
        bnorm[c] = max(np.sqrt(np.sum(b[:, c] ** 2)), 1e-300)
    if shared_norm:
        total = np.sqrt(np.sum(bnorm ** 2))
        for c in range(m):
            bnorm[c] = total
    z = np.empty((n, m))
    for i in range(n):
        for c in range(m):
            z[i, c] = r[i, c] * inv_diag[i]
    p = z.copy()
    q = np.empty((n, m))
    rz = np.empty(m)
    rr = np.empty(m)
    for c in range(m):
        rz[c] = np.sum(r[:, c] * z[:, c])
        rr[c] = np.sum(r[:, c] ** 2)
    pq = np.empty(m)
    alpha = np.zeros(m)
    beta = np.zeros(m)
    rz_new = np.empty(m)
    it = 0
    res = np.max(np.sqrt(rr) / bnorm)
    while it < maxiter and res > tol:
        _spmv_block_dot(indptr, indices, data, p, q, pq)
        for c in range(m):
            # a converged column stops moving (alpha = 0) while the others go on
            alpha[c] = rz[c] / pq[c] if (pq[c] != 0.0 and np.sqrt(rr[c]) / bnorm[c] > tol) else 0.0
        _update(x, r, z, p, q, alpha, inv_diag, rz_new, rr)
        for c in range(m):
            beta[c] = rz_new[c] / rz[c] if rz[c] != 0.0 else 0.0
            rz[c] = rz_new[c]
        _direction(p, z, beta)
        it += 1
        res = np.max(np.sqrt(rr) / bnorm)
    if singular:
        for c in range(m):
            x[:, c] -= x[:, c].mean()
    return it, res


@njit(cache=True, inline="always")
def _block_row(indptr, indices, bxx, bxy, byy, p, i):
    """(A p)_i for the symmetric 2 x 2 block matrix A (block CSR), p of shape (n, 2)."""
    sx = 0.0
    sy = 0.0
    for k in range(indptr[i], indptr[i + 1]):
        j = indices[k]
        px = p[j, 0]
        py = p[j, 1]
        sx += bxx[k] * px + bxy[k] * py
        sy += bxy[k] * px + byy[k] * py
    return sx, sy


@njit(parallel=True, cache=True)
def block_spmv(indptr, indices, bxx, bxy, byy, p, out):
    """out = A p for the 2 x 2 block matrix (both of shape (n, 2))."""
    for i in prange(p.shape[0]):
        out[i, 0], out[i, 1] = _block_row(indptr, indices, bxx, bxy, byy, p, i)


@njit(parallel=True, cache=True)
def _block_spmv_dot(indptr, indices, bxx, bxy, byy, p, q):
    d = 0.0
    for i in prange(p.shape[0]):
        sx, sy = _block_row(indptr, indices, bxx, bxy, byy, p, i)
        q[i, 0] = sx
        q[i, 1] = sy
        d += p[i, 0] * sx + p[i, 1] * sy
    return d


@njit(parallel=True, cache=True)
def _block_update(x, r, z, p, q, alpha, inv):
    """x += alpha p, r -= alpha q, z = D^-1 r (2 x 2 blocks); returns (r . z, r . r)."""
    rz = 0.0
    rr = 0.0
    for i in prange(x.shape[0]):
        x[i, 0] += alpha * p[i, 0]
        x[i, 1] += alpha * p[i, 1]
        rx = r[i, 0] - alpha * q[i, 0]
        ry = r[i, 1] - alpha * q[i, 1]
        r[i, 0] = rx
        r[i, 1] = ry
        zx = inv[i, 0] * rx + inv[i, 1] * ry
        zy = inv[i, 1] * rx + inv[i, 2] * ry
        z[i, 0] = zx
        z[i, 1] = zy
        rz += rx * zx + ry * zy
        rr += rx * rx + ry * ry
    return rz, rr


@njit(cache=True)
def pcg_coupled(indptr, indices, bxx, bxy, byy, b, x, tol, maxiter):
    """Solve A X = B in place from the guess X, A symmetric positive definite with 2 x 2
    blocks (u and v of one particle coupled), b and x of shape (n, 2): CG on the 2n
    unknowns, preconditioned by the inverse diagonal blocks.  The residual is measured
    against the norm of all of B.  Returns (iterations, relative residual)."""
    n = b.shape[0]
    inv = np.empty((n, 3))
    for i in range(n):
        k = indptr[i]  # the diagonal block comes first
        a, c, d = bxx[k], bxy[k], byy[k]
        det = a * d - c * c
        inv[i, 0] = d / det
        inv[i, 1] = -c / det
        inv[i, 2] = a / det
    r = np.empty((n, 2))
    block_spmv(indptr, indices, bxx, bxy, byy, x, r)
    r = b - r
    bnorm = max(np.sqrt(np.sum(b * b)), 1e-300)
    z = np.empty((n, 2))
    for i in range(n):
        z[i, 0] = inv[i, 0] * r[i, 0] + inv[i, 1] * r[i, 1]
        z[i, 1] = inv[i, 1] * r[i, 0] + inv[i, 2] * r[i, 1]
    p = z.copy()
    q = np.empty((n, 2))
    rz = np.sum(r * z)
    res = np.sqrt(np.sum(r * r)) / bnorm
    it = 0
    while it < maxiter and res > tol:
        pq = _block_spmv_dot(indptr, indices, bxx, bxy, byy, p, q)
        alpha = rz / pq if pq != 0.0 else 0.0
        rz_new, rr = _block_update(x, r, z, p, q, alpha, inv)
        beta = rz_new / rz if rz != 0.0 else 0.0
        rz = rz_new
        _direction(p, z, np.array([beta, beta]))
        it += 1
        res = np.sqrt(rr) / bnorm
    return it, res
