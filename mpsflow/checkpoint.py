"""Checkpoints: a whole run (particles, monitor, loop state) pickled atomically."""
from __future__ import annotations

import logging
import os
import pickle
import tempfile
from pathlib import Path

log = logging.getLogger("mpsflow")

CHECKPOINT_FORMAT = 10  # 10: a Run (simulation, monitor, loop state) of the named schemes,
#    its neighbour list sized by the last step's move, its mean pressure force, a monitor
#    that sums where the centreline samples sit and keeps every interval's interface
# keys that may differ between the run that wrote a checkpoint and the one resuming it
RESUME_FREE_KEYS = ("threads", "progress_interval", "checkpoint_interval")


def resume_key(cfg: dict) -> dict:
    return {k: v for k, v in cfg.items() if k not in RESUME_FREE_KEYS}


def save_checkpoint(run, path) -> None:
    """Pickle the run to path through a temporary file and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump({"format": CHECKPOINT_FORMAT, "config": resume_key(run.cfg),
                         "run": run}, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    log.info("checkpoint at step %d (t = %.4g s) -> %s", run.sim.step_count, run.sim.t, path)


def load_checkpoint(path, cfg: dict):
    """The run saved at path, or None (with the reason logged) when there is no
    checkpoint or it belongs to another configuration or format."""
    path = Path(path)
    if not path.exists():
        log.info("no checkpoint at %s: starting from the initial scene", path)
        return None
    try:
        with open(path, "rb") as fh:
            saved = pickle.load(fh)
    except Exception as err:  # noqa: BLE001  (a damaged checkpoint is ignored, not fatal)
        log.warning("checkpoint %s unreadable (%s): starting afresh", path, err)
        return None
    if saved.get("format") != CHECKPOINT_FORMAT or saved.get("config") != resume_key(cfg):
        log.warning("checkpoint %s is of another configuration: starting afresh", path)
        return None
    run = saved["run"]
    run.cfg = run.sim.cfg = cfg  # the resuming run's free keys (threads, progress) apply
    log.info("resuming from step %d (t = %.4g s) of %s", run.sim.step_count, run.sim.t, path)
    return run
