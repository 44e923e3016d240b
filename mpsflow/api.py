"""The pipeline of one case: config -> scene -> run -> diagnostics -> NetCDF."""
from __future__ import annotations

import logging
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from .checkpoint import load_checkpoint, save_checkpoint
from .config import ConfigError, validate
from .diagnostics import diagnose
from .health import SimulationDiverged
from .limits import check_limits
from .loop import Run, RunResult
from .output import divergence_dataset, run_dataset, write_atomic
from .particles import FLUID
from .scene import build_scene
from .schemes import SCHEMES
from .timescales import minimum_time, steady_window, time_step

log = logging.getLogger("mpsflow")


@dataclass
class CaseOutcome:
    """What run_case gives back: the final state, the diagnostics, the dataset written."""
    result: RunResult | None
    fields: dict | None
    scalars: dict | None
    series: dict | None
    dataset: object | None


def set_threads(threads: int) -> int:
    """Numba threads for this process (capped at what numba was started with)."""
    usable = max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))
    numba.set_num_threads(usable)
    return usable


def make_run(cfg: dict) -> Run:
    return Run(cfg, build_scene(cfg))


# a kernel load from numba's cache takes well under this; past it, kernels are compiling
COMPILE_NOTICE_S = 2.0
COMPILE_PROGRESS_S = 10.0


@contextmanager
def compile_notice(after: float = COMPILE_NOTICE_S, every: float = COMPILE_PROGRESS_S):
    """Around a kernel warm-up: if it lasts past `after` seconds (it is compiling, not
    loading), say so and how to do it ahead, then how long it has taken every `every`
    seconds, so that a first run is not silent for a minute."""
    done = threading.Event()
    start = time.perf_counter()

    def tell():
        if done.wait(after):
            return
        log.info("compiling numba kernels: the first run after an install or a code "
                 "change does this once (about a minute); `mpsflow warm-up` does it ahead")
        while not done.wait(every):
            log.info("still compiling numba kernels: %.0f s", time.perf_counter() - start)

    teller = threading.Thread(target=tell, daemon=True)
    teller.start()
    try:
        yield
    finally:
        done.set()
        teller.join()


def warm_up(cfg: dict) -> float:
    """Compile (or load from the cache) every kernel the case needs on a tiny scene of
    the same kind, so that the timed run excludes compilation.  Returns seconds spent."""
    start = time.perf_counter()
    with compile_notice():
        _tiny_run(cfg)
    return time.perf_counter() - start


def _tiny_run(cfg: dict) -> None:
    """Two steps of a scene of the case's kind at W/l0 = 10: every kernel it calls."""
    small = dict(cfg)
    small.update(particles=None, w_over_l0=10, L=None, max_steps=2, t_end=None, dt=None,
                 progress_interval=1e6, min_time=0.0)
    if cfg["scene"] == "channel":
        small.update(L=2 * cfg["W"])
    make_run(validate(small)).advance(progress=False)


def warm_up_all() -> float:
    """Compile into numba's cache every kernel a case can need (both scenes, every
    scheme, one viscosity and two, implicit and explicit viscosity), so that no later
    run compiles: `mpsflow warm-up`, and the workflow's first job.  Returns seconds."""
    start = time.perf_counter()
    with compile_notice():
        for scene in ("periodic", "channel"):
            for scheme in SCHEMES:
                for mu1 in (1e-3, 2e-3):
                    for viscosity in ("implicit", "explicit"):
                        _tiny_run(validate({"scene": scene, "scheme": scheme, "mu1": mu1,
                                            "viscosity": viscosity, "w_over_l0": 10}))
    return time.perf_counter() - start


def expected_particle_steps(cfg: dict) -> float:
    """Rough cost of a case before it runs: fluid particles times the steps of its
    shortest run (its minimum time, else the steady window, or max_steps).  The workflow
    starts the costliest jobs first with it and sizes cluster jobs by it."""
    scene = build_scene(cfg)
    dt = time_step(cfg, scene)
    span = minimum_time(cfg, scene) or steady_window(cfg, scene)
    steps = min(span / dt, cfg["max_steps"])
    return float(np.count_nonzero(scene.kind == FLUID) * steps)


def checkpoint_path(out_path) -> Path:
    """Where a run writing out_path keeps its checkpoint."""
    out_path = Path(out_path)
    return out_path.with_name(out_path.name + ".checkpoint")


class RunFailed(Exception):
    """An unexpected error inside a run (not bad input, not divergence): a fault of
    mpsflow.  Carries the step it happened at; the original exception is its cause."""

    def __init__(self, step: int, t: float, cause: BaseException):
        self.step, self.t = step, t
        first = (str(cause).strip().splitlines() or [""])[0]  # the report is one line
        super().__init__(f"{type(cause).__name__} at step {step} (t = {t:.4g} s): {first}")


def run_case(cfg_raw: dict, out_path=None, threads: int | None = None, progress=True,
             resume: bool = False, record_divergence: bool = False):
    """Run one validated case; write the NetCDF file if out_path is given.

    With an output path the run checkpoints every `checkpoint_interval` wall seconds to
    <out>.checkpoint (removed once the NetCDF file is written); with resume=True a
    checkpoint of the same configuration is continued instead of starting afresh.
    Raises ConfigError before any work, SimulationDiverged (nothing written) on blow-up;
    with record_divergence (a study where divergence is an outcome) the file then holds
    only the outcome: diverged = 1, the cause, the step and the report, and no fields.
    Any other error raises RunFailed (nothing written) naming the step it stopped at.
    Returns a CaseOutcome (all None for a diverged run whose outcome was recorded).
    """
    cfg = validate(cfg_raw)  # idempotent on a validated configuration
    if not record_divergence:
        check_limits(cfg)
    held: list = []  # the run, once it exists: the step a failure names
    try:
        return _run_validated(cfg, out_path, threads, progress, resume, record_divergence,
                              held)
    except (ConfigError, SimulationDiverged):
        raise
    except Exception as err:  # noqa: BLE001  (reported with its step, then re-raised)
        stop = _interruption(err)
        if stop is not None:  # a signal's exit that surfaced through a compiled kernel
            raise stop from None
        sim = held[0].sim if held else None
        raise RunFailed(sim.step_count if sim else 0, sim.t if sim else 0.0, err) from err


def _interruption(err: BaseException) -> BaseException | None:
    """The SystemExit or KeyboardInterrupt behind err, if any: one raised (by a signal
    handler) while numba returned from a kernel surfaces as a SystemError."""
    seen = set()
    while err is not None and id(err) not in seen:
        seen.add(id(err))
        if isinstance(err, (SystemExit, KeyboardInterrupt)):
            return err
        err = err.__cause__ or err.__context__
    return None


def _run_validated(cfg, out_path, threads, progress, resume, record_divergence, held):
    used = set_threads(threads if threads is not None else cfg["threads"])
    compile_s = warm_up(cfg)
    log.info("kernels ready in %.1f s (compilation or cache load); %d threads", compile_s, used)
    checkpoint = None
    if out_path is not None and cfg["checkpoint_interval"] > 0:
        path = checkpoint_path(out_path)
        checkpoint = (lambda run: save_checkpoint(run, path), cfg["checkpoint_interval"])
    run = (load_checkpoint(checkpoint_path(out_path), cfg, make_run)
           if resume and out_path else None)
    if run is None:
        run = make_run(cfg)
    held.append(run)
    log.info("scene %s, scheme %s: %d fluid particles, W/l0 = %d, dt = %.3g s", cfg["scene"],
             cfg["scheme"], int(np.count_nonzero(run.sim.kind == FLUID)), run.scene.rows,
             run.sim.dt)
    try:
        result = run.advance(progress=progress, checkpoint=checkpoint)
    except SimulationDiverged as err:
        if out_path is not None:  # resuming would diverge again: leave nothing behind
            checkpoint_path(out_path).unlink(missing_ok=True)
        if record_divergence and out_path is not None:
            log.warning("%s; recorded as the outcome of this case", err)
            write_atomic(divergence_dataset(cfg, used, err, run.state.elapsed, compile_s),
                         out_path)
            return CaseOutcome(None, None, None, None, None)
        raise
    fields, scalars, series = diagnose(cfg, run, result)
    scalars["compile_time_s"] = compile_s
    ds = None
    if out_path is not None:
        ds = run_dataset(fields, scalars, series, cfg, used)
        write_atomic(ds, out_path)
        checkpoint_path(out_path).unlink(missing_ok=True)
    return CaseOutcome(result, fields, scalars, series, ds)
