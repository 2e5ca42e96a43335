"""Simulator speed: policy steps per second, measured in one run, and the step map's cost.

(a) gymnasium Hopper-v5 ``env.step`` loop, one process, numpy linear policy;
(b) bare ``mujoco.mj_step(model, data, nstep=4)`` loop, one process, same policy (the per-core bound);
(c) fracmesh batched episodes on all cores.
Then the apex step map: mean policy steps per transition against a fixed 100-step window, and how
often requiring flight at the apex changes the transition. Targets (2 cores): (c)/(a) >= 2.7 and
(c) >= 0.9 x cores x (b).

    python benchmarks/bench_sim.py [--policy tests/data/hopper_ars_seed0.npz] [--seconds 5]
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

from fracmesh.robots import HOPPER
from fracmesh.cost import physics_bound
from fracmesh.policies import LinearPolicy
from fracmesh.rollouts import ApexConfig, apex_step, run_episodes, seed_states
from fracmesh.simulator import RobotBatch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def act(pol: LinearPolicy, o: np.ndarray) -> np.ndarray:
    return np.clip(pol.W @ ((o - pol.mu) / pol.sigma), -1, 1)


def gym_rate(pol, seconds):
    env = gym.make("Hopper-v5")
    o, _ = env.reset(seed=0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        o, _, term, trunc, _ = env.step(act(pol, o))
        n += 1
        if term or trunc:
            o, _ = env.reset()
    return n / (time.perf_counter() - t0)


def batch_rate(pol, nsim):
    sim = RobotBatch(nsim)
    q, v = HOPPER.reset_states(sim.model, range(nsim))
    t0 = time.perf_counter()
    ep = run_episodes(sim, pol, q, v)
    return ep.steps / (time.perf_counter() - t0), sim.batch.nthread


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", default=os.path.join(ROOT, "tests/data/hopper_ars_seed0.npz"))
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--nsim", type=int, default=256)
    a = p.parse_args()
    pol = LinearPolicy.load(a.policy)
    ra = gym_rate(pol, a.seconds)
    rb = physics_bound(pol, a.seconds)
    rc, cores = batch_rate(pol, a.nsim)
    print(f"(a) gymnasium env.step loop:        {ra:9.0f} policy steps/s")
    print(f"(b) bare mj_step(nstep=4) loop:      {rb:9.0f} policy steps/s (per-core bound)")
    print(f"(c) fracmesh batched, {cores} threads:   {rc:9.0f} policy steps/s ({a.nsim} simulations)")
    print(f"(c)/(a) = {rc / ra:.2f} (target >= 2.7);  (c)/(cores x (b)) = {rc / (cores * rb):.2f} (target >= 0.9)")

    sim = RobotBatch(2500)
    seeds = seed_states(sim, pol, n_initial=10, drop=5, keep=3)
    pushes = np.concatenate([np.linspace(-15, 15, 25)[:, None], np.zeros((25, 1))], 1)
    states = np.repeat(seeds, 25, 0)
    pz = np.tile(pushes, (len(seeds), 1))
    t0 = time.perf_counter()
    tr = apex_step(sim, pol, states, pz)
    dt = time.perf_counter() - t0
    mean_steps = tr.steps.mean()
    print(f"step map: {len(states)} transitions in {dt:.1f} s ({len(states) / dt:.0f}/s), "
          f"mean {mean_steps:.1f} policy steps per transition vs a fixed 100-step window: "
          f"{100 / mean_steps:.2f}x fewer steps; {tr.failed.mean():.3f} failed")
    fl = apex_step(sim, pol, states, pz, cfg=ApexConfig(require_flight=True))
    differ = ~np.all(np.isclose(np.nan_to_num(fl.states), np.nan_to_num(tr.states), rtol=0, atol=0), axis=1)
    print(f"require_flight changes {differ.mean():.3%} of these transitions "
          f"(mean steps {fl.steps.mean():.1f}); the torso-height apex is in flight in "
          f"{1 - differ.mean():.3%} of them")


if __name__ == "__main__":
    main()
