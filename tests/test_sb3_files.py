"""Any SB3 / sb3-contrib model through fracmesh: algorithms read from the file, rl-zoo's published
files (old gym names, VecNormalize), and hostile files refused without running their code."""

import base64
import io
import json
import os
import shutil
import pickle
import zipfile

import numpy as np
import pytest

from fracmesh import safe_pickle, sb3_files
from fracmesh.robots import HOPPER
from fracmesh.agents import load_agent
from fracmesh.baselines import SB3Policy
from fracmesh.rollouts import run_episodes
from fracmesh.simulator import RobotBatch

ZOO = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "..", "shared", "agents", "rl-zoo")
needs_zoo = pytest.mark.skipif(not os.path.isdir(ZOO), reason=f"rl-zoo agents not found at {ZOO} (shared/ absent)")


def zoo(algo):
    return os.path.join(ZOO, algo, "Hopper-v3_1", "Hopper-v3.zip")


def episode_return(policy, steps=1000):
    sim = RobotBatch(1, 1)
    q, v = HOPPER.reset_states(sim.model, [0])
    ep = run_episodes(sim, policy, q, v, max_steps=steps)
    return float(ep.returns[0]), int(ep.lengths[0])


@needs_zoo
def test_zoo_ppo_loads_from_its_zip_alone_with_vecnormalize_and_hops():
    pol = load_agent(zoo("ppo"))
    assert pol.algo == "PPO" and pol.norm is not None
    np.testing.assert_allclose(pol.mu, pol.norm.mean)
    ret, n = episode_return(pol)
    assert ret >= 2000 and n == 1000


@needs_zoo
@needs_zoo
def test_a_zoo_model_without_its_statistics_is_an_error_unless_said_raw(tmp_path):
    lone = str(tmp_path / "Hopper-v3.zip")
    shutil.copy(zoo("ppo"), lone)  # the zip alone: its vecnormalize.pkl left behind
    with pytest.raises(ValueError, match="no observation statistics beside it") as e:
        SB3Policy.load(lone)
    assert "\n" not in str(e.value) and "--normalization none" in str(e.value)
    assert SB3Policy.load(lone, "none").norm is None


def test_zoo_sac_loads_without_normalization():
    pol = load_agent(zoo("sac"))
    assert pol.algo == "SAC" and pol.norm is None
    ret, n = episode_return(pol, 300)
    assert ret > 500


@needs_zoo
def test_zoo_vecnormalize_applied_as_sb3_does():
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    import gymnasium as gym

    norm = sb3_files.read_vecnormalize(sb3_files.zoo_vecnormalize(zoo("ppo")))
    venv = VecNormalize(DummyVecEnv([lambda: gym.make("Hopper-v5")]), training=False)
    venv.obs_rms.mean, venv.obs_rms.var = norm.mean, norm.var
    venv.clip_obs, venv.epsilon = norm.clip_obs, norm.epsilon
    obs = np.random.default_rng(1).normal(scale=30, size=(8, 11))
    np.testing.assert_array_equal(norm(obs), venv.normalize_obs(obs))


ALGOS = {  # algorithm: (module, class name, tiny kwargs, timesteps)
    "A2C": ("stable_baselines3", "A2C", {"n_steps": 8}, 16),
    "PPO": ("stable_baselines3", "PPO", {"n_steps": 32, "batch_size": 16, "n_epochs": 1}, 32),
    "SAC": ("stable_baselines3", "SAC", {"learning_starts": 10, "buffer_size": 200, "batch_size": 8}, 20),
    "TD3": ("stable_baselines3", "TD3", {"learning_starts": 10, "buffer_size": 200, "batch_size": 8}, 20),
    "DDPG": ("stable_baselines3", "DDPG", {"learning_starts": 10, "buffer_size": 200, "batch_size": 8}, 20),
    "TQC": ("sb3_contrib", "TQC", {"learning_starts": 10, "buffer_size": 200, "batch_size": 8}, 20),
    "CrossQ": ("sb3_contrib", "CrossQ", {"learning_starts": 10, "buffer_size": 200, "batch_size": 8}, 20),
    "TRPO": ("sb3_contrib", "TRPO", {"n_steps": 32, "batch_size": 16}, 32),
    "ARS": ("sb3_contrib", "ARS", {"n_delta": 2, "n_eval_episodes": 1}, 200),
}


@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_every_algorithm_round_trips(tmp_path, algo):
    import importlib

    import gymnasium as gym

    module, name, kwargs, steps = ALGOS[algo]
    cls = getattr(importlib.import_module(module), name)
    env = gym.make("Hopper-v5", max_episode_steps=50)
    model = cls("LinearPolicy" if algo == "ARS" else "MlpPolicy", env, seed=0, device="cpu", **kwargs)
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(None, []))  # no /tmp/SB3-<time> folder per test
    model.learn(steps)
    path = str(tmp_path / f"{algo}.zip")
    model.save(path)
    pol = SB3Policy.load(path, "none")  # trained on raw observations: said so
    assert pol.algo == algo
    obs = np.random.default_rng(0).normal(size=(9, 11))
    expected, _ = model.predict(obs.astype(np.float32), deterministic=True)
    got = pol.act(obs, np.zeros(9, int))  # numpy row by row (fracmesh.sb3_actor) against torch's batch
    np.testing.assert_allclose(got, np.asarray(expected, np.float64), rtol=0, atol=2e-5)
    assert np.array_equal(np.concatenate([pol.act(obs[i:i + 1], np.zeros(1, int)) for i in range(9)]), got)


def test_wrong_spaces_named_in_one_line(tmp_path):
    from stable_baselines3 import PPO

    model = PPO("MlpPolicy", "Pendulum-v1", n_steps=16, batch_size=8, device="cpu")
    path = str(tmp_path / "pendulum.zip")
    model.save(path)
    with pytest.raises(ValueError, match=r"PPO model observes Box\(3,\), the robot gives Box\(11,\)") as e:
        SB3Policy.load(path)
    assert "\n" not in str(e.value)


class _Exploit:
    """Unpickling this runs code that creates a file."""

    def __init__(self, target):
        self.target = target

    def __reduce__(self):
        return exec, (f"open({self.target!r}, 'w').write('pwned')",)


def hostile_zip(tmp_path, key):
    """A real tiny PPO zip whose ``key`` entry is replaced by a pickle that would create a file."""
    from stable_baselines3 import PPO

    path = str(tmp_path / "model.zip")
    PPO("MlpPolicy", "Hopper-v5", n_steps=16, batch_size=8, device="cpu").save(path)
    target = str(tmp_path / f"pwned_{key}")
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist()}
    data = json.loads(members["data"])
    data[key] = {":type:": "<class 'gymnasium.spaces.box.Box'>",
                 ":serialized:": base64.b64encode(pickle.dumps(_Exploit(target))).decode()}
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as z:
        for n, b in members.items():
            z.writestr(n, b)
    return path, target


@pytest.mark.parametrize("key", ["observation_space", "policy_kwargs", "ep_info_buffer"])
def test_hostile_model_zip_refused_and_nothing_runs(tmp_path, key):
    path, target = hostile_zip(tmp_path, key)
    with pytest.raises(ValueError, match=rf"entry '{key}': refused to unpickle builtins.exec") as e:
        SB3Policy.load(path)
    assert "\n" not in str(e.value)
    assert not os.path.exists(target)


def test_hostile_vecnormalize_refused_and_nothing_runs(tmp_path):
    target = str(tmp_path / "pwned")
    pkl = tmp_path / "vecnormalize.pkl"
    pkl.write_bytes(pickle.dumps(_Exploit(target)))
    with pytest.raises(ValueError, match="refused to unpickle builtins.exec"):
        sb3_files.read_vecnormalize(str(pkl))
    assert not os.path.exists(target)


def test_restricted_unpickler_reads_plain_data_and_refuses_the_rest():
    a = np.arange(6.0).reshape(2, 3)
    out = safe_pickle.loads(pickle.dumps({"a": a, "t": (1, 2.0)}))
    np.testing.assert_array_equal(out["a"], a)
    buf = io.BytesIO()
    pickle.dump(os.system, buf)
    with pytest.raises(safe_pickle.UnsafePickle, match="posix.system|os.system"):
        safe_pickle.loads(buf.getvalue())


def test_not_a_model_file(tmp_path):
    p = tmp_path / "x.zip"
    p.write_bytes(b"nope")
    with pytest.raises(ValueError, match="not a zip file"):
        SB3Policy.load(str(p))
    with zipfile.ZipFile(tmp_path / "y.zip", "w") as z:
        z.writestr("hello.txt", "hi")
    with pytest.raises(ValueError, match="not a Stable-Baselines3 model"):
        SB3Policy.load(str(tmp_path / "y.zip"))
