"""NetCDF output through xarray (netCDF4 engine), CF-1.8, written atomically.

Every variable takes its units and long name from variables.VARIABLES; every file
carries the provenance of provenance.py and a history line per program that wrote or
rewrote it.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

from . import __version__
from .provenance import command_line, provenance
from .variables import cf, dims

FILL = -9999.0


def _attr_value(v):
    if v is None:
        return "none"
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, dict):
        return json.dumps(v, sort_keys=True)
    if isinstance(v, (list, tuple)):
        if all(isinstance(e, (int, float)) and not isinstance(e, bool) for e in v):
            return np.asarray(v, dtype=float)
        return json.dumps(list(v))
    return v


def history_line() -> str:
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    return f"{now}: mpsflow {__version__}: {command_line()}"


def add_provenance(ds, cfg: dict, threads: int, attrs: dict, title: str, references: str,
                   history: str | None = None):
    """CF global attributes, provenance and the scalar attributes, on any dataset
    mpsflow writes; history (of the inputs) gets this program's line appended."""
    ds.attrs.update({
        "Conventions": "CF-1.8",
        "title": title,
        "institution": "mpsflow",
        "source": f"mpsflow {__version__}",
        "history": (history + "\n" if history else "") + history_line(),
        "references": references,
        **provenance(threads),
        "configuration": json.dumps(cfg, sort_keys=True),
    })
    for k, v in attrs.items():
        ds.attrs[k] = _attr_value(v)
    for k, v in cfg.items():
        ds.attrs[f"config_{k}"] = _attr_value(v)
    return ds


def run_dataset(fields: dict, scalars: dict, series: dict, cfg: dict, threads: int):
    """xarray Dataset of one run: fields and series as CF variables, scalars as
    attributes."""
    coords = [k for k in ("x", "y", "station", "centreline_band") if k in fields]
    data = {name: value for name, value in {**fields, **series}.items() if name not in coords}
    ds = xr.Dataset({k: (dims(k), np.asarray(v, dtype=float)) for k, v in data.items()},
                    coords={k: (dims(k), np.asarray(fields[k], dtype=float)) for k in coords})
    averaged = cfg["scene"] == "channel"  # time averages; the periodic fields are the last state
    if averaged:
        ds = ds.assign_coords(time=((), float(scalars["t_final"])))
    for name in ds.variables:
        ds[name].attrs.update(cf(str(name), time_mean=averaged))
    return add_provenance(ds, cfg, threads, scalars,
                          "MPS simulation of stratified two-liquid flow between parallel "
                          "plates",
                          "MPS method (Koshizuka and Oka 1996); exact two-layer solution, "
                          "Sec. 3")


def check_finite(ds) -> None:
    """Refuse to write Inf (empty bins are NaN and are stored as _FillValue)."""
    for name, var in ds.data_vars.items():
        if np.issubdtype(var.dtype, np.floating) and np.isinf(var.values).any():
            raise ValueError(f"variable {name} holds Inf; not writing")


def write_atomic(ds, path: str | Path) -> None:
    """Write to a temporary file beside `path`, then rename: never a partial file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    check_finite(ds)
    encoding = {name: {"_FillValue": FILL, "dtype": "float64"} for name in ds.data_vars}
    for name in ds.data_vars:
        if np.issubdtype(ds[name].dtype, np.integer):  # flags and counts stay integers
            encoding[name] = {"_FillValue": None, "dtype": "int32"}
    for name in ds.coords:
        encoding[name] = {"_FillValue": None}
        if np.issubdtype(ds[name].dtype, np.integer):
            encoding[name]["dtype"] = "int32"  # CF 1.8 (Sec. 2.2) has no 64-bit integers
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would hide results from co-workers
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text_atomic(text: str, path: str | Path) -> None:
    """Write a text file through a temporary file beside it and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def divergence_dataset(cfg: dict, threads: int, err, wall_time_s: float, compile_s: float):
    """The outcome of a run that diverged in a study where divergence is a result: no
    fields (there is no valid flow to store), only what was detected and when."""
    attrs = {"diverged": 1, "divergence_kind": err.kind, "divergence_cause": err.cause,
             "divergence_step": int(err.step), "divergence_time": float(err.t),
             "wall_time_s": wall_time_s, "compile_time_s": compile_s, "steady": 0,
             **{f"divergence_{k}": v for k, v in err.report.items()}}
    return add_provenance(xr.Dataset(), cfg, threads, attrs,
                          "mpsflow run that diverged (outcome only)",
                          "MPS method (Koshizuka and Oka 1996)")
