"""The paper's tables (and fracmesh's own), from cached analysis files: CSV + Markdown.

Each table gets a spec (built by the workflow) naming its input files; values
the paper reports stand beside ours.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from fracmesh import atomic
from fracmesh.dimension import fit_dimension

PAPER_MESH_SIZES = {  # Table I: mean mesh size over 10 seeds, 25 linear pushes
    "standard": {0.4: 64.9, 0.3: 129.0, 0.2: 289.2, 0.1: 2975.2},
    "standard_noise": {0.4: 40.7, 0.3: 73.3, 0.2: 231.6, 0.1: 2133.3},
    "fractal": {0.4: 26.0, 0.3: 41.8, 0.2: 67.7, 0.1: 684.4},
    "fractal_noise": {0.4: 15.1, 0.3: 24.6, 0.2: 45.1, 0.1: 297.2},
}
PAPER_MESH_DIMS = {"standard_noise": (1.38, 3.83), "fractal_noise": (1.16, 3.16)}  # Table II


def _fmt(x: Any, digits: int = 1) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{x:.{digits}f}"


DIGITS = {"lambda2": 4, "failure_fraction": 2}  # decimals where one is not enough (lambda2 of 0.9996 is not 1.0)


def _markdown(df: pd.DataFrame, title: str, note: str = "") -> str:
    cols = list(df.columns)
    lines = [f"# {title}", "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    integral = {c for c in cols if df[c].dropna().map(
        lambda v: not isinstance(v, (bool, np.bool_)) and (isinstance(v, (int, np.integer))
                                                         or (isinstance(v, float) and v.is_integer()))).all()}
    for _, row in df.iterrows():
        cells = [v if isinstance(v, str) else _fmt(int(v) if c in integral and pd.notna(v) else v, DIGITS.get(c, 1))
                 for c, v in zip(cols, row)]
        lines.append("| " + " | ".join(cells) + " |")
    if note:
        lines += ["", note]
    return "\n".join(lines) + "\n"


def mesh_sizes(spec: dict) -> tuple[pd.DataFrame, str]:
    """Table I: mean (std) mesh size across seeds per regime and box size."""
    rows = []
    for regime, seeds in spec["regimes"].items():
        for box in spec["boxes"]:
            sizes, incomplete, no_hop = [], 0, 0
            for path in seeds.values():
                r = atomic.read_json(path[str(box)])
                if r["status"] != "ok":
                    no_hop += 1
                    continue
                incomplete += not r["complete"]
                sizes.append(r["n_states"])
            paper = PAPER_MESH_SIZES.get(regime, {}).get(float(box))
            rows.append({"regime": regime, "box": float(box), "mean": np.mean(sizes) if sizes else None,
                         "std": np.std(sizes) if sizes else None, "min": min(sizes) if sizes else None,
                         "max": max(sizes) if sizes else None, "seeds": len(sizes), "incomplete": incomplete,
                         "no_hop": no_hop, "paper": paper})
    df = pd.DataFrame(rows)
    md = ["| Training | " + " | ".join(f"d = {b:g}: ours (paper)" for b in spec["boxes"]) + " |",
          "|---|" + "---|" * len(spec["boxes"])]
    for regime in spec["regimes"]:
        cells = []
        for b in spec["boxes"]:
            r = df[(df.regime == regime) & (df.box == float(b))].iloc[0]
            cell = f"{_fmt(r['mean'])} ± {_fmt(r['std'])} ({_fmt(r['paper'])})"
            if r["incomplete"]:
                cell += f" [{r['incomplete']} incomplete]"
            cells.append(cell)
        n = int(df[df.regime == regime].seeds.min())
        cells[0] += f" n={n}"
        md.append(f"| {regime} | " + " | ".join(cells) + " |")
    text = ("# Table I: mesh sizes across seeds\n\nMean ± std over the seeds whose policy hops "
            "(n), 25 linear pushes; the paper's value in parentheses.\n\n" + "\n".join(md) + "\n")
    return df, text


def reachable_dimension(analyses: dict[str, str]) -> tuple[float | None, float | None, int]:
    """Box-counting dimension of the reachable meshes: fit of size against box (complete meshes)."""
    boxes, sizes = [], []
    for box, path in analyses.items():
        r = atomic.read_json(path)
        if r["status"] == "ok" and r["complete"] and r["n_states"] > 1:
            boxes.append(float(box))
            sizes.append(r["n_states"])
    if len(set(boxes)) < 2:
        return None, None, len(boxes)
    fit = fit_dimension(np.array(boxes), np.array(sizes))
    return fit.dimension, fit.stderr, len(boxes)


def mesh_dims(spec: dict) -> tuple[pd.DataFrame, str]:
    """Table II: trajectory mesh dimension and reachable mesh dimension of the best agents."""
    rows = []
    for label, a in spec["agents"].items():
        traj = atomic.read_json(a["trajectory"])
        dim, se, n = reachable_dimension(a["analyses"])
        paper = PAPER_MESH_DIMS.get(a.get("regime", ""), (None, None))
        rows.append({"agent": label, "trajectory_dim": traj.get("trajectory_dim"), "paper_trajectory_dim": paper[0],
                     "reachable_dim": dim, "reachable_dim_se": se, "meshes": n, "paper_reachable_dim": paper[1]})
    df = pd.DataFrame(rows)
    return df, _markdown(df, "Table II: mesh dimensions of the best agents",
                         "Reachable dimension: least-squares slope of log mesh size on log(1/box) over the complete meshes.")


def robustness(spec: dict) -> tuple[pd.DataFrame, str]:
    """Mesh, MFPT and Monte Carlo per agent and push strength."""
    rows = []
    for agent, per in spec["agents"].items():
        for strength, paths in sorted(per.items(), key=lambda kv: float(kv[0])):
            r, mc = atomic.read_json(paths["analysis"]), atomic.read_json(paths["montecarlo"])
            rows.append({"agent": agent, "strength": float(strength), "n_states": r.get("n_states"),
                         "complete": r.get("complete"), "failure_fraction": r.get("failure_fraction"),
                         "lambda2": r.get("lambda2"), "mfpt_eigen": r.get("mfpt_eigen"),
                         "mfpt_exact_seeds": r.get("mfpt_exact_seeds"), "never_fail": r.get("never_fail"),
                         "mc_mean": mc.get("mean"), "mc_std": mc.get("std"), "mc_stderr": mc.get("stderr"),
                         "mc_censored": mc.get("censored"), "mc_lower_bound": mc.get("lower_bound")})
    df = pd.DataFrame(rows)
    return df, _markdown(df, "Robustness versus push strength",
                         "MFPT in apexes (hops). n/a MFPT with never_fail > 0: some states never fail under this "
                         "disturbance set (infinite MFPT). mc_lower_bound: some rollouts reached the cap (censored), "
                         "so the Monte Carlo mean is a lower bound.")


def baselines(spec: dict) -> tuple[pd.DataFrame, str]:
    """Every analysed agent (ARS best agents, SB3 baselines, external): return, Table I sizes, trajectory dim."""
    rows = []
    for agent, a in spec["agents"].items():
        meta, _ = atomic.load_npz(a["seeds"], "seeds", ())
        row = {"agent": agent, "eval_return": meta["eval_return"], "trajectory_dim": atomic.read_json(a["trajectory"]).get("trajectory_dim")}
        for box, path in a["analyses"].items():
            r = atomic.read_json(path)
            row[f"mesh_{box}"] = r["n_states"] if r["status"] == "ok" else None
        rows.append(row)
    df = pd.DataFrame(rows)
    return df, _markdown(df, "All agents through the same analysis", "Mesh sizes under the Table I profile.")


TABLES = {"mesh_sizes": mesh_sizes, "mesh_dims": mesh_dims, "robustness": robustness, "baselines": baselines}


def main(which: str, spec: dict, out_csv: str, out_md: str) -> None:
    if which not in TABLES:
        raise ValueError(f"unknown table {which!r}; one of {sorted(TABLES)}")
    df, md = TABLES[which](spec)
    with atomic.atomic_path(out_csv) as tmp:
        df.to_csv(tmp, index=False)
    atomic.write_text(out_md, md)
