import gymnasium as gym
import mujoco
import numpy as np
import pytest

from fracmesh import hopper
from fracmesh.policies import LinearPolicy
from fracmesh.rollouts import ApexConfig, apex_step, run_episodes, seed_states
from fracmesh.simulator import HopperBatch


def _gym_episode(seed, act):
    env = gym.make("Hopper-v5")
    o, _ = env.reset(seed=seed)
    obs, ret, n = [o], 0.0, 0
    while True:
        o, r, term, trunc, _ = env.step(act(o, n))
        obs.append(o)
        ret += r
        n += 1
        if term or trunc:
            return np.array(obs[:-1]), ret, n


@pytest.mark.parametrize("kind", ["linear", "open_loop"])
def test_episodes_match_gymnasium(kind, hopping_policy):
    seeds = [0, 3, 11]
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, (1000, 3))
    if kind == "linear":
        pol = hopping_policy
        act = lambda o, n: np.clip(pol.act(o[None], np.zeros(1, int))[0], -1, 1)
    else:
        class OpenLoop:
            mu, sigma = np.zeros(11), np.ones(11)
            t = 0

            def act(self, obs, rows):
                return np.repeat(actions[self.t % 1000][None], len(obs), 0)

        pol = OpenLoop()
        act = lambda o, n: actions[n]
    expected = [_gym_episode(s, act) for s in seeds]
    sim = HopperBatch(len(seeds), 2)
    qpos, qvel = hopper.reset_states(sim.model, seeds)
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
    if kind == "linear":
        assert ep.lengths.min() == 1000  # the fixture policy survives the whole episode


def test_reset_states_match_gymnasium():
    env = gym.make("Hopper-v5")
    model = hopper.load_model()
    for s in (0, 1, 12345):
        o, _ = env.reset(seed=s)
        qpos, qvel = hopper.reset_states(model, [s])
        np.testing.assert_array_equal(hopper.observation(qpos, qvel)[0], o)


def test_restore_is_bit_identical_across_batch_size_position_threads(hopping_policy, hop_seeds):
    pushes = np.array([[10.0, 0.0], [-10.0, 5.0]])
    states = np.repeat(hop_seeds[:2], 2, axis=0)
    pushes = np.tile(pushes, (2, 1))
    ref = apex_step(HopperBatch(4, 1), hopping_policy, states, pushes)
    for nsim, nthread, shift in ((4, 2, 0), (9, 2, 5), (64, 1, 60), (1, 1, 0)):
        sim = HopperBatch(nsim, nthread)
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
    model = hopper.load_model()
    data = mujoco.MjData(model)
    s = hop_seeds[0]
    mujoco.mj_resetData(model, data)
    data.qpos[:], data.qvel[:] = s[:6], s[6:]
    mujoco.mj_forward(model, data)
    force = np.array([30.0, -20.0])
    for t in range(2):
        o = hopper.observation(data.qpos[None], data.qvel[None])
        data.ctrl[:] = np.clip(hopping_policy.act(o, np.zeros(1, int))[0], -1, 1)
        for k in range(4):
            phys = 4 * t + k
            data.xfrc_applied[1] = [force[0], 0, force[1], 0, 0, 0] if phys < 5 else 0.0
            mujoco.mj_step(model, data)
    cfg = ApexConfig(min_steps=1, max_steps=2)  # stops after 2 policy steps (as a failure: no apex)
    sim = HopperBatch(1, 1)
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
    # the window switch: a 50-step window is shorter than one hop, so every transition fails
    assert apex_step(sim, hopping_policy, hop_seeds, tiny, cfg=ApexConfig(max_steps=50)).failed.all()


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
    with pytest.raises(ValueError, match="W must have shape"):
        LinearPolicy(np.zeros((3, 12)), np.zeros(11), np.ones(11))
    standing = LinearPolicy(np.zeros((3, 11)), np.zeros(11), np.ones(11))
    with pytest.raises(ValueError, match="never reaches a steady hop"):
        seed_states(sim, standing, n_initial=2, drop=1, keep=1, cfg=ApexConfig(max_steps=30))
