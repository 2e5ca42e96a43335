"""Known answers of the small-sample statistics (fracmesh.stats)."""

import math

import pytest

from fracmesh import stats


def test_mann_whitney_known_answers():
    # fully separated samples of 3 and 3: U = 0, exact two-sided p = 2 / C(6, 3) = 0.1
    assert stats.mann_whitney([1, 2, 3], [4, 5, 6]) == pytest.approx(0.1)
    assert stats.mann_whitney([1, 2], [3]) is None


def test_holm_adjusts_a_family_step_down():
    adj = stats.holm([0.01, 0.04, 0.03, None])
    assert adj[:3] == pytest.approx([0.03, 0.06, 0.06]) and adj[3] is None


def test_wilcoxon_exact_floor_and_ties():
    # 5 pairs all in one direction: the exact two-sided p is 2 / 2^5
    p = stats.wilcoxon([1, 2, 3, 4, 5], [2, 3, 4, 5, 6])
    assert p == pytest.approx(stats.wilcoxon_floor(5)) == pytest.approx(0.0625)
    assert stats.at_wilcoxon_floor(p, 5) and not stats.at_wilcoxon_floor(0.5, 5)
    assert stats.wilcoxon([1, 2], [1, 2]) == 1.0 and stats.wilcoxon([1], [2]) is None


def test_spearman_p_is_exact_for_a_handful_of_pairs():
    # n = 5, ranks (5, 3, 4, 1, 2): sum d^2 = 36, rho = 1 - 6 x 36 / 120 = -0.8; of the 120 pairings, the 16 with
    # sum d^2 <= 4 or >= 36 have |rho| >= 0.8 (counted by hand from the distribution of sum d^2): p = 16/120
    rho, p, exact = stats.spearman([1, 2, 3, 4, 5], [5, 3, 4, 1, 2])
    assert exact and rho == pytest.approx(-0.8) and p == pytest.approx(16 / 120)
    # a perfect order of 5: only the order and its reverse, 2 of 120
    assert stats.spearman([1, 2, 3, 4, 5], [9, 8, 7, 6, 5])[1] == pytest.approx(2 / 120)
    # above the enumeration limit: scipy's t approximation, flagged as such
    x = list(range(stats.EXACT_SPEARMAN_MAX_N + 1))
    rho, p, exact = stats.spearman(x, x[::-1])
    assert not exact and rho == pytest.approx(-1.0) and p < 1e-6


def test_rank_tests_of_samples_with_lower_bounds_count_unknown_orders_as_ties():
    # a capped value (a lower bound) is surely above only a smaller complete value; two capped ones: unknown
    assert [stats.order_known(5, True, 3, False), stats.order_known(5, True, 6, False),
            stats.order_known(5, True, 9, True), stats.order_known(2, False, 3, False)] == [1, 0, 0, -1]
    # Gehan: without bounds it is Mann-Whitney (2 + 2 values, U = 1: exact p 4/6); with 5 a lower bound its order
    # against 6 is unknown, and of the 6 splits by hand every one is as extreme as the observed one: p = 1
    assert stats.gehan([1, 5], [3, 6], [False, False], [False, False]) == pytest.approx(stats.mann_whitney([1, 5], [3, 6]))
    assert stats.mann_whitney([1, 5], [3, 6]) == pytest.approx(2 / 3)
    assert stats.gehan([1, 5], [3, 6], [False, True], [False, False]) == pytest.approx(1.0)
    # fully separated even with the bound (5 >= 5 is above 1 and 2): 2 of 6 splits
    assert stats.gehan([7, 5], [1, 2], [False, True], [False, False]) == pytest.approx(1 / 3)
    # paired: two capped, or a capped one below its pair, leave one known pair of three: exact p = 1 (was 0.5)
    a, b = [100, 2500, 2600], [200, 2500, 2700]
    assert stats.wilcoxon(a, b) == pytest.approx(0.5)
    assert stats.wilcoxon_censored(a, b, [False, True, True], [False, True, False]) == pytest.approx(1.0)


def test_geometric_mean_interval_is_the_t_interval_of_the_logs():
    # logs of 1, e^2: mean 1, sd sqrt(2), t_{0.975,1} = 12.706: e^(1 ± 12.706)
    g, lo, hi = stats.geometric_mean_ci([1.0, math.e ** 2])
    assert g == pytest.approx(math.e) and lo == pytest.approx(math.exp(1 - 12.7062), rel=1e-4) and hi == pytest.approx(math.exp(1 + 12.7062), rel=1e-4)
    assert stats.geometric_mean_ci([5.0]) == (pytest.approx(5.0), None, None) and stats.geometric_mean_ci([]) is None


def test_a_geometric_mean_of_estimates_is_never_surer_than_their_own_intervals():
    # logs 0 and 2: sample variance 2; intervals of half-width 2 z in log space imply a variance of 4, the floor
    wide = [(math.exp(-2 * stats.Z95), math.exp(2 * stats.Z95)), (math.exp(2 - 2 * stats.Z95), math.exp(2 + 2 * stats.Z95))]
    g, lo, hi = stats.geometric_mean_ci_floored([1.0, math.e ** 2], wide)
    assert g == pytest.approx(math.e) and lo == pytest.approx(math.exp(1 - 12.7062 * math.sqrt(4 / 2)), rel=1e-4)
    # narrow intervals leave the sample variance in charge: the plain t interval of the logs
    narrow = [(0.99, 1.01), (math.e ** 2 * 0.99, math.e ** 2 * 1.01)]
    assert stats.geometric_mean_ci_floored([1.0, math.e ** 2], narrow) == pytest.approx(stats.geometric_mean_ci([1.0, math.e ** 2]))
    assert stats.geometric_mean_ci_floored([3.0], [(1.0, 9.0)]) is None
