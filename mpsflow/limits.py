"""Where the method's limits lie, and the check that refuses a case beyond them.

Config validation (config.py) checks each key on its own; this checks what follows
from the physics of the scheme, before the first step: a case beyond a measured limit
stops with exit code 2 and one line naming the limit and the value that would pass.
"""
from __future__ import annotations

import math

import numpy as np

from .config import ConfigError, resolution
from .kernel import lattice_constants
from .scene import inlet_velocities
from .schemes import SCHEMES
from .timescales import kinematic_viscosities
from .viscosity import explicit_limit

# The channel's Courant limits, from its stability map (results/stability.nc,
# channel_outcome: the default scheme on 2 W at W/l0 = 50 for 600 steps, inlet Reynolds
# numbers u W / nu of 0.5-20): at Re <= 10 every mapped Courant number up to 0.5 ran
# stably; at Re = 20 the runs diverged from 0.3 on (velocity blow-up at step 166,
# wall penetration at 0.4 and 0.5) and ran at 0.2.  Rows: (largest inlet Reynolds
# number, largest Courant number); past the map's Re = 20 no run was checked.
CHANNEL_COURANT_LIMITS = ((10.0, 0.5), (math.inf, 0.2))
# The periodic box's, from its map (results/stability.nc, outcome: W/l0 = 20, 2,000
# steps, diffusion numbers D of 0.1-1000, Reynolds numbers u W / nu = 20 C / D): up to
# Courant 0.2 every implicit run (Re 0.004-40) was stable and accurate; at 0.5 one
# clustered (D = 3, step 1899), the others off by 2-13 % at Re 1-100, and the explicit
# run at D = 0.1 clustered.
PERIODIC_COURANT_LIMIT = 0.2


def inlet_reynolds(cfg: dict) -> float:
    """max over the phases of rho_k u_k W / mu_k, u_k the plug velocity at the inlet."""
    _, rows, _ = resolution(cfg)
    u1, u2, _ = inlet_velocities(cfg, rows)
    return max(cfg["rho1"] * u1 / cfg["mu1"], cfg["rho2"] * u2 / cfg["mu2"]) * cfg["W"]


def channel_courant_limit(reynolds: float) -> float:
    """The largest Courant number the channel's stability map ran stably at this inlet
    Reynolds number (CHANNEL_COURANT_LIMITS)."""
    return next(limit for largest, limit in CHANNEL_COURANT_LIMITS if reynolds <= largest)


def explicit_diffusion_limit(re_over_l0: float) -> float:
    """Von Neumann limit of nu dt / l0^2 for explicit MPS viscosity on a square lattice.

    The Laplacian (2.11) on a lattice has the symbol -(2d / (n0 lambda)) sum_j w_j
    (1 - cos k.r_j); forward Euler is stable while dt nu times its largest magnitude is
    at most 2.  Computed numerically, not tabulated; the wall-inclusive limit that the
    check applies is viscosity.explicit_limit (lower)."""
    n0, lam, offsets, weights = lattice_constants(re_over_l0)
    ks = np.linspace(0, np.pi, 65)
    kx, ky = np.meshgrid(ks, ks)
    symbol = np.zeros_like(kx)
    for (ox, oy), w in zip(offsets, weights):
        symbol += w * (1 - np.cos(kx * ox + ky * oy))
    largest = 2 * 2 / (n0 * lam) * symbol.max()
    return 2.0 / largest


def case_explicit_limit(re_over_l0: float, scheme: str, mu1: float, mu2: float) -> float:
    """viscosity.explicit_limit of the operator a case's viscous step takes: the
    Newtonian stress's, lower, where the scheme takes it (unequal viscosities)."""
    mu_low, mu_high = sorted((mu1, mu2))
    stress = SCHEMES[scheme].takes_stress(mu_low, mu_high)
    return explicit_limit(re_over_l0, mu_low / mu_high if stress else 1.0)


def check_limits(cfg: dict) -> None:
    """Raise ConfigError for a case beyond a limit of the method."""
    l0, _, _ = resolution(cfg)
    _, nu = kinematic_viscosities(cfg)
    if cfg["viscosity"] == "explicit":
        stress = SCHEMES[cfg["scheme"]].takes_stress(cfg["mu1"], cfg["mu2"])
        limit = case_explicit_limit(cfg["re_over_l0"], cfg["scheme"], cfg["mu1"],
                                    cfg["mu2"])
        if cfg["dt"] is not None and nu * cfg["dt"] / l0**2 > limit:
            raise ConfigError(
                f"config key 'dt': explicit viscosity needs nu dt / l0^2 <= {limit:.2f} "
                f"(dt <= {limit * l0**2 / nu:.3g} s); got {nu * cfg['dt'] / l0**2:.3g}. "
                "Use viscosity: implicit")
        if cfg["dt"] is None and cfg["diffusion_number"] > limit:
            raise ConfigError(
                f"config key 'diffusion_number': explicit viscosity needs nu dt / l0^2 in "
                f"(0, {limit:.3f}] (its limit with walls at re_over_l0 = "
                f"{cfg['re_over_l0']:g}"
                f"{', under the Newtonian stress of mu1 != mu2' if stress else ''}); "
                f"got {cfg['diffusion_number']!r}")
    if cfg["scene"] == "periodic" and cfg["dt"] is None and (
            cfg["courant"] > PERIODIC_COURANT_LIMIT):
        raise ConfigError(
            f"config key 'courant': must be in (0, {PERIODIC_COURANT_LIMIT:g}] in the "
            f"periodic box (the largest Courant number its stability map ran stably and "
            f"accurately at every mapped diffusion number); got {cfg['courant']!r}")
    if cfg["scene"] == "channel" and cfg["dt"] is None:
        reynolds = inlet_reynolds(cfg)
        limit = channel_courant_limit(reynolds)
        if cfg["courant"] > limit:
            raise ConfigError(
                f"config key 'courant': must be in (0, {limit:g}] in the channel at an inlet "
                f"Reynolds number of {reynolds:.3g} (the largest Courant number its "
                f"stability map ran stably there; the default 0.2 is the one that keeps "
                f"the developing region's accuracy); got {cfg['courant']!r}")
