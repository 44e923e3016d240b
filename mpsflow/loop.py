"""The time loop: steps until the flow is steady, with progress and checkpoints.

The steady test averages the monitor's signal over quarter windows (a window is the
scene's slowest time scale, timescales.steady_window) and, every quarter window,
compares the mean of the last window with the mean of the window before
(steady_change).  The run is steady when that change has stayed under steady_tol at
every check over one whole window, and not before the scene's minimum time.

Why a whole window of checks and not one: two window means are blind to a swing whose
half-period is a window, at the phases where both windows straddle it alike.  At
mu1/mu2 = 100 (12,500 particles) the interface swings with a period of 0.4 flow-through
times (two windows) as its start-up overshoot dies away, and the change read 0.0145 /
0.0151 / 0.0088 / 0.0042 over the last window before a single check below 0.005
stopped the run at 2.15 flow-through times, mid-swing (developed RMSEP 0.99 %, against
0.36 % at 3 flow-through times).  The checks a quarter window apart see the swing at
four phases, so it cannot hide from all of them.  A run whose change falls steadily
runs three checks (three quarters of a window) longer.  A `Run` (the
simulation, its monitor and the loop's own state) is what a checkpoint holds, so a
resumed run continues exactly where it stopped.
"""
from __future__ import annotations

import logging
import math
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from .monitors import make_monitor
from .scene import Scene
from .step import Simulation
from .timescales import end_time, minimum_time, steady_window

log = logging.getLogger("mpsflow")

SAMPLES_PER_WINDOW = 4  # the steady test's signal is averaged over quarter windows


def steady_change(samples) -> float:
    """The steady test's measure: rms change between the mean signal of the last window
    and of the window before it, relative to the largest value of the last.

    Why two window means and not two quarter-window samples a window apart: the drift
    is seen over the same span, one window, but each side averages four samples whose
    particle noise is independent, so the noise floor halves (the sample-to-sample
    measure sat at 0.005-0.008 in developed channels, where the tolerance fired by
    chance)."""
    stacked = np.array(samples)
    half = len(stacked) // 2
    old = stacked[:half].mean(axis=0)
    new = stacked[half:].mean(axis=0)
    scale = max(np.abs(new).max(), 1e-300)
    return float(np.sqrt(np.mean((new - old) ** 2)) / scale)


def settled(changes, tol: float) -> bool:
    """The steady verdict on the history of steady_change: under tol at each of the
    last SAMPLES_PER_WINDOW checks, one window of them (module docstring)."""
    last_window = changes[-SAMPLES_PER_WINDOW:]
    return len(last_window) == SAMPLES_PER_WINDOW and max(last_window) < tol


@dataclass
class LoopState:
    """What the time loop carries from step to step besides the particles."""
    min_time: float
    t_end: float
    sample_every: float
    samples: deque = field(default_factory=lambda: deque(maxlen=2 * SAMPLES_PER_WINDOW))
    next_sample: float = 0.0
    change: float = math.inf
    steady: bool = False
    history: dict = field(default_factory=lambda: {"time": [], "steady_change": []})
    accumulated: np.ndarray | None = None
    accumulated_steps: int = 0
    elapsed: float = 0.0  # solver wall seconds, summed over resumed segments


@dataclass
class RunResult:
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    p: np.ndarray
    kind: np.ndarray
    phase: np.ndarray
    entered: np.ndarray
    n_steps: int
    t_final: float
    dt: float
    wall_time_s: float
    steady: bool
    steady_change: float
    history: dict = field(default_factory=dict)
    counters: dict = field(default_factory=dict)


class Run:
    """A simulation with its monitor and loop state: what a checkpoint holds."""

    def __init__(self, cfg: dict, scene: Scene):
        self.cfg = cfg
        self.sim = Simulation(cfg, scene)
        window = steady_window(cfg, scene)
        self.monitor = make_monitor(scene, window)
        self.state = LoopState(min_time=minimum_time(cfg, scene),
                               t_end=end_time(cfg, scene, self.sim.dt),
                               sample_every=max(window / SAMPLES_PER_WINDOW, self.sim.dt))
        self.monitor.begin(self.sim)

    @property
    def scene(self) -> Scene:
        return self.sim.scene

    def advance(self, progress=True, checkpoint=None) -> RunResult:
        """Step until steady (or t_end / max_steps).  checkpoint: None, or (save, seconds):
        every `seconds` of wall time save(self) is called."""
        st = self.state
        self._segment_start = time.perf_counter()
        try:
            self._steps(progress, checkpoint)
        finally:  # a diverged run's wall time is counted too
            st.elapsed += time.perf_counter() - self._segment_start
        sim = self.sim
        self.monitor.end(sim)
        return RunResult(
            x=sim.x, y=sim.y, u=sim.u, v=sim.v, p=sim.p, kind=sim.kind, phase=sim.phase,
            entered=sim.entered, n_steps=sim.step_count, t_final=sim.t, dt=sim.dt,
            wall_time_s=st.elapsed, steady=st.steady, steady_change=st.change,
            history={k: np.asarray(v) for k, v in st.history.items()},
            counters=dict(sim.counters))

    def _steps(self, progress, checkpoint):
        cfg, st, sim = self.cfg, self.state, self.sim
        last_log = last_checkpoint = self._segment_start
        while (not st.steady and sim.step_count < cfg["max_steps"]
               and sim.t < st.t_end * (1 - 1e-12)):
            events = sim.step()
            self.monitor.record(sim, events)
            # the signal is averaged over each sample interval, so that particle noise
            # does not mask (or fake) the slow approach to steady state
            sig = self.monitor.steady_signal(sim)
            st.accumulated = sig if st.accumulated is None else st.accumulated + sig
            st.accumulated_steps += 1
            if sim.t >= st.next_sample:
                st.samples.append(st.accumulated / st.accumulated_steps)
                st.accumulated, st.accumulated_steps = None, 0
                st.next_sample += st.sample_every
                if len(st.samples) == st.samples.maxlen:
                    st.change = steady_change(st.samples)
                    st.history["time"].append(sim.t)
                    st.history["steady_change"].append(st.change)
                    if (sim.t >= st.min_time
                            and settled(st.history["steady_change"], cfg["steady_tol"])):
                        st.steady = True
            now = time.perf_counter()
            if progress and now - last_log >= cfg["progress_interval"]:
                last_log = now
                rate = sim.t / (st.elapsed + now - self._segment_start)
                eta = (st.t_end - sim.t) / rate if rate > 0 else float("inf")
                log.info("step %d  t=%.4g s  dt=%.3g s  steady change=%.3g  "
                         "pressure residual=%.2g  ETA<=%.0f s", sim.step_count, sim.t,
                         sim.dt, st.change, sim.last_pressure_residual, eta)
            if checkpoint is not None and now - last_checkpoint >= checkpoint[1]:
                st.elapsed += now - self._segment_start
                self._segment_start = last_checkpoint = now
                checkpoint[0](self)
