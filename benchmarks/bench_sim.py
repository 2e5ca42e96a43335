"""Simulator speed per robot: policy steps per second, measured in one run, and the apex step map's cost.

For each robot (Hopper-v5, Walker2d-v5), with its committed walking agent:
(a) gymnasium ``env.step`` loop, one process, numpy linear policy;
(b) bare ``mujoco.mj_step(model, data, nstep=4)`` loop of the same model, one process, same policy (the per-core bound);
(c) fracmesh batched episodes on all cores;
(d) the apex step map (25 linear pushes from the seed states) in policy steps/s.
Then the map's period (policy steps and seconds per transition: one hop of the Hopper, one step of a
walker) and how often requiring flight at the apex changes the transition. Targets (2 cores):
(c)/(a) >= 2.7 and (c), (d) >= 0.9 x cores x (b).

    python benchmarks/bench_sim.py [--env Hopper-v5 Walker2d-v5] [--seconds 5]
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

from fracmesh import robots
from fracmesh.physics_bound import physics_bound
from fracmesh.policies import LinearPolicy
from fracmesh.rollouts import ApexConfig, apex_step, run_episodes, seed_states
from fracmesh.simulator import RobotBatch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
AGENTS = {"Hopper-v5": "tests/data/hopper_ars_seed0.npz", "Walker2d-v5": "tests/data/walker2d_ars_seed0.npz"}


def act(pol: LinearPolicy, o: np.ndarray) -> np.ndarray:
    return np.clip(pol.W @ ((o - pol.mu) / pol.sigma), -1, 1)


def gym_rate(pol, seconds, robot):
    env = gym.make(robot.env_id)
    o, _ = env.reset(seed=0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        o, _, term, trunc, _ = env.step(act(pol, o))
        n += 1
        if term or trunc:
            o, _ = env.reset()
    return n / (time.perf_counter() - t0)


def batch_rate(pol, nsim, robot):
    sim = RobotBatch(nsim, robot=robot)
    q, v = robot.reset_states(sim.model, range(nsim))
    t0 = time.perf_counter()
    ep = run_episodes(sim, pol, q, v)
    return ep.steps / (time.perf_counter() - t0), sim.batch.nthread


def bench(robot, pol, seconds, nsim) -> None:
    ra = gym_rate(pol, seconds, robot)
    rb = physics_bound(pol, seconds, robot)
    rc, cores = batch_rate(pol, nsim, robot)
    print(f"== {robot.env_id} ==")
    print(f"(a) gymnasium env.step loop:        {ra:9.0f} policy steps/s")
    print(f"(b) bare mj_step(nstep=4) loop:      {rb:9.0f} policy steps/s (per-core bound)")
    print(f"(c) fracmesh batched, {cores} threads:   {rc:9.0f} policy steps/s ({nsim} simulations)")

    sim = RobotBatch(2500, robot=robot)
    seeds = seed_states(sim, pol, n_initial=10, drop=5, keep=3)
    pushes = np.concatenate([np.linspace(-15, 15, 25)[:, None], np.zeros((25, 1))], 1)
    states = np.repeat(seeds, 25, 0)
    pz = np.tile(pushes, (len(seeds), 1))
    t0 = time.perf_counter()
    tr = apex_step(sim, pol, states, pz)
    dt = time.perf_counter() - t0
    rd = tr.steps.sum() / dt
    print(f"(d) apex step map, {cores} threads:    {rd:9.0f} policy steps/s ({len(states)} transitions, "
          f"{len(states) / dt:.0f}/s)")
    print(f"(c)/(a) = {rc / ra:.2f} (target >= 2.7);  (c)/(cores x (b)) = {rc / (cores * rb):.2f}, "
          f"(d)/(cores x (b)) = {rd / (cores * rb):.2f} (target >= 0.9)")
    period = tr.steps[~tr.failed]
    dt_step = robot.policy_dt(sim.model)
    print(f"apex-to-apex period: mean {period.mean():.1f} policy steps ({period.mean() * dt_step:.3f} s), "
          f"range {period.min()}-{period.max()}; {tr.failed.mean():.3f} of the transitions fail")
    fl = apex_step(sim, pol, states, pz, cfg=ApexConfig(require_flight=True))
    differ = ~np.all(np.isclose(np.nan_to_num(fl.states), np.nan_to_num(tr.states), rtol=0, atol=0), axis=1)
    print(f"require_flight changes {differ.mean():.1%} of these transitions (mean steps {fl.steps.mean():.1f}, "
          f"{fl.failed.mean():.3f} fail); the torso-height apex is in flight in {1 - differ.mean():.1%} of them")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", nargs="+", default=list(AGENTS), choices=list(robots.ROBOTS))
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--nsim", type=int, default=256)
    a = p.parse_args()
    for env_id in a.env:
        bench(robots.get(env_id), LinearPolicy.load(os.path.join(ROOT, AGENTS[env_id])), a.seconds, a.nsim)


if __name__ == "__main__":
    main()
