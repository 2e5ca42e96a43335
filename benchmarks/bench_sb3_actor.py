"""What evaluating an SB3 agent row by row in numpy (``fracmesh.sb3_actor``) costs beside torch's batched
``predict``, on the same observations in the same run: the actor alone per row, and a whole rollout step (the
physics of ``RobotBatch`` plus the policy) per simulation, for each model given.

    python benchmarks/bench_sb3_actor.py reference/agents/sb3/ppo/seed0/model.zip --batch 64 1000
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from fracmesh.agents import load_agent
from fracmesh.robots import HOPPER
from fracmesh.rollouts import run_episodes
from fracmesh.simulator import RobotBatch


class TorchPredict:
    """The policy as it was evaluated before: one batched float32 ``predict`` (the baseline)."""

    def __init__(self, pol):
        self.pol, self.mu, self.sigma = pol, pol.mu, pol.sigma

    def act(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        a, _ = self.pol.model.policy.predict(self.pol.normalize(obs).astype(np.float32), deterministic=True)
        return np.asarray(a, np.float64).reshape(len(obs), -1)


def per_row(fn, obs: np.ndarray, repeats: int) -> float:
    """Seconds per row of ``fn(obs)``, the best of ``repeats``."""
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn(obs)
        best = min(best, time.perf_counter() - t)
    return best / len(obs)


def per_step(policy, nsim: int, steps: int) -> float:
    """Seconds per simulation step of ``nsim`` noiseless episodes of ``steps`` policy steps (physics + policy)."""
    sim = RobotBatch(nsim, 1)
    q, v = HOPPER.reset_states(sim.model, list(range(nsim)))
    t = time.perf_counter()
    ep = run_episodes(sim, policy, q, v, max_steps=steps)
    return (time.perf_counter() - t) / max(1, int(ep.lengths.sum()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="+")
    ap.add_argument("--batch", type=int, nargs="+", default=[64, 1000])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=300)
    a = ap.parse_args()
    for path in a.models:
        pol = load_agent(path)
        base = TorchPredict(pol)
        rng = np.random.default_rng(0)
        print(path)
        for b in a.batch:
            obs = pol.mu + pol.sigma * rng.standard_normal((b, HOPPER.obs_dim))
            tn = per_row(lambda o: pol.act(o, np.zeros(len(o), int)), obs, a.repeats)
            tt = per_row(lambda o: base.act(o, np.zeros(len(o), int)), obs, a.repeats)
            print(f"  actor, batch {b}: numpy {tn * 1e6:.1f} us/row, torch {tt * 1e6:.1f} us/row, ratio {tn / tt:.1f}x")
        for b in a.batch:
            sn, st = per_step(pol, b, a.steps), per_step(base, b, a.steps)
            print(f"  rollout step, {b} simulations: numpy {sn * 1e6:.1f} us, torch {st * 1e6:.1f} us, ratio {sn / st:.2f}x")


if __name__ == "__main__":
    main()
