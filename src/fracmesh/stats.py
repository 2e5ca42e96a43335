"""Small-sample statistics for tables of a handful of seeds or draws: rank tests (Mann-Whitney U for
independent samples, the exact Wilcoxon signed-rank for paired ones, and the smallest p the latter can
give; both also for samples holding lower bounds, a capped mesh: Gehan's generalised Wilcoxon and the
signed-rank test with unknown orders as ties), Spearman's rank correlation with an exact permutation p for a handful of pairs, Holm's correction
over a family, and Student-t intervals of a mean and of a geometric mean (the
t interval of the logs). Values are plain lists of floats; p-values two-sided, intervals 95 %.
"""

from __future__ import annotations

import math

import numpy as np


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


def order_known(x: float, x_capped: bool, y: float, y_capped: bool) -> int:
    """+1 / -1 where x is surely above / below y, 0 where the order is unknown: a capped value is a lower bound
    (its true value is at least x), so it is surely above only a smaller complete value, and two capped values
    have no known order."""
    if x_capped and y_capped:
        return 0
    if x_capped:
        return 1 if x > y else 0
    if y_capped:
        return -1 if y > x else 0
    return int(np.sign(x - y))


def wilcoxon_censored(a: list[float], b: list[float], a_capped: list[bool], b_capped: list[bool]) -> float | None:
    """``wilcoxon`` of pairs some of whose values are lower bounds (a capped mesh): a pair whose order is unknown
    (``order_known``: both capped, or the capped one the smaller) counts as a tie, dropped as the test drops ties;
    a pair whose order is known keeps its difference (its size a bound: ranks are approximate)."""
    d = [x - y if order_known(x, xc, y, yc) else 0.0 for x, y, xc, yc in zip(a, b, a_capped, b_capped)]
    return wilcoxon(d, [0.0] * len(d))


def gehan(a: list[float], b: list[float], a_capped: list[bool], b_capped: list[bool]) -> float | None:
    """Two-sided p of Gehan's generalised Wilcoxon test of two independent samples with lower bounds: the statistic
    sums ``order_known`` over all cross pairs (Mann-Whitney's U, centred, where nothing is capped), its p the exact
    share of the C(n_a + n_b, n_a) splits of the pooled values (with their flags) whose |statistic| is at least
    the observed one; None with fewer than 2 in either sample."""
    from itertools import combinations

    if len(a) < 2 or len(b) < 2:
        return None
    v, c = list(a) + list(b), list(a_capped) + list(b_capped)
    n, na = len(v), len(a)
    S = np.array([[order_known(v[i], c[i], v[j], c[j]) for j in range(n)] for i in range(n)], float)
    X = np.zeros((math.comb(n, na), n))  # one row a split: 1 for the values it puts in the first sample
    for k, idx in enumerate(combinations(range(n), na)):
        X[k, list(idx)] = 1.0
    stat = np.abs(X @ S.sum(axis=1) - np.einsum("kn,nm,km->k", X, S, X))  # sum over i in A, j not in A of S_ij
    return float(np.mean(stat >= stat[0] - 1e-9))  # row 0 is the observed split (the first n_a values)


def wilcoxon_floor(n: int) -> float:
    """The smallest two-sided p an exact Wilcoxon signed-rank test of n pairs can give: 2 / 2^n (every pair
    differing in one direction)."""
    return 2.0 / 2**n


def at_wilcoxon_floor(p: float | None, n: int) -> bool:
    """Whether a paired p is that floor (all n pairs in one direction)."""
    return p is not None and p <= wilcoxon_floor(n) * (1 + 1e-9)


EXACT_SPEARMAN_MAX_N = 8  # 8! = 40320 pairings: enumerated; above, the t approximation


def spearman(x: list[float], y: list[float]) -> tuple[float, float, bool]:
    """(rho, two-sided p, exact) of Spearman's rank correlation of n pairs: p is the exact permutation p, the
    share of all n! pairings with |rho| at least the observed one, where n <= ``EXACT_SPEARMAN_MAX_N`` (the
    t approximation scipy uses is 0.104 against the exact 0.133 at n = 5, rho = -0.8), else scipy's."""
    from itertools import permutations

    from scipy.stats import rankdata, spearmanr

    res = spearmanr(x, y)
    rho, n = float(res[0]), len(x)
    if n > EXACT_SPEARMAN_MAX_N:
        return rho, float(res[1]), False
    rx, ry = rankdata(x) - (n + 1) / 2, rankdata(y) - (n + 1) / 2
    perms = np.array(list(permutations(range(n))))
    rhos = (ry[perms] @ rx) / np.sqrt((rx @ rx) * (ry @ ry))
    return rho, float(np.mean(np.abs(rhos) >= abs(rho) - 1e-12)), True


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


def t_ppf(n: int) -> float:
    """The two-sided 95 % Student-t quantile for a mean of ``n`` values (n - 1 degrees of freedom)."""
    from scipy.stats import t

    return float(t.ppf(0.975, n - 1))


def t_interval(v: list[float], min_var: float = 0.0) -> tuple[float, float, float] | None:
    """Mean of values and its 95 % Student-t interval (mean ± t_{0.975, n-1} s / sqrt(n), with s^2 never taken
    below ``min_var``); None below 2 values. Used where n is a handful of seeds: a percentile bootstrap of 5
    values under-covers."""
    if len(v) < 2:
        return None
    x = np.asarray(v, float)
    h = t_ppf(len(x)) * np.sqrt(max(float(x.var(ddof=1)), min_var) / len(x))
    return float(x.mean()), float(x.mean() - h), float(x.mean() + h)


def t_prediction_interval(v: list[float]) -> tuple[float, float] | None:
    """The 95 % Student-t prediction interval of one more value from the values' population: mean ± t_{0.975, n-1}
    s sqrt(1 + 1/n) (where a single other seed, not a mean, is set against n seeds); None below 2 values."""
    if len(v) < 2:
        return None
    x = np.asarray(v, float)
    h = t_ppf(len(x)) * float(x.std(ddof=1)) * np.sqrt(1 + 1 / len(x))
    return float(x.mean() - h), float(x.mean() + h)


def geometric_mean_ci(v: list[float], min_log_var: float = 0.0) -> tuple[float, float | None, float | None] | None:
    """Geometric mean of positive values and its 95 % interval: the Student-t interval of their logs (their
    variance never below ``min_log_var``), exponentiated (a percentile bootstrap of 5 seeds under-covers: it
    never reaches beyond the sample); no interval for one value, None for none."""
    if not len(v):
        return None
    logs = np.log(np.asarray(v, float))
    g = t_interval(list(logs), min_log_var)
    return tuple(float(np.exp(x)) for x in g) if g else (float(np.exp(logs[0])), None, None)


Z95 = 1.959964  # the two-sided 95 % normal quantile


def geometric_mean_ci_floored(v: list[float], intervals: list[tuple[float, float]]) -> tuple[float, float, float] | None:
    """``geometric_mean_ci`` of independent estimates that each carry their own 95 % interval (such as a
    posterior's): the variance of their logs is taken as the larger of their sample variance and the mean
    variance their intervals imply (((ln hi - ln lo) / (2 z))^2), since estimates that each scatter that much
    cannot differ less between draws but for chance, which a few values leave large. Student-t with n - 1
    degrees of freedom; None below 2 values."""
    if len(v) < 2:
        return None
    within = float(np.mean([((np.log(hi) - np.log(lo)) / (2 * Z95)) ** 2 for lo, hi in intervals]))
    return geometric_mean_ci(v, within)
