"""Command line: run a case, inspect or draw a result, the exact solution, the keys, the
benchmark.  Invalid input exits with code 2 and one line; a diverging run with code 3; an
unexpected error inside a run with code 4, one line and its traceback in a log file."""
from __future__ import annotations

import argparse
import json
import logging
import signal
import sys
import tempfile
import traceback
from pathlib import Path

import xarray as xr

from . import __version__
from .api import RunFailed, run_case, set_threads, warm_up_all
from .bench import benchmark
from .comparison import interface_difference
from .config import KEYS, ConfigError, config_from_sources
from .exact import summary
from .health import SimulationDiverged
from .inspection import describe, plot_run
from .limits import check_limits
from .output import write_atomic
from .reference.dataset import reference_dataset
from .waves import describe_waves


def _terminate(signum, frame):  # SIGTERM: unwind so temporary files are removed
    raise SystemExit(128 + signum)


def _error(message: str, code: int = 2) -> int:
    print(f"mpsflow: error: {message}", file=sys.stderr)
    return code


def error_log_path(out: Path) -> Path:
    """Where `mpsflow run --out OUT` puts the traceback of an unexpected error."""
    return out.with_name(out.name + ".error.log")


def _write_traceback(err: BaseException, out: Path) -> Path:
    text = "".join(traceback.format_exception(err))
    path = error_log_path(out)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    except OSError:  # the output's folder cannot be written: the temporary folder can
        fd, name = tempfile.mkstemp(prefix=f"mpsflow-{out.name}.", suffix=".error.log")
        with open(fd, "w") as fh:
            fh.write(text)
        path = Path(name)
    return path


def cmd_run(args) -> int:
    try:
        cfg = config_from_sources(args.config, args.set or [])
        check_limits(cfg)
    except ConfigError as err:
        return _error(str(err))
    try:
        attrs = run_case(cfg, args.out, threads=args.threads, resume=args.resume).scalars
    except SimulationDiverged as err:
        return _error(f"{err}; no output written", 3)
    except RunFailed as err:
        log_path = _write_traceback(err, Path(args.out))
        return _error(f"case {args.config}: unexpected {err}; no output written; the full "
                      f"traceback is in {log_path}", 4)
    error_log_path(Path(args.out)).unlink(missing_ok=True)  # an earlier failure's
    print(f"steady={bool(attrs['steady'])} steps={attrs['n_steps']} t={attrs['t_final']:.4g} s "
          f"wall={attrs['wall_time_s']:.2f} s (+{attrs['compile_time_s']:.1f} s kernels) "
          f"RMSEP={attrs['velocity_rmsep']:.4%} interface_error={attrs['interface_error']:.4f} W "
          f"-> {args.out}")
    return 0


def cmd_warm_up(args) -> int:
    used = set_threads(args.threads)
    seconds = warm_up_all()
    print(f"kernels ready in {seconds:.1f} s ({used} threads): every scene, scheme and "
          f"viscous step; later runs load them from numba's cache")
    return 0


def cmd_exact(args) -> int:
    if args.mu_ratio <= 0 or args.q_ratio <= 0:
        return _error("--mu-ratio and --q-ratio must be positive numbers")
    values = summary(args.mu_ratio, args.q_ratio)
    print(json.dumps(values, indent=2) if args.json else f"{values['interface_height']:.6f}")
    return 0


def cmd_bench(args) -> int:
    try:
        benchmark(args.particles, args.steps, args.threads, args.scene, args.case)
    except ConfigError as err:
        return _error(str(err))
    return 0


def _load(path):
    try:
        return xr.load_dataset(path)
    except (OSError, ValueError) as err:
        raise ConfigError(f"cannot read {path}: {err}") from None


def cmd_compare(args) -> int:
    try:
        a, b = _load(args.a), _load(args.b)
    except ConfigError as err:
        return _error(str(err))
    for width in args.bin:
        d = interface_difference(a, b, args.x_max, width)
        label = "own bins" if width == 0 else f"bins of {width:g} W"
        print(f"interface difference over x <= {args.x_max:g} W, {label}: max {d['max']:.4f} W, "
              f"rms {d['rms']:.4f} W ({d['bins']} bins)")
    for key in ("wall_time_s", "n_steps", "n_fluid_particles", "interface_height_developed"):
        if key in a.attrs and key in b.attrs:
            print(f"{key}: {a.attrs[key]:.6g} vs {b.attrs[key]:.6g}")
    return 0


def cmd_keys(args) -> int:
    """Every configuration key with its default, allowed values and units."""
    if args.json:
        print(json.dumps({name: {"default": key.default, "allowed": key.describe(),
                                 "units": key.units, "doc": key.doc}
                          for name, key in KEYS.items()}, indent=1))
        return 0
    for name, key in KEYS.items():
        print(f"{name:20s} default {key.default!r:12s} {key.describe()}")
        if key.doc:
            print(f"{'':20s} {key.doc}")
    return 0


def cmd_show(args) -> int:
    try:
        run = _load(args.run)
        reference = _load(args.reference) if args.reference else None
        print(describe(run, reference))
    except ConfigError as err:
        return _error(str(err))
    return 0


def cmd_waves(args) -> int:
    try:
        print(describe_waves(_load(args.run), tuple(args.span) if args.span else None))
    except ConfigError as err:
        return _error(str(err))
    return 0


def cmd_reference(args) -> int:
    try:
        cfg = config_from_sources(args.config, args.set or [])
        if cfg["scene"] != "channel":
            raise ConfigError("config key 'scene': the grid reference is of a channel; "
                              "got 'periodic'")
        ds = reference_dataset(cfg)
    except (ConfigError, ValueError) as err:
        return _error(str(err))
    write_atomic(ds, args.out)
    wavenumber = ds.attrs["slowest_mode_wavenumber_per_W"]
    print(f"reference ({ds.attrs['reference_method']}) on "
          f"{[int(n) for n in ds['grid_rows'].values]} rows, interface uncertainty "
          f"{ds.attrs['interface_uncertainty_over_W']:.1e} W from "
          f"{ds.attrs['interface_uncertainty_from_over_W']:g} W on; the slowest downstream mode "
          f"decays as exp(-{ds.attrs['slowest_mode_decay_rate_per_W']:.3f} x / W), "
          + (f"oscillating with wavenumber {wavenumber:.3f} / W" if wavenumber > 0
             else "monotone") + f" -> {args.out}")
    return 0


def cmd_plot(args) -> int:
    try:
        plot_run(_load(args.run), args.out)
    except ConfigError as err:
        return _error(str(err))
    print(f"-> {args.out}")
    return 0


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="mpsflow", description=__doc__)
    top.add_argument("--version", action="version", version=f"mpsflow {__version__}")
    sub = top.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run one case from a YAML configuration")
    p.add_argument("config")
    p.add_argument("--out", required=True, help="NetCDF file to write")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a key")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: config)")
    p.add_argument("--resume", action="store_true",
                   help="continue from OUT.checkpoint if it holds this configuration")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("warm-up", help="compile every numba kernel ahead, into numba's "
                                       "cache (once per install or code change)")
    p.add_argument("--threads", type=int, default=2, help="numba threads")
    p.set_defaults(func=cmd_warm_up)
    p = sub.add_parser("show", help="headline figures, targets and provenance of a run file")
    p.add_argument("run")
    p.add_argument("--reference", help="a grid reference of the case (mpsflow reference): "
                                       "also the developing region against it")
    p.set_defaults(func=cmd_show)
    p = sub.add_parser("waves", help="a channel run's interface fluctuation as waves, "
                                     "beside the two-layer flow's interface mode")
    p.add_argument("run")
    p.add_argument("--span", type=float, nargs=2, metavar=("LO", "HI"),
                   help="x range in W (default: 2 W, or 0.4 L if less, to 0.5 W "
                        "before L)")
    p.set_defaults(func=cmd_waves)
    p = sub.add_parser("reference", help="the steady grid Navier-Stokes reference of a "
                                         "channel case")
    p.add_argument("config")
    p.add_argument("--out", required=True, help="NetCDF file to write")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a key")
    p.set_defaults(func=cmd_reference)
    p = sub.add_parser("plot", help="draw a run's interface and profiles with the exact ones")
    p.add_argument("run")
    p.add_argument("--out", required=True, help="PNG (or PDF) file to write")
    p.set_defaults(func=cmd_plot)
    p = sub.add_parser("exact", help="exact developed two-layer solution")
    p.add_argument("--mu-ratio", type=float, required=True, help="mu1/mu2")
    p.add_argument("--q-ratio", type=float, required=True, help="Q1/Q2")
    p.add_argument("--json", action="store_true", help="print all values as JSON")
    p.set_defaults(func=cmd_exact)
    p = sub.add_parser("keys", help="list every configuration key")
    p.add_argument("--json", action="store_true", help="as JSON")
    p.set_defaults(func=cmd_keys)
    p = sub.add_parser("bench", help="time steps: particle-steps per second and stages")
    p.add_argument("--particles", type=int, default=None,
                   help="particle count (default: the case file's, else 20000)")
    p.add_argument("--steps", type=int, default=50)
    p.add_argument("--threads", type=int, default=2)
    which = p.add_mutually_exclusive_group()
    which.add_argument("--scene", choices=("periodic", "channel"), default="periodic",
                       help="problem 1's channel or periodic strip")
    which.add_argument("--case", help="time this case file's run instead")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("compare", help="compare the interface heights of two channel runs")
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--x-max", type=float, default=1.5, help="compare x <= X_MAX W")
    p.add_argument("--bin", type=float, action="append", default=None,
                   help="bin width in W (repeatable; 0: single bins)")
    p.set_defaults(func=cmd_compare)
    return top


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if args.func is cmd_compare and args.bin is None:
        args.bin = [0.0, 0.05]
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", datefmt="%H:%M:%S",
                        stream=sys.stderr)
    signal.signal(signal.SIGTERM, _terminate)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
