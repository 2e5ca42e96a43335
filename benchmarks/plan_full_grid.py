"""Price the reference grid at more seeds than are trained (issue 20: n = 10 and the control) before the
agents exist: a throw-away clone of this checkout gets stand-in agents (copies of each regime's seed 0;
``fracmesh.plan`` prices a mesh by agent group, strength, profile and box, never by the weights), and
``fracmesh.plan`` prices ``snakemake all`` there, per stage and per group of jobs (agent group and
output kind), so that the caps to cut are the largest rows. Outputs ``reference/`` publishes are priced by
the steps recorded there, the seeds it lacks by their regime's published seeds (``plan.Published``;
``--model``: the size model alone).

    python benchmarks/plan_full_grid.py --seeds 0-9 --cores 2 [--configfile extra.yaml ...]
"""

from __future__ import annotations

import argparse
import collections
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import yaml

from fracmesh import plan

ROOT = Path(__file__).resolve().parents[1]
REGIMES = ("standard", "standard_noise", "fractal", "fractal_noise", "standard_long")


def seed_range(text: str) -> list[int]:
    """'0-9' or '0,1,5' -> seeds."""
    if "-" in text:
        a, b = map(int, text.split("-"))
        return list(range(a, b + 1))
    return [int(s) for s in text.split(",")]


def stand_in_clone(dst: Path, seeds: list[int]) -> None:
    """A clone of this checkout's HEAD whose missing reference agents are copies of their regime's seed 0."""
    subprocess.run(["git", "clone", "-q", str(ROOT), str(dst)], check=True)
    agents = dst / "reference" / "agents" / "ars"
    for regime in REGIMES:
        for s in seeds:
            if (agents / regime / "seed0").is_dir() and not (agents / regime / f"seed{s}").exists():
                shutil.copytree(agents / regime / "seed0", agents / regime / f"seed{s}")
    (dst / ".venv").symlink_to(ROOT / ".venv")
    shared = ROOT.parent / "shared"
    if shared.exists() and not (dst.parent / "shared").exists():
        (dst.parent / "shared").symlink_to(shared)


def groups(dry_run: str, published: plan.Published | None) -> tuple[collections.Counter, collections.Counter]:
    """Core-seconds and job counts per (agent group, output kind) of the dry run's simulating jobs."""
    cost, count = collections.Counter(), collections.Counter()
    for line in dry_run.splitlines():
        m = re.search(r"fracmesh (mesh|montecarlo|sampled-mesh)\b.*", line)
        if not m:
            continue
        sub, o = plan._args(m.group(0).split(" 2>")[0])
        _, _, core_s = plan.job_cost(sub, o, published=published)
        out = next((v for k, v in o.items() if k.startswith("out")), "").split(" ")[0]  # a mesh group's: its first
        parts = out.split("/")
        agent = parts[2] if len(parts) > 2 else "?"
        kind = "/".join([parts[1], *parts[3:-1]]) if len(parts) > 3 else parts[-1]
        key = (re.sub(r"_s\d+", "_sN", agent), re.sub(r"x[\d.]+", "x*", kind))
        cost[key] += core_s
        count[key] += 1
    return cost, count


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-9", help="ARS seeds of every regime, the control included")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--configfile", nargs="*", default=[], help="overlays after config/reference.yaml")
    ap.add_argument("--top", type=int, default=15)
    ap.add_argument("--model", action="store_true",
                    help="price by the model alone, not by the published run (reference/) where it holds an output")
    a = ap.parse_args()
    seeds = seed_range(a.seeds)
    with tempfile.TemporaryDirectory() as tmp:
        dst = Path(tmp) / "grid"
        stand_in_clone(dst, seeds)
        overlay = dst / "seeds.yaml"
        overlay.write_text(yaml.safe_dump({"ars": {"seeds": seeds, "regime_seeds": {"standard_long": seeds}}}))
        configs = ["config/reference.yaml", str(overlay), *(str(Path(c).resolve()) for c in a.configfile)]
        dr = plan.dry_run("all", configs, str(dst))
    published = None if a.model else plan.Published(str(ROOT / "reference"))
    print(plan.render(plan.estimate(dr, published=published), [a.cores]))
    cost, count = groups(dr, published)
    total = sum(cost.values())
    print(f"\nLargest groups of simulating jobs (hours on {a.cores} cores, share of {total / 3600 / a.cores:.2f} h):\n")
    print("| agent group | output | jobs | hours | share |\n|---|---|---|---|---|")
    for key, c in cost.most_common(a.top):
        print(f"| {key[0]} | {key[1]} | {count[key]} | {c / 3600 / a.cores:.2f} | {c / total:.0%} |")


if __name__ == "__main__":
    main()
