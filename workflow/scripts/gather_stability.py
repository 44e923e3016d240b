"""All stability maps in one dataset (periodic and channel), with the measured boundaries."""
import sys

sys.stderr = open(snakemake.log[0], "a")  # noqa: F821  (tracebacks into the rule's log)
import json
import logging

import xarray as xr

from mpsflow.output import write_atomic
from mpsflow.studies.stability import boundaries, combine

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO)
ds = combine([xr.load_dataset(p) for p in sm.input.periodic])
ds.attrs["measured_boundaries"] = json.dumps(boundaries(ds))
if sm.input.channel:
    channel = xr.load_dataset(sm.input.channel)
    ds = ds.merge(channel[[v for v in channel.data_vars]], combine_attrs="override")
    ds.attrs.update({k: v for k, v in channel.attrs.items() if k.startswith("channel_")})
write_atomic(ds, sm.output[0])
logging.info("stability boundaries (largest stable and accurate diffusion numbers per "
             "Courant number): %s", ds.attrs["measured_boundaries"])
