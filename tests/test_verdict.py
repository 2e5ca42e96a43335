import math

import pytest

from fracmesh import verdict


def test_converged_compares_each_box_with_the_coarser_one_and_needs_the_move_resolved():
    tight = [[9.5, 10.5], [19.0, 21.0], [20.0, 22.0], None, [4.8, 5.2]]
    # 10 -> 20: moved 50 %, intervals apart; 20 -> 21: moved 5 %, both intervals within ±10 %
    assert verdict.converged([10.0, 20.0, 21.0, None, 5.0], tight) == [None, "not converged", "converged", None, None]
    # the same moves with ±30 % intervals: 10 [7, 13] and 20 [14, 26] still do not meet, 20 -> 21 is below the noise
    wide = [[7.0, 13.0], [14.0, 26.0], [15.0, 27.0]]
    assert verdict.converged([10.0, 20.0, 21.0], wide) == [None, "not converged", "unresolved"]
    # a 15 % move inside overlapping intervals is not resolved either way; no interval: nothing resolved
    assert verdict.converged([40.0, 47.0], [[30.0, 52.0], [36.0, 60.0]]) == [None, "unresolved"]
    assert verdict.converged([20.0, 21.0], [None, None]) == [None, "unresolved"]
    # a finite estimate, then a mesh that never fails (∞, its interval's lower end 98): meeting intervals leave it
    # unresolved, apart ones say it moved; no mesh at all (no estimate, no interval) says nothing
    assert verdict.converged([8220.0, None], [[174.0, 8850.0], [98.0, 1e6]]) == [None, "unresolved"]
    assert verdict.converged([20.0, None], [[15.0, 26.0], [98.0, 1e6]]) == [None, "not converged"]
    assert verdict.converged([20.0, None], [[15.0, 26.0], None]) == [None, None]


def test_false_safe_needs_a_never_failing_mesh_and_a_falling_monte_carlo():
    mesh_safe = {"status": "ok", "complete": True, "never_fail": 3}
    mesh_fails = {"status": "ok", "complete": True, "never_fail": 0}
    falls = {"status": "ok", "n": 100, "censored": 40}
    never = {"status": "ok", "n": 100, "censored": 100}
    assert verdict.false_safe(mesh_safe, falls) is True
    assert verdict.false_safe(mesh_safe, never) is False
    assert verdict.false_safe(mesh_fails, falls) is False
    assert verdict.false_safe({"status": "ok", "complete": False}, falls) is None


def test_covers_a_mean_or_reaches_above_a_lower_bound():
    assert verdict.covers([40, 60], {"status": "ok", "mean": 54.4, "censored": 0}) is True
    assert verdict.covers([10, 20], {"status": "ok", "mean": 54.4, "censored": 0}) is False
    # Monte Carlo's own error counts: 1.5 ± 2 x 0.01 meets an interval that ends at 1.4999, not one at 1.4
    assert verdict.covers([1.46, 1.4999], {"status": "ok", "mean": 1.5, "censored": 0, "stderr": 0.01}) is True
    assert verdict.covers([1.3, 1.4], {"status": "ok", "mean": 1.5, "censored": 0, "stderr": 0.01}) is False
    assert verdict.covers([80, 3000], {"status": "ok", "mean": 100.0, "censored": 100}) is True
    assert verdict.covers([10, 90], {"status": "ok", "mean": 100.0, "censored": 100}) is False


def test_decomposition_multiplies_back_to_the_total_error():
    d = verdict.decompose(mc_fresh=58.4, mc_pushset=20.7, chain_mc=10.1, exact_seeds=10.0, eigen=15.0)
    product = math.prod(d[f"factor {c}"] for c in verdict.CAUSES)
    assert product == pytest.approx(15.0 / 58.4)
    assert sum(d[f"share {c}"] for c in verdict.CAUSES) == pytest.approx(1.0)
    assert d["dominant"] == "push set"
    assert verdict.decompose(58.4, None, 10.0, 10.0, 15.0)["dominant"] is None
    # two causes of near-equal size are a tie (best_fractal x20: push set 1.664, state discretisation 1.662)
    tie = verdict.decompose(mc_fresh=10.0, mc_pushset=16.64, chain_mc=16.64 * 1.662, exact_seeds=16.64 * 1.662 * 1.01,
                            eigen=16.64 * 1.662 * 1.01 * 1.05)
    assert tie["dominant"] == "push set ≈ state discretisation"
    assert verdict.largest_cause({"a": 1.0, "b": 0.5}) == "a" and verdict.largest_cause({"a": 1.0, "b": 0.95}) == "a ≈ b"


def test_the_split_at_the_push_set_is_the_decompositions_first_factor_and_the_rest():
    push, mesh = verdict.split_at_pushset(mc_fresh=54.4, mc_pushset=439.0, estimate=1890.0)
    assert push * mesh == pytest.approx(1890.0 / 54.4)
    d = verdict.decompose(54.4, 439.0, 700.0, 1890.0, 2000.0)
    assert push == pytest.approx(d["factor push set"])
    assert mesh == pytest.approx(d["factor state discretisation"] * d["factor chain solve"])


def test_accuracy_says_how_far_an_estimate_is_from_monte_carlo_whatever_its_interval():
    mc = {"status": "ok", "mean": 10.0, "stderr": 0.5, "n": 100, "censored": 0}
    assert verdict.accuracy(11.0, [9.0, 13.0], mc) == []  # within 15 %, a narrow interval: nothing to say
    assert verdict.accuracy(26.4, [8.0, 60.0], mc) == ["2.6x MC"]  # its interval meets MC, the point is 2.6x
    assert verdict.accuracy(3.0, [1.0, 70.0], mc) == ["0.30x MC", "interval 70x wide"]  # two digits, as 0.30
    assert verdict.accuracy(1500.0, None, mc) == ["150x MC"]
    assert verdict.accuracy(11.0, [1.0, 162.0], mc) == ["interval 162x wide"]  # not 1.6e+02
    assert verdict.accuracy(None, [1.0, 70.0], mc) == []  # never fails: FALSE-SAFE says it, no ratio, no width
    # a censored mean is a lower bound: an estimate below it is surely low, one above it may be right
    low = {**mc, "censored": 40}
    assert verdict.accuracy(4.0, None, low) == ["≤ 0.40x MC"] and verdict.accuracy(40.0, None, low) == []
