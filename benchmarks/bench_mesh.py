"""Mesh building on the Hopper and the mesh's memory at scale.

1. A trained policy's meshes (25 linear pushes, a few box sizes): mesh size, transitions per
   second, the fraction of wall time spent outside the simulator (target <= 10%), mean policy
   steps per transition, peak memory.
2. MFPT eigen vs exact vs Monte Carlo at a push strength where the policy does fail.
3. Memory of a 10^6-state mesh with 100 disturbances (a toy system on a 100^3 torus), target < 2 GiB.

    python benchmarks/bench_mesh.py [--boxes 0.4 0.3 0.2] [--strength 15 --mc-box 0.8] [--skip-memory]
"""

from __future__ import annotations

import argparse
import os
import resource
import time
import tracemalloc

import numpy as np

from fracmesh import disturbances
from fracmesh.experiments import analyse_mesh, key_points, make_seeds, profile_forces, run_montecarlo
from fracmesh.mesh import build_mesh
from fracmesh.policies import LinearPolicy
from fracmesh.rollouts import ApexConfig, apex_map
from fracmesh.simulator import RobotBatch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RANDOM = {"kind": "random_xz", "n": 100, "low": 5.0, "high": 15.0, "seed": 0}


def timed_step(step):
    """Wrap a step function to accumulate the seconds spent inside it."""

    def inner(s, d):
        t0 = time.perf_counter()
        out = step(s, d)
        inner.seconds += time.perf_counter() - t0
        return out

    inner.seconds = 0.0
    return inner


def torus_step(states, dist):
    nxt = np.mod(states + dist, 100.0)
    return nxt, nxt, np.zeros(len(states), dtype=bool)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", default=os.path.join(ROOT, "tests/data/hopper_ars_seed0.npz"))
    p.add_argument("--boxes", type=float, nargs="+", default=[0.4, 0.3, 0.2])
    p.add_argument("--strength", type=float, default=15.0)
    p.add_argument("--mc-box", type=float, default=0.8)
    p.add_argument("--rollouts", type=int, default=200)
    p.add_argument("--skip-memory", action="store_true")
    p.add_argument("--skip-hopper", action="store_true")
    a = p.parse_args()
    if not a.skip_hopper:
        hopper_meshes(a)
    if not a.skip_memory:
        memory()


def hopper_meshes(a) -> None:
    pol = LinearPolicy.load(a.policy)
    apex = ApexConfig()
    seeds = make_seeds(pol, apex, 10, 5, 3, 0)
    sim = RobotBatch(64 * 25)
    print("box   states  transitions/s  outside-sim  steps/transition  failing")
    for box in a.boxes:
        hop = apex_map(sim, pol, apex)
        step = timed_step(hop)
        t0 = time.perf_counter()
        m = build_mesh(step, seeds.states, disturbances.linear(), box, center=pol.mu, scale=pol.sigma,
                       key_of=key_points, batch_states=64)
        wall = time.perf_counter() - t0
        print(f"{box:<5} {m.n_states:7d}  {hop.transitions / wall:13.0f}  {1 - step.seconds / wall:10.2%}  "
              f"{hop.policy_steps / hop.transitions:16.1f}  {m.failure_fraction:.4f}")
    print(f"peak RSS so far: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")

    forces = profile_forces(RANDOM, a.strength)
    sim2 = RobotBatch(16 * 100)
    m = build_mesh(apex_map(sim2, pol, apex), seeds.states, forces, a.mc_box, center=pol.mu, scale=pol.sigma,
                   key_of=key_points, batch_states=16)
    r = analyse_mesh(m)
    mc = run_montecarlo(pol, seeds, RANDOM, a.strength, apex, a.rollouts, 5000, 0, progress=False)
    print(f"random pushes x{a.strength:g}, box {a.mc_box}: {m.n_states} states, {r['failure_fraction']:.3f} failing; "
          f"lambda2 {r['lambda2']:.4f} -> 1/(1-lambda2) = {r['mfpt_eigen']:.1f}; exact at seeds {r['mfpt_exact_seeds']:.1f}; "
          f"Monte Carlo {mc.mean:.1f} +- {mc.std:.1f} (SE {mc.stderr:.1f}, {mc.n_censored} censored of {mc.n})")


def memory() -> None:
    rng = np.random.default_rng(0)
    d = rng.integers(-3, 4, size=(100, 3)).astype(float)
    d[:3] = np.eye(3)  # generators: the whole 100^3 torus is reachable
    tracemalloc.start()
    t0 = time.perf_counter()
    m = build_mesh(torus_step, np.zeros((1, 3)), d, 1.0, center=np.zeros(3), scale=np.ones(3), batch_states=4096)
    wall = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"toy mesh: {m.n_states} states x {len(d)} disturbances in {wall:.0f} s, "
          f"peak traced memory {peak / 2**30:.2f} GiB (target < 2 GiB); transitions {m.transitions.dtype}, keys {m.keys.dtype}")


if __name__ == "__main__":
    main()
