"""The interface's fluctuation in a channel run, read as waves (`mpsflow waves`): from the
interface of every quarter window that the run file keeps, the fluctuation's power by
wavenumber, the speed at which each wavenumber travels and how much of it one interval
later is still the same wave; beside them the two-layer flow's interface mode
(reference/modes.interface_waves): the speed of the continuum's interface waves and how
fast the continuum itself damps or grows them.

Why: a run's fields are means over one window, and where the interface carries waves
that live longer than a window the window's interface is not flat although the mean one
is (docs/design.md section 5, window noise).
"""
from __future__ import annotations

import numpy as np

from .config import ConfigError
from .reference.modes import interface_waves

# below this the coherence and speed of a wavenumber rest on too few pairs to print
MIN_INTERVALS = 3
SEGMENT_OVER_W = 0.5  # the fluctuation's rms along x, per segment of this length


def _fluctuation(run, valid_from=None):
    """Time (s), x (m) and the interface's deviation from its mean over the intervals
    (in W, NaN where empty) of each interval that ends after valid_from (default: the
    run file's interface_long_mean_from)."""
    W, _, _ = _scales(run)
    t = run["sample_time"].values
    start = float(run.attrs["interface_long_mean_from"] if valid_from is None else valid_from)
    keep = t > start
    if keep.sum() < MIN_INTERVALS:
        raise ConfigError(f"the run holds {int(keep.sum())} intervals after t = {start:.4g} s; "
                          f"at least {MIN_INTERVALS} are needed (run longer: --set min_time)")
    h = run["interface_height_interval"].values[keep] / W
    return t[keep], run["x"].values, h - np.nanmean(h, axis=0)


def _scales(run):
    if "interface_height_interval" not in run:
        raise ConfigError("the run file holds no interface of each interval "
                          "(a channel run file is needed)")
    a = run.attrs
    W = float(a["config_W"])
    # the mean velocity the inlet delivers (u_mean is a key only with q_ratio)
    mean_velocity = (float(a["flow_rate_1_exact"]) + float(a["flow_rate_2_exact"])) / W
    return W, mean_velocity, float(a["L_actual"])


def wave_spectrum(run, span_over_W, valid_from=None) -> dict:
    """The fluctuation of the interface about its mean over the intervals, on x within
    span_over_W = (lo, hi): each interval's level and tilt removed (they leak into every
    wavenumber), Hann-windowed, Fourier-transformed along x.  Per wavenumber (per W):
    its share of the fluctuation's power, its phase speed from one interval to the next
    (per mean velocity; aliased where it turns by more than half a period in an
    interval) and its coherence over one interval, |<Z(t + dt) Z*(t)>| /
    (<|Z(t + dt)|^2> <|Z(t)|^2>)^(1/2) over the pairs of successive intervals (1: one wave
    carried on unchanged; near 0: uncorrelated noise)."""
    W, U, _ = _scales(run)
    t, x, d = _fluctuation(run, valid_from)
    lo, hi = span_over_W
    inside = (x >= lo * W) & (x < hi * W)
    if inside.sum() < 8:
        raise ConfigError(f"span {lo:g}-{hi:g} W holds {int(inside.sum())} interface bins; "
                          "at least 8 are needed")
    xs = x[inside] / W
    d = np.nan_to_num(d[:, inside])  # an empty bin reads as no deviation
    centred = xs - xs.mean()
    for row in d:
        row -= np.polyval(np.polyfit(centred, row, 1), centred)
    z = np.fft.rfft(d * np.hanning(xs.size), axis=1)[:, 1:]
    k = 2 * np.pi * np.fft.rfftfreq(xs.size, xs[1] - xs[0])[1:]
    power = (np.abs(z) ** 2).mean(axis=0)
    lagged = (z[1:] * np.conj(z[:-1])).mean(axis=0)
    # normalised over the same pairs, so that it cannot exceed 1 however few they are
    pair_power = np.sqrt((np.abs(z[1:]) ** 2).mean(axis=0) * (np.abs(z[:-1]) ** 2).mean(axis=0))
    dt = float(np.median(np.diff(t))) * U / W
    return {"wavenumber": k, "power_share": power / power.sum(),
            "speed": -np.angle(lagged) / (k * dt), "coherence": np.abs(lagged) / pair_power,
            "interval": dt, "intervals": t.size, "rms": float(d.std())}


def fluctuation_along_x(run, valid_from=None) -> tuple[np.ndarray, np.ndarray]:
    """The rms of the interface's fluctuation about its mean over the intervals (in W),
    in segments of SEGMENT_OVER_W along x: where the waves grow, and where they start."""
    W, _, L = _scales(run)
    _, x, d = _fluctuation(run, valid_from)
    edges = np.arange(0.0, L / W + 1e-9, SEGMENT_OVER_W)
    rms = np.array([np.sqrt(np.nanmean(d[:, (x >= a * W) & (x < b * W)] ** 2))
                    for a, b in zip(edges[:-1], edges[1:])])
    return edges, rms


def theory(run, wavenumbers) -> np.ndarray | None:
    """The interface mode's complex phase speed (per mean velocity) of the run's
    developed flow at each wavenumber; None where the densities differ (the mode
    analysis takes one density)."""
    a = run.attrs
    if float(a["config_rho1"]) != float(a["config_rho2"]):
        return None
    W, U, _ = _scales(run)
    mu1, mu2 = float(a["config_mu1"]), float(a["config_mu2"])
    reynolds = float(a["config_rho2"]) * U * W / mu2
    return interface_waves(float(a["interface_height_exact"]) / W, mu1 / mu2, reynolds,
                           wavenumbers)


def describe_waves(run, span_over_W=None, rows=12) -> str:
    """The spectrum's first `rows` wavenumbers beside the interface mode, and the
    fluctuation along x."""
    W, U, L = _scales(run)
    span = span_over_W or (min(2.0, 0.4 * L / W), L / W - 0.5)  # past the development
    s = wave_spectrum(run, span)
    k = s["wavenumber"][:rows]
    c = theory(run, k)
    flow_through = L / W  # in W over the mean velocity
    lines = [f"interface fluctuation over {span[0]:g}-{span[1]:g} W, {s['intervals']} "
             f"intervals of {s['interval'] / flow_through:.3g} flow-through times: rms "
             f"{s['rms']:.5f} W (level and tilt of each interval removed)",
             f"{'k (1/W)':>8s} {'wavelength (W)':>15s} {'power share':>12s} "
             f"{'speed (U)':>10s} {'mode speed (U)':>15s} {'coherence':>10s} "
             f"{'mode growth per flow-through':>29s}"]
    for i, ki in enumerate(k):
        mode_speed, growth, note = "n/a", "n/a", ""
        if c is not None:
            mode_speed = f"{c[i].real:.3f}"
            growth = f"{ki * c[i].imag * flow_through:.4f}"
            if ki * abs(c[i].real) * s["interval"] > np.pi:
                note = "  (speed aliased)"
        lines.append(f"{ki:8.2f} {2 * np.pi / ki:15.3f} {s['power_share'][i]:12.3f} "
                     f"{s['speed'][i]:10.3f} {mode_speed:>15s} {s['coherence'][i]:10.3f} "
                     f"{growth:>29s}{note}")
    edges, rms = fluctuation_along_x(run)
    lines.append(f"rms fluctuation along x, per {SEGMENT_OVER_W:g} W (W): "
                 + ", ".join(f"{a:g}-{b:g} {r:.5f}"
                             for a, b, r in zip(edges[:-1], edges[1:], rms)))
    if c is None:
        lines.append("mode: n/a, the densities differ")
    return "\n".join(lines)
