"""Augmented Random Search, version V2-t (Mania et al. 2018), with the fractal reward.

Linear policy ``a = clip(W (o - mu) / sigma, -1, 1)`` on Hopper-v5. Per epoch:
N Gaussian directions delta (3, 11), rollouts of W +/- nu delta (both of a pair
from the same reset state), the b best directions by max(r+, r-), step
``alpha / (b sigma_R) * sum (r+ - r-) delta`` with sigma_R the std of those 2b
returns; mu, sigma are the exact running statistics of every observation the
perturbed rollouts saw, updated once per epoch (SB3's ``RunningMeanStd``).

The fractal reward (Gillen & Byl 2020) divides each rollout's return by
clip(D_m, 1, n/2) of its normalised observations after a transient; a rollout
that ends early gets n/2 (n = 11). The ``*_long`` regimes are the equal-training
control: the plain reward for as many further epochs, D_m only logged.
"""

from __future__ import annotations

import csv
import os
import sys
import time
from dataclasses import asdict, dataclass, field

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd

from fracmesh import atomic
from fracmesh.dimension import mesh_dimension
from fracmesh.policies import LinearPolicy
from fracmesh.rollouts import run_episodes
from fracmesh.robots import HOPPER, Robot
from fracmesh.simulator import RobotBatch

METRIC_FIELDS = ("epoch", "steps", "mean_return", "max_return", "eval_return", "mean_dim", "full_dim", "wall_s")
REGIMES = ("standard", "standard_noise", "fractal", "fractal_noise", "standard_long", "standard_noise_long")


@dataclass(frozen=True)
class ARSConfig:
    """ARS hyperparameters. Defaults: the paper (V2-t, alpha 0.02, nu 0.025, N 50, b 20).

    The original code's choices are switches: ``n_directions=60``,
    ``step_divisor="N"``, ``bias=True``, ``alive_shift=0``, ``restart_stats=True``.
    """

    alpha: float = 0.02
    nu: float = 0.025
    n_directions: int = 50
    top_b: int = 20
    step_divisor: str = "b"
    bias: bool = False
    alive_shift: float = 1.0
    action_noise: float = 0.0
    obs_noise: float = 0.0
    fractal: bool = False
    log_dim: bool = False  # compute each rollout's D_m for the metrics without changing the reward
    fractal_transient: int = 200
    mesh_init_box: float = 1e-2
    mesh_factor: float = 1.5
    restart_stats: bool = False
    eval_episodes: int = 3
    max_steps: int = 1000  # both walkers' episode length

    def __post_init__(self) -> None:
        if not 1 <= self.top_b <= self.n_directions:
            raise ValueError(f"need 1 <= top_b <= n_directions, got {self.top_b}, {self.n_directions}")
        if self.step_divisor not in ("b", "N"):
            raise ValueError(f"step_divisor must be 'b' or 'N', got {self.step_divisor!r}")
        for name in ("alpha", "nu"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive")

    @classmethod
    def for_regime(cls, regime: str, **overrides) -> "ARSConfig":
        """The paper's regimes: noise adds action N(0, 0.01), observation N(0, 0.001); fractal the reward;
        ``*_long`` (the equal-training control) keeps the plain reward and logs D_m."""
        if regime not in REGIMES:
            raise ValueError(f"regime must be one of {REGIMES}, got {regime!r}")
        base: dict = {}
        if "noise" in regime:
            base.update(action_noise=0.01, obs_noise=0.001)
        if regime.startswith("fractal"):
            base.update(fractal=True)
        if regime.endswith("_long"):
            base.update(log_dim=True)
        base.update(overrides)
        return cls(**base)


def _sigma(rms: RunningMeanStd) -> np.ndarray:
    return np.where(rms.var < 1e-8, 1.0, np.sqrt(rms.var))


def fractal_divisor(obs: np.ndarray, length: int, cfg: ARSConfig, mu: np.ndarray, sigma: np.ndarray) -> float:
    """clip(D_m, 1, n/2) of one rollout's normalised observations (T, n) after the transient (n = 11 for the
    Hopper, 17 for Walker2d); n/2 for a rollout that ended before ``cfg.max_steps``."""
    top = obs.shape[1] / 2
    if length < cfg.max_steps or length <= cfg.fractal_transient:
        return top
    z = (obs[cfg.fractal_transient : length] - mu) / sigma
    d = mesh_dimension(z, init_box=cfg.mesh_init_box, factor=cfg.mesh_factor)
    return float(np.clip(d, 1.0, top))


def fractal_reward(returns: np.ndarray, divisors: np.ndarray) -> np.ndarray:
    """Returns (2N,) penalised by their divisors (2N,) >= 1: R / D where R >= 0, R * D below.

    The paper divides by D; its returns were positive. With the alive-bonus shift a
    short rollout's return can be negative, where dividing would *raise* it and
    invert the early-termination penalty; multiplying keeps a larger D always worse.
    """
    return np.where(returns >= 0, returns / divisors, returns * divisors)


@dataclass
class ARSState:
    """Everything an epoch depends on: weights (act_dim, obs_dim[+1]), statistics, counters, rng."""

    theta: np.ndarray
    rms: RunningMeanStd
    rng: np.random.Generator
    epoch: int = 0
    steps: int = 0
    meta: dict = field(default_factory=dict)

    def policy(self, cfg: ARSConfig, extra_meta: dict | None = None) -> LinearPolicy:
        W, b = (self.theta[:, :-1], self.theta[:, -1]) if cfg.bias else (self.theta, None)
        meta = {**self.meta, **(extra_meta or {}), "epochs": self.epoch, "steps": self.steps, "obs_count": self.rms.count}
        return LinearPolicy(W.copy(), self.rms.mean.copy(), _sigma(self.rms), None if b is None else b.copy(), meta)

    def save(self, path: str | os.PathLike) -> None:
        meta = {**self.meta, "kind": "ars_checkpoint", "epoch": self.epoch, "steps": self.steps,
                "count": self.rms.count, "rng": self.rng.bit_generator.state}
        atomic.save_npz(path, meta, theta=self.theta, mean=self.rms.mean, var=self.rms.var)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "ARSState":
        meta, arrays = atomic.load_npz(path, "ars_checkpoint", ("theta", "mean", "var"))
        rms = RunningMeanStd(shape=arrays["mean"].shape)
        rms.mean, rms.var, rms.count = arrays["mean"], arrays["var"], float(meta.pop("count"))
        rng = np.random.default_rng()
        rng.bit_generator.state = meta.pop("rng")
        epoch, steps = int(meta.pop("epoch")), int(meta.pop("steps"))
        meta.pop("kind")
        return cls(arrays["theta"], rms, rng, epoch, steps, meta)


def initial_state(cfg: ARSConfig, seed: int, init: LinearPolicy | None = None, robot: Robot = HOPPER) -> ARSState:
    """Zero weights and fresh statistics for ``robot``, or a copy of ``init`` (weights and statistics,
    and its epoch and step counts: a fine-tuning run counts on from its base agent)."""
    rng = np.random.default_rng(seed)
    rms = RunningMeanStd(shape=(robot.obs_dim,))
    theta = np.zeros((robot.act_dim, robot.obs_dim + int(cfg.bias)))
    if init is not None:
        if init.W.shape != (robot.act_dim, robot.obs_dim):
            raise ValueError(f"initial policy of shape {init.W.shape}, {robot.env_id} needs "
                             f"({robot.act_dim}, {robot.obs_dim})")
        theta[:, : robot.obs_dim] = init.W
        if cfg.bias and init.bias is not None:
            theta[:, -1] = init.bias
        if not cfg.restart_stats:
            rms.mean = init.mu.copy()
            rms.var = init.sigma.copy() ** 2
            rms.count = float(init.meta.get("obs_count", 1e-4))
    epoch = int(init.meta.get("epochs", 0)) if init is not None else 0
    steps = int(init.meta.get("steps", 0)) if init is not None else 0
    return ARSState(theta, rms, rng, epoch, steps, meta={"seed": int(seed)})


def _policies(theta: np.ndarray, cfg: ARSConfig, mu: np.ndarray, sigma: np.ndarray) -> LinearPolicy:
    if cfg.bias:
        return LinearPolicy(theta[..., :-1], mu, sigma, theta[..., -1])
    return LinearPolicy(theta, mu, sigma)


def evaluate(sim: RobotBatch, policy: LinearPolicy, episodes: int, seeds: np.ndarray) -> float:
    """Mean true return of the unperturbed, noiseless policy over seeded reset states."""
    qpos, qvel = sim.robot.reset_states(sim.model, seeds[:episodes])
    return float(run_episodes(sim, policy, qpos, qvel).returns.mean())


def update(theta: np.ndarray, deltas: np.ndarray, r_plus: np.ndarray, r_minus: np.ndarray, cfg: ARSConfig) -> np.ndarray:
    """The V2-t step: theta + alpha / (b sigma_R) * sum over the b best directions of (r+ - r-) delta.

    deltas (N, *theta.shape); r_plus, r_minus (N,). sigma_R is the std of the 2b
    kept returns (1 if they are all equal); divisor N instead of b with ``step_divisor="N"``.
    """
    top = np.argsort(-np.maximum(r_plus, r_minus), kind="stable")[: cfg.top_b]
    sigma_r = float(np.std(np.concatenate([r_plus[top], r_minus[top]])))
    if sigma_r < 1e-8:
        sigma_r = 1.0
    divisor = cfg.top_b if cfg.step_divisor == "b" else len(deltas)
    return theta + cfg.alpha / (divisor * sigma_r) * np.tensordot(r_plus[top] - r_minus[top], deltas[top], axes=1)


def epoch(state: ARSState, cfg: ARSConfig, sim: RobotBatch) -> dict:
    """One ARS V2-t epoch, in place on ``state``; returns its metrics row (no wall time)."""
    n = cfg.n_directions
    rng = state.rng
    deltas = rng.standard_normal((n,) + state.theta.shape)
    thetas = np.concatenate([state.theta + cfg.nu * deltas, state.theta - cfg.nu * deltas])
    reset_seeds = rng.integers(0, 2**31 - 1, size=n)
    qpos, qvel = sim.robot.reset_states(sim.model, np.concatenate([reset_seeds, reset_seeds]))
    mu, sigma = state.rms.mean.copy(), _sigma(state.rms)
    ep = run_episodes(
        sim, _policies(thetas, cfg, mu, sigma), qpos, qvel, np.arange(2 * n),
        max_steps=cfg.max_steps, action_noise=cfg.action_noise, obs_noise=cfg.obs_noise,
        rng=rng, alive_shift=cfg.alive_shift, record=True,
    )
    rewards = ep.returns.copy()
    dims = None
    if cfg.fractal or cfg.log_dim:
        dims = np.array([fractal_divisor(ep.observations[i], int(ep.lengths[i]), cfg, mu, sigma) for i in range(2 * n)])
    if cfg.fractal:
        rewards = fractal_reward(rewards, dims)
    state.theta = update(state.theta, deltas, rewards[:n], rewards[n:], cfg)
    visited = np.concatenate([ep.observations[i, : ep.lengths[i]] for i in range(2 * n)])
    state.rms.update(visited)
    state.epoch += 1
    state.steps += ep.steps
    eval_seeds = rng.integers(0, 2**31 - 1, size=max(cfg.eval_episodes, 1))
    eval_return = evaluate(sim, state.policy(cfg), cfg.eval_episodes, eval_seeds) if cfg.eval_episodes else float("nan")
    true_returns = ep.returns + cfg.alive_shift * ep.lengths
    full = ep.lengths >= cfg.max_steps  # rollouts whose divisor is their D_m, not the n/2 penalty
    return {
        "epoch": state.epoch,
        "steps": state.steps,
        "mean_return": float(true_returns.mean()),
        "max_return": float(true_returns.max()),
        "eval_return": eval_return,
        "mean_dim": float(dims.mean()) if dims is not None else float("nan"),
        "full_dim": float(dims[full].mean()) if dims is not None and full.any() else float("nan"),
    }


def _truncate_metrics(path: str, last_epoch: int) -> None:
    if not os.path.exists(path):
        return
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if int(r["epoch"]) <= last_epoch]
    with atomic.atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, METRIC_FIELDS)
            w.writeheader()
            w.writerows(rows)


def _append_metrics(path: str, row: dict) -> None:
    new = not os.path.exists(path)
    with open(path, "a", newline="") as f:
        w = csv.DictWriter(f, METRIC_FIELDS)
        if new:
            w.writeheader()
        w.writerow(row)
        f.flush()
        os.fsync(f.fileno())


def train(
    cfg: ARSConfig,
    seed: int,
    epochs: int,
    *,
    init: LinearPolicy | None = None,
    checkpoint: str | None = None,
    checkpoint_every: int = 1,
    metrics: str | None = None,
    nthread: int = 0,
    progress: bool = True,
    stop_after: int | None = None,
    meta: dict | None = None,
    robot: Robot = HOPPER,
    fingerprint: str = "",
) -> LinearPolicy:
    """Train a linear policy for ``robot`` for ``epochs`` epochs (total, counting a resumed checkpoint's) and return the policy.

    With ``checkpoint`` the state is saved every ``checkpoint_every`` epochs and a run
    restarted with the same arguments resumes from it, ending bit-identical to an
    uninterrupted run; a checkpoint whose ``fingerprint`` (a digest of the run's inputs,
    ``fracmesh.fingerprint``) or seed differs is discarded with one line. ``metrics`` is a CSV, one
    row per epoch. ``stop_after`` ends the run early after that many epochs of this call (to test
    resuming).
    """
    from tqdm import tqdm

    state = None
    if checkpoint and os.path.exists(checkpoint):
        try:
            state = ARSState.load(checkpoint)
            why = None if (state.meta.get("fingerprint", "") == fingerprint
                           and state.meta.get("train_seed", seed) == seed) else "its inputs differ from this run's"
        except ValueError as exc:
            why = str(exc)
        if why:
            print(f"ars: discarding checkpoint {checkpoint}: {why}", file=sys.stderr)
            os.remove(checkpoint)
            state = None
    if state is None:
        state = initial_state(cfg, seed, init, robot)
        state.meta.update({"config": asdict(cfg), **(meta or {}), "fingerprint": fingerprint, "train_seed": seed})
    if metrics:
        os.makedirs(os.path.dirname(metrics) or ".", exist_ok=True)
        _truncate_metrics(metrics, state.epoch)
    sim = RobotBatch(2 * cfg.n_directions, nthread, robot)
    if state.theta.shape[0] != robot.act_dim:
        raise ValueError(f"{checkpoint}: a checkpoint of {state.theta.shape[0]} actions, {robot.env_id} has {robot.act_dim}")
    bar = tqdm(total=epochs, initial=state.epoch, desc=f"ARS seed {seed}", disable=not progress, mininterval=2.0)
    done_here = 0
    while state.epoch < epochs and (stop_after is None or done_here < stop_after):
        t0, steps0 = time.perf_counter(), state.steps
        row = epoch(state, cfg, sim)
        row["wall_s"] = time.perf_counter() - t0
        if metrics:
            _append_metrics(metrics, row)
        if checkpoint and (state.epoch % checkpoint_every == 0 or state.epoch == epochs):
            state.save(checkpoint)
        done_here += 1
        bar.update(1)
        bar.set_postfix(eval=f"{row['eval_return']:.0f}", steps_per_s=f"{(state.steps - steps0) / row['wall_s']:.0f}")
    bar.close()
    return state.policy(cfg, {"config": asdict(cfg)})
