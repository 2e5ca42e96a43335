"""Policy steps each MFPT estimator needs to come within 15 % of Monte Carlo, as a ratio to the paper's.

One case (default: the reference's best fractal noise agent at x30 under the 5-15 N random pushes,
where Monte Carlo falls after ~55 hops). Each estimator meshes the agent at boxes coarse to fine;
the first box whose exact MFPT at the seed boxes is within ``--tol`` of the Monte Carlo mean (and
whose 95 % interval covers it) gives that estimator's cost: the policy steps of that mesh. An
estimator that never gets there within the boxes tried is reported as 'not reached, > N steps'
(its ratio a lower bound). Monte Carlo is run in the same process, fresh pushes every apex, and
its own cost for a ±15 % (95 %) mean is printed beside.

    python benchmarks/bench_estimators.py [--boxes 0.9 0.7 0.5] [--estimators paper paper:400 sampled:10x10]

``paper`` meshes with the profile's own fixed pushes, ``paper:K`` with K of them (the same
distribution, seed 0), ``sampled:KxM`` is the sampled cell map (k samples a box, M fresh pushes each).
The first estimator named is the baseline of the ratios.
"""

from __future__ import annotations

import argparse
import json
import math
import os

from fracmesh.agents import load_agent
from fracmesh.experiments import (analyse_mesh, apex_config, make_mesh, make_sampled_mesh, make_seeds,
                                  profile_forces, run_montecarlo)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RANDOM = {"kind": "random_xz", "n": 100, "low": 5.0, "high": 15.0, "seed": 0}


def mesh_of(name: str, profile: dict, policy, seeds, strength: float, box: float, apex, threads: int):
    """A mesh by estimator ``name``: ``paper``, ``paper:K`` or ``sampled:KxM``."""
    common = dict(max_states=40_000, max_seconds=None, checkpoint=None, checkpoint_seconds=60.0, nthread=threads,
                  progress=False)
    if name.startswith("paper"):
        pushes = {**profile, "n": int(name.split(":")[1])} if ":" in name else profile
        return make_mesh(policy, seeds, profile_forces(pushes, strength), box, apex, batch_states=64, **common)
    k, m = (int(x) for x in name.split(":")[1].split("x"))
    return make_sampled_mesh(policy, seeds, profile, strength, box, apex, samples_per_box=k, pushes_per_sample=m,
                             push_seed=0, batch_samples=max(1, 640 // m), **common)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agent", default=os.path.join(ROOT, "reference/agents/ars/fractal_noise/seed3/policy.npz"))
    ap.add_argument("--strength", type=float, default=30.0)
    ap.add_argument("--profile", type=json.loads, default=RANDOM, help="the push profile (JSON, config's `profiles`)")
    ap.add_argument("--boxes", type=float, nargs="+", default=[0.9, 0.7, 0.5])
    ap.add_argument("--estimators", nargs="+", default=["paper", "sampled:10x10", "sampled:30x3"])
    ap.add_argument("--rollouts", type=int, default=1000)
    ap.add_argument("--cap", type=int, default=2000)
    ap.add_argument("--tol", type=float, default=0.15)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()

    policy = load_agent(a.agent)
    apex = apex_config({})
    seeds = make_seeds(policy, apex, 10, 5, 3, 0, nthread=a.threads)
    from fracmesh.simulator import policy_steps_taken

    before = policy_steps_taken()
    mc = run_montecarlo(policy, seeds, a.profile, a.strength, apex, a.rollouts, a.cap, 0, nthread=a.threads, progress=False)
    mc_steps = policy_steps_taken() - before
    print(f"Monte Carlo: {mc.mean:.1f} ± {mc.stderr:.1f} apexes ({mc.n} rollouts, {mc.n_censored} censored), "
          f"{mc_steps:.3g} policy steps")
    need = (1.96 * mc.std / (a.tol * mc.mean)) ** 2
    print(f"  Monte Carlo's own cost for ±{a.tol:.0%} at 95 %: {math.ceil(need)} rollouts, "
          f"{need * mc_steps / mc.n:.3g} policy steps")
    cost = {}
    for name in a.estimators:
        cost[name] = None
        spent = 0.0
        for box in a.boxes:
            mesh = mesh_of(name, a.profile, policy, seeds, a.strength, box, apex, a.threads)
            r = analyse_mesh(mesh, draws=100)
            spent = float(mesh.meta["policy_steps"])
            est = r.get("mfpt_exact_seeds")
            ci = r.get("mfpt_exact_ci") or [math.nan, math.nan]
            ok = est is not None and abs(est / mc.mean - 1) < a.tol and ci[0] <= mc.mean <= ci[1]
            print(f"  {name:>14} box {box:<5g} {r['n_states']:6d} states {spent:9.3g} steps  exact "
                  f"{est if est is not None else math.inf:7.1f} [{ci[0]:.1f}, {ci[1]:.1f}]  / MC "
                  f"{(est or math.inf) / mc.mean:5.2f}" + ("  <- within" if ok else ""))
            if ok:
                cost[name] = spent
                break
        if cost[name] is None:
            cost[name] = -spent  # not reached: a lower bound
    first = a.estimators[0]
    base = cost[first]
    print(f"\npolicy steps to within {a.tol:.0%} of Monte Carlo (ratio to the paper's estimator):")
    for name, c in cost.items():
        reached = c > 0
        text = f"{abs(c):.3g}" if reached else f"not reached, > {abs(c):.3g}"
        if name == first:
            ratio = "1 (baseline)"
        elif base > 0 and reached:
            ratio = f"{c / base:.3f}"
        elif base < 0 and reached:
            ratio = f"< {c / abs(base):.3f} ({first} never got there)"
        else:
            ratio = "n/a (neither reached)" if base < 0 else f"> {abs(c) / base:.3f}"
        print(f"  {name:>14}: {text} steps, ratio {ratio}")


if __name__ == "__main__":
    main()
