import numpy as np
import pytest
import scipy.sparse as sp

from fracmesh import markov
from fracmesh.mesh import build_mesh
from fracmesh.montecarlo import steps_to_failure
from toy_systems import always_fails, halving, walk


def chain(rows):
    return sp.csr_matrix(np.array(rows, dtype=float))


def test_geometric_failure_has_closed_form():
    # one state that fails w.p. p each step: lambda2 = 1 - p, m = 1/p exactly
    p = 0.2
    T = chain([[1, 0], [p, 1 - p]])
    r = markov.analyse(T)
    assert r.lambda2 == pytest.approx(1 - p)
    assert r.eigen == pytest.approx(1 / p)
    np.testing.assert_allclose(r.exact, [1 / p])


def test_deterministic_countdown():
    # state i -> i-1 -> ... -> failure: m_i = i, Q nilpotent so lambda2 = 0
    n = 6
    T = np.zeros((n + 1, n + 1))
    T[0, 0] = 1
    for i in range(1, n + 1):
        T[i, i - 1] = 1
    r = markov.analyse(chain(T))
    np.testing.assert_allclose(r.exact, np.arange(1, n + 1))
    assert r.lambda2 == pytest.approx(0.0, abs=1e-6)


def test_gamblers_ruin_with_reflection():
    # walk on 1..L, +-1 w.p. 1/2, failure at 0, reflecting at L: m_i = i (2L + 1 - i)
    L = 10
    m = build_mesh(walk(L), np.array([[5.0]]), np.array([[-1.0], [1.0]]), 1.0, center=np.zeros(1), scale=np.ones(1))
    T = markov.transition_matrix(m)
    assert T.shape == (L + 1, L + 1)
    np.testing.assert_allclose(np.asarray(T.sum(1)).ravel(), 1.0)
    i = m.representatives[:, 0]
    np.testing.assert_allclose(markov.mfpt_exact(T), i * (2 * L + 1 - i), rtol=1e-10)


def test_never_failing_class_is_infinite_not_huge():
    # 1 -> {failure, 2}; 2 <-> 3 closed; 4 -> failure
    T = chain([[1, 0, 0, 0, 0], [0.5, 0, 0.5, 0, 0], [0, 0, 0, 1, 0], [0, 0, 1, 0, 0], [1, 0, 0, 0, 0]])
    r = markov.analyse(T)
    assert r.lambda2 == 1.0 and r.eigen == np.inf
    np.testing.assert_array_equal(r.never_fail, [2, 3])
    assert np.isinf(r.exact[:3]).all() and r.exact[3] == 1.0
    m = build_mesh(halving, np.zeros((1, 1)), np.arange(-2, 3.0)[:, None], 1.0, center=np.zeros(1), scale=np.ones(1))
    assert markov.mfpt_eigen(markov.transition_matrix(m)) == np.inf


def test_always_failing_mesh():
    m = build_mesh(always_fails, np.zeros((2, 1)) + [[0], [5]], np.zeros((3, 1)), 1.0, center=np.zeros(1), scale=np.ones(1))
    r = markov.analyse(markov.transition_matrix(m))
    np.testing.assert_array_equal(r.exact, [1.0, 1.0])
    assert r.lambda2 == 0.0


def test_arpack_matches_dense(monkeypatch):
    rng = np.random.default_rng(0)
    n = 60
    P = rng.uniform(size=(n, n)) * (rng.uniform(size=(n, n)) < 0.2)
    P = np.concatenate([np.full((n, 1), 0.3), P], axis=1)
    P /= P.sum(1, keepdims=True)
    T = np.vstack([np.eye(1, n + 1), P])
    dense = markov.lambda2(chain(T))
    monkeypatch.setattr(markov, "DENSE_LIMIT", 10)
    assert markov.lambda2(chain(T)) == pytest.approx(dense, rel=1e-8)


def test_incomplete_mesh_is_refused():
    from toy_systems import rotation_2d

    m = build_mesh(rotation_2d, np.array([[0.5, 0.0]]), np.array([[0.3, 0.0], [0.0, 0.3]]), 0.05, max_states=20,
                   center=np.zeros(2), scale=np.ones(2))
    with pytest.raises(ValueError, match="incomplete"):
        markov.transition_matrix(m)


def test_mass_concentration():
    T = chain([[1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 1, 0], [0.5, 0, 0.5, 0]])
    frac, mass = markov.mass_concentration(T)
    np.testing.assert_allclose(frac, [1 / 3, 2 / 3, 1])
    np.testing.assert_allclose(mass, [1, 1, 1])  # state 2 takes all the mass
    with pytest.raises(ValueError, match="row-stochastic"):
        markov.mass_concentration(chain([[1, 0], [0.5, 0.2]]))


def test_monte_carlo_agrees_with_exact_mfpt():
    L = 6
    step = walk(L)
    m = build_mesh(step, np.array([[3.0]]), np.array([[-1.0], [1.0]]), 1.0, center=np.zeros(1), scale=np.ones(1))
    exact = markov.mfpt_exact(markov.transition_matrix(m))[0]
    assert exact == pytest.approx(3 * (2 * L + 1 - 3))
    sampler = lambda rng, n: rng.choice([-1.0, 1.0], size=(n, 1))
    mc = steps_to_failure(step, np.full((4000, 1), 3.0), sampler, np.random.default_rng(1), cap=10_000)
    assert mc.n_censored == 0 and not mc.lower_bound
    assert abs(mc.mean - exact) < 4 * mc.stderr


def test_monte_carlo_censoring_is_a_lower_bound():
    sampler = lambda rng, n: rng.choice([-1.0, 1.0], size=(n, 1))
    mc = steps_to_failure(walk(50), np.full((200, 1), 25.0), sampler, np.random.default_rng(0), cap=20)
    assert mc.n_censored > 0 and mc.lower_bound
    assert mc.summary()["censored"] == mc.n_censored
    assert (mc.steps[mc.censored] == 20).all()
    assert mc.summary()["lost_apex"] is None  # a step function that does not count lost apexes: unknown


def test_monte_carlo_counts_the_failures_its_step_function_calls_lost_apexes():
    # a walk on 0..6 that fails off either end: off the top is "lost" (counted by the step), off the bottom a fall
    def step(x, push):
        nxt = x + push
        failed = (nxt[:, 0] <= 0) | (nxt[:, 0] >= 6)
        step.lost_apex += int((nxt[:, 0] >= 6).sum())
        return nxt, nxt, failed

    step.lost_apex = 5  # counts from earlier calls are not this run's
    sampler = lambda rng, n: rng.choice([-1.0, 1.0], size=(n, 1))
    mc = steps_to_failure(step, np.full((2000, 1), 3.0), sampler, np.random.default_rng(2), cap=10_000)
    # from the middle, either end equally likely: about half of the 2000 failures are lost
    assert mc.n_censored == 0 and abs(mc.lost_apex / 2000 - 0.5) < 0.05 and mc.summary()["lost_apex"] == mc.lost_apex


def test_failure_flux_sums_to_one_and_locates_failures():
    # 1 -> 2 always; 2 fails w.p. 1/2 else back to 1; 3 (unreached from 1) fails at once
    T = chain([[1, 0, 0, 0], [0, 0, 1, 0], [0.5, 0.5, 0, 0], [1, 0, 0, 0]])
    flux = markov.failure_flux(T, np.array([1]))
    np.testing.assert_allclose(flux, [0.0, 1.0, 0.0])
    closed = chain([[1, 0, 0], [0, 1, 0], [1, 0, 0]])
    assert markov.failure_flux(closed, np.array([1])) is None
    # 1 and 2 each fail at once: a start of [1, 1, 2] (repeats for weight) fails from 1 two times in three
    T = chain([[1, 0, 0], [1, 0, 0], [1, 0, 0]])
    np.testing.assert_allclose(markov.failure_flux(T, np.array([1, 1, 2])), [2 / 3, 1 / 3])


def test_posterior_of_one_state_is_the_jeffreys_beta():
    # one state, n_f failures of n: p ~ Beta(n_f + 1/2, n - n_f + 1/2), MFPT = 1/p
    from scipy import stats

    n_f, n = 4, 200
    C = sp.csr_matrix(np.array([[1.0, 0.0], [n_f, n - n_f]]))
    exact, eigen = markov.posterior(C, np.array([1]), 2000, np.random.default_rng(0))
    lo, hi = markov.interval(exact)
    b = stats.beta(n_f + 0.5, n - n_f + 0.5)
    assert lo == pytest.approx(1 / b.ppf(0.975), rel=0.05)
    assert hi == pytest.approx(1 / b.ppf(0.025), rel=0.08)
    np.testing.assert_allclose(exact, eigen, rtol=1e-6)


def test_posterior_of_a_never_failing_state_is_finite_and_bounded_below():
    # 100 transitions, none failing: the MLE is infinite, the interval only bounds it below
    from scipy import stats

    C = sp.csr_matrix(np.array([[1.0, 0.0], [0.0, 100.0]]))
    exact, _ = markov.posterior(C, np.array([1]), 2000, np.random.default_rng(0))
    assert np.all(np.isfinite(exact))
    assert markov.interval(exact)[0] == pytest.approx(1 / stats.beta(0.5, 100.5).ppf(0.975), rel=0.1)


def test_chain_montecarlo_matches_the_exact_solve():
    L = 6  # gambler's ruin with reflection at L: m_i = i (2L + 1 - i)
    T = np.zeros((L + 1, L + 1))
    T[0, 0] = 1
    for i in range(1, L + 1):
        T[i, i - 1] += 0.5
        T[i, min(i + 1, L)] += 0.5
    mc = markov.chain_montecarlo(chain(T), np.array([3]), 4000, 10_000, np.random.default_rng(0))
    assert mc.n_censored == 0
    assert abs(mc.mean - 3 * (2 * L + 1 - 3)) < 4 * mc.stderr


def test_chain_montecarlo_censors_walks_that_cannot_fail_without_walking_them():
    # state 1 falls with p = 1/2 (else stays); states 2 and 3 swap forever: failure is unreachable from them
    T = np.array([[1, 0, 0, 0], [0.5, 0.5, 0, 0], [0, 0, 0, 1], [0, 0, 1, 0]], dtype=float)
    mc = markov.chain_montecarlo(chain(T), np.array([1, 2]), 2000, 10**12, np.random.default_rng(0))
    assert mc.n_censored == 1000  # the walks from 2, at a cap no loop could walk to
    fell = mc.steps[mc.steps < 10**12]
    assert len(fell) == 1000 and abs(fell.mean() - 2.0) < 0.2  # geometric with p = 1/2: mean 2


def test_the_exponential_fit_of_censored_rollouts_recovers_a_constant_rate():
    from fracmesh.montecarlo import exponential_fit

    # total 1000 steps over 10 rollouts, 4 falls: MLE 250; the fall rate's exact interval inverted: chi2 with 10
    # degrees of freedom for the lower end, 8 for the upper
    tau, lo, hi = exponential_fit(100.0, 10, 6)
    assert tau == pytest.approx(250.0) and lo == pytest.approx(2000 / 20.4832, rel=1e-4) and hi == pytest.approx(2000 / 2.17973, rel=1e-4)
    assert exponential_fit(100.0, 10, 10) is None
    # geometric falls at rate 1/400, censored at 300: the fit finds ~400 where the mean is only a bound
    rng = np.random.default_rng(0)
    steps = np.minimum(rng.geometric(1 / 400, 20000), 300)
    fit = exponential_fit(steps.mean(), len(steps), int((steps == 300).sum()))
    assert steps.mean() < 300 and fit[1] < 400 < fit[2] and abs(fit[0] / 400 - 1) < 0.05


def test_the_fall_rate_per_apex_has_an_exact_poisson_interval_and_bounds_a_run_without_falls():
    from fracmesh.montecarlo import fall_rate

    # 4 falls over 1000 apexes: 0.004; exact Poisson 95 % for 4 events: [1.0899, 10.2416] / 1000
    rate, lo, hi = fall_rate(100.0, 10, 6)
    assert rate == pytest.approx(0.004) and lo == pytest.approx(1.0899e-3, rel=1e-3) and hi == pytest.approx(10.2416e-3, rel=1e-3)
    # no fall in 100 x 100 apexes: the rate is below 3.689 / 10^4 (the exact 95 % upper end for 0 events)
    assert fall_rate(100.0, 100, 100) == (0.0, 0.0, pytest.approx(3.6889e-4, rel=1e-3))
    from fracmesh.montecarlo import resolution

    assert resolution(100, 100) == pytest.approx(1 / 3.6889e-4, rel=1e-3)  # no fall in 1e4 apexes: ~2711
    # geometric falls at p = 1/50, censored at 300: the rate is recovered inside its interval
    rng = np.random.default_rng(1)
    steps = np.minimum(rng.geometric(1 / 50, 5000), 300)
    rate, lo, hi = fall_rate(steps.mean(), len(steps), int((steps == 300).sum()))
    assert lo < 1 / 50 < hi and abs(rate * 50 - 1) < 0.05


def random_chain(rng: np.random.Generator, fail: float):
    """A 5-state chain of random counts (30 % of the transitions absent), each state failing with weight ``fail``."""
    C = rng.random((6, 6)) * (rng.random((6, 6)) < 0.7)
    C[:, 0] += fail
    C[0] = [1, 0, 0, 0, 0, 0]
    return markov.from_counts(C)


def test_the_chance_of_a_fall_within_k_steps_is_geometric_and_sums_to_the_exact_mfpt():
    # one state failing with p = 0.1 per step: P(fall within k) = 1 - 0.9^k
    T = chain([[1, 0], [0.1, 0.9]])
    assert markov.fall_within(T, np.array([1]), [1, 10, 3]) == pytest.approx([0.1, 1 - 0.9**10, 1 - 0.9**3])
    # a random chain: sum over k >= 0 of P(no fall within k) is the exact MFPT at the starts
    T, starts = random_chain(np.random.default_rng(3), 0.05), np.array([1, 3, 3])
    ks = np.arange(1, 3000)
    survive = 1 + np.sum(1 - markov.fall_within(T, starts, list(ks)))
    assert survive == pytest.approx(np.mean(markov.mfpt_exact(T)[starts - 1]), rel=1e-6)
    # a start that can reach a never-failing state: the chance stays below 1 (here 1/2 forever)
    T = chain([[1, 0, 0], [0.5, 0, 0.5], [0, 0, 1]])
    assert markov.fall_within(T, np.array([1]), [1, 100]) == pytest.approx([0.5, 0.5])


def test_the_mean_apexes_stopped_at_k_is_the_capped_monte_carlos_mean_and_tends_to_the_exact_mfpt():
    # one state failing with p = 0.1 per step: E[min(T, k)] = sum_{j<k} 0.9^j
    T = chain([[1, 0], [0.1, 0.9]])
    assert markov.restricted_mean(T, np.array([1]), [1, 10, 3]) == pytest.approx([1, (1 - 0.9**10) / 0.1, 2.71])
    rng = np.random.default_rng(5)
    T, starts = random_chain(rng, 0.02), np.array([1, 3, 3])
    exact = np.mean(markov.mfpt_exact(T)[starts - 1])
    short, long = markov.restricted_mean(T, starts, [20, 5000])
    assert short < exact and long == pytest.approx(exact, rel=1e-9)
    # the chain's own Monte Carlo stopped at 20, a censored walk counted as 20: its mean is E[min(T, 20)]
    mc = markov.chain_montecarlo(T, starts, 20000, 20, rng)
    assert mc.n_censored > 0 and abs(mc.mean - short) < 3 * mc.stderr
    # a chain that never fails: every walk lasts k
    assert markov.restricted_mean(chain([[1, 0], [0, 1]]), np.array([1]), [7]) == pytest.approx([7])


def test_the_posterior_of_the_fall_within_k_and_the_capped_mean_narrows_with_the_counts_around_the_truth():
    # one state, failing 1 in 10 of its transitions: P(fall within 10) = 1 - 0.9^10, E[min(T, 10)] = (1 - 0.9^10) / 0.1
    truth = np.array([1 - 0.9**10, (1 - 0.9**10) / 0.1])
    widths = []
    for n in (10, 1000):
        C = sp.csr_matrix(np.array([[1.0, 0.0], [0.1 * n, 0.9 * n]]))
        fall, lived = markov.posterior_survival(C, np.array([1]), [10], 400, np.random.default_rng(1))
        assert fall.shape == lived.shape == (400, 1)
        for d, t in zip((fall[:, 0], lived[:, 0]), truth):
            lo, hi = markov.interval(d)
            assert lo < t < hi
        widths.append(np.subtract(*markov.interval(fall[:, 0]))[()])
    assert abs(widths[1]) < abs(widths[0]) / 5  # 100 x the counts: about a tenth as wide


def test_the_chance_of_a_fall_within_the_cap_has_an_exact_binomial_interval():
    from fracmesh.montecarlo import share_fallen

    # none of 100 fell: [0, 1 - 0.025^(1/100)]; all fell: [0.025^(1/100), 1] (Clopper-Pearson's closed forms)
    assert share_fallen(100, 100) == (0.0, 0.0, pytest.approx(1 - 0.025 ** 0.01))
    assert share_fallen(100, 0) == (1.0, pytest.approx(0.025 ** 0.01), 1.0)
    # 86 of 100 fell: the interval holds 0.86 and matches scipy's exact binomial test
    from scipy.stats import binomtest

    p, lo, hi = share_fallen(100, 14)
    ci = binomtest(86, 100).proportion_ci(method="exact")
    assert p == 0.86 and (lo, hi) == (pytest.approx(ci.low), pytest.approx(ci.high))


def test_a_monte_carlo_counts_its_falls_within_each_horizon_up_to_its_cap():
    from fracmesh.montecarlo import MonteCarlo

    # falls at 5, 10, 30 and 150 apexes, one rollout censored at the cap of 200: within 10: 2, 20: 2, 50: 3,
    # 100: 3, 200: 4 (the censored one never fell); horizons beyond the cap are not counted
    mc = MonteCarlo(np.array([5, 10, 30, 150, 200]), np.array([False, False, False, False, True]), 200)
    assert mc.summary()["falls_within"] == {"apexes": [10, 20, 50, 100, 200], "falls": [2, 2, 3, 3, 4]}


def test_a_second_stage_spends_what_a_safe_case_would_and_pools_with_the_first():
    from fracmesh.montecarlo import MonteCarlo, second_stage

    safe = MonteCarlo(np.full(100, 100), np.ones(100, bool), 100)
    assert second_stage(safe, 1000) == 0  # nothing fell: the budget of 100 x 100 apexes is spent
    fast = MonteCarlo(np.full(100, 5), np.zeros(100, bool), 100)
    assert second_stage(fast, 1000) == 900  # (10000 - 500) / 5 = 1900 more would fit: capped at 1000 in all
    slow = MonteCarlo(np.full(100, 40), np.zeros(100, bool), 100)
    assert second_stage(slow, 1000) == 150  # (10000 - 4000) / 40
    assert second_stage(fast, 50) == 0  # already above max_rollouts
    assert second_stage(fast, 150) == 0  # 50 more would not double the 100: a one-stage run
    nearly = MonteCarlo(np.r_[np.full(98, 100), 3, 5], np.r_[np.ones(98, bool), False, False], 100)
    assert second_stage(nearly, 1000) == 0  # 2 fell early, 98 reached the cap: (10000 - 9808) / 98 = 1 more only
    # a walk whose exact MFPT is 3 (2L + 1 - 3) = 30 from 3 on 0..L=6: the pooled two-stage mean agrees with it
    sampler = lambda rng, n: rng.choice([-1.0, 1.0], size=(n, 1))
    rng = np.random.default_rng(4)
    first = steps_to_failure(walk(6), np.full((50, 1), 3.0), sampler, rng, cap=400)
    more = second_stage(first, 2000)
    both = first.then(steps_to_failure(walk(6), np.full((more, 1), 3.0), sampler, rng, cap=400))
    assert 50 < both.n <= 2000 and both.stages == (50, more) and both.summary()["stages"] == [50, more]
    assert both.steps.sum() <= 50 * 400 + both.steps.max()  # within the safe case's budget (one rollout over)
    assert abs(both.mean - 30) < 4 * both.stderr and both.stderr < first.stderr
    assert "stages" not in first.summary()
    with pytest.raises(ValueError, match="cap"):
        first.then(MonteCarlo(np.array([3]), np.array([False]), 10))


def test_a_summary_without_survival_counts_has_them_only_where_nothing_fell():
    from fracmesh.montecarlo import falls_within_of

    kept = {"status": "ok", "n": 10, "censored": 3, "cap": 100, "falls_within": {"apexes": [10], "falls": [7]}}
    assert falls_within_of(kept) == {"apexes": [10], "falls": [7]}
    # every rollout reached the cap of 100: none fell within 10, 20, 50 or 100
    assert falls_within_of({"status": "ok", "n": 10, "censored": 10, "cap": 100}) == {
        "apexes": [10, 20, 50, 100], "falls": [0, 0, 0, 0]}
    assert falls_within_of({"status": "ok", "n": 10, "censored": 3, "cap": 100}) is None  # some fell: unknown when
    assert falls_within_of({"status": "no_hop"}) is None


def test_the_simultaneous_band_covers_a_whole_known_survival_curve_at_its_level():
    from fracmesh.montecarlo import FALL_HORIZONS, dkw_halfwidth

    # Massart's closed form: sqrt(ln 40 / 2n), 0.0429 for 1000 rollouts
    assert dkw_halfwidth(1000) == pytest.approx(0.04295, abs=1e-5)
    # 2000 runs of 200 rollouts falling at 5 % per apex: the curve 1 - 0.95^k lies within the band at every counted
    # horizon at once in at least 95 % of runs, where the pointwise interval's width alone would fail more often
    rng = np.random.default_rng(0)
    ks = np.array(FALL_HORIZONS[:5])
    truth = 1 - 0.95 ** ks
    falls = rng.geometric(0.05, size=(2000, 200))
    share = (falls[:, :, None] <= ks).mean(axis=1)
    dev = np.abs(share - truth).max(axis=1)
    assert (dev <= dkw_halfwidth(200)).mean() >= 0.95
    assert (dev <= dkw_halfwidth(200) / 2).mean() < 0.9


def test_the_chain_starts_where_the_monte_carlo_does_each_seed_box_weighted_by_its_seed_states():
    """Two boxes, three seed states (two in box 1): box 1 fails with p = 1/2 a step (MFPT 2), box 2 at once
    (MFPT 1). Started as the Monte Carlo is (round robin over the seed states) the MFPT is (2 + 2 + 1) / 3;
    each seed box once, (2 + 1) / 2."""
    from fracmesh.experiments import analyse_mesh, chain_starts, key_points
    from fracmesh.mesh import Mesh, box_keys

    states = np.random.default_rng(0).normal(size=(2, 12))
    seeds = states[[0, 0, 1]] + np.array([[0.0], [1e-9], [0.0]])
    center, scale = np.zeros(11), np.ones(11)
    keys = box_keys(key_points(states), center, scale, 0.01)
    trans = np.array([[0, 1], [0, 0]], np.int32)
    mesh = Mesh(states, keys, trans, seeds, np.zeros((2, 2)), 0.01, center, scale, 2, True, {"env": "Hopper-v5"})
    assert chain_starts(mesh).tolist() == [1, 1, 2] and chain_starts(mesh, "seed_boxes").tolist() == [1, 2]
    by_states, by_boxes = (analyse_mesh(mesh, draws=10, start=s) for s in ("seed_states", "seed_boxes"))
    assert by_states["mfpt_exact_seeds"] == pytest.approx(5 / 3) and by_boxes["mfpt_exact_seeds"] == pytest.approx(1.5)
    assert by_states["seed_boxes"] == by_boxes["seed_boxes"] == 2 and by_boxes["seed_box_states"] == [2, 1]
    from fracmesh.mfpt_tables import start_differs

    assert start_differs(by_boxes) is True and start_differs(by_states) is False and start_differs({}) is None
    assert abs(by_states["chain_mc"]["mean"] - 5 / 3) < 0.1  # 1000 walks: SE about 0.035
    # P(fall within 10): from box 1, 1 - 1/2^10; from box 2, 1
    assert by_states["fall_within"]["p"][0] == pytest.approx(1 - (2 / 3) * 0.5**10)
    # equal counts in every seed box: each box once, as the published run started
    mesh.seeds = states[[0, 0, 1, 1]] + np.array([[0.0], [1e-9], [0.0], [1e-9]])
    assert chain_starts(mesh).tolist() == [1, 2]
    with pytest.raises(ValueError, match="chain start 'seed_box' is not one of seed_states, seed_boxes"):
        chain_starts(mesh, "seed_box")
