"""Stability study: where the time integration fails, in the least scene that can tell.

A stability question needs no inlet: the periodic channel (fully developed flow, started
from rest, driven by the exact pressure gradient) is swept over the Courant number
C = u_max dt / l0 and the diffusion number D = nu_max dt / l0^2 for the implicit and the explicit viscosity,
and over the viscosity ratio mu1/mu2 at one Courant number.  For a point (C, D) the
time step follows from C and the viscosity from D, so the two are set independently.

Each run goes a fixed number of steps (no steady stop) and is classed stable-accurate
(RMSEP within tolerance at the last step),
stable-inaccurate (finite, RMSEP above tolerance) or diverged, with the cause the solver
detected (NaN, wall penetration, particle clustering, number-density collapse, velocity
blow-up) and the step.  A divergence is an outcome here, never an error.
"""
from __future__ import annotations

import math

import numpy as np

import time

import xarray as xr

from ..api import make_run
from ..config import resolution, validate
from ..diagnostics import periodic_diagnostics
from ..exact import developed_solution
from ..health import DIVERGENCE_CAUSES, STABILITY_CLASSES, SimulationDiverged
from ..limits import case_explicit_limit, explicit_diffusion_limit
from ..output import add_provenance
from ..particles import FLUID
from ..scene import build_scene
from ..variables import cf
from ..viscosity import explicit_limit

CLASSES = STABILITY_CLASSES


def point_config(viscosity: str, courant: float, diffusion: float, mu_ratio: float,
                 w_over_l0: int, max_steps: int, base: dict | None = None) -> dict:
    """The periodic configuration whose dt gives `courant` and whose largest kinematic
    viscosity gives `diffusion` (nu dt / l0^2), phase 1 mu_ratio times more viscous."""
    cfg = validate({**(base or {}), "scene": "periodic", "w_over_l0": w_over_l0,
                    "h1_inlet": 0.5})
    l0, _, _ = resolution(cfg)
    rho = cfg["rho1"]
    # the developed maximum velocity at the mean velocity sets the Courant number
    u_max = developed_solution(cfg["W"], mu_ratio, 1.0, h=0.5,
                               mean_velocity=cfg["u_mean"]).max_velocity
    dt = courant * l0 / u_max
    mu1 = rho * diffusion * l0**2 / dt
    # no steady stop: a slow instability near a limit grows over hundreds of steps after
    # the profile has (almost) settled, so every stable run goes the full max_steps
    return validate({**cfg, "viscosity": viscosity, "dt": dt, "mu1": mu1, "mu2": mu1 / mu_ratio,
                     "rho2": rho, "max_steps": max_steps,
                     "steady_tol": 1e-12, "t_end": 1e3, "progress_interval": 1e6})


def classify_point(cfg: dict, tolerance: float) -> dict:
    """Run one point; its class, cause, step, RMSEP and wall time."""
    run = make_run(cfg)
    start = time.perf_counter()
    try:
        result = run.advance(progress=False)
    except SimulationDiverged as err:
        return {"class": 2, "cause": DIVERGENCE_CAUSES.index(err.kind) + 1, "step": err.step,
                "rmsep": math.nan, "wall": time.perf_counter() - start}
    rmsep = periodic_diagnostics(result, run.scene)[1]["velocity_rmsep"]
    return {"class": 0 if rmsep <= tolerance else 1, "cause": 0, "step": result.n_steps,
            "rmsep": rmsep, "wall": time.perf_counter() - start}


def expected_particle_steps(spec: dict) -> float:
    """Upper bound of a viscosity's scan cost (every point runs max_steps) for the
    workflow's job order; spec is the workflow's `stability` section."""
    cfg = point_config("implicit", spec["ratio_courant"], 1.0, 1.0, spec["w_over_l0"],
                       spec["max_steps"])
    fluid = int(np.count_nonzero(build_scene(cfg).kind == FLUID))
    points = (len(spec["courant"]) + len(spec["mu_ratio"])) * len(spec["diffusion_number"])
    return float(points * fluid * spec["max_steps"])


def scan(viscosity: str, courants, diffusions, mu_ratios, ratio_courant: float,
         w_over_l0: int = 20, max_steps: int = 3000, tolerance: float = 0.02):
    """Dataset of one viscosity: a (courant, diffusion_number) map at mu1/mu2 = 1 and a
    (mu_ratio, diffusion_number) map at courant = ratio_courant."""
    def grid(first, second, make):
        shape = (len(first), len(second))
        out = {k: np.zeros(shape, dtype=np.int32) for k in ("class", "cause", "step")}
        out.update({k: np.full(shape, np.nan) for k in ("rmsep", "wall")})
        for i, a in enumerate(first):
            for j, b in enumerate(second):
                for key, value in classify_point(make(a, b), tolerance).items():
                    out[key][i, j] = value
        return out

    base = validate({})
    cd = grid(courants, diffusions,
              lambda c, d: point_config(viscosity, c, d, 1.0, w_over_l0, max_steps))
    md = grid(mu_ratios, diffusions,
              lambda m, d: point_config(viscosity, ratio_courant, d, m, w_over_l0, max_steps))
    flag = {"flag_values": np.arange(len(CLASSES), dtype=np.int32),
            "flag_meanings": " ".join(CLASSES)}
    cause = {"flag_values": np.arange(len(DIVERGENCE_CAUSES) + 1, dtype=np.int32),
             "flag_meanings": " ".join(("none",) + DIVERGENCE_CAUSES)}
    data = {}
    for prefix, dims, out in (("", ("courant", "diffusion_number"), cd),
                              ("ratio_", ("mu_ratio", "diffusion_number"), md)):
        data[f"{prefix}outcome"] = (dims, out["class"], {**cf("outcome"), **flag})
        data[f"{prefix}divergence_cause"] = (dims, out["cause"], {**cf("divergence_cause"),
                                                                   **cause})
        data[f"{prefix}steps"] = (dims, out["step"], cf("steps_run"))
        data[f"{prefix}velocity_rmsep"] = (dims, out["rmsep"], cf("run_velocity_rmsep"))
        data[f"{prefix}wall_time_s"] = (dims, out["wall"], cf("run_wall_time_s"))
    # the Newtonian stress that unequal viscosities take lowers the explicit limit
    data["ratio_explicit_limit"] = ("mu_ratio", np.array(
        [case_explicit_limit(base["re_over_l0"], base["scheme"], m, 1.0)
         for m in mu_ratios]), cf("explicit_limit"))
    ds = xr.Dataset(data, coords={
        "courant": ("courant", np.asarray(courants, float), cf("courant")),
        "diffusion_number": ("diffusion_number", np.asarray(diffusions, float),
                             cf("diffusion_number")),
        "mu_ratio": ("mu_ratio", np.asarray(mu_ratios, float), cf("mu_ratio"))})
    ds.attrs.update({
        "viscosity": viscosity, "w_over_l0": w_over_l0, "max_steps": max_steps,
        "rmsep_tolerance": tolerance, "ratio_courant": ratio_courant,
        "explicit_limit_walls": explicit_limit(base["re_over_l0"]),
        "explicit_limit_von_neumann": explicit_diffusion_limit(base["re_over_l0"]),
        "courant_limit_practice": 0.2,
    })
    return ds


def combine(datasets):
    """One dataset of all viscosities along a `viscosity` dimension."""
    viscosities = [d.attrs["viscosity"] for d in datasets]
    # the explicit limit per viscosity ratio is the operator's, the same for both
    # integrations: kept once
    mapped = [v for v in datasets[0].data_vars if v != "ratio_explicit_limit"]
    ds = xr.concat(datasets, dim="viscosity", data_vars=mapped, combine_attrs="drop_conflicts")
    ds = ds.assign_coords(viscosity=("viscosity", np.asarray(viscosities, dtype=str)))
    ds["viscosity"].attrs.update(cf("viscosity"))
    spec = datasets[0].attrs.get("configuration", "{}")
    add_provenance(ds, {}, int(datasets[0].attrs.get("threads", 1)), {},
                   "mpsflow stability maps of the viscosity time integrations", "mpsflow.stability")
    ds.attrs["configuration"] = spec  # the study's settings, as each viscosity ran them
    return ds


def boundaries(ds) -> dict:
    """Measured boundaries of each viscosity time integration at mu1/mu2 = 1: for every
    Courant number, the largest diffusion number with no diverged run at or below it
    ("stable"), and with every run at or below it stable and accurate ("accurate"); None
    where the smallest mapped diffusion number already fails."""
    out = {}
    for s in ds["viscosity"].values:
        per_c = {}
        for c in ds["courant"].values:
            classes = ds["outcome"].sel(viscosity=s, courant=c).values
            per_c[float(c)] = {"stable": _largest_below(ds, classes, 2),
                               "accurate": _largest_below(ds, classes, 1)}
        out[str(s)] = per_c
    return out


def _largest_below(ds, classes, failing):
    """The largest diffusion number before the first run of class >= failing."""
    largest = None
    for d, k in zip(ds["diffusion_number"].values, classes):
        if k >= failing:
            break
        largest = float(d)
    return largest
