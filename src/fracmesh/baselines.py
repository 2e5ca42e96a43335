"""Stable-Baselines3 baseline policies: training (PPO, SAC) on a walker (Hopper-v5 by default), and any SB3
model as a batched policy.

Defaults are rl-baselines3-zoo's tuned ``Hopper-v4`` hyperparameters (config,
not code: ``ZOO_DEFAULTS`` is only the fallback), trained as the zoo trains them:
VecNormalize discounts returns with the agent's own ``gamma``, and an evaluation
every ``EVAL_EVERY`` steps (``EVAL_EPISODES`` deterministic episodes, the zoo's
``EvalCallback``) keeps the best checkpoint, which is the model saved. A model is
SB3's ``.zip`` plus, for VecNormalize, its observation statistics as a fracmesh
``.npz`` (no pickle).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from fracmesh import atomic, sb3_actor, sb3_files
from fracmesh.robots import HOPPER, Robot
from fracmesh.sb3_files import ObsNorm

ALGOS = ("ppo", "sac")

ZOO_DEFAULTS: dict[str, dict[str, Any]] = {
    "ppo": {
        "normalize": True, "n_timesteps": 1_000_000, "batch_size": 32, "n_steps": 512, "gamma": 0.999,
        "learning_rate": 9.80828e-05, "ent_coef": 0.00229519, "clip_range": 0.2, "n_epochs": 5,
        "gae_lambda": 0.99, "max_grad_norm": 0.7, "vf_coef": 0.835671,
        "policy_kwargs": {"log_std_init": -2, "ortho_init": False, "activation_fn": "relu",
                          "net_arch": {"pi": [256, 256], "vf": [256, 256]}},
    },
    "sac": {"normalize": False, "n_timesteps": 1_000_000, "learning_starts": 10_000},
}
EVAL_EVERY = 25_000  # policy steps between evaluations (rl-zoo's eval_freq)
EVAL_EPISODES = 5  # deterministic episodes per evaluation (rl-zoo's n_eval_episodes)


def _policy_kwargs(kwargs: dict[str, Any]) -> dict[str, Any]:
    import torch.nn as nn

    out = dict(kwargs)
    if "activation_fn" in out:
        out["activation_fn"] = {"relu": nn.ReLU, "tanh": nn.Tanh}[out["activation_fn"]]
    return out


def train_sb3(algo: str, seed: int, out_zip: str, hyperparams: dict[str, Any] | None = None,
              n_timesteps: int | None = None, progress: bool = False, env_id: str = "Hopper-v5",
              eval_every: int = EVAL_EVERY) -> dict[str, Any]:
    """Train ``algo`` on ``env_id`` from ``seed``; write ``out_zip`` (+ ``<stem>_norm.npz`` if normalised).

    Every ``eval_every`` steps the policy is evaluated on a separate environment; the best
    evaluation's weights (and observation statistics) are the model written, the final ones if no
    evaluation ran. Returns a summary: timesteps, the evaluation curve and the step kept.
    """
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import VecNormalize

    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    hp = {**ZOO_DEFAULTS[algo], **(hyperparams or {})}
    normalize = bool(hp.pop("normalize"))
    steps = int(n_timesteps if n_timesteps is not None else hp.pop("n_timesteps"))
    hp.pop("n_timesteps", None)
    if "policy_kwargs" in hp:
        hp["policy_kwargs"] = _policy_kwargs(hp["policy_kwargs"])
    torch.set_num_threads(1)
    env = make_vec_env(env_id, n_envs=1, seed=seed)
    eval_env = make_vec_env(env_id, n_envs=1, seed=seed + 10_000)
    if normalize:
        gamma = float(hp.get("gamma", 0.99))
        env = VecNormalize(env, norm_obs=True, norm_reward=True, gamma=gamma)
        eval_env = VecNormalize(eval_env, norm_obs=True, norm_reward=False, training=False, gamma=gamma)
    cls = {"ppo": PPO, "sac": SAC}[algo]
    model = cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **hp)
    model.set_logger(Logger(None, []))  # SB3's default logger makes a /tmp/SB3-<time> folder per run
    keep = _keep_best(env if normalize else None)
    evaluator = EvalCallback(eval_env, callback_after_eval=keep, n_eval_episodes=EVAL_EPISODES,
                             eval_freq=eval_every, deterministic=True, verbose=0)
    model.learn(total_timesteps=steps, progress_bar=progress, callback=evaluator)
    kept = {"timestep": steps, "eval_return": None}
    if keep.policy is not None:
        model.policy.load_state_dict(keep.policy)
        kept = {"timestep": keep.best[0], "eval_return": keep.best[1]}
    with atomic.atomic_path(out_zip) as tmp:
        model.save(tmp)
    norm = norm_path(out_zip)
    if normalize:
        mean, var = keep.obs_stats if keep.obs_stats is not None else (env.obs_rms.mean, env.obs_rms.var)
        atomic.save_npz(norm, {"kind": "obs_norm", "clip_obs": env.clip_obs, "epsilon": env.epsilon},
                        mean=mean, var=var)
    else:  # declared: this model acts on raw observations (fracmesh.baselines.read_normalization)
        atomic.save_npz(norm, {"kind": "obs_norm", "raw": True})
    return {"algo": algo, "seed": seed, "timesteps": steps, "normalize": normalize,
            "evaluations": {"timesteps": [t for t, _ in keep.curve], "mean_return": [r for _, r in keep.curve],
                            "episodes": EVAL_EPISODES},
            "kept": kept}


def _keep_best(env):
    """A ``callback_after_eval`` for SB3's EvalCallback: records (timestep, mean return) of every
    evaluation in ``curve`` and, at each new best, copies the policy's weights and, when training
    under VecNormalize (``env``), its observation statistics."""
    import copy

    from stable_baselines3.common.callbacks import BaseCallback

    class KeepBest(BaseCallback):
        def __init__(self):
            super().__init__()
            self.curve: list[tuple[int, float]] = []
            self.best: tuple[int, float] | None = None
            self.policy: dict | None = None
            self.obs_stats: tuple[np.ndarray, np.ndarray] | None = None

        def _on_step(self) -> bool:
            point = (int(self.parent.num_timesteps), float(self.parent.last_mean_reward))
            self.curve.append(point)
            if self.best is None or point[1] > self.best[1]:
                self.best = point
                self.policy = copy.deepcopy(self.model.policy.state_dict())
                if env is not None:
                    self.obs_stats = (env.obs_rms.mean.copy(), env.obs_rms.var.copy())
            return True

    return KeepBest()


def norm_path(model_zip: str) -> str:
    """Where a model's observation-normalisation statistics live."""
    return os.path.splitext(model_zip)[0] + "_norm.npz"


NO_NORMALIZATION = "none"  # what a user says for a model trained on raw observations


def find_normalization(model_zip: str) -> str | None:
    """The observation statistics beside a model: fracmesh's ``<stem>_norm.npz``, else rl-zoo's
    ``<stem>/vecnormalize.pkl``; None if neither exists."""
    own = norm_path(model_zip)
    return own if os.path.exists(own) else sb3_files.zoo_vecnormalize(model_zip)


def read_normalization(path: str) -> ObsNorm | None:
    """Observation statistics from a fracmesh ``.npz`` or a pickled VecNormalize (read safely); None for
    a fracmesh ``.npz`` that declares the model raw (``{"raw": true}``, written by ``train_sb3``)."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"normalization file {path} does not exist")
    if path.endswith(".npz"):
        meta, _ = atomic.load_npz(path, "obs_norm", ())
        if meta.get("raw"):  # a model trained on raw observations, said so beside it
            return None
        meta, arrays = atomic.load_npz(path, "obs_norm", ("mean", "var"))
        return ObsNorm(arrays["mean"], arrays["var"], float(meta["clip_obs"]), float(meta["epsilon"]))
    return sb3_files.read_vecnormalize(path)


@dataclass
class SB3Policy:
    """A trained SB3 / sb3-contrib model as a batched deterministic fracmesh policy.

    ``act`` evaluates the model's deterministic action for all simulations (``rows`` is ignored) on
    observations normalised by ``norm`` (VecNormalize's statistics, None if the model was
    trained without), in numpy row by row (``fracmesh.sb3_actor``: torch's batched product gives a row
    bits that depend on its batch). ``mu``/``sigma`` (11,) key the mesh boxes; ``algo`` names the algorithm.
    """

    model: Any
    algo: str
    norm: ObsNorm | None
    mu: np.ndarray
    sigma: np.ndarray
    actor: sb3_actor.Actor

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        return obs if self.norm is None else self.norm(obs)

    def act(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        return self.actor(self.normalize(obs)).reshape(len(obs), -1)

    @classmethod
    def load(cls, model_zip: str, normalization: str | None = None, robot: Robot = HOPPER) -> "SB3Policy":
        """Load ``model_zip`` (any SB3 / sb3-contrib algorithm for ``robot``, read safely) and its observation
        statistics: ``normalization`` (``.npz`` or ``vecnormalize.pkl``), else found beside the model;
        ``normalization="none"`` for a model trained on raw observations (rl-zoo's own config.yml beside
        the model says so too, when it has no ``normalize``). Statistics that are neither found nor
        declared absent are an error: a zoo model without its VecNormalize acts on the wrong
        inputs (it falls), which would read as a result.

        The mesh statistics are VecNormalize's where the model has them, else measured from the
        policy's own rollouts.
        """
        import torch

        torch.set_num_threads(1)
        model, algo = sb3_files.load_model(model_zip, robot.obs_dim, robot.act_dim)
        path = None if normalization == NO_NORMALIZATION else (normalization or find_normalization(model_zip))
        if path is None and normalization != NO_NORMALIZATION and not sb3_files.zoo_trained_raw(model_zip):
            raise ValueError(f"{model_zip}: no observation statistics beside it ({os.path.basename(norm_path(model_zip))}, "
                             "or rl-zoo's <env>/vecnormalize.pkl); name them with --normalization FILE, or say "
                             "--normalization none if the model was trained on raw observations")
        norm = read_normalization(path) if path else None
        if norm is not None and norm.mean.shape != (robot.obs_dim,):
            raise ValueError(f"{path}: statistics of shape {norm.mean.shape}, {robot.env_id} observes ({robot.obs_dim},)")
        pol = cls(model, algo, norm, np.zeros(robot.obs_dim), np.ones(robot.obs_dim), sb3_actor.actor(model.policy))
        if norm is not None:
            pol.mu, pol.sigma = norm.mean.copy(), np.sqrt(norm.var + norm.epsilon)
        else:
            pol.mu, pol.sigma = rollout_statistics(pol, robot)
        return pol


def rollout_statistics(policy, robot: Robot = HOPPER, episodes: int = 10, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std (obs_dim,) of the observations of ``episodes`` seeded noiseless episodes of ``robot``."""
    from fracmesh.rollouts import run_episodes
    from fracmesh.simulator import RobotBatch

    sim = RobotBatch(episodes, robot=robot)
    qpos, qvel = robot.reset_states(sim.model, np.random.SeedSequence(seed).generate_state(episodes))
    ep = run_episodes(sim, policy, qpos, qvel, record=True)
    obs = np.concatenate([ep.observations[i, : ep.lengths[i]] for i in range(episodes)])
    std = obs.std(axis=0)
    return obs.mean(axis=0), np.where(std < 1e-8, 1.0, std)
