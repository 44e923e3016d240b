"""Exact fully developed two-layer flow between parallel plates (paper Section 3).

Phase 1 fills 0 < y < H = h W, phase 2 fills H < y < W.  With G = -dp/dx > 0 each layer
is a parabola, Eqs. (3.5a, 3.5b):

    u_k(y) = -G y^2 / (2 mu_k) + a_k y + b_k,

with no slip at both plates (3.2a, 3.2b) and continuous velocity (3.3) and shear
stress (3.4) at the interface.  The constants are solved here directly from those four
conditions rather than transcribed from (3.6a-e); the tests check the result against
the paper's implicit interface equation (3.7) and an independent closed form.

All quantities are dimensional (SI); flow rates are per unit depth (m^2 s^-1).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TwoLayerProfile:
    """Coefficients of the exact profile, Eqs. (3.5a, 3.5b)."""

    W: float
    interface_height: float  # H, m
    mu1: float
    mu2: float
    G: float  # -dp/dx, Pa m-1
    a1: float
    a2: float
    b2: float

    def velocity(self, y) -> np.ndarray:
        """u(y) of Eqs. (3.5a, 3.5b); zero outside the channel."""
        y = np.asarray(y, dtype=float)
        u1 = -self.G * y**2 / (2 * self.mu1) + self.a1 * y
        u2 = -self.G * y**2 / (2 * self.mu2) + self.a2 * y + self.b2
        u = np.where(y <= self.interface_height, u1, u2)
        return np.where((y < 0) | (y > self.W), 0.0, u)

    @property
    def flow_rates(self) -> tuple[float, float]:
        """(Q1, Q2), integrals of u over each layer, m^2 s^-1."""
        H, W, G = self.interface_height, self.W, self.G
        q1 = -G * H**3 / (6 * self.mu1) + self.a1 * H**2 / 2
        q2 = (-G * (W**3 - H**3) / (6 * self.mu2) + self.a2 * (W**2 - H**2) / 2
              + self.b2 * (W - H))
        return q1, q2

    @property
    def mean_velocity(self) -> float:
        return sum(self.flow_rates) / self.W

    @property
    def max_velocity(self) -> float:
        y = np.linspace(0.0, self.W, 4001)
        return float(np.max(self.velocity(y)))


def profile(W: float, h: float, mu1: float, mu2: float, G: float) -> TwoLayerProfile:
    """Exact profile for interface height h (fraction of W) and G = -dp/dx.

    Conditions: u1(0) = 0 (3.2a), u2(W) = 0 (3.2b), u1(H) = u2(H) (3.3),
    mu1 u1'(H) = mu2 u2'(H) (3.4).
    """
    if not 0.0 < h < 1.0:
        raise ValueError(f"interface height h must lie in (0, 1), got {h}")
    H = h * W
    ratio = mu1 / mu2
    # Shear-stress continuity (3.4) gives mu1 a1 = mu2 a2; velocity continuity (3.3)
    # with b2 from (3.2b) then fixes a1.
    a1 = G * (H**2 / (2 * mu1) + (W**2 - H**2) / (2 * mu2)) / (H + ratio * (W - H))
    a2 = ratio * a1
    b2 = G * W**2 / (2 * mu2) - a2 * W
    return TwoLayerProfile(W, H, mu1, mu2, G, a1, a2, b2)


def flow_rate_ratio(h: float, mu_ratio: float) -> float:
    """Q1/Q2 of the fully developed flow with interface height h (fraction of W)."""
    q1, q2 = profile(1.0, h, mu_ratio, 1.0, 1.0).flow_rates
    return q1 / q2


def interface_height(q_ratio: float, mu_ratio: float) -> float:
    """Developed interface height h/W for Q1/Q2 and mu1/mu2: the root of Eq. (3.7)."""
    if q_ratio <= 0 or mu_ratio <= 0:
        raise ValueError("q_ratio and mu_ratio must be positive")
    # Q1/Q2 rises monotonically from 0 (h -> 0) to infinity (h -> 1): bisection to the
    # last bit (without scipy.optimize, whose import took a third of the solver's)
    lo, hi = 1e-6, 1 - 1e-6
    while True:
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            return mid
        if flow_rate_ratio(mid, mu_ratio) < q_ratio:
            lo = mid
        else:
            hi = mid


def pressure_gradient_for_flow(W: float, h: float, mu1: float, mu2: float,
                               total_flow_rate: float) -> float:
    """G = -dp/dx that carries total_flow_rate (m^2 s^-1); the flow is linear in G."""
    q1, q2 = profile(W, h, mu1, mu2, 1.0).flow_rates
    return total_flow_rate / (q1 + q2)


def developed_solution(W: float, mu1: float, mu2: float, *, q_ratio: float | None = None,
                       h: float | None = None, mean_velocity: float) -> TwoLayerProfile:
    """The developed profile from either Q1/Q2 or h, scaled to a mean velocity (m s-1)."""
    if (q_ratio is None) == (h is None):
        raise ValueError("give exactly one of q_ratio and h")
    if h is None:
        h = interface_height(q_ratio, mu1 / mu2)
    G = pressure_gradient_for_flow(W, h, mu1, mu2, mean_velocity * W)
    return profile(W, h, mu1, mu2, G)


def summary(mu_ratio: float, q_ratio: float) -> dict:
    """Dimensionless values for the CLI: h/W, dp/dx and u_max scaled by mu2 U / W^2, U."""
    h = interface_height(q_ratio, mu_ratio)
    sol = developed_solution(1.0, mu_ratio, 1.0, h=h, mean_velocity=1.0)
    return {
        "mu_ratio": mu_ratio,
        "q_ratio": q_ratio,
        "interface_height": h,
        "dpdx_scaled": -sol.G,
        "max_velocity_scaled": sol.max_velocity,
        "a1": sol.a1, "a2": sol.a2, "b2": sol.b2,
    }
