# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm):
#   snakemake --workflow-profile workflow/profiles/slurm
# Each simulation job asks for the cores of its rule's `threads` (config: threads) and
# sets numba's thread count from them. Edit the partition (and give an account with
# --slurm-account or drop slurm-no-account) for your cluster.
executor: slurm
jobs: 20
latency-wait: 30
# This profile is also what CI runs on its single-node cluster, where accounting is
# off: job states then come from squeue (sacct, the plugin's default, needs slurmdbd).
slurm-status-command: squeue
slurm-no-account: true
default-resources:
  slurm_partition: debug
  runtime: 120
  mem_mb: 2000
