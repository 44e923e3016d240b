"""Compile every numba kernel once (periodic and channel), so parallel jobs load them."""
import sys

sys.stderr = open(snakemake.log[0], "a")  # noqa: F821  (tracebacks into the rule's log)
import logging

from mpsflow.api import warm_up
from mpsflow.config import validate

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO)  # noqa: F821
for scene in ("periodic", "channel"):
    seconds = warm_up(validate({"scene": scene, "w_over_l0": 10}))
    logging.info("%s kernels ready in %.1f s", scene, seconds)
