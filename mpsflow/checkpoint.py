"""Checkpoints: a run's state as data (one .npz archive), never as code.

A checkpoint holds the mutable state of each part of a `Run` (the loop state, the
simulation, its monitor, boundary, neighbour grid, coarse grid and mean pressure force):
every attribute that is a number, string, array, or a list, tuple, dict or deque of
those.  Arrays go into the archive as arrays, the rest into one JSON document beside
them.  Loading rebuilds the run from its configuration (make_run) and puts the saved
state back, so nothing in the file is ever executed (numpy reads it with
allow_pickle=False).  The JSON document also holds the format version, the mpsflow
version and a digest of its source code, the configuration and a SHA-256 digest of
everything else, so that a checkpoint of another configuration or version (or of the
same version with other code, which may hold its state otherwise) is refused with one
line, and a truncated or damaged one is detected and the run starts afresh.
"""
from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
from collections import deque
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import __version__

log = logging.getLogger("mpsflow")

CHECKPOINT_FORMAT = 11  # 11: npz archive of per-part state (10 and before: pickles)
# keys that may differ between the run that wrote a checkpoint and the one resuming it
RESUME_FREE_KEYS = ("threads", "progress_interval", "checkpoint_interval")
# the parts of a run whose state is saved: the attribute path from the Run to each
PARTS = ("state", "monitor", "sim", "sim.boundary", "sim.grid", "sim.coarse",
         "sim.mean_force")
# attributes that are references fixed at construction (configuration, scene, the
# scheme, the other parts), rebuilt by make_run and never saved
REFERENCES = frozenset(("cfg", "scene", "scheme", "sim", "state", "monitor", "boundary",
                        "grid", "coarse", "mean_force"))
META = "__meta__"


@lru_cache(maxsize=1)
def code_digest() -> str:
    """SHA-256 of the package's source files (names and contents)."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


class CheckpointError(Exception):
    """A checkpoint that cannot be used; the message says why, in one line."""


def resume_key(cfg: dict) -> dict:
    return {k: v for k, v in cfg.items() if k not in RESUME_FREE_KEYS}


def _canonical(cfg: dict) -> dict:
    """The configuration as it reads after a JSON round trip (tuples become lists)."""
    return json.loads(json.dumps(resume_key(cfg), sort_keys=True))


def _part(run, path: str):
    obj = run
    for name in path.split("."):
        obj = getattr(obj, name)
    return obj


class _Encoder:
    """Values to JSON-able structures, arrays set aside under numbered names."""

    def __init__(self):
        self.arrays: dict[str, np.ndarray] = {}

    def encode(self, value, where: str):
        if value is None or isinstance(value, (bool, str)):
            return value
        if isinstance(value, (int, float)):
            return value
        if isinstance(value, np.generic):
            return {"scalar": value.dtype.str, "value": value.item()}
        if isinstance(value, np.ndarray):
            if value.dtype.hasobject:
                raise TypeError(f"checkpoint: {where} is an object array")
            name = f"a{len(self.arrays)}"
            self.arrays[name] = value
            return {"array": name}
        if isinstance(value, deque):
            return {"deque": [self.encode(v, where) for v in value], "maxlen": value.maxlen}
        if isinstance(value, tuple):
            return {"tuple": [self.encode(v, where) for v in value]}
        if isinstance(value, list):
            return [self.encode(v, where) for v in value]
        if isinstance(value, dict):
            if not all(isinstance(k, str) for k in value):
                raise TypeError(f"checkpoint: {where} has keys that are not strings")
            return {"dict": {k: self.encode(v, f"{where}[{k!r}]") for k, v in value.items()}}
        raise TypeError(f"checkpoint: {where} is a {type(value).__name__}, which a "
                        f"checkpoint cannot hold as data")


def _decode(value, arrays):
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    if not isinstance(value, dict):
        return value
    if "array" in value:
        return arrays[value["array"]]
    if "scalar" in value:
        return np.dtype(value["scalar"]).type(value["value"])
    if "deque" in value:
        return deque((_decode(v, arrays) for v in value["deque"]), maxlen=value["maxlen"])
    if "tuple" in value:
        return tuple(_decode(v, arrays) for v in value["tuple"])
    return {k: _decode(v, arrays) for k, v in value["dict"].items()}


def _digest(document: dict, arrays: dict) -> str:
    h = hashlib.sha256(json.dumps(document, sort_keys=True).encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def save_checkpoint(run, path) -> None:
    """Write the run's state to path (an .npz archive) through a temporary file and a
    rename, so that a run killed while writing leaves the previous checkpoint."""
    path = Path(path)
    enc = _Encoder()
    parts = {}
    for name in PARTS:
        obj = _part(run, name)
        if obj is not None:
            parts[name] = {k: enc.encode(v, f"{name}.{k}") for k, v in vars(obj).items()
                           if k not in REFERENCES and not k.startswith("_")}
    document = {"format": CHECKPOINT_FORMAT, "mpsflow": __version__, "code": code_digest(),
                "config": _canonical(run.cfg), "parts": parts}
    meta = dict(document, sha256=_digest(document, enc.arrays))
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **enc.arrays,
                     **{META: np.frombuffer(json.dumps(meta).encode(), np.uint8)})
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    log.info("checkpoint at step %d (t = %.4g s) -> %s", run.sim.step_count, run.sim.t, path)


def read_checkpoint(path) -> tuple[dict, dict]:
    """The JSON document and the arrays of a checkpoint, checked against its digest.
    Raises CheckpointError for a file that is truncated, damaged or not a checkpoint."""
    with open(path, "rb") as fh:
        head = fh.read(2)
    if head[:1] == b"\x80":  # a pickle's protocol opcode: an mpsflow before format 11
        raise CheckpointError(f"checkpoint {path} refused: it is a pickle of an older "
                              f"mpsflow, which this one does not load")
    try:
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: archive[name] for name in archive.files}
        meta = json.loads(arrays.pop(META).tobytes().decode())
        digest = meta.pop("sha256")
    except Exception as err:  # noqa: BLE001  (any failure to read means: damaged)
        raise CheckpointError(f"checkpoint {path} is truncated or damaged "
                              f"({type(err).__name__}: {err})") from None
    if _digest(meta, arrays) != digest:
        raise CheckpointError(f"checkpoint {path} is damaged (its contents do not match "
                              f"their SHA-256 digest)")
    return meta, arrays


def refusal(meta: dict, cfg: dict, same_code: bool = True) -> str | None:
    """Why a checkpoint with this document may not continue the run of cfg, or None.
    same_code: refuse one written by other source code of this version too."""
    if meta.get("format") != CHECKPOINT_FORMAT or meta.get("mpsflow") != __version__:
        return (f"it was written by mpsflow {meta.get('mpsflow')} in checkpoint format "
                f"{meta.get('format')}, this is mpsflow {__version__} in format "
                f"{CHECKPOINT_FORMAT}")
    if same_code and meta.get("code") != code_digest():
        return (f"it was written by other source code of mpsflow {__version__} (digest "
                f"{str(meta.get('code'))[:12]}, this code's {code_digest()[:12]})")
    saved, now = meta.get("config", {}), _canonical(cfg)
    differ = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
    if differ:
        return "it is of another configuration (keys " + ", ".join(differ) + " differ)"
    return None


def load_checkpoint(path, cfg: dict, make_run, same_code: bool = True):
    """The run saved at path rebuilt by make_run(cfg) with its saved state put back, or
    None (with the reason in one log line) when there is no checkpoint, it is refused
    (another configuration or version, or with same_code other source code) or it is
    damaged."""
    path = Path(path)
    if not path.exists():
        log.info("no checkpoint at %s: starting from the initial scene", path)
        return None
    try:
        meta, arrays = read_checkpoint(path)
    except CheckpointError as err:
        log.warning("%s: starting afresh", err)
        return None
    reason = refusal(meta, cfg, same_code)
    if reason is not None:
        log.warning("checkpoint %s refused: %s; starting afresh", path, reason)
        return None
    run = make_run(cfg)
    for name, state in meta["parts"].items():
        obj = _part(run, name)
        for key, value in state.items():
            setattr(obj, key, _decode(value, arrays))
    log.info("resuming from step %d (t = %.4g s) of %s", run.sim.step_count, run.sim.t, path)
    return run
