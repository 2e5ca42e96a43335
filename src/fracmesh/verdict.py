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

CONVERGED_TOLERANCE = 0.10  # an estimate moving less than this between two successive boxes is converged

CAUSES = ("push set", "state discretisation", "chain solve", "start states")


def finite(x: float | None) -> bool:
    return x is not None and math.isfinite(x)


def converged(estimates: list[float | None], tol: float = CONVERGED_TOLERANCE) -> list[bool | None]:
    """Per box, boxes ordered coarse to fine: does the estimate differ from the previous (coarser)
    box's by less than ``tol`` of itself? None for the coarsest box, and where either is not finite."""
    out: list[bool | None] = [None]
    for prev, cur in zip(estimates, estimates[1:]):
        out.append(bool(abs(cur - prev) < tol * abs(cur)) if finite(prev) and finite(cur) and cur else None)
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


def covers(ci: list[float] | None, mc: dict) -> bool | None:
    """Does the interval meet the Monte Carlo mean ± MC_SE standard errors (an uncensored mean), or, for a
    censored Monte Carlo (a lower bound), reach above its lower end (mean - MC_SE standard errors)?"""
    if not ci or mc.get("status") != "ok":
        return None
    se = MC_SE * (mc.get("stderr") or 0.0)
    if mc_finite(mc):
        return bool(ci[0] <= mc["mean"] + se and ci[1] >= mc["mean"] - se)
    return bool(ci[1] >= mc["mean"] - se)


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
    out["dominant"] = max(logs, key=logs.get) if complete else None
    return out
