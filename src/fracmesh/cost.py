"""What a run cost, per stage: jobs, policy steps, wall time, and steps/s against the physics bound.

The bound is measured in the same run (``fracmesh.physics_bound``, its own module so that an edit
to this table's code does not re-measure it). Policy steps come from each job's own output (mesh and Monte Carlo JSONs,
seed files, trajectory JSONs, ARS metrics); wall time from Snakemake's ``benchmark:`` files
(ARS: the metrics' per-epoch wall). A stage's efficiency is steps/s / (threads x bound).
"""

from __future__ import annotations

import csv
import os

from fracmesh import atomic
from fracmesh.robots import HOPPER


def _wall(path: str) -> float | None:
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return sum(float(r["s"]) for r in csv.DictReader(f, delimiter="\t"))


def _steps(path: str) -> float | None:
    """Policy steps a job recorded in its output (JSON ``policy_steps``, seed-file meta, ARS metrics)."""
    if not os.path.exists(path):
        return None
    if path.endswith(".json"):
        return atomic.read_json(path).get("policy_steps")
    if path.endswith(".npz"):
        meta, _ = atomic.load_npz(path, "seeds", ())
        return meta.get("policy_steps")
    with open(path) as f:  # ARS metrics.csv: cumulative steps, per-epoch wall
        rows = list(csv.DictReader(f))
    return float(rows[-1]["steps"]) if rows else None


def _ars_wall(metrics: str) -> float | None:
    with open(metrics) as f:
        return sum(float(r["wall_s"]) for r in csv.DictReader(f))


def _finished(spec: dict) -> str:
    """' (its jobs finished by YYYY-MM-DD)': the date of the run's last per-rule timing (a Snakemake benchmark file,
    never committed, so written by this run), so that a published cost table says which run it measured."""
    import datetime

    times = [os.path.getmtime(j["benchmark"]) for jobs in spec["stages"].values() for j in jobs
             if j.get("benchmark") and os.path.exists(j["benchmark"])]
    return f" (its jobs finished by {datetime.date.fromtimestamp(max(times)).isoformat()})" if times else ""


def table(spec: dict) -> tuple[list[dict], str]:
    """Rows per stage and a Markdown table. ``spec``: bound (JSON path), threads, per stage a list of jobs
    {output, benchmark} or {outputs, benchmark} (ARS: {metrics, base_metrics}), and ``earlier``: the stages that ran before this run
    (the training of published agents), shown as such and left out of its total."""
    measured = atomic.read_json(spec["bound"])
    bound = measured["policy_steps_per_s"]
    rows = []
    for stage, jobs in spec["stages"].items():
        steps = wall = 0.0
        counted = 0
        for j in jobs:
            if stage == "train_ars":
                s, w = _steps(j["metrics"]), _ars_wall(j["metrics"])
                if j.get("base_metrics"):  # a fine-tuning run's metrics count on from its base agent's
                    s -= _steps(j["base_metrics"]) or 0.0
            else:  # a job that wrote several outputs (a mesh group) lists them all
                each = [_steps(o) for o in j.get("outputs", [j.get("output")])]
                s, w = (None if None in each else sum(each)), _wall(j["benchmark"])
            if s is None or w is None:
                continue
            counted += 1
            steps += s
            wall += w
        rate = steps / wall if wall else None
        rows.append({"stage": stage, "jobs": counted, "policy_steps": steps, "wall_s": wall, "steps_per_s": rate,
                     "of_bound": rate / (spec["threads"] * bound) if rate else None})
    md = ["# Cost of this run", "",
          f"Physics bound measured in this run{_finished(spec)}: {bound:.0f} policy steps/s per core (bare `mj_step(nstep=4)` loop of "
          f"{measured.get('env', HOPPER.env_id)}); "
          f"jobs ran on {spec['threads']} threads, so the ceiling is {spec['threads'] * bound:.0f} steps/s.", "",
          "| stage | jobs | policy steps | wall (min) | steps/s | of the bound |", "|---|---|---|---|---|---|"]
    earlier = set(spec.get("earlier", ()))
    for r in rows:
        label = f"{r['stage']} (published agents, trained before this run)" if r["stage"] in earlier else r["stage"]
        md.append(f"| {label} | {r['jobs']} | {r['policy_steps']:.3g} | {r['wall_s'] / 60:.1f} | "
                  + (f"{r['steps_per_s']:.0f} | {100 * r['of_bound']:.0f} % |" if r["steps_per_s"] else "n/a | n/a |"))
    total_w = sum(r["wall_s"] for r in rows if r["stage"] not in earlier)
    md += ["", f"Total wall time of these jobs: {total_w / 60:.1f} min (jobs run one after another on "
           f"{spec['threads']} threads; Snakemake's own overhead between jobs is not included"
           + (", nor the training before this run)." if earlier else ").")]
    return rows, "\n".join(md) + "\n"


def main(spec: dict, out_csv: str, out_md: str) -> None:
    import pandas as pd

    rows, md = table(spec)
    with atomic.atomic_path(out_csv) as tmp:
        pd.DataFrame(rows).to_csv(tmp, index=False)
    atomic.write_text(out_md, md)
