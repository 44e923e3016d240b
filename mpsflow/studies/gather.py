"""Gathering a study: every run along the study's parameter in one dataset, with the
exact solution and, where a grid reference exists, the run's deviations from it."""
from __future__ import annotations

import json

import numpy as np
import xarray as xr

from ..comparison import (interface_deviation, reference_entrance_length, reference_profile,
                          velocity_deviation)
from ..config import KEYS
from ..diagnostics import interface_flatness
from ..health import DIVERGENCE_CAUSES
from ..output import add_provenance
from ..reference import COMPARE_FROM_OVER_W
from ..variables import cf
from .cases import DERIVED

# run scalars gathered as variables along the parameter (variables.VARIABLES names them)
SCALARS = ("n_fluid_particles", "particle_rows", "l0", "n_steps", "t_final", "wall_time_s",
           "steady", "particle_steps_per_second", "velocity_rmsep", "interface_error",
           "interface_height_developed", "interface_height_exact", "entrance_length",
           "flow_balance_error", "interface_flatness", "interface_flatness_long_mean",
           "interface_long_mean_from", "entered_fraction_interface")
# gathered variable -> run attribute, where the names differ (CF: variable names must not
# differ from a parameter coordinate such as w_over_l0 by case alone)
RUN_ATTRIBUTE = {"particle_rows": "W_over_l0"}


def add_reference(ds, parameter, reference_paths, run_paths):
    """The grid reference of each run beside it, and the run's deviations from it over
    the reference domain (the developing region): the interface (max in 0.05 W bins
    from 0.1 W on; comparison.interface_deviation), the velocity at each station (rms in
    u_max) and the entrance length."""
    x, y = ds["x"].values, ds["y"].values
    n = ds.sizes[parameter]
    n_st = ds.sizes["station_index"]
    h_ref = np.full((n, x.size), np.nan)
    u_ref = np.full((n, n_st, y.size), np.nan)
    u_dev = np.full((n, n_st), np.nan)
    dev, dev_bin, uncertainty, entrance, flat, decay, wavenumber = (np.full(n, np.nan)
                                                                    for _ in range(7))
    methods = []
    for k, (path, run_path) in enumerate(zip(reference_paths, run_paths)):
        ref = xr.load_dataset(path)
        run = xr.load_dataset(run_path)
        methods.append(ref.attrs.get("reference_method", ""))
        if int(run.attrs.get("diverged", 0)):
            continue  # no flow to compare
        rx = ref["x"].values
        inside = x <= rx[-1]
        h_ref[k, inside] = np.interp(x[inside], rx, ref["interface_height"].values)
        for s, (xs, width) in enumerate(zip(run["station"].values,
                                             run["station_width"].values)):
            if xs + 0.5 * width <= rx[-1] * (1 + 1e-12):
                u_ref[k, s] = reference_profile(ref, xs - 0.5 * width, xs + 0.5 * width, y)
        u_dev[k, :run.sizes["station"]] = velocity_deviation(run, ref)
        dev[k] = interface_deviation(run, ref)
        dev_bin[k] = interface_deviation(run, ref, bin_over_W=0)
        uncertainty[k] = ref.attrs["interface_uncertainty_over_W"]
        entrance[k] = reference_entrance_length(ref, run)
        flat[k] = interface_flatness(rx, ref["interface_height"].values,
                                     float(run.attrs["config_W"]), rx[-1])
        decay[k] = ref.attrs.get("slowest_mode_decay_rate_per_W", np.nan)
        wavenumber[k] = ref.attrs.get("slowest_mode_wavenumber_per_W", np.nan)
    for name, dims, values in (
            ("interface_height_reference", (parameter, "x"), h_ref),
            ("velocity_x_reference", (parameter, "station_index", "y"), u_ref),
            ("velocity_deviation_reference", (parameter, "station_index"), u_dev),
            ("interface_deviation_reference", (parameter,), dev),
            ("interface_deviation_reference_l0_bins", (parameter,), dev_bin),
            ("reference_uncertainty", (parameter,), uncertainty),
            ("entrance_length_reference", (parameter,), entrance),
            ("interface_flatness_reference", (parameter,), flat),
            ("slowest_mode_decay_rate", (parameter,), decay),
            ("slowest_mode_wavenumber", (parameter,), wavenumber)):
        ds[name] = (dims, values, cf(name))
    ds.attrs["reference_method"] = json.dumps(sorted(set(methods)))
    ds.attrs["reference_compared_from_over_W"] = COMPARE_FROM_OVER_W
    return ds


def gather(paths, parameter, values, n_x=200, n_y=64):
    """One dataset for a study: every run along the parameter dimension.

    Runs at different resolutions have different bins, so profiles are interpolated
    linearly onto common grids: x (n_x points over the channel) and y (n_y points over
    the width), each velocity profile from the mean heights of its samples; the exact
    profile is evaluated per run on the same y grid.
    """
    runs = [xr.load_dataset(p) for p in paths]
    diverged = [bool(int(r.attrs.get("diverged", 0))) for r in runs]  # outcome only
    W = float(runs[0].attrs["config_W"])
    L = max([float(r.attrs["L_actual"]) for r, d in zip(runs, diverged) if not d]
            or [float(runs[0].attrs["config_L"])])
    x = (np.arange(n_x) + 0.5) * L / n_x
    y = (np.arange(n_y) + 0.5) * W / n_y
    n_st = max([r.sizes["station"] for r, d in zip(runs, diverged) if not d] or [1])
    h = np.full((len(runs), n_x), np.nan)
    u = np.full((len(runs), n_st, n_y), np.nan)
    ue = np.full((len(runs), n_y), np.nan)
    st = np.full((len(runs), n_st), np.nan)
    for k, r in enumerate(runs):
        if diverged[k]:
            continue
        hx = r["interface_height"].values
        ok = np.isfinite(hx)
        h[k] = np.interp(x, r["x"].values[ok], hx[ok], left=np.nan, right=np.nan)
        for s in range(r.sizes["station"]):
            # each bin's mean velocity sits at the mean height of its samples, not at the
            # bin centre: by the walls the particle rows lie up to half a bin off it
            prof = r["velocity_x"].values[s]
            heights = r["y_sample_mean"].values[s]
            okp = np.isfinite(prof) & np.isfinite(heights)
            yy = np.concatenate([[0.0], heights[okp], [W]])
            uu = np.concatenate([[0.0], prof[okp], [0.0]])  # no slip at the plates
            u[k, s] = np.interp(y, yy, uu)
            st[k, s] = r["station"].values[s]
        ye = np.concatenate([[0.0], r["y"].values, [W]])
        uex = np.concatenate([[0.0], r["velocity_x_exact"].values, [0.0]])
        ue[k] = np.interp(y, ye, uex)
    if parameter in DERIVED:
        units, long_name = DERIVED[parameter]
    else:
        units, long_name = KEYS[parameter].units or "1", KEYS[parameter].doc or parameter
    coords = {parameter: (parameter, np.asarray(values),
                          {"units": units, "long_name": long_name}),
              "x": ("x", x, cf("x")), "y": ("y", y, cf("y")),
              "station_index": ("station_index", np.arange(n_st),
                                {"units": "1", "long_name": "index of the velocity station"})}
    ds = xr.Dataset(coords=coords)
    ds["interface_height"] = ((parameter, "x"), h, cf("interface_height"))
    ds["velocity_x"] = ((parameter, "station_index", "y"), u, cf("velocity_x"))
    ds["velocity_x_exact"] = ((parameter, "y"), ue, cf("velocity_x_exact"))
    ds["station"] = ((parameter, "station_index"), st, cf("station"))
    for name in SCALARS:
        source = RUN_ATTRIBUTE.get(name, name)
        vals = [float(r.attrs.get(source, np.nan)) for r in runs]
        ds[name] = ((parameter,), np.asarray(vals), cf(name))
    ds["diverged"] = ((parameter,), np.asarray(diverged, np.int32), {
        **cf("diverged"), "flag_values": np.int32([0, 1]), "flag_meanings": "finished diverged"})
    ds["divergence_cause"] = ((parameter,), np.asarray(
        [DIVERGENCE_CAUSES.index(r.attrs["divergence_kind"]) + 1 if d else 0
         for r, d in zip(runs, diverged)], np.int32), {
        **cf("divergence_cause"),
        "flag_values": np.arange(len(DIVERGENCE_CAUSES) + 1, dtype=np.int32),
        "flag_meanings": " ".join(("none",) + DIVERGENCE_CAUSES)})
    ds["steps_run"] = ((parameter,), np.asarray(
        [r.attrs["divergence_step"] if d else r.attrs["n_steps"]
         for r, d in zip(runs, diverged)], np.int64), cf("steps_run"))
    first = runs[0].attrs
    histories = "\n".join(sorted({r.attrs.get("history", "") for r in runs}))
    add_provenance(ds, {}, int(first.get("threads", 1)), {
        "runs": json.dumps([str(p) for p in paths]),
        "interpolation": "profiles interpolated linearly onto the common x and y grids, "
                         "from the mean heights of their samples",
        "run_git_commits": json.dumps(sorted({str(r.attrs.get("git_commit")) for r in runs})),
    }, f"mpsflow study along {parameter}", first.get("references", ""), history=histories)
    return ds
