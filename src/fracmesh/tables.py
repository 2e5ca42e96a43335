"""The paper's tables (and fracmesh's own), from cached analysis files: CSV + Markdown.

Each table gets a spec (built by the workflow) naming its input files; values
the paper reports stand beside ours.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from fracmesh import atomic, findings, mfpt_tables, robots, verdict
from fracmesh.dimension import fit_dimension
from fracmesh.robots import HOPPER, Robot

PAPER_MESH_SIZES = {  # Table I: mean mesh size over 10 seeds, 25 linear pushes
    "standard": {0.4: 64.9, 0.3: 129.0, 0.2: 289.2, 0.1: 2975.2},
    "standard_noise": {0.4: 40.7, 0.3: 73.3, 0.2: 231.6, 0.1: 2133.3},
    "fractal": {0.4: 26.0, 0.3: 41.8, 0.2: 67.7, 0.1: 684.4},
    "fractal_noise": {0.4: 15.1, 0.3: 24.6, 0.2: 45.1, 0.1: 297.2},
}
PAPER_MESH_DIMS = {"standard_noise": (1.38, 3.83), "fractal_noise": (1.16, 3.16)}  # Table II


def spec_robot(spec: dict) -> Robot:
    """The robot a table's spec is for (``spec['env']``; the Hopper when absent)."""
    return robots.get(spec.get("env", HOPPER.env_id))


def paper_values(spec: dict, table: dict) -> dict:
    """The paper's values of a table, for a spec of its robot (Hopper); none for any other robot (``spec['env']``)."""
    return table if spec_robot(spec) == HOPPER else {}


def _sig(x: Any, digits: int = 3) -> str:
    """``digits`` significant figures (0.027, 1.16, 2975): what a rounding to fixed decimals would lose."""
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}g}"


def _fmt(x: Any, digits: int = 1) -> str:
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "n/a"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{x:.{digits}f}"


DIGITS = {"lambda2": 4, "failure_fraction": 2,  # decimals where one is not enough (lambda2 of 0.9996 is not 1.0,
          "trajectory_dim": 2, "paper_trajectory_dim": 2, "reachable_dim": 2, "paper_reachable_dim": 2,  # 1.16, not 1.2
          "trajectory_dim_se": 3, "reachable_dim_se": 3}  # a standard error of 0.027, not 0.0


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


# Table I's comparisons: (label, column, regime a, regime b, paired). A fractal agent is fine-tuned from
# the standard agent of the same seed, so those pairs are tested seed by seed (Wilcoxon signed-rank);
# the noise comparisons are between separately trained agents (Mann-Whitney U). Each regime is in one
# fractal-reward comparison (p_fractal) and one training-noise comparison (p_noise).
COMPARISONS = [("standard vs fractal", "p_fractal", "standard", "fractal", True),
               ("standard noise vs fractal noise", "p_fractal", "standard_noise", "fractal_noise", True),
               ("standard vs standard noise", "p_noise", "standard", "standard_noise", False),
               ("fractal vs fractal noise", "p_noise", "fractal", "fractal_noise", False)]


def mann_whitney(a: list[float], b: list[float]) -> float | None:
    """Two-sided Mann-Whitney U p-value of two samples (None with fewer than 2 in either)."""
    from scipy.stats import mannwhitneyu

    if len(a) < 2 or len(b) < 2:
        return None
    return float(mannwhitneyu(a, b, alternative="two-sided").pvalue)


def wilcoxon(a: list[float], b: list[float]) -> float | None:
    """Two-sided Wilcoxon signed-rank p-value of paired samples (exact for small n; None with fewer than
    2 pairs, 1.0 when every pair is tied)."""
    from scipy.stats import wilcoxon as _w

    d = np.asarray(a, float) - np.asarray(b, float)
    if len(d) < 2:
        return None
    if not np.any(d):
        return 1.0
    return float(_w(a, b, alternative="two-sided", zero_method="wilcox").pvalue)


def holm(ps: list[float | None]) -> list[float | None]:
    """Holm's step-down adjusted p-values of one family (None entries stay None)."""
    idx = [i for i, p in enumerate(ps) if p is not None]
    order = sorted(idx, key=lambda i: ps[i])
    out: list[float | None] = [None] * len(ps)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(order) - rank) * ps[i]))
        out[i] = running
    return out


def geometric_mean_ci(v: list[float], draws: int = 2000, seed: int = 0) -> tuple[float, float, float] | None:
    """Geometric mean of positive values and its 95 % percentile-bootstrap interval (resampling seeds)."""
    if not v:
        return None
    logs = np.log(np.asarray(v, float))
    boot = np.random.default_rng(seed).choice(logs, size=(draws, len(logs))).mean(axis=1)
    lo, hi = np.quantile(boot, [0.025, 0.975])
    return float(np.exp(logs.mean())), float(np.exp(lo)), float(np.exp(hi))


def _seed_sizes(seeds: dict[str, dict[str, str]], box: Any) -> tuple[dict[str, int], int, int]:
    """Per-seed mesh sizes at ``box`` of the seeds that hop, and the counts of incomplete and non-hopping ones."""
    sizes, incomplete, no_hop = {}, 0, 0
    for seed, paths in seeds.items():
        r = atomic.read_json(paths[str(box)])
        if r["status"] != "ok":
            no_hop += 1
            continue
        incomplete += not r["complete"]
        sizes[str(seed)] = r["n_states"]
    return sizes, incomplete, no_hop


def mesh_sizes(spec: dict) -> tuple[pd.DataFrame, str]:
    """Table I: mesh size per regime and box: mean, std, n, per-seed values; Mann-Whitney U between regimes."""
    rows, per, paper = [], {}, paper_values(spec, PAPER_MESH_SIZES)
    spec = {**spec, "regimes": {r: spec["regimes"][r] for r in spec.get("order", spec["regimes"])}}
    for regime, seeds in spec["regimes"].items():
        for box in spec["boxes"]:
            sizes, incomplete, no_hop = _seed_sizes(seeds, box)
            per[regime, float(box)] = sizes
            v = list(sizes.values())
            g = geometric_mean_ci(v)
            rows.append({"regime": regime, "box": float(box), "mean": np.mean(v) if v else None,
                         "geo_mean": g[0] if g else None, "geo_lo": g[1] if g else None, "geo_hi": g[2] if g else None,
                         "std": np.std(v, ddof=1) if len(v) > 1 else None, "min": min(v) if v else None,
                         "max": max(v) if v else None, "seeds": len(v), "incomplete": incomplete,
                         "no_hop": no_hop, "paper": paper.get(regime, {}).get(float(box)),
                         "per_seed": " ".join(f"s{k}={n}" for k, n in sizes.items())})
    df = pd.DataFrame(rows)
    tests = []
    for label, col, ra, rb, paired in COMPARISONS:
        for b in spec["boxes"]:
            if (ra, float(b)) not in per or (rb, float(b)) not in per:
                continue
            a_, b_ = per[ra, float(b)], per[rb, float(b)]
            common = [k for k in a_ if k in b_]
            p = (wilcoxon([a_[k] for k in common], [b_[k] for k in common]) if paired
                 else mann_whitney(list(a_.values()), list(b_.values())))
            tests.append({"comparison": label, "column": col, "a": ra, "b": rb, "box": float(b), "paired": paired,
                          "n": len(common) if paired else f"{len(a_)}+{len(b_)}", "p_value": p})
    for t, h in zip(tests, holm([t["p_value"] for t in tests])):
        t["p_holm"] = h
    for col in ("p_fractal", "p_noise"):
        df[col] = [next((t["p_value"] for t in tests if t["column"] == col and r.regime in (t["a"], t["b"])
                         and t["box"] == r.box), None) for r in df.itertuples()]
        df[col + "_holm"] = [next((t["p_holm"] for t in tests if t["column"] == col and r.regime in (t["a"], t["b"])
                                   and t["box"] == r.box), None) for r in df.itertuples()]
    md = ["| Training | n | " + " | ".join(f"d = {b:g}: ours (paper)" for b in spec["boxes"]) + " |",
          "|---|---|" + "---|" * len(spec["boxes"])]
    for regime in spec["regimes"]:
        cells = []
        for b in spec["boxes"]:
            r = df[(df.regime == regime) & (df.box == float(b))].iloc[0]
            cell = (f"{_fmt(r['mean'])} ± {_fmt(r['std'])} ({_fmt(r['paper'])}); geo {_sig(r['geo_mean'])} "
                    f"[{_sig(r['geo_lo'])}, {_sig(r['geo_hi'])}]")
            if r["incomplete"]:
                cell += f" [{r['incomplete']} incomplete]"
            cells.append(cell)
        n = int(df[df.regime == regime].seeds.min())
        md.append(f"| {regime} | {n} | " + " | ".join(cells) + " |")
    md += ["", "Per seed (states):", "", "| Training | d | " + " | ".join(f"s{k}" for k in next(iter(spec["regimes"].values()))) + " |",
           "|---|---|" + "---|" * len(next(iter(spec["regimes"].values())))]
    for regime, seeds in spec["regimes"].items():
        for b in spec["boxes"]:
            sizes = per[regime, float(b)]
            md.append(f"| {regime} | {b:g} | " + " | ".join(str(sizes.get(str(k), "no hop")) for k in seeds) + " |")
    if tests:
        md += ["", f"Two-sided tests between regimes, p raw / Holm-adjusted over all {len(tests)} tests of this table "
               "(paired: Wilcoxon signed-rank, seed k's fractal agent against the standard agent it was fine-tuned from; "
               "unpaired: Mann-Whitney U):", "",
               "| comparison | test | " + " | ".join(f"d = {b:g}" for b in spec["boxes"]) + " |",
               "|---|---|" + "---|" * len(spec["boxes"])]
        for label, *_, paired in COMPARISONS:
            ts = [t for t in tests if t["comparison"] == label]
            if ts:
                md.append(f"| {label} | {'Wilcoxon (paired)' if paired else 'Mann-Whitney'} | " + " | ".join(
                    "n/a" if t["p_value"] is None else f"{t['p_value']:.3g} / {t['p_holm']:.3g}" for t in ts) + " |")
    if tests:
        md += ["", table_one_findings(df, tests)]
    text = ("# Table I: mesh sizes across seeds\n\nMean ± std (sample std, n - 1) over the n seeds whose policy "
            "hops, 25 linear pushes; the paper's value in parentheses; geo: the geometric mean with its 95 % "
            "bootstrap interval over seeds. An incomplete mesh (stopped by a size or time limit) counts with its "
            "size so far, a lower bound: in the tests too, which makes a test that it is the larger conservative.\n\n"
            + "\n".join(md) + "\n")
    return df, text


def _boxes(bs: list[float]) -> str:
    return ", ".join(f"{b:g}" for b in bs) or "none"


def table_one_findings(df: pd.DataFrame, tests: list[dict], alpha: float = 0.05) -> str:
    """Table I's comparative sentences, computed from its rows and tests (nothing written by hand):
    where each comparison's geometric means order, where ours lie against the paper's means, and
    which tests survive Holm's correction at ``alpha``."""
    geo = {(r.regime, r.box): r.geo_mean for r in df.itertuples() if r.geo_mean is not None and pd.notna(r.geo_mean)}
    boxes = sorted(df.box.unique(), reverse=True)
    out = []
    for label, _, ra, rb, _ in COMPARISONS:
        both = [b for b in boxes if (ra, b) in geo and (rb, b) in geo]
        if not both:
            continue
        lower = [b for b in both if geo[rb, b] < geo[ra, b]]
        out.append(f"- {label}: {rb.replace('_', ' ')}'s geometric mean is below {ra.replace('_', ' ')}'s at "
                   f"{len(lower)} of {len(both)} boxes" + (f" (not at {_boxes([b for b in both if b not in lower])})"
                                                          if 0 < len(lower) < len(both) else "") + ".")
    vs = df[df.paper.notna() & df["mean"].notna()]
    for regime in dict.fromkeys(vs.regime):
        g = vs[vs.regime == regime]
        below = g[g["mean"] < g.paper].box.tolist()
        above = g[g["mean"] >= g.paper].box.tolist()
        out.append(f"- {regime.replace('_', ' ')} against the paper's means: ours below at boxes {_boxes(below)}; "
                   f"at or above at {_boxes(above)}.")
    ps = [t for t in tests if t["p_holm"] is not None]
    if ps:
        best = min(ps, key=lambda t: t["p_value"])
        sig = [t for t in ps if t["p_holm"] < alpha]
        out.append(f"- Tests: the smallest p is {best['p_value']:.3g} ({best['comparison']}, box {best['box']:g}; "
                   f"{best['p_holm']:.3g} after Holm); {len(sig)} of {len(ps)} tests are significant at {alpha:g} "
                   "after Holm" + (": " + "; ".join(f"{t['comparison']} at {t['box']:g}" for t in sig) if sig else "")
                   + ".")
    return findings.block("Findings (computed from this table):\n\n" + "\n".join(out))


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
        paper = paper_values(spec, PAPER_MESH_DIMS).get(a.get("regime", ""), (None, None))
        rows.append({"agent": label, "trajectory_dim": traj.get("trajectory_dim"),
                     "trajectory_dim_se": traj.get("trajectory_dim_se"), "paper_trajectory_dim": paper[0],
                     "reachable_dim": dim, "reachable_dim_se": se, "meshes": n, "paper_reachable_dim": paper[1]})
    df = pd.DataFrame(rows)
    return df, _markdown(df, "Table II: mesh dimensions of the best agents",
                         "Trajectory dimension: D_m of one long undisturbed rollout's observations; reachable "
                         "dimension: least-squares slope of log mesh size on log(1/box) over the complete meshes. "
                         "_se: the standard error of each slope.")


def robustness(spec: dict) -> tuple[pd.DataFrame, str]:
    """Mesh, MFPT and Monte Carlo per agent and push strength."""
    robot, rows = spec_robot(spec), []
    for agent, per in spec["agents"].items():
        for strength, paths in sorted(per.items(), key=lambda kv: float(kv[0])):
            r, mc = atomic.read_json(paths["analysis"]), atomic.read_json(paths["montecarlo"])
            hops = r.get("status") == "ok"
            ok = hops and r.get("complete")
            rows.append({"agent": agent, "strength": float(strength), "n_states": r.get("n_states") if hops else None,
                         "complete": r.get("complete") if hops else None, "failure_fraction": r.get("failure_fraction"),
                         "lambda2": r.get("lambda2"),
                         "mfpt_exact_seeds": r.get("mfpt_exact_seeds") if ok else None,
                         "exact_lo": (r.get("mfpt_exact_ci") or [None, None])[0] if ok else None,
                         "exact_hi": (r.get("mfpt_exact_ci") or [None, None])[1] if ok else None,
                         "mfpt_eigen": r.get("mfpt_eigen") if ok else None,
                         "mfpt_exact [95 %]": mfpt_tables.mfpt_text(r.get("mfpt_exact_seeds"), r.get("mfpt_exact_ci"),
                                                                    r.get("never_fail")) if ok else "n/a",
                         "mfpt_eigen [95 %]": mfpt_tables.mfpt_text(r.get("mfpt_eigen"), r.get("mfpt_eigen_ci"),
                                                                    r.get("never_fail")) if ok else "n/a",
                         "never_fail": r.get("never_fail"),
                         "mc_mean": mc.get("mean"), "mc_std": mc.get("std"), "mc_stderr": mc.get("stderr"),
                         "mc_n": mc.get("n"), "mc_censored": mc.get("censored"),
                         "mc_lower_bound": mc.get("lower_bound"),
                         "verdict": mfpt_tables.flags({"false_safe": verdict.false_safe(r, mc),
                                                       "covers_mc": verdict.covers(r.get("mfpt_exact_ci"), mc) if ok else None,
                                                       "complete": r.get("complete", True) if hops else True})})
    df = pd.DataFrame(rows)
    first = failure_onset(df)
    onset = _markdown(first, "Robustness versus push strength",
                      "Where each agent starts to fail: the weakest push strength whose mesh has a failing transition, "
                      "and the weakest at which a Monte Carlo rollout fell (n/a: none up to the strongest tried; hops no: "
                      f"the agent {no_gait(robot)} at every strength, so it has neither).\n\n" + onset_findings(first, df))
    detail = _markdown(df.drop(columns=["mfpt_exact_seeds", "exact_lo", "exact_hi", "mfpt_eigen"]), "Per agent and strength",
                       f"MFPT in apexes ({robot.cycle}s). n_states and complete n/a: the agent {no_gait(robot)}, "
                       "so there is no mesh. ∞ with never_fail > 0: some states never fail under this "
                       "disturbance set; the interval's lower end (≥) is what the transition counts support. "
                       "[95 %]: posterior interval of the chain (see the MFPT validation table). mc_lower_bound: some "
                       "rollouts reached the cap (censored), so the Monte Carlo mean is a lower bound. verdict: "
                       "FALSE-SAFE where the mesh never fails while rollouts fall; interval misses MC where the "
                       "interval does not cover the Monte Carlo mean. This sweep meshes one coarse box: no "
                       "convergence check (see the MFPT convergence table).")
    return df, onset + "\n#" + detail


def onset_findings(onset: pd.DataFrame, df: pd.DataFrame) -> str:
    """The sweep's sentences, from its rows: the order in which the agents' rollouts first fall, and
    where a mesh says never while the rollouts fall (false-safe)."""
    falls = onset[onset.rollouts_fall_from.notna()].sort_values("rollouts_fall_from", kind="stable")
    never = onset[onset.hops & onset.rollouts_fall_from.isna()].agent.tolist()
    out = ["- Rollouts first fall at: " + ("; ".join(f"{r.agent} x{r.rollouts_fall_from:g}" for r in falls.itertuples())
                                            or "no strength tried") + "."]
    if never:
        out.append(f"- No rollout fell up to the strongest push tried: {', '.join(never)}.")
    fs = df[df.verdict.str.contains("FALSE-SAFE", na=False)] if "verdict" in df else df.iloc[:0]
    out.append("- FALSE-SAFE (the mesh never fails, rollouts fall): "
               + ("; ".join(f"{r.agent} x{r.strength:g}" for r in fs.itertuples()) or "none") + ".")
    return findings.block("Findings (computed from this table):\n\n" + "\n".join(out))


def failure_onset(df: pd.DataFrame) -> pd.DataFrame:
    """Per agent: the weakest strength with a failing mesh transition, and with a Monte Carlo rollout that fell."""
    rows = []
    for agent, g in df.groupby("agent", sort=False):
        g = g.sort_values("strength")
        mesh_fails = g[g.failure_fraction.fillna(0) > 0].strength
        mc = g[g.mc_mean.notna()]
        mc_fails = mc[mc.mc_censored < mc.mc_n].strength
        rows.append({"agent": agent, "hops": bool(g.n_states.notna().any()),
                     "mesh_fails_from": mesh_fails.min() if len(mesh_fails) else None,
                     "rollouts_fall_from": mc_fails.min() if len(mc_fails) else None,
                     "strongest_tried": g.strength.max()})
    return pd.DataFrame(rows)


def algorithm_of(path: str, robot: Robot = HOPPER) -> str:
    """The algorithm behind an agent file: "ARS (linear)" for a fracmesh .npz, else what the SB3 zip says."""
    if path.endswith(".npz"):
        return "ARS (linear)"
    from fracmesh import sb3_files

    return sb3_files.read_model_file(path, robot.obs_dim, robot.act_dim).algo


def baselines(spec: dict) -> tuple[pd.DataFrame, str]:
    """Every analysed agent (ARS best agents, SB3 baselines, external): where it came from, its algorithm,
    return, whether it hops, Table I sizes, trajectory dim."""
    robot, rows = spec_robot(spec), []
    for agent, a in spec["agents"].items():
        meta, _ = atomic.load_npz(a["seeds"], "seeds", ())
        row = {"agent": agent, "source": a["source"], "algorithm": algorithm_of(a["policy"], robot),
               "eval_return": meta["eval_return"],
               "gait": robot.moves if meta["status"] == "ok" else f"no steady {robot.cycle}",
               "trajectory_dim": atomic.read_json(a["trajectory"]).get("trajectory_dim")}
        for box, path in a["analyses"].items():
            r = atomic.read_json(path)
            row[f"mesh_{box}"] = mesh_cell(r)
        rows.append(row)
    df = pd.DataFrame(rows)
    return df, _markdown(df, "All agents through the same analysis",
                         f"Mesh sizes under the Table I profile (n/a: the agent {no_gait(robot)}, so there "
                         "are no apex states to mesh; >= n: the mesh stopped at a size or time limit, incomplete, so n "
                         "is a lower bound). eval_return: 10 noiseless episodes.")


def no_gait(robot) -> str:
    """Why an agent has no apex states, in words: the step map finds no apex (a fall, or no flight phase)."""
    return f"has no steady {robot.cycle} (it falls, or moves without a flight phase)"


def mesh_cell(r: dict) -> str:
    """A mesh size for a table cell: "n/a" without a mesh, ">= n" for an incomplete one."""
    if r["status"] != "ok":
        return "n/a"
    return str(r["n_states"]) if r["complete"] else f">= {r['n_states']}"


TABLES = {"mesh_sizes": mesh_sizes, "mesh_dims": mesh_dims, "robustness": robustness, "baselines": baselines,
          "mfpt_validation": mfpt_tables.validation, "mfpt_decomposition": mfpt_tables.decomposition,
          "convergence": mfpt_tables.convergence}


CSV_FLOAT = "%.10g"  # 10 significant digits: an eigen solve's last bits vary with the BLAS thread count


def main(which: str, spec: dict, out_csv: str, out_md: str) -> None:
    if which not in TABLES:
        raise ValueError(f"unknown table {which!r}; one of {sorted(TABLES)}")
    df, md = TABLES[which](spec)
    with atomic.atomic_path(out_csv) as tmp:
        df.to_csv(tmp, index=False, float_format=CSV_FLOAT)
    atomic.write_text(out_md, md)
