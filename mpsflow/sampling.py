"""Binning of particle values on a regular grid (used by the monitors and diagnostics)."""
from __future__ import annotations

import numpy as np
from numba import njit

from .particles import FLUID


@njit(cache=True)
def binned_sum(x, y, value, select, x_edges, y_edges):
    """(sum of value, count) over the selected particles in each (x bin, y bin).

    Time averages over many steps are the ratio of the summed sums to the summed
    counts: every particle sample weighs the same.  The mean of per-step bin means is
    a different, biased statistic wherever a bin's count swings as particle columns
    pass through it (measured near the inlet of problem 1: +0.010 W on the phase-1
    fraction at x = 0.3 W, against the count-weighted average and the grid reference)."""
    nx = x_edges.size - 1
    ny = y_edges.size - 1
    total = np.zeros((nx, ny))
    count = np.zeros((nx, ny))
    x0, dxb = x_edges[0], (x_edges[-1] - x_edges[0]) / nx
    y0, dyb = y_edges[0], (y_edges[-1] - y_edges[0]) / ny
    for i in range(x.size):
        if not select[i]:
            continue
        bx = int(np.floor((x[i] - x0) / dxb))
        by = int(np.floor((y[i] - y0) / dyb))
        if 0 <= bx < nx and 0 <= by < ny:
            total[bx, by] += value[i]
            count[bx, by] += 1.0
    return total, count


def ratio_of_sums(total, count):
    """total / count where count > 0, NaN elsewhere: a time average from its summed
    values and summed counts (binned_sum says why it is formed so)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


@njit(cache=True)
def binned_mean(x, y, value, select, x_edges, y_edges):
    """Mean of value over the selected particles in each (x bin, y bin); NaN where empty."""
    total, count = binned_sum(x, y, value, select, x_edges, y_edges)
    out = np.full(total.shape, np.nan)
    for a in range(total.shape[0]):
        for b in range(total.shape[1]):
            if count[a, b] > 0:
                out[a, b] = total[a, b] / count[a, b]
    return out, count


@njit(cache=True)
def station_sums(x, y, u, select, stations, y_edges):
    """(sum of u, sum of y, count) over the selected particles in each (station, y bin),
    one pass over the particles; stations are x ranges [lo, hi) and may overlap."""
    ns = stations.shape[0]
    ny = y_edges.size - 1
    total_u = np.zeros((ns, ny))
    total_y = np.zeros((ns, ny))
    count = np.zeros((ns, ny))
    y0, dyb = y_edges[0], (y_edges[-1] - y_edges[0]) / ny
    for i in range(x.size):
        if not select[i]:
            continue
        by = int(np.floor((y[i] - y0) / dyb))
        if by < 0 or by >= ny:
            continue
        for s in range(ns):
            if stations[s, 0] <= x[i] < stations[s, 1]:
                total_u[s, by] += u[i]
                total_y[s, by] += y[i]
                count[s, by] += 1.0
    return total_u, total_y, count


def interface_height(x, y, phase, kind, x_edges, W):
    """h(x) = W times the phase-1 volume fraction of the fluid in each x bin (m)."""
    fluid = kind == FLUID
    y_edges = np.array([-1.0, W + 1.0])
    frac, count = binned_mean(x, y, (phase == 1).astype(float), fluid, x_edges, y_edges)
    return frac[:, 0] * W, count[:, 0]


def station_means(x, y, u, kind, station_edges, y_edges):
    """(mean u_x, mean height) of the fluid in each (station, y bin), from one pass over
    the particles; station_edges is (n, 2); NaN where a bin is empty."""
    total_u, total_y, count = station_sums(x, y, u, kind == FLUID,
                                           np.asarray(station_edges, dtype=float), y_edges)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (np.where(count > 0, total_u / np.maximum(count, 1.0), np.nan),
                np.where(count > 0, total_y / np.maximum(count, 1.0), np.nan))
