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
def _visit(i, x, y, start, order, cell, ncx, ncy, reach, r2max, r2short, periodic, period,
           out, offset, cap, out_short, offset_short, cap_short):
    """Neighbours of i closer than sqrt(r2max), and those closer than sqrt(r2short), from
    the cells within `reach` cells of its own: written to out[offset:offset + cap] and
    out_short[offset_short:offset_short + cap_short] (no more than cap of each), all of
    them counted.  Without periodicity the cells of one row of the block are contiguous
    in the sort and are scanned as one range."""
    cx0 = cell[i] % ncx
    cy0 = cell[i] // ncx
    found = 0
    found_short = 0
    for cy in range(max(cy0 - reach, 0), min(cy0 + reach + 1, ncy)):
        for dcx in range(-reach, reach + 1):
            if periodic:
                c = cy * ncx + (cx0 + dcx) % ncx
                lo, hi = start[c], start[c + 1]
            else:  # the whole row of the block at once
                lo = start[cy * ncx + max(cx0 - reach, 0)]
                hi = start[cy * ncx + min(cx0 + reach, ncx - 1) + 1]
            for k in range(lo, hi):
                j = order[k]
                dx, dy = separation(x[i], y[i], x[j], y[j], periodic, period)
                r2 = dx * dx + dy * dy
                if r2 < r2max and j != i:
                    if found < cap:
                        out[offset + found] = j
                    found += 1
                    if r2 < r2short:
                        if found_short < cap_short:
                            out_short[offset_short + found_short] = j
                        found_short += 1
            if not periodic:
                break
    return found, found_short


@njit(parallel=True, cache=True)
def neighbor_lists(x, y, start, order, cell, ncx, ncy, reach, radius, short_radius,
                   periodic, period, max_per_row, max_per_row_short):
    """Two CSR lists, (row_start, neighbours) of all pairs closer than radius and of
    those closer than short_radius, from one scan of the cells.

    The pressure operators reach re = 2 l0, the Laplacian 2.7 l0: scanning the long
    list for them would visit about 1.6 times the candidates they need.  One scan into
    padded (n, max_per_row) tables, then a compaction; a row that overflows a table is
    scanned again alone, so the result never depends on the table widths, only the
    speed does.
    """
    n = x.size
    r2max = radius * radius
    r2short = short_radius * short_radius
    table = np.empty(n * max_per_row, np.uint32)
    table_short = np.empty(n * max_per_row_short, np.uint32)
    counts = np.zeros(n, np.int64)
    counts_short = np.zeros(n, np.int64)
    for i in prange(n):
        counts[i], counts_short[i] = _visit(
            i, x, y, start, order, cell, ncx, ncy, reach, r2max, r2short, periodic, period,
            table, i * max_per_row, max_per_row, table_short, i * max_per_row_short,
            max_per_row_short)
    row_start = np.zeros(n + 1, np.int64)
    row_start_short = np.zeros(n + 1, np.int64)
    for i in range(n):
        row_start[i + 1] = row_start[i] + counts[i]
        row_start_short[i + 1] = row_start_short[i] + counts_short[i]
    neighbours = np.empty(row_start[n], np.uint32)
    neighbours_short = np.empty(row_start_short[n], np.uint32)
    for i in prange(n):
        c = counts[i]
        cs = counts_short[i]
        if c <= max_per_row and cs <= max_per_row_short:
            for k in range(c):
                neighbours[row_start[i] + k] = table[i * max_per_row + k]
            for k in range(cs):
                neighbours_short[row_start_short[i] + k] = table_short[i * max_per_row_short + k]
        else:
            _visit(i, x, y, start, order, cell, ncx, ncy, reach, r2max, r2short, periodic,
                   period, neighbours, row_start[i], c, neighbours_short, row_start_short[i],
                   cs)
    return row_start, neighbours, row_start_short, neighbours_short


SUBDIVISION = 3  # cells a third of the radius wide: a 7 x 7 block of them holds 0.54
# of the candidates of a 3 x 3 block of radius-wide cells (measured: 4.4 against 7.6 ms
# for the scan at 2e4 particles)


class CellGrid:
    """Cell geometry for a box; cells are at least radius / SUBDIVISION wide, and the
    neighbours of a particle lie in the SUBDIVISION cells around its own."""

    def __init__(self, x_min, x_max, y_min, y_max, radius, periodic):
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
        self.max_per_row = 64  # a lattice at radius 3.2 l0 has 32 neighbours

    def build(self, x, y, short_radius=None):
        """((row_start, neighbours) within radius, the same within short_radius)."""
        short_radius = self.radius if short_radius is None else short_radius
        start, order, cell = sort_into_cells(x, y, self.x0, self.y0, self.cell_w, self.cell_h,
                                             self.ncx, self.ncy)
        ls, ln, ss, sn = neighbor_lists(x, y, start, order, cell, self.ncx, self.ncy,
                                        self.reach, self.radius, short_radius, self.periodic,
                                        self.period, self.max_per_row, self.max_per_row)
        return (ls, ln), (ss, sn)
