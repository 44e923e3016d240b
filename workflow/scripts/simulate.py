"""One simulation job: the case's base file with the study's overrides."""
import sys

sys.stderr = open(snakemake.log[0], "a")  # noqa: F821  (tracebacks into the rule's log)
import logging

from mpsflow.api import run_case
from mpsflow.config import config_from_sources
from mpsflow.studies.cases import override_strings

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO,
                    format="%(asctime)s %(message)s", datefmt="%H:%M:%S")
case = sm.params.case
overrides = override_strings(case)
# the provenance's command line: the rule, and the `mpsflow run` arguments it stands for
sys.argv = [f"snakemake-rule-{sm.rule}", sm.input.base,
            *[part for o in overrides for part in ("--set", o)], "--out", sm.output[0]]
cfg = config_from_sources(sm.input.base, overrides)
# a job killed earlier (or on a cluster, preempted) continues from its checkpoint
run_case(cfg, sm.output[0], threads=sm.threads, resume=True,
         record_divergence=case.record_divergence)
