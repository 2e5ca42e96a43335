"""The MFPT tables: every mesh estimate with its interval and verdict against Monte Carlo
(validation, convergence), and the split of the paper estimator's error into causes.

Spec (built by the workflow, ``mfpt_case`` in rules/common.smk): ``{"cases": [{agent, profile,
strength, estimators: {label: {box: analysis JSON}}, montecarlo: JSON, montecarlo_pushset:
{profile: JSON}, montecarlo_pushset_draws: [JSON of other draws of the set], mesh_draws: {box: [analysis
JSON of the paper mesh built on each of those draws]}}]}``; both draw lists in draw order. MFPTs are in
apexes (steps of the apex map), the failing one included.
"""

from __future__ import annotations

import json
import math
from typing import Any

import pandas as pd

from fracmesh import atomic, capped_findings, findings, robots, stats, verdict
from fracmesh.markov import ROUNDING


def _num(x: Any) -> float | None:
    return float(x) if x is not None and math.isfinite(float(x)) else None


def mfpt_text(est: float | None, ci: list[float] | None, never_fail: int | None) -> str:
    """A mesh MFPT for a table cell, never bare: '54.6 [48.1, 61.2]', or '∞ (never fails; ≥ 310)'
    where some states never fail (the interval's lower end bounds it)."""
    if est is None and not never_fail:
        return "n/a"
    lo_hi = f" [{_g(ci[0])}, {_g(ci[1])}]" if ci else ""
    if est is None:
        return f"∞ (never fails; ≥ {_g(ci[0])})" if ci else "∞ (never fails)"
    return f"{_g(est)}{lo_hi}"


def _g(x: float) -> str:
    """Three significant figures, plain notation up to 10^6."""
    return f"{x:.3g}" if abs(x) < 1e6 else f"{x:.2e}"


def mc_text(mc: dict) -> str:
    """A Monte Carlo mean for a table cell; where rollouts were censored, the lower bound, and the constant-rate
    extrapolation: with its interval if some fell (``montecarlo.exponential_fit``), else the lower end the rate's
    95 % upper bound gives (``montecarlo.resolution``)."""
    from fracmesh.montecarlo import exponential_fit, resolution

    if mc.get("status") != "ok":
        return "n/a"
    if mc.get("censored"):
        fit = exponential_fit(mc["mean"], mc["n"], mc["censored"])
        extra = (f"; exp. fit {_g(fit[0])} [{_g(fit[1])}, {_g(fit[2])}]" if fit else
                 f"; no fall in {_g(mc['mean'] * mc['n'])} apexes: ≥ {_g(resolution(mc['n'], mc['mean']))} "
                 "at a constant rate")
        return f"≥ {_g(mc['mean'])} ({mc['censored']}/{mc['n']} censored at {mc['cap']}{extra})"
    return f"{_g(mc['mean'])} ± {_g(mc['stderr'])}"


FALL_WITHIN = "P(fall within k): mesh · MC [95 %] (k)"
RESTRICTED = "E[min(T, cap)]: mesh ÷ MC (cap: mesh, MC ± SE)"
RESTRICTED_NOTE = ("E[min(T, cap)]: the mean apexes to failure with every rollout stopped at the Monte Carlo's cap, the "
                   "mesh chain's (the sum over k < cap of s Q^k 1, s its start as above) ÷ the rollouts' mean, which is "
                   "that mean for the rollouts' own start (a censored rollout counts the cap), with its standard error "
                   "(none: no rollout fell, so the mean is the cap): no censoring removes a row (n/a: an analysis from "
                   "before it was kept). ")
POSTERIOR_NOTE = ("[lo, hi] after a mesh's P(fall within k) or E[min(T, cap)]: the 95 % interval of that number over 200 "
                  "Dirichlet draws of its chain, as the MFPT's, kept up to 100 apexes "
                  "(experiments.SURVIVAL_POSTERIOR_APEXES; beyond, and in analyses from before it, the point only). ")


HORIZON_RULE = ("the largest of 10, 20, 50, 100, ... apexes not above the Monte Carlo's mean, by which neither side "
                "is pinned at 0 (10 where the mean is below 10: there both sides may be near 1); after it, the same "
                "at the Monte Carlo's cap ('cap C: mesh · rollouts'), where a fall after k shows")


def fall_horizon(mc: dict, counts: dict | None) -> int:
    """The horizon k a table compares the chance of a fall at: the largest of the Monte Carlo's counted horizons
    (``counts``, its ``montecarlo.falls_within_of``) not above its mean apexes (at least the first), by which up to
    1 - 1/e (63 %) of constant-rate rollouts have fallen, so that neither side is pinned at 0 (below a mean of 10 both
    may be near 1); the cap where
    the summary kept no counts (there the share fallen is known only at the cap)."""
    if not counts:
        return int(mc["cap"])
    below = [k for k in counts["apexes"] if k <= mc["mean"]]
    return int(below[-1] if below else counts["apexes"][0])


def fall_within_cells(r: dict, mc: dict) -> dict:
    """The chance of a fall within k apexes (``fall_horizon``): the mesh chain's (its analysis' ``fall_within`` at
    k; none for an incomplete mesh, ``r`` empty, or a k it was not computed at) beside the share of the rollouts
    that fell within k (exact 95 %, ``montecarlo.share_fallen``), and the same at the Monte Carlo's cap where k is
    below it (``p_cap_*``: a fall after k, which k hides, shows there), as numbers and a table cell."""
    from fracmesh.montecarlo import share_fallen, falls_within_of

    if mc.get("status") != "ok" or not mc.get("n"):
        return {}
    counts = falls_within_of(mc) if mc.get("cap") else None
    k = fall_horizon(mc, counts) if mc.get("cap") else None
    fell = dict(zip(counts["apexes"], counts["falls"])).get(k) if counts else None
    fell = mc["n"] - mc.get("censored", 0) if fell is None else fell
    p, lo, hi = share_fallen(mc["n"], mc["n"] - fell)
    fw = r.get("fall_within") or {}
    curve = dict(zip(fw.get("apexes", []), fw.get("p", [])))

    def chain_at(h: float | None) -> float | None:
        # analyses written before markov.fall_within rounded carry ~1e-16 for a chain that cannot fail: that is 0
        x = curve.get(h)
        return 0.0 if x is not None and x < ROUNDING else x

    mesh = chain_at(k)
    ci = at_horizon(fw, k) if mesh is not None else None
    cap, at_cap = (int(mc["cap"]) if mc.get("cap") else None), {}
    if cap and k != cap:  # the same comparison at the cap, where k is below it: a late fall shows there
        pc, lc, hc = share_fallen(mc["n"], int(mc.get("censored") or 0))
        at_cap = {"p_cap_mesh": chain_at(cap), "p_cap_mc": pc, "p_cap_mc_lo": lc, "p_cap_mc_hi": hc}
    return {"p_fall_k": k, "p_fall_mesh": mesh, "p_fall_mc": p, "p_fall_mc_lo": lo, "p_fall_mc_hi": hi,
            **({"p_fall_mesh_lo": ci[0], "p_fall_mesh_hi": ci[1]} if ci else {}), **at_cap,
            FALL_WITHIN: f"{prob_with_interval(mesh, ci)} · {prob_with_interval(p, (lo, hi))}" + (f" ({k:g})" if k else "")
            + (f"; cap {cap}: {prob_text(at_cap['p_cap_mesh'])} · {prob_with_interval(at_cap['p_cap_mc'], (at_cap['p_cap_mc_lo'], at_cap['p_cap_mc_hi']))}"
               if at_cap and at_cap["p_cap_mesh"] is not None else "")}


def prob_with_interval(p: float | None, ci: tuple | list | None = None) -> str:
    """A chance for a table cell (``prob_text``), with its 95 % interval where given: '0.78 [0.7, 0.85]'."""
    return prob_text(p) + (f" [{prob_text(ci[0])}, {prob_text(ci[1])}]" if ci else "")


def at_horizon(curve: dict, k: float | None) -> list[float] | None:
    """The 95 % posterior interval of an analysis' ``fall_within`` or ``restricted_mean`` at k apexes (its ``ci``,
    kept up to ``experiments.SURVIVAL_POSTERIOR_APEXES``); None where it has none there."""
    return dict(zip(curve.get("apexes", []), curve.get("ci") or [])).get(k)


def restricted_cells(r: dict, mc: dict) -> dict:
    """The mean apexes to failure with every rollout stopped at the Monte Carlo's cap C, E[min(T, C)]: the mesh
    chain's (its analysis' ``restricted_mean`` at C; none for an incomplete mesh, ``r`` empty, an analysis from
    before it was kept, or a C it was not computed at) beside the rollouts' mean, which *is* it (a censored
    rollout counts C), with its standard error: a comparison no censoring removes. As numbers and a cell."""
    if mc.get("status") != "ok" or not mc.get("n") or not mc.get("cap"):
        return {}
    rm = r.get("restricted_mean") or {}
    chain = dict(zip(rm.get("apexes", []), rm.get("mean", []))).get(mc["cap"])
    if chain is None:
        return {}
    ratio = chain / mc["mean"]
    spread = "none fell" if mc.get("censored") == mc["n"] else f"± {mc['stderr']:.2g}"
    ci = at_horizon(rm, mc["cap"])
    return {"restricted_mesh": chain, "restricted_over_mc": ratio, "start_differs": start_differs(r),
            **({"restricted_lo": ci[0], "restricted_hi": ci[1]} if ci else {}),
            RESTRICTED: f"{ratio:.2f} ({mc['cap']:g}: mesh {chain:.3g}" + (f" [{ci[0]:.3g}, {ci[1]:.3g}]" if ci else "")
                        + f", MC {mc['mean']:.3g} {spread})"}


def prob_text(p: float | None) -> str:
    """A probability for a cell, two significant digits of its distance from 0 or 1 (0.036, 0.86, 0.9993):
    'n/a', '0', '1', or beyond six decimals '< 1e-06' / '> 0.999999'."""
    if p is None:
        return "n/a"
    if p in (0.0, 1.0):
        return f"{p:g}"
    d = min(6, max(2, 1 - math.floor(math.log10(min(p, 1 - p)))))
    t = f"{p:.{d}f}".rstrip("0").rstrip(".")
    return {"0": "< 1e-06", "1": "> 0.999999"}.get(t, t)


def flags(row: dict) -> str:
    """The verdict words of one estimate."""
    out = []
    if row.get("false_safe"):
        out.append("FALSE-SAFE")
    if row.get("converged"):
        out.append(row["converged"] if row["converged"] != "unresolved" else "convergence unresolved")
    if row.get("covers_mc") is False:
        out.append("interval misses MC")
    out += row.get("accuracy") or []  # verdict.accuracy: how far from Monte Carlo, how wide the interval
    m, ci = row.get("mfpt_exact_seeds"), row.get("_ci")
    if m is not None and ci and ci[1] is not None and m > ci[1]:  # few falls seen: the prior's failure weight
        out.append("point above its interval")
    if not row.get("complete", True):
        out.append("incomplete mesh")
    return ", ".join(out) or "-"


def estimate_rows(cases: list[dict]) -> list[dict]:
    """One row per case, estimator and box (coarse to fine), with intervals and verdicts."""
    rows = []
    for case in cases:
        mc = atomic.read_json(case["montecarlo"])
        for label, per_box in case["estimators"].items():
            block = []
            for box, path in sorted(per_box.items(), key=lambda kv: -float(kv[0])):
                r = atomic.read_json(path)
                ok = r.get("status") == "ok" and r.get("complete")
                exact = _num(r.get("mfpt_exact_seeds")) if ok else None
                block.append({  # the push set: the case's, or the further one an estimator label names
                    "agent": case["agent"], "profile": case.get("estimator_profiles", {}).get(label, case["profile"]),
                    "strength": float(case["strength"]), "estimator": label, "box": float(box), "n_states": r.get("n_states"), "complete": r.get("complete"),
                    "policy_steps": r.get("policy_steps"), "never_fail": r.get("never_fail"),
                    "mfpt_exact_seeds": exact, "exact_lo": (r.get("mfpt_exact_ci") or [None, None])[0] if ok else None,
                    "exact_hi": (r.get("mfpt_exact_ci") or [None, None])[1] if ok else None,
                    "mfpt_eigen": _num(r.get("mfpt_eigen")) if ok else None,
                    "eigen_lo": (r.get("mfpt_eigen_ci") or [None, None])[0] if ok else None,
                    "eigen_hi": (r.get("mfpt_eigen_ci") or [None, None])[1] if ok else None,
                    "chain_mc": _num((r.get("chain_mc") or {}).get("mean")) if ok else None,
                    "mc_mean": mc.get("mean") if mc.get("status") == "ok" else None,
                    "mc_stderr": mc.get("stderr") if mc.get("status") == "ok" else None,
                    "mc_censored": mc.get("censored"), "mc_n": mc.get("n"), "mc_cap": mc.get("cap"),
                    "exact_over_mc": exact / mc["mean"] if exact and verdict.mc_finite(mc) else None,
                    "covers_mc": verdict.covers(r.get("mfpt_exact_ci"), mc) if ok else None,
                    "false_safe": verdict.false_safe(r, mc), **_fall_within(r if ok else {}, mc),
                    "accuracy": verdict.accuracy(exact, r.get("mfpt_exact_ci") if ok else None, mc),
                    **_restricted(r if ok else {}, mc),
                    "_mc_text": mc_text(mc), "_ci": r.get("mfpt_exact_ci") if ok else None,
                    "_eigen_ci": r.get("mfpt_eigen_ci") if ok else None, "_start": chain_start(r) if ok else None,
                })
            for row, c in zip(block, verdict.converged([b["mfpt_exact_seeds"] for b in block], [b["_ci"] for b in block])):
                row["converged"] = c
            rows += block
        for box, paths in case.get("mesh_draws", {}).items():
            if paths:
                rows.append(over_draws_row(case, box, [case["estimators"]["paper"][box], *paths], mc))
    return rows


def _fall_within(r: dict, mc: dict) -> dict:
    """``fall_within_cells`` for an estimate row: its numbers, and its cell under a private key."""
    cells = fall_within_cells(r, mc)
    return {**{k: cells.get(k) for k in ("p_fall_k", "p_fall_mesh", "p_fall_mc", "p_fall_mc_lo", "p_fall_mc_hi")},
            **{k: cells[k] for k in ("p_fall_mesh_lo", "p_fall_mesh_hi") if k in cells},
            "_fall_within": cells.get(FALL_WITHIN, "n/a")}


def _restricted(r: dict, mc: dict) -> dict:
    """``restricted_cells`` for an estimate row: its numbers, and its cell under a private key (nothing where the
    analysis has no ``restricted_mean``, so a table of such analyses has no such column)."""
    cells = restricted_cells(r, mc)
    return {**{k: cells[k] for k in ("restricted_lo", "restricted_hi") if k in cells},
            "restricted_mesh": cells["restricted_mesh"], "restricted_over_mc": cells["restricted_over_mc"],
            "start_differs": cells["start_differs"], "_restricted": cells[RESTRICTED]} if cells else {}


def over_draws_row(case: dict, box: str, paths: list[str], mc: dict) -> dict:
    """The estimate row of the paper mesh at ``box`` over draws of its push set (``paths``: the own draw's analysis, then
    the others'): ``over_draws`` of their exact MFPTs and of their 1/(1 - λ₂); states: the largest draw's
    mesh; policy steps: all draws' together."""
    rs = [atomic.read_json(p) for p in paths]
    ok = all(r.get("status") == "ok" and r.get("complete") for r in rs)
    exact = over_draws_of(rs)
    eigen = over_draws_of(rs, "mfpt_eigen")
    never = sum(bool(r.get("never_fail")) for r in rs) if ok else None
    fin = exact is not None and math.isfinite(exact[0])
    ci = [exact[1], exact[2]] if fin else None
    eigen = eigen if eigen and math.isfinite(eigen[0]) else (None, None, None)
    return {"agent": case["agent"], "profile": case["profile"], "strength": float(case["strength"]),
            "estimator": f"paper, {len(rs)} draws", "box": float(box),
            "n_states": max((r.get("n_states") or 0) for r in rs), "complete": ok,
            "policy_steps": sum(r.get("policy_steps") or 0 for r in rs) or None, "never_fail": never,
            "mfpt_exact_seeds": exact[0] if fin else None, "exact_lo": ci and ci[0], "exact_hi": ci and ci[1],
            "mfpt_eigen": eigen[0], "eigen_lo": eigen[1], "eigen_hi": eigen[2], "chain_mc": None,
            "mc_mean": mc.get("mean") if mc.get("status") == "ok" else None,
            "mc_stderr": mc.get("stderr") if mc.get("status") == "ok" else None,
            "mc_censored": mc.get("censored"), "mc_n": mc.get("n"), "mc_cap": mc.get("cap"),
            "exact_over_mc": exact[0] / mc["mean"] if fin and verdict.mc_finite(mc) else None,
            "covers_mc": verdict.covers(ci, mc), "false_safe": bool(exact and not fin and verdict.mc_falls(mc)),
            "converged": None, **_fall_within({}, mc), "_mc_text": mc_text(mc), "_ci": ci,
            "accuracy": verdict.accuracy(exact[0] if fin else None, ci, mc),
            "_eigen_ci": [eigen[1], eigen[2]] if eigen[0] is not None else None}


def _display(rows: list[dict]) -> pd.DataFrame:
    restricted = any("_restricted" in r for r in rows)  # analyses from before restricted_mean have no such column
    return pd.DataFrame([{
        "agent": r["agent"], "strength": _g(r["strength"]), "estimator": r["estimator"], "pushes": r["profile"],
        "box": _g(r["box"]),
        "states": r["n_states"] if r["complete"] else f">= {r['n_states']}",
        "policy steps": f"{r['policy_steps']:.2e}" if r["policy_steps"] else "n/a",
        "exact MFPT [95 %]": mfpt_text(r["mfpt_exact_seeds"], r["_ci"], r["never_fail"]),
        "1/(1-λ₂) [95 %]": mfpt_text(r["mfpt_eigen"], r["_eigen_ci"], r["never_fail"]),
        "Monte Carlo mean ± SE": r["_mc_text"],
        "exact / MC": f"{r['exact_over_mc']:.2f}" if r["exact_over_mc"] else "n/a",
        FALL_WITHIN: r["_fall_within"],
        **({RESTRICTED: r.get("_restricted", "n/a")} if restricted else {}),
        "verdict": flags(r)} for r in rows])


def _csv_frame(rows: list[dict]) -> pd.DataFrame:
    return pd.DataFrame([{k: v for k, v in r.items() if not k.startswith("_")} for r in rows])


START_WORDS = {"seed_states": "each seed box weighted by the seed states in it, as the rollouts start",
               "seed_boxes": "each seed box once"}  # experiments.CHAIN_STARTS, as a caption says them


def chain_start(r: dict) -> str:
    """Where an analysis's (``experiments.analyse_mesh``'s) chain starts; one without ``chain_start`` is from
    before it was recorded, when every chain started at each seed box once."""
    return r.get("chain_start", "seed_boxes")


def start_differs(r: dict) -> bool | None:
    """Whether an analysis's chain starts otherwise than the Monte Carlo (round robin over the seed states): each
    seed box once while they hold unequal counts of seed states (``seed_box_states``); None where not recorded."""
    if chain_start(r) == "seed_states":
        return False
    counts = r.get("seed_box_states")
    return None if counts is None else len(set(counts)) > 1


def start_text(starts: list[str]) -> str:
    """The chain starts of a table's analyses (``chain_start``'s), in words."""
    return "; in others, ".join(START_WORDS[s] for s in sorted(set(starts))) or START_WORDS["seed_boxes"]


def note(rows: list[dict]) -> str:
    """The MFPT tables' note, its chains' start read from their ``estimate_rows``."""
    restricted = (RESTRICTED_NOTE if any("_restricted" in r for r in rows) else "") + (
        POSTERIOR_NOTE if any("p_fall_mesh_lo" in r or "restricted_lo" in r for r in rows) else "")
    return NOTE.format(start=start_text([r["_start"] for r in rows if r.get("_start")])) + " " + restricted


NOTE = ("Apexes to failure. pushes: the config profile (push set) the mesh was built on (the sampled cell map uses only "
        "its distribution, drawing its pushes afresh); the Monte Carlo draws afresh from its distribution. exact: "
        "(I - Q) m = 1 averaged over the seed boxes ({start}; the Monte Carlo starts round robin over the seed states); "
        "1/(1-λ₂): the quasi-stationary value. [95 %]: the central interval of 200 draws of the chain from "
        "the Dirichlet posterior of its transition counts (Jeffreys-like prior of total weight 1 per row, spread "
        "over its observed targets and failure), so a mesh that never fails still gets a finite range: ∞ means the "
        "maximum-likelihood chain never fails, and ≥ is the posterior's lower end. paper: Algorithm 1, one "
        "representative per box and the profile's fixed pushes; sampled: up to k arrival states per box, each "
        "expanded with M pushes drawn afresh (fracmesh.cellmap); paper, n draws: the paper estimate over its own push "
        "set and n - 1 other draws of it (config mfpt.mesh_draws), the geometric mean with the Student-t 95 % interval "
        "of the logs between draws (their variance never below the draws' own posterior variance), states: the "
        "largest draw's mesh, policy steps: all draws' together. Monte Carlo: fresh pushes every apex; ≥ where "
        "rollouts were censored (a lower bound), with the exponential fit (total hops / falls, exact 95 % interval: "
        "a constant fall rate assumed, not measured) where some fell. P(fall within k): the chance of a fall within k apexes "
        "from the seed boxes, the estimator's chain's (1 - s Q^k 1; n/a over draws) beside the share of rollouts that "
        "fell within k, with its exact (Clopper-Pearson) 95 % interval (no rate assumed, no censoring); k, in brackets: "
        f"{HORIZON_RULE}; its cap where the summary kept no survival counts. "
        "Verdicts: converged: the exact MFPT moved less "
        f"than {verdict.CONVERGED_TOLERANCE:.0%} from the next coarser box and both boxes' 95 % intervals lie within "
        f"±{verdict.CONVERGED_TOLERANCE:.0%} of their estimates (the move is resolved); not converged: it moved more, "
        "and the two intervals do not meet; convergence unresolved: neither (the intervals are wider than the move "
        "can be told by); FALSE-SAFE: the mesh has states "
        "that never fail while Monte Carlo rollouts fall; interval misses MC: the 95 % interval does not meet the "
        f"Monte Carlo mean ± {verdict.MC_SE:g} standard errors (or stays below its lower bound); " + verdict.ACCURACY_NOTE
        + "The point estimate "
        "solves the chain of the observed counts, the interval the posterior's: where a mesh saw few falls, the "
        "prior's failure weight pulls the interval below the point, and the point then says little (verdict: point "
        "above its interval).")


def case_survival(case: dict) -> tuple[dict, dict | None, list[tuple[str, int, float, dict]]]:
    """An MFPT case's Monte Carlo summary, its survival counts (``montecarlo.falls_within_of``; None where it kept
    none), and each estimator's chain at each box, coarse to fine: (label, the box's rank within the estimator,
    box, {k: chance of a fall within k}; empty where the analysis has no ``fall_within``)."""
    from fracmesh.montecarlo import falls_within_of

    mc = atomic.read_json(case["montecarlo"])
    chains = []
    for label, per_box in case["estimators"].items():
        for j, (box, path) in enumerate(sorted(per_box.items(), key=lambda kv: -float(kv[0]))):
            own = atomic.read_json(path).get("fall_within") or {}
            chains.append((label, j, float(box), dict(zip(own.get("apexes", []), own.get("p", [])))))
    return mc, falls_within_of(mc), chains


def survival_sentences(cases: list[dict]) -> str:
    """Per case whose rollouts fell within their cap and whose Monte Carlo kept its survival counts: for each
    estimator and box, at how many of the horizons up to the cap (``montecarlo.FALL_HORIZONS``) where some but not
    all rollouts had fallen the chain's chance of a fall lies inside the rollouts' pointwise exact 95 % interval,
    below it (later than the robot: optimistic) or above it (sooner: pessimistic); and whether the whole curve lies
    in the simultaneous 95 % band (``montecarlo.dkw_halfwidth``) at every counted horizon, one test per chain."""
    from fracmesh.montecarlo import dkw_halfwidth, share_fallen

    out = []
    for case in cases:
        mc, fw, chains = case_survival(case)
        if not fw or not any(fw["falls"]):
            continue
        # pointwise, at the horizons where some but not all rollouts had fallen (a 0 or a 1 asks little of a chain)
        ci = {k: share_fallen(mc["n"], mc["n"] - f) for k, f in zip(fw["apexes"], fw["falls"]) if 0 < f < mc["n"]}
        if not ci:
            continue
        band, share = dkw_halfwidth(mc["n"]), {k: f / mc["n"] for k, f in zip(fw["apexes"], fw["falls"])}
        cells = []
        for label, _, box, chain in chains:
            ks = [k for k in ci if k in chain]
            if not ks:
                continue
            above = sum(chain[k] > ci[k][2] for k in ks)
            below = sum(chain[k] < ci[k][1] for k in ks)
            off = [f"{k:g} ({'pessimistic' if chain[k] > share[k] else 'optimistic'})" for k in share
                   if k in chain and abs(chain[k] - share[k]) > band]
            cells.append(f"{label} box {box:g}: inside at {len(ks) - above - below} of {len(ks)}, below "
                         f"(optimistic) at {below}, above (pessimistic) at {above}; "
                         + (f"outside the band at k = {', '.join(off)}" if off else "inside the band at every horizon"))
        if cells:
            out.append(f"- **Survival**, {case['agent']} x{float(case['strength']):g} (the chance of a fall within k "
                       f"apexes at k = {', '.join(f'{k:g}' for k in ci)}, where some but not all rollouts had fallen, "
                       "against the rollouts' pointwise exact 95 % interval: the horizons are nested, so these counts are "
                       f"not independent evidence; and at every counted horizon up to the cap ({', '.join(f'{k:g}' for k in share)}) "
                       f"against the simultaneous 95 % band of the rollouts' curve, ± {band:.2g} (DKW), one test of the "
                       "whole curve" + (f"; with {mc['n']} rollouts the band is wide: a chain passes wherever it is "
                                        f"within {band:.2g} of the share fallen, a never-failing one wherever fewer than "
                                        f"{math.ceil(band * mc['n'])} fell, so it tests little" if band > 0.1 else "")
                       + "): " + "; ".join(cells) + ".")
    return "\n".join(out)


def capped_sentences(rows: list[dict]) -> str:
    """``capped_findings.sentences`` over the estimate rows, each named 'estimator agent xstrength box b'."""
    frame = pd.DataFrame([{**r, "label": f"{r['estimator']} {r['agent']} x{r['strength']:g} box {r['box']:g}"}
                          for r in rows])
    return "\n".join(capped_findings.sentences(frame))


def findings_of(rows: list[dict], cases: list[dict]) -> str:
    """The estimate rows' findings: the paper estimator on every push set of the page, the verdicts on the MFPT, the
    push set's part of the paper estimator's miss, the survival curves, E[min(T, cap)]."""
    return "\n".join(t for t in (push_sets_sentence(rows, cases), verdict_sentences(rows), pushset_sentence(rows, cases),
                                 survival_sentences(cases), capped_sentences(rows)) if t)


def push_sets_sentence(rows: list[dict], cases: list[dict]) -> str:
    """Per case with ``other_push_sets`` (the paper estimates of its agent and strength on the page's other push sets of
    the same distribution) and a finite Monte Carlo: the paper estimate ÷ that Monte Carlo on the case's own push set
    (each box) and on each other set, first in the findings: how far its error's size, and its side, follow the push
    set drawn. Empty where no case has both."""
    parts = []
    for case in cases:
        mc = atomic.read_json(case["montecarlo"])
        if not case.get("other_push_sets") or not verdict.mc_finite(mc):
            continue
        # (push set and box, exact MFPT, never fails): the case's own rows, then the other push sets' analyses
        estimates = [(f"{case['profile']} box {r['box']:g}", r["mfpt_exact_seeds"], bool(r["complete"] and r["never_fail"]))
                     for r in rows if r["agent"] == case["agent"] and r["strength"] == float(case["strength"])
                     and r["estimator"] == "paper"]
        for label, path in case["other_push_sets"].items():
            r = atomic.read_json(path)
            ok = r.get("status") == "ok" and r.get("complete")
            estimates.append((label, _num(r.get("mfpt_exact_seeds")) if ok else None, bool(ok and r.get("never_fail"))))
        if len(estimates) < 2:
            continue
        cells = [f"{x / mc['mean']:.2f} ({label})" if x else f"∞ ({label}: never fails)" if never else f"n/a ({label})"
                 for label, x, never in estimates]
        ratios = [x / mc["mean"] for _, x, _ in estimates if x]
        sides = {r > 1 for r in ratios if abs(math.log(r)) > math.log(1 + verdict.WITHIN_MC)}
        spread = (max(ratios) / min(ratios) > 1 + verdict.WITHIN_MC if ratios else False) or any(n for *_, n in estimates)
        name = f"{case['agent']} x{float(case['strength']):g}"
        parts.append((name, f"{name}: " + ", ".join(cells)
                      + (f"; from {min(ratios):.2g}x to {max(ratios):.2g}x" if len(ratios) > 1 else "")
                      + (", on both sides of Monte Carlo" if len(sides) == 2 else ""), spread))
    if not parts:
        return ""
    moved = [name for name, _, spread in parts if spread]
    return ("- **paper**, on every push set of this page for the same agent and strength (the case's own at each box, "
            "the robustness sweep's, the convergence cases'; one distribution, other finite sets), estimate ÷ this Monte "
            "Carlo: " + "; ".join(text for _, text, _ in parts) + "."
            + (" Where these spread beyond 15 % of each other (" + "; ".join(moved) + "), the "
               "size, and where it changes side the sign, of the paper estimator's error follow the push set drawn (and "
               "the box): read one push set's ratio as that draw's, not the estimator's." if moved else ""))


def pushset_sentence(rows: list[dict], cases: list[dict]) -> str:
    """The paper estimate ÷ Monte Carlo of each case with a push-set Monte Carlo (rollouts drawing only the mesh's own
    pushes), split into that Monte Carlo ÷ the fresh one (the push set's part) times the estimate ÷ that Monte Carlo
    (the mesh's part on its own set), box by box; a censored push-set run bounds the first from below and the second
    from above. Empty where no case has a push-set run, a finite fresh Monte Carlo and a finite paper estimate."""
    parts = []
    for case in cases:
        ps = atomic.read_json(case["montecarlo_pushset"][case["profile"]]) if case.get("montecarlo_pushset") else {}
        mc = atomic.read_json(case["montecarlo"])
        mine = sorted((r for r in rows if r["agent"] == case["agent"] and r["strength"] == float(case["strength"])
                       and r["estimator"] in ("paper", f"paper {case['profile']}") and r["profile"] == case["profile"]
                       and r["mfpt_exact_seeds"]), key=lambda r: -r["box"])
        if ps.get("status") != "ok" or not ps.get("mean") or not verdict.mc_finite(mc) or not mine:
            continue
        ge, le = ("≥ ", "≤ ") if ps.get("lower_bound") else ("", "")
        splits = [(r["box"], *verdict.split_at_pushset(mc["mean"], ps["mean"], r["mfpt_exact_seeds"])) for r in mine]
        mesh = ", ".join(f"box {box:g}: {le}{part:.2f}" for box, _, part in splits)
        parts.append(f"{case['agent']} x{float(case['strength']):g}: rollouts drawing only the mesh's own "
                     f"{case['profile']} pushes fall after {ge}{_g(ps['mean'])} apexes against {_g(mc['mean'])} with "
                     f"fresh pushes, a factor {ge}{splits[0][1]:.2f} from the push set alone; the mesh "
                     f"÷ those rollouts (the rest of the ratio): {mesh}")
    return ("- **paper** estimate ÷ Monte Carlo = push set × mesh (the decomposition table below splits the mesh's part "
            "and redraws the push set): " + "; ".join(parts) + ".") if parts else ""


def twins(spec: dict) -> dict[str, str]:
    """{case agent: its other name} for the spec's case agents that are one agent under two names, a best agent and
    its seed's (``spec['choices']``: {best agent: select JSON naming the seed's agent}), both ways."""
    seed_of = {best: atomic.read_json(p)["best"] for best, p in (spec.get("choices") or {}).items()}
    other = {**{seed: best for best, seed in seed_of.items()}, **seed_of}
    return {c["agent"]: other[c["agent"]] for c in spec["cases"] if c["agent"] in other}


def named_cases(spec: dict, two: dict[str, str] | None = None) -> list[dict]:
    """The spec's cases, an agent of two names (``two``, default ``twins(spec)``) shown as both
    ('fractal_noise_s3 (= best_fractal_noise)'), so that a reader sees one agent where the config names it twice."""
    two = twins(spec) if two is None else two
    return [{**c, "agent": f"{c['agent']} (= {two[c['agent']]})"} if c["agent"] in two else c for c in spec["cases"]]


def panel_cases(spec: dict) -> list[dict]:
    """``named_cases`` with an agent's cases under its two names merged into one, for the figures' panels: where the
    config asks one agent, one push profile and strength under both names (``best_fractal_noise`` with the paper
    estimator, ``fractal_noise_s3`` with the sampled one), with the same Monte Carlo summary and no estimator in
    common, the two are one panel (the first case's name and rollouts, both cases' estimators)."""
    two = twins(spec)
    merged: list[dict] = []
    for case in spec["cases"]:
        into = next((m for m in merged if m["agent"] in (case["agent"], two.get(case["agent"]))
                     and (m["strength"], m["profile"]) == (case["strength"], case["profile"])
                     and not set(m["estimators"]) & set(case["estimators"])
                     and _mc_key(m["montecarlo"]) == _mc_key(case["montecarlo"])), None)
        if into is None:
            merged.append({**case, "estimators": dict(case["estimators"])})
            continue
        into["estimators"].update(case["estimators"])
        for key in ("estimator_profiles", "mesh_draws"):  # what the second case adds to its estimators' rows
            if case.get(key):
                into[key] = {**into.get(key, {}), **case[key]}
    return named_cases({**spec, "cases": merged}, two)


def _mc_key(path: str) -> tuple:
    """What a Monte Carlo summary says (rollouts, cap, mean, censored, falls): two files that agree are one run; a run
    that did not finish is its own (its path), never another's."""
    mc = atomic.read_json(path)
    if mc.get("status") != "ok":
        return (path,)
    return tuple(json.dumps(mc.get(k), sort_keys=True) for k in ("n", "cap", "mean", "censored", "falls_within"))


# The paper's own validation (Gillen & Byl, Sec. "Mean first passage time", Fig. mdim_monte): its fractal noise agent's
# eigen estimate at its largest mesh against the mean and standard deviation of 2500 Monte Carlo rollouts' steps to
# failure; it gives no interval for the estimate.
PAPER_VALIDATION = {"estimate": 110.2, "mc_mean": 85.0, "mc_sd": 80.0, "rollouts": 2500}


def paper_validation_sentence(tol: float = verdict.WITHIN_MC, paper: dict = PAPER_VALIDATION) -> str:
    """The paper's own estimate held to this table's rule: its ratio to its Monte Carlo mean, that mean's standard
    error (sd / sqrt(rollouts)), and whether it lies within ``tol`` and within the mean ± 2 SE."""
    ratio, se = paper["estimate"] / paper["mc_mean"], paper["mc_sd"] / paper["rollouts"] ** 0.5
    within = abs(ratio - 1) < tol
    near = abs(paper["estimate"] - paper["mc_mean"]) <= verdict.MC_SE * se
    return (f"- **the paper's own** (its fractal noise agent at its pushes; no interval given): 1/(1 - λ₂) = "
            f"{paper['estimate']:g} against a Monte Carlo mean of {paper['mc_mean']:g} ± {_g(se)} (sd "
            f"{paper['mc_sd']:g} over {paper['rollouts']} rollouts), {ratio:.2f} of it: "
            f"{'within' if within else 'outside'} {tol:.0%} of Monte Carlo and "
            f"{'within' if near else 'outside'} its mean ± {verdict.MC_SE:g} SE (the point, for want of an interval), "
            f"so by this table's rule {'a hit' if within and near else 'no hit'}.")


def published_draws_sentence(spec: dict) -> str:
    """Where the spec's other-draw files were read from a published folder (``spec['draws_read_from']``), the
    sentence that says so (else '')."""
    root = spec.get("draws_read_from")
    return (f" The other draws' meshes and push-set Monte Carlo runs are read from {root}/, as an earlier run of "
            "the same agents and settings published them, not recomputed in this run." if root else "")


def validation(spec: dict) -> tuple[pd.DataFrame, str]:
    """Every MFPT estimate of the spec's cases with interval and verdict, and the paper's own beside them."""
    rows = estimate_rows(spec["cases"])
    paper = robots.of_spec(spec) == robots.HOPPER  # the paper's robot: its value beside ours
    sentences = findings_of(rows, spec["cases"]) + ("\n" + paper_validation_sentence() if paper else "")
    md = _markdown(_display(rows), "MFPT validation: mesh estimates against Monte Carlo",
                   findings.block(sentences) + "\n\n" + note(rows) + published_draws_sentence(spec))
    return _csv_frame(rows), md


def _hit(r: dict, tol: float) -> bool:
    """The estimate is within ``tol`` of Monte Carlo's mean and its interval covers it."""
    return r["exact_over_mc"] is not None and abs(r["exact_over_mc"] - 1) < tol and bool(r["covers_mc"])


def _ratios_by_box(rs: list[dict], tol: float) -> str:
    """'box 1 (random25): 0.63, box 0.9: 0.76 (hit), ...': each estimate of one case ÷ Monte Carlo, coarsest box
    first (the profile named where the case has several), a never-failing one as ∞, and where the point lies above its
    own interval, the ratios of the interval's ends."""
    several = len({r["profile"] for r in rs}) > 1
    parts = []
    for r in sorted(rs, key=lambda r: (r["profile"], -r["box"])):
        ratio = "∞" if r["exact_over_mc"] is None and r["never_fail"] else (
            "n/a" if r["exact_over_mc"] is None else f"{r['exact_over_mc']:.2f}")
        ci, m = r.get("_ci"), r["mfpt_exact_seeds"]
        above = m is not None and ci and ci[1] is not None and m > ci[1] and r["mc_mean"]
        parts.append(f"box {r['box']:g}" + (f" ({r['profile']})" if several else "") + f": {ratio}"
                     + (" (hit)" if _hit(r, tol) else "")
                     + (f" (the point above its own 95 % interval, ×{ci[0] / r['mc_mean']:.3g}–{ci[1] / r['mc_mean']:.3g})"
                        if above else ""))
    return ", ".join(parts)


def verdict_sentences(rows: list[dict], tol: float = verdict.WITHIN_MC) -> str:
    """Per estimator, in words from the rows: of its estimates (one per box and push set) in cases (agent,
    strength) with a finite Monte Carlo mean, how many came within ``tol`` with an interval covering it, each
    case's ratios box by box (a case is not a hit because one box of several is), and for the cases with a hit
    the cheapest one's box, states and cost; and the false-safe estimates."""
    out = []
    finite = {(r["agent"], r["strength"]) for r in rows if r["mc_mean"] is not None and not r["mc_censored"]}
    for est in dict.fromkeys(r["estimator"] for r in rows):
        cases = list(dict.fromkeys((r["agent"], r["strength"]) for r in rows
                                   if r["estimator"] == est and (r["agent"], r["strength"]) in finite))
        hits, n_conv, per_case, n_est, n_hit = [], 0, [], 0, 0
        for case in cases:
            mine = [r for r in rows if (r["agent"], r["strength"]) == case and r["estimator"] == est]
            good = [r for r in mine if _hit(r, tol)]
            n_est, n_hit = n_est + len(mine), n_hit + len(good)
            per_case.append(f"{case[0]} x{case[1]:g}: {_ratios_by_box(mine, tol)}")
            if good:
                # the cheapest at a converged box, else the cheapest
                r = min(good, key=lambda r: (r.get("converged") != "converged", r["policy_steps"] or math.inf))
                cost = f"{r['policy_steps']:.2g} steps" if r["policy_steps"] else "cost not recorded"
                ci = r.get("_ci")
                conv = {None: "convergence not shown", "unresolved": "convergence unresolved"}.get(
                    r.get("converged"), r.get("converged"))
                hits.append(f"{case[0]} x{case[1]:g} (box {r['box']:g}, {r['n_states']} states, {cost}: "
                            f"{r['mfpt_exact_seeds']:.3g}" + (f" [{ci[0]:.3g}, {ci[1]:.3g}]" if ci else "")
                            + f" against {r['mc_mean']:.3g}; {conv})")
                n_conv += r.get("converged") == "converged"
        out.append(f"- **{est}**: within {tol:.0%} of Monte Carlo, interval covering it, at {n_hit} of its {n_est} "
                   f"estimates, in {len(hits)} of {len(cases)} cases"
                   + (f" ({n_conv} of them at a converged box)" if hits else "")
                   + (f"; estimate ÷ Monte Carlo per box: {'; '.join(per_case)}" if cases else "")
                   + (". The cheapest hit of each case: " + "; ".join(hits) + " (a box found by looking at Monte "
                      "Carlo: without it, a user has only the case's spread across boxes, the ratios above)"
                      if hits else "") + ".")
    fs = [r for r in rows if r["false_safe"]]
    if fs:
        out.append("- **False-safe** (never fails, rollouts fall): " + "; ".join(
            f"{r['estimator']} {r['agent']} x{r['strength']:g} box {r['box']:g}" for r in fs) + ".")
    return "\n".join(out)


NARROW = 2.0  # a 95 % interval whose upper end is within this factor of its lower end answers "how many hops"


def narrow(row: dict) -> bool:
    """The row's 95 % interval has its upper end within ``NARROW`` x of its lower end."""
    ci = row.get("_ci")
    return bool(ci) and ci[0] > 0 and ci[1] / ci[0] <= NARROW


def passes_checks(row: dict) -> bool:
    """A finite estimate, converged, with a narrow interval, not false-safe (what a table row can show)."""
    return (row["mfpt_exact_seeds"] is not None and row.get("converged") == "converged" and not row.get("false_safe")
            and narrow(row))


def trustworthy(row: dict) -> bool:
    """The rule the page gives users: the checks pass, on an estimator that draws pushes afresh (not the
    paper's fixed push set, whose chain models other dynamics)."""
    return passes_checks(row) and not row["estimator"].startswith("paper")


def _record(rows: list[dict], tol: float) -> tuple[list[dict], list[dict]]:
    """(rows checkable against a finite Monte Carlo mean, those within ``tol`` with a covering interval)."""
    checked = [r for r in rows if r["exact_over_mc"] is not None]
    return checked, [r for r in checked if abs(r["exact_over_mc"] - 1) < tol and r["covers_mc"]]


def trust_guide(rows: list[dict], tol: float = verdict.WITHIN_MC) -> str:
    """When a user can trust a mesh MFPT, in plain words, and how that rule fared on these rows
    against Monte Carlo (counted from the rows, not written by hand)."""
    def listed(rs):
        return "; ".join(f"{r['estimator']} {r['agent']} x{r['strength']:g} box {r['box']:g} "
                         f"({r['exact_over_mc']:.2f} of MC)" for r in rs)

    kept = [r for r in rows if trustworthy(r)]
    checked, good = _record(kept, tol)
    fared = (f"Of the {len(rows)} estimates above, {len(kept)} pass this rule; {len(checked)} of those have a finite "
             f"Monte Carlo mean to check them by, and {len(good)} are within {tol:.0%} of it with an interval "
             "covering it" + (f" ({listed(checked)})" if checked else "") + ".")
    fresh = [r for r in rows if not r["estimator"].startswith("paper") and not trustworthy(r)]
    if fresh:
        why = {"no convergence shown (not converged, unresolved, or the coarsest box)":
               sum(r.get("converged") != "converged" for r in fresh),
               f"a finite estimate's interval wider than {NARROW:g}x": sum(r["mfpt_exact_seeds"] is not None
                                                                          and not narrow(r) for r in fresh),
               "FALSE-SAFE": sum(bool(r.get("false_safe")) for r in fresh),
               "infinite": sum(r["mfpt_exact_seeds"] is None for r in fresh)}
        verb = "fails" if len(fresh) == 1 else "fail"
        fared += (f" The {findings.count(len(fresh), 'sampled estimate')} that {verb} it {verb} on: "
                  + ", ".join(f"{k} {v}" for k, v in why.items() if v) + " (an estimate can fail on several).")
    paper = [r for r in rows if passes_checks(r) and r["estimator"].startswith("paper")]
    p_checked, p_good = _record(paper, tol)
    if p_checked:
        fared += (f" Of the paper estimator's, {len(p_checked)} pass checks 1–4 with a finite Monte Carlo mean, and "
                  f"{len(p_good)} of them are within {tol:.0%} ({listed(p_checked)}).")
    return ("**When to trust a mesh MFPT.** Read it as the robot's expected hops to a fall only if (1) it is "
            f"*converged* (it moved less than {verdict.CONVERGED_TOLERANCE:.0%} from the next coarser box, and both "
            f"boxes' intervals lie within ±{verdict.CONVERGED_TOLERANCE:.0%}, so that move is resolved), (2) its "
            f"95 % interval is narrow (upper end within {NARROW:g}x of the lower), (3) it is not FALSE-SAFE, (4) it is "
            "finite, and (5) its estimator draws pushes afresh (the sampled cell map). A mesh that never fails is "
            "not evidence of safety: it says ≥ its interval's lower end, and a short Monte Carlo probe decides. The "
            "paper's estimator models the finite push set it was built with, not the push distribution, so it can "
            "converge tightly to another number (the decomposition table measures by how much). " + fared)


def convergence(spec: dict) -> tuple[pd.DataFrame, str]:
    """MFPT against box size and push count (`make convergence`)."""
    two = twins(spec)
    cases = named_cases(spec, two)
    rows = estimate_rows(cases)
    md = _markdown(_display(rows), "MFPT convergence: estimate against box size, push count and estimator",
                   findings.block(trust_guide(rows) + "\n\n"  # the rule and how many pass it first: the headline
                                  + findings_of(rows, cases))
                   + "\n\n" + note(rows))
    ids = dict(zip((c["agent"] for c in cases), (c["agent"] for c in spec["cases"])))
    csv = _csv_frame(rows)
    csv["agent"] = csv.agent.map(ids)  # the CSV keeps each case's own name, its other one beside it
    csv.insert(1, "same_as", csv.agent.map(two))
    return csv, md


def draw_factors(mc_fresh: float | None, draws: list[dict]) -> list[tuple[float, bool] | None]:
    """The push-set factor (push-set Monte Carlo / fresh Monte Carlo) of each other draw of the push set,
    in draw order: (factor, is a lower bound: that draw's rollouts were censored), None for a draw that was
    not run. Empty without a finite fresh mean."""
    if mc_fresh is None:
        return []
    return [(d["mean"] / mc_fresh, not verdict.mc_finite(d)) if d.get("status") == "ok" else None for d in draws]


def draw_mfpts(analyses: list[dict], key: str = "mfpt_exact_seeds") -> list[float | None]:
    """The paper estimate (``key``: the exact MFPT at the seed boxes, or ``mfpt_eigen``; apexes) of each mesh
    built on another draw of the push set, in draw order: inf where that mesh never fails, None where it is
    incomplete or has no gait."""
    out: list[float | None] = []
    for r in analyses:
        ok = r.get("status") == "ok" and r.get("complete")
        est = _num(r.get(key)) if ok else None
        out.append(est if est is not None else math.inf if ok and r.get("never_fail") else None)
    return out


def over_draws(mfpts: list[float | None], intervals: list | None = None) -> tuple[float, float | None, float | None] | None:
    """The paper estimate over draws of its push set (apexes; the mesh's own draw and the others): the
    geometric mean of the draws' MFPTs and the 95 % Student-t interval of their logs, the spread between
    draws that one draw's posterior interval leaves out; with each draw's own 95 % ``intervals``, the
    variance of the logs is never taken below what those imply (``stats.geometric_mean_ci_floored``: four
    draws can agree by chance). (inf, None, None) where some draw's mesh never fails; None with fewer than
    2 draws or a draw without a complete mesh."""
    if len(mfpts) < 2 or any(m is None for m in mfpts):
        return None
    if any(math.isinf(m) for m in mfpts):
        return math.inf, None, None
    if intervals and all(ci and ci[0] and ci[0] > 0 for ci in intervals):
        return stats.geometric_mean_ci_floored(mfpts, intervals)
    return stats.geometric_mean_ci(mfpts)


def over_draws_of(analyses: list[dict], key: str = "mfpt_exact_seeds") -> tuple[float, float | None, float | None] | None:
    """``over_draws`` of the meshes' analyses (the own draw first): ``key`` the exact MFPT at the seed boxes
    (with its posterior interval ``mfpt_exact_ci``) or ``mfpt_eigen`` (``mfpt_eigen_ci``)."""
    ci = "mfpt_exact_ci" if key == "mfpt_exact_seeds" else "mfpt_eigen_ci"
    return over_draws(draw_mfpts(analyses, key), [r.get(ci) for r in analyses])


def over_draws_text(over: tuple[float, float | None, float | None] | None, mfpts: list[float | None]) -> str:
    """``over_draws`` of ``mfpts`` for a table cell: '35.3 [14.1, 88.2]', '∞ (2 of 4 draws never fail)' or 'n/a'."""
    if over is None:
        return "n/a"
    if math.isinf(over[0]):
        return f"∞ ({sum(m is not None and math.isinf(m) for m in mfpts)} of {len(mfpts)} draws never fail)"
    return f"{_g(over[0])} [{_g(over[1])}, {_g(over[2])}]"


def mesh_draw_factors(mc_fresh: float | None, analyses: list[dict]) -> list[float | None]:
    """``draw_mfpts`` ÷ the fresh Monte Carlo mean; empty without a finite one."""
    return [] if mc_fresh is None else [None if m is None else m / mc_fresh for m in draw_mfpts(analyses)]


def draws_text(values: list[float | None], fmt=lambda f: f"{f:.2f}", bounds: list[bool] | None = None) -> str:
    """A cell: per-draw values in draw order (≥: a lower bound, where ``bounds`` says so, as a censored
    draw's; ∞: that mesh never fails; n/a: none), "n/a" for no draw."""
    if not any(v is not None and not pd.isna(v) for v in values):
        return "n/a"
    return ", ".join("n/a" if v is None or pd.isna(v) else "∞" if math.isinf(v) else ("≥ " if b else "") + fmt(v)
                     for v, b in zip(values, bounds or [False] * len(values)))


def decomposition_rows(cases: list[dict]) -> list[dict]:
    """Per case and box of the paper estimator (each once: the MFPT validation's and the robustness sweep's
    may share one): each stage's MFPT, the split of its error, and the push-set factor of other draws."""
    rows, seen = [], set()
    for case in cases:
        mc = atomic.read_json(case["montecarlo"])
        push = atomic.read_json(case["montecarlo_pushset"][case["profile"]])
        draws = [atomic.read_json(p) for p in case.get("montecarlo_pushset_draws", [])]
        for box, path in sorted(case["estimators"]["paper"].items(), key=lambda kv: -float(kv[0])):
            if path in seen:
                continue
            seen.add(path)
            r = atomic.read_json(path)
            ok = r.get("status") == "ok" and r.get("complete")
            stages = {"mc_fresh": mc.get("mean") if verdict.mc_finite(mc) else None,
                      "mc_pushset": push.get("mean") if verdict.mc_finite(push) else None,
                      "chain_mc": _num((r.get("chain_mc") or {}).get("mean")) if ok and not (r.get("chain_mc") or {}).get("censored") else None,
                      "exact_seeds": _num(r.get("mfpt_exact_seeds")) if ok else None,
                      "eigen": _num(r.get("mfpt_eigen")) if ok else None}
            why = ("" if stages["mc_fresh"] is not None else
                   "Monte Carlo gives only a lower bound" if mc.get("status") == "ok" else "no gait")
            bound = push.get("mean") if push.get("status") == "ok" and push.get("censored") else None
            if not why and stages["mc_pushset"] is None:
                why = ("push-set Monte Carlo skipped beside another, censored, fresh Monte Carlo (stale: rerun it)"
                       if push.get("status") == "skipped"
                       else f"push-set Monte Carlo gives only a lower bound (factor push set ≥ {bound / stages['mc_fresh']:.3g})"
                       if bound else "no push-set Monte Carlo")
            if not why and stages["exact_seeds"] is None:
                why = "mesh never fails (false-safe)" if r.get("never_fail") else "no complete mesh"
            fs = draw_factors(stages["mc_fresh"], draws)
            run = [f for f in fs if f is not None]
            drawn = [atomic.read_json(p) for p in case.get("mesh_draws", {}).get(box, [])]
            est = mesh_draw_factors(stages["mc_fresh"], drawn)
            over = over_draws_of([r, *drawn]) if drawn and stages["mc_fresh"] else None
            ci = (r.get("mfpt_exact_ci") or [None, None]) if ok else [None, None]
            rows.append({"agent": case["agent"], "profile": case["profile"], "strength": float(case["strength"]),
                         "box": float(box), "n_states": r.get("n_states"), **stages,
                         "mc_stderr": mc.get("stderr"), "exact_lo": ci[0], "exact_hi": ci[1],
                         "montecarlo_of": case.get("montecarlo_of"), "pushset_lower": bound,
                         "pushset_censored": push.get("censored"), "pushset_n": push.get("n"), "pushset_cap": push.get("cap"),
                         **verdict.decompose(*stages.values()), "not_split": why or None,
                         "push set, other draws": draws_text([f and f[0] for f in fs], bounds=[bool(f and f[1]) for f in fs]), "draws_min": min((f for f, _ in run), default=None),
                         "draws_max": max((f for f, _ in run), default=None), "draws_bounds": sum(b for _, b in run),
                         "estimate ÷ MC, other draws": draws_text(est),
                         "draws_meshes": len(est), "draws_pushsets": len(fs),  # this case's draw counts
                         **({f"draws_over{k}": v and v / stages["mc_fresh"] for k, v in zip(("", "_lo", "_hi"), over)}
                            if over else {}),
                         **{f"draws_estimate{d}": e for d, e in enumerate(est, 1)},
                         **{f"draws_pushset{d}": f and f[0] for d, f in enumerate(fs, 1)},
                         **{f"draws_bound{d}": f and f[1] for d, f in enumerate(fs, 1)}})
    return rows


def _case_logs(split: pd.DataFrame) -> pd.DataFrame:
    """|log factor| per cause, one row per case (agent, profile, strength): a case split at several
    boxes gets its boxes' mean."""
    return split.groupby(["agent", "profile", "strength"], sort=False)[
        [f"factor {c}" for c in verdict.CAUSES]].agg(lambda f: f.map(lambda x: abs(math.log(x))).mean())


def _shares(per_case: pd.DataFrame) -> dict[str, float]:
    """Each cause's share of the summed |log factor| of ``_case_logs``' rows (one weight per case)."""
    total = float(per_case.to_numpy().sum())
    return {c: float(per_case[f"factor {c}"].sum() / total) for c in verdict.CAUSES}


def _case_label(r: dict) -> str:
    return f"{r['agent']} x{r['strength']:g}"


def dominant_sentence(df: pd.DataFrame) -> str:
    """The plain sentences naming the dominant cause, from the table: over every split case (one weight
    each), again without the agents that fall at once, and how the push-set factor varies between draws."""
    split = df[df["dominant"].notna()]
    if split.empty:
        return ("No case has finite fresh and push-set Monte Carlo means and a failing mesh, so no error could be split "
                "in full (column not split says why).")
    cases = split.drop_duplicates(["agent", "profile", "strength"]).to_dict("records")
    logs = _case_logs(split)
    mass = _shares(logs)
    top = max(mass, key=mass.get)
    f = split[f"factor {top}"]
    largest = logs.apply(lambda r: verdict.largest_cause({c[len("factor "):]: v for c, v in r.items()}), axis=1).value_counts()
    drawn = [c for c in cases if c["draws_min"] is not None and pd.notna(c["draws_min"])]
    above = sum(c["factor push set"] > c["draws_max"] for c in drawn)
    below = sum(c["factor push set"] < c["draws_min"] for c in drawn)
    out = [f"Largest cause: **{top}**, with {mass[top]:.0%} of the summed |log factor| over the "
           f"{findings.count(len(cases), 'split case')} (agent, push profile and strength; a case split at several boxes counts once, its boxes' mean)"
           + (f", each on the one draw of pushes its mesh was built on, whose push-set factor is the most extreme of "
              f"the case's draws in {above + below} of {len(drawn)} cases with other draws (below): a share of that "
              "draw's luck as much as of finite push sets" if drawn and above + below > len(drawn) / 2 else "")
           + ". "
           "A gross total: factors of opposite sign partly cancel in the net error. The largest factor of each case: "
           + ", ".join(f"{c} in {n}" for c, n in largest.items()) + f" of {len(cases)} (a ≈ b: within "
           f"{verdict.TIE:g}x of each other in |log factor|, a tie); {top}'s factor "
           f"ranges {f.min():.2f}–{f.max():.2f}. Shares: " + ", ".join(f"{c} {v:.0%}" for c, v in mass.items())
           + f". {findings.rows(len(df) - len(split))} could not be split (column not split says why)."]
    fast = [c for c in cases if c["mc_fresh"] < verdict.DEGENERATE_MC]
    if fast and len(fast) < len(cases):
        m = _shares(_case_logs(split[split["mc_fresh"] >= verdict.DEGENERATE_MC]))
        out.append(f"Without the {findings.count(len(fast), 'case')} whose rollouts fall within {verdict.DEGENERATE_MC:g} apexes on average "
                   f"({', '.join(map(_case_label, fast))}), where the chain has little to estimate: "
                   + ", ".join(f"{c} {v:.0%}" for c, v in m.items()) + f" (largest: {max(m, key=m.get)}).")
    if drawn:
        out.append("The push-set factor of the mesh's own push set against other draws of the same distribution "
                   "(each with its own push-set Monte Carlo): " + "; ".join(
                       f"{_case_label(c)} {c['factor push set']:.2f} against {c['push set, other draws']}" for c in drawn)
                   + f". The mesh's own factor is above every other draw's in {above}, below every other draw's in "
                   f"{below}, and within their range in {len(drawn) - above - below} of {len(drawn)} cases"
                   + (": the mesh's own set is the most extreme draw in most cases, so the push-set share above "
                      "measures that one draw as much as finite push sets in general." if above + below > len(drawn) / 2
                      else "."))
    return "\n\n".join(out)


def bounded_sentence(df: pd.DataFrame) -> str:
    """Rows not split only because the push-set Monte Carlo is censored, with a failing mesh: the push set's factor
    is then at least its bound ÷ the fresh mean, and the mesh's stages after it (state discretisation, chain solve)
    together at most the exact solve ÷ that bound."""
    rows = df[df["pushset_lower"].notna() & df["mc_fresh"].notna() & df["exact_seeds"].notna()].to_dict("records")
    if not rows:
        return ""
    def split(r: dict) -> str:
        push, mesh = verdict.split_at_pushset(r["mc_fresh"], r["pushset_lower"], r["exact_seeds"])
        return (f"{_case_label(r)} ({r['profile']}) box {r['box']:g}: the exact MFPT {_g(r['exact_seeds'])} is "
                f"×{push * mesh:.3g} Monte Carlo's {_g(r['mc_fresh'])}; the push set alone makes ≥ ×{push:.3g} of it "
                f"(push-set mean ≥ {_g(r['pushset_lower'])}, {int(r['pushset_censored'])} of {int(r['pushset_n'])} "
                f"rollouts reached the cap of {int(r['pushset_cap'])}), the stages after it at most ×{mesh:.3g}")

    return "Where the push-set Monte Carlo is censored its bound bounds the split: " + "; ".join(map(split, rows)) + "."


def _per_draw(r: dict, key: str) -> list:
    """A row's per-draw values ``draws_<key>1``, ``draws_<key>2``, ... in draw order, as many as its own case
    has (other cases' draws make columns too; NaN read as None)."""
    n = int(r["draws_meshes" if key == "estimate" else "draws_pushsets"])
    return [None if pd.isna(v := r[f"draws_{key}{d}"]) else v for d in range(1, n + 1)]


def _draw_case(r: dict) -> dict | None:
    """One decomposition row's paper estimate on every draw of its push set, ÷ the fresh Monte Carlo mean (the
    mesh's own draw first; inf: that mesh never fails; None: no complete mesh), with what the mesh adds to
    each draw's pushes (estimate ÷ that draw's own push-set Monte Carlo, where that one is not a bound), the
    own draw's posterior interval and the interval over draws (``over_draws``), each ÷ Monte Carlo. None
    for a row without mesh draws, a finite Monte Carlo mean or a failing own mesh."""
    est, push = _per_draw(r, "estimate"), _per_draw(r, "pushset")
    if not est or not verdict.finite(r["exact_seeds"]) or not verdict.finite(r["mc_fresh"]):
        return None
    mc = {"status": "ok", "mean": r["mc_fresh"], "stderr": r["mc_stderr"], "censored": 0}
    ests = [r["exact_seeds"] / r["mc_fresh"]] + est
    bounds = [False] + [bool(b) for b in _per_draw(r, "bound")]
    added = [e / p for e, p, b in zip(ests, [r["factor push set"]] + push, bounds)
             if e is not None and math.isfinite(e) and verdict.finite(p) and not b]
    o = r.get("draws_over")  # over the draws, ÷ MC: NaN where the row has none, inf (no interval) where some draw never fails
    over = None if o is None or pd.isna(o) else tuple(
        None if v is None or pd.isna(v) else v for v in (o, r["draws_over_lo"], r["draws_over_hi"]))
    own_ci = [r["exact_lo"], r["exact_hi"]] if verdict.finite(r["exact_lo"]) else None
    return {"label": f"{_case_label(r)} box {r['box']:g}", "profile": r["profile"], "ests": ests, "added": added,
            "over": over, "own_covers": verdict.covers(own_ci, mc),
            "over_covers": verdict.covers([over[1] * r["mc_fresh"], over[2] * r["mc_fresh"]], mc)
            if over and over[1] is not None else None,
            "fast": r["mc_fresh"] < verdict.DEGENERATE_MC}


def _widths(cases: list[dict]) -> str:
    """The range of upper ÷ lower end of the cases' intervals over draws: 'its upper end ×1.6–×6.8 its lower'."""
    w = [c["over"][2] / c["over"][1] for c in cases if c["over"] and c["over"][1]]
    return f"its upper end ×{min(w):.1f}–×{max(w):.1f} its lower"


def _ratio_span(fs: list[float]) -> str:
    return f"×{max(fs) / min(fs):.1f}" if len(fs) > 1 else "n/a"


def mesh_draw_findings(df: pd.DataFrame, tol: float = verdict.WITHIN_MC) -> str:
    """The paper mesh rebuilt on other draws of its push set, from the decomposition rows: a headline over the
    cases whose rollouts last ``verdict.DEGENERATE_MC`` apexes or more (the estimate over the draws, with its interval
    between draws, against the own draw alone and its posterior interval; how often the own draw is the
    farthest; which cases share one draw), and a table of every case. Empty without mesh draws."""
    rows = [c for c in map(_draw_case, df.to_dict("records")) if c]
    if not rows:
        return ""
    cases = [c for c in rows if not c["fast"]]
    n = len(cases)
    over_near = sum(bool(c["over"]) and math.isfinite(c["over"][0]) and abs(c["over"][0] - 1) <= tol for c in cases)
    own_near = sum(abs(c["ests"][0] - 1) <= tol for c in cases)
    # strictly the farthest: ties, and never-failing or missing draws, count against the own draw
    far = sum(all(e is None or abs(math.log(c["ests"][0])) > abs(math.log(e)) for e in c["ests"][1:])
              and any(e is not None for e in c["ests"][1:]) for c in cases)
    shared = pd.Series([c["profile"] for c in cases]).value_counts()
    shared = shared[shared > 1]
    fin = [c["over"][0] for c in cases if c["over"] and math.isfinite(c["over"][0])]
    meets = f"meets Monte Carlo's mean ± {verdict.MC_SE:g} SE"
    head = (f"The paper mesh rebuilt on other draws of its push set (the same seeds, strength and box). Over the "
            f"{findings.count(n, 'case')} whose rollouts last {verdict.DEGENERATE_MC:g} apexes or more on average, the estimate over the draws "
            f"(geometric mean) is within {tol:.0%} of Monte Carlo in {over_near}"
            + (f" and above it in {sum(f > 1 for f in fin)} of the {len(fin)} finite ones ({min(fin):.2f}–{max(fin):.2f}"
               " of Monte Carlo)" if fin else "")
            + f", and its interval between draws {meets} in {sum(bool(c['over_covers']) for c in cases)}; the own draw "
            f"alone is within {tol:.0%} in {own_near} and its posterior interval {meets} in "
            f"{sum(bool(c['own_covers']) for c in cases)} of {n}. The own draw is strictly the farthest from Monte Carlo "
            f"of its case's draws in {far} of {n}"
            + ("; " + ", ".join(f"{k} of them use one profile's draws ({p})" for p, k in shared.items())
               + ": the same push sets in every one of those cases, so they are those few draws seen again, not "
                 "independent evidence" if len(shared) else "")
            + "." + (f" The interval between draws is wide ({_widths(cases)}): {len(cases[0]['ests'])} draws leave "
                     "the Student-t quantile large, and each draw's posterior variance floors the spread."
                     if any(c["over"] and c["over"][1] for c in cases) else "")
            + " The estimate over draws measures what a single draw hides; it keeps the paper estimator's bias, and "
            "at one box with wide intervals it passes the trust rule (MFPT convergence section) no more than one draw "
            "does. (That rule admits only an estimator that draws its pushes afresh, the sampled cell map, by construction: it is no evidence for that estimator.)")
    lines = ["| case | own draw | other draws | over the draws [95 %] | ÷ own push-set MC, span | estimate, span |",
             "|---|---|---|---|---|---|"]
    for c in rows:
        o = c["over"]
        over = ("n/a" if o is None else "∞" if math.isinf(o[0]) else f"{o[0]:.2f} [{o[1]:.2f}, {o[2]:.2f}]")
        finite = [e for e in c["ests"] if e is not None and math.isfinite(e)]
        lines.append(f"| {c['label']}{' (falls at once)' if c['fast'] else ''} | {c['ests'][0]:.2f} | "
                     f"{draws_text(c['ests'][1:])} | {over} | {_ratio_span(c['added'])} | {_ratio_span(finite)} |")
    legend = ("Estimate ÷ fresh Monte Carlo mean. over the draws: the geometric mean over the own draw and the others "
              "with the Student-t 95 % interval of their logs (∞: some draw's mesh never fails); ÷ own push-set MC: "
              "each draw's estimate over the Monte Carlo drawing only from that draw's pushes (what the mesh adds to "
              "its pushes; draws whose push-set Monte Carlo is censored left out), its spread (max ÷ min) over the "
              "draws beside the estimate's: where it is the narrower, the estimate follows the draw of its pushes.")
    return head + "\n\n" + "\n".join(lines) + "\n\n" + legend


def shared_mc_note(df: pd.DataFrame) -> str:
    """' mc_fresh of <case>: <whose Monte Carlo>.' for the rows that read another case's fresh Monte Carlo."""
    of = df[df["montecarlo_of"].notna()].drop_duplicates(["agent", "profile", "strength"])
    return "".join(f" mc_fresh of {_case_label(r)} ({r['profile']}): {r['montecarlo_of']}, the same agent, strength and "
                   "push distribution." for r in of.to_dict("records"))


def decomposition(spec: dict) -> tuple[pd.DataFrame, str]:
    """The paper estimator's MFPT error against Monte Carlo, split into causes, for every case."""
    df = pd.DataFrame(decomposition_rows(spec["cases"]))
    show = df.copy()
    show["strength"] = show["strength"].map(_g)
    show["box"] = show["box"].map(_g)
    for c in ("mc_fresh", "mc_pushset", "chain_mc", "exact_seeds", "eigen"):
        show[c] = show[c].map(lambda v: _g(v) if v is not None and pd.notna(v) else "n/a")
    show["mc_pushset"] = [f"≥ {_g(b)}" if pd.notna(b) else v for v, b in zip(show["mc_pushset"], df["pushset_lower"])]
    for c in verdict.CAUSES:
        show[f"factor {c}"] = show[f"factor {c}"].map(lambda v: f"{v:.2f}" if pd.notna(v) else "n/a")
        show[f"share {c}"] = show[f"share {c}"].map(lambda v: f"{v:.0%}" if pd.notna(v) else "n/a")
    drawn = ["push set, other draws", "estimate ÷ MC, other draws"]
    hidden = ["mc_stderr", "exact_lo", "exact_hi", "montecarlo_of", "pushset_lower", "pushset_censored", "pushset_n",
              "pushset_cap"]
    cols = [c for c in show.columns if not c.startswith("draws_") and c not in drawn + hidden]
    at = cols.index("factor push set") + 1
    if any(any(c.get("mesh_draws", {}).values()) for c in spec["cases"]):
        cols.insert(at, drawn[1])
    if any(c.get("montecarlo_pushset_draws") for c in spec["cases"]):
        cols.insert(at, drawn[0])
    show = show[cols].fillna("-")
    sentences = "\n\n".join(t for t in (dominant_sentence(df), bounded_sentence(df), mesh_draw_findings(df)) if t)
    legend = {drawn[0]: "push set, other draws: the push-set factor with other draws of the same push distribution (the "
                        "profile's seed + 1, + 2, ...; each its own push-set Monte Carlo, the same rollouts and cap; ≥: its "
                        "rollouts were censored), in draw order: the spread one draw of the set leaves in its factor.",
              drawn[1]: "estimate ÷ MC, other draws: the exact MFPT at the seed boxes of the paper mesh built on each of "
                        "those draws instead, over the fresh Monte Carlo mean, in draw order (config mfpt.mesh_draws: the "
                        "MFPT validation's cases at their coarsest box; robustness.mesh_draws: the sweep's)."}
    note = (findings.block(sentences) + "\n\nStages, one change each: mc_fresh, Monte Carlo with a fresh push every apex "
            "(the truth); mc_pushset, the same drawing only from the profile's own fixed pushes (the mesh's); "
            "chain_mc, Monte Carlo of the mesh's chain from the seed boxes, which for one representative per box "
            "is the snapped process (true dynamics from each box's representative); exact_seeds, the exact solve "
            "at the seed boxes; eigen, 1/(1 - λ₂). factor: stage / previous stage; share: |log factor| over the "
            "sum of |log factors|; dominant: the cause of the largest (a ≈ b: the next within " + f"{verdict.TIE:g}" + "x of it, a tie). The four factors multiply to eigen ÷ mc_fresh, the paper's estimate; the first "
            "three to exact_seeds ÷ mc_fresh, the estimate the other MFPT tables show: start states is the step from "
            "the exact solve at the seed boxes to the quasi-stationary 1/(1 - λ₂), no part of the exact estimate's "
            "error." + "".join(" " + legend[c] for c in drawn if c in cols)
            + (" mc_pushset ≥: its rollouts were censored, a lower bound (the row's not split gives the push set's "
               "factor it bounds)." if df["pushset_lower"].notna().any() else "") + shared_mc_note(df)
            + published_draws_sentence(spec))
    return df, _markdown(show, "Where the mesh MFPT's error comes from", note)


def _markdown(df: pd.DataFrame, title: str, note: str) -> str:
    cols = list(df.columns)
    lines = [f"# {title}", "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines + ["", note]) + "\n"
