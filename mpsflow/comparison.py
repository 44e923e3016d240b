"""A run against a converged reference: the developing region's interface, station
profiles and entrance length, and two runs' interfaces against each other."""
from __future__ import annotations

import numpy as np

from .diagnostics import DEVIATION_BIN_OVER_W, band_reading, bin_means, entrance_length
from .reference import COMPARE_FROM_OVER_W


def interface_deviation(run, reference, bin_over_W=DEVIATION_BIN_OVER_W) -> float:
    """max |h_MPS - h_ref| / W over COMPARE_FROM_OVER_W W <= x <= the reference's end.

    Each l0 bin of the run is compared with the reference averaged over the same bin,
    and the differences are averaged over bins of bin_over_W W.  Per-l0 bins carry
    particle noise of a few 1e-3 W (two runs of the same physics on 2 W and 5 W channels
    differ by 0.0064 W per l0 bin but 0.0029 W per 0.05 W bin), which is not a modelling
    error; 0 or None compares single bins.  The pairing matters behind the inlet, where
    the interface climbs up to 0.5 W per W: a 0.05 W bin holds two or three whole l0
    bins, whose centres sit up to half an l0 to one side of the bin's centre, and the
    mean of the run's bins against the reference's mean over the whole bin read that
    offset times the slope (problem 2, h1_inlet 0.3 at 2e4: 0.0076 W, of which 0.0029 W
    is the offset)."""
    W = float(run.attrs["config_W"])
    x, h = run["x"].values, run["interface_height"].values
    rx, rh = reference["x"].values, reference["interface_height"].values
    start = COMPARE_FROM_OVER_W * W
    inside = np.isfinite(h) & (x <= rx[-1]) & (x >= start)
    if not inside.any():
        return float("nan")
    half = 0.5 * (x[1] - x[0])  # the run's bins are uniform, centred on x
    span = np.linspace(-half, half, 11)
    ref = np.interp(x[inside, None] + span, rx, rh).mean(axis=1)
    diff = h[inside] - ref
    if not bin_over_W:
        return float(np.abs(diff).max() / W)
    edges = np.arange(start, rx[-1] + 1e-12 * W, bin_over_W * W)
    return float(np.nanmax(np.abs(bin_means(x[inside], diff, edges))) / W)


def _kink(reference):
    """The reference's interface height on its x, where the viscosity jumps across it
    (two fluids: the velocity's slope jumps there by mu1 / mu2); None where it does not."""
    a = reference.attrs
    if "interface_height" not in reference or a.get("config_mu1") == a.get("config_mu2"):
        return None
    return reference["interface_height"].values


def column_profile(ry, column, y, h=None):
    """One reference column u(ry) read at the heights y: linear between its nodes, and
    where an interface h cuts it (a viscosity jump) linear on each side of h up to the
    interface value, extrapolated from the two nearest nodes of each side (their mean).
    Read linearly across the kink, a node pair straddling it reads the convex profile
    high, an error of the reading, not of the solution: problem 3's developed
    centreline band reads 0.44 % fast on 80 rows this way and exact to 1e-4 read on each
    side (tests/test_grid_reference.py); docs/design.md section 6 has what it moved."""
    if h is None:
        return np.interp(y, ry, column)
    below = np.flatnonzero(ry < h)
    above = np.flatnonzero(ry > h)
    if below.size < 2 or above.size < 2:
        return np.interp(y, ry, column)
    i0, i1, j0, j1 = below[-2], below[-1], above[0], above[1]
    from_below = column[i1] + (column[i1] - column[i0]) * (h - ry[i1]) / (ry[i1] - ry[i0])
    from_above = column[j0] + (column[j1] - column[j0]) * (h - ry[j0]) / (ry[j1] - ry[j0])
    nodes = np.concatenate([ry[below], [h], ry[above]])
    values = np.concatenate([column[below], [0.5 * (from_below + from_above)],
                             column[above]])
    return np.interp(y, nodes, values)


def reference_columns(reference, xs):
    """The reference's columns u(y) at the streamwise positions xs (linear along x), and
    at each its interface height where the viscosity jumps across it (None otherwise)."""
    rx = reference["x"].values
    u = reference["velocity_x"].values
    columns = np.array([np.interp(xs, rx, u[:, j]) for j in range(u.shape[1])]).T
    kink = _kink(reference)
    heights = [None] * len(xs) if kink is None else np.interp(xs, rx, kink)
    return columns, heights


def reference_profile(reference, lo, hi, y):
    """The reference's u(y) averaged over lo <= x <= hi (a station's streamwise span, as
    the MPS station averages its particles over it), at the heights y (column_profile at
    each x, then the mean)."""
    ry = reference["y"].values
    columns, heights = reference_columns(reference, np.linspace(lo, hi, 21))
    return np.mean([column_profile(ry, c, y, h) for c, h in zip(columns, heights)], axis=0)


def velocity_deviation(run, reference) -> np.ndarray:
    """rms over each station's bins of (u_MPS - u_ref) / u_max (u_max: the exact
    developed maximum), the reference taken at the particles' mean heights and averaged
    over the station's span; NaN at stations past the reference's end."""
    rx = reference["x"].values
    centres = run["station"].values
    widths = run["station_width"].values
    umax = float(np.nanmax(run["velocity_x_exact"].values))
    out = np.full(centres.size, np.nan)
    for s, (xc, width) in enumerate(zip(centres, widths)):
        lo, hi = xc - 0.5 * width, xc + 0.5 * width
        if hi > rx[-1] + 1e-12 * rx[-1]:
            continue
        u = run["velocity_x"].values[s]
        ys = run["y_sample_mean"].values[s]
        ok = np.isfinite(u) & np.isfinite(ys)
        ref = reference_profile(reference, lo, hi, ys[ok])
        out[s] = float(np.sqrt(np.mean((u[ok] - ref) ** 2)) / umax)
    return out


def reference_centreline(reference, run):
    """(inside, u): which of the run's x bins lie within the reference's extent, and the
    reference's centreline velocity there, read as the run's centreline samples read the
    flow: the reference (linear along x, column_profile across) at the mean height of the
    run's samples in each sub-bin of the band, weighted by their share there
    (diagnostics.band_reading)."""
    rx, ry = reference["x"].values, reference["y"].values
    x = run["x"].values
    inside = (x >= rx[0]) & (x <= rx[-1])
    share = run["centreline_band_share"].values[inside]
    height = run["centreline_band_height"].values[inside]
    columns, kinks = reference_columns(reference, x[inside])
    centre = np.array([band_reading(share[k:k + 1], height[k:k + 1],
                                    lambda y: column_profile(ry, column, y, h))[0]
                       for k, (column, h) in enumerate(zip(columns, kinks))])
    return inside, centre


def reference_entrance_length(reference, run) -> float:
    """diagnostics.entrance_length of the reference's centreline velocity
    (reference_centreline) against the exact developed value read at the same samples
    (the run's centreline_velocity_exact), on the run's x bins."""
    inside, centre = reference_centreline(reference, run)
    exact = run["centreline_velocity_exact"].values[inside]
    return entrance_length(run["x"].values[inside], centre / exact, 1.0)


def interface_difference(a, b, x_max_over_W: float, bin_over_W: float) -> dict:
    """Two runs' interface heights compared over x <= x_max_over_W W, in bins of
    bin_over_W W (0: their own bins, b interpolated onto a's): max and rms in W."""
    W = float(a.attrs["config_W"])
    xa, ha = a["x"].values, a["interface_height"].values
    xb, hb = b["x"].values, b["interface_height"].values
    okb = np.isfinite(hb)
    if bin_over_W:
        edges = np.arange(0.0, x_max_over_W * W + 1e-12 * W, bin_over_W * W)
        d = (bin_means(xa, ha, edges) - bin_means(xb, hb, edges)) / W
        d = d[np.isfinite(d)]
    else:
        sel = np.isfinite(ha) & (xa <= x_max_over_W * W)
        d = (ha[sel] - np.interp(xa[sel], xb[okb], hb[okb])) / W
    return {"max": float(np.abs(d).max()), "rms": float(np.sqrt(np.mean(d**2))),
            "bins": int(d.size)}
