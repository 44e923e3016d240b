"""CG with symmetric Gauss-Seidel: the implicit viscous step's solve (pcg_sgs), its
sweeps shared out among threads by strips across x."""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .linalg import REDUCTION_BLOCKS, entries_times, ordered_sum, reduction_block


# a strip's least width over the coupling radius, less one: far above the rounding of
# x (1e-16 of the span) and of r at the kernel's edge, far below a strip's share of it
STRIP_MARGIN = 1e-6


def strips_along(x, lo, hi, width):
    """Each x's strip of [lo, hi] cut into the most strips that are all wider than width
    by a margin beyond rounding (x beyond either end joins the end strip), and their
    number: the blocks of pcg_sgs's sweeps, with width the matrix's coupling radius.

    Wider by a margin, not at least as wide: lattice columns sit on the strip edges when
    the span is a whole number of widths (or a whole number and a rounding more), and a
    column that rounds into the strip below would then couple, at r = re less a
    rounding, with the strip two above.  The strips depend on the geometry alone, never
    on the thread count, so that every thread count sweeps the rows in one order and
    computes the same numbers."""
    n = max(1, int(math.floor((hi - lo) / (width * (1.0 + STRIP_MARGIN)))))
    strip = np.floor((x - lo) * (n / (hi - lo))).astype(np.int64)
    np.clip(strip, 0, n - 1, out=strip)
    return strip, n


# strips of one colour swept together, their rows interleaved: a strip's rows in index
# order are mostly neighbours of the rows just before them, and a row that waits on the
# one before it stalls the pipeline (problem 3's system at 2e4, one thread: a sweep
# strip by strip took 48 % longer than in index order, four strips interleaved 6 %)
INTERLEAVED_STRIPS = 4


@njit(cache=True)
def sweep_order(strip, n_strips):
    """The order in which the Gauss-Seidel sweeps visit the rows.  Strips are grouped by
    colour: even strips, odd strips, and the last strip alone if their number is odd,
    so that a periodic wrap never joins two strips of one colour.  Within a colour, runs
    of INTERLEAVED_STRIPS strips form blocks, each block's strips visited in turn row by
    row (each strip's rows in index order); rows of one colour do not couple, so this is
    the strip-by-strip order's sweep.  Returns (order, block_ptr, colour_ptr, rank):
    order[block_ptr[b]:block_ptr[b + 1]] are the rows of block b, colour_ptr the first
    block of each colour, rank[i] the position of row i in order."""
    n = strip.size
    colours = 2 if n_strips % 2 == 0 else 3
    count = np.zeros(n_strips + 1, np.int64)
    for i in range(n):
        count[strip[i] + 1] += 1
    strip_ptr = np.cumsum(count)  # rows of each strip, in index order
    fill = strip_ptr[:-1].copy()
    rows = np.empty(n, np.int64)
    for i in range(n):
        rows[fill[strip[i]]] = i
        fill[strip[i]] += 1
    order = np.empty(n, np.int64)
    rank = np.empty(n, np.int64)
    block_ptr = np.zeros(n_strips + 1, np.int64)
    colour_ptr = np.zeros(colours + 1, np.int64)
    members = np.empty(INTERLEAVED_STRIPS, np.int64)
    k = 0
    blocks = 0
    for c in range(colours):
        colour_ptr[c] = blocks
        s_ = 0
        while s_ < n_strips:
            m = 0  # the next block: up to INTERLEAVED_STRIPS strips of colour c
            while s_ < n_strips and m < INTERLEAVED_STRIPS:
                if _colour(s_, n_strips) == c:
                    members[m] = s_
                    m += 1
                s_ += 1
            if m == 0:
                break
            longest = 0
            for a in range(m):
                longest = max(longest, strip_ptr[members[a] + 1] - strip_ptr[members[a]])
            for t in range(longest):
                for a in range(m):
                    q = strip_ptr[members[a]] + t
                    if q < strip_ptr[members[a] + 1]:
                        order[k] = rows[q]
                        rank[rows[q]] = k
                        k += 1
            blocks += 1
            block_ptr[blocks] = k
    colour_ptr[colours] = blocks
    return order, block_ptr[:blocks + 1], colour_ptr, rank


@njit(cache=True, inline="always")
def _colour(s, n_strips):
    if n_strips % 2 == 1 and s == n_strips - 1:
        return 2
    return s % 2


@njit(parallel=True, cache=True)
def _permuted_triangles(indptr, indices, bxx, bxy, byy, coupled, order, rank, strip, n_strips):
    """The matrix renumbered in sweep order (row k is row order[k]), each row's entries
    reordered as [diagonal, entries visited before it, entries visited after it].
    Returns the new row pointer, columns, values, where each row's later part starts, and
    the number of entries that join two strips of one colour (zero if the strips of a
    colour may be swept at once)."""
    n = order.size
    ptr = np.zeros(n + 1, np.int64)
    for k in range(n):
        i = order[k]
        ptr[k + 1] = ptr[k] + indptr[i + 1] - indptr[i]
    idx = np.empty_like(indices)
    a = np.empty_like(bxx)
    c = np.empty_like(bxy) if coupled else np.empty(0)
    e = np.empty_like(byy) if coupled else a
    upper = np.empty(n, np.int64)
    clashes = 0
    for k in prange(n):
        i = order[k]
        lo, hi = indptr[i], indptr[i + 1]
        out = ptr[k] + 1
        for side in range(2):
            for kk in range(lo, hi):
                j = indices[kk]
                if j == i:
                    if side == 0:
                        idx[ptr[k]] = k
                        a[ptr[k]] = bxx[kk]
                        if coupled:
                            c[ptr[k]] = bxy[kk]
                            e[ptr[k]] = byy[kk]
                elif (rank[j] < k) == (side == 0):
                    idx[out] = rank[j]
                    a[out] = bxx[kk]
                    if coupled:
                        c[out] = bxy[kk]
                        e[out] = byy[kk]
                    out += 1
                    if side == 0 and strip[j] != strip[i] and (
                            _colour(strip[j], n_strips) == _colour(strip[i], n_strips)):
                        clashes += 1
            if side == 0:
                upper[k] = out
    return ptr, idx, a, c, e, upper, clashes


@njit(parallel=True, cache=True)
def _diagonal_blocks(indptr, A, C, E, coupled, dg, inv):
    """dg: each row's diagonal block (xx, xy, yy); inv: its inverse."""
    for i in prange(dg.shape[0]):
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


@njit(cache=True)
def _forward_rows(r0, r1, indptr, idx, A, C, E, coupled, upper, inv, dg, src, out, z, p, t):
    """out = (D + L)^-1 src over rows r0..r1 in order (out may be src: each row is read
    before it is written).  With z given (size > 0) also z = D out, and returns out . z
    over the rows; else p . (t + out)."""
    total = 0.0
    with_z = z.shape[0] > 0
    for i in range(r0, r1):
        sx, sy = entries_times(idx, A, C, E, coupled, out, indptr[i] + 1, upper[i])
        hx, hy = _block_times(inv, i, src[i, 0] - sx, src[i, 1] - sy)
        out[i, 0] = hx
        out[i, 1] = hy
        if with_z:
            zx, zy = _block_times(dg, i, hx, hy)
            z[i, 0] = zx
            z[i, 1] = zy
            total += hx * zx + hy * zy
        else:
            total += p[i, 0] * (t[i, 0] + hx) + p[i, 1] * (t[i, 1] + hy)
    return total


@njit(cache=True)
def _backward_rows(r0, r1, indptr, idx, A, C, E, coupled, upper, inv, dg, z, beta, p, t, s):
    """Over rows r1 - 1 down to r0: p = z + beta p; (D + L^T) t = p; s = p - D t."""
    for i in range(r1 - 1, r0 - 1, -1):
        px = z[i, 0] + beta * p[i, 0]
        py = z[i, 1] + beta * p[i, 1]
        p[i, 0] = px
        p[i, 1] = py
        sx, sy = entries_times(idx, A, C, E, coupled, t, upper[i], indptr[i + 1])
        tx, ty = _block_times(inv, i, px - sx, py - sy)
        t[i, 0] = tx
        t[i, 1] = ty
        dx, dy = _block_times(dg, i, tx, ty)
        s[i, 0] = px - dx
        s[i, 1] = py - dy


# runs of strips per colour a sweep shares out: prange hands each thread a contiguous
# range of them, so this is the most threads a sweep uses
SWEEP_CHUNKS = 64


@njit(cache=True, inline="always")
def _chunk(block_ptr, colour_ptr, col, chunk, chunks):
    """Rows of the chunk-th of `chunks` runs of whole strips of colour col."""
    b0, b1 = colour_ptr[col], colour_ptr[col + 1]
    lo = b0 + (b1 - b0) * chunk // chunks
    hi = b0 + (b1 - b0) * (chunk + 1) // chunks
    return block_ptr[lo], block_ptr[hi]


@njit(parallel=True, cache=True)
def _forward_sweep(block_ptr, colour_ptr, indptr, idx, A, C, E, coupled, upper, inv, dg,
                   src, out, z, p, t):
    """_forward_rows over all rows (numbered in sweep order): colour by colour, each
    colour's strips in SWEEP_CHUNKS runs."""
    chunks = SWEEP_CHUNKS
    colours = colour_ptr.size - 1
    parts = np.empty((colours, chunks))  # each chunk's sum, added in order (linalg's module)
    for col in range(colours):
        for chunk in prange(chunks):
            r0, r1 = _chunk(block_ptr, colour_ptr, col, chunk, chunks)
            parts[col, chunk] = _forward_rows(r0, r1, indptr, idx, A, C, E, coupled, upper,
                                              inv, dg, src, out, z, p, t)
    return ordered_sum(parts.ravel())


@njit(parallel=True, cache=True)
def _backward_sweep(block_ptr, colour_ptr, indptr, idx, A, C, E, coupled, upper, inv, dg,
                    z, beta, p, t, s):
    """_backward_rows over all rows, colours in reverse order."""
    chunks = SWEEP_CHUNKS
    for col in range(colour_ptr.size - 2, -1, -1):
        for chunk in prange(chunks):
            r0, r1 = _chunk(block_ptr, colour_ptr, col, chunk, chunks)
            _backward_rows(r0, r1, indptr, idx, A, C, E, coupled, upper, inv, dg, z, beta,
                           p, t, s)


@njit(parallel=True, cache=True)
def _sgs_update(x, rt, z, t, s, dg, alpha):
    """x += alpha t; rt -= alpha (t + s); z = D rt; returns rt . z (in fixed blocks)."""
    n = x.shape[0]
    parts = np.empty(REDUCTION_BLOCKS)
    for blk in prange(REDUCTION_BLOCKS):
        lo, hi = reduction_block(n, blk)
        rz = 0.0
        for i in range(lo, hi):
            x[i, 0] += alpha * t[i, 0]
            x[i, 1] += alpha * t[i, 1]
            hx = rt[i, 0] - alpha * (t[i, 0] + s[i, 0])
            hy = rt[i, 1] - alpha * (t[i, 1] + s[i, 1])
            rt[i, 0] = hx
            rt[i, 1] = hy
            zx, zy = _block_times(dg, i, hx, hy)
            z[i, 0] = zx
            z[i, 1] = zy
            rz += hx * zx + hy * zy
        parts[blk] = rz
    return ordered_sum(parts)


@njit(cache=True)
def pcg_sgs(indptr, indices, bxx, bxy, byy, b, x, tol, maxiter, coupled, strip, n_strips):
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

    The sweeps share out among threads by strips (block multicolour Gauss-Seidel):
    strip[i] in [0, n_strips) is row i's strip (strips_along), and no row may couple
    with a row of another strip of its colour (sweep_order), which holds where the
    strips are wider than the coupling radius; an entry that joins two such strips
    raises ValueError.  L is then the part visited earlier in sweep_order's order, the
    system is renumbered in that order, and the threads sweep a colour's strips at
    once.  The strips come from the geometry alone and every sum is taken in a fixed
    order, so the solve computes the same numbers on any number of threads.
    """
    n = b.shape[0]
    order, block_ptr, colour_ptr, rank = sweep_order(strip, n_strips)
    ptr, idx, A, C, E, upper, clashes = _permuted_triangles(indptr, indices, bxx, bxy, byy,
                                                            coupled, order, rank, strip,
                                                            n_strips)
    if clashes > 0:
        raise ValueError("pcg_sgs: an entry joins two strips of one colour")
    # b and x renumbered in sweep order
    bp = b[order]
    xp = x[order]
    dg = np.empty((n, 3))  # D blocks (xx, xy, yy), contiguous for the sweeps
    inv = np.empty((n, 3))  # and their inverses
    _diagonal_blocks(ptr, A, C, E, coupled, dg, inv)
    r = np.empty((n, 2))
    _residual_blocks(ptr, idx, A, C, E, coupled, bp, xp, r)
    bnorm = max(np.sqrt(np.sum(b * b)), 1e-300)
    res = np.sqrt(np.sum(r * r)) / bnorm
    if res <= tol or maxiter == 0:
        return 0, res
    # rt = (D + L)^-1 r, z = D rt
    rt = r
    z = np.empty((n, 2))
    none = np.empty((0, 2))
    rz = _forward_sweep(block_ptr, colour_ptr, ptr, idx, A, C, E, coupled, upper, inv, dg,
                        r, rt, z, none, none)
    scale = res / np.sqrt(rz)
    p = np.zeros((n, 2))
    t = np.zeros((n, 2))
    s = np.empty((n, 2))
    beta = 0.0
    it = 0
    while it < maxiter:
        # p = z + beta p, t = (D + L^T)^-1 p, s = p - D t; then s = (D + L)^-1 s, so
        # that A' p = t + s
        _backward_sweep(block_ptr, colour_ptr, ptr, idx, A, C, E, coupled, upper, inv, dg,
                        z, beta, p, t, s)
        pq = _forward_sweep(block_ptr, colour_ptr, ptr, idx, A, C, E, coupled, upper, inv,
                            dg, s, s, none, p, t)
        alpha = rz / pq if pq != 0.0 else 0.0
        rz_new = _sgs_update(xp, rt, z, t, s, dg, alpha)
        beta = rz_new / rz if rz != 0.0 else 0.0
        rz = rz_new
        it += 1
        if scale * np.sqrt(max(rz, 0.0)) <= tol or it == maxiter:
            _residual_blocks(ptr, idx, A, C, E, coupled, bp, xp, s)
            res = np.sqrt(np.sum(s * s)) / bnorm
            if res <= tol:
                break
            scale = res / np.sqrt(max(rz, 1e-300))
    x[order] = xp
    return it, res


@njit(cache=True, inline="always")
def _block_times(m, i, rx, ry):
    """The symmetric 2 x 2 block m[i] (xx, xy, yy) times (rx, ry)."""
    return m[i, 0] * rx + m[i, 1] * ry, m[i, 1] * rx + m[i, 2] * ry


@njit(parallel=True, cache=True)
def _residual_blocks(indptr, idx, A, C, E, coupled, b, x, out):
    """out = b - A x."""
    for i in prange(b.shape[0]):
        sx, sy = entries_times(idx, A, C, E, coupled, x, indptr[i], indptr[i + 1])
        out[i, 0] = b[i, 0] - sx
        out[i, 1] = b[i, 1] - sy
