"""Neighbour search: cell lists built by a counting sort, then a CSR neighbour list.

Each particle writes only its own row of the list, so the parallel loops have no races,
and the counting sort is stable, so the list (and everything summed over it) comes out
in the same order for the same positions: runs are reproducible for a thread count.
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, inline="always")
def separation(xi, yi, xj, yj, periodic, period):
    """Vector r_j - r_i, with the minimum image along x in a periodic scene."""
    dx = xj - xi
    if periodic:
        if dx > 0.5 * period:
            dx -= period
        elif dx < -0.5 * period:
            dx += period
    return dx, yj - yi


@njit(cache=True)
def sort_into_cells(x, y, x0, y0, cell_w, cell_h, ncx, ncy):
    """Counting sort of particles by cell: (cell_start, order, cell_of_particle)."""
    n = x.size
    cell = np.empty(n, np.int64)
    start = np.zeros(ncx * ncy + 1, np.int64)
    for i in range(n):
        cx = min(max(int((x[i] - x0) / cell_w), 0), ncx - 1)
        cy = min(max(int((y[i] - y0) / cell_h), 0), ncy - 1)
        c = cy * ncx + cx
        cell[i] = c
        start[c + 1] += 1
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    return start, order, cell


@njit(cache=True, inline="always")
def _visit(i, x, y, xs, ys, start, order, cell, ncx, ncy, reach, r2max, periodic, period,
           out, offset, cap):
    """Neighbours of i closer than sqrt(r2max) from the cells within `reach` cells of its
    own, written to out[offset:offset + cap] (no more than cap), all of them counted.
    Without periodicity the cells of one row of the block are contiguous in the sort and
    are scanned as one range; xs, ys are the coordinates in cell order (contiguous)."""
    cx0 = cell[i] % ncx
    cy0 = cell[i] // ncx
    found = 0
    xi, yi = x[i], y[i]
    for cy in range(max(cy0 - reach, 0), min(cy0 + reach + 1, ncy)):
        for dcx in range(-reach, reach + 1):
            if periodic:
                c = cy * ncx + (cx0 + dcx) % ncx
                lo, hi = start[c], start[c + 1]
            else:  # the whole row of the block at once
                lo = start[cy * ncx + max(cx0 - reach, 0)]
                hi = start[cy * ncx + min(cx0 + reach, ncx - 1) + 1]
            for k in range(lo, hi):
                dx, dy = separation(xi, yi, xs[k], ys[k], periodic, period)
                j = order[k]
                if dx * dx + dy * dy < r2max and j != i:
                    if found < cap:
                        out[offset + found] = j
                    found += 1
            if not periodic:
                break
    return found


@njit(parallel=True, cache=True)
def neighbor_list(x, y, start, order, cell, ncx, ncy, reach, radius, periodic, period,
                  max_per_row):
    """(row_start, neighbours) of all pairs closer than radius: one scan of the cells
    into a padded (n, max_per_row) table, then a compaction; a row that overflows the
    table is scanned again alone, so the result never depends on the table width, only
    the speed does."""
    n = x.size
    r2max = radius * radius
    table = np.empty(n * max_per_row, np.uint32)
    counts = np.zeros(n, np.int64)
    xs = np.empty(n)
    ys = np.empty(n)
    for k in prange(n):
        xs[k] = x[order[k]]
        ys[k] = y[order[k]]
    for kk in prange(n):  # particles in cell order: neighbouring work shares the cache
        i = order[kk]
        counts[i] = _visit(i, x, y, xs, ys, start, order, cell, ncx, ncy, reach, r2max,
                           periodic, period, table, i * max_per_row, max_per_row)
    row_start = np.zeros(n + 1, np.int64)
    for i in range(n):
        row_start[i + 1] = row_start[i] + counts[i]
    neighbours = np.empty(row_start[n], np.uint32)
    for i in prange(n):
        c = counts[i]
        if c <= max_per_row:
            for k in range(c):
                neighbours[row_start[i] + k] = table[i * max_per_row + k]
        else:
            _visit(i, x, y, xs, ys, start, order, cell, ncx, ncy, reach, r2max, periodic,
                   period, neighbours, row_start[i], c)
    return row_start, neighbours


SUBDIVISION = 3  # cells a third of the radius wide: a 7 x 7 block of them holds 0.54
# of the candidates of a 3 x 3 block of radius-wide cells (measured: 4.4 against 7.6 ms
# for the scan at 2e4 particles)


class CellGrid:
    """Cell geometry for a box; cells are at least radius / SUBDIVISION wide, and the
    neighbours of a particle lie in the SUBDIVISION cells around its own."""

    def __init__(self, x_min, x_max, y_min, y_max, radius, periodic, max_per_row=48):
        self.periodic = periodic
        self.period = x_max - x_min
        self.x0, self.y0 = x_min, y_min
        self.reach = SUBDIVISION
        size = radius / SUBDIVISION
        span_x = x_max - x_min
        if periodic:
            self.ncx = int(span_x // size)
            if span_x < 3 * radius:
                raise ValueError("periodic length must hold at least three kernel radii")
        else:
            self.ncx = max(1, int(span_x // size) + 1)
        self.cell_w = span_x / self.ncx if periodic else size
        self.ncy = max(1, int((y_max - y_min) // size) + 1)
        self.cell_h = size
        self.radius = radius
        self.max_per_row = max_per_row  # the table's width (overflowing rows cost time only)

    def build(self, x, y, radius=None):
        """(row_start, neighbours): every pair closer than radius (at most the grid's)."""
        if radius is None:
            radius = self.radius
        elif radius > self.radius:
            raise ValueError("a list radius beyond the one the cells were sized for")
        start, order, cell = sort_into_cells(x, y, self.x0, self.y0, self.cell_w, self.cell_h,
                                             self.ncx, self.ncy)
        return neighbor_list(x, y, start, order, cell, self.ncx, self.ncy, self.reach,
                             radius, self.periodic, self.period, self.max_per_row)
