# `snakemake all --profile profiles/slurm` (needs `pip install -e '.[slurm]'`).
executor: slurm
jobs: 100
latency-wait: 60
rerun-incomplete: true
default-resources:
  slurm_partition: "compute"
  runtime: 1440
  mem_mb: 4000
  cpus_per_task: 2
set-resources:
  mesh:
    runtime: 4320
    mem_mb: 16000
