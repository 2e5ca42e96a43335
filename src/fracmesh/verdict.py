"""Verdicts on a mesh MFPT: converged, false-safe, consistent with Monte Carlo, and the split of its
error against Monte Carlo into causes.

Pure functions of numbers (an analysis JSON's fields, a Monte Carlo summary's). A mesh MFPT is
never shown bare: with its 95 % posterior interval (``fracmesh.markov.posterior``) and these flags.
The error split is multiplicative, one change per stage: Monte Carlo with fresh pushes (truth) ->
Monte Carlo drawing from the profile's own push set (cause: the push set) -> Monte Carlo of the
mesh's chain from the seed boxes, which for a one-representative mesh is exactly the snapped
process (cause: state discretisation) -> the exact solve at the seed boxes (cause: the chain's
solve; only sampling noise) -> 1/(1 - lambda_2), the quasi-stationary value (cause: start
states). Each cause's share is |log factor| / sum of |log factors|.
"""

from __future__ import annotations

import math

CONVERGED_TOLERANCE = 0.10  # a move between two successive boxes below this (and resolved) is converged

CAUSES = ("push set", "state discretisation", "chain solve", "start states")


def finite(x: float | None) -> bool:
    return x is not None and math.isfinite(x)


def _half_width(est: float, ci: list[float] | None) -> float:
    """The larger side of a 95 % interval around ``est``, relative to ``est`` (inf without one)."""
    if not ci or not all(finite(c) for c in ci):
        return math.inf
    return max(est - ci[0], ci[1] - est) / abs(est)


def converged(estimates: list[float | None], intervals: list[list[float] | None],
              tol: float = CONVERGED_TOLERANCE) -> list[str | None]:
    """Per box, boxes ordered coarse to fine, the move from the previous (coarser) box's estimate:
    "converged" where it is below ``tol`` of the estimate and both boxes' 95 % intervals lie within
    ±``tol`` (so a move of that size is resolved); "not converged" where it is at least ``tol`` and the
    two intervals do not meet (a move beyond both estimates' noise); else "unresolved" (the intervals
    are too wide to tell). An estimate that is not finite (a mesh that never fails) but has an interval
    moves without bound: "not converged" if the intervals do not meet, else "unresolved". None for the
    coarsest box, and where either box has neither a finite estimate nor an interval (no complete mesh)."""
    out: list[str | None] = [None]
    for (prev, cur), (ci_prev, ci_cur) in zip(zip(estimates, estimates[1:]), zip(intervals, intervals[1:])):
        apart = bool(ci_prev and ci_cur and (ci_cur[0] > ci_prev[1] or ci_cur[1] < ci_prev[0]))
        if not (finite(prev) and finite(cur) and cur):
            out.append(("not converged" if apart else "unresolved") if ci_prev and ci_cur else None)
            continue
        move = abs(cur - prev) / abs(cur)
        noise = max(_half_width(prev, ci_prev), _half_width(cur, ci_cur))
        out.append("converged" if move < tol and noise < tol else "not converged" if move >= tol and apart
                   else "unresolved")
    return out


def mc_falls(mc: dict) -> bool:
    """Some Monte Carlo rollout fell (one that is not censored)."""
    return mc.get("status") == "ok" and (mc.get("n") or 0) > (mc.get("censored") or 0)


def false_safe(analysis: dict, mc: dict) -> bool | None:
    """The mesh says some states never fail, while Monte Carlo of the same agent and push falls.
    None where the mesh is missing or incomplete."""
    if analysis.get("status") != "ok" or not analysis.get("complete"):
        return None
    return bool((analysis.get("never_fail") or 0) > 0 and mc_falls(mc))


def mc_finite(mc: dict) -> bool:
    """A Monte Carlo mean that is an estimate, not a lower bound (no rollout censored)."""
    return mc.get("status") == "ok" and (mc.get("censored") or 0) == 0 and finite(mc.get("mean"))


MC_SE = 2.0  # Monte Carlo's own uncertainty: its mean ± this many standard errors
DEGENERATE_MC = 2.0  # a fresh Monte Carlo mean below this many apexes: the agent falls at once


def covers(ci: list[float] | None, mc: dict) -> bool | None:
    """Does the interval meet the Monte Carlo mean ± MC_SE standard errors (an uncensored mean), or, for a
    censored Monte Carlo (a lower bound), reach above its lower end (mean - MC_SE standard errors)?"""
    if not ci or mc.get("status") != "ok":
        return None
    se = MC_SE * (mc.get("stderr") or 0.0)
    if mc_finite(mc):
        return bool(ci[0] <= mc["mean"] + se and ci[1] >= mc["mean"] - se)
    return bool(ci[1] >= mc["mean"] - se)


WITHIN_MC = 0.15  # an estimate within this share of an uncensored Monte Carlo mean is on it (the pages' 15 % band)
WIDE_INTERVAL = 10.0  # a 95 % interval whose ends are this far apart (hi / lo) says little about the MFPT


def _two_digits(x: float) -> str:
    """Two significant digits, trailing zeros kept, whole numbers from 10: 0.30, 2.6, 35, 150."""
    return f"{x:.0f}" if x >= 10 else f"{x:#.2g}".rstrip(".")


def accuracy(estimate: float | None, ci: list[float] | None, mc: dict) -> list[str]:
    """Words on how far an estimate is from Monte Carlo, whatever its interval: '2.6x MC' / '0.30x MC' where it
    lies outside ±``WITHIN_MC`` of an uncensored mean (a censored mean bounds only an estimate below it:
    '≤ 0.5x MC'), and 'interval 70x wide' where a finite estimate's interval ends are ``WIDE_INTERVAL`` or more apart
    (a mesh that never fails is FALSE-SAFE or safe, not wide), so that a
    verdict '-' (the interval meets Monte Carlo) is not read as an estimate close to it."""
    out = []
    if finite(estimate) and mc.get("status") == "ok" and finite(mc.get("mean")) and mc["mean"] > 0:
        r = estimate / mc["mean"]
        if mc_finite(mc) and abs(math.log(r)) > math.log(1 + WITHIN_MC):
            out.append(f"{_two_digits(r)}x MC")
        elif not mc_finite(mc) and r < 1 / (1 + WITHIN_MC):
            out.append(f"≤ {_two_digits(r)}x MC")
    if finite(estimate) and ci and all(finite(c) for c in ci) and ci[0] > 0 and ci[1] / ci[0] >= WIDE_INTERVAL:
        out.append(f"interval {_two_digits(ci[1] / ci[0])}x wide")
    return out


ACCURACY_NOTE = (f"r x MC: the exact MFPT is r times the Monte Carlo mean, outside ±{WITHIN_MC:.0%} of it, whatever its "
                 "interval (≤ r x MC: below a censored mean, a lower bound, by at least that); interval N x wide: its "
                 f"95 % interval's ends are N ≥ {WIDE_INTERVAL:g} times apart, so that its meeting Monte Carlo says "
                 "little. ")


def split_at_pushset(mc_fresh: float, mc_pushset: float, estimate: float) -> tuple[float, float]:
    """A mesh estimate's error ÷ the fresh Monte Carlo, split at the push-set Monte Carlo (rollouts drawing only the
    mesh's own pushes): (push set's factor mc_pushset / mc_fresh, the mesh's factor estimate / mc_pushset), whose
    product is estimate / mc_fresh. A censored push-set mean (a lower bound) bounds the first from below and the
    second from above. All in apexes."""
    return mc_pushset / mc_fresh, estimate / mc_pushset


TIE = 1.1  # a cause is the largest only where its |log factor| is at least this times the next one's


def largest_cause(logs: dict[str, float]) -> str:
    """The cause with the largest |log factor|, or 'A ≈ B' where the next one's is within ``TIE`` of it (a tie:
    1.66 against 1.66 names no cause)."""
    first, second = sorted(logs, key=logs.get, reverse=True)[:2]
    return first if logs[first] >= TIE * logs[second] else f"{first} ≈ {second}"


def decompose(mc_fresh: float | None, mc_pushset: float | None, chain_mc: float | None,
              exact_seeds: float | None, eigen: float | None) -> dict[str, float | str | None]:
    """Factors of each cause (stage / previous stage), their shares of the total |log| error, and
    the dominant cause. All arguments are MFPTs in steps; a non-finite stage leaves its factor None
    and the shares None."""
    stages = [mc_fresh, mc_pushset, chain_mc, exact_seeds, eigen]
    factors: dict[str, float | None] = {}
    for cause, a, b in zip(CAUSES, stages, stages[1:]):
        factors[cause] = b / a if finite(a) and finite(b) and a > 0 else None
    logs = {c: abs(math.log(f)) for c, f in factors.items() if f is not None and f > 0}
    total = sum(logs.values())
    out: dict[str, float | None] = {f"factor {c}": factors[c] for c in CAUSES}
    complete = len(logs) == len(CAUSES) and total > 0
    for c in CAUSES:
        out[f"share {c}"] = logs[c] / total if complete else None
    out["dominant"] = largest_cause(logs) if complete else None
    return out
