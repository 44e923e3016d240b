"""Divergence detection: what a diverging run is classed as, and the report it carries.

A check runs after every step, and two within it: on the viscous prediction (a
non-finite or runaway u*) and on the number density at the predicted positions (a
particle with no neighbour), either of which would otherwise reach the pressure solve as
an empty matrix row.  The first failed test stops the run with SimulationDiverged, whose
report says where the worst particle sits and what the last pressure solve and number
density looked like.  Nothing is written for such a run
(except in a study where divergence is the outcome being mapped).
"""
from __future__ import annotations

import numpy as np

# what a diverging run is classed as (the stability studies store the index + 1)
DIVERGENCE_CAUSES = ("nan", "wall_penetration", "particle_clustering",
                     "number_density_collapse", "velocity_blow_up", "backflow")
CLUSTERING_FACTOR = 2.0  # n*/n0 above this: particles have piled onto each other
COLLAPSE_FACTOR = 0.25  # n*/n0 below this: a hole has opened (the channel start-up
# leaves transient voids down to 0.39 n0 near the walls behind the inlet: not a failure)
STABILITY_CLASSES = ("stable_accurate", "stable_inaccurate", "diverged")  # a mapped run's
BLOW_UP_FACTOR = 10.0  # no particle of these flows moves 10x faster than the reference


class SimulationDiverged(RuntimeError):
    """The run blew up; `cause` names what was detected, `kind` classes it (one of
    DIVERGENCE_CAUSES) and `step` says when; `report` holds what the last step did."""

    def __init__(self, cause: str, step: int, t: float, kind: str = "nan",
                 report: dict | None = None):
        text = f"simulation diverged at step {step} (t = {t:.4g} s): {cause}"
        if report:
            text += "; " + ", ".join(f"{k} {v}" for k, v in report.items())
        super().__init__(text)
        self.cause, self.step, self.t, self.kind = cause, step, t, kind
        self.report = dict(report or {})


def detect(x, y, u, v, p, n_ratio, W, reference_velocity):
    """(message, kind) of the first failed test on the fluid particles, or None."""
    # one close pair (n* = 2 n0 seen in a healthy channel) or one small void is not a
    # failure: clustering and collapse need 1 % of the fluid (and 3)
    many = max(3, n_ratio.size // 100)
    if not (np.isfinite(u).all() and np.isfinite(v).all() and np.isfinite(x).all()
            and np.isfinite(y).all() and np.isfinite(p).all()):
        return "NaN or Inf in velocity, position or pressure", "nan"
    out = (y < 0) | (y > W)
    if out.any():
        first = np.flatnonzero(out)[0]
        return (f"wall penetration: {int(out.sum())} fluid particles crossed a plate "
                f"(first at x = {x[first]:.4g} m, y = {y[first]:.4g} m)", "wall_penetration")
    dense = np.count_nonzero(n_ratio > CLUSTERING_FACTOR)
    if dense > many:
        return (f"particle clustering: {dense} fluid particles above {CLUSTERING_FACTOR:g} n0 "
                f"(max {n_ratio.max():.2f} n0)", "particle_clustering")
    sparse = np.count_nonzero(n_ratio < COLLAPSE_FACTOR)
    if sparse > many:
        return (f"number-density collapse: {sparse} fluid particles below "
                f"{COLLAPSE_FACTOR:g} n0 (min {n_ratio.min():.2f} n0)",
                "number_density_collapse")
    return _blow_up(u, v, reference_velocity, "u")


def _blow_up(u, v, reference_velocity, name):
    speed = np.sqrt(u * u + v * v).max(initial=0.0)
    if speed > BLOW_UP_FACTOR * reference_velocity:
        return (f"velocity blow-up: |{name}| = {speed:.3g} m/s exceeds {BLOW_UP_FACTOR:g} times "
                f"the reference velocity {reference_velocity:.3g} m/s", "velocity_blow_up")
    return None


def detect_prediction(u, v, reference_velocity):
    """(message, kind) of a viscous prediction u* the pressure step must not take, or
    None.  A blow-up shows in u* before the end-of-step check sees it, and a particle it
    carries out of every neighbourhood leaves the pressure matrix an empty row."""
    if not (np.isfinite(u).all() and np.isfinite(v).all()):
        return "NaN or Inf in the predicted velocity", "nan"
    return _blow_up(u, v, reference_velocity, "u*")


def detect_isolated(x, y, n_star, rows):
    """(message, kind) if a particle of rows has no neighbour within re (n* = 0) at its
    predicted position, or None: its pressure equation would have no terms."""
    lonely = rows[n_star[rows] <= 0.0]
    if lonely.size == 0:
        return None
    first = lonely[0]
    return (f"number-density collapse: {lonely.size} particles have no neighbour within "
            f"re at their predicted positions (first at x = {x[first]:.4g} m, "
            f"y = {y[first]:.4g} m)", "number_density_collapse")


def report(x, y, u, v, p, n_ratio, W, L, l0, periodic, pressure_iterations) -> dict:
    """Where the fastest (or first non-finite) fluid particle sits, and what the last
    step's pressure solve and number density looked like (p: the solve's pressure, the
    increment over the mean pressure force in the consistent scheme)."""
    speed = np.nan_to_num(np.sqrt(u * u + v * v), nan=np.inf)
    worst = int(np.argmax(speed)) if speed.size else 0
    xw, yw = (float(x[worst]), float(y[worst])) if speed.size else (np.nan, np.nan)
    if yw < 3 * l0 or yw > W - 3 * l0:
        region = "wall"
    elif not periodic and xw < 0.25 * W:
        region = "inlet"
    elif not periodic and xw > L - 0.25 * W:
        region = "outlet"
    else:
        region = "interior"
    finite = p[np.isfinite(p)]
    return {"region": region, "x_over_W": round(xw / W, 4), "y_over_W": round(yw / W, 4),
            "pressure_iterations": int(pressure_iterations),
            "pressure_min_Pa": float(finite.min()) if finite.size else float("nan"),
            "pressure_max_Pa": float(finite.max()) if finite.size else float("nan"),
            "n_over_n0_min": float(np.nanmin(n_ratio)) if n_ratio.size else float("nan"),
            "n_over_n0_max": float(np.nanmax(n_ratio)) if n_ratio.size else float("nan")}
