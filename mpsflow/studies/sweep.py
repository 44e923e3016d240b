"""The case-space sweep: random physical cases run as a user runs them, each classified.

A case is drawn from the space a researcher of liquid-liquid flow between plates works
in (SPACE): plate distance, channel length, particle count, inlet height, viscosity and
density ratios, inlet velocities, scheme and thread count, written from physical keys
only.  Each runs through the command line (`mpsflow run`, a subprocess, as a user would
run it) for a fixed number of steps, and ends in exactly one outcome:

- `steady` or `time_limit`: exit 0, a verdict, and a run file whose data are finite;
- `diverged`: exit 3, the cause named, nothing written;
- `refused`: exit 2 at validation, the key named, nothing written;
- `fault`: anything else (exit 1 or 4, a traceback, a signal, a hang past the timeout,
  a file with NaN or Inf, a file left behind by a failed run).  A fault is a defect of
  mpsflow: the sweep exists to find them.
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import netCDF4
import numpy as np
import yaml

from ..config import ConfigError, resolution, validate
from ..output import write_text_atomic

OUTCOMES = ("steady", "time_limit", "diverged", "refused", "fault")
SCHEMES = ("consistent", "paper", "paper_pnd")
THREADS = (1, 2, 4)


@dataclass(frozen=True)
class SweepSpace:
    """The ranges cases are drawn from (log-uniform where a range spans decades)."""
    width: tuple = (1e-5, 1e-2)  # m, plate distance W
    length: tuple = (1.0, 20.0)  # channel length L / W (uniform)
    period: tuple = (0.2, 2.0)  # periodic strip: period L / W (uniform)
    particles: tuple = (2000, 100000)  # fluid particles, with W / l0 at least min_rows
    min_rows: int = 20
    inlet_height: tuple = (0.1, 0.9)  # h1_inlet (uniform)
    viscosity_ratio: tuple = (0.01, 100.0)  # mu1 / mu2
    viscosity: tuple = (5e-4, 1e-2)  # Pa s, mu2
    density_ratio: tuple = (0.1, 10.0)  # rho1 / rho2
    density: tuple = (700.0, 1500.0)  # kg m-3, rho2 (uniform)
    velocity: tuple = (1e-4, 0.2)  # m s-1, mean inlet velocity
    velocity_ratio: tuple = (0.2, 5.0)  # u1_inlet / u2_inlet
    periodic_share: float = 0.2  # of the cases, periodic strips (the rest: channels)


SPACE = SweepSpace()


def _log_uniform(rng, lo, hi) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _sig(value: float, digits: int = 4) -> float:
    """A drawn value as a user would type it: four significant digits."""
    return float(f"{value:.{digits}g}")


def draw_case(rng, space: SweepSpace = SPACE, steps: int = 300) -> dict:
    """One case's configuration (physical keys, scheme, threads, steps)."""
    periodic = rng.uniform() < space.periodic_share
    W = _sig(_log_uniform(rng, *space.width))
    aspect = rng.uniform(*(space.period if periodic else space.length))
    # W / l0 >= min_rows means particles >= aspect min_rows^2
    least = max(space.particles[0], math.ceil(aspect * space.min_rows ** 2))
    particles = int(round(_log_uniform(rng, least, space.particles[1])))
    mu2 = _sig(_log_uniform(rng, *space.viscosity))
    rho2 = _sig(rng.uniform(*space.density))
    case = {"scene": "periodic" if periodic else "channel", "W": W, "L": _sig(aspect * W),
            "particles": particles, "h1_inlet": _sig(rng.uniform(*space.inlet_height), 3),
            "mu2": mu2, "mu1": _sig(mu2 * _log_uniform(rng, *space.viscosity_ratio)),
            "rho2": rho2, "rho1": _sig(rho2 * _log_uniform(rng, *space.density_ratio)),
            "scheme": SCHEMES[rng.integers(len(SCHEMES))],
            "threads": int(THREADS[rng.integers(len(THREADS))]),
            "max_steps": steps}
    mean = _log_uniform(rng, *space.velocity)
    if periodic:
        case["u_mean"] = _sig(mean)
    else:  # u1 / u2 = r about the mean: u1 = mean sqrt(r), u2 = mean / sqrt(r)
        ratio = math.sqrt(_log_uniform(rng, *space.velocity_ratio))
        case["u1_inlet"], case["u2_inlet"] = _sig(mean * ratio), _sig(mean / ratio)
    return case


def draw_cases(count: int, seed: int, steps: int = 300) -> list[dict]:
    """count cases of the space, the same for the same seed."""
    rng = np.random.default_rng(seed)
    return [draw_case(rng, steps=steps) for _ in range(count)]


def case_features(case: dict) -> dict:
    """The derived figures a table row shows beside the keys: W / l0, the ratios and the
    inlet Reynolds number of the faster layer (of the mean velocity, periodic)."""
    row = {"mu_ratio": case["mu1"] / case["mu2"], "rho_ratio": case["rho1"] / case["rho2"],
           "L_over_W": case["L"] / case["W"]}
    try:
        cfg = validate(dict(case))
        row["w_over_l0"] = resolution(cfg)[1]
    except ConfigError:
        row["w_over_l0"] = -1
    u = (case["u_mean"],) * 2 if "u_mean" in case else (case["u1_inlet"], case["u2_inlet"])
    row["reynolds"] = max(case["rho1"] * u[0] / case["mu1"],
                          case["rho2"] * u[1] / case["mu2"]) * case["W"]
    return row


def _finite_file(path: Path) -> str | None:
    """None if every floating variable of the file is finite (fill values aside), else
    the name of the first that is not."""
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_mask(False)
        for name, var in nc.variables.items():
            if np.issubdtype(var.dtype, np.floating) and not np.isfinite(var[...]).all():
                return name
    return None


def _last_line(text: str) -> str:
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return lines[-1].strip() if lines else ""


def classify(returncode: int | None, stderr: str, out: Path, timed_out: bool) -> dict:
    """The outcome of one `mpsflow run`, from its exit code, its stderr and what it left
    at the output path (module docstring)."""
    message = _last_line(stderr)
    left = out.exists()
    if timed_out:
        return {"outcome": "fault", "message": "hung past the sweep's timeout"}
    if "Traceback (most recent call last)" in stderr:
        return {"outcome": "fault", "message": f"traceback (exit {returncode}): {message}"}
    if returncode == 0:
        if not left:
            return {"outcome": "fault", "message": "exit 0 but no run file"}
        bad = _finite_file(out)
        if bad is not None:
            return {"outcome": "fault", "message": f"variable {bad} holds NaN or Inf"}
        with netCDF4.Dataset(out) as nc:
            steady = bool(nc.getncattr("steady"))
            figures = {k: float(nc.getncattr(k)) for k in
                       ("n_steps", "wall_time_s", "velocity_rmsep", "interface_error")
                       if k in nc.ncattrs()}
        return {"outcome": "steady" if steady else "time_limit", "message": "", **figures}
    if left:
        return {"outcome": "fault", "message": f"exit {returncode} left a file: {message}"}
    if returncode == 3 and "diverged" in message:
        return {"outcome": "diverged", "message": message}
    if returncode == 2 and message.startswith("mpsflow: error:"):
        return {"outcome": "refused", "message": message}
    return {"outcome": "fault", "message": f"exit {returncode}: {message}"}


def run_one(case: dict, config: Path, log: Path, timeout: float = 1800.0) -> dict:
    """Write the case to the file config, run it with `mpsflow run` at its own thread
    count, put its stderr into the file log and classify it.  The run file (beside the
    case file) is read for the row and removed; the case file stays, to rerun it."""
    config, log = Path(config), Path(log)
    config.parent.mkdir(parents=True, exist_ok=True)
    config.write_text(yaml.safe_dump({k: v for k, v in case.items() if k != "threads"},
                                     sort_keys=True))
    out = config.with_suffix(".nc")
    out.unlink(missing_ok=True)
    threads = case["threads"]
    env = dict(os.environ)
    # the same mpsflow as this process's, wherever it was imported from
    root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
    # numba starts no more threads than NUMBA_NUM_THREADS (default: the cores), so a
    # 4-thread case on fewer cores asks for them here, as a user on a larger machine gets
    env["NUMBA_NUM_THREADS"] = str(max(threads, os.cpu_count() or 1))
    command = [sys.executable, "-m", "mpsflow", "run", str(config), "--out", str(out),
               "--threads", str(threads)]
    start = time.perf_counter()
    try:
        proc = subprocess.run(command, env=env, capture_output=True, text=True,
                              timeout=timeout)
        code, stderr, timed_out = proc.returncode, proc.stderr, False
    except subprocess.TimeoutExpired as err:
        code, timed_out = None, True
        stderr = err.stderr.decode() if isinstance(err.stderr, bytes) else (err.stderr or "")
    row = {"exit_code": -999 if code is None else code,
           "process_s": time.perf_counter() - start,
           **classify(code, stderr, out, timed_out)}
    log.parent.mkdir(parents=True, exist_ok=True)
    log.write_text(" ".join(command) + "\n" + stderr)
    out.unlink(missing_ok=True)
    return row


def sweep_row(index: int, case: dict, result: dict) -> dict:
    """One row of the sweep table: the case's keys, its derived figures, the outcome."""
    return {"case": index, **case, **case_features(case), **result}


COLUMNS = ("case", "scene", "scheme", "threads", "W", "L", "L_over_W", "particles",
           "w_over_l0", "h1_inlet", "mu1", "mu2", "mu_ratio", "rho1", "rho2", "rho_ratio",
           "u1_inlet", "u2_inlet", "u_mean", "reynolds", "max_steps", "exit_code",
           "outcome", "n_steps", "wall_time_s", "process_s", "velocity_rmsep",
           "interface_error", "message")


def write_table(rows: list[dict], csv_path: Path, md_path: Path, seed: int) -> None:
    """The sweep's table (CSV, every case) and its summary (Markdown: the count of each
    outcome, by scheme and by thread count, and every fault), each written atomically."""
    rows = sorted(rows, key=lambda r: r["case"])
    write_text_atomic(_csv_text(rows), csv_path)
    counts = {o: sum(r["outcome"] == o for r in rows) for o in OUTCOMES}
    lines = [f"# Case-space sweep: {len(rows)} cases (seed {seed})", "",
             "Each case ran `mpsflow run` for its `max_steps`; mpsflow/studies/sweep.py "
             "defines the space and the outcomes. Every case is in results/sweep.csv.", "",
             "| outcome | " + " | ".join(OUTCOMES) + " |",
             "|---|" + "---|" * len(OUTCOMES),
             "| all | " + " | ".join(str(counts[o]) for o in OUTCOMES) + " |"]
    for field, values in (("scheme", SCHEMES), ("threads", THREADS),
                          ("scene", ("channel", "periodic"))):
        for value in values:
            sub = [r for r in rows if r[field] == value]
            lines.append(f"| {field} {value} | " + " | ".join(
                str(sum(r["outcome"] == o for r in sub)) for o in OUTCOMES) + " |")
    faults = [r for r in rows if r["outcome"] == "fault"]
    lines += ["", f"Faults: {len(faults)}."]
    lines += [f"- case {r['case']}: {r['message']}" for r in faults]
    for outcome in ("diverged", "refused"):
        causes: dict = {}
        for r in rows:
            if r["outcome"] == outcome:
                key = _cause(r["message"])
                causes[key] = causes.get(key, 0) + 1
        if causes:
            lines += ["", f"Causes, {outcome}:"]
            lines += [f"- {n} x {c}" for c, n in sorted(causes.items(), key=lambda kv: -kv[1])]
    write_text_atomic("\n".join(lines) + "\n", md_path)


def _cause(message: str) -> str:
    """A divergence's or refusal's kind, without its case-specific numbers."""
    text = message.removeprefix("mpsflow: error: ")
    if text.startswith("simulation diverged") and "): " in text:
        text = text.split("): ", 1)[1]  # the cause, after the step and time
    for stop in (":", ";", " ("):
        text = text.split(stop)[0]
    return text.strip()


def _csv_text(rows) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, extrasaction="ignore")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: r.get(k, "") for k in COLUMNS})
    return buf.getvalue()


def read_row(path: Path) -> dict:
    return json.loads(Path(path).read_text())
