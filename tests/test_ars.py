import numpy as np
import pytest

from fracmesh import ars
from fracmesh.robots import HOPPER
from fracmesh.policies import LinearPolicy

TINY = dict(n_directions=4, top_b=2, max_steps=120, eval_episodes=1)


def test_update_matches_a_hand_computed_epoch():
    cfg = ars.ARSConfig(alpha=0.1, n_directions=3, top_b=2)
    theta = np.zeros((1, 2))
    deltas = np.array([[[1.0, 0.0]], [[0.0, 1.0]], [[1.0, 1.0]]])
    r_plus, r_minus = np.array([3.0, 1.0, 0.0]), np.array([1.0, 2.0, 5.0])
    # best by max(r+, r-): direction 2 (5), then 0 (3); kept returns [0, 3, 5, 1]: std = sqrt(3.6875)
    sigma_r = np.std([0.0, 3.0, 5.0, 1.0])
    expected = 0.1 / (2 * sigma_r) * ((0 - 5) * deltas[2] + (3 - 1) * deltas[0])
    np.testing.assert_allclose(ars.update(theta, deltas, r_plus, r_minus, cfg), expected)
    divided_by_n = ars.update(theta, deltas, r_plus, r_minus, ars.ARSConfig(alpha=0.1, n_directions=3, top_b=2, step_divisor="N"))
    np.testing.assert_allclose(divided_by_n, expected * 2 / 3)


def test_same_seed_is_bit_identical_and_seeds_differ():
    cfg = ars.ARSConfig.for_regime("standard_noise", **TINY)
    a = ars.train(cfg, 3, 2, progress=False, nthread=1)
    b = ars.train(cfg, 3, 2, progress=False, nthread=2)
    c = ars.train(cfg, 4, 2, progress=False)
    np.testing.assert_array_equal(a.W, b.W)
    np.testing.assert_array_equal(a.mu, b.mu)
    assert not np.array_equal(a.W, c.W)


def test_resume_after_kill_is_bit_identical(tmp_path):
    cfg = ars.ARSConfig.for_regime("fractal", **TINY)
    ref = ars.train(cfg, 1, 3, progress=False, metrics=str(tmp_path / "ref.csv"))
    ck, met = str(tmp_path / "ck.npz"), str(tmp_path / "m.csv")
    ars.train(cfg, 1, 3, progress=False, checkpoint=ck, metrics=met, stop_after=2)
    with open(met) as f:
        assert len(f.readlines()) == 3  # header + 2 epochs
    got = ars.train(cfg, 1, 3, progress=False, checkpoint=ck, metrics=met)
    np.testing.assert_array_equal(got.W, ref.W)
    np.testing.assert_array_equal(got.mu, ref.mu)
    np.testing.assert_array_equal(got.sigma, ref.sigma)
    with open(met) as f:
        rows = f.readlines()
    assert [r.split(",")[0] for r in rows] == ["epoch", "1", "2", "3"]
    with open(tmp_path / "ref.csv") as f:
        ref_rows = f.readlines()
    # every column but wall time is identical
    assert [r.split(",")[:-1] for r in rows] == [r.split(",")[:-1] for r in ref_rows]


def test_fractal_divisor_rules():
    cfg = ars.ARSConfig(fractal=True, max_steps=1000)
    mu, sigma = np.zeros(11), np.ones(11)
    obs = np.zeros((1000, 11))
    assert ars.fractal_divisor(obs, 500, cfg, mu, sigma) == 5.5  # ended early: n / 2
    t = np.linspace(0, 10, 1000)
    line = np.outer(t, np.ones(11))
    assert ars.fractal_divisor(line, 1000, cfg, mu, sigma) == pytest.approx(1.0, abs=0.15)
    assert ars.fractal_divisor(obs, 1000, cfg, mu, sigma) == 1.0  # a point: D_m = 0, clipped to 1


def test_fractal_reward_penalises_higher_dimension_for_any_sign():
    returns = np.array([300.0, 300.0, -40.0, -40.0, 0.0])
    dims = np.array([1.0, 5.5, 1.0, 5.5, 5.5])
    r = ars.fractal_reward(returns, dims)
    np.testing.assert_allclose(r, [300.0, 300.0 / 5.5, -40.0, -220.0, 0.0])
    assert r[1] < r[0] and r[3] < r[2]  # an early-terminated (D = n/2) rollout is never better off


def test_fractal_epoch_reports_dimension_of_full_rollouts(hopping_policy):
    cfg = ars.ARSConfig.for_regime("fractal", n_directions=4, top_b=2, max_steps=400, eval_episodes=0)
    st = ars.initial_state(cfg, 0, hopping_policy)
    row = ars.epoch(st, cfg, ars.RobotBatch(8, 1))
    assert 1.0 <= row["full_dim"] < 5.5  # a hopping gait after the transient: its own D_m
    assert row["mean_dim"] >= row["full_dim"]  # the mean also counts early ends at n/2 = 5.5


def test_the_long_control_logs_dimension_but_keeps_the_plain_reward(hopping_policy):
    """standard_long: the same epoch as standard (same directions, same step), plus D_m in the metrics."""
    rows, thetas = {}, {}
    for regime in ("standard", "standard_long"):
        cfg = ars.ARSConfig.for_regime(regime, n_directions=4, top_b=2, max_steps=400, eval_episodes=0)
        st = ars.initial_state(cfg, 0, hopping_policy)
        rows[regime] = ars.epoch(st, cfg, ars.RobotBatch(8, 1))
        thetas[regime] = st.theta
    np.testing.assert_array_equal(thetas["standard"], thetas["standard_long"])
    assert np.isnan(rows["standard"]["full_dim"]) and 1.0 <= rows["standard_long"]["full_dim"] < 5.5


def test_fine_tuning_starts_from_the_given_agent(hopping_policy):
    cfg = ars.ARSConfig.for_regime("fractal", **TINY)
    st = ars.initial_state(cfg, 0, hopping_policy)
    np.testing.assert_array_equal(st.theta, hopping_policy.W)
    np.testing.assert_array_equal(st.rms.mean, hopping_policy.mu)
    assert st.rms.count == hopping_policy.meta["obs_count"]
    assert st.epoch == hopping_policy.meta["epochs"] == 66  # fine-tuning counts on from the base agent
    assert st.steps == hopping_policy.meta["steps"]
    fresh = ars.initial_state(ars.ARSConfig(restart_stats=True), 0, hopping_policy)
    np.testing.assert_array_equal(fresh.rms.mean, np.zeros(11))


def test_regimes_and_bad_config():
    assert ars.ARSConfig.for_regime("fractal_noise").action_noise == 0.01
    assert ars.ARSConfig.for_regime("fractal_noise").obs_noise == 0.001
    assert not ars.ARSConfig.for_regime("standard").fractal
    long_noise = ars.ARSConfig.for_regime("standard_noise_long")  # the equal-training control
    assert (long_noise.action_noise, long_noise.obs_noise, long_noise.fractal, long_noise.log_dim) == (0.01, 0.001, False, True)
    assert ars.ARSConfig.for_regime("standard_long").action_noise == 0.0
    with pytest.raises(ValueError, match="regime must be one of"):
        ars.ARSConfig.for_regime("fancy")
    with pytest.raises(ValueError, match="top_b"):
        ars.ARSConfig(top_b=80)


def test_bias_variant_trains_and_saves(tmp_path):
    cfg = ars.ARSConfig(bias=True, alive_shift=0.0, **TINY)
    pol = ars.train(cfg, 0, 1, progress=False)
    assert pol.bias is not None and pol.bias.shape == (3,)
    pol.save(tmp_path / "p.npz")
    back = LinearPolicy.load(tmp_path / "p.npz")
    np.testing.assert_array_equal(back.bias, pol.bias)
    assert back.meta["config"]["bias"] is True


def test_policy_file_is_safe_and_checked(tmp_path, hopping_policy):
    p = tmp_path / "p.npz"
    hopping_policy.save(p)
    back = LinearPolicy.load(p)
    np.testing.assert_array_equal(back.W, hopping_policy.W)
    assert back.meta["regime"] == "standard"
    np.savez(tmp_path / "evil.npz", meta=np.array({"kind": "linear_policy"}, dtype=object), W=np.zeros((3, 11)))
    with pytest.raises(ValueError, match="not a fracmesh linear_policy file") as err:
        LinearPolicy.load(tmp_path / "evil.npz")
    assert "unsafely" not in str(err.value)  # never advise the user to unpickle a colleague's file
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(ValueError, match="not a fracmesh linear_policy file"):
        LinearPolicy.load(tmp_path / "text.npz")
    from fracmesh.atomic import save_npz

    save_npz(tmp_path / "bad.npz", {"kind": "linear_policy"}, W=np.zeros((3, 12)), mu=np.zeros(11), sigma=np.ones(11))
    with pytest.raises(ValueError, match=r"mu must have shape \(12,\)"):  # W and its statistics disagree
        LinearPolicy.load(tmp_path / "bad.npz")
    save_npz(tmp_path / "flat.npz", {"kind": "linear_policy"}, W=np.zeros(11), mu=np.zeros(11), sigma=np.ones(11))
    with pytest.raises(ValueError, match="W must have shape"):
        LinearPolicy.load(tmp_path / "flat.npz")


def test_alive_shift_is_applied_to_training_returns_only():
    from fracmesh.rollouts import run_episodes
    from fracmesh.simulator import RobotBatch

    sim = RobotBatch(2, 1)
    pol = LinearPolicy(np.zeros((3, 11)), np.zeros(11), np.ones(11))
    q, v = HOPPER.reset_states(sim.model, [0, 1])
    plain = run_episodes(sim, pol, q, v, max_steps=50)
    shifted = run_episodes(sim, pol, q, v, max_steps=50, alive_shift=1.0)
    np.testing.assert_allclose(shifted.returns, plain.returns - plain.lengths)


def test_a_checkpoint_of_other_inputs_is_discarded_not_resumed(tmp_path, capsys):
    cfg = ars.ARSConfig.for_regime("standard", **TINY)
    ck = str(tmp_path / "ck.npz")
    ars.train(cfg, 1, 2, progress=False, checkpoint=ck, stop_after=1, fingerprint="agent A")
    fresh = ars.train(cfg, 1, 2, progress=False, fingerprint="agent B")
    got = ars.train(cfg, 1, 2, progress=False, checkpoint=ck, fingerprint="agent B")
    assert "discarding checkpoint" in capsys.readouterr().err
    np.testing.assert_array_equal(got.W, fresh.W)
    # another seed with the same fingerprint is another run too
    ars.train(cfg, 1, 2, progress=False, checkpoint=ck, stop_after=1, fingerprint="B")
    other = ars.train(cfg, 2, 2, progress=False, checkpoint=ck, fingerprint="B")
    assert "discarding checkpoint" in capsys.readouterr().err
    np.testing.assert_array_equal(other.W, ars.train(cfg, 2, 2, progress=False, fingerprint="B").W)
