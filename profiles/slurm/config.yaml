# Snakemake SLURM profile: `snakemake all --profile profiles/slurm` (needs `pip install -e '.[slurm]'`).
# Written by `fracmesh slurm-profile` from the benchmark files in benchmarks/rules:
# mem_mb per rule = 1.5 x its largest measured max_rss + 300 MB, rounded up to 100 MB
# (peaks: analyse_mesh 104 MB, mesh 456 MB, montecarlo 418 MB, seed_states 416 MB, train_ars 343 MB, trajectory_dim 418 MB).
# Edit for your site: slurm_partition, slurm_account (add it), runtime (minutes), jobs.
# CPUs: the executor asks --cpus-per-task = the rule's threads (config.yaml `threads`).
# Job states from squeue: with sacct, plugin 2.8.0 never sees a job cancelled by a user
# (sacct says 'CANCELLED by <uid>', which it does not match) and waits forever.
executor: slurm
jobs: 100
latency-wait: 60
rerun-incomplete: true
show-failed-logs: true
slurm-status-command: squeue
default-resources:
  slurm_partition: compute
  runtime: 1440
  mem_mb: 2000
set-resources:
  analyse_mesh:
    mem_mb: 500
  mesh:
    mem_mb: 1000
    runtime: 4320
  montecarlo:
    mem_mb: 1000
  seed_states:
    mem_mb: 1000
  train_ars:
    mem_mb: 900
    runtime: 2880
  trajectory_dim:
    mem_mb: 1000
  train_sb3:
    mem_mb: 2000
    runtime: 4320
