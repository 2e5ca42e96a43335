"""E[min(T, cap)] in words: a mesh chain's mean apexes to failure with every rollout stopped at the Monte
Carlo's cap, against the capped rollouts' mean, which is that number (a censored rollout counts the cap), so no
censoring drops a row.

Reads a frame of table rows (the robustness sweep's, ``tables.robustness``, or the MFPT tables' estimate rows,
``mfpt_tables.estimate_rows``) with the chain's value and 95 % posterior interval, the rollouts' mean, standard error,
count, censored count and cap; writes findings sentences. Apexes throughout.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fracmesh import findings, verdict
from fracmesh.montecarlo import share_fallen

FEW_FALLS = 10  # below this many falls a mean ± MC_SE SE cannot tell a chain that never fails from one that does


def _name(r: dict) -> str:
    """A row as a sentence names it: its ``label``, else 'agent xstrength'."""
    return r["label"] if "label" in r else f"{r['agent']} x{r['strength']:g}"


def sentences(df: pd.DataFrame, est: str = "") -> list[str]:
    """The mesh chain's mean apexes to failure stopped at the Monte Carlo's cap, E[min(T, cap)], against the
    rollouts' mean, which is it for the rollouts' start (``mfpt_tables.restricted_cells``), over every row with both,
    censored or not. Where FEW_FALLS or more rollouts fell and they last DEGENERATE_MC apexes or more: how many lie
    above (optimistic), below or within the mean ± MC_SE standard errors, each row's ratio named; the rows with fewer
    falls (where ± MC_SE SE passes a chain that never fails: with d falls in n, whenever d <= 4n / (n + 3)), those
    falling at once and those where none fell, each apart; and the rows whose chain starts otherwise than the
    rollouts. ``est``: another estimator's columns (``tables.estimate_cells``: ``{est}_restricted``, ...), else
    ``restricted_mesh``, ...; a row is named by its ``label`` where the frame has one, else "agent xstrength"."""
    col, who = (f"{est}_restricted", f"the {est} mesh's") if est else ("restricted_mesh", "the mesh's")
    lo, hi = (f"{est}_restricted_lo", f"{est}_restricted_hi") if est else ("restricted_lo", "restricted_hi")
    if col not in df or "mc_cap" not in df:
        return []
    both = df[df[col].notna() & df.mc_mean.notna()]
    if not len(both):
        return []
    lacking = int((df[col].isna() & df.mc_mean.notna()).sum())  # analyses without E[min(T, cap)] (older, incomplete)
    falls = both.mc_n - both.mc_censored
    se = verdict.MC_SE * both.mc_stderr
    side = np.where(both[col] > both.mc_mean + se, "optimistic", np.where(both[col] < both.mc_mean - se, "pessimistic",
                                                                         "within"))
    at_once = (falls > 0) & (both.mc_mean < verdict.DEGENERATE_MC)
    few, none = (falls > 0) & (falls < FEW_FALLS) & ~at_once, falls == 0
    main = ~at_once & ~few & ~none

    def named(mask, extra) -> str:
        return "; ".join(f"{_name(r)} {extra(r, sd)}" for r, sd in zip(both[mask].to_dict("records"), side[mask.to_numpy()]))

    def ratio(r: dict, sd: str) -> str:
        return f"{r[col] / r['mc_mean']:.2f}"

    def fell(r: dict, sd: str) -> str:
        return f"{r['mc_n'] - r['mc_censored']:g} of {r['mc_n']:g}"

    text = (f"- Mean apexes to failure with every rollout stopped at the cap, E[min(T, cap)], {who} chain against the "
            f"rollouts' mean, which is it (a censored rollout counts the cap): {findings.rows(len(both))}, "
            f"{int((both.mc_censored > 0).sum())} of them with censored rollouts, none left out for censoring"
            + (f"; not counted: {findings.rows(lacking)} with a Monte Carlo but no such chain value (an incomplete mesh, "
               "or an analysis written before it was kept), so these rows are not the whole table." if lacking else "."))
    if main.any():
        n_side = {k: int((side[main.to_numpy()] == k).sum()) for k in ("optimistic", "pessimistic", "within")}
        text += (f" Where {FEW_FALLS} or more rollouts fell and they last {verdict.DEGENERATE_MC:g} apexes or more "
                 f"({findings.rows(int(main.sum()))}) it lies above the mean + {verdict.MC_SE:g} SE (optimistic) in "
                 f"{n_side['optimistic']}, below the mean - {verdict.MC_SE:g} SE in {n_side['pessimistic']}, within them "
                 f"in {n_side['within']}; mesh ÷ MC: {named(main, ratio)}")
        kept = both[main & both[lo].notna()] if lo in both else both.iloc[:0]
        if len(kept):
            band = verdict.MC_SE * kept.mc_stderr
            meets = int(((kept[hi] >= kept.mc_mean - band) & (kept[lo] <= kept.mc_mean + band)).sum())
            text += f"; its 95 % posterior interval meets the mean ± {verdict.MC_SE:g} SE in {meets} of {len(kept)}"
        text += "."
    if few.any():
        text += (f" With fewer than {FEW_FALLS} falls ({named(few, fell)})"
                 f" the mean ± {verdict.MC_SE:g} SE passes even a chain that never fails: read P(fall within k) there.")
    if at_once.any():
        odd = at_once & (side != "within")
        text += (f" Where the rollouts fall at once (mean below {verdict.DEGENERATE_MC:g} apexes, "
                 f"{findings.rows(int(at_once.sum()))}) it is within in {int((at_once & ~odd).sum())}"
                 + (f", not in {named(odd, lambda r, sd: f'{ratio(r, sd)} ({sd})')}" if odd.any() else "") + ".")
    if none.any():  # cap - E[min(T, cap)] <= cap x P(fall within cap), which the rollouts bound by share_fallen
        rows = both[none]
        short = 1 - rows[col] / rows.mc_cap
        late = [_name(r) for r, sh in zip(rows.to_dict("records"), short)
                if sh > share_fallen(int(r["mc_n"]), int(r["mc_n"]))[2]]
        text += (f" Where none fell ({findings.rows(len(rows))}, the mean is the cap) "
                 + ("no chain falls within the cap either: agreement at the cap, not safety." if (short == 0).all() else
                    f"the chain falls short of the cap by no more than the rollouts allow (the exact 95 % bound on a "
                    f"fall within the cap) in {len(rows) - len(late)}" + (f", not in {', '.join(late)} (pessimistic)"
                                                                          if late else "") + "."))
    starts = f"{est}_start_differs" if est else "start_differs"
    if starts in both and both[starts].eq(True).any():
        differ = both[both[starts].eq(True)]
        where = ("; ".join(differ.label) if "label" in differ else "; ".join(
            f"{a} at {', '.join(f'x{g:g}' for g in rows.strength)}" for a, rows in differ.groupby("agent", sort=False)))
        text += (f" In {findings.rows(len(differ))} ({where}) the chain starts each "
                 "seed box once while the rollouts start round robin over the seed states, which those boxes hold in "
                 "unequal counts: the two measure different starts (config chain.start: seed_states starts the chain "
                 "as the rollouts do; benchmarks/start_weighting.py measures the difference).")
    kept_any = lo in both and both[lo].notna().any()
    return [text + " The verdicts compare the chain's point: 'optimistic' says where the point lies, not that its "
            "posterior misses" + (" (its interval says that)." if kept_any else ".")]
