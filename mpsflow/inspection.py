"""One run file for a reader: its headline figures against the targets, its provenance,
and a figure of its interface and profiles with the exact solution (`mpsflow show`,
`mpsflow plot`)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .comparison import interface_deviation, reference_entrance_length, velocity_deviation  # noqa: E402,E501
from .targets import TARGETS  # noqa: E402

HEADLINE = ("scene", "scheme", "n_fluid_particles", "W_over_l0", "diffusion_number",
            "mean_pressure_force_share", "n_steps", "t_final",
            "wall_time_s", "steady", "interface_height_developed", "interface_height_exact",
            "entrance_length", "particle_steps_per_second")
PROVENANCE = ("mpsflow_version", "git_commit", "git_dirty", "command_line", "cpu_model",
              "cpu_count", "threads", "history")


def against_reference(ds, reference) -> dict:
    """The developing region of a channel run against its grid reference (the figures
    the workflow's summary reads): interface deviation, station deviations, entrance
    lengths."""
    W = float(ds.attrs["config_W"])
    dev = velocity_deviation(ds, reference)
    stations = ds["station"].values / W
    ref_len = reference_entrance_length(reference, ds)
    return {"interface_deviation_reference": interface_deviation(ds, reference),
            "velocity_deviation_by_station": {f"{s:.3g}": float(d)
                                              for s, d in zip(stations, dev)
                                              if np.isfinite(d)},
            "entrance_length": float(ds.attrs["entrance_length"]) / W,
            "entrance_length_reference": ref_len / W}


def describe(ds, reference=None) -> str:
    """The headline figures, each target met or missed, and where the file came from
    (and, with a grid reference, the developing region against it)."""
    a = ds.attrs
    if int(a.get("diverged", 0)):
        lines = [f"diverged at step {a.get('divergence_step')}: {a.get('divergence_cause')}"]
        lines += [f"  {k}: {v}" for k, v in a.items() if k.startswith("divergence_")]
        return "\n".join(lines)
    W = float(a.get("config_W", 1.0))
    lines = ["run:"]
    for key in HEADLINE:
        if key in a:
            value = a[key]
            if key.startswith("interface_height") or key == "entrance_length":
                value = f"{float(value) / W:.4f} W"
            lines.append(f"  {key:30s} {value}")
    lines.append("targets:")
    for key, target in TARGETS.items():
        if key in a and not target.relative_to_reference:
            value = float(a[key])
            met = np.isfinite(value) and value <= target.limit
            shown = f"{100 * value:.3f} %" if target.unit == "%" else f"{value:.4f} W"
            limit = f"{100 * target.limit:g} %" if target.unit == "%" else f"{target.limit:g} W"
            lines.append(f"  {target.label:40s} {shown:>12s}  (<= {limit}) "
                         f"{'met' if met else 'MISSED'}")
    if "interface_flatness_long_mean" in a:
        lines.append(f"  {'interface max - min over 1 W..L, mean':40s} "
                     f"{float(a['interface_flatness_long_mean']):>10.4f} W  (from t = "
                     f"{float(a['interface_long_mean_from']):.4g} s to the end; context)")
    if reference is not None:
        ref = against_reference(ds, reference)
        lines.append("against the grid reference:")
        lines.append(f"  {'interface max |h - h_ref| (x >= 0.1 W)':40s} "
                     f"{ref['interface_deviation_reference']:.4f} W")
        for station, dev in ref["velocity_deviation_by_station"].items():
            lines.append(f"  {'velocity rms deviation at ' + station + ' W':40s} "
                         f"{100 * dev:.2f} % of u_max")
        lines.append(f"  {'entrance length, MPS / reference':40s} "
                     f"{ref['entrance_length']:.3f} W / {ref['entrance_length_reference']:.3f} W")
    lines.append("provenance:")
    for key in PROVENANCE:
        if key in a:
            text = str(a[key]).replace("\n", "\n" + " " * 33)
            lines.append(f"  {key:30s} {text}")
    return "\n".join(lines)


def plot_run(ds, out):
    """The interface h(x) with the exact developed height, and the station profiles with
    the exact developed profile."""
    W = float(ds.attrs["config_W"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    y = ds["y"].values / W
    for s, xs in enumerate(ds["station"].values):  # at the mean heights of the samples
        a1.plot(100 * ds["velocity_x"].values[s], ds["y_sample_mean"].values[s] / W,
                label=f"$x = {xs / W:.2f}\\,W$")
    a1.plot(100 * ds["velocity_x_exact"].values, y, "k--", label="exact developed")
    a1.set_xlabel(r"$u$ (cm s$^{-1}$)")
    a1.set_ylabel(r"$y / W$")
    a1.legend(fontsize=7)
    a2.plot(ds["x"].values / W, ds["interface_height"].values / W, label="MPS")
    a2.axhline(float(ds.attrs["interface_height_exact"]) / W, color="k", ls="--",
               label="exact developed")
    a2.set_xlabel(r"$x / W$")
    a2.set_ylabel(r"$h / W$")
    rmsep = float(ds.attrs.get("velocity_rmsep", np.nan))
    steady = "steady" if int(ds.attrs.get("steady", 0)) else "NOT steady"
    a2.set_title(f"RMSEP {100 * rmsep:.2f} %, {steady}", fontsize=9)
    a2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
