"""The sweep's table of cases and outcomes (results/sweep.csv) and its summary."""
import sys

sys.stderr = open(snakemake.log[0], "a")  # noqa: F821  (tracebacks into the rule's log)
from pathlib import Path

from mpsflow.studies.sweep import read_row, write_table

sm = snakemake  # noqa: F821
write_table([read_row(p) for p in sm.input.rows], Path(sm.output.table),
            Path(sm.output.summary), sm.params.seed)
