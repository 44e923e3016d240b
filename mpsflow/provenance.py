"""Where a result came from: the code's commit, the machine, the command, the libraries."""
from __future__ import annotations

import functools
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

from . import __version__


def _git(*args) -> str | None:
    root = Path(__file__).resolve().parent.parent
    try:
        out = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                             timeout=10, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip()


def _code_version() -> dict:
    """The commit of the checkout mpsflow runs from, and whether its tree differs from
    it (outside a git checkout: the package version only)."""
    commit = _git("rev-parse", "HEAD")
    if commit is None:
        return {"git_commit": "unknown", "git_dirty": "unknown"}
    dirty = _git("status", "--porcelain", "--untracked-files=no", "--", "mpsflow")
    return {"git_commit": commit, "git_dirty": int(bool(dirty))}


# read on import (about 10 ms): a process runs the code it imported, so a commit made
# while a run or a scan goes on is not its code, whenever its file is written
CODE_VERSION = _code_version()


@functools.lru_cache(maxsize=1)
def machine() -> dict:
    model = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu_model": model, "cpu_count": os.cpu_count() or 0,
            "hostname": platform.node(), "platform": platform.platform()}


def library_versions() -> dict:
    import netCDF4
    import numba
    import scipy
    import xarray

    return {"python": platform.python_version(), "numpy": np.__version__,
            "scipy": scipy.__version__, "numba": numba.__version__,
            "xarray": xarray.__version__, "netCDF4": netCDF4.__version__}


def command_line() -> str:
    return " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv else "python"


def provenance(threads: int) -> dict:
    """The global attributes every mpsflow file carries about its origin."""
    return {"mpsflow_version": __version__, **CODE_VERSION, **machine(),
            "command_line": command_line(), "threads": int(threads),
            "library_versions": json.dumps(library_versions())}
