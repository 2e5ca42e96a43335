"""fracmesh.sb3_actor: an SB3 policy's deterministic action in numpy, equal to ``predict`` to float32's precision
and, unlike torch's batched product, the same bits for a row whatever batch it is evaluated in."""

import numpy as np
import pytest
from gymnasium import spaces
from torch import nn

from fracmesh import sb3_actor

OBS = spaces.Box(-np.inf, np.inf, (11,), np.float32)
ACT = spaces.Box(np.array([-2.0, -1.0, 0.0], np.float32), np.array([3.0, 1.0, 0.5], np.float32))  # not [-1, 1]


def _policies():
    from sb3_contrib.ars.policies import ARSLinearPolicy, ARSPolicy
    from sb3_contrib.crossq.policies import CrossQPolicy
    from sb3_contrib.tqc.policies import TQCPolicy
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.sac.policies import SACPolicy
    from stable_baselines3.td3.policies import TD3Policy

    lr = lambda _: 1e-3  # noqa: E731
    return {
        "ppo (tanh)": ActorCriticPolicy(OBS, ACT, lr, net_arch=[16, 16], activation_fn=nn.Tanh),
        "ppo (relu)": ActorCriticPolicy(OBS, ACT, lr, net_arch=dict(pi=[16, 8], vf=[4]), activation_fn=nn.ReLU),
        "sac": SACPolicy(OBS, ACT, lr, net_arch=[16, 16]),
        "tqc": TQCPolicy(OBS, ACT, lr, net_arch=[16, 16]),
        "td3": TD3Policy(OBS, ACT, lr, net_arch=[16, 16]),
        "crossq": CrossQPolicy(OBS, ACT, lr, net_arch=[16, 16]),
        "ars (mlp)": ARSPolicy(OBS, ACT, net_arch=[16]),
        "ars (linear)": ARSLinearPolicy(OBS, ACT, with_bias=True),
    }


@pytest.mark.parametrize("name", ["ppo (tanh)", "ppo (relu)", "sac", "tqc", "td3", "crossq", "ars (mlp)", "ars (linear)"])
def test_the_numpy_actor_is_predict_and_each_rows_bits_are_its_own(name):
    policy = _policies()[name]
    with __import__("torch").no_grad():  # weights large enough that the output map (clip or squash) matters
        for p in policy.parameters():
            p.mul_(4.0)
        for m in policy.modules():  # CrossQ's batch renormalisation: running statistics that are not 0 and 1
            if type(m).__name__ == "BatchRenorm1d":
                m.ra_mean.uniform_(-1, 1)
                m.ra_var.uniform_(0.5, 2)
    policy.set_training_mode(False)
    act = sb3_actor.actor(policy)
    obs = np.random.default_rng(0).normal(size=(300, 11))
    expected, _ = policy.predict(obs.astype(np.float32), deterministic=True)
    got = act(obs)
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=2e-5)  # float32 sums in another order
    assert np.all(got >= ACT.low) and np.all(got <= ACT.high)
    # a row alone, in a slice and in the whole batch: the same bits
    alone = np.stack([act(obs[i:i + 1])[0] for i in range(0, 300, 7)])
    assert np.array_equal(alone, got[::7]) and np.array_equal(act(obs[13:250]), got[13:250])


def test_an_actor_with_a_layer_it_cannot_evaluate_is_refused_by_name():
    from stable_baselines3.common.policies import ActorCriticPolicy

    policy = ActorCriticPolicy(OBS, ACT, lambda _: 1e-3, net_arch=[8], activation_fn=nn.ELU)
    with pytest.raises(ValueError, match="layer of type ELU"):
        sb3_actor.actor(policy)
    with pytest.raises(ValueError, match="Discrete action space"):
        sb3_actor.actor(ActorCriticPolicy(OBS, spaces.Discrete(3), lambda _: 1e-3))
