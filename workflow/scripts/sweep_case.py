"""One case of the case-space sweep: run by `mpsflow run`, classified, one JSON row."""
import sys

sys.stderr = open(snakemake.log[0], "a")  # noqa: F821  (tracebacks into the rule's log)
import json
from pathlib import Path

from mpsflow.output import write_text_atomic
from mpsflow.studies.sweep import run_one, sweep_row

sm = snakemake  # noqa: F821
case = sm.params.case
result = run_one(case, Path(sm.output.case), Path(sm.log[0]).with_suffix(".run.log"),
                 timeout=sm.params.timeout)
row = sweep_row(int(sm.wildcards.index), case, result)
write_text_atomic(json.dumps(row, sort_keys=True) + "\n", sm.output.row)
print(f"case {row['case']}: {row['outcome']} (exit {row['exit_code']}) {row['message']}",
      file=sys.stderr)
