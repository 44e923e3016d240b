"""Figures of the paper's Section 4 from gathered study datasets (PNG and PDF)."""
from __future__ import annotations

from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import json  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .diagnostics import DEVIATION_BIN_OVER_W  # noqa: E402
from .health import DIVERGENCE_CAUSES, STABILITY_CLASSES as CLASSES  # noqa: E402
from .studies.speed_accuracy import ERRORS, pareto_front  # noqa: E402

PAPER_MPS_HOURS_22500 = 48.0  # the paper's computing time for 2.25e4 particles (Sec. 4.1)


def _save(fig, out_png):
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out_png, dpi=130)
    fig.savefig(out_png.with_suffix(".pdf"))
    plt.close(fig)


def _W(ds):
    return float(ds["y"].values[-1] + ds["y"].values[0])




def _status(ds, k) -> str:
    """A run's headline figures for its legend entry, and whether it reached steady."""
    text = (f"RMSEP {100 * float(ds['velocity_rmsep'].values[k]):.2f} %, "
            rf"$|\Delta h|$ {float(ds['interface_error'].values[k]):.4f} $W$")
    if not int(ds["steady"].values[k]):
        text += ", NOT steady"
    return text


def _binned(x, values, W):
    """values averaged over DEVIATION_BIN_OVER_W W bins of x (the metric's,
    comparison.interface_deviation): (bin centres, means)."""
    edges = np.arange(0.0, x[-1] + 1e-9 * W, DEVIATION_BIN_OVER_W * W)
    k = np.searchsorted(edges, x, side="right") - 1
    ok = np.isfinite(values) & (k >= 0) & (k < edges.size - 1)
    total = np.bincount(k[ok], weights=values[ok], minlength=edges.size - 1)
    count = np.bincount(k[ok], minlength=edges.size - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return 0.5 * (edges[1:] + edges[:-1]), np.where(count > 0, total / count, np.nan)


def _interface_deviation(ds, k, W):
    """h - h_reference where the reference reaches, h - h_exact beyond, in W."""
    h = ds["interface_height"].values[k]
    target = np.full_like(h, float(np.atleast_1d(ds["interface_height_exact"].values)[k]))
    if "interface_height_reference" in ds:
        ref = ds["interface_height_reference"].values[k]
        target = np.where(np.isfinite(ref), ref, target)
    return _binned(ds["x"].values, (h - target) / W, W)


def _interface_lines(ds, parameter, label, out_png, ylim=None):
    """h(x)/W for every value of the study's parameter with its reference and the exact
    developed height, and below, the deviation from them in W."""
    W = _W(ds)
    fig, (ax, dev) = plt.subplots(2, 1, figsize=(6.4, 5.6), sharex=True,
                                  gridspec_kw={"height_ratios": (3, 1.4)})
    has_ref = "interface_height_reference" in ds
    exact = np.atleast_1d(ds["interface_height_exact"].values) / W
    # each run's own exact height: the inlet's phase-1 rows, hence Q1/Q2, follow the
    # particle count (0.3567-0.3669 W in problem 1)
    one_exact = np.allclose(exact, exact[0], rtol=0, atol=1e-4)
    x = ds["x"].values / W
    for k, value in enumerate(ds[parameter].values):
        line, = ax.plot(x, ds["interface_height"][k] / W,
                        label=f"{label(value)}: {_status(ds, k)}")
        if has_ref:
            ax.plot(x, ds["interface_height_reference"][k] / W, ":", color=line.get_color(),
                    lw=2)
        if not one_exact:
            ax.axhline(exact[min(k, exact.size - 1)], color=line.get_color(), ls="--", lw=0.8)
        xb, d = _interface_deviation(ds, k, W)
        dev.plot(xb / W, d, drawstyle="steps-mid", color=line.get_color())
    if has_ref:
        ax.plot([], [], "k:", lw=2, label="grid Navier-Stokes reference")
    if one_exact:
        ax.axhline(exact[0], color="k", ls="--", label="exact developed")
    else:
        ax.plot([], [], "k--", lw=0.8, label="exact developed (each run's inlet rows)")
    for level in (-0.005, 0.005):
        dev.axhline(level, color="0.6", lw=0.8, ls="--")
    dev.axhline(0.0, color="k", lw=0.6)
    dev.set_ylabel(r"$(h - h_\mathrm{ref}) / W$")
    dev.set_xlabel(r"$x / W$")
    ax.set_ylabel(r"interface height $h / W$")
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.legend(fontsize=6.5)
    _save(fig, out_png)


def fig_interface_resolution(ds, out_png):
    """Fig. 5: interface height against x/W for each particle count."""
    _interface_lines(ds, "particles", lambda n: f"{int(n)} particles", out_png)


def fig_computing_time(ds, out_png):
    """Fig. 6: solver wall time against particle count, with the paper's 48 h."""
    fig, ax = plt.subplots(figsize=(6.4, 4))
    n = ds["particles"].values
    threads = ds.attrs.get("threads", "?")
    ax.plot(n, ds["wall_time_s"], "o-", label=f"mpsflow solver ({threads} thread(s) per job)")
    if "job_wall_time_s" in ds:
        ax.plot(n, ds["job_wall_time_s"], "s--", label="whole job (Snakemake benchmark)")
    ax.plot([22500], [PAPER_MPS_HOURS_22500 * 3600], "r*", ms=12, label="paper: MPS, 48 h")
    ax.set_yscale("log")
    ax.set_xlabel("particles in the channel")
    ax.set_ylabel("computing time to steady state (s)")
    ax.legend(fontsize=8)
    _save(fig, out_png)


def _profiles_and_interface(ds, index, out_png, param_label):
    """Velocity at three stations (with the reference and the exact profile) and the
    interface, each with its deviation panel below."""
    W = _W(ds)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), gridspec_kw={"height_ratios": (3, 1.4)})
    (a1, a2), (d1, d2) = axes
    y = ds["y"].values / W
    stations = ds["station"].values[index]
    chosen = [int(np.nanargmin(np.abs(stations - f * W))) for f in (0.25, 1.0, 4.75)]
    has_ref = "velocity_x_reference" in ds
    u_exact = ds["velocity_x_exact"].values[index]
    u_max = np.nanmax(u_exact)
    for s in sorted(set(chosen)):
        u = ds["velocity_x"].values[index, s]
        line, = a1.plot(u * 100, y, label=rf"$x = {stations[s] / W:.2f}\,W$")
        target = u_exact
        if has_ref and np.isfinite(ds["velocity_x_reference"].values[index, s]).all():
            target = ds["velocity_x_reference"].values[index, s]
            a1.plot(target * 100, y, ":", color=line.get_color(), lw=2)
        d1.plot(100 * (u - target) / u_max, y, color=line.get_color())
    if has_ref:
        a1.plot([], [], "k:", lw=2, label="grid reference")
    a1.plot(u_exact * 100, y, "k--", label="exact developed")
    a1.set_xlabel(r"$u$ (cm s$^{-1}$)")
    a1.set_ylabel(r"$y / W$")
    a1.legend(fontsize=7)
    d1.axvline(0.0, color="k", lw=0.6)
    d1.set_xlabel(r"$(u - u_\mathrm{ref}) / u_\mathrm{max}$ (%)")
    d1.set_ylabel(r"$y / W$")
    x = ds["x"].values / W
    a2.plot(x, ds["interface_height"].values[index] / W,
            label=f"MPS ({param_label}): {_status(ds, index)}")
    if "interface_height_reference" in ds:
        a2.plot(x, ds["interface_height_reference"].values[index] / W, "k:", lw=2,
                label="grid reference")
    a2.axhline(float(ds["interface_height_exact"][index]) / W, color="k", ls="--",
               label="exact developed")
    a2.set_ylabel(r"interface height $h / W$")
    a2.legend(fontsize=7)
    xb, d = _interface_deviation(ds, index, W)
    d2.plot(xb / W, d, drawstyle="steps-mid")
    for level in (-0.005, 0.005):
        d2.axhline(level, color="0.6", lw=0.8, ls="--")
    d2.axhline(0.0, color="k", lw=0.6)
    d2.set_xlabel(r"$x / W$")
    d2.set_ylabel(r"$(h - h_\mathrm{ref}) / W$")
    _save(fig, out_png)


def fig_profiles_problem1(ds, out_png, particles=20000):
    """Fig. 7: velocity at three stations and the interface against the exact solution."""
    values = ds["particles"].values
    index = int(np.argmin(np.abs(values - particles)))
    _profiles_and_interface(ds, index, out_png, f"{int(values[index])} particles")


def fig_inlet_heights(ds, out_png):
    """Fig. 8: interface evolution for the three inlet heights (Q1 = Q2)."""
    _interface_lines(ds, "h1_inlet", lambda h: rf"$h_{{1,\mathrm{{in}}}} = {h:g}\,W$",
                     out_png, ylim=(0, 1))


def fig_viscosity_ratio(ds, out_png):
    """Fig. 9: mu1 = 10 mu2, Q1/Q2 = 0.4185: velocity and interface against the exact."""
    values = ds["mu_ratio"].values
    index = int(np.argmin(np.abs(values - 10)))
    _profiles_and_interface(ds, index, out_png, rf"$\mu_1/\mu_2 = {values[index]:g}$")


STABILITY_COLOURS = {0: "tab:green", 1: "tab:orange", 2: "tab:red"}
CAUSE_MARKERS = {0: "o", 1: "x", 2: "v", 3: "*", 4: "s", 5: "^", 6: "<"}


def _class_markers(ax, xs, ys, outcome, cause):
    for i, yy in enumerate(ys):
        for j, xx in enumerate(xs):
            ax.scatter(xx, yy, s=90, c=STABILITY_COLOURS[int(outcome[i, j])],
                       marker=CAUSE_MARKERS.get(int(cause[i, j]), "o"), edgecolors="k",
                       linewidths=0.5)


def fig_stability(ds, out_png):
    """Stability maps: the class of each periodic run over (diffusion number, Courant
    number) per viscosity time integration and over (diffusion number, viscosity ratio)
    at one Courant number, with the explicit diffusion limits (walls, and von Neumann on
    the interior lattice); and, where mapped, the channel over (inlet velocity, Courant
    number)."""
    schemes = list(ds["viscosity"].values)
    channel = "channel_outcome" in ds
    cols = len(schemes) + int(channel)
    fig, axes = plt.subplots(2, cols, figsize=(5.2 * cols, 8), squeeze=False)
    d = ds["diffusion_number"].values
    for col, scheme in enumerate(schemes):
        sub = ds.sel(viscosity=scheme)
        for row, (ydim, prefix) in enumerate((("courant", ""), ("mu_ratio", "ratio_"))):
            ax = axes[row, col]
            _class_markers(ax, d, sub[ydim].values, sub[f"{prefix}outcome"].values,
                           sub[f"{prefix}divergence_cause"].values)
            ax.set_xscale("log")
            ax.set_yscale("log")
            if ydim == "courant":
                ax.axvline(ds.attrs["explicit_limit_walls"], color="k", ls="--", lw=1)
                ax.axvline(ds.attrs["explicit_limit_von_neumann"], color="k", ls=":", lw=1)
                ax.set_ylabel(r"Courant number $u_\mathrm{max}\,\Delta t / l_0$")
            else:
                if "ratio_explicit_limit" in sub:  # per ratio: the stress lowers it
                    ax.plot(sub["ratio_explicit_limit"].values, sub["mu_ratio"].values,
                            ls="none", marker="|", ms=18, mew=1.5, color="k")
                ax.set_ylabel(rf"$\mu_1 / \mu_2$ (Courant {ds.attrs['ratio_courant']:g})")
            ax.set_xlabel(r"diffusion number $\nu_\mathrm{max}\,\Delta t / l_0^2$")
            ax.set_title(f"periodic, {scheme} viscosity", fontsize=10)
    if channel:
        ax = axes[0, -1]
        _class_markers(ax, ds["channel_inlet_velocity"].values * 100,
                       ds["channel_courant"].values, ds["channel_outcome"].values.T,
                       ds["channel_divergence_cause"].values.T)
        ax.set_xscale("log")
        ax.set_xlabel(r"inlet velocity $U$ (cm s$^{-1}$); $Re = U W / \nu$ = 100 $U$")
        ax.set_ylabel(r"Courant number $u_\mathrm{max}\,\Delta t / l_0$")
        ax.set_title(f"channel 2 W, W/l0 = {ds.attrs.get('channel_w_over_l0', '?')}, "
                     f"{ds.attrs.get('channel_scheme', '')} scheme", fontsize=10)
        axes[1, -1].axis("off")
    handles = [plt.Line2D([], [], ls="", marker="o", color=STABILITY_COLOURS[k], mec="k",
                          label=name.replace("_", " ")) for k, name in enumerate(CLASSES)]
    handles += [plt.Line2D([], [], ls="", marker=CAUSE_MARKERS[k + 1], color="tab:red",
                           mec="k", label=f"diverged: {name.replace('_', ' ')}")
                for k, name in enumerate(DIVERGENCE_CAUSES)]
    handles += [plt.Line2D([], [], color="k", ls="--", label="explicit limit, with walls"),
                plt.Line2D([], [], color="k", ls=":", label="explicit limit, von Neumann"),
                plt.Line2D([], [], color="k", ls="none", marker="|", ms=12,
                           label="explicit limit at that ratio, with walls")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    _save_no_layout(fig, out_png)


def fig_speed_accuracy(ds, out_png):
    """Error against solver wall time (log axes, a marker per method, the Pareto front)
    for the developed velocity and the developing interface, and the default method's
    errors against W/l0 with the observed orders of convergence."""
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    methods = list(ds["method"].values)
    markers = "osD^v<>pP*"
    wall = ds["wall_time_s"].values
    for ax, err, label in ((axes[0], "velocity_rmsep", "developed velocity RMSEP"),
                           (axes[1], "interface_deviation_reference",
                            r"developing interface: max $|h - h_\mathrm{ref}| / W$")):
        e = ds[err].values
        for m, name in enumerate(methods):
            ok = np.isfinite(e[m]) & np.isfinite(wall[m])
            ax.plot(wall[m, ok], e[m, ok], markers[m % len(markers)] + "-", label=name, ms=7)
            for t, v, r in zip(wall[m, ok], e[m, ok], ds["w_over_l0"].values[ok]):
                ax.annotate(f"{r:g}", (t, v), fontsize=6, xytext=(3, 3),
                            textcoords="offset points")
            gone = ds["diverged"].values[m] == 1
            if gone.any():
                ax.plot(wall[m, gone], np.full(gone.sum(), np.nanmax(e) * 1.5), "rx", ms=9)
        front = pareto_front(wall.ravel(), e.ravel())
        ax.plot(wall.ravel()[front], e.ravel()[front], "k--", lw=1.2, label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"solver wall time to steady state (s, {ds.attrs.get('threads', '?')} "
                      "thread(s) per job)")
        ax.set_ylabel(label)
    axes[0].plot([], [], "rx", label="diverged (cause in dataset)")
    axes[0].legend(fontsize=7)
    orders = json.loads(ds.attrs["observed_order"])
    default = ds.attrs["default_method"]
    r = ds["w_over_l0"].values
    for err, mk in zip(ERRORS, "os^"):
        e = ds[err].sel({"method": default}).values  # (sel's own `method` is interpolation)
        axes[2].plot(r, e, mk + "-", label=f"{err}: order {orders[err]:.2f}")
    axes[2].set_xscale("log")
    axes[2].set_yscale("log")
    axes[2].set_xticks(r)
    axes[2].xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    axes[2].xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes[2].set_xlabel(r"$W / l_0$")
    axes[2].set_ylabel(f"error ({default})")
    axes[2].legend(fontsize=7)
    _save(fig, out_png)


def _save_no_layout(fig, out_png):
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=130)
    fig.savefig(out_png.with_suffix(".pdf"))
    plt.close(fig)


FIGURES = {
    "fig5": ("resolution", fig_interface_resolution),
    "fig6": ("resolution", fig_computing_time),
    "fig7": ("resolution", fig_profiles_problem1),
    "fig8": ("inlet_height", fig_inlet_heights),
    "fig9": ("properties", fig_viscosity_ratio),
    "stability": ("stability", fig_stability),
    "speed_accuracy": ("speed_accuracy", fig_speed_accuracy),
}
