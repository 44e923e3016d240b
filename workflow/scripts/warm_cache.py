"""Compile every numba kernel once (mpsflow warm-up), so that parallel jobs load them."""
import sys

sys.stderr = open(snakemake.log[0], "a")  # noqa: F821  (tracebacks into the rule's log)
import logging

from mpsflow.api import warm_up_all

logging.basicConfig(filename=snakemake.log[0], level=logging.INFO)  # noqa: F821
logging.info("kernels ready in %.1f s", warm_up_all())
