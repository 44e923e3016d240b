"""Command line: `mpsflow run`, `mpsflow exact`, `mpsflow bench`."""
from __future__ import annotations

import argparse
import json
import logging
import signal
import sys


def _terminate(signum, frame):  # SIGTERM: unwind so temporary files are removed
    raise SystemExit(128 + signum)


def cmd_run(args) -> int:
    from .config import ConfigError, config_from_sources

    try:
        cfg = config_from_sources(args.config, args.set or [])
    except ConfigError as err:
        print(f"mpsflow: error: {err}", file=sys.stderr)
        return 2
    from .api import run_case
    from .solver import SimulationDiverged

    try:
        result, fields, attrs, _ = run_case(cfg, args.out, threads=args.threads,
                                            resume=args.resume)
    except SimulationDiverged as err:
        print(f"mpsflow: error: {err}; no output written", file=sys.stderr)
        return 3
    print(f"steady={bool(attrs['steady'])} steps={attrs['n_steps']} t={attrs['t_final']:.4g} s "
          f"wall={attrs['wall_time_s']:.2f} s (+{attrs['compile_time_s']:.1f} s kernels) "
          f"RMSEP={attrs['velocity_rmsep']:.4%} interface_error={attrs['interface_error']:.4f} W "
          f"-> {args.out}")
    return 0


def cmd_exact(args) -> int:
    from .exact import summary

    if args.mu_ratio <= 0 or args.q_ratio <= 0:
        print("mpsflow: error: --mu-ratio and --q-ratio must be positive numbers",
              file=sys.stderr)
        return 2
    values = summary(args.mu_ratio, args.q_ratio)
    if args.json:
        print(json.dumps(values, indent=2))
    else:
        print(f"{values['interface_height']:.6f}")
    return 0


def cmd_bench(args) -> int:
    from .bench import benchmark

    benchmark(args.particles, args.steps, args.threads, args.scene)
    return 0


def cmd_compare(args) -> int:
    import xarray as xr

    from .diagnostics import interface_difference

    try:
        a, b = xr.load_dataset(args.a), xr.load_dataset(args.b)
    except (OSError, ValueError) as err:
        print(f"mpsflow: error: cannot read {err}", file=sys.stderr)
        return 2
    for width in args.bin:
        d = interface_difference(a, b, args.x_max, width)
        label = "own bins" if width == 0 else f"bins of {width:g} W"
        print(f"interface difference over x <= {args.x_max:g} W, {label}: max {d['max']:.4f} W, "
              f"rms {d['rms']:.4f} W ({d['bins']} bins)")
    for key in ("wall_time_s", "n_steps", "n_fluid_particles", "interface_height_developed"):
        if key in a.attrs and key in b.attrs:
            print(f"{key}: {a.attrs[key]:.6g} vs {b.attrs[key]:.6g}")
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="mpsflow", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run one case from a YAML configuration")
    p.add_argument("config")
    p.add_argument("--out", required=True, help="NetCDF file to write")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a key")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: config)")
    p.add_argument("--resume", action="store_true",
                   help="continue from OUT.checkpoint if it holds this configuration")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("exact", help="exact developed two-layer solution")
    p.add_argument("--mu-ratio", type=float, required=True, help="mu1/mu2")
    p.add_argument("--q-ratio", type=float, required=True, help="Q1/Q2")
    p.add_argument("--json", action="store_true", help="print all values as JSON")
    p.set_defaults(func=cmd_exact)
    p = sub.add_parser("bench", help="print step throughput in particle-steps per second")
    p.add_argument("--particles", type=int, default=20000)
    p.add_argument("--steps", type=int, default=50)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--scene", choices=("periodic", "channel"), default="periodic")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("compare", help="compare the interface heights of two channel runs")
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--x-max", type=float, default=1.5, help="compare x <= X_MAX W")
    p.add_argument("--bin", type=float, action="append", default=None,
                   help="bin width in W (repeatable; 0: single bins)")
    p.set_defaults(func=cmd_compare)
    args = parser.parse_args(argv)
    if args.func is cmd_compare and args.bin is None:
        args.bin = [0.0, 0.05]
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s", datefmt="%H:%M:%S",
                        stream=sys.stderr)
    signal.signal(signal.SIGTERM, _terminate)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
