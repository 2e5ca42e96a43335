"""The paper's tables (and fracmesh's own), from cached analysis files: CSV + Markdown.

Each table gets a spec (built by the workflow) naming its input files; values
the paper reports stand beside ours.
"""

from __future__ import annotations

import math
import re
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import fisher_exact

from fracmesh import atomic, capped_findings, findings, high_res, mfpt_tables, robots, selection, stats, verdict
from fracmesh.dimension import fit_dimension
from fracmesh.montecarlo import fall_rate, resolution
from fracmesh.robots import HOPPER, Robot

PAPER_MESH_SIZES = {  # Table I: mean mesh size over 10 seeds, 25 linear pushes
    "standard": {0.4: 64.9, 0.3: 129.0, 0.2: 289.2, 0.1: 2975.2},
    "standard_noise": {0.4: 40.7, 0.3: 73.3, 0.2: 231.6, 0.1: 2133.3},
    "fractal": {0.4: 26.0, 0.3: 41.8, 0.2: 67.7, 0.1: 684.4},
    "fractal_noise": {0.4: 15.1, 0.3: 24.6, 0.2: 45.1, 0.1: 297.2},
}
# Table II (trajectory, reachable dimension) as printed: its decimals are its rounding (a float's "1.2" from "1.20" is not)
PAPER_MESH_DIMS = {"standard_noise": ("1.38", "3.83"), "fractal_noise": ("1.16", "3.16")}


def paper_values(spec: dict, table: dict) -> dict:
    """The paper's values of a table, for a spec of its robot (Hopper); none for any other robot (``spec['env']``)."""
    return table if robots.of_spec(spec) == HOPPER else {}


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
          "trajectory_dim": 2, "reachable_dim": 2,  # 1.16, not 1.2 (the paper's values are its printed strings)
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


# Table I's comparisons: (label, regime a, regime b, paired), those whose regimes the table has. A
# fine-tuned agent (fractal, or the *_long control of as many plain-reward epochs) starts from the
# standard agent of the same seed, so pairs that share that start are tested seed by seed (Wilcoxon
# signed-rank); the noise comparisons are between separately trained agents (Mann-Whitney U).
COMPARISONS = [("standard vs fractal", "standard", "fractal", True),
               ("standard noise vs fractal noise", "standard_noise", "fractal_noise", True),
               ("standard vs standard noise", "standard", "standard_noise", False),
               ("fractal vs fractal noise", "fractal", "fractal_noise", False),
               ("standard long vs fractal", "standard_long", "fractal", True),
               ("standard noise long vs fractal noise", "standard_noise_long", "fractal_noise", True),
               ("standard vs standard long", "standard", "standard_long", True),
               ("standard noise vs standard noise long", "standard_noise", "standard_noise_long", True)]


def p_column(a: str, b: str) -> str:
    """Table I's CSV column of the test between regimes a and b (filled on both regimes' rows)."""
    return f"p_{a}_vs_{b}"


def _seed_sizes(seeds: dict[str, dict[str, str]], box: Any) -> tuple[dict[str, int], list[str], int]:
    """Per-seed mesh sizes at ``box`` of the seeds that hop, the seeds whose mesh is incomplete, and the
    count of non-hopping ones."""
    sizes, incomplete, no_hop = {}, [], 0
    for seed, paths in seeds.items():
        r = atomic.read_json(paths[str(box)])
        if r["status"] != "ok":
            no_hop += 1
            continue
        if not r["complete"]:
            incomplete.append(str(seed))
        sizes[str(seed)] = r["n_states"]
    return sizes, incomplete, no_hop


def table_one_stats(regimes: dict, boxes: list, paper: dict) -> tuple[pd.DataFrame, list[dict], dict]:
    """Table I's rows (regime x box: mean, std, geometric mean with its t interval on logs, per-seed sizes),
    its tests (COMPARISONS x box, Holm over all of them) and the per-seed sizes {(regime, box): {seed: n}}."""
    rows, per, capped = [], {}, {}
    for regime, seeds in regimes.items():
        for box in boxes:
            sizes, incomplete, no_hop = _seed_sizes(seeds, box)
            per[regime, float(box)], capped[regime, float(box)] = sizes, set(incomplete)
            v = list(sizes.values())
            g = stats.geometric_mean_ci(v)
            rows.append({"regime": regime, "box": float(box), "mean": np.mean(v) if v else None,
                         "geo_mean": g[0] if g else None, "geo_lo": g[1] if g else None, "geo_hi": g[2] if g else None,
                         "std": np.std(v, ddof=1) if len(v) > 1 else None, "min": min(v) if v else None,
                         "max": max(v) if v else None, "seeds": len(v), "incomplete": len(incomplete),
                         "incomplete_seeds": " ".join(incomplete),
                         "no_hop": no_hop, "paper": paper.get(regime, {}).get(float(box)),
                         "per_seed": " ".join(f"s{k}={n}" for k, n in sizes.items())})
    df = pd.DataFrame(rows)
    tests = []
    for label, ra, rb, paired in COMPARISONS:
        for b in boxes:
            if (ra, float(b)) not in per or (rb, float(b)) not in per:
                continue
            a_, b_ = per[ra, float(b)], per[rb, float(b)]
            ca, cb = capped[ra, float(b)], capped[rb, float(b)]
            common = [k for k in a_ if k in b_]
            bounds = bool(({k for k in common} if paired else set(a_) | set(b_)) & (ca | cb))
            if paired:
                p = (stats.wilcoxon_censored([a_[k] for k in common], [b_[k] for k in common], [k in ca for k in common],
                                             [k in cb for k in common]) if bounds
                     else stats.wilcoxon([a_[k] for k in common], [b_[k] for k in common]))
            else:
                p = (stats.gehan(list(a_.values()), list(b_.values()), [k in ca for k in a_], [k in cb for k in b_])
                     if bounds else stats.mann_whitney(list(a_.values()), list(b_.values())))
            tests.append({"comparison": label, "a": ra, "b": rb, "box": float(b), "paired": paired,
                          "n": len(common) if paired else f"{len(a_)}+{len(b_)}", "p_value": p, "bounds": bounds})
    for t, h in zip(tests, stats.holm([t["p_value"] for t in tests])):
        t["p_holm"] = h
    for label, ra, rb, _ in COMPARISONS:
        ts = {t["box"]: t for t in tests if t["comparison"] == label}
        if ts:
            for key, suffix in (("p_value", ""), ("p_holm", "_holm")):
                df[p_column(ra, rb) + suffix] = [ts[r.box][key] if r.regime in (ra, rb) and r.box in ts else None
                                                 for r in df.itertuples()]
    return df, tests, per


def mesh_sizes(spec: dict) -> tuple[pd.DataFrame, str]:
    """Table I: mesh size per regime and box: mean, std, n, per-seed values; paired and unpaired tests
    between regimes. With ``per_agent`` (the table is in the pooled scale, ``pool`` its scale file, and these
    are the same agents' analyses in each one's own scale): what the common scale changes."""
    paper = paper_values(spec, PAPER_MESH_SIZES)
    spec = {**spec, "regimes": {r: spec["regimes"][r] for r in spec.get("order", spec["regimes"])}}
    df, tests, per = table_one_stats(spec["regimes"], spec["boxes"], paper)
    returns = final_returns(spec["returns"]) if spec.get("returns") else None
    md = ["| Training | n | " + " | ".join(f"d = {b:g}: ours (paper)" for b in spec["boxes"]) + " |",
          "|---|---|" + "---|" * len(spec["boxes"])]
    for regime in spec["regimes"]:
        cells = []
        for b in spec["boxes"]:
            r = df[(df.regime == regime) & (df.box == float(b))].iloc[0]
            if r["incomplete"]:  # some sizes are lower bounds: so are both means, and no spread of them bounds anything
                cell = (f"≥ {_fmt(r['mean'])} ({_fmt(r['paper'])}); geo ≥ {_sig(r['geo_mean'])} "
                        f"[{r['incomplete']} of {int(r['seeds'])} capped]")
            else:
                cell = (f"{_fmt(r['mean'])} ± {_fmt(r['std'])} ({_fmt(r['paper'])}); geo {_sig(r['geo_mean'])}"
                        + (f" [{_sig(r['geo_lo'])}, {_sig(r['geo_hi'])}]" if pd.notna(r["geo_lo"]) else ""))
            cells.append(cell)
        n = int(df[df.regime == regime].seeds.min())
        md.append(f"| {regime} | {n} | " + " | ".join(cells) + " |")
    all_seeds = list(dict.fromkeys(str(k) for seeds in spec["regimes"].values() for k in seeds))
    md += ["", "Per seed (states; -: the regime has no agent of that seed yet"
           + ("; return: the trained agent's evaluation return, the mean of its last epoch's "
              + (f"{spec['eval_episodes']} " if "eval_episodes" in spec else "") + "evaluation episodes" if returns else "")
           + "):", "",
           "| Training | d | " + " | ".join(f"s{k}" for k in all_seeds) + " |", "|---|---|" + "---|" * len(all_seeds)]
    for regime, seeds in spec["regimes"].items():
        for b in spec["boxes"]:
            sizes = per[regime, float(b)]
            bound = set(str(df[(df.regime == regime) & (df.box == float(b))].iloc[0].incomplete_seeds).split())
            md.append(f"| {regime} | {b:g} | " + " | ".join(
                ("-" if k not in map(str, seeds) else "no hop" if k not in sizes
                 else f"≥ {sizes[k]}" if k in bound else str(sizes[k])) for k in all_seeds) + " |")
        if returns and regime in returns:
            md.append(f"| {regime} | return | " + " | ".join(
                f"{returns[regime][k]:.0f}" if k in returns[regime] else "-" for k in all_seeds) + " |")
    if tests:
        n_tests = sum(t["p_value"] is not None for t in tests)
        md += ["", f"Two-sided tests between regimes, p raw / Holm-adjusted over the {n_tests} tests of this table "
               "that have a p (n/a: fewer than 2 seeds to compare) "
               "(paired: Wilcoxon signed-rank over the seeds both regimes have, where both agents of seed k start "
               "from seed k's standard agent or one is fine-tuned from the other; unpaired: Mann-Whitney U; ‡: the "
               "samples hold capped meshes, lower bounds: a pair whose order they leave unknown, both capped or the "
               "capped one the smaller, is a tie in the paired test, dropped as it drops ties (so fewer pairs count, "
               "and the smallest p the pairs allow rises), and scores 0 in the unpaired one, Gehan's generalised "
               "Wilcoxon with its exact permutation p; the unpaired tests without ‡ are scipy's Mann-Whitney, exact "
               "for small samples without ties, else its normal approximation):", "",
               "| comparison | test | " + " | ".join(f"d = {b:g}" for b in spec["boxes"]) + " |",
               "|---|---|" + "---|" * len(spec["boxes"])]
        for label, *_, paired in COMPARISONS:
            ts = [t for t in tests if t["comparison"] == label]
            if ts:
                md.append(f"| {label} | {'Wilcoxon (paired)' if paired else 'Mann-Whitney'} | " + " | ".join(
                    "n/a" if t["p_value"] is None else f"{t['p_value']:.3g} / {t['p_holm']:.3g}"
                    + (" ‡" if t.get("bounds") else "") for t in ts) + " |")
    if tests:
        md += ["", table_one_findings(df, tests, per=per, returns=returns, against_paper=not spec.get("per_agent"))]
    title = "Table I: mesh sizes across seeds"
    if spec.get("per_agent"):
        df0, tests0, per0 = table_one_stats(spec["per_agent"], spec["boxes"], paper)
        best = {"regimes": (spec["per_agent"], spec["regimes"]), "choice": spec["best"]} if spec.get("best") else None
        md += ["", scale_change_findings(df0, tests0, df, tests, pers=(per0, per), best=best)]
        pool = atomic.read_json(spec["pool"]) if spec.get("pool") else {}
        regimes = ", ".join(dict.fromkeys(a.rsplit("_s", 1)[0] for a in pool.get("agents", [])))
        title = (f"Table I in one scale: every agent boxed in the pooled statistics of the {len(pool.get('agents', []))} "
                 f"agents of {regimes} (fracmesh.scales)\n\nPooled σ per observation dimension: "
                 + ", ".join(_sig(x) for x in pool.get("sigma", [])) + ". The paper's values are in each agent's own "
                 "scale, as ours in the per-agent Table I.")
    text = (f"# {title}\n\nMean ± std (sample std, n - 1) over the n seeds whose policy "
            "hops, 25 linear pushes; the paper's value in parentheses; geo: the geometric mean with its 95 % "
            "interval over seeds (the Student-t interval of the logs, exponentiated; a percentile bootstrap of so few "
            "seeds under-covers). An incomplete mesh (stopped by a size or time limit) counts with its "
            "size so far, a lower bound (≥ n per seed; the rank tests between regimes treat it as one, ‡ below; the "
            "Spearman correlation with return counts it at its size so far). "
            "≥ [k of n capped]: k of the seeds' meshes are such bounds, so both means are lower bounds, shown without "
            "a std or interval (a spread of bounds bounds nothing).\n\n"
            + "\n".join(md) + "\n")
    return df, text


def _below(gb: float, ga: float) -> bool | None:
    """Whether ``gb`` is below ``ga``; None where they are equal (a tie is no order)."""
    return None if math.isclose(gb, ga, rel_tol=1e-9) else gb < ga


def _orders(df: pd.DataFrame, per: dict | None = None) -> dict[tuple[str, float], bool | None]:
    """{(comparison, box): whether regime b's geometric mean is below regime a's (None: equal)} of a Table I. With
    ``per`` ({(regime, box): {seed: n}}), a paired comparison's means are over the seeds both regimes have."""
    geo = {(r.regime, r.box): r.geo_mean for r in df.itertuples() if r.geo_mean is not None and pd.notna(r.geo_mean)}
    out = {}
    for label, ra, rb, paired in COMPARISONS:
        for b in sorted(df.box.unique(), reverse=True):
            if (ra, b) not in geo or (rb, b) not in geo:
                continue
            if paired and per is not None:
                common = [k for k in per[ra, b] if k in per[rb, b]]
                if not common:
                    continue
                ga, gb = (float(np.exp(np.mean(np.log([per[r, b][k] for k in common])))) for r in (ra, rb))
                out[label, b] = _below(gb, ga)
            else:
                out[label, b] = _below(geo[rb, b], geo[ra, b])
    return out


def _common_seeds(per: dict, ra: str, rb: str) -> list[str]:
    """The seeds two regimes of a Table I both have (at any box)."""
    a = {k for (r, _), v in per.items() if r == ra for k in v}
    return sorted({k for (r, _), v in per.items() if r == rb for k in v} & a, key=str)


def scale_change_findings(own: pd.DataFrame, own_tests: list[dict], pooled: pd.DataFrame, pooled_tests: list[dict],
                          alpha: float = 0.05, pers: tuple[dict, dict] | None = None, best: dict | None = None) -> str:
    """What boxing every agent in one scale changes: per comparison, at how many boxes the second regime's
    geometric mean is below the first's in each agent's own scale and in the pooled one, which tests
    survive Holm in each (computed from the two tables), and (``best``: {"regimes": (own, pooled) analyses,
    "choice": the spec's ``best``}) where the pooled scale picks another best seed (``smallest_seed_change``)."""
    a, b = _orders(own, pers[0] if pers else None), _orders(pooled, pers[1] if pers else None)
    out, changed, flipped = [], [], set()
    for label, *_ in COMPARISONS:
        keys = [k for k in a if k[0] == label and k in b]
        if not keys:
            continue
        na, nb = sum(a[k] is True for k in keys), sum(b[k] is True for k in keys)
        flips = [k[1] for k in keys if None not in (a[k], b[k]) and a[k] != b[k]]
        moved = [k[1] for k in keys if a[k] != b[k]]  # the flips, and an order to or from a tie
        if moved:
            changed.append(label)
            flipped |= {(label, x) for x in flips}  # a strict flip, not a move to or from a tie
        ties = [f"{_boxes([k[1] for k in keys if o[k] is None])} in the {name}" for o, name in
                ((a, "own scales"), (b, "pooled scale")) if any(o[k] is None for k in keys)]
        out.append(f"- {label}: the second's geometric mean is below at {na} of {len(keys)} boxes in each agent's "
                   f"own scale, {nb} of {len(keys)} in the pooled scale"
                   + (f" (the order flips at {_boxes(flips)})" if flips else "")
                   + (f"; the two are equal at {' and '.join(ties)}" if ties else "") + ".")
    sig = [{(t["comparison"], t["box"]) for t in ts if t["p_holm"] is not None and t["p_holm"] < alpha}
           for ts in (own_tests, pooled_tests)]
    out.append(f"- Tests significant at {alpha:g} after Holm: {len(sig[0])} in the own scales, {len(sig[1])} in the "
               "pooled scale" + (f" (only pooled: {'; '.join(f'{c} at {x:g}' for c, x in sorted(sig[1] - sig[0]))})"
                                 if sig[1] - sig[0] else "")
               + (f" (only own: {'; '.join(f'{c} at {x:g}' for c, x in sorted(sig[0] - sig[1]))})"
                  if sig[0] - sig[1] else "") + _joint_holm(own_tests + pooled_tests, alpha) + ".")
    verdict = ("The common scale changes the order of " + ", ".join(changed) + "." if changed
               else "The common scale changes no comparison's order at any box.")
    at_flips = [t for ts in (own_tests, pooled_tests) for t in ts if (t["comparison"], t["box"]) in flipped
                and t["p_value"] is not None and t["p_holm"] is not None]
    if at_flips and not any(t["p_holm"] < alpha for t in at_flips):
        ps = sorted({float(f"{t['p_value']:.2g}") for t in at_flips})
        verdict += (f" At the boxes where it flips no test is significant at {alpha:g} after Holm in either scale (raw p "
                    + "–".join(f"{p:g}" for p in sorted({ps[0], ps[-1]})) + "): neither order was established, so the flip is between two orders the "
                    "data cannot tell apart.")
    if best:
        out += smallest_seed_change(*best["regimes"], best["choice"])
    return findings.block("What the common scale changes (computed from both tables):\n\n" + verdict + "\n\n"
                          + "\n".join(out))


def _joint_holm(tests: list[dict], alpha: float) -> str:
    """Holm over both scales' tests as one family (both tables ask the same questions, so a reader who takes the
    better of the two has tested twice): how many pass ``alpha`` and the smallest adjusted p."""
    adj = [p for p in stats.holm([t["p_value"] for t in tests]) if p is not None]
    if not adj:
        return ""
    return (f"; with Holm over both scales' {len(adj)} tests as one family (the same questions asked in two scales): "
            f"{sum(p < alpha for p in adj)}, the smallest adjusted p {min(adj):.2g}")


def smallest_seed_change(own: dict, pooled: dict, best: dict) -> list[str]:
    """Per regime that has a best agent (``best['regimes']``), the seed ``fracmesh.selection`` picks at ``best['box']``
    in each agent's own scale (``own``: regime -> seed -> box -> analysis path) and in the pooled one (``pooled``),
    and where the pooled scale picks another."""
    box = str(best["box"])

    def pick(regimes, r):
        return selection.best_of({s: atomic.read_json(paths[box]) for s, paths in regimes[r].items()})

    regimes = [r for r in best["regimes"] if r in own and r in pooled and own[r]]
    if not regimes:
        return []
    picks = {r: (pick(own, r), pick(pooled, r)) for r in regimes}
    moved = [f"{r.replace('_', ' ')} s{a} → s{b}" for r, (a, b) in picks.items() if a != b]
    return [f"- The smallest mesh at box {best['box']:g}, by which a regime's best agent is chosen (in each agent's own "
            f"scale): another seed's in the pooled scale in {len(moved)} of {findings.count(len(regimes), 'regime')}"
            + (f" ({'; '.join(moved)}): the best agents' analyses (Table II's, the MFPT validation, the sweep) would "
               "describe other agents in the common scale." if moved else ".")]


def _boxes(bs: list[float]) -> str:
    return ", ".join(f"{b:g}" for b in bs) or "none"


def final_returns(metrics: dict[str, dict[str, str]]) -> dict[str, dict[str, float]]:
    """{regime: {seed: evaluation return of the trained agent}}: the last epoch's ``eval_return`` of each
    ARS run's metrics.csv (the mean of that epoch's evaluation episodes, ``ars.hyper.eval_episodes``)."""
    return {r: {str(k): float(pd.read_csv(p)["eval_return"].iloc[-1]) for k, p in seeds.items()}
            for r, seeds in metrics.items()}


def return_findings(per: dict, returns: dict[str, dict[str, float]], box: float,
                    capped: dict | None = None) -> list[str]:
    """Sentences on evaluation return against mesh size at ``box`` (per: {(regime, box): {seed: n}}):
    Spearman's rho over every agent that has both, and where each regime's smallest-mesh seed ranks by return."""
    at_box = {r: sizes for (r, b), sizes in per.items() if b == box and r in returns}
    by_regime = {r: [(n, returns[r][k]) for k, n in sizes.items() if k in returns[r]] for r, sizes in at_box.items()}
    pairs = [x for v in by_regime.values() for x in v]
    out = []
    if len(pairs) >= 3:
        rho, p, _ = stats.spearman(*zip(*pairs))
        within = [f"{r.replace('_', ' ')} {rr:.2f} (p = {pp:.2g})" for r, v in by_regime.items()
                  if len(v) >= 3 and len({n for n, _ in v}) > 1 for rr, pp, _ in [stats.spearman(*zip(*v))]]
        exact = all(len(v) <= stats.EXACT_SPEARMAN_MAX_N for v in by_regime.values())
        out.append(f"- Evaluation return against mesh size at box {box:g} over the {len(pairs)} agents: Spearman "
                   f"rho = {rho:.2f} (p = {p:.2g}): " + ("no monotone relation detected at 0.05" if p >= 0.05 else
                                                          ("larger meshes go with higher returns" if rho > 0
                                                           else "smaller meshes go with higher returns"))
                   + " (agents of one seed share a start, so they are not independent; capped meshes count with "
                   "their size so far)" + (f"; within each regime: rho = {', '.join(within)}"
                                            + (" (exact permutation p)" if exact else "") if within else "") + ".")
    ranks = []
    for r, sizes in at_box.items():
        if len(sizes) < 2:
            continue
        k, nxt = sorted(sizes, key=lambda s: (sizes[s], s))[:2]
        order = sorted((s for s in sizes if s in returns[r]), key=lambda s: -returns[r][s])
        bound = "≥ " if nxt in (capped or {}).get((r, box), set()) else ""  # a capped runner-up: its size a bound
        margin = f"×{bound}{sizes[nxt] / sizes[k]:.2f}" if sizes[k] else "n/a"
        if k in order:
            ranks.append(f"{r.replace('_', ' ')} s{k} ({sizes[k]:g} states, the next s{nxt} {bound}{sizes[nxt]:g}: "
                         f"{margin}; return {returns[r][k]:.0f}, {order.index(k) + 1} of {len(order)})")
    if ranks:
        out.append(f"- Each regime's smallest mesh at box {box:g}, the runner-up's and how much larger it is (the best "
                   "agents, chosen so in each agent's own scale, are near ties where the margin is a few states, not "
                   "typical agents), its seed's return and rank by return (1: highest): " + "; ".join(ranks) + ".")
    return out


def table_one_findings(df: pd.DataFrame, tests: list[dict], alpha: float = 0.05, per: dict | None = None,
                       returns: dict[str, dict[str, float]] | None = None, against_paper: bool = True) -> str:
    """Table I's comparative sentences, computed from its rows and tests (nothing written by hand):
    where each comparison's geometric means order, where ours lie against the paper's means, which
    tests survive Holm's correction at ``alpha``, and (with ``returns``) how return goes with mesh size.
    ``against_paper`` False (a table in other units than the paper's): no sentence against its means."""
    orders, out = _orders(df, per), []
    capped = {(r.regime, r.box): set(str(r.incomplete_seeds).split()) for r in df.itertuples()}
    for label, ra, rb, paired in COMPARISONS:
        both = [b for (c, b) in orders if c == label]
        if not both:
            continue
        lower = [b for b in both if orders[label, b]]
        tied = [b for b in both if orders[label, b] is None]
        common = _common_seeds(per, ra, rb) if paired and per is not None else None

        def counted(regime: str, b: float) -> set[str]:  # the capped seeds that regime's compared mean counts
            c = capped.get((regime, b), set())
            return c & set(common) if common is not None else c

        # where the smaller geometric mean counts capped meshes (lower bounds), the order may be the other way
        unsure = [b for b in both if orders[label, b] is not None and counted(rb if orders[label, b] else ra, b)]
        n_a, n_b = (int(df[(df.regime == r)].seeds.max()) for r in (ra, rb))
        over = (f" (paired: over the {len(common)} seed{'s' if len(common) != 1 else ''} both have, "
                f"{', '.join('s' + k for k in common)})" if common is not None and n_a != n_b else "")
        out.append(f"- {label}{over}: {rb.replace('_', ' ')}'s geometric mean is below {ra.replace('_', ' ')}'s at "
                   f"{len(lower)} of {len(both)} boxes" + (f" (not at {_boxes([b for b in both if b not in lower + tied])})"
                                                          if 0 < len(lower) < len(both) - len(tied) else "")
                   + (f"; the two are equal at {_boxes(tied)}" if tied else "")
                   + (f"; at {_boxes(unsure)} the smaller one counts capped meshes, so that order is a bound only"
                      if unsure else "") + ".")
    vs = df[df.paper.notna() & df["mean"].notna()] if against_paper else df.iloc[:0]
    for regime in dict.fromkeys(vs.regime):
        g = vs[vs.regime == regime]
        # a mean over capped meshes is a lower bound: above the paper's it is above, below it says nothing
        capped = g[(g["mean"] < g.paper) & (g.incomplete > 0)].box.tolist()
        below = g[(g["mean"] < g.paper) & (g.incomplete == 0)].box.tolist()
        above = g[g["mean"] >= g.paper].box.tolist()
        # how sure: the paper's mean outside our mean's 95 % t interval over seeds (mean ± t s / sqrt n)
        h = g.apply(lambda r: stats.t_ppf(r.seeds) * r["std"] / np.sqrt(r.seeds) if r.seeds > 1 else np.nan, axis=1)
        free = g.incomplete == 0  # a spread of lower bounds bounds nothing: no interval where a mesh is capped
        outside = g[((g.paper < g["mean"] - h) | (g.paper > g["mean"] + h)) & free]
        none = g[~free].box.tolist()
        out.append(f"- {regime.replace('_', ' ')} against the paper's means: ours below at boxes {_boxes(below)}; "
                   f"at or above at {_boxes(above)}"
                   + (f"; undetermined at {_boxes(capped)} (our mean there counts capped meshes, a lower bound "
                      "below the paper's)" if capped else "")
                   + f"; the paper's mean lies outside our mean's 95 % t interval at {_boxes(outside.box.tolist())}"
                   + (f" of {int(free.sum())} boxes" if free.sum() > 1 else "")
                   + (f" (none at {_boxes(none)}, where some meshes are capped)" if none else "") + ".")
        negative = g[(g["mean"] - h < 0) & free].box.tolist()
        if negative:
            out.append(f"  - {regime.replace('_', ' ')}: that interval (mean ± t s / √n, not in the table) reaches below 0 "
                       f"at {_boxes(negative)}: a symmetric interval on sizes this skewed is an order, not a test.")
    if len(vs):
        out.append("- The paper's means are over its 10 seeds, its meshes built with pushes along z (its code's sine / "
                   "cosine swap: report/differences.md), ours along x as its text says: the comparison is with the "
                   "paper's text, not a rerun of its numbers.")
    ps = [t for t in tests if t["p_holm"] is not None]
    if ps:
        best = min(ps, key=lambda t: t["p_value"])
        sig = [t for t in ps if t["p_holm"] < alpha]
        out.append(f"- Tests: the smallest p is {best['p_value']:.3g} ({best['comparison']}, box {best['box']:g}; "
                   f"{best['p_holm']:.3g} after Holm); {len(sig)} of {len(ps)} tests are significant at {alpha:g} "
                   "after Holm" + (": " + "; ".join(f"{t['comparison']} at {t['box']:g}" for t in sig) if sig else "")
                   + ".")
    floor = [t for t in ps if t["paired"] and stats.at_wilcoxon_floor(t["p_value"], t["n"])]
    for label in dict.fromkeys(t["comparison"] for t in floor):
        ts = [t for t in floor if t["comparison"] == label]
        n, p_min = ts[0]["n"], stats.wilcoxon_floor(ts[0]["n"])
        out.append(f"- {label}: every seed's pair differs in the same direction at box{'es' if len(ts) > 1 else ''} {_boxes([t['box'] for t in ts])}, "
                   f"the smallest p that {n} pairs allow ({p_min:.3g})"
                   + (f": no paired test of {n} seeds can pass {alpha:g}" if p_min >= alpha else "") + ".")
    if returns and per is not None:
        out += return_findings(per, returns, float(df.box.min()), capped)
    return findings.block("Findings (computed from this table):\n\n" + "\n".join(out))


def fitted_meshes(analyses: dict[str, str]) -> tuple[list[float], list[int], list[str]]:
    """The meshes a reachable dimension is fitted on, coarse to fine: (boxes, sizes) of the complete meshes of more
    than one state, and the boxes left out, each with why (an incomplete mesh is a lower bound, a single-state one
    the floor; or the agent does not hop)."""
    boxes, sizes, left = [], [], []
    for box, path in sorted(analyses.items(), key=lambda kv: -float(kv[0])):
        r = atomic.read_json(path)
        why = ("no hop" if r["status"] != "ok" else "incomplete" if not r["complete"]
               else f"{r['n_states']} state" if r["n_states"] <= 1 else None)
        if why:
            left.append(f"{float(box):g} ({why})")
        else:
            boxes.append(float(box))
            sizes.append(r["n_states"])
    return boxes, sizes, left


def reachable_fit(analyses: dict[str, str]):
    """The least-squares fit (``dimension.DimensionFit``) of size against box over ``fitted_meshes``, None with
    fewer than two boxes; and the boxes left out, each with why."""
    boxes, sizes, left = fitted_meshes(analyses)
    return (fit_dimension(np.array(boxes), np.array(sizes)) if len(set(boxes)) >= 2 else None), len(boxes), left


def reachable_dimension(analyses: dict[str, str]) -> tuple[float | None, float | None, int, list[str]]:
    """Box-counting dimension of the reachable meshes (``reachable_fit``): its value, standard error, the meshes
    fitted, and the boxes left out, each with why."""
    fit, n, left = reachable_fit(analyses)
    return (fit.dimension, fit.stderr, n, left) if fit else (None, None, n, left)


def mesh_dims(spec: dict) -> tuple[pd.DataFrame, str]:
    """Table II: trajectory mesh dimension and reachable mesh dimension of the best agents, and (with
    ``per_seed``: regime -> seed -> {trajectory, analyses}) of every seed, with per-regime means, their
    95 % t intervals and the paired test between the regimes."""
    rows, paper = [], paper_values(spec, PAPER_MESH_DIMS)
    for label, a in spec["agents"].items():
        rows.append({"kind": "best", "agent": label, **_dims_row(a),
                     "same_as": atomic.read_json(a["choice"]).get("best") if a.get("choice") else None,
                     "boxes": sorted(map(float, a["analyses"]), reverse=True),
                     **{f"paper_{c}": v for c, v in zip(("trajectory_dim", "reachable_dim"),
                                                         paper.get(a.get("regime", ""), (None, None)))}})
    per_seed = spec.get("per_seed") or {}
    for regime, seeds in per_seed.items():
        for seed, a in seeds.items():
            rows.append({"kind": "seed", "agent": f"{regime}_s{seed}", "regime": regime, "seed": seed, **_dims_row(a)})
    df = pd.DataFrame(rows)
    best = df[df.kind == "best"].copy()
    best["meshes"] = [fitted_text(r) for r in best.itertuples()]
    best = best.rename(columns={"meshes": "meshes fitted"}).drop(
        columns=[c for c in ("kind", "regime", "seed", "of_meshes", "left_out", "same_as", "boxes") if c in df])
    md = _markdown(best, "Table II: mesh dimensions of the best agents",
                   "Trajectory dimension: D_m of one long undisturbed rollout's observations; reachable "
                   "dimension: least-squares slope of log mesh size on log(1/box) over the complete meshes of more "
                   "than one state (a single-state mesh is the floor, not a measurement). "
                   "_se: the least-squares standard error of each slope, which takes the sizes at different boxes for "
                   "independent draws; one agent's meshes at nearby boxes are not (a size can even fall as the box "
                   "shrinks), so it understates: the spread between seeds (Table II on every seed) is the uncertainty "
                   "to read.")
    facts = best_against_paper(df, spec)
    if per_seed:
        df, text = _dims_per_seed(df, per_seed, paper, spec.get("per_seed_order"), facts)
        md += "\n" + text
    elif facts:
        md += "\n" + findings.block("Findings (computed from this table):\n\n" + "\n".join(facts)) + "\n"
    return df, md


def best_against_paper(df: pd.DataFrame, spec: dict) -> list[str]:
    """Findings on the best agents' rows, the like-for-like comparison with the paper (its best seed, its push
    kind): each dimension's distance from the paper's in its own standard errors; and where the same agent is
    also in Table II on every seed (other pushes and boxes), how far its reachable dimension moves between the
    two settings, beside the difference between the regimes' means there."""
    out, seeds = [], df[df.kind == "seed"].set_index("agent") if "kind" in df else df.iloc[:0]
    means = {r: g.reachable_dim.mean() for r, g in seeds.groupby("regime")} if len(seeds) else {}
    for r in df[df.kind == "best"].itertuples():
        where = ((f"it is {r.same_as}; " if r.same_as else "")
                 + f"{spec.get('profile', 'its')} pushes, {len(r.boxes)} boxes {r.boxes[0]:g}–{r.boxes[-1]:g}")
        parts = []
        for col, name in (("trajectory_dim", "trajectory dim"), ("reachable_dim", "reachable dim")):
            ours, se, printed = getattr(r, col), getattr(r, f"{col}_se"), getattr(r, f"paper_{col}")
            if ours is None or pd.isna(ours) or not isinstance(printed, str):
                continue
            p = float(printed)
            z = (ours - p) / se if se and not pd.isna(se) and se > 0 else None
            digits = len(printed.partition(".")[2])  # the paper's printed decimals: half a unit is its rounding
            side = ("" if z is None else " (within the paper's rounding)" if abs(ours - p) <= 0.5 * 10.0**-digits
                    else f" ({abs(z):.1f} se {'below' if z < 0 else 'above'}, the least-squares se, which understates)")
            parts.append(f"{name} {_sig(ours)} ± {_sig(se, 2)} against the paper's {printed}{side}")
        if parts:
            out.append(f"- {r.agent} ({where}: Table II's setting, over a narrower box range than the paper's): "
                       + "; ".join(parts) + ".")
        if r.same_as in seeds.index and not pd.isna(r.reachable_dim) and len(means) >= 2:
            other = seeds.loc[r.same_as]
            gap = max(means.values()) - min(means.values())
            bs = sorted({float(b) for ss in spec["per_seed"].values() for a in ss.values() for b in a["analyses"]})
            out.append(f"- One agent, two settings: {r.same_as}'s reachable dim is {_sig(r.reachable_dim)} here and "
                       f"{_sig(other.reachable_dim)} in Table II on every seed ({spec.get('per_seed_profile', 'other')} "
                       f"pushes, boxes {bs[-1]:g}–{bs[0]:g}): the push set and box range move it by "
                       f"{abs(r.reachable_dim - other.reachable_dim):.2g}, against {gap:.2g} between the regimes' means "
                       "there. A dimension is a property of agent, push set and box range together.")
    return out


def fitted_text(r: Any) -> str:
    """A Table II row's meshes in the fit: "8 of 9; left out: 0.336 (1 state)"."""
    return f"{r.meshes} of {r.of_meshes}" + (f"; left out: {r.left_out}" if r.left_out else "")


def _dims_row(a: dict) -> dict:
    traj = atomic.read_json(a["trajectory"])
    dim, se, n, left = reachable_dimension(a["analyses"])
    return {"trajectory_dim": traj.get("trajectory_dim"), "trajectory_dim_se": traj.get("trajectory_dim_se"),
            "reachable_dim": dim, "reachable_dim_se": se, "meshes": n, "of_meshes": len(a["analyses"]),
            "left_out": ", ".join(left)}


def _against(p: float, lo: float, hi: float) -> str:
    """Where a paper value lies against our [lo, hi]: inside, outside, or at its edge (equal to an end at
    the 3 significant digits both are printed with)."""
    if lo <= p <= hi:
        return "inside"
    return "at the edge of" if _sig(p) in (_sig(lo), _sig(hi)) else "outside"


def _dims_per_seed(df: pd.DataFrame, per_seed: dict, paper: dict, order: list[str] | None = None,
                   first: list[str] | None = None) -> tuple[pd.DataFrame, str]:
    """Table II over every seed: the seeds' rows, each regime's mean [95 % t interval], and the Wilcoxon
    signed-rank test between the first two regimes, seed by seed (Holm over the two columns). The paper's
    values are its best seed's (the smallest mesh), so each is set against our seeds' range and our mean."""
    seeds = df[df.kind == "seed"]
    boxes = sorted({float(b) for ss in per_seed.values() for a in ss.values() for b in a["analyses"]}, reverse=True)
    lines = ["", f"## Table II on every seed: {len(boxes)} boxes, {_boxes(boxes)} ({boxes[0] / boxes[-1]:.3g}x)", "",
             "| agent | trajectory dim | reachable dim ± se | meshes fitted |", "|---|---|---|---|"]
    for r in seeds.itertuples():
        lines.append(f"| {r.agent} | {_sig(r.trajectory_dim)} | {_sig(r.reachable_dim)} ± {_sig(r.reachable_dim_se, 2)} "
                     f"| {fitted_text(r)} |")
    lines += ["", "| regime | n | trajectory dim: mean [95 % t] (paper's best seed) | reachable dim: mean [95 % t] "
              "(paper's best seed) |",
              "|---|---|---|---|"]
    means, ranges, predicted, summary = {}, {}, {}, []
    for regime in order or per_seed:
        g = seeds[seeds.regime == regime]
        cells, row = [], {"kind": "regime mean", "agent": regime, "regime": regime, "n": len(g)}
        for i, col in enumerate(("trajectory_dim", "reachable_dim")):
            m = stats.t_interval(g[col].dropna().tolist())
            means[regime, col] = m
            predicted[regime, col] = stats.t_prediction_interval(g[col].dropna().tolist())
            ranges[regime, col] = (g[col].min(), g[col].max())
            p = paper.get(regime, (None, None))[i]
            cells.append(("n/a" if m is None else f"{_sig(m[0])} [{_sig(m[1])}, {_sig(m[2])}]") + f" ({p or 'n/a'})")
            row.update({col: m[0] if m else None, f"{col}_lo": m[1] if m else None, f"{col}_hi": m[2] if m else None})
        summary.append(row)
        lines.append(f"| {regime} | {len(g)} | " + " | ".join(cells) + " |")
    out = pd.concat([df, pd.DataFrame(summary)], ignore_index=True)
    regimes = order or list(per_seed)
    if len(regimes) >= 2:
        ra, rb = regimes[:2]
        tests = []
        for col in ("trajectory_dim", "reachable_dim"):
            a = seeds[seeds.regime == ra].set_index("seed")[col].dropna()
            b = seeds[seeds.regime == rb].set_index("seed")[col].dropna()
            common = [k for k in a.index if k in b.index]
            tests.append((col, len(common), stats.wilcoxon(a[common].tolist(), b[common].tolist())))
        adj = stats.holm([t[2] for t in tests])
        lines += ["", f"Paired test, {ra} against {rb} seed by seed (Wilcoxon signed-rank; Holm over the two):", ""]
        facts = []
        for (col, n, p), h in zip(tests, adj):
            lines.append(f"- {col.replace('_', ' ')}: n = {n}, p = " + ("n/a" if p is None else f"{p:.3g} (Holm {h:.3g})"))
            ma, mb = means.get((ra, col)), means.get((rb, col))
            if ma and mb:
                side = "below" if mb[0] < ma[0] else "above" if mb[0] > ma[0] else "equal to"
                facts.append(f"- {col.replace('_', ' ')}: {rb.replace('_', ' ')}'s mean {_sig(mb[0])} is {side} "
                             f"{ra.replace('_', ' ')}'s {_sig(ma[0])}"
                             + ("" if p is None else f" (p = {p:.3g}, Holm {h:.3g}"
                                + (f"; every seed's pair in the same direction, the smallest p {n} pairs allow"
                                   if stats.at_wilcoxon_floor(p, n) else "")
                                + ")") + ".")
        for regime in regimes:
            for i, col in enumerate(("trajectory_dim", "reachable_dim")):
                m, printed = means.get((regime, col)), paper.get(regime, (None, None))[i]
                if m and printed is not None:
                    lo, hi, p = *ranges[regime, col], float(printed)
                    q = predicted[regime, col]
                    facts.append(f"- {regime.replace('_', ' ')} {col.replace('_', ' ')} against the paper's {printed} (its best "
                                 "seed, at its own pushes and boxes): " + _against(p, lo, hi) + f" our seeds' range "
                                 f"[{_sig(lo)}, {_sig(hi)}], " + _against(p, *q) + f" the 95 % prediction interval of "
                                 f"one more of our seeds [{_sig(q[0])}, {_sig(q[1])}] (one seed against our seeds, not "
                                 "a mean: mean ± t s √(1 + 1/n); the paper's is its best of 10, chosen on the outcome, so even "
                                 "this interval flatters a match); the settings differ, and a setting can move a dimension "
                                 "by as much as the regimes differ (the lines on one agent in two settings).")
        lines += ["", findings.block("Findings (computed from this table):\n\n" + "\n".join((first or []) + facts))]
    return out, "\n".join(lines) + "\n"


def robustness(spec: dict) -> tuple[pd.DataFrame, str]:
    """Mesh, MFPT and Monte Carlo per agent and push strength."""
    robot, rows, starts = robots.of_spec(spec), [], []
    pushes = (spec.get("profile") or {}).get("n")  # the paper mesh's pushes per state
    shared = [f"{a} x{float(s):g}: {p['montecarlo_of']}" for a, per in spec["agents"].items() for s, p in per.items()
              if p.get("montecarlo_of")]
    for agent, per in spec["agents"].items():
        for strength, paths in sorted(per.items(), key=lambda kv: float(kv[0])):
            r, mc = atomic.read_json(paths["analysis"]), atomic.read_json(paths["montecarlo"])
            hops = r.get("status") == "ok"
            ok = hops and r.get("complete")
            drawn = [atomic.read_json(p) for p in paths.get("draws", [])]
            estimates = {e: atomic.read_json(path) for e, path in paths.get("estimates", {}).items()}
            starts += [mfpt_tables.chain_start(a) for a in (r, *estimates.values()) if a.get("complete")]
            draws = mfpt_tables.draw_mfpts(drawn)
            over = mfpt_tables.over_draws_of([r, *drawn]) if drawn else None  # the own draw first
            every = mfpt_tables.draw_mfpts([r]) + draws
            rows.append({"agent": agent, "strength": float(strength),
                         **({"push (N)": push_newtons(spec["profile"], float(strength))} if spec.get("profile") else {}),
                         "n_states": r.get("n_states") if hops else None,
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
                         **({"mfpt_exact, other draws": mfpt_tables.draws_text(draws, mfpt_tables._g),
                             "mfpt_exact over the draws [95 %]": mfpt_tables.over_draws_text(over, every)} if draws else {}),
                         **({"draws_over": over[0], "draws_over_lo": over[1], "draws_over_hi": over[2]} if over else {}),
                         **{f"draws_mfpt{d}": m for d, m in enumerate(draws, 1)},
                         **fall_rate_cells(mc),
                         **mfpt_tables.fall_within_cells(r if ok else {}, mc),
                         **mfpt_tables.restricted_cells(r if ok else {}, mc),
                         "mesh_transitions": r["n_states"] * pushes if hops and pushes else None,
                         "policy_steps": r.get("policy_steps") if hops else None,
                         "mc_mean": mc.get("mean"), "mc_std": mc.get("std"), "mc_stderr": mc.get("stderr"),
                         "mc_n": mc.get("n"), "mc_censored": mc.get("censored"), "mc_cap": mc.get("cap"),
                         "mc_lower_bound": mc.get("lower_bound"), "mc_lost_apex": mc.get("lost_apex"),
                         "verdict": ", ".join(v for v in (mfpt_tables.flags({
                             "false_safe": verdict.false_safe(r, mc),
                             "covers_mc": verdict.covers(r.get("mfpt_exact_ci"), mc) if ok else None,
                             "accuracy": verdict.accuracy(r.get("mfpt_exact_seeds"), r.get("mfpt_exact_ci"), mc) if ok else [],
                             "complete": r.get("complete", True) if hops else True}), draws_false_safe(r, drawn, mc))
                             if v and v != "-") or "-",
                         **{k: v for e, a in estimates.items() for k, v in estimate_cells(e, a, mc).items()}})
    df = pd.DataFrame(rows)
    for c in [c for c in df if c.endswith(mfpt_tables.RESTRICTED)]:  # a row whose analysis has none
        df[c] = df[c].fillna("n/a")
    first = failure_onset(df)
    onset = _markdown(first, "Robustness versus push strength",
                      "Where each agent starts to fail: the weakest push strength whose mesh has a failing transition "
                      "(the paper mesh's; each other estimator's in its own column), "
                      "and the weakest at which a Monte Carlo rollout fell (n/a: none up to the strongest tried; hops no: "
                      f"the agent {no_gait(robot)} at every strength, so it has neither); mesh states: the paper mesh's "
                      "size at each strength (a mesh of a few states that never fails says the box is coarse, not "
                      "that the gait is safe).\n\n" + onset_findings(first, df))
    others = estimators_of(df)
    hidden = ([c for c in (*ROBUSTNESS_NUMBERS, *SURVIVAL_CI, *(f"{e}_{c}" for e in others for c in ESTIMATE_NUMBERS))
               if c in df] + [c for c in df if c.startswith("draws_")]
              + ([] if df.mc_lost_apex.notna().any() else ["mc_lost_apex"]))
    beside = (f"{', '.join(others)} columns: the same box meshed by that estimator (config robustness.estimators; the "
              "sampled cell map draws fresh pushes for each box's arrival states, `fracmesh.cellmap`), its size, exact "
              "MFPT with its 95 % interval, chance of a fall within the row's k and verdict, read as the paper mesh's. "
              if others else "")
    drawn = ("mfpt_exact, other draws: the exact MFPT of the same mesh built on each other draw of the profile's push "
             "set (its seed + 1, + 2, ...; config robustness.mesh_draws), in draw order; over the draws: the geometric "
             "mean over the own draw and those, with the Student-t 95 % interval of their logs (the spread between "
             "draws; ∞ where some draw's mesh never fails). " if any(c.startswith("draws_") for c in df) else "")
    shown = df.drop(columns=hidden)
    shown["mc_mean"] = [("≥ " if pd.notna(c) and c > 0 else "") + _fmt(m, DIGITS.get("mc_mean", 1)) if pd.notna(m) else m
                        for m, c in zip(df.mc_mean, df.mc_censored)]  # a censored mean is a bound, in the cell too
    every = (df.mc_censored == df.mc_n) & df.mc_n.notna()  # no rollout fell: a std or SE of the cap is no spread
    for col in ("mc_std", "mc_stderr"):
        shown[col] = [None if e else v for v, e in zip(shown[col], every)]
    detail = _markdown(shown, "Per agent and strength",
                       f"MFPT in apexes ({robot.cycle}s). push (N): the magnitudes of the pushes at that strength, "
                       f"one at every apex, held for the step map's push duration. n_states and complete n/a: the agent {no_gait(robot)}, "
                       f"so there is no mesh. {drawn}{beside}∞ with never_fail > 0: some states never fail under this "
                       "disturbance set; the interval's lower end (≥) is what the transition counts support. "
                       "[95 %]: posterior interval of the chain (see the MFPT validation table). MC falls per apex: "
                       "the rollouts' falls over their apexes, exact Poisson 95 % interval (< its upper end where none "
                       "fell); read as a constant rate r, a fall within N apexes has probability 1 - exp(-N r). "
                       "P(fall within k): the chance of a fall within k apexes, the mesh's from its chain (1 - s Q^k 1, "
                       f"s on the seed boxes: {mfpt_tables.start_text(starts)}; 0 where it never fails) beside the share of "
                       "rollouts (round robin over the seed states) that fell within k, with its exact (Clopper-Pearson) 95 % interval: measured, with no "
                       f"rate assumed and no censoring; k, in brackets: {mfpt_tables.HORIZON_RULE} where its summary kept "
                       "survival counts, else its cap. "
                       + (f"Monte Carlo of another case, of the same agent (by name, or by the published selection of "
                          f"its seed), strength and push distribution, with a higher cap and at least as many "
                          f"rollouts (mc_censored says how many still reached it): {'; '.join(shared)}. "
                          if shared else "")
                       + (mfpt_tables.RESTRICTED_NOTE if any(c.endswith(mfpt_tables.RESTRICTED) for c in df) else "")
                       + (mfpt_tables.POSTERIOR_NOTE if any(c.endswith(("p_fall_lo", "p_fall_mesh_lo", "restricted_lo"))
                                                            for c in df) else "")
                       + "mc_lost_apex (where the Monte Carlo recorded it): how many of its failures were a lost "
                       "apex (no apex within the step map's limit while upright), not a fall. mc_lower_bound (≥ before mc_mean): "
                       "some rollouts reached the cap (censored), so the Monte Carlo mean is a lower bound (mc_std and mc_stderr "
                       "n/a where every rollout did: the cap has no spread). verdict: "
                       "FALSE-SAFE where the mesh never fails while rollouts fall; interval misses MC where the "
                       f"interval does not meet the Monte Carlo mean ± {verdict.MC_SE:g} standard errors; " + verdict.ACCURACY_NOTE
                       + "This sweep meshes one coarse box: no "
                       "convergence check (see the MFPT convergence table)." + mfpt_tables.published_draws_sentence(spec))
    return df, onset + "\n#" + detail


# The robustness table's numeric columns behind its text cells (in its CSV, not its Markdown); an estimator's, after its name
ROBUSTNESS_NUMBERS = ("mfpt_exact_seeds", "exact_lo", "exact_hi", "mfpt_eigen", "fall_rate", "fall_rate_lo", "fall_rate_hi",
                      "p_fall_k", "p_fall_mesh", "p_fall_mc", "p_fall_mc_lo", "p_fall_mc_hi", "mesh_transitions",
                      "p_cap_mesh", "p_cap_mc", "p_cap_mc_lo", "p_cap_mc_hi",
                      "restricted_mesh", "restricted_over_mc", "start_differs", "policy_steps")
ESTIMATE_NUMBERS = ("mfpt", "lo", "hi", "never_fail", "p_fall", "p_cap", "failure_fraction", "restricted", "start_differs", "policy_steps",
                    "p_fall_lo", "p_fall_hi", "restricted_lo", "restricted_hi")


def estimate_cells(name: str, r: dict, mc: dict) -> dict:
    """Another estimator's analysis of a sweep row's mesh (``name``: one of robustness.estimators), beside the paper
    mesh's columns: its size, exact MFPT at the seed boxes with its 95 % interval, never-failing states and chance
    of a fall within the row's k (``mfpt_tables.fall_within_cells``), as numbers (``name_mfpt``, ...) and cells, and
    its verdict against the row's Monte Carlo (FALSE-SAFE, interval misses MC, incomplete mesh)."""
    hops = r.get("status") == "ok"
    ok = hops and r.get("complete")
    ci = r.get("mfpt_exact_ci") if ok else None
    fw = mfpt_tables.fall_within_cells(r if ok else {}, mc)
    p = fw.get("p_fall_mesh")
    rc = mfpt_tables.restricted_cells(r if ok else {}, mc)
    return {f"{name}_mfpt": r.get("mfpt_exact_seeds") if ok else None, f"{name}_lo": ci[0] if ci else None,
            f"{name}_hi": ci[1] if ci else None, f"{name}_never_fail": r.get("never_fail"), f"{name}_p_fall": p,
            f"{name}_p_cap": fw.get("p_cap_mesh"),
            f"{name}_failure_fraction": r.get("failure_fraction") if hops else None,
            f"{name}_policy_steps": r.get("policy_steps") if hops else None,
            f"{name} n_states": r.get("n_states") if hops else None,
            f"{name} mfpt_exact [95 %]": mfpt_tables.mfpt_text(r.get("mfpt_exact_seeds"), ci, r.get("never_fail"))
                                         if ok else "n/a",
            **{f"{name}_p_fall_{e}": fw[f"p_fall_mesh_{e}"] for e in ("lo", "hi") if f"p_fall_mesh_{e}" in fw},
            **{f"{name}_restricted_{e}": rc[f"restricted_{e}"] for e in ("lo", "hi") if f"restricted_{e}" in rc},
            f"{name} P(fall within k)": mfpt_tables.prob_with_interval(
                p, (fw["p_fall_mesh_lo"], fw["p_fall_mesh_hi"]) if "p_fall_mesh_lo" in fw else None)
            + (f"; cap: {mfpt_tables.prob_text(fw['p_cap_mesh'])}" if fw.get("p_cap_mesh") is not None else ""),
            **({f"{name}_restricted": rc["restricted_mesh"], f"{name}_start_differs": rc["start_differs"],
                f"{name} {mfpt_tables.RESTRICTED}": rc[mfpt_tables.RESTRICTED]} if rc else {}),
            f"{name} verdict": mfpt_tables.flags({"false_safe": verdict.false_safe(r, mc),
                                                  "covers_mc": verdict.covers(ci, mc) if ok else None,
                                                  "accuracy": verdict.accuracy(r.get("mfpt_exact_seeds"), ci, mc)
                                                  if ok else [],
                                                  "complete": r.get("complete", True) if hops else True})}


def estimators_of(df: pd.DataFrame) -> list[str]:
    """The estimators beside the paper's in a sweep table (``estimate_cells``' columns), in column order."""
    return [c[: -len(" verdict")] for c in df if c.endswith(" verdict")]


def push_newtons(profile: dict, strength: float) -> str:
    """The pushes of a profile at a strength, in newtons, for a table cell: '50–150' (random magnitudes, any
    direction in the x-z plane) or '±150 (x)' (linear along an axis)."""
    if profile["kind"] == "random_xz":
        return f"{profile['low'] * strength:g}–{profile['high'] * strength:g}"
    return f"±{max(abs(profile['low']), abs(profile['high'])) * strength:g} ({profile.get('axis', 'x')})"


def fall_rate_cells(mc: dict) -> dict:
    """A Monte Carlo's falls per apex (``montecarlo.fall_rate``, exact 95 %) as numbers and a table cell:
    '0.045 [0.037, 0.055]', or '0 (< 3.69e-04)' where none fell; nothing without a Monte Carlo."""

    if mc.get("status") != "ok" or not mc.get("n"):
        return {}
    rate, lo, hi = fall_rate(mc["mean"], mc["n"], mc["censored"])
    return {"fall_rate": rate, "fall_rate_lo": lo, "fall_rate_hi": hi,
            "MC falls per apex [95 %]": f"{rate:.2g} [{lo:.2g}, {hi:.2g}]" if rate else f"0 (< {hi:.3g})"}


def fall_within_findings(df: pd.DataFrame, est: str = "") -> list[str]:
    """The mesh's chance of a fall within k apexes against the rollouts' (exact 95 %), over every row with both (no
    censoring: never-failing meshes and censored Monte Carlo compare as the others do), led by the rows where some
    but not all rollouts fell within k (the informative ones, named with both values); the rows where none or all
    fell are counted after (a 0 or a 1 asks little of a chain, and a never-failing mesh at a push nothing falls
    under is no evidence of safety). ``est``: another estimator's mesh (``estimate_cells``), else the paper's."""
    col, who = (f"{est}_p_fall", f"the {est} mesh") if est else ("p_fall_mesh", "mesh")
    if col not in df:
        return []
    both = df[df[col].notna() & df.p_fall_mc.notna()]
    if not len(both):
        return []
    pt = mfpt_tables.prob_text

    def side(r: dict) -> str:
        return _side(r[col], r["p_fall_mc_lo"], r["p_fall_mc_hi"])

    mid = both[(both.p_fall_mc > 0) & (both.p_fall_mc < 1)]
    ends = both[~both.index.isin(mid.index)]
    sides = [side(r) for r in mid.to_dict("records")]
    cells = [f"{r['agent']} x{r['strength']:g} within {r['p_fall_k']:g}: {who} {pt(r[col])}, rollouts {pt(r['p_fall_mc'])} "
             f"[{pt(r['p_fall_mc_lo'])}, {pt(r['p_fall_mc_hi'])}], {sd}" for r, sd in zip(mid.to_dict("records"), sides)]
    inside = ends[[side(r) == "inside" for r in ends.to_dict("records")]]
    differ = [f"{r['agent']} x{r['strength']:g}, {pt(r[col])} against [{pt(r['p_fall_mc_lo'])}, {pt(r['p_fall_mc_hi'])}]"
              for r in ends[~ends.index.isin(inside.index)].to_dict("records")]
    false_safe = false_safe_mask(inside, est)
    agree, unsafe = inside[~false_safe], inside[false_safe].to_dict("records")  # a FALSE-SAFE row never agrees
    lo, hi = (f"{est}_p_fall_lo", f"{est}_p_fall_hi") if est else ("p_fall_mesh_lo", "p_fall_mesh_hi")
    kept = mid[mid[lo].notna()] if lo in mid else mid.iloc[:0]
    meets = int(((kept[hi] >= kept.p_fall_mc_lo) & (kept[lo] <= kept.p_fall_mc_hi)).sum()) if len(kept) else 0
    return [f"- The chance of a fall within k apexes, {who} against rollouts (k per row, in the table; {findings.rows(len(both))}, "
            f"none left out for censoring or a never-failing mesh). Where some but not all rollouts fell within k "
            f"({findings.rows(len(mid))}), the mesh's lies inside the rollouts' exact 95 % interval in {sides.count('inside')}, "
            f"below it (optimistic) in {sides.count('optimistic')}, above it (pessimistic) in {sides.count('pessimistic')}"
            + (f": {'; '.join(cells)}" if cells else "")
            + (f"; its 95 % posterior interval meets the rollouts' in {meets} of the {len(kept)} rows that kept one"
               if len(kept) else "") + f". Where none or all fell ({findings.rows(len(ends))}), the mesh "
            f"agrees in {len(agree)}" + (f" (not in {'; '.join(differ)})" if differ else "")
            + (f"; {len(unsafe)} FALSE-SAFE row{'s' if len(unsafe) > 1 else ''} whose rollouts fell only after k ("
               + ", ".join(f"{r['agent']} x{r['strength']:g}" for r in unsafe)
               + (") lie inside at k and are not" if len(unsafe) > 1 else ") lies inside at k and is not")
               + " counted as agreeing" if unsafe else "")
            + ": a 0 or a 1 asks little of a chain, and a mesh that never fails where nothing falls is "
            "no evidence of safety. The verdicts compare the chain's point: with more rollouts the "
            "interval narrows, so a chain can only lose 'inside' verdicts, and 'optimistic' says where the point lies, "
            "not that its posterior misses" + (" (its interval says that)." if len(kept) else ".")] + cap_findings(df, est)


def _side(p: float, lo: float, hi: float) -> str:
    """Where a mesh's chance of a fall lies against the rollouts' interval [lo, hi]: below it a chain falls later than
    the robot (optimistic), above it sooner (pessimistic)."""
    return "optimistic" if p < lo else "pessimistic" if p > hi else "inside"


def cap_findings(df: pd.DataFrame, est: str = "") -> list[str]:
    """The chance of a fall within the Monte Carlo's cap, mesh against rollouts, over the rows whose k is below the
    cap and where some rollout fell by the cap: a fall after k (hidden at k) shows here. Rows not inside named."""
    col, who = (f"{est}_p_cap", f"the {est} mesh") if est else ("p_cap_mesh", "mesh")
    if col not in df or "p_cap_mc" not in df:
        return []
    rows = df[df[col].notna() & (df.p_cap_mc.fillna(0) > 0)].to_dict("records")
    if not rows:
        return []
    pt = mfpt_tables.prob_text
    side = [_side(r[col], r["p_cap_mc_lo"], r["p_cap_mc_hi"]) for r in rows]
    out = [f"{r['agent']} x{r['strength']:g}: {who} {pt(r[col])}, rollouts {pt(r['p_cap_mc'])} "
           f"[{pt(r['p_cap_mc_lo'])}, {pt(r['p_cap_mc_hi'])}] ({int(r['mc_cap'])}), {sd}"
           for r, sd in zip(rows, side) if sd != "inside"]
    return [f"- The same at the Monte Carlo's cap, where k is below it and some rollout fell by the cap "
            f"({findings.rows(len(rows))}): {'' if est else 'the '}{who}'s chance lies inside the rollouts' exact 95 % interval in "
            f"{side.count('inside')}, below it (optimistic) in {side.count('optimistic')}, above it (pessimistic) in "
            f"{side.count('pessimistic')}" + (f": {'; '.join(out)}." if out else ".")]


SURVIVAL_CI = ("p_fall_mesh_lo", "p_fall_mesh_hi", "restricted_lo", "restricted_hi")  # the paper mesh's, where kept
def fall_rate_findings(df: pd.DataFrame, horizon: int = 100) -> list[str]:
    """The sweep's Monte Carlo falls per apex at its weakest and strongest push, per agent, with the chance of
    a fall within ``horizon`` apexes at that rate: the number a user asks for ("how often does it fall"),
    which needs no mesh."""
    if "fall_rate" not in df:
        return []
    out = []
    for s in sorted({df.strength.min(), df.strength.max()}):
        rows = df[(df.strength == s) & df.fall_rate.notna()]
        cells = [f"{r.agent} {r.fall_rate:.2g} [{r.fall_rate_lo:.2g}, {r.fall_rate_hi:.2g}] "
                 f"({1 - math.exp(-horizon * r.fall_rate):.0%})" if r.fall_rate
                 else f"{r.agent} < {r.fall_rate_hi:.2g} (< {1 - math.exp(-horizon * r.fall_rate_hi):.0%})"
                 for r in rows.itertuples()]
        if cells:
            out.append(f"- Falls per apex at x{s:g}, from Monte Carlo (exact 95 %; in brackets after it, the chance of "
                       f"a fall within {horizon} apexes at that rate): " + "; ".join(cells) + ".")
    return out


def false_safe_mask(df: pd.DataFrame, est: str = "") -> pd.Series:
    """The sweep rows whose own mesh (``est``: that estimator's, ``estimate_cells``; else the paper's) is FALSE-SAFE:
    it never fails while rollouts fall (not the paper mesh's 'FALSE-SAFE on k of n draws', another draw's)."""
    col = f"{est} verdict" if est else "verdict"
    if col not in df:
        return pd.Series(False, index=df.index)
    v = df[col].astype(str)
    return v.str.contains("FALSE-SAFE") & ~v.str.contains("FALSE-SAFE on")


def draws_false_safe(own: dict, drawn: list[dict], mc: dict) -> str:
    """A verdict clause for a mesh that fails on its own push set while some other draw's mesh never does and
    the rollouts fall: 'FALSE-SAFE on k of n draws' (empty otherwise; a false-safe own mesh says so itself)."""
    if not drawn or verdict.false_safe(own, mc) is not False:
        return ""
    unsafe = sum(bool(verdict.false_safe(d, mc)) for d in drawn)
    return f"FALSE-SAFE on {unsafe} of {len(drawn) + 1} draws" if unsafe else ""


def mean_order(df: pd.DataFrame) -> str:
    """'; where pushes fell them all, ... xS: a m, b m, ...' per strength where at least two agents' rollouts all fell
    (uncensored means, fewest apexes first), '' if none."""
    done = df[df.mc_mean.notna() & (df.mc_censored == 0)]
    parts = [f" x{s:g}: " + ", ".join(f"{r.agent} {r.mc_mean:.3g}" for r in g.sort_values("mc_mean").itertuples())
             for s, g in done.groupby("strength") if len(g) > 1]
    return ("; where pushes fell them all, the order by how long they last can differ: mean apexes to a fall, "
            "soonest first," + ";".join(parts)) if parts else ""


def cost_ratio_text(df: pd.DataFrame, est: str) -> str:
    """' It simulated a–b x the paper mesh's policy steps (median m, n rows)': what another estimator's mesh cost
    beside the paper's at the same rows (a comparison of the two is one of unequal compute), '' without the counts."""
    if "policy_steps" not in df or f"{est}_policy_steps" not in df:
        return ""
    both = df[(df.policy_steps.fillna(0) > 0) & (df[f"{est}_policy_steps"].fillna(0) > 0)]
    if both.empty:
        return ""
    r = both[f"{est}_policy_steps"] / both.policy_steps
    span = f"{r.iloc[0]:.2g}x" if len(r) == 1 else f"{r.min():.2g}–{r.max():.2g}x"
    return (f" It simulated {span} the paper mesh's policy steps (median {r.median():.2g}, {findings.rows(len(r))}): "
            "the two are compared at unequal cost.")


def onset_findings(onset: pd.DataFrame, df: pd.DataFrame) -> str:
    """The sweep's sentences, from its rows: the order in which the agents' rollouts first fall, and
    where a mesh says never while the rollouts fall (false-safe)."""
    falls = onset[onset.rollouts_fall_from.notna()].sort_values("rollouts_fall_from", kind="stable")
    never = onset[onset.hops & onset.rollouts_fall_from.isna()].agent.tolist()
    at = {(r.agent, r.strength): r for r in df.itertuples()}

    def fell(agent: str, strength: float) -> str:
        r = at.get((agent, strength))
        if r is None or pd.isna(r.mc_n):
            return ""
        k, n = int(r.mc_n - r.mc_censored), int(r.mc_n)
        p = fisher_exact([[k, n - k], [0, n]])[1]  # against as many rollouts none of which fell
        return f" ({k} of {n} rollouts" + (f"; against 0 of {n}, Fisher's p = {p:.2g}: a fall this rare could be "
                                           "chance" if p >= 0.05 else "") + ")"

    out = ["- Rollouts first fall at: " + ("; ".join(f"{r.agent} x{r.rollouts_fall_from:g}"
                                                      + fell(r.agent, r.rollouts_fall_from) for r in falls.itertuples())
                                            or "no strength tried")
           + (". An order of these agents, each one seed (a best agent is its regime's smallest-mesh seed), not of "
              "their regimes, on the strengths tried" + mean_order(df) + "." if len(falls) > 1 else ".")]
    if never:
        out.append(f"- No rollout fell up to the strongest push tried: {', '.join(never)}.")
    fs = df[false_safe_mask(df)]
    out.append("- FALSE-SAFE (the mesh never fails, rollouts fall): "
               + ("; ".join(f"{r.agent} x{r.strength:g}" for r in fs.itertuples()) or "none") + ".")
    on_draws = df[df.verdict.str.contains("FALSE-SAFE on", na=False)] if "verdict" in df else df.iloc[:0]
    if len(on_draws):
        out.append("- FALSE-SAFE on another draw of the push set only (the own mesh fails, some other draw's never does, "
                   "rollouts fall): " + "; ".join(f"{r.agent} x{r.strength:g} ({r.verdict.split('FALSE-SAFE on ')[1]})"
                                                  for r in on_draws.itertuples()) + ".")
    out += false_safe_draws(fs)
    out += small_mesh_findings(df)
    out += fall_rate_findings(df)
    out += fall_within_findings(df) + capped_findings.sentences(df)
    out += mesh_against_mc(df)
    for est in estimators_of(df):
        unsafe = df[false_safe_mask(df, est)]
        out.append(f"- The {est} mesh at the same box (the columns after the paper's): FALSE-SAFE at "
                   + ("; ".join(_labels(unsafe)) or "none") + "." + cost_ratio_text(df, est))
        out += fall_within_findings(df, est) + capped_findings.sentences(df, est) + mesh_against_mc(df, est)
    capped = df[df.mc_n.notna() & df.mc_cap.notna()] if "mc_cap" in df else df.iloc[:0]
    if len(capped):
        n, cap = int(capped.mc_n.min()), float(capped.mc_cap.min())
        mfpt = resolution(n, cap)  # no fall in n x cap apexes
        out.append(f"- Resolution: with {n} rollouts capped at {cap:g} apexes, a strength with no fall bounds the fall "
                   f"rate below {1 / mfpt:.2g} per apex (the exact 95 % Poisson bound, as in the falls-per-apex lines): an "
                   f"MFPT above ~{mfpt:.3g} cannot be told from never.")
    return findings.block("Findings (computed from this table):\n\n" + "\n".join(out))


def _sides(est: pd.Series, lo: pd.Series | None, hi: pd.Series | None, rows: pd.DataFrame) -> str:
    """How many rows' estimates (or intervals, where given) lie above, below or around Monte Carlo's mean ±
    MC_SE standard errors: 'above ... in a (optimistic, the unsafe side), below ... in b, within them in c'."""
    se = verdict.MC_SE * rows.mc_stderr.fillna(0.0)
    above = (lo if lo is not None else est) > rows.mc_mean + se
    below = (hi if hi is not None else est) < rows.mc_mean - se
    return (f"above Monte Carlo's mean + {verdict.MC_SE:g} standard errors in {int(above.sum())} (optimistic, the "
            f"unsafe side), below its mean - {verdict.MC_SE:g} SE in {int(below.sum())}, "
            f"{'meeting' if lo is not None else 'within'} them in {int((~above & ~below).sum())}")


def mesh_against_mc(df: pd.DataFrame, est: str = "") -> list[str]:
    """The sweep's mesh MFPTs against Monte Carlo, from its rows: where both are finite, the rows whose
    rollouts last ``verdict.DEGENERATE_MC`` apexes or more apart from those that fall at once, the
    estimate and its 95 % interval, and (the paper mesh built on other draws) the estimate over the draws with
    its interval between draws; and the rows whose finite mesh faces a censored Monte Carlo (a bounded ratio).
    ``est``: another estimator's mesh (``estimate_cells``), else the paper's, on its own push set."""
    from fracmesh.montecarlo import exponential_fit

    col, lo, hi = (f"{est}_mfpt", f"{est}_lo", f"{est}_hi") if est else ("mfpt_exact_seeds", "exact_lo", "exact_hi")
    if "mc_cap" not in df or col not in df:
        return []
    who, mesh = (f"the {est} mesh's exact MFPT", f"the {est} mesh") if est else (
        "the mesh's exact MFPT on its own push set", "the mesh")
    both = df[df[col].notna() & df.mc_mean.notna() & (df.mc_censored == 0)]
    slow = both[both.mc_mean >= verdict.DEGENERATE_MC]
    fast = both[both.mc_mean < verdict.DEGENERATE_MC]
    out = []
    if len(slow):
        ratio = slow[col] / slow.mc_mean
        ci = slow[slow[lo].notna() & slow[hi].notna()] if {lo, hi} <= set(slow) else slow.iloc[:0]
        text = (f"- {who[0].upper()}{who[1:]} against Monte Carlo, where both are finite and the rollouts last "
                f"{verdict.DEGENERATE_MC:g} apexes or more ({findings.rows(len(slow))}): it is "
                + _sides(slow[col], None, None, slow)
                + (f"; its 95 % interval ({findings.rows(len(ci))}) " + _sides(ci[col], ci[lo], ci[hi], ci) if len(ci) else "")
                + f"; {'mesh' if not est else est} ÷ MC " + _ratio_range(ratio, ci, lo, hi)
                + _points_above_their_interval(ci, col, hi, lo) + ", " + sign_text(ratio)
                + (" (rows of one agent share it, and every row's mesh is built on the same draw of the profile's "
                   "pushes, so they share that draw's error: the rows are not independent, and the count is not a "
                   "test; the draws below vary the draw)" if not est else
                   " (rows of one agent share it: not independent, the count is not a test)"))
        if "draws_over" in slow and not est:
            over = slow[slow.draws_over.notna()]
            fin = over[np.isfinite(over.draws_over) & over.draws_over_lo.notna()]
            if len(fin):
                r = fin.draws_over / fin.mc_mean
                text += (f". Over the draws of its push set (the geometric mean, {findings.rows(len(fin))} with a finite one) the "
                         "estimate is " + _sides(fin.draws_over, None, None, fin) + f", its interval between draws "
                         + _sides(fin.draws_over, fin.draws_over_lo, fin.draws_over_hi, fin)
                         + f"; ÷ MC ranges {r.min():.3g}–{r.max():.3g}")
            if len(over) > len(fin):
                text += f"; infinite over the draws (some draw never fails): {', '.join(_labels(over[~over.index.isin(fin.index)]))}"
        out.append(text + (". No row of this sweep passes the trust rule of the MFPT convergence table: each is one "
                           "coarse box, with no convergence shown." if not est else "."))
    if len(fast):
        out.append(f"- The {findings.rows(len(fast))} whose rollouts fall within {verdict.DEGENERATE_MC:g} apexes on average "
                   f"({', '.join(_labels(fast))}): {mesh} is " + _sides(fast[col], None, None, fast)
                   + "; there the chain has little to estimate.")
    bounded = df[df[col].notna() & df.mc_mean.notna() & (df.mc_censored > 0)]
    for r in bounded.to_dict("records"):
        fit = exponential_fit(r["mc_mean"], int(r["mc_n"]), int(r["mc_censored"]))
        m = r[col]
        out.append(f"- A bounded ratio, not counted above: {r['agent']} x{r['strength']:g}, {est or 'mesh'} {m:.4g} against "
                   f"Monte Carlo ≥ {r['mc_mean']:.3g} ({int(r['mc_censored'])} of {int(r['mc_n'])} rollouts censored), so "
                   f"{'mesh' if not est else est} ÷ MC ≤ {m / r['mc_mean']:.3g}"
                   + (f"; against the constant-rate fit of its falls ({fit[0]:.3g} [{fit[1]:.3g}, {fit[2]:.3g}]) {mesh} "
                      + ("is above the fit's interval (optimistic, if the rate is constant)" if m > fit[2]
                         else "is below the fit's interval" if m < fit[1] else "lies in the fit's interval")
                      if fit else "") + ".")
    return out


def sign_text(ratio: pd.Series) -> str:
    """Which side of Monte Carlo the estimates fall on, whatever their noise: 'above it in a of n rows' (rows
    exactly at 1 left out). No sign test: a sweep's rows share agents and push draws, so they are not independent."""
    above, n = int((ratio > 1).sum()), int((ratio != 1).sum())
    if not n:
        return "every row exactly at Monte Carlo's mean"
    return f"above it in {above} of {n} rows"


def _ratio_range(ratio: pd.Series, ci: pd.DataFrame, lo: str, hi: str) -> str:
    """'ranges a–b': the smallest and largest estimate ÷ MC, each with its 95 % interval's ratios where it has one
    ('ranges 1.15 [×0.9–1.5]–34.9 [×0.66–47.4]': an extreme with a wide interval is not a measured extreme); 'is a'
    for one row."""
    def end(i) -> str:
        r = ci.loc[i] if i in ci.index else None
        return f"{ratio[i]:.3g}" + (f" [×{r[lo] / r.mc_mean:.3g}–{r[hi] / r.mc_mean:.3g}]" if r is not None else "")
    if len(ratio) == 1:
        return f"is {end(ratio.index[0])}"
    return f"ranges {end(ratio.idxmin())}–{end(ratio.idxmax())}"


def _points_above_their_interval(ci: pd.DataFrame, col: str, hi: str, lo: str) -> str:
    """' (x: its point lies above its own 95 % interval, ×a–b of MC; ...)' for the rows whose exact MFPT is above the
    upper end of its posterior interval (few falls seen: the prior's weight on failure pulls the draws down), whose
    ratio the interval bounds, not the point; '' where there are none."""
    above = ci[ci[col] > ci[hi]] if hi in ci else ci.iloc[:0]
    if above.empty:
        return ""
    each = [f"{label}: ×{r[lo] / r.mc_mean:.3g}–{r[hi] / r.mc_mean:.3g}" for label, (_, r) in zip(_labels(above), above.iterrows())]
    return (f" (the point lies above its own 95 % interval in {findings.rows(len(above))}, its ratio an overstatement: "
            f"the interval's, {'; '.join(each)})")


def _labels(rows: pd.DataFrame) -> list[str]:
    return [f"{r.agent} x{r.strength:g}" for r in rows.itertuples()]


def false_safe_draws(fs: pd.DataFrame) -> list[str]:
    """For the false-safe rows whose mesh was also built on other draws of its push set: in how many of
    them it fails, with their exact MFPTs (one sentence; none without draws)."""
    cols = sorted((c for c in fs if re.fullmatch(r"draws_mfpt\d+", c)), key=lambda c: int(c[len("draws_mfpt"):]))
    if not cols or fs.empty:
        return []
    parts, failing, resolved = [], 0, False
    for r in fs.to_dict("records"):
        ms = [None if pd.isna(r[c]) else r[c] for c in cols]
        fails = [m for m in ms if m is not None and math.isfinite(m)]
        failing += bool(fails)
        seen = r.get("mesh_transitions")
        expect = (f"; at the rollouts' {r['fall_rate']:.2g} falls per apex its {seen:g} transitions expect "
                  f"{seen * r['fall_rate']:.2g} failing ones" if seen and r.get("fall_rate") else "")
        resolved |= bool(expect)
        parts.append(f"{r['agent']} x{r['strength']:g} fails on {len(fails)} of {len(ms)} ("
                     + mfpt_tables.draws_text(ms, mfpt_tables._g) + " apexes against Monte Carlo's "
                     + ("≥ " if r["mc_censored"] else "") + f"{r['mc_mean']:.3g}{expect})")
    return ["- The false-safe meshes built on other draws of their push set (the same seeds, strength and box): "
            + "; ".join(parts) + f". {failing} of {len(parts)} fail on some other draw"
            + (": for those, some draw of the pushes finds a failure the own draw does not." if failing else
               ": at this box no draw of the push set finds what fells the rollouts.")
            + (" A mesh whose transitions expect well under one failing transition at the rollouts' rate cannot resolve "
               "that rate on any draw: it needs a finer box or more pushes, not another draw." if resolved else "")]


def failure_onset(df: pd.DataFrame) -> pd.DataFrame:
    """Per agent: the weakest strength with a failing mesh transition (the paper mesh's, and each other estimator's,
    ``estimate_cells``), and with a Monte Carlo rollout that fell."""
    rows = []
    for agent, g in df.groupby("agent", sort=False):
        g = g.sort_values("strength")
        first = lambda col: g[g[col].fillna(0) > 0].strength.min() if (g[col].fillna(0) > 0).any() else None  # noqa: E731
        mc = g[g.mc_mean.notna()]
        mc_fails = mc[mc.mc_censored < mc.mc_n].strength
        rows.append({"agent": agent, "hops": bool(g.n_states.notna().any()),
                     "mesh_fails_from": first("failure_fraction"),
                     **{f"{e} mesh_fails_from": first(f"{e}_failure_fraction") for e in estimators_of(df)},
                     "rollouts_fall_from": mc_fails.min() if len(mc_fails) else None,
                     "strongest_tried": g.strength.max(),
                     "mesh states": ", ".join(f"x{r.strength:g}: {'n/a' if pd.isna(r.n_states) else int(r.n_states)}"
                                              for r in g.itertuples())})
    return pd.DataFrame(rows)


SMALL_MESH = 20  # a sweep mesh of fewer states: its 'never fails' speaks of the box more than of the gait


def small_mesh_findings(df: pd.DataFrame) -> list[str]:
    """Where the sweep's paper mesh holds fewer than ``SMALL_MESH`` states and never fails: a sentence naming them,
    since a mesh that small cannot see the failures of the gait's spread at this box."""
    small = df[(df.n_states > 0) & (df.n_states < SMALL_MESH) & (df.failure_fraction == 0)]  # NaN compares False
    if small.empty:
        return []
    parts = []
    for agent, g in small.groupby("agent", sort=False):
        lo, hi = int(g.n_states.min()), int(g.n_states.max())
        parts.append(f"{agent} at {', '.join(f'x{x:g}' for x in g.strength)} ({lo if lo == hi else f'{lo}–{hi}'} "
                     f"state{'s' if hi > 1 else ''})")
    return [f"- Never-failing meshes of fewer than {SMALL_MESH} states: " + "; ".join(parts) + ". A mesh that small "
            "says the box is coarse beside the gait's spread, not that the gait is safe: mesh_fails_from is where this "
            "box first resolves a failure, not a robustness threshold; read the rollouts' columns for that."]


def algorithm_of(path: str, robot: Robot = HOPPER) -> str:
    """The algorithm behind an agent file: "ARS (linear)" for a fracmesh .npz, else what the SB3 zip says."""
    if path.endswith(".npz"):
        return "ARS (linear)"
    from fracmesh import sb3_files

    return sb3_files.read_model_file(path, robot.obs_dim, robot.act_dim).algo


FALLING = 0.5  # a Table I mesh failing in more than this share of its transitions: the agent falls within a few hops


def baselines(spec: dict) -> tuple[pd.DataFrame, str]:
    """Every analysed agent (ARS best agents, SB3 baselines, external): where it came from, its algorithm,
    return, whether it hops, Table I sizes, trajectory dim, and at the finest box the share of the mesh's
    transitions that fail and its exact MFPT (apexes); a sentence names the agents whose mesh fails in more than
    ``FALLING`` of them, whose small meshes count the states before a fall, not a robust gait."""
    robot, rows, falling, unpushed, contradicted, unchecked = robots.of_spec(spec), [], [], [], [], []
    for agent, a in spec["agents"].items():
        meta, _ = atomic.load_npz(a["seeds"], "seeds", ())
        traj = atomic.read_json(a["trajectory"])
        fell = meta["status"] == "ok" and traj.get("fell")  # its undisturbed trajectory ends in a fall
        row = {"agent": agent, "source": a["source"], "algorithm": algorithm_of(a["policy"], robot),
               "eval_return": meta["eval_return"],
               "gait": (f"{robot.moves}, then falls unpushed" if fell else robot.moves) if meta["status"] == "ok"
               else f"no steady {robot.cycle}",
               "trajectory_dim": traj.get("trajectory_dim")}
        if fell:
            unpushed.append(f"{agent} (its episode fell after {traj.get('length', 'n/a')} steps)")
        read = {box: atomic.read_json(path) for box, path in a["analyses"].items()}
        for box, r in read.items():
            row[f"mesh_{box}"] = mesh_cell(r)
        finest = min(read, key=float, default=None)
        r = read.get(finest, {})
        ok = r.get("status") == "ok" and r.get("complete")
        frac = r.get("failure_fraction") if ok else None
        frac = None if frac is None or pd.isna(frac) else float(frac)
        row[f"failing_{finest}"] = "n/a" if frac is None else "< 1%" if 0 < frac < 0.005 else f"{frac:.0%}"
        row[f"mfpt_{finest}"] = (mfpt_tables.mfpt_text(r.get("mfpt_exact_seeds"), r.get("mfpt_exact_ci"),
                                                        r.get("never_fail")) if ok else "n/a")
        if frac is not None and frac > FALLING:
            falling.append(f"{agent} ({frac:.0%} at {finest}, MFPT {row[f'mfpt_{finest}']} apexes)")
        runs = [{**m, "summary": atomic.read_json(m["path"])} for m in a.get("montecarlo", [])]
        row["rollouts"], first = rollouts_cell(runs)
        if ok and r.get("mfpt_exact_seeds") is None and r.get("never_fail"):  # an ∞ the rollouts contradict, or none checks
            if first:
                contradicted.append(f"{agent} ({row['rollouts']})")
            elif row["rollouts"] == "no Monte Carlo":
                unchecked.append(agent)
        rows.append(row)
    df = pd.DataFrame(rows)
    said = (f"- Falling under Table I's pushes (more than {FALLING:.0%} of the finest mesh's transitions fail): "
            + ("; ".join(falling) + ". Their small meshes count the few states before a failure, not a robust gait: do "
               "not rank them with the others by mesh size." if falling else "none."))
    if contradicted or unchecked:
        said += ("\n- ∞ at the finest box is not a safety figure: it says the chain reaches states that never fail "
                 "under Table I's 25 fixed pushes."
                 + (" With fresh random pushes these agents' rollouts fall, at the weakest strength at which any did: "
                    + "; ".join(contradicted) + "." if contradicted else "")
                 + (" No Monte Carlo of this page checks the ∞ of " + ", ".join(unchecked) + "." if unchecked else ""))
    if unpushed:
        said += ("\n- Falling with no push at all (the trajectory-dimension run's undisturbed episode, from its one "
                 "start, ends in a fall): " + "; ".join(unpushed) + ". From that start the gait is a descent, not a limit "
                 "cycle, so where their rollouts fall the pushes are not the only cause, and a mesh that snaps the "
                 "descent back onto its seed boxes never fails for a reason other than its pushes (FALSE-SAFE); other "
                 "starts may hop on (one episode says nothing of them).")
    return df, _markdown(df, "All agents through the same analysis",
                         f"Mesh sizes under the Table I profile (n/a: the agent {no_gait(robot)}, so there "
                         "are no apex states to mesh; >= n: the mesh stopped at a size or time limit, incomplete, so n "
                         "is a lower bound). failing and mfpt at the finest box: the share of the mesh's transitions "
                         "that end in failure (a fall or a lost apex; < 1% where some but under half a percent do), "
                         "and its exact MFPT from the seed boxes in apexes (with its 95 % "
                         "interval where the analysis drew one; ∞: the chain from the seeds can reach states that "
                         "never lead to a fall under these 25 fixed pushes; no claim of safety: other transitions "
                         "of the same mesh may fail (the failing column), and the agent's rollouts under fresh "
                         "random pushes may fall, as the robustness table measures; n/a for an incomplete "
                         "mesh). rollouts: the agent's Monte Carlo runs of this page (the robustness sweep, the MFPT "
                         "validation and convergence cases, with fresh random pushes), at the weakest push strength at "
                         "which any rollout fell: how many of how many fell before the cap (none fell: the strengths "
                         "tried). eval_return: the mean of 10 noiseless episodes from the seed-state run's starts (Table I's return "
                         "rows are another measurement, the last training epoch's 3 evaluation episodes, so an agent's "
                         "two returns differ slightly).\n\n"
                         + findings.block("Findings (computed from this table):\n\n" + said))


def rollouts_cell(runs: list[dict]) -> tuple[str, bool]:
    """An agent's Monte Carlo runs (``profile``, ``strength``, ``summary``: fracmesh montecarlo's JSON) for a table
    cell, and whether any rollout fell: the weakest strength at which some fell ('x5 random25: 4 of 100 fell within
    100 apexes'), else the strengths tried ('none of 1100 fell (x1-x20)'), else 'no Monte Carlo'."""
    done = sorted((m for m in runs if m["summary"].get("status") == "ok"), key=lambda m: float(m["strength"]))
    if not done:
        return "no Monte Carlo", False
    for m in done:
        mc = m["summary"]
        fell = int(mc["n"]) - int(mc.get("censored") or 0)
        if fell:
            return (f"x{float(m['strength']):g} {m['profile']}: {fell} of {mc['n']} fell within {mc['cap']} apexes", True)
    lo, hi = float(done[0]["strength"]), float(done[-1]["strength"])
    tried = f"x{lo:g}" if lo == hi else f"x{lo:g}-x{hi:g}"
    return f"none of {sum(int(m['summary']['n']) for m in done)} fell ({tried})", False


def no_gait(robot) -> str:
    """Why an agent has no apex states, in words: the step map finds no apex (a fall, or no flight phase)."""
    return f"has no steady {robot.cycle} (it falls, or moves without a flight phase)"


def mesh_cell(r: dict) -> str:
    """A mesh size for a table cell: "n/a" without a mesh, ">= n" for an incomplete one."""
    if r["status"] != "ok":
        return "n/a"
    return str(r["n_states"]) if r["complete"] else f">= {r['n_states']}"


TABLES = {"high_res": high_res.table, "mesh_sizes": mesh_sizes, "mesh_sizes_pooled": mesh_sizes, "mesh_dims": mesh_dims, "robustness": robustness, "baselines": baselines,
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
