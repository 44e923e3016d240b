"""Run configuration: the keys, their defaults and allowed ranges, and validation.

Every check runs before any work; a bad value raises ConfigError with one line that
names the key and its allowed range.  The CLI turns that into exit code 2.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .schemes import SCHEMES


class ConfigError(ValueError):
    """Invalid configuration; the message names the key and the allowed range."""


@dataclass(frozen=True)
class Key:
    kind: str  # "float", "int", "bool", "choice", "str", "vector"
    default: Any
    low: float | None = None  # bounds; exclusive unless *_closed
    high: float | None = None
    low_closed: bool = False
    high_closed: bool = True
    choices: tuple = ()
    optional: bool = False  # None allowed
    units: str = ""
    doc: str = ""

    def describe(self) -> str:
        if self.kind == "choice":
            return "one of " + ", ".join(map(str, self.choices))
        if self.kind == "bool":
            return "true or false"
        if self.kind == "vector":
            return "a list of two numbers"
        if self.kind == "str":
            return "a string"
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        lb = "[" if self.low_closed else "("
        rb = "]" if self.high_closed and self.high is not None else ")"
        what = "an integer" if self.kind == "int" else "a number"
        return f"{what} in {lb}{lo}, {hi}{rb}" + (f" {self.units}" if self.units else "")


# Lengths, properties and velocities have physical lower bounds (not just > 0): the time
# scales multiply and divide them, and a subnormal value would underflow to a zero step.
KEYS: dict[str, Key] = {
    "scene": Key("choice", "periodic", choices=("periodic", "channel"),
                 doc="periodic: fully developed flow, no inlet; channel: inlet to outlet"),
    "models": Key("str", "", doc="free text: what the scene models and why"),
    "W": Key("float", 1e-4, 1e-6, 1, low_closed=True, units="m", doc="distance between the plates"),
    "L": Key("float", None, 1e-7, 100, low_closed=True, optional=True, units="m",
             doc="channel length (periodic: period); default 0.2 W periodic, 5 W channel"),
    "particles": Key("int", None, 99, 1e8, optional=True,
                     doc="fluid particles in the L x W area; sets l0 (default 20000)"),
    "w_over_l0": Key("int", None, 7, 2000, optional=True,
                     doc="particle rows across W; an alternative to particles"),
    "h1_inlet": Key("float", 0.5, 0, 1, high_closed=False,
                    doc="phase-1 layer height, fraction of W (inlet, or periodic layer)"),
    "rho1": Key("float", 1000.0, 1e-3, 1e5, low_closed=True, units="kg m-3"),
    "rho2": Key("float", 1000.0, 1e-3, 1e5, low_closed=True, units="kg m-3"),
    "mu1": Key("float", 1e-3, 1e-7, 1e3, low_closed=True, units="Pa s"),
    "mu2": Key("float", 1e-3, 1e-7, 1e3, low_closed=True, units="Pa s"),
    "u_mean": Key("float", 0.01, 1e-6, 100, low_closed=True, units="m s-1",
                  doc="periodic: mean velocity of the exact solution that sets -dp/dx"),
    "u1_inlet": Key("float", None, 1e-6, 100, low_closed=True, optional=True, units="m s-1"),
    "u2_inlet": Key("float", None, 1e-6, 100, low_closed=True, optional=True, units="m s-1"),
    "q_ratio": Key("float", None, 1e-6, 1e6, low_closed=True, optional=True, doc="channel: Q1/Q2 with u_mean"),
    "m1_inlet": Key("float", None, 1e-12, 1e4, low_closed=True, optional=True,
                    units="kg m-1 s-1",
                    doc="channel: mass flow rate of liquid 1 per unit depth, with m2_inlet; "
                        "sets q_ratio and u_mean from rho1, rho2 and W"),
    "m2_inlet": Key("float", None, 1e-12, 1e4, low_closed=True, optional=True,
                    units="kg m-1 s-1", doc="channel: mass flow rate of liquid 2 per unit "
                                            "depth, with m1_inlet"),
    "m_total": Key("float", None, 1e-12, 1e4, low_closed=True, optional=True,
                   units="kg m-1 s-1",
                   doc="channel: total mass flow rate per unit depth, with m_ratio; an "
                       "alternative to m1_inlet/m2_inlet"),
    "m_ratio": Key("float", None, 1e-6, 1e6, low_closed=True, optional=True, units="1",
                   doc="channel: mass flow rate ratio m1/m2, with m_total"),
    "outlet_extension": Key("float", None, 0, 10, low_closed=True, optional=True,
                            units="1",
                            doc="channel: fluid past x = L before the outlet buffer, in W "
                                "(not analysed); default 1 where the viscosities differ "
                                "(the frozen buffer bends such an interface down over "
                                "about the last W before it), 0 otherwise"),
    "gravity": Key("vector", [0.0, 0.0], units="m s-2", doc="off in a microchannel"),
    "courant": Key("float", 0.2, 0, 5, units="1"),
    "diffusion_number": Key("float", 0.2, 0, 1e4, units="1",
                            doc="explicit viscosity: nu dt / l0^2 used to pick dt"),
    "dt": Key("float", None, 0, 1, optional=True, units="s", doc="fixed time step"),
    "viscosity": Key("choice", "implicit", choices=("implicit", "explicit")),
    "scheme": Key("choice", "consistent", choices=tuple(SCHEMES),
                  doc="discretisation scheme (schemes.py lists what each stands for)"),
    "re_over_l0": Key("float", 2.0, 1.4, 4.5, low_closed=True, units="1",
                      doc="kernel radius re / l0 of every operator (the paper's 2.0)"),
    "pressure_tol": Key("float", 1e-4, 0, 1e-1,
                        doc="relative residual of the pressure solve; at 1e-5 problem 1 at "
                            "2e4 takes 1.3 times the pressure iterations for the same "
                            "figures against the exact solution and the reference"),
    "viscous_tol": Key("float", None, 0, 1e-1, optional=True,
                       doc="relative residual of the viscous solve; default 1e-5 in the "
                           "channel, 1e-6 in the periodic scene, whose Jacobi pressure "
                           "solve is slowed by the smooth error of a looser viscous solve"),
    "t_end": Key("float", None, 0, 1e3, optional=True, units="s",
                 doc="simulated time limit; default from the scene's time scales"),
    "max_steps": Key("int", 1000000, 0, 1e9),
    "steady_tol": Key("float", None, 0, 1, optional=True,
                      doc="steady when the window-mean signal changes by less than this "
                          "between two windows; default 0.005 in the channel (its particle "
                          "noise alone reads about 0.003), 1e-3 in the periodic scene"),
    "min_time": Key("float", 0.0, 0, 1e3, low_closed=True, units="s",
                    doc="no steady verdict before this time"),
    "threads": Key("int", 2, 0, 1024),
    "progress_interval": Key("float", 5.0, 0, 1e6, units="s"),
    "checkpoint_interval": Key("float", 120.0, 0, 1e6, low_closed=True, units="s",
                               doc="wall seconds between checkpoints of a run with an "
                                   "output file (<out>.checkpoint, an npz archive of "
                                   "the run's state); 0: none"),
}


def _check_value(name: str, key: Key, value: Any) -> Any:
    def fail(got=value):
        raise ConfigError(f"config key '{name}': must be {key.describe()}, got {got!r}")

    if value is None:
        if key.optional:
            return None
        fail()
    if key.kind == "choice":
        if value not in key.choices:
            fail()
        return value
    if key.kind == "bool":
        if not isinstance(value, bool):
            fail()
        return value
    if key.kind == "str":
        if not isinstance(value, str):
            fail()
        return value
    if key.kind == "vector":
        if (not isinstance(value, (list, tuple)) or len(value) != 2
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           and math.isfinite(v) for v in value)):
            fail()
        return [float(v) for v in value]
    # numbers; YAML 1.1 reads 1e-4 (no dot) as a string, so accept numeric strings
    if isinstance(value, bool):
        fail()
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            fail()
    if key.kind == "int":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int):
            fail()
    else:
        if not isinstance(value, (int, float)):
            fail()
        value = float(value)
        if not math.isfinite(value):
            fail()
    if key.low is not None and (value < key.low or (value == key.low and not key.low_closed)):
        fail()
    if key.high is not None and (value > key.high or (value == key.high and not key.high_closed)):
        fail()
    return value


def parse_override(text: str) -> tuple[str, Any]:
    """'KEY=VALUE' from --set, the value read as YAML (so 1e-4, true, [0, 0] work)."""
    if "=" not in text:
        raise ConfigError(f"--set '{text}': expected KEY=VALUE")
    name, raw = text.split("=", 1)
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError as err:
        raise ConfigError(f"--set {name}: value is not valid YAML ({err})") from None
    return name.strip(), value


def load_yaml(path: str | Path) -> dict:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError(f"cannot read configuration {path}: {err.strerror}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        where = getattr(err, "problem_mark", None)
        pos = f" at line {where.line + 1}" if where is not None else ""
        raise ConfigError(f"configuration {path} is not valid YAML{pos}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"configuration {path} must be a mapping of keys to values")
    return data


def validate(raw: dict) -> dict:
    """Full, checked configuration: defaults filled, types and ranges checked."""
    for name in raw:
        if name not in KEYS:
            close = difflib.get_close_matches(str(name), KEYS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise ConfigError(f"unknown config key '{name}'{hint}; allowed keys: "
                              + ", ".join(KEYS))
    cfg = {}
    for name, key in KEYS.items():
        value = raw.get(name, key.default)
        cfg[name] = _check_value(name, key, value)
    _check_consistency(cfg)
    _mass_flow_rates(cfg, raw)
    return cfg


MASS_KEYS = ("m1_inlet", "m2_inlet", "m_total", "m_ratio")
VOLUME_KEYS = ("u1_inlet", "u2_inlet", "q_ratio", "u_mean")


def _mass_flow_rates(cfg: dict, raw: dict) -> None:
    """A channel inlet given by mass flow rates per unit depth (m1_inlet with m2_inlet,
    or m_total with m_ratio) becomes the volumetric one the scene takes: Q_k = m_k /
    rho_k, q_ratio = Q1 / Q2, u_mean = (Q1 + Q2) / W.  Volumetric keys given beside them
    must agree (as in a configuration validated before); the rest stops here."""
    given = [k for k in MASS_KEYS if cfg[k] is not None]
    if not given:
        return
    if cfg["scene"] != "channel":
        raise ConfigError(f"config key '{given[0]}': mass flow rates set a channel's inlet; "
                          f"the periodic scene takes u_mean and h1_inlet")
    pairs = (("m1_inlet", "m2_inlet"), ("m_total", "m_ratio"))
    pair = next((p for p in pairs if set(given) <= set(p)), None)
    if pair is None:
        raise ConfigError("config keys " + ", ".join(f"'{k}'" for k in given) + ": give "
                          "m1_inlet with m2_inlet, or m_total with m_ratio, not a mix")
    missing = [k for k in pair if cfg[k] is None]
    if missing:
        raise ConfigError(f"config key '{missing[0]}': needed with '{given[0]}' "
                          f"({KEYS[missing[0]].describe()})")
    if pair[0] == "m1_inlet":
        m1, m2 = cfg["m1_inlet"], cfg["m2_inlet"]
    else:
        m1 = cfg["m_total"] * cfg["m_ratio"] / (1.0 + cfg["m_ratio"])
        m2 = cfg["m_total"] / (1.0 + cfg["m_ratio"])
    q1, q2 = m1 / cfg["rho1"], m2 / cfg["rho2"]
    implied = {"q_ratio": q1 / q2, "u_mean": (q1 + q2) / cfg["W"]}
    for key, value in implied.items():
        try:
            _check_value(key, KEYS[key], value)
        except ConfigError:  # named by the keys the user gave, not the implied one
            raise ConfigError(f"config keys {', '.join(repr(k) for k in pair)}: imply "
                              f"{key} = {value:.4g}, outside {KEYS[key].describe()}") from None
    for key in VOLUME_KEYS:
        if key in raw and raw[key] is not None and not (
                key in implied and math.isclose(cfg[key], implied[key], rel_tol=1e-12)):
            raise ConfigError(f"config key '{key}': the inlet is given by mass flow rates "
                              f"({', '.join(pair)}), which imply "
                              + (f"{key} = {implied[key]:.6g}; got {cfg[key]!r}"
                                 if key in implied else f"no {key}; remove it"))
    cfg.update(implied)


def resolution(cfg: dict) -> tuple[float, int, int]:
    """(l0, rows across W, columns along L) from w_over_l0 or the particles in L x W."""
    W, L = cfg["W"], cfg["L"]
    if cfg["w_over_l0"] is not None:
        rows = cfg["w_over_l0"]
    else:
        rows = max(1, round(W / math.sqrt(L * W / cfg["particles"])))
    l0 = W / rows
    cols = max(1, round(L / l0))
    return l0, rows, cols


def _check_consistency(cfg: dict) -> None:
    if cfg["particles"] is not None and cfg["w_over_l0"] is not None:
        raise ConfigError("config keys 'particles', 'w_over_l0': give one of them, not both")
    if cfg["particles"] is None and cfg["w_over_l0"] is None:
        cfg["particles"] = 20000
    channel = cfg["scene"] == "channel"
    if cfg["viscous_tol"] is None:
        cfg["viscous_tol"] = 1e-5 if channel else 1e-6
    if cfg["steady_tol"] is None:
        cfg["steady_tol"] = 0.005 if channel else 1e-3
    if cfg["outlet_extension"] is None:
        cfg["outlet_extension"] = 1.0 if channel and cfg["mu1"] != cfg["mu2"] else 0.0
    # three neighbour cells of width re + 0.5 l0 (the solver's list radius) must fit
    min_cols = math.ceil(3 * (cfg["re_over_l0"] + 0.5))
    if cfg["L"] is None:
        if cfg["scene"] == "periodic" and cfg["w_over_l0"] is not None:
            # the shortest period the kernel allows: fully developed flow is uniform in x
            cfg["L"] = min_cols * cfg["W"] / cfg["w_over_l0"]
        else:
            cfg["L"] = cfg["W"] * (0.2 if cfg["scene"] == "periodic" else 5.0)
    l0, rows, cols = resolution(cfg)
    if rows < 8:
        raise ConfigError(f"config key 'particles': gives only {rows} particle rows across W; "
                          "need at least 8 (raise particles or L/W)")
    if cfg["scene"] == "periodic" and cols < min_cols:
        raise ConfigError(f"config key 'L': the periodic length holds {cols} particle columns; "
                          f"need at least {min_cols} for the kernel radius "
                          f"(L >= {min_cols * l0:.3g} m)")
    if cfg["scene"] == "channel" and cfg["L"] < cfg["W"]:
        # the developed-flow diagnostics average over the last W of the channel, and the
        # inlet buffer (a few l0) must be shorter than the channel it feeds
        raise ConfigError(f"config key 'L': a channel must be at least W = {cfg['W']:g} m "
                          f"long; allowed: [{cfg['W']:g}, 100] m, got {cfg['L']!r}")
    if cfg["scene"] == "channel":
        given_u = cfg["u1_inlet"] is not None or cfg["u2_inlet"] is not None
        if given_u and (cfg["u1_inlet"] is None or cfg["u2_inlet"] is None):
            raise ConfigError("config keys 'u1_inlet', 'u2_inlet': give both inlet velocities "
                              "(m s-1, >= 1e-6) or neither (then q_ratio with u_mean)")
        if given_u and cfg["q_ratio"] is not None:
            raise ConfigError("config key 'q_ratio': give either q_ratio or u1_inlet/u2_inlet, "
                              "not both")


def config_from_sources(path: str | Path | None, overrides: list[str] = ()) -> dict:
    raw = load_yaml(path) if path is not None else {}
    for text in overrides:
        name, value = parse_override(text)
        raw[name] = value
    return validate(raw)
