"""A Snakemake SLURM profile whose memory requests come from measured peaks.

Every heavy rule writes a Snakemake ``benchmark:`` file (``benchmarks/rules/<rule>/...tsv``, one row
per run, ``max_rss`` in MB). ``profile`` takes the largest peak of each rule, adds ``HEADROOM`` and
rounds up to 100 MB; rules never measured get ``DEFAULT_MEM_MB``. CPUs are not set here: the SLURM
executor requests ``--cpus-per-task`` = the rule's ``threads`` (``config.yaml: threads``).
"""

from __future__ import annotations

import csv
import glob
import math
import os

import yaml

DEFAULT_MEM_MB = 2000  # rules without a benchmark file (tables, figures, analyses: pandas + matplotlib)
HEADROOM = (1.5, 300)  # request = 1.5 x peak + 300 MB (the executor's own Python and numpy imports)
RUNTIME_MIN = {"default": 1440, "mesh": 4320, "train_ars": 2880, "train_sb3": 4320}  # wall limits (minutes)


def peak_rss(benchmarks: str) -> dict[str, float]:
    """{rule: largest max_rss (MB)} over the benchmark files under ``benchmarks`` (``<rule>/**.tsv``)."""
    peaks: dict[str, float] = {}
    for path in glob.glob(os.path.join(benchmarks, "*", "**", "*.tsv"), recursive=True):
        rule = os.path.relpath(path, benchmarks).split(os.sep)[0]
        with open(path) as f:
            for row in csv.DictReader(f, delimiter="\t"):
                try:
                    rss = float(row["max_rss"])
                except (KeyError, ValueError):  # "NA" where the process ended before a sample
                    continue
                peaks[rule] = max(peaks.get(rule, 0.0), rss)
    return peaks


def mem_request(peak_mb: float) -> int:
    """MB to request for a rule whose measured peak is ``peak_mb``."""
    return int(math.ceil((HEADROOM[0] * peak_mb + HEADROOM[1]) / 100.0) * 100)


def profile(peaks: dict[str, float], partition: str, account: str | None = None, jobs: int = 100) -> dict:
    """The profile (``profiles/slurm/config.yaml``) as a dict."""
    default = {"slurm_partition": partition, "runtime": RUNTIME_MIN["default"], "mem_mb": DEFAULT_MEM_MB}
    if account:
        default["slurm_account"] = account
    per_rule = {rule: {"mem_mb": mem_request(p), **({"runtime": RUNTIME_MIN[rule]} if rule in RUNTIME_MIN else {})}
                for rule, p in sorted(peaks.items())}
    for rule, minutes in RUNTIME_MIN.items():
        if rule != "default":
            per_rule.setdefault(rule, {"mem_mb": DEFAULT_MEM_MB, "runtime": minutes})
    return {"executor": "slurm", "jobs": jobs, "latency-wait": 60, "rerun-incomplete": True, "show-failed-logs": True,
            "slurm-status-command": "squeue",
            "default-resources": default, "set-resources": per_rule}


def render(prof: dict, peaks: dict[str, float], source: str) -> str:
    head = ["# Snakemake SLURM profile: `snakemake all --profile profiles/slurm` (needs `pip install -e '.[slurm]'`).",
            f"# Written by `fracmesh slurm-profile` from the benchmark files in {source}:",
            "# mem_mb per rule = 1.5 x its largest measured max_rss + 300 MB, rounded up to 100 MB",
            "# (peaks: " + ", ".join(f"{r} {p:.0f} MB" for r, p in sorted(peaks.items())) + ").",
            "# Edit for your site: slurm_partition, slurm_account (add it), runtime (minutes), jobs.",
            "# CPUs: the executor asks --cpus-per-task = the rule's threads (config.yaml `threads`).",
            "# Job states from squeue: with sacct, plugin 2.8.0 never sees a job cancelled by a user",
            "# (sacct says 'CANCELLED by <uid>', which it does not match) and waits forever."]
    return "\n".join(head) + "\n" + yaml.safe_dump(prof, sort_keys=False)
