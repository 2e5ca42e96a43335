"""Monte Carlo steps to failure, over any batched step function (the mesh's contract).

At every step each live rollout draws a fresh disturbance; a rollout ends when
``step`` reports failure, or is censored at ``cap`` steps. Censored rollouts are
not failures: with any censored, the mean is reported as a lower bound. A run may
have a second stage (``second_stage``): more rollouts where the first stage fell
early, sized from the first stage alone, so that a case costs at most what one
that never falls costs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fracmesh.mesh import StepFn

Sampler = Callable[[np.random.Generator, int], np.ndarray]
# Apexes within which a Monte Carlo summary counts its falls and a mesh analysis gives its chain's chance of a
# fall (``markov.fall_within``): the caps the tables compare at (the robustness sweep's 100, the MFPT cases' 500
# to 2000) and the decades between.
FALL_HORIZONS = (10, 20, 50, 100, 200, 500, 1000, 2000)


@dataclass(frozen=True)
class MonteCarlo:
    """steps (R,): transitions up to and including the failing one (or cap);
    censored (R,) bool; lost_apex: how many of the failures were a lost apex (no apex within the step
    map's limit while upright) rather than a fall, where the step function counts them (else None).
    Summary statistics are over all rollouts."""

    steps: np.ndarray
    censored: np.ndarray
    cap: int
    lost_apex: int | None = None
    stages: tuple[int, ...] | None = None  # rollouts per stage (``then``), None for one stage

    @property
    def n(self) -> int:
        return len(self.steps)

    @property
    def n_censored(self) -> int:
        return int(self.censored.sum())

    @property
    def mean(self) -> float:
        return float(self.steps.mean())

    @property
    def std(self) -> float:
        return float(self.steps.std(ddof=1)) if self.n > 1 else 0.0

    @property
    def stderr(self) -> float:
        return self.std / np.sqrt(self.n) if self.n > 1 else float("inf")

    @property
    def lower_bound(self) -> bool:
        """True when some rollouts were censored: the true mean is larger than ``mean``."""
        return self.n_censored > 0

    def falls_within(self, horizons: tuple[int, ...] = FALL_HORIZONS) -> dict:
        """Rollouts that fell within k apexes, for each k of ``horizons`` up to the cap (a censored rollout
        never fell within it): {"apexes": [k...], "falls": [count...]}, the Monte Carlo's survival curve."""
        ks = [k for k in horizons if k <= self.cap]
        fell = self.steps[~self.censored]
        return {"apexes": ks, "falls": [int(np.sum(fell <= k)) for k in ks]}

    def then(self, more: MonteCarlo) -> MonteCarlo:
        """This run followed by ``more`` (a later stage at the same cap): one sample of both stages' rollouts."""
        if more.cap != self.cap:
            raise ValueError(f"a later stage must keep the cap ({self.cap}), got {more.cap}")
        lost = None if self.lost_apex is None or more.lost_apex is None else self.lost_apex + more.lost_apex
        return MonteCarlo(np.concatenate([self.steps, more.steps]), np.concatenate([self.censored, more.censored]),
                          self.cap, lost, (*(self.stages or (self.n,)), *(more.stages or (more.n,))))

    def summary(self) -> dict:
        out = {"n": self.n, "mean": self.mean, "std": self.std, "stderr": self.stderr, "cap": self.cap,
               "censored": self.n_censored, "lower_bound": self.lower_bound, "lost_apex": self.lost_apex,
               "falls_within": self.falls_within()}
        return {**out, "stages": list(self.stages)} if self.stages else out


def second_stage(first: MonteCarlo, max_rollouts: int) -> int:
    """Rollouts to add to ``first`` (n rollouts at cap C): the apexes a case that never falls would have
    spent, n x C, less those spent, at ``first``'s mean apexes per rollout, and at most ``max_rollouts`` in
    all; 0 unless that at least doubles n (the rollouts "fell early": they spent under half the budget),
    so a case where nearly every rollout reached the cap keeps its one-stage run. Where rollouts fall early
    the interval around the chance of a fall within k narrows at no more cost than a safe case. The size
    depends on the first stage only; given it, the added rollouts are independent of the first, so both
    stages pool as one sample (a two-stage design; as the size depends on the first stage's mean, the pooled
    mean is biased by about that mean's variance over the cap, far below its standard error)."""
    spare = first.n * first.cap - int(first.steps.sum())
    more = int(max(0, min(max_rollouts - first.n, spare // max(first.mean, 1.0))))
    return more if more >= first.n else 0


def falls_within_of(summary: dict) -> dict | None:
    """A Monte Carlo summary's survival counts (``MonteCarlo.falls_within``): its own, or, for a summary written
    before it kept them, zeros where every rollout reached the cap (nothing fell within it); else None."""
    if summary.get("falls_within"):
        return summary["falls_within"]
    if summary.get("status") == "ok" and summary.get("n") and summary.get("censored") == summary["n"]:
        ks = [k for k in FALL_HORIZONS if k <= summary["cap"]]
        return {"apexes": ks, "falls": [0] * len(ks)}
    return None


def fall_rate(mean: float, n: int, censored: int, level: float = 0.95) -> tuple[float, float, float]:
    """Falls per apex of ``n`` rollouts (``mean`` apexes each, ``censored`` of them still hopping at the cap):
    d falls over T = ``mean`` x n apexes, d / T, with the exact Poisson ``level`` interval
    [chi2(a/2; 2d) / 2T, chi2(1 - a/2; 2d + 2) / 2T]. Without a fall the lower end is 0 and the upper end
    bounds the rate. Read as a constant rate, P(a fall within N apexes) = 1 - exp(-N x rate)."""
    from scipy.stats import chi2

    falls, total, a = n - censored, mean * n, 1 - level
    lo = chi2.ppf(a / 2, 2 * falls) / (2 * total) if falls else 0.0
    return falls / total, float(lo), float(chi2.ppf(1 - a / 2, 2 * falls + 2) / (2 * total))


def resolution(n: int, cap: int, level: float = 0.95) -> float:
    """The MFPT above which ``n`` rollouts that all reached ``cap`` apexes cannot tell a gait from one that never
    falls: the inverse of the fall rate's exact ``level`` upper bound with no fall in n x cap apexes
    (``fall_rate``), n cap / 3.69 at 95 %."""
    return 1 / fall_rate(cap, n, n, level)[2]


def share_fallen(n: int, standing: int, level: float = 0.95) -> tuple[float, float, float]:
    """The share of ``n`` rollouts that fell within a horizon (``standing`` of them still hopping at it: at the
    cap, the censored ones), with its exact Clopper-Pearson ``level`` interval: a measured chance of a fall
    within the horizon, no rate assumed and no censoring to bound (every rollout fell within it or did not)."""
    from scipy.stats import beta

    falls, a = n - standing, 1 - level
    lo = float(beta.ppf(a / 2, falls, standing + 1)) if falls else 0.0
    hi = float(beta.ppf(1 - a / 2, falls + 1, standing)) if standing else 1.0
    return falls / n, lo, hi


def dkw_halfwidth(n: int, level: float = 0.95) -> float:
    """Half-width of the simultaneous ``level`` band around the share of ``n`` rollouts fallen within k, at every
    k up to the cap at once: the Dvoretzky-Kiefer-Wolfowitz inequality with Massart's constant, P(sup_k |F_n(k) -
    F(k)| > e) <= 2 exp(-2 n e^2), so e = sqrt(ln(2 / (1 - level)) / 2n) (0.043 for 1000 rollouts). Wider than
    each pointwise interval, but one statement about the whole survival curve, not one per horizon."""
    return math.sqrt(math.log(2 / (1 - level)) / (2 * n))


def exponential_fit(mean: float, n: int, censored: int, level: float = 0.95) -> tuple[float, float, float] | None:
    """MFPT from censored rollouts under a constant fall rate: the exponential MLE T / d (T the total
    steps of all ``n`` rollouts, ``mean`` x n; d = n - ``censored`` falls), 1 / ``fall_rate``, with that
    rate's exact ``level`` interval inverted, [2T / chi2(1 - a/2; 2d + 2), 2T / chi2(a/2; 2d)]. A model, not
    a measurement: it extrapolates the falls seen before the cap. None without a fall."""
    if n - censored <= 0:
        return None
    rate, lo, hi = fall_rate(mean, n, censored, level)
    return 1 / rate, 1 / hi, 1 / lo


def steps_to_failure(
    step: StepFn,
    starts: np.ndarray,
    sampler: Sampler,
    rng: np.random.Generator,
    cap: int,
    progress: bool = False,
) -> MonteCarlo:
    """Run rollouts from ``starts`` (R, n) with a fresh ``sampler(rng, live)`` (live, k) each step."""
    from tqdm import tqdm

    if cap < 1:
        raise ValueError(f"cap must be >= 1, got {cap}")
    states = np.array(starts, dtype=np.float64)
    if states.ndim != 2 or len(states) == 0:
        raise ValueError(f"starts must be a non-empty (R, n) array, got shape {states.shape}")
    r = len(states)
    steps = np.zeros(r, dtype=np.int64)
    alive = np.ones(r, dtype=bool)
    lost0 = getattr(step, "lost_apex", 0)
    with tqdm(total=cap, disable=not progress, desc="Monte Carlo", mininterval=2.0) as bar:
        for _ in range(cap):
            idx = np.flatnonzero(alive)
            if len(idx) == 0:
                break
            nxt, _, failed = step(states[idx], sampler(rng, len(idx)))
            failed = np.asarray(failed, dtype=bool)
            steps[idx] += 1
            alive[idx[failed]] = False
            states[idx[~failed]] = np.asarray(nxt)[~failed]
            bar.update(1)
            bar.set_postfix(alive=int(alive.sum()))
    lost = getattr(step, "lost_apex", None)
    return MonteCarlo(steps, alive.copy(), cap, None if lost is None else lost - lost0)
