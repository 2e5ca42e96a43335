"""Fit the cost model of ``fracmesh.plan`` to a finished run, and print how well it prices that run.

Reads the run's mesh analyses (``results/analysis/<agent>/<profile>/x<s>/box<d>.json``), Monte Carlo
summaries (``results/montecarlo/<agent>/<profile>/x<s>.json``) and Snakemake's per-job timings
(``benchmarks/rules/<rule>/...tsv``), and prints the constants ``plan.py`` holds:

- mesh size per agent group g and profile kind k: log N = log A_k + log f_g + e log s + D_k log(0.1 / d),
  least squares over the complete meshes, then Duan's smearing factor so that the model prices the
  *mean* mesh (the run's cost is a sum) rather than the geometric mean;
- mean apexes to failure per group and push strength: the geometric MLE sum(apexes) / failures
  (a run with no failure gives the lower bound sum(apexes), i.e. one failure);
- policy steps per mesh transition and per Monte Carlo apex;
- per stage, core-seconds per job = overhead + policy steps / (BOUND x efficiency), least squares.

    python benchmarks/fit_plan_model.py --results /path/to/run/results --benchmarks /path/to/run/benchmarks/rules
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import re

import numpy as np

from fracmesh import plan


def _tsv_seconds(path: str) -> float | None:
    if not os.path.exists(path):
        return None
    return float(open(path).read().splitlines()[1].split("\t")[0])


def meshes(results: str, bench: str) -> list[dict]:
    """One row per mesh a job of this run built: agent, group, kind, n, strength, box, states, complete, steps,
    and job, the benchmark file of its job (its own, or its group's: mesh_group_* rules, several meshes a job)."""
    rows = []
    for path in glob.glob(f"{results}/analysis/*/*/x*/box*.json"):
        a = json.load(open(path))
        if a.get("status") != "ok" or not a.get("n_states"):
            continue
        agent, profile, xs, box = path[len(results) + len("/analysis/"):-len(".json")].split("/")
        own, group = (f"{bench}/mesh/{agent}/{profile}_{xs}_{box}.tsv",
                      f"{bench}/mesh/{agent.removesuffix('-pooled')}/{profile}_{xs}_group.tsv")
        job = own if os.path.exists(own) else group if os.path.exists(group) else None
        if job is None:  # not a mesh job of this run: a copy (rule best_mesh)
            continue
        rows.append({"agent": agent, "group": plan.agent_group(agent), "kind": "linear" if profile.startswith("linear") else "random_xz",
                     "n": a["n_disturbances"], "strength": float(xs[1:]), "box": float(box[3:]), "states": a["n_states"],
                     "complete": a["complete"], "steps": a["policy_steps"], "job": job, "pooled": agent.endswith("-pooled")})
    return rows


def mesh_jobs(rows: list[dict], max_states: int) -> list[dict]:
    """The mesh jobs of ``meshes``' rows: steps summed over a group's meshes, seconds from its benchmark file,
    and the arguments ``plan.job_cost`` prices it by (a group's boxes in its build order: own scale, then pooled,
    finest first)."""
    jobs: dict[str, list[dict]] = {}
    for r in rows:
        jobs.setdefault(r["job"], []).append(r)
    out = []
    for path, rs in jobs.items():
        rs = sorted(rs, key=lambda r: (r["pooled"], r["box"]))
        out.append({"steps": sum(r["steps"] for r in rs), "seconds": _tsv_seconds(path),
                    "args": {**_mesh_args(rs[0], max_states), "box": " ".join(str(r["box"]) for r in rs)}})
    return out


def montecarlo(results: str, bench: str) -> list[dict]:
    rows = []
    for path in glob.glob(f"{results}/montecarlo/*/*/x*.json"):
        m = json.load(open(path))
        if m.get("status") != "ok":
            continue
        agent, profile, xs = path[len(results) + len("/montecarlo/"):-len(".json")].split("/")
        rows.append({"agent": agent, "group": plan.agent_group(agent), "strength": float(m["strength"]), "n": m["n"],
                     "cap": m["cap"], "mean": m["mean"], "censored": m["censored"], "steps": m["policy_steps"],
                     "seconds": _tsv_seconds(f"{bench}/montecarlo/{agent}/{profile}_{xs}.tsv")})
    return rows


def fit_mesh(rows: list[dict]) -> dict:
    """Least squares in log space (complete meshes), with per-kind level, per-group factor and smearing."""
    rows = [r for r in rows if r["complete"] and r["states"] > plan.MESH_FLOOR]
    kinds, groups = sorted({r["kind"] for r in rows}), sorted({r["group"] for r in rows})
    ref = groups[0]  # f_ref = 1: the other groups' factors are relative to it
    cols = [f"A:{k}" for k in kinds] + [f"D:{k}" for k in kinds] + ["e"] + [f"f:{g}" for g in groups if g != ref]
    X = np.zeros((len(rows), len(cols)))
    y = np.log([r["states"] for r in rows])
    for i, r in enumerate(rows):
        X[i, cols.index(f"A:{r['kind']}")] = 1
        X[i, cols.index(f"D:{r['kind']}")] = np.log(0.1 / r["box"])
        X[i, cols.index("e")] = np.log(r["strength"])
        if r["group"] != ref:
            X[i, cols.index(f"f:{r['group']}")] = 1
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    smear = float(np.mean(np.exp(y - X @ coef)))
    c = dict(zip(cols, coef))
    return {"MESH_AT_01": {k: round(float(np.exp(c[f"A:{k}"]) * smear), 1) for k in kinds},
            "MESH_DIM": {k: round(float(c[f"D:{k}"]), 2) for k in kinds},
            "STRENGTH_EXP": round(float(c["e"]), 2),
            "GROUP_MESH": {g: (1.0 if g == ref else round(float(np.exp(c[f"f:{g}"])), 3)) for g in groups},
            "n_meshes": len(rows), "smearing": round(smear, 2)}


def fit_survival(rows: list[dict]) -> dict:
    """Per group and strength: pooled geometric MLE of the mean apexes to failure over the group's runs."""
    pooled: dict[str, dict[float, list[float]]] = {}
    for r in rows:
        acc = pooled.setdefault(r["group"], {}).setdefault(r["strength"], [0.0, 0.0])
        acc[0] += r["mean"] * r["n"]
        acc[1] += r["n"] - r["censored"]
    return {g: {s: round(total / max(falls, 1.0), 1) for s, (total, falls) in sorted(v.items())}
            for g, v in sorted(pooled.items())}


def fit_stage(rows: list[dict], threads: int) -> tuple[float, float]:
    """(overhead core-seconds per job, efficiency against plan.BOUND) by least squares over the timed jobs."""
    rows = [r for r in rows if r["seconds"] is not None]  # a Monte Carlo run may lack its benchmark file
    X = np.c_[np.ones(len(rows)), [r["steps"] for r in rows]]
    (c0, c1), *_ = np.linalg.lstsq(X, np.array([r["seconds"] * threads for r in rows]), rcond=None)
    return round(float(c0), 2), round(float(1.0 / (c1 * plan.BOUND)), 3)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", required=True)
    p.add_argument("--benchmarks", required=True, help="Snakemake's benchmark folder of the same run (…/benchmarks/rules)")
    p.add_argument("--threads", type=int, default=2, help="threads per mesh / Monte Carlo job in that run")
    p.add_argument("--max-states", type=int, default=2500, help="that run's mesh.max_states")
    a = p.parse_args()
    ms, mc = meshes(a.results, a.benchmarks), montecarlo(a.results, a.benchmarks)
    alone = [r for r in ms if not r["job"].endswith("_group.tsv")]  # a group's meshes simulate less (its memo)
    transitions = sum(r["states"] * r["n"] for r in alone)
    apexes = sum(r["mean"] * r["n"] for r in mc)
    jobs = mesh_jobs(ms, a.max_states)
    fit = {**fit_mesh(ms), "APEXES_TO_FAILURE": fit_survival(mc),
           "STEPS_PER_TRANSITION": round(sum(r["steps"] for r in alone) / transitions, 1),
           "STEPS_PER_HOP": round(sum(r["steps"] for r in mc) / apexes, 1),
           "mesh (overhead s, efficiency)": fit_stage(jobs, a.threads),
           "montecarlo (overhead s, efficiency)": fit_stage(mc, a.threads)}
    print(json.dumps(fit, indent=1))
    for name, rows, price in (("mesh", jobs, lambda r: plan.job_cost("mesh", r["args"])),
                              ("montecarlo", mc, lambda r: plan.job_cost("montecarlo", _mc_args(r)))):
        steps = sum(r["steps"] for r in rows)
        planned = sum(price(r)[1] for r in rows)
        secs = sum(r["seconds"] * a.threads for r in rows if r["seconds"])
        planned_s = sum(price(r)[2] for r in rows)
        print(f"{name}: {len(rows)} jobs, steps planned/measured {planned / steps:.2f}, "
              f"core-seconds planned/measured {planned_s / secs:.2f} (with plan.py as it stands)")


def _mesh_args(r: dict, max_states: int) -> dict[str, str]:
    profile = {"kind": r["kind"], "n": r["n"]}
    return {"profile": json.dumps(profile), "strength": str(r["strength"]), "box": str(r["box"]),
            "max-states": str(max_states), "seeds": f"results/seeds/{r['agent']}.npz"}


def _mc_args(r: dict) -> dict[str, str]:
    return {"rollouts": str(r["n"]), "cap": str(r["cap"]), "strength": str(r["strength"]),
            "seeds": f"results/seeds/{r['agent']}.npz"}


if __name__ == "__main__":
    main()
