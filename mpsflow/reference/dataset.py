"""The grid reference of a channel case: the steady Navier-Stokes solution of the same
inlet on successively refined grids, with the interface streamline on each, the finest
grid's velocity field and the observed order of convergence.

One fluid (mu1 = mu2): stream function and vorticity (stream_function.py) on 2.5 W.
Two fluids: the sharp-interface MAC solve (mac.py) on 3 W.
"""
from __future__ import annotations

import time

import numpy as np
import xarray as xr

from ..config import resolution
from ..exact import interface_height
from ..output import add_provenance
from ..scene import inlet_velocities
from ..variables import cf
from . import COMPARE_FROM_OVER_W, mac
from .modes import downstream_modes
from .stream_function import solve_channel, streamline_height

REFERENCE_ROWS = (20, 40, 80, 160)
# The reference domain: the developing region and developed flow up to the MPS station
# at 2 W (its span reaches 2.1 W).  Measured at 80 and 160 rows, h1_in = 0.3: the
# interface on a 2 W domain equals that on the 5 W channel to 1e-5 W at every x <= 1.9 W.
REFERENCE_LENGTH_OVER_W = 2.5


TWO_FLUID_ROWS = (40, 80, 160)
# First order (the interface cuts the cells), so its finest grid is 160 rows: problem 3's
# stations move by 0.1 % of u_max from 80 to 160 rows (docs/design.md section 6).
# The two-fluid reference spans 3 W: problem 3's interface is developed there to 1e-4 W
# (0.50035 W at 80 rows, 0.50030 W at 160, against the exact 0.50025 W); the MPS run is
# compared with the exact developed height beyond it.
TWO_FLUID_LENGTH_OVER_W = 3.0


def reference_inlet(cfg: dict) -> dict:
    """The inlet the MPS channel of this configuration imposes: h1_in as quantised to
    whole particle rows, and the plug velocities."""
    if cfg["rho1"] != cfg["rho2"]:
        raise ValueError("the grid references need rho1 = rho2")
    _, rows, _ = resolution(cfg)
    u1, u2, phase1_rows = inlet_velocities(cfg, rows)
    return {"h1_inlet": phase1_rows / rows, "u1": u1, "u2": u2, "mu1": cfg["mu1"],
            "mu2": cfg["mu2"], "rho": cfg["rho1"], "nu": cfg["mu1"] / cfg["rho1"],
            "W": cfg["W"]}


def _one_fluid(inlet, L, n):
    """Interface h(x) at the nodes, the velocity u(x, y) on the nodes, x, y."""
    sol = solve_channel(inlet["W"], L, inlet["h1_inlet"], inlet["u1"], inlet["u2"],
                        inlet["nu"], n)
    u = np.gradient(sol.psi, sol.y, axis=1, edge_order=2)
    u[:, 0] = u[:, -1] = 0.0
    return streamline_height(sol), u, sol.x, sol.y, sol.iterations


def _two_fluid(inlet, L, n):
    """The same from the sharp-interface MAC solve (walls added to the profile)."""
    sol = mac.solve(inlet["W"], L, inlet["h1_inlet"], inlet["u1"], inlet["u2"], inlet["mu1"],
                inlet["mu2"], inlet["rho"], n)
    y = np.concatenate([[0.0], sol.y_cells, [inlet["W"]]])
    u = np.zeros((sol.x_faces.size, y.size))
    u[:, 1:-1] = sol.u
    return sol.interface, u, sol.x_faces, y, sol.iterations


def is_two_fluid(cfg: dict) -> bool:
    """Whether the reference solves two fluids (the MAC solve) or one (stream function)."""
    return cfg["mu1"] != cfg["mu2"]


def reference_dataset(cfg: dict, rows=None, length_over_W=None):
    """Grid reference of a channel configuration on successively refined grids: the
    interface streamline h(x) on each, the finest grid's velocity field, and the observed
    order of convergence of h(x).  One fluid (mu1 = mu2): stream function and vorticity
    on 2 W; two fluids: the sharp-interface MAC solve on 3 W."""
    inlet = reference_inlet(cfg)
    two_fluid = is_two_fluid(cfg)
    if rows is None:
        rows = TWO_FLUID_ROWS if two_fluid else REFERENCE_ROWS
    if length_over_W is None:
        length_over_W = TWO_FLUID_LENGTH_OVER_W if two_fluid else REFERENCE_LENGTH_OVER_W
    W = inlet["W"]
    L = min(length_over_W * W, cfg["L"])
    heights, seconds, iterations, xs = [], [], [], []
    for n in rows:
        start = time.perf_counter()
        h, u, x, y, its = (_two_fluid if two_fluid else _one_fluid)(inlet, L, n)
        seconds.append(time.perf_counter() - start)
        iterations.append(its)
        heights.append(h)
        xs.append(x)
    on_finest = np.array([np.interp(x, xk, hk) for xk, hk in zip(xs, heights)])
    change = np.abs(np.diff(on_finest, axis=0))  # |h_n - h_2n| per pair
    diffs = change.max(axis=1) / W
    # the uncertainty of the comparison, read where the runs are compared (the largest
    # change sits at the singular inlet corner, ahead of that)
    compared = x >= COMPARE_FROM_OVER_W * W
    orders = np.log2(diffs[:-1] / diffs[1:]) if diffs.size > 1 else np.array([])
    q1, q2 = inlet["h1_inlet"] * inlet["u1"], (1 - inlet["h1_inlet"]) * inlet["u2"]
    U = q1 + q2
    slowest = downstream_modes(interface_height(q1 / q2, inlet["mu1"] / inlet["mu2"]),
                               inlet["mu1"] / inlet["mu2"],
                               inlet["rho"] * U * W / inlet["mu2"])[0]
    ds = xr.Dataset(
        {"interface_height": (("x",), heights[-1], cf("interface_height_reference")),
         "interface_height_by_grid": (("grid_rows", "x"), on_finest,
                                      cf("interface_height_by_grid")),
         "velocity_x": (("x", "y"), u, cf("velocity_x_reference_field")),
         "grid_seconds": (("grid_rows",), np.asarray(seconds), cf("grid_seconds"))},
        coords={"x": ("x", x, cf("x")), "y": ("y", y, cf("y")),
                "grid_rows": ("grid_rows", np.asarray(rows, dtype=np.int32), cf("grid_rows"))})
    attrs = {
        "reference_method": ("sharp-interface MAC grid, primitive variables" if two_fluid
                             else "stream function and vorticity"),
        "reynolds_number": U * W / inlet["nu"],
        "h1_inlet_actual": inlet["h1_inlet"], "u1_inlet_actual": inlet["u1"],
        "u2_inlet_actual": inlet["u2"], "domain_length": L,
        "picard_iterations": np.asarray(iterations, dtype=float),
        "interface_change_max_over_W": diffs,  # successive grid pairs
        "observed_order": orders,
        # the finest pair, from COMPARE_FROM_OVER_W on: an upper bound there
        "interface_uncertainty_over_W": float(change[-1, compared].max() / W),
        "interface_uncertainty_from_over_W": COMPARE_FROM_OVER_W,
        # how the developed state is approached downstream: exp(-decay x / W), oscillating
        # with the wavenumber (0: monotone); modes.py
        "slowest_mode_decay_rate_per_W": float(slowest.imag),
        "slowest_mode_wavenumber_per_W": float(slowest.real),
    }
    return add_provenance(ds, cfg, 1, attrs, "Grid reference: steady Navier-Stokes in the "
                          "developing channel", "mpsflow.grid_reference; boundary "
                          "conditions as the MPS channel")
