"""The run summary (results/summary.md): per agent the return, mesh sizes, dims, MFPTs, wall times."""

from __future__ import annotations

import csv
import os

from fracmesh import atomic
from fracmesh.mfpt_tables import mfpt_text


def _json(path: str | None) -> dict:
    return atomic.read_json(path) if path and os.path.exists(path) else {}


def _wall(paths: list[str]) -> float | None:
    """Total seconds from Snakemake benchmark files (tab-separated, column ``s``); None where none is here (a
    published copy redrawn from its JSONs keeps no benchmark files)."""
    there = [p for p in paths if os.path.exists(p)]
    if not there:
        return None
    total = 0.0
    for p in there:
        with open(p) as f:
            total += sum(float(r["s"]) for r in csv.DictReader(f, delimiter="\t"))
    return total


def _num(x, digits=1) -> str:
    return "n/a" if x is None else (f"{x:.{digits}f}" if isinstance(x, float) else str(x))


def main(spec: dict, out: str) -> None:
    lines = ["# fracmesh run summary", "", f"Config: `{spec.get('config', '')}`", ""]
    total = 0.0
    for agent, a in spec["agents"].items():
        lines += [f"## {agent}", ""]
        if os.path.exists(a["seeds"]):
            meta, _ = atomic.load_npz(a["seeds"], "seeds", ())
            lines += [f"- evaluation return (10 episodes): {meta['eval_return']:.1f}", f"- seed states: {meta['status']}"]
        else:  # a published copy keeps the seed states of the agents its Monte Carlo starts from only
            lines.append("- seed states: not in this copy")
        traj = _json(a.get("trajectory"))
        if traj:
            lines.append(f"- trajectory mesh dimension: {_num(traj.get('trajectory_dim'), 3)}")
        for label, path in a["analyses"].items():
            r = _json(path)
            if not r:
                continue
            size = r["n_states"] if r["complete"] else f">= {r['n_states']} (incomplete)"
            lines.append(f"- mesh {label}: {size} states, failing transitions {_num(r.get('failure_fraction'), 4)}, "
                         f"lambda2 {_num(r.get('lambda2'), 4)}, MFPT eigen "
                         f"{mfpt_text(r.get('mfpt_eigen'), r.get('mfpt_eigen_ci'), r.get('never_fail'))}, exact at "
                         f"seeds {mfpt_text(r.get('mfpt_exact_seeds'), r.get('mfpt_exact_ci'), r.get('never_fail'))}"
                         + (f", {r['never_fail']} states never fail" if r.get("never_fail") else ""))
        for label, path in a.get("montecarlo", {}).items():
            r = _json(path)
            if r.get("status") == "ok":
                lb = " (lower bound: censored)" if r["lower_bound"] else ""
                lines.append(f"- Monte Carlo {label}: {r['mean']:.1f} ± {r['std']:.1f} (SE {r['stderr']:.2f}), "
                             f"{r['censored']}/{r['n']} censored at {r['cap']}{lb}")
        wall = _wall(a.get("benchmarks", []))
        if wall is not None:
            total += wall
            lines.append(f"- wall time of this agent's seed-state and Table I mesh jobs: {wall:.0f} s"
                         " (a mesh group's job counted whole: it also builds the agent's other grouped meshes)")
        lines.append("")
    lines.append(f"Total wall time of the seed-state and Table I mesh jobs above: {total:.0f} s "
                 "(every stage, with policy steps against the physics bound: `results/cost.md`)" if total
                 else "No benchmark files here (a copy redrawn from its JSONs): the timings are in `cost.md`.")
    atomic.write_text(out, "\n".join(lines) + "\n")
