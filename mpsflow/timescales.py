"""The time scales of a run: its time step, the steady test's window, its minimum time."""
from __future__ import annotations

import math

import numpy as np

from .scene import Scene


def kinematic_viscosities(cfg: dict) -> tuple[float, float]:
    """(smallest, largest) kinematic viscosity mu / rho of the two phases."""
    nu1, nu2 = cfg["mu1"] / cfg["rho1"], cfg["mu2"] / cfg["rho2"]
    return min(nu1, nu2), max(nu1, nu2)


def time_step(cfg: dict, scene: Scene) -> float:
    """dt from the Courant number and, for explicit viscosity, the diffusion number."""
    if cfg["dt"] is not None:
        return cfg["dt"]
    dt = cfg["courant"] * scene.l0 / scene.reference_velocity
    if cfg["viscosity"] == "explicit":
        _, nu = kinematic_viscosities(cfg)
        dt = min(dt, cfg["diffusion_number"] * scene.l0**2 / nu)
    return dt


def steady_window(cfg: dict, scene: Scene) -> float:
    """The steady test's window: the decay time W^2 / (pi^2 nu) of the slowest viscous
    mode, and in a channel at least a fifth of the flow-through time (the interface is
    carried with the flow)."""
    nu, _ = kinematic_viscosities(cfg)
    window = scene.W**2 / (math.pi**2 * nu)
    if scene.flow_through_time is not None:
        window = max(window, 0.2 * scene.flow_through_time)
    return window


def minimum_time(cfg: dict, scene: Scene) -> float:
    """No steady verdict before this.  A channel's analysed state must come from fluid
    that entered during the run (the initial fill carries the inlet's phase labels): at
    least one flow-through time, and
    - with equal properties (the labels are passive) until the fluid of the developed
      interface band, |y - h| < 0.05 W, has crossed the analysed channel, 0 < x < L;
    - with unequal ones (the labels set the viscosity everywhere) until the slower
      layer has: 1.7 flow-through times in problem 3, whose viscous lower layer moves
      at 0.59 U.
    The configuration's min_time raises it."""
    if scene.inlet is None:
        return cfg["min_time"]
    sol, W = scene.exact, scene.W
    H = sol.interface_height
    if cfg["mu1"] == cfg["mu2"] and cfg["rho1"] == cfg["rho2"]:
        band = np.linspace(max(H - 0.05 * W, 0.0), min(H + 0.05 * W, W), 41)
        slowest = float(sol.velocity(band).min())
    else:
        q1, q2 = sol.flow_rates
        slowest = min(q1 / H, q2 / (W - H))
    return max(cfg["min_time"], scene.flow_through_time, scene.L / slowest)


def end_time(cfg: dict, scene: Scene, dt: float) -> float:
    """The simulated time limit: t_end, or 40 windows (and 4 minimum times)."""
    if cfg["t_end"] is not None:
        return cfg["t_end"]
    return max(40 * steady_window(cfg, scene), 200 * dt, 4 * minimum_time(cfg, scene))
