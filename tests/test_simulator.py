import gymnasium as gym
import mujoco
import numpy as np
import pytest

from fracmesh import robots
from fracmesh.robots import HOPPER, WALKER2D
from fracmesh.policies import LinearPolicy
from fracmesh.rollouts import ApexConfig, apex_step, run_episodes, seed_states
from fracmesh.simulator import RobotBatch


def _gym_episode(env_id, seed, act):
    env = gym.make(env_id)
    o, _ = env.reset(seed=seed)
    obs, ret, n = [o], 0.0, 0
    while True:
        o, r, term, trunc, _ = env.step(act(o, n))
        obs.append(o)
        ret += r
        n += 1
        if term or trunc:
            return np.array(obs[:-1]), ret, n


def _linear_policy(robot, hopping_policy):
    """The Hopper's trained fixture; for another robot a fixed random linear policy (closed loop all the same)."""
    if robot is HOPPER:
        return hopping_policy
    rng = np.random.default_rng(3)
    return LinearPolicy(rng.normal(0, 0.3, (robot.act_dim, robot.obs_dim)), np.zeros(robot.obs_dim), np.ones(robot.obs_dim))


@pytest.mark.parametrize("robot", [HOPPER, WALKER2D], ids=lambda r: r.env_id)
@pytest.mark.parametrize("kind", ["linear", "open_loop"])
def test_episodes_match_gymnasium(kind, robot, hopping_policy):
    seeds = [0, 3, 11]
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, (1000, robot.act_dim))
    if kind == "linear":
        pol = _linear_policy(robot, hopping_policy)
        act = lambda o, n: np.clip(pol.act(o[None], np.zeros(1, int))[0], -1, 1)
    else:
        class OpenLoop:
            mu, sigma = np.zeros(robot.obs_dim), np.ones(robot.obs_dim)
            t = 0

            def act(self, obs, rows):
                return np.repeat(actions[self.t % 1000][None], len(obs), 0)

        pol = OpenLoop()
        act = lambda o, n: actions[n]
    expected = [_gym_episode(robot.env_id, s, act) for s in seeds]
    sim = RobotBatch(len(seeds), 2, robot)
    qpos, qvel = robot.reset_states(sim.model, seeds)
    if kind == "open_loop":
        # step the shared open-loop policy's clock once per policy call
        orig = pol.act

        def ticking(obs, rows):
            if len(obs) == 1 and not obs.any():
                return orig(obs, rows)  # the shape probe
            a = orig(obs, rows)
            pol.t += 1
            return a

        pol.act = ticking
    ep = run_episodes(sim, pol, qpos, qvel, record=True)
    for i, (obs, ret, n) in enumerate(expected):
        assert ep.lengths[i] == n
        assert abs(ep.returns[i] - ret) < 1e-9
        np.testing.assert_allclose(ep.observations[i, :n], obs, rtol=0, atol=1e-9)
    if kind == "linear" and robot is HOPPER:
        assert ep.lengths.min() == 1000  # the fixture policy survives the whole episode


@pytest.mark.parametrize("robot", [HOPPER, WALKER2D], ids=lambda r: r.env_id)
def test_reset_states_match_gymnasium(robot):
    env = gym.make(robot.env_id)
    model = robot.load_model()
    for s in (0, 1, 12345):
        o, _ = env.reset(seed=s)
        qpos, qvel = robot.reset_states(model, [s])
        np.testing.assert_array_equal(robot.observation(qpos, qvel)[0], o)


def test_unknown_env_is_one_line_naming_the_choices():
    with pytest.raises(ValueError, match=r"unknown env 'Ant-v5': one of Hopper-v5, Walker2d-v5"):
        robots.get("Ant-v5")


def test_a_policy_of_another_robot_is_refused(hopping_policy, tmp_path):
    from fracmesh.agents import load_agent

    path = tmp_path / "p.npz"
    hopping_policy.save(str(path))
    with pytest.raises(ValueError, match=r"Walker2d-v5 needs \(6, 17\)"):
        load_agent(str(path), robot=WALKER2D)


def test_restore_is_bit_identical_across_batch_size_position_threads(hopping_policy, hop_seeds):
    pushes = np.array([[10.0, 0.0], [-10.0, 5.0]])
    states = np.repeat(hop_seeds[:2], 2, axis=0)
    pushes = np.tile(pushes, (2, 1))
    ref = apex_step(RobotBatch(4, 1), hopping_policy, states, pushes)
    for nsim, nthread, shift in ((4, 2, 0), (9, 2, 5), (64, 1, 60), (1, 1, 0)):
        sim = RobotBatch(nsim, nthread)
        if shift:
            # park other simulations in other states, then put ours at the end of the batch
            filler = np.repeat(hop_seeds[-1:], shift, 0)
            s = np.concatenate([filler, states]) if nsim >= shift + 4 else states
            p = np.concatenate([np.zeros((shift, 2)), pushes]) if nsim >= shift + 4 else pushes
            out = apex_step(sim, hopping_policy, s, p)
            got = (out.states[-4:], out.steps[-4:])
        else:
            out = apex_step(sim, hopping_policy, states, pushes)
            got = (out.states, out.steps)
        np.testing.assert_array_equal(got[0], ref.states)
        np.testing.assert_array_equal(got[1], ref.steps)


def test_push_is_exact_at_physics_step_resolution(hopping_policy, hop_seeds):
    """The step map's first 2 policy steps under a 0.01 s push equal a hand-written mj_step loop."""
    model = HOPPER.load_model()
    data = mujoco.MjData(model)
    s = hop_seeds[0]
    mujoco.mj_resetData(model, data)
    data.qpos[:], data.qvel[:] = s[:6], s[6:]
    mujoco.mj_forward(model, data)
    force = np.array([30.0, -20.0])
    for t in range(2):
        o = HOPPER.observation(data.qpos[None], data.qvel[None])
        data.ctrl[:] = np.clip(hopping_policy.act(o, np.zeros(1, int))[0], -1, 1)
        for k in range(4):
            phys = 4 * t + k
            data.xfrc_applied[1] = [force[0], 0, force[1], 0, 0, 0] if phys < 5 else 0.0
            mujoco.mj_step(model, data)
    cfg = ApexConfig(min_steps=1, max_steps=2)  # stops after 2 policy steps (as a failure: no apex)
    sim = RobotBatch(1, 1)
    apex_step(sim, hopping_policy, s[None], force[None], cfg=cfg)
    np.testing.assert_array_equal(sim.qpos[0], data.qpos)
    np.testing.assert_array_equal(sim.qvel[0], data.qvel)
    # a 0.008 s push (one policy step) gives a different state
    apex_step(sim, hopping_policy, s[None], force[None], cfg=ApexConfig(min_steps=1, max_steps=2, push_duration=0.008))
    assert not np.array_equal(sim.qpos[0], data.qpos)


def test_apex_is_a_local_maximum_of_torso_height(hopping_policy, hop_seeds, sim):
    tr = apex_step(sim, hopping_policy, hop_seeds, np.zeros((len(hop_seeds), 2)))
    assert not tr.failed.any()
    assert np.all(tr.steps > 40) and np.all(tr.steps < 150)  # one hop, not a fixed window
    # rerun with a window that ends one step before and one after: heights around the apex
    for i in range(len(hop_seeds)):
        n = int(tr.steps[i])  # apex at step n - 1
        zs = []
        for k in (n - 2, n - 1, n):
            apex_step(sim, hopping_policy, hop_seeds[i : i + 1], np.zeros((1, 2)), cfg=ApexConfig(min_steps=1, max_steps=k))
            zs.append(sim.qpos[0, 1])
        assert zs[1] == pytest.approx(tr.states[i, 1], abs=0)
        assert zs[1] > zs[0] and zs[1] >= zs[2]


def test_failure_rules_and_flight(hopping_policy, hop_seeds, sim):
    n = len(hop_seeds)
    assert apex_step(sim, hopping_policy, hop_seeds, np.tile([[3000.0, 0.0]], (n, 1))).failed.all()
    # a 3 kN upward push: the torso stays high (height rule holds) but tilts past 0.2 rad (unhealthy)
    up = np.tile([[0.0, 3000.0]], (n, 1))
    assert not apex_step(sim, hopping_policy, hop_seeds, up).failed.any()
    assert apex_step(sim, hopping_policy, hop_seeds, up, cfg=ApexConfig(failure="unhealthy")).failed.all()
    tiny = np.zeros((len(hop_seeds), 2))
    flight = apex_step(sim, hopping_policy, hop_seeds, tiny, cfg=ApexConfig(require_flight=True))
    assert not flight.failed.any()
    assert np.all(sim.ncon[: len(hop_seeds)] >= 0)
    # the window switch: a 50-step window is shorter than one hop, so every transition fails, upright: a lost
    # apex, not a fall; a 3 kN sideways push is a fall, not a lost apex
    short = apex_step(sim, hopping_policy, hop_seeds, tiny, cfg=ApexConfig(max_steps=50))
    assert short.failed.all() and short.lost.all()
    shoved = apex_step(sim, hopping_policy, hop_seeds, np.tile([[3000.0, 0.0]], (n, 1)))
    assert shoved.failed.all() and not shoved.lost.any() and not flight.lost.any()


def test_the_original_codes_one_peak_rule_keeps_the_windows_only_apex_and_fails_a_second_without_a_fall(
        hopping_policy, hop_seeds, sim):
    # the original code's rule: exactly one apex in the window. A window 5 steps past each seed's apex holds one: the
    # same next state as the height rule's, the window simulated to its end; three hops' window holds more (a lost
    # apex, upright); a window shorter than the hop none (lost); a 3 kN shove falls before any apex (not lost)
    tr = apex_step(sim, hopping_policy, hop_seeds, np.zeros((len(hop_seeds), 2)))
    for i, n in enumerate(tr.steps):
        s, zero = hop_seeds[i : i + 1], np.zeros((1, 2))
        one = apex_step(sim, hopping_policy, s, zero, cfg=ApexConfig(failure="one_peak", max_steps=int(n) + 5))
        assert not one.failed[0] and one.steps[0] == n + 5 and np.array_equal(one.states[0], tr.states[i])
        for window in (3 * int(n), int(n) - 5):
            off = apex_step(sim, hopping_policy, s, zero, cfg=ApexConfig(failure="one_peak", max_steps=window))
            assert off.failed[0] and off.lost[0] and np.isnan(off.states[0]).all()
        shoved = apex_step(sim, hopping_policy, s, np.array([[3000.0, 0.0]]),
                           cfg=ApexConfig(failure="one_peak", max_steps=3 * int(n)))
        assert shoved.failed[0] and not shoved.lost[0]
    # a robot that falls after the window's first apex: a 500 N forward push reaches an apex (the height rule's
    # transition succeeds) and the robot falls in the next hop; in a window of three hops that is a failure, and a
    # fall, not a lost apex
    s, push, w = hop_seeds[:1], np.array([[500.0, 0.0]]), 3 * int(tr.steps.max())
    first = apex_step(sim, hopping_policy, s, push)
    assert not first.failed[0] and apex_step(sim, hopping_policy, first.states, np.zeros((1, 2))).failed[0]
    late = apex_step(sim, hopping_policy, s, push, cfg=ApexConfig(failure="one_peak", max_steps=w))
    assert late.failed[0] and not late.lost[0]


def _torso_heights(sim, policy, state, steps):
    """(steps,) torso height after each policy step of the undisturbed policy from ``state`` (1, state_dim)."""
    ids = np.arange(1)
    sim.restore_states(ids, state)
    z = []
    for _ in range(steps):
        sim.step(ids, np.clip(policy.act(sim.observe(ids), np.zeros(1, dtype=np.int64)), -1.0, 1.0))
        z.append(sim.qpos[0, 1])
    return np.array(z)


def test_one_peaks_min_dip_counts_a_second_apex_only_past_the_dip_between_them(hopping_policy, hop_seeds, sim):
    # a window of three hops from a seed apex: the next two apexes are the hops', with a stance trough between; the
    # trough's depth below the lower of the first two apexes is the second apex's dip (from the heights themselves).
    # A tolerance below it: that apex is a second one (a lost apex, as without a tolerance); above it, neither later
    # apex is (the third's trough is as deep), so the window holds one: the height rule's next state
    s, zero = hop_seeds[:1], np.zeros((1, 2))
    n = int(apex_step(sim, hopping_policy, s, zero).steps[0])
    w = 3 * n
    z = _torso_heights(sim, hopping_policy, s, w)
    peaks = [i for i in range(9, w - 1) if z[i] > z[i - 1] and z[i] >= z[i + 1]]  # z[i]: after i + 1 steps (min_steps 10)
    first = peaks[0]
    second = next(t for t in peaks[1:] if z[first] - z[first:t].min() > 0.05)
    dip = min(z[first], z[second]) - z[first:second].min()
    assert dip > 0.05
    # the premise of "above": no later maximum stands 2 x dip above the trough since the first apex
    assert all(min(z[first], z[t]) - z[first + 1:t].min() < 2 * dip for t in peaks if t > first + 1)
    strict = apex_step(sim, hopping_policy, s, zero, cfg=ApexConfig(failure="one_peak", max_steps=w))
    below = apex_step(sim, hopping_policy, s, zero, cfg=ApexConfig(failure="one_peak", max_steps=w, min_dip=0.9 * dip))
    above = apex_step(sim, hopping_policy, s, zero, cfg=ApexConfig(failure="one_peak", max_steps=w, min_dip=2 * dip))
    assert strict.failed[0] and strict.lost[0] and below.failed[0] and below.lost[0]
    assert not above.failed[0] and np.array_equal(above.states[0], apex_step(sim, hopping_policy, s, zero).states[0])
    with pytest.raises(ValueError, match="min_dip"):
        ApexConfig(min_dip=0.01)  # the height rule has no second apex to tolerate
    with pytest.raises(ValueError, match="min_dip"):
        ApexConfig(failure="one_peak", min_dip=float("nan"))


def test_seed_states_and_errors(hopping_policy, sim, hop_seeds):
    assert hop_seeds.shape == (4, 12) and np.all(hop_seeds[:, 0] == 0)
    with pytest.raises(ValueError, match="states must have shape"):
        apex_step(sim, hopping_policy, np.zeros((3, 11)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="pushes must have shape"):
        apex_step(sim, hopping_policy, hop_seeds, np.zeros((1, 2)))
    bad = hop_seeds.copy()
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        apex_step(sim, hopping_policy, bad, np.zeros((len(bad), 2)))
    wrong = LinearPolicy(np.zeros((3, 11)), np.zeros(11), np.ones(11))
    wrong.W = np.zeros((2, 11))
    with pytest.raises(ValueError, match="policy returns actions of shape"):
        apex_step(sim, wrong, hop_seeds, np.zeros((len(hop_seeds), 2)))
    with pytest.raises(ValueError, match="multiple of the timestep"):
        apex_step(sim, hopping_policy, hop_seeds, np.zeros((len(hop_seeds), 2)), cfg=ApexConfig(push_duration=0.003))
    with pytest.raises(ValueError, match=r"mu must have shape \(12,\)"):
        LinearPolicy(np.zeros((3, 12)), np.zeros(11), np.ones(11))
    walker_shaped = LinearPolicy(np.zeros((6, 17)), np.zeros(17), np.ones(17))
    with pytest.raises(ValueError, match=r"the policy observes \(17,\), Hopper-v5 gives \(11,\)"):
        apex_step(sim, walker_shaped, hop_seeds, np.zeros((len(hop_seeds), 2)))
    standing = LinearPolicy(np.zeros((3, 11)), np.zeros(11), np.ones(11))
    with pytest.raises(ValueError, match="never reaches a steady hop"):
        seed_states(sim, standing, n_initial=2, drop=1, keep=1, cfg=ApexConfig(max_steps=30))
