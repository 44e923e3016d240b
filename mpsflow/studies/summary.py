"""The validation summary: every case of the gathered studies against its targets.

The workflow's `summary` rule writes results/summary.json and results/summary.md from
the gathered datasets; the README quotes no result itself and points there.  The
targets are those of targets.py.
"""
from __future__ import annotations

import json
import math
from html import escape

import numpy as np

from ..targets import TARGETS


def fmt(value, unit):
    if value is None or not np.isfinite(value):
        return "n/a"
    if unit == "%":
        return f"{100 * value:.2f} %"
    if unit == "W":
        return f"{value:.4f} W"
    return f"{value:.4g}"


def case_rows(ds, parameter: str, study: str) -> list[dict]:
    """One record per run of a gathered study: its figures, and each target met or not."""
    W = float(ds["y"].values[-1] + ds["y"].values[0])
    out = []
    causes = (ds["divergence_cause"].attrs["flag_meanings"].split()
              if "divergence_cause" in ds else [])
    for k, value in enumerate(ds[parameter].values):
        diverged = "diverged" in ds and bool(ds["diverged"].values[k])
        particles = float(ds["n_fluid_particles"].values[k])
        row = {"study": study, "parameter": parameter, "value": float(value),
               "steady": bool(ds["steady"].values[k]),
               "diverged": (causes[int(ds["divergence_cause"].values[k])] if diverged
                            else None),
               "n_steps": int(ds["steps_run"].values[k] if "steps_run" in ds
                              else ds["n_steps"].values[k]),
               "t_final": float(ds["t_final"].values[k]),
               "wall_time_s": float(ds["wall_time_s"].values[k]),
               "particles": int(particles) if np.isfinite(particles) else None,
               "interface_height_developed": float(ds["interface_height_developed"].values[k]) / W,
               "interface_height_exact": float(ds["interface_height_exact"].values[k]) / W}
        figures = {name: float(ds[name].values[k]) for name in
                   ("velocity_rmsep", "interface_error", "flow_balance_error",
                    "interface_flatness") if name in ds}
        if "interface_deviation_reference" in ds:
            figures["interface_deviation_reference"] = float(
                ds["interface_deviation_reference"].values[k])
            stations = ds["station"].values[k] / W
            dev = ds["velocity_deviation_reference"].values[k]
            row["velocity_deviation_by_station"] = {
                f"{s:.3g}": float(d) for s, d in zip(stations, dev)
                if np.isfinite(s) and np.isfinite(d)}
            inlet = np.isclose(stations, 0.1, atol=0.02)
            inside = (stations >= 0.25 - 0.02) & (stations <= 2.0 + 0.02) & np.isfinite(dev)
            figures["velocity_deviation_inlet"] = (float(dev[inlet][0]) if inlet.any()
                                                   else math.nan)
            figures["velocity_deviation_max"] = (float(np.nanmax(dev[inside]))
                                                 if inside.any() else math.nan)
            ref_len = float(ds["entrance_length_reference"].values[k])
            mps_len = float(ds["entrance_length"].values[k])
            row["entrance_length"] = mps_len / W
            row["entrance_length_reference"] = ref_len / W
            figures["entrance_length"] = abs(mps_len / ref_len - 1) if ref_len > 0 else math.nan
            for name in ("interface_flatness_reference", "slowest_mode_decay_rate",
                         "slowest_mode_wavenumber"):
                if name in ds:
                    row[name] = float(ds[name].values[k])
        for name in ("interface_flatness_long_mean", "interface_long_mean_from"):
            if name in ds and np.isfinite(ds[name].values[k]):
                row[name] = float(ds[name].values[k])
        row["figures"] = figures
        row["met"] = {name: bool(np.isfinite(v) and v <= TARGETS[name].limit)
                      for name, v in figures.items() if name in TARGETS}
        row["all_met"] = row["steady"] and all(row["met"].values())
        out.append(row)
    return out


def stability_rows(ds) -> dict:
    """The measured stability limits: per scheme and Courant number, the largest stable
    and the largest accurate diffusion number (periodic maps), and the channel map's
    classes."""
    out = {"periodic": json.loads(ds.attrs.get("measured_boundaries", "{}"))}
    if "channel_outcome" in ds:
        classes = ds["channel_outcome"].values
        out["channel"] = {
            f"{float(u):g}": {f"{float(c):g}": int(classes[i, j])
                              for j, c in enumerate(ds["channel_courant"].values)}
            for i, u in enumerate(ds["channel_inlet_velocity"].values)}
    return out


def summarise(studies: dict, stability=None, speed_accuracy=None) -> dict:
    """studies: {name: (dataset, parameter)}."""
    rows = []
    for study, (ds, parameter) in studies.items():
        rows.extend(case_rows(ds, parameter, study))
    summary = {"cases": rows, "targets": {k: {"label": t.label, "limit": t.limit}
                                          for k, t in TARGETS.items()}}
    if stability is not None:
        summary["stability"] = stability_rows(stability)
    if speed_accuracy is not None:
        summary["pareto_front"] = json.loads(speed_accuracy.attrs["pareto_front"])
        summary["observed_order"] = json.loads(speed_accuracy.attrs["observed_order"])
    return summary


def persistence_lines(rows) -> list[str]:
    """For a study over min_time: the change of the developed figures from its first to
    its last run (the figures must hold in time)."""
    out = []
    by_study = {}
    for r in rows:
        if r["parameter"] == "min_time":
            by_study.setdefault(r["study"], []).append(r)
    for study, runs in by_study.items():
        first, last = runs[0], runs[-1]
        dh = last["interface_height_developed"] - first["interface_height_developed"]
        dr = last["figures"]["velocity_rmsep"] - first["figures"]["velocity_rmsep"]
        out.append(f"- {study}: from t = {first['t_final']:.4g} s to {last['t_final']:.4g} s "
                   f"the developed interface changes by {dh:+.4f} W and the RMSEP by "
                   f"{100 * dr:+.3f} %")
    return out


REFERENCE_FLATNESS_LABEL = ("reference's own interface max - min over 1 W..its end "
                            "(context for the flatness, no target)")
LONG_MEAN_FLATNESS_LABEL = ("interface max - min over 1 W..L, averaged from the time given "
                            "(the run's own state) to the end (context: the window's "
                            "fluctuations averaged out, no target)")
SLOWEST_MODE_LABEL = ("slowest downstream mode of the developed flow, decay rate per W "
                      "(context: how far the development reaches)")


def _slowest_mode(r: dict) -> str:
    rate = r.get("slowest_mode_decay_rate")
    if rate is None or not np.isfinite(rate):
        return "-"
    wavenumber = r.get("slowest_mode_wavenumber", math.nan)
    return f"{rate:.2f}, " + ("oscillating" if wavenumber > 0 else "monotone")


def _long_mean(r: dict) -> str:
    flat = r.get("interface_flatness_long_mean")
    if flat is None:
        return "-"
    return (f"{fmt(flat, 'W')} from t = {r['interface_long_mean_from']:.3g} s "
            f"to {r['t_final']:.3g} s")


def context_columns(summary: dict) -> list:
    """(label, cell of a case row) of the context columns the cases carry."""
    columns = [(LONG_MEAN_FLATNESS_LABEL, "interface_flatness_long_mean", _long_mean),
               (REFERENCE_FLATNESS_LABEL, "interface_flatness_reference",
                lambda r: fmt(r.get("interface_flatness_reference"), "W")),
               (SLOWEST_MODE_LABEL, "slowest_mode_decay_rate", _slowest_mode)]
    return [(label, cell) for label, key, cell in columns
            if any(key in r for r in summary["cases"])]


def outcome(r: dict) -> tuple[str, str]:
    """The "steady" cell of a case row: "yes", "no" or "diverged", and the cause of a
    divergence ("" otherwise)."""
    if r.get("diverged"):
        return "diverged", r["diverged"].replace("_", " ")
    return ("yes" if r["steady"] else "no"), ""


def markdown(summary: dict, title: str = "Validation summary") -> str:
    """The summary as a Markdown page: one table of every case against every target."""
    names = [n for n in TARGETS if any(n in r["figures"] for r in summary["cases"])]
    head = ["study", "case", "steady", "steps", "solver s", "h dev / exact (W)"]
    head += [f"{TARGETS[n].label} (≤ {fmt(TARGETS[n].limit, TARGETS[n].unit)})"
             for n in names]
    context = context_columns(summary)
    head += [label for label, _ in context]
    lines = [f"# {title}", "",
             "Every case of the gathered studies against the targets of mpsflow/targets.py; "
             "a figure that misses its target is marked ✗.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in summary["cases"]:
        state, cause = outcome(r)
        cells = [r["study"], f"{r['parameter']} = {r['value']:g}",
                 (state if state == "yes" else f"**{state}**")
                 + (f" ({cause})" if cause else ""), str(r["n_steps"]),
                 f"{r['wall_time_s']:.0f}",
                 f"{r['interface_height_developed']:.4f} / {r['interface_height_exact']:.4f}"]
        for n in names:
            v = r["figures"].get(n)
            mark = "" if v is None else (" ✓" if r["met"].get(n) else " ✗")
            cells.append(fmt(v, TARGETS[n].unit) + mark)
        cells += [cell(r) for _, cell in context]
        lines.append("| " + " | ".join(cells) + " |")
    met = sum(r["all_met"] for r in summary["cases"])
    lines += ["", f"{met} of {len(summary['cases'])} cases meet every target.", ""]
    persistence = persistence_lines(summary["cases"])
    if persistence:
        lines += ["## In time", ""] + persistence + [""]
    if "stability" in summary:
        lines += ["## Stability", "", "Periodic maps, per scheme and Courant number: the "
                  "largest diffusion number with no diverged run at or below it (stable), "
                  "and with every run at or below it stable and accurate (accurate); null "
                  "where the smallest mapped one fails:", "",
                  "```", json.dumps(summary["stability"]["periodic"], indent=1), "```", ""]
        if "channel" in summary["stability"]:
            lines += ["Channel map (class 0 stable and accurate, 1 stable, 2 diverged), by "
                      "inlet velocity (m/s) and Courant number:", "", "```",
                      json.dumps(summary["stability"]["channel"], indent=1), "```", ""]
    if "pareto_front" in summary:
        lines += ["## Speed and accuracy", "", "Pareto fronts (method@W/l0, by cost):", "",
                  "```", json.dumps(summary["pareto_front"], indent=1), "```", "",
                  "Observed orders of the default method:", "", "```",
                  json.dumps(summary["observed_order"], indent=1), "```", ""]
    return "\n".join(lines)


def html(summary: dict, title: str = "Validation summary") -> str:
    """The summary as a self-contained HTML page (the report's validation table): a
    missed target in red."""
    names = [n for n in TARGETS if any(n in r["figures"] for r in summary["cases"])]
    head = ["study", "case", "steady", "steps", "solver s", "h dev / exact (W)"]
    head += [f"{TARGETS[n].label} (&le; {escape(fmt(TARGETS[n].limit, TARGETS[n].unit))})"
             for n in names]
    context = context_columns(summary)
    head += [escape(label) for label, _ in context]
    rows = []
    for r in summary["cases"]:
        state, cause = outcome(r)
        text = state + (f" ({escape(cause)})" if cause else "")
        cells = [escape(r["study"]), escape(f"{r['parameter']} = {r['value']:g}"),
                 text if state == "yes" else f"<b class='miss'>{text}</b>",
                 str(r["n_steps"]),
                 f"{r['wall_time_s']:.0f}",
                 f"{r['interface_height_developed']:.4f} / {r['interface_height_exact']:.4f}"]
        for n in names:
            v = r["figures"].get(n)
            text = escape(fmt(v, TARGETS[n].unit))
            cells.append(text if v is None or r["met"].get(n)
                         else f"<span class='miss'>{text}</span>")
        cells += [escape(cell(r)) for _, cell in context]
        rows.append("<tr>" + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    met = sum(r["all_met"] for r in summary["cases"])
    extra = "".join(f"<li>{escape(line[2:])}</li>"
                    for line in persistence_lines(summary["cases"]))
    return ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>" + escape(title)
            + "</title><style>body{font-family:sans-serif;font-size:13px}"
            "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 6px;"
            "text-align:right}th{background:#eee}.miss{color:#c00;font-weight:bold}"
            "</style></head><body><h1>" + escape(title) + "</h1><p>Every case against the "
            "targets of mpsflow/targets.py; a missed target in red.</p><table><tr>"
            + "".join(f"<th>{h}</th>" for h in head) + "</tr>" + "".join(rows)
            + f"</table><p>{met} of {len(summary['cases'])} cases meet every target.</p>"
            + (f"<ul>{extra}</ul>" if extra else "") + "</body></html>")
