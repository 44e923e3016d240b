"""Sparse linear algebra in numba: CSR products, Jacobi-preconditioned CG (the pressure
of the periodic box) and CG with symmetric Gauss-Seidel (the implicit viscous step).

Written in numba rather than calling scipy.sparse.linalg.cg because scipy's
per-iteration Python overhead dominated at 2e4 unknowns (a scipy SpMV is 0.26 ms,
a CG iteration about 0.4 ms).  The viscous solves take u and v as one system of 2n
unknowns (in the channel their residual is measured against the norm of both: the
cross-stream velocity is about 30 times smaller than the streamwise one).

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
def _spmv_dot(indptr, indices, data, p, q):
    """q = A p; returns p . q."""
    d = 0.0
    for i in prange(p.size):
        s = row_dot(indptr, indices, data, p, i)
        q[i] = s
        d += p[i] * s
    return d


@njit(parallel=True, cache=True)
def _update(x, r, z, p, q, alpha, inv_diag):
    """x += alpha p, r -= alpha q, z = D^-1 r; returns (r . z, r . r)."""
    rz = 0.0
    rr = 0.0
    for i in prange(x.size):
        x[i] += alpha * p[i]
        ri = r[i] - alpha * q[i]
        r[i] = ri
        zi = ri * inv_diag[i]
        z[i] = zi
        rz += ri * zi
        rr += ri * ri
    return rz, rr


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
        out[i, 0], out[i, 1] = _entries_times(indices, bxx, bxy, byy, True, p, indptr[i],
                                              indptr[i + 1])


@njit(parallel=True, cache=True)
def _triangles(indptr, indices, bxx, bxy, byy, coupled):
    """The rows' entries reordered as [diagonal, columns below it, columns above it];
    returns the reordered arrays and where each row's upper part starts."""
    n = indptr.size - 1
    idx = np.empty_like(indices)
    a = np.empty_like(bxx)
    c = np.empty_like(bxy) if coupled else np.empty(0)
    e = np.empty_like(byy) if coupled else a
    upper = np.empty(n, np.int64)
    for i in prange(n):
        lo, hi = indptr[i], indptr[i + 1]
        k = lo + 1
        for side in range(2):
            for kk in range(lo, hi):
                j = indices[kk]
                if j == i:
                    if side == 0:
                        idx[lo] = j
                        a[lo] = bxx[kk]
                        if coupled:
                            c[lo] = bxy[kk]
                            e[lo] = byy[kk]
                elif (j < i) == (side == 0):
                    idx[k] = j
                    a[k] = bxx[kk]
                    if coupled:
                        c[k] = bxy[kk]
                        e[k] = byy[kk]
                    k += 1
            if side == 0:
                upper[i] = k
    return idx, a, c, e, upper


@njit(cache=True)
def pcg_sgs(indptr, indices, bxx, bxy, byy, b, x, tol, maxiter, coupled):
    """Solve A X = B in place from the guess X: CG preconditioned by symmetric
    Gauss-Seidel, applied with Eisenstat's trick.  b and x have shape (n, 2).

    A is symmetric positive definite, every row holding its diagonal: with coupled, a
    matrix of symmetric 2 x 2 blocks (block CSR: bxx, bxy, byy); without, the scalar CSR
    bxx applied to both columns (bxy and byy are not read).  The residual is
    measured against the norm of all of B.  Returns (iterations, relative residual).

    Why: the implicit viscous system is mass + dt K with nu dt / l0^2 up to 34 (problem 3's
    viscous phase); its smooth error decays slowly under Jacobi (54-64 iterations a step
    at 2e4, 1e-5).  Symmetric Gauss-Seidel needs 22-26.  With D the block diagonal and L the
    strictly lower part, M = (D + L) D^-1 (D + L^T), and CG runs on
    A' = (D + L)^-1 A (D + L^T)^-1 with the preconditioner D; since
    A = (D + L) + (D + L^T) - D, A' p = t + (D + L)^-1 (p - D t) with t = (D + L^T)^-1 p:
    one backward and one forward sweep, together one pass over the matrix, where Jacobi
    takes one product.  x gathers the steps of t.  The residual of A X = B is not carried
    (it would take another pass): the transformed residual's D-norm, scaled by its ratio
    to the true one, says when to compute the true one, and that is what is returned.
    The sweeps run in sequence; the product and the reordering run on all threads.
    """
    n = b.shape[0]
    idx, A, C, E, upper = _triangles(indptr, indices, bxx, bxy, byy, coupled)
    dg = np.empty((n, 3))  # D blocks (xx, xy, yy), contiguous for the sweeps
    inv = np.empty((n, 3))  # and their inverses
    for i in range(n):
        k = indptr[i]
        a = A[k]
        cc = C[k] if coupled else 0.0
        d = E[k]
        det = a * d - cc * cc
        inv[i, 0] = d / det
        inv[i, 1] = -cc / det
        inv[i, 2] = a / det
        dg[i, 0] = a
        dg[i, 1] = cc
        dg[i, 2] = d
    r = np.empty((n, 2))
    _residual_blocks(indptr, idx, A, C, E, coupled, b, x, r)
    bnorm = max(np.sqrt(np.sum(b * b)), 1e-300)
    res = np.sqrt(np.sum(r * r)) / bnorm
    if res <= tol or maxiter == 0:
        return 0, res
    # rt = (D + L)^-1 r (forward sweep), z = D rt
    rt = r  # the sweep overwrites r row by row, after its last read of it
    z = np.empty((n, 2))
    rz = 0.0
    for i in range(n):
        sx, sy = _entries_times(idx, A, C, E, coupled, rt, indptr[i] + 1, upper[i])
        hx, hy = _block_times(inv, i, r[i, 0] - sx, r[i, 1] - sy)
        rt[i, 0] = hx
        rt[i, 1] = hy
        zx, zy = _block_times(dg, i, hx, hy)
        z[i, 0] = zx
        z[i, 1] = zy
        rz += hx * zx + hy * zy
    scale = res / np.sqrt(rz)
    p = np.zeros((n, 2))
    t = np.zeros((n, 2))
    s = np.empty((n, 2))
    beta = 0.0
    it = 0
    while it < maxiter:
        # backward sweep: p = z + beta p, (D + L^T) t = p, s = p - D t
        for i in range(n - 1, -1, -1):
            px = z[i, 0] + beta * p[i, 0]
            py = z[i, 1] + beta * p[i, 1]
            p[i, 0] = px
            p[i, 1] = py
            sx, sy = _entries_times(idx, A, C, E, coupled, t, upper[i], indptr[i + 1])
            tx, ty = _block_times(inv, i, px - sx, py - sy)
            t[i, 0] = tx
            t[i, 1] = ty
            dx, dy = _block_times(dg, i, tx, ty)
            s[i, 0] = px - dx
            s[i, 1] = py - dy
        # forward sweep: s = (D + L)^-1 s; A' p = t + s
        pq = 0.0
        for i in range(n):
            sx, sy = _entries_times(idx, A, C, E, coupled, s, indptr[i] + 1, upper[i])
            hx, hy = _block_times(inv, i, s[i, 0] - sx, s[i, 1] - sy)
            s[i, 0] = hx
            s[i, 1] = hy
            pq += p[i, 0] * (t[i, 0] + hx) + p[i, 1] * (t[i, 1] + hy)
        alpha = rz / pq if pq != 0.0 else 0.0
        rz_new = 0.0
        for i in range(n):
            x[i, 0] += alpha * t[i, 0]
            x[i, 1] += alpha * t[i, 1]
            hx = rt[i, 0] - alpha * (t[i, 0] + s[i, 0])
            hy = rt[i, 1] - alpha * (t[i, 1] + s[i, 1])
            rt[i, 0] = hx
            rt[i, 1] = hy
            zx, zy = _block_times(dg, i, hx, hy)
            z[i, 0] = zx
            z[i, 1] = zy
            rz_new += hx * zx + hy * zy
        beta = rz_new / rz if rz != 0.0 else 0.0
        rz = rz_new
        it += 1
        if scale * np.sqrt(max(rz, 0.0)) <= tol or it == maxiter:
            _residual_blocks(indptr, idx, A, C, E, coupled, b, x, s)
            res = np.sqrt(np.sum(s * s)) / bnorm
            if res <= tol:
                break
            scale = res / np.sqrt(max(rz, 1e-300))
    return it, res


@njit(cache=True, inline="always")
def _block_times(m, i, rx, ry):
    """The symmetric 2 x 2 block m[i] (xx, xy, yy) times (rx, ry)."""
    return m[i, 0] * rx + m[i, 1] * ry, m[i, 1] * rx + m[i, 2] * ry


@njit(cache=True, inline="always")
def _entries_times(idx, A, C, E, coupled, v, lo, hi):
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


@njit(parallel=True, cache=True)
def _residual_blocks(indptr, idx, A, C, E, coupled, b, x, out):
    """out = b - A x."""
    for i in prange(b.shape[0]):
        sx, sy = _entries_times(idx, A, C, E, coupled, x, indptr[i], indptr[i + 1])
        out[i, 0] = b[i, 0] - sx
        out[i, 1] = b[i, 1] - sy
