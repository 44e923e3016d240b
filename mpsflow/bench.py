"""Benchmark: full MPS step throughput at a given particle count (compilation excluded)."""
from __future__ import annotations

import math
import time

import numpy as np

from .api import make_simulation, set_threads, warm_up
from .config import validate


def benchmark(particles: int, steps: int, threads: int, scene: str = "periodic") -> dict:
    used = set_threads(threads)
    # A 5 W x W channel at the requested count: the paper's aspect ratio.
    cfg = validate({"scene": scene, "particles": particles, "L": 5e-4, "W": 1e-4,
                    "max_steps": steps + 5, "t_end": 1.0, "steady_tol": 1e-12,
                    "progress_interval": 1e6, "threads": used})
    compile_s = warm_up(cfg)
    sim = make_simulation(cfg)
    for _ in range(5):  # start the flow so the solves are not trivial
        sim.step()
    n_fluid = int(np.sum(sim.kind == 0))
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - start
    rate = n_fluid * steps / wall
    out = {"scene": scene, "fluid_particles": n_fluid, "W_over_l0": sim.scene.rows,
           "threads": used, "steps": steps, "wall_s": wall, "ms_per_step": 1e3 * wall / steps,
           "particle_steps_per_s": rate, "kernel_load_s": compile_s,
           "pressure_iterations_per_step": sim.counters["pressure_iterations"] / (steps + 5)}
    for k, v in out.items():
        print(f"{k:32s} {v:.4g}" if isinstance(v, float) and not math.isnan(v) else f"{k:32s} {v}")
    return out
