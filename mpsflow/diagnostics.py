"""Diagnostics of a finished run: profiles, interface, flow balance and errors against the
exact developed solution.  Everything here reads the final particles and the monitor's
time sums; nothing feeds back into the solver.

`diagnose` returns (fields, scalars, series): arrays (their dimensions are those of
variables.VARIABLES), the run's scalar figures (written as file attributes), and time
series.
"""
from __future__ import annotations

import numpy as np

from .monitors import ChannelMonitor
from .particles import FLUID
from .sampling import interface_height, ratio_of_sums, station_means
from .timescales import kinematic_viscosities, minimum_time

DEVIATION_BIN_OVER_W = 0.05  # about 3 l0 at 2e4 particles: averages per-bin particle noise
FLATNESS_FROM_OVER_W = 1.0  # the developed region's flatness is read from here on


def exact_at_samples(sol, y_samples, y_centres):
    """Exact velocity at the mean height of the particles sampled in each bin (the bin
    centre where a bin is empty).

    The bin mean of the particle velocities is the velocity at the particles' mean
    height, not at the bin centre: by a wall the particles sit in layers that need not
    be centred in the bins, and there the exact profile changes by about 6 U / W per W,
    so a layer 0.2 l0 off centre reads 1.3 % of the maximum as error at W/l0 = 63
    although every particle moves exactly (a test in tests/test_channel.py)."""
    y_samples = np.asarray(y_samples, dtype=float)
    where = np.where(np.isfinite(y_samples), y_samples,
                     np.broadcast_to(y_centres, y_samples.shape))
    return sol.velocity(where.ravel()).reshape(where.shape)


def rmsep(u, u_exact):
    """Root mean square error over the sampled profile divided by the exact maximum."""
    ok = np.isfinite(u)
    return float(np.sqrt(np.mean((u[ok] - u_exact[ok]) ** 2)) / np.max(np.abs(u_exact)))


def flow_rates(x, u, phase, kind, lo, hi, l0):
    """(Q1, Q2) per unit depth through the slab lo < x < hi: each particle carries an
    area l0^2, so Q_k = sum over phase k of u_i l0^2 / (hi - lo)   (m^2 s-1)."""
    sel = (kind == FLUID) & (x >= lo) & (x < hi)
    width = hi - lo
    q1 = float(np.sum(u[sel & (phase == 1)]) * l0**2 / width)
    q2 = float(np.sum(u[sel & (phase == 2)]) * l0**2 / width)
    return q1, q2


def interface_flatness(x, h, W, x_to) -> float:
    """max - min of the interface over FLATNESS_FROM_OVER_W W <= x <= x_to, in
    DEVIATION_BIN_OVER_W W bins, in units of W (NaN where no bin holds a value)."""
    edges = np.arange(FLATNESS_FROM_OVER_W * W, x_to + 1e-9 * W, DEVIATION_BIN_OVER_W * W)
    if edges.size < 2:
        return float("nan")
    means = bin_means(x, h, edges)
    if not np.isfinite(means).any():
        return float("nan")
    return float(np.nanmax(means) - np.nanmin(means)) / W


def bin_means(x, h, edges):
    """Mean of the finite h whose x lies in each bin [edges[k], edges[k+1]); NaN where
    a bin holds none."""
    ok = np.isfinite(h)
    k = np.searchsorted(edges, x[ok], side="right") - 1
    inside = (k >= 0) & (k < edges.size - 1)
    n = edges.size - 1
    total = np.bincount(k[inside], weights=h[ok][inside], minlength=n)
    count = np.bincount(k[inside], minlength=n)
    return ratio_of_sums(total, count)


def interval_mean(intervals, ends, valid_from, at_least):
    """The interface along x averaged over the intervals that begin at or after
    valid_from, and over at least the last `at_least` of them: the ratio of the summed
    (h W indicator, samples) pairs of `intervals`, which end at the times `ends`.
    Returns (h, the time the averaged span begins); h is NaN in bins without samples.

    One window's mean carries the interface's slow fluctuations, which a longer span
    averages out (docs/design.md section 5, the long mean)."""
    ends = np.asarray(ends, dtype=float)
    starts = np.concatenate([[0.0], ends[:-1]])
    first = int(np.searchsorted(starts, valid_from * (1.0 - 1e-9)))
    first = max(0, min(first, len(intervals) - at_least))
    total = sum(h for h, _ in intervals[first:])
    count = sum(n for _, n in intervals[first:])
    return ratio_of_sums(total, count), float(starts[first])


def band_reading(share, height, profile):
    """What the centreline band's samples read of a velocity profile: per x bin, the sum
    over the band's sub-bins of the share of its samples there times profile(heights)
    at their mean height there (share and height: (x, sub-bin); profile maps an array of
    heights to velocities).  NaN where the band had no samples.

    The band's particle mean weighs each height by how often particles sit there, and
    across the band the profile can change fast: in the unequal-inlet case (mu1 / mu2 =
    0.25, the interface at 0.54 W) by 5 % of the developed centreline value over
    0.02 W.  At 1 W there the band's samples sat 0.0044 W below its centre, and the run
    read 1.004 of the developed value where the reference, averaged evenly over the
    band, read 0.989, while at the samples' heights the two differ by 0.3 %.  Read at the
    samples' heights, the exact and the reference profiles weigh the band as the run
    does."""
    share = np.asarray(share, dtype=float)
    height = np.asarray(height, dtype=float)
    seen = np.isfinite(share) & np.isfinite(height) & (share > 0)
    weights = np.where(seen, share, 0.0)
    values = np.zeros(share.shape)
    values[seen] = profile(height[seen])
    total = weights.sum(axis=1)
    mean = (weights * values).sum(axis=1) / np.where(total > 0, total, 1.0)
    return np.where(total > 0, mean, np.nan)


def entrance_length(x, centre_u, u_developed) -> float:
    """The first x where the centreline velocity comes within 1 % of its developed
    value, from the side it starts on: reaching 99 % where it accelerates from the plug
    (one fluid, problems 1-3), falling to 101 % where it decelerates (a more viscous
    layer on the centreline: at mu1/mu2 = 100 it falls from 1.08 to 0.76 cm/s, and the
    rising test alone read 0 there).  NaN where it never does."""
    u = np.asarray(centre_u, float)
    seen = np.flatnonzero(np.isfinite(u))
    if not seen.size:
        return float("nan")
    with np.errstate(invalid="ignore"):  # an empty bin (NaN) reaches nothing
        if u[seen[0]] > u_developed:
            reached = np.flatnonzero(u <= 1.01 * u_developed)
        else:
            reached = np.flatnonzero(u >= 0.99 * u_developed)
    return float(x[reached[0]]) if reached.size else float("nan")


def periodic_diagnostics(result, scene):
    """Profiles and errors of the periodic scene against the exact two-layer solution."""
    W, L = scene.W, scene.L
    y_edges = np.linspace(0.0, W, scene.rows + 1)
    y_centres = 0.5 * (y_edges[1:] + y_edges[:-1])
    stations = np.array([[0.0, L]])
    profiles, y_samples = station_means(result.x, result.y, result.u, result.kind, stations,
                                        y_edges)
    x_edges = np.linspace(0.0, L, scene.cols + 1)
    h, _ = interface_height(result.x, result.y, result.phase, result.kind, x_edges, W)
    u_exact = scene.exact.velocity(y_centres)
    at_samples = exact_at_samples(scene.exact, y_samples, y_centres)
    fields = {
        "x": 0.5 * (x_edges[1:] + x_edges[:-1]), "y": y_centres,
        "station": stations.mean(axis=1), "station_width": stations[:, 1] - stations[:, 0],
        "interface_height": h, "velocity_x": profiles, "velocity_x_exact": u_exact,
        "y_sample_mean": y_samples, "velocity_x_exact_at_samples": at_samples}
    scalars = {
        "interface_height_exact": scene.exact.interface_height,
        "velocity_rmsep": rmsep(profiles[0], at_samples[0]),
        "velocity_rmsep_bin_centre": rmsep(profiles[0], u_exact),
        "interface_error": float(abs(np.nanmean(h) - scene.exact.interface_height) / W),
        "pressure_gradient": scene.body_force}
    q1, q2 = flow_rates(result.x, result.u, result.phase, result.kind, 0.0, L, scene.l0)
    scalars.update(flow_rate_1=q1, flow_rate_2=q2, flow_rate_1_exact=scene.exact.flow_rates[0],
                   flow_rate_2_exact=scene.exact.flow_rates[1])
    return fields, scalars, {}


def channel_diagnostics(result, scene, monitor: ChannelMonitor, valid_from: float):
    """The channel's time averages over the last window against the exact developed
    solution, and its flow balance, entrance length and interface flatness; the
    interface of every interval, and its flatness averaged over the run from valid_from
    (when the analysed state is the run's own, timescales.minimum_time) on."""
    W, l0, L = scene.W, scene.l0, scene.L
    (h, profiles, centre_u, y_samples, density_1, density_2, n_ratio, band_share,
     band_height) = monitor.averaged()
    x = 0.5 * (monitor.x_edges[1:] + monitor.x_edges[:-1])
    y = 0.5 * (monitor.y_edges[1:] + monitor.y_edges[:-1])
    sol = scene.exact
    u_exact = sol.velocity(y)
    u_exact_samples = exact_at_samples(sol, y_samples, y)
    # developed interface: mean over the last W of the channel (before the outlet band)
    tail = (x > L - 1.0 * W) & (x < L - 0.1 * W)
    h_dev = float(np.nanmean(h[tail]))
    # the centreline samples are the particles within l0 of y = W/2: the developed value
    # they tend to is the exact profile read where they sit (band_reading)
    centre_exact = band_reading(band_share, band_height, sol.velocity)
    entrance = entrance_length(x, centre_u / centre_exact, 1.0)
    # balance over the final window, the same span as the time-averaged profiles
    if monitor.flow_intervals:
        through = sum(f for f, _ in monitor.flow_intervals)
        balance = float(abs(through[2] + through[3] - through[0] - through[1])
                        / (through[0] + through[1]))
    else:
        balance = float("nan")
    fluid = result.kind == FLUID
    band = (fluid & (result.x > L - W) & (result.x < L)
            & (np.abs(result.y - sol.interface_height) < 0.05 * W))
    entered = float(result.entered[band].mean()) if band.any() else float("nan")
    s = monitor.series
    last = slice(max(0, len(s["time"]) - len(monitor.intervals)), len(s["time"]))
    h_long, long_from = interval_mean(monitor.interface_intervals, s["time"], valid_from,
                                      len(monitor.intervals))
    h_intervals = [ratio_of_sums(hw, n) for hw, n in monitor.interface_intervals]
    fields = {
        "x": x, "y": y, "station": monitor.stations.mean(axis=1),
        "station_width": monitor.stations[:, 1] - monitor.stations[:, 0],
        "interface_height": h, "velocity_x": profiles, "velocity_x_exact": u_exact,
        "y_sample_mean": y_samples, "velocity_x_exact_at_samples": u_exact_samples,
        "centreline_velocity": centre_u, "centreline_velocity_exact": centre_exact,
        "centreline_band": 0.5 * (monitor.band_edges[1:] + monitor.band_edges[:-1]),
        "centreline_band_share": band_share, "centreline_band_height": band_height,
        "particle_density_1": density_1,
        "particle_density_2": density_2, "number_density_ratio": n_ratio,
        "interface_height_interval": np.reshape(h_intervals, (-1, x.size)),
        "interface_samples_interval": np.reshape(
            [n for _, n in monitor.interface_intervals], (-1, x.size))}
    scalars = {
        "interface_height_exact": sol.interface_height,
        "interface_height_developed": h_dev,
        "velocity_rmsep": rmsep(profiles[-1], u_exact_samples[-1]),
        "velocity_rmsep_bin_centre": rmsep(profiles[-1], u_exact),
        "interface_error": abs(h_dev - sol.interface_height) / W,
        "entrance_length": entrance,
        "interface_flatness": interface_flatness(x, h, W, L),
        "interface_flatness_long_mean": interface_flatness(x, h_long, W, L),
        "interface_long_mean_from": long_from,
        "flow_balance_error": balance, "entered_fraction_interface": entered,
        "particle_density_ratio": float(np.count_nonzero(fluid & (result.x > 0.5 * L)
                                                          & (result.x < L))
                                        * l0**2 / (0.5 * L * W)),
        "pressure_gradient": sol.G,
        "flow_rate_1_exact": sol.flow_rates[0], "flow_rate_2_exact": sol.flow_rates[1],
        "interior_surface_particles_max": monitor.interior_surface_max,
        "interior_surface_particles_final_window": int(max(s["interior_surface"][last],
                                                            default=0)),
        "outlet_surface_particles_max": monitor.surface_near_outlet_max,
        "particles_created": monitor.created, "particles_removed": monitor.removed}
    series = {"sample_time": s["time"]}
    for way in ("in", "out"):
        for ph in (1, 2):
            series[f"{way}flow_rate_{ph}"] = s[f"{way}flow_{ph}"]
    for name, key in (("n_fluid", "n_fluid"), ("n_inflow", "n_inflow"),
                      ("n_outflow", "n_outflow"), ("particles_created", "created"),
                      ("particles_removed", "removed"),
                      ("interior_surface_particles", "interior_surface")):
        series[name] = s[key]
    return fields, scalars, series


def diagnose(cfg, run, result):
    """(fields, scalars, series) of a finished run; scalars include its counters."""
    scene = run.scene
    if scene.inlet is not None:
        valid_from = minimum_time({**cfg, "min_time": 0.0}, scene)
        fields, scalars, series = channel_diagnostics(result, scene, run.monitor, valid_from)
    else:
        fields, scalars, series = periodic_diagnostics(result, scene)
    fluid = int(np.count_nonzero(result.kind == FLUID))
    scalars.update({
        "scene": cfg["scene"], "scheme": cfg["scheme"], "models": scene.models,
        "n_fluid_particles": fluid, "l0": scene.l0, "W_over_l0": scene.rows,
        "L_actual": scene.L, "n_steps": result.n_steps, "t_final": result.t_final,
        "dt": result.dt, "wall_time_s": result.wall_time_s, "steady": int(result.steady),
        "steady_change_final": result.steady_change,
        "particle_steps_per_second": fluid * result.n_steps / max(result.wall_time_s, 1e-12),
        "diffusion_number": kinematic_viscosities(cfg)[1] * result.dt / scene.l0**2,
        "courant_reference": scene.reference_velocity * result.dt / scene.l0,
        "n_target_over_reference": run.sim.n_target / run.sim.n_reference,
        "mean_pressure_force_share": (run.sim.mean_force.share
                                      if run.sim.mean_force is not None else 0.0),
        "particle_density_ratio_control": run.sim.density_ratio,
        **result.counters})
    series.update({"steady_time": result.history["time"],
                   "steady_change": result.history["steady_change"]})
    return fields, scalars, series
