import numpy as np
import pytest

from fracmesh.robots import HOPPER
from fracmesh.baselines import SB3Policy, train_sb3
from fracmesh.rollouts import run_episodes
from fracmesh.simulator import RobotBatch

TINY = {
    "ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 1},
    "sac": {"learning_starts": 50, "batch_size": 32, "buffer_size": 1000},
}


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_wrapped_sb3_policy_matches_predict(tmp_path, algo):
    out = str(tmp_path / f"{algo}.zip")
    info = train_sb3(algo, 0, out, TINY[algo], n_timesteps=128)
    assert info["normalize"] == (algo == "ppo")
    pol = SB3Policy.load(out)
    obs = np.random.default_rng(0).normal(size=(37, 11))
    expected, _ = pol.model.predict(pol.normalize(obs).astype(np.float32), deterministic=True)
    got = pol.act(obs, np.zeros(37, int))
    np.testing.assert_allclose(got, expected, rtol=0, atol=2e-5)  # float64 numpy against float32 torch
    # a row's action does not depend on the batch it is in (torch's batched product: 244 of 257 rows differed)
    assert np.array_equal(np.concatenate([pol.act(obs[i:i + 1], np.zeros(1, int)) for i in range(37)]), got)
    if algo == "ppo":  # mesh statistics from VecNormalize
        np.testing.assert_allclose(pol.mu, pol.norm.mean)
    else:  # from its own rollouts
        assert pol.norm is None and pol.sigma.shape == (11,) and np.all(pol.sigma > 0)
    sim = RobotBatch(3, 1)
    q, v = HOPPER.reset_states(sim.model, [0, 1, 2])
    ep = run_episodes(sim, pol, q, v, max_steps=20)
    assert ep.lengths.min() >= 1



def test_training_evaluates_periodically_and_keeps_the_best_evaluation(tmp_path):
    out = str(tmp_path / "ppo.zip")
    info = train_sb3("ppo", 0, out, TINY["ppo"], n_timesteps=512, eval_every=128)
    curve = info["evaluations"]
    assert curve["timesteps"] == [128, 256, 384, 512] and len(curve["mean_return"]) == 4
    best = int(np.argmax(curve["mean_return"]))
    assert info["kept"] == {"timestep": curve["timesteps"][best], "eval_return": curve["mean_return"][best]}
    # no evaluation within the budget: the final model, said so
    info = train_sb3("sac", 0, str(tmp_path / "sac.zip"), TINY["sac"], n_timesteps=128, eval_every=1000)
    assert info["evaluations"]["timesteps"] == [] and info["kept"] == {"timestep": 128, "eval_return": None}
