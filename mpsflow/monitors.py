"""Monitors: what the run watches while it steps, apart from what it does.

Each monitor gives the loop its steady signal and, after every step, records what it
averages.  The periodic monitor only watches the mean profile.  The channel monitor
keeps the time sums that become the output averages (interface, station profiles,
centreline, particle densities), the flow through the inlet and outlet planes, and the
free-surface counts.  All averages are ratios of time-summed values to time-summed
counts (sampling.binned_sum says why), over the last four quarter windows.  The
interface's sums are also kept for every quarter window since the start, so that the
interface can be averaged over any span of the run (diagnostics.interval_mean).
"""
from __future__ import annotations

from collections import deque

import numpy as np

from .boundary import Events
from .particles import FLUID, INFLOW, OUTFLOW
from .sampling import (binned_mean, binned_sum, interface_height, ratio_of_sums,
                       station_means, station_sums)
from .scene import Scene

STATION_FRACTIONS_OF_W = (0.1, 0.25, 0.5, 1.0, 2.0, 3.0)
INTERVALS_PER_WINDOW = 4
# sub-bins of the centreline band |y - W/2| < l0: where in the band the samples sit, so
# that the exact and reference profiles are read at the same heights (diagnostics says why)
CENTRE_BAND_BINS = 16


class PeriodicMonitor:
    """The steady signal of a periodic box: the mean u_x of each particle row."""

    def __init__(self, scene: Scene, window: float):
        self.scene = scene
        self.edges_x = np.array([scene.x_min, scene.x_max])
        self.edges_y = np.linspace(0.0, scene.W, scene.rows + 1)

    def steady_signal(self, sim):
        prof, _ = binned_mean(sim.x, sim.y, sim.u, sim.kind == FLUID, self.edges_x,
                              self.edges_y)
        return np.nan_to_num(prof.ravel())

    def begin(self, sim):
        pass

    def record(self, sim, events: Events):
        pass

    def end(self, sim):
        pass


def crossing_progress(x, kind, phase, l0, outlet_x):
    """Fractional correction of the crossing counts: (inlet phase 1, inlet phase 2,
    outlet phase 1, outlet phase 2).

    A plug inlet delivers whole columns of particles at once (all rows at one velocity
    cross together), so crossings counted per interval are quantised by one column
    (measured: 945 or 1,008 particles per interval of problem 1 at 2e4, a 6 % swing).
    A particle in the layer of width l0 just upstream of a plane is counted as the
    fraction of that layer it has passed; it reaches 1 as it crosses and its whole
    crossing is counted.  Added to the counts, a column then crosses linearly in time,
    and the rate over any interval is exact for the plug: the layer upstream of the
    inlet holds only buffer particles, which move at the plug velocity.
    """
    out = np.zeros(4)
    for k, (plane, approaching) in enumerate(((0.0, kind == INFLOW),
                                               (outlet_x, kind == FLUID))):
        near = approaching & (x >= plane - l0) & (x < plane)
        passed = (x - (plane - l0)) / l0
        for m, ph in enumerate((1, 2)):
            out[2 * k + m] = passed[near & (phase == ph)].sum()
    return out


class ChannelMonitor:
    """Time sums of the channel's fields, flow accounting and free-surface counts."""

    def __init__(self, scene: Scene, window: float):
        self.scene = scene
        l0, W, L = scene.l0, scene.W, scene.L
        self.outlet_x = scene.outlet.x
        self.window = window
        self.x_edges = np.linspace(0.0, L, scene.cols + 1)
        self.coarse_edges = np.linspace(0.0, L, 26)
        self.y_edges = np.linspace(0.0, W, scene.rows + 1)
        self.coarse_y_edges = np.linspace(0.0, W, 11)
        self.band_edges = 0.5 * W + l0 * np.linspace(-1.0, 1.0, CENTRE_BAND_BINS + 1)
        half = max(1.0, round(0.1 * W / l0)) * l0  # station half width: W/10
        positions = [f * W for f in STATION_FRACTIONS_OF_W if f * W < L]
        positions.append(L - 0.25 * W)
        self.stations = np.array([[max(p - half, 0.0), min(p + half, L)] for p in positions])
        self.intervals: deque = deque(maxlen=INTERVALS_PER_WINDOW)
        # (phase-1 indicator times W summed, samples) along x, for every closed interval
        self.interface_intervals: list = []
        self.current = None
        self.interval_end = window / INTERVALS_PER_WINDOW
        self.series = {k: [] for k in ("time", "inflow_1", "inflow_2", "outflow_1",
                                       "outflow_2", "n_fluid", "n_inflow", "n_outflow",
                                       "created", "removed", "interior_surface")}
        # crossings since the start: inflow 1, inflow 2, outflow 1, outflow 2
        self.crossings = np.zeros(4)
        self.created = 0
        self.removed = 0
        self.interval_start = None  # (t, crossings + progress) where the interval began
        # (particles through each plane, seconds) over the same intervals as `intervals`
        self.flow_intervals: deque = deque(maxlen=INTERVALS_PER_WINDOW)
        self.interior_surface_max = 0
        self.interior_surface_interval = 0
        self.surface_near_outlet_max = 0

    def _passed(self, sim):
        """Particles through each plane so far, those about to cross counted in part."""
        return self.crossings + crossing_progress(sim.x, sim.kind, sim.phase,
                                                  self.scene.l0, self.outlet_x)

    def _fields(self, sim):
        """Per-bin (sum, count) pairs whose time sums give the output averages: the
        phase-1 indicator along x, u at the stations, u on the centreline, the sampled
        heights, particles of each phase per l0^2, n*/n0 along x, and in the centreline
        band's sub-bins the share of its samples and their mean height.  All fluid
        counts: counting only entered fluid biased h low wherever the slow wall layer
        was not yet replaced (entered_fraction_interface checks the interface band)."""
        sc = self.scene
        fluid = sim.kind == FLUID
        across = np.array([-1.0, sc.W + 1.0])
        n1, n = binned_sum(sim.x, sim.y, (sim.phase == 1).astype(float), fluid,
                           self.x_edges, across)
        prof, prof_y, prof_n = station_sums(sim.x, sim.y, sim.u, fluid, self.stations,
                                            self.y_edges)
        centre = fluid & (np.abs(sim.y - 0.5 * sc.W) < sc.l0)
        uc, uc_n = binned_sum(sim.x, sim.y, sim.u, centre, self.x_edges, across)
        nd, _ = binned_sum(sim.x, sim.y, sim.n_star / sc.n0, fluid, self.x_edges, across)
        band_y, band_n = binned_sum(sim.x, sim.y, sim.y, centre, self.x_edges, self.band_edges)
        # an l0-wide bin across W covers `rows` l0^2: per step, counts per l0^2 need it
        cells = np.full(n.shape[0], float(sc.rows))
        return ((n1[:, 0] * sc.W, n[:, 0]), (prof, prof_n), (uc[:, 0], uc_n[:, 0]),
                (prof_y, prof_n), (n1[:, 0], cells), (n[:, 0] - n1[:, 0], cells),
                (nd[:, 0], n[:, 0]), (band_n, np.repeat(uc_n, CENTRE_BAND_BINS, axis=1)),
                (band_y, band_n))

    def steady_signal(self, sim):
        """The interface on W/5 bins and the station profiles on W/10 bins: the test
        must see the mean flow settle, not the particle noise; the interface, scaled to
        the velocity, counts as much as the velocity."""
        sc = self.scene
        h, _ = interface_height(sim.x, sim.y, sim.phase, sim.kind, self.coarse_edges, sc.W)
        prof, _ = station_means(sim.x, sim.y, sim.u, sim.kind, self.stations,
                                self.coarse_y_edges)
        return np.concatenate([np.nan_to_num(h) / sc.W * sc.reference_velocity,
                               np.nan_to_num(prof).ravel()])

    def begin(self, sim):
        """Before the first step: where the flow accounting starts."""
        self.interval_start = (sim.t, self._passed(sim))

    def record(self, sim, events: Events):
        self.crossings[:2] += events.crossed_in
        self.crossings[2:] += events.crossed_out
        self.created += events.created
        self.removed += events.removed
        # interior free-surface particles: a closed channel must have none inside;
        # "interior": more than two kernel radii upstream of the outlet buffer, whose
        # frozen particles legitimately thin the fluid just before the outlet plane
        fluid_surface = sim.surface_mask & (sim.kind == FLUID)
        interior = int(np.count_nonzero(fluid_surface
                                        & (sim.x < self.outlet_x - 2 * self.scene.re)))
        self.surface_near_outlet_max = max(self.surface_near_outlet_max,
                                           int(np.count_nonzero(fluid_surface)) - interior)
        self.interior_surface_max = max(self.interior_surface_max, interior)
        self.interior_surface_interval = max(self.interior_surface_interval, interior)
        fields = self._fields(sim)
        if self.current is None:
            self.current = [np.zeros_like(a) for pair in fields for a in pair]
        for k, (total, count) in enumerate(fields):
            self.current[2 * k] += total
            self.current[2 * k + 1] += count
        if sim.t >= self.interval_end:
            self._close_interval(sim)

    def end(self, sim):
        """After the last step: a run that stopped before its first interval closed (a
        short max_steps or t_end) has its steps so far as its one interval, so that its
        averages exist."""
        if not self.intervals and self.current is not None:
            self._close_interval(sim)

    def _close_interval(self, sim):
        self.intervals.append(self.current)
        self.interface_intervals.append((self.current[0], self.current[1]))
        self.current = None
        self.interval_end += self.window / INTERVALS_PER_WINDOW
        s = self.series
        s["time"].append(sim.t)
        passed = self._passed(sim)
        t0, passed0 = self.interval_start
        self.flow_intervals.append((passed - passed0, sim.t - t0))
        self.interval_start = (sim.t, passed)
        rates = (passed - passed0) * self.scene.l0**2 / (sim.t - t0)
        for key, k in (("inflow_1", 0), ("inflow_2", 1), ("outflow_1", 2), ("outflow_2", 3)):
            s[key].append(rates[k])
        s["n_fluid"].append(int(np.count_nonzero(sim.kind == FLUID)))
        s["n_inflow"].append(int(np.count_nonzero(sim.kind == INFLOW)))
        s["n_outflow"].append(int(np.count_nonzero(sim.kind == OUTFLOW)))
        s["created"].append(self.created)
        s["removed"].append(self.removed)
        s["interior_surface"].append(self.interior_surface_interval)
        self.interior_surface_interval = 0

    def averaged(self):
        """Time averages over the last window of (h(x), station profiles, centreline u(x),
        mean particle height in each profile bin, phase-1 and phase-2 particles per l0^2
        along x, mean n*/n0 along x, share of the centreline samples and their mean
        height in each (x, band sub-bin))."""
        out = []
        for k in range(0, len(self.intervals[0]), 2):
            total = sum(iv[k] for iv in self.intervals)
            count = sum(iv[k + 1] for iv in self.intervals)
            out.append(ratio_of_sums(total, count))
        return out


def make_monitor(scene: Scene, window: float):
    return ChannelMonitor(scene, window) if scene.inlet is not None else PeriodicMonitor(
        scene, window)
