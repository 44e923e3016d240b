"""Benchmark: full MPS step throughput at a given particle count (compilation excluded).

The channel is timed in its developed, disordered state, not in its first steps from the
lattice (which are cheaper: the solves start near their answer and no particle has
left a row yet).  The developed state is made once per configuration, by running one
flow-through time, and kept as a checkpoint in the cache directory; later benches start
from it.  The periodic scene is timed from rest after a few steps (its arrangement stays
a lattice).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import time
from pathlib import Path

import numpy as np

from .api import make_run, set_threads, warm_up
from .checkpoint import load_checkpoint, save_checkpoint
from .config import load_yaml, validate


def cache_dir() -> Path:
    base = os.environ.get("MPSFLOW_CACHE") or os.environ.get("XDG_CACHE_HOME")
    return Path(base or Path.home() / ".cache") / "mpsflow"


def bench_config(particles: int | None, scene: str, threads: int,
                 case: str | None = None) -> dict:
    """The run a bench times: a case file's (particles, if given, replacing its count) or,
    without one, a 5 W x W channel (or periodic strip) of the paper's problem 1 at 2e4."""
    if case is not None:
        raw = load_yaml(case)
        if particles is not None:
            raw["particles"] = particles
    else:
        raw = {"scene": scene, "particles": particles or 20000, "L": 5e-4, "W": 1e-4}
        if scene == "channel":
            raw.update(h1_inlet=0.3, u1_inlet=0.01, u2_inlet=0.01)
    raw.update(max_steps=10**9, t_end=1.0, steady_tol=1e-12, progress_interval=1e6,
               threads=threads, checkpoint_interval=1e6)
    return validate(raw)


def developed_run(cfg: dict, log=print):
    """The channel after one flow-through time, from the cache or made now."""
    key = {k: v for k, v in cfg.items() if k != "threads"}
    digest = hashlib.sha1(json.dumps(key, sort_keys=True).encode()).hexdigest()[:12]
    path = cache_dir() / f"bench-{cfg['scene']}-{digest}.checkpoint"
    # a state developed by other code of this version times this code's step as well
    run = load_checkpoint(path, cfg, make_run, same_code=False) if path.exists() else None
    if run is None:
        run = make_run(cfg)
        steps = int(math.ceil(run.scene.flow_through_time / run.sim.dt))
        log(f"making the developed state once: {steps} steps (one flow-through time) "
            f"-> {path}")
        for _ in range(steps):
            run.sim.step()
        save_checkpoint(run, path)
    return run


def benchmark(particles: int | None, steps: int, threads: int, scene: str = "periodic",
              case: str | None = None) -> dict:
    used = set_threads(threads)
    cfg = bench_config(particles, scene, used, case)
    scene = cfg["scene"]
    compile_s = warm_up(cfg)
    if scene == "channel":
        sim = developed_run(cfg).sim
    else:
        sim = make_run(cfg).sim
        for _ in range(5):  # start the flow so the solves are not trivial
            sim.step()
    n_fluid = int(np.sum(sim.kind == 0))
    sim.stage_seconds = {}
    counters = dict(sim.counters)
    start = time.perf_counter()
    for _ in range(steps):
        sim.step()
    wall = time.perf_counter() - start
    rate = n_fluid * steps / wall
    out = {"scene": scene, "fluid_particles": n_fluid, "W_over_l0": sim.scene.rows,
           "threads": used, "steps": steps, "wall_s": wall, "ms_per_step": 1e3 * wall / steps,
           "particle_steps_per_s": rate, "us_per_particle_step": 1e6 / rate,
           "kernel_load_s": compile_s,
           "pressure_iterations_per_step":
               (sim.counters["pressure_iterations"] - counters["pressure_iterations"]) / steps,
           "viscous_iterations_per_step":
               (sim.counters["viscous_iterations"] - counters["viscous_iterations"]) / steps}
    for k, v in out.items():
        print(f"{k:32s} {v:.4g}" if isinstance(v, float) and not math.isnan(v) else f"{k:32s} {v}")
    print("stage (ms per step):")
    for stage, seconds in sim.stage_seconds.items():
        out[f"ms_{stage}"] = 1e3 * seconds / steps
        print(f"  {stage:30s} {1e3 * seconds / steps:7.2f}")
    return out
