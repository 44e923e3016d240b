"""The grid Navier-Stokes reference of one channel case."""
import sys

sys.stderr = open(snakemake.log[0], "a")  # noqa: F821  (tracebacks into the rule's log)
import logging

from mpsflow.reference.dataset import is_two_fluid, reference_dataset
from mpsflow.output import write_atomic
from mpsflow.studies.cases import case_config

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO)
cfg = case_config(sm.params.case)
ds = reference_dataset(cfg, rows=sm.params.rows.get("two_fluid" if is_two_fluid(cfg)
                                                    else "one_fluid"))
write_atomic(ds, sm.output[0])
logging.info("grid reference: interface change between the finest grids %.2e W from "
             "%g W on, orders %s", ds.attrs["interface_uncertainty_over_W"],
             ds.attrs["interface_uncertainty_from_over_W"], ds.attrs["observed_order"])
