"""ARS learning and speed: fracmesh's ARS V2-t against sb3-contrib's ARS on Hopper-v5.

Both with N = 50 directions, b = 20, alpha = 0.02, nu = 0.025, observation
normalisation, no bias, alive-bonus shift 1, from zero weights, same seeds.
Two processes run side by side: fracmesh over the seeds (``--threads`` MuJoCo
threads) and sb3-contrib over the same seeds (one torch thread; its
single-process ARS runs one environment). sb3-contrib is ~5-10x slower per
epoch, so each of its runs stops at ``--sb3-epochs`` or after
``--sb3-minutes``. Prints the evaluation return (3 noiseless episodes, true
reward) as it goes, then the returns at equal epochs and the wall time per
epoch over the epochs both ran.

    python -W ignore benchmarks/bench_ars.py --seeds 0 1 2 --epochs 300 --sb3-epochs 25 --out ars.json
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import math
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np


def fracmesh_run(seed: int, epochs: int, every: int, threads: int) -> dict:
    """Train ``epochs`` epochs: per-epoch wall times (s), cumulative env steps and evaluation returns."""
    from fracmesh import ars

    cfg = ars.ARSConfig()
    state = ars.initial_state(cfg, seed)
    sim = ars.RobotBatch(2 * cfg.n_directions, threads)
    walls, steps, evals = [], [], {}
    for e in range(1, epochs + 1):
        t0 = time.perf_counter()
        row = ars.epoch(state, cfg, sim)  # includes its 3 evaluation episodes
        walls.append(time.perf_counter() - t0)
        steps.append(int(row["steps"]))
        evals[e] = row["eval_return"]
        if e % every == 0:
            print(f"  fracmesh    seed {seed} epoch {e:4d}: eval {evals[e]:7.0f}, "
                  f"{np.mean(walls):.2f} s/epoch, {steps[-1] / sum(walls):.0f} steps/s", flush=True)
    return {"walls": walls, "steps": steps, "evals": evals}


def sb3_run(seed: int, epochs: int, every: int, minutes: float) -> dict:
    """sb3-contrib ARS, one update per ``learn`` call, for ``epochs`` epochs or ``minutes`` of training."""
    import gymnasium as gym
    import torch
    from sb3_contrib import ARS
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    env = VecNormalize(DummyVecEnv([lambda: gym.make("Hopper-v5")]), norm_obs=True, norm_reward=False)
    env.seed(seed)
    model = ARS("LinearPolicy", env, n_delta=50, n_top=20, learning_rate=0.02, delta_std=0.025,
                alive_bonus_offset=-1, policy_kwargs={"with_bias": False}, seed=seed, device="cpu")
    eval_env = VecNormalize(DummyVecEnv([lambda: gym.make("Hopper-v5")]), norm_obs=True, norm_reward=False, training=False)
    eval_env.seed(seed + 1000)
    walls, steps, evals = [], [], {}
    for e in range(1, epochs + 1):
        if sum(walls) > 60 * minutes:
            break
        t0 = time.perf_counter()
        # learn() adds the current count to total_timesteps when reset_num_timesteps=False,
        # so total_timesteps=1 runs exactly one update.
        model.learn(total_timesteps=1, reset_num_timesteps=False)
        walls.append(time.perf_counter() - t0)
        steps.append(int(model.num_timesteps))
        if e % every == 0:
            eval_env.obs_rms = env.obs_rms
            mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=3, deterministic=True)
            evals[e] = float(mean)
            print(f"  sb3-contrib seed {seed} epoch {e:4d}: eval {mean:7.0f}, "
                  f"{np.mean(walls):.2f} s/epoch, {steps[-1] / sum(walls):.0f} steps/s", flush=True)
    return {"walls": walls, "steps": steps, "evals": evals}


def run_seeds(run, seeds: list[int], *args) -> dict:
    """``run(seed, *args)`` for each seed in turn, in this process."""
    return {s: run(s, *args) for s in seeds}


def compare(seed: int, f: dict, s: dict) -> dict:
    """Wall per epoch and env steps/s over the epochs both ran, and the returns at sb3's evaluation epochs."""
    k = len(s["walls"])
    fw, sw = float(np.mean(f["walls"][:k])), float(np.mean(s["walls"]))
    fs, ss = f["steps"][k - 1] / sum(f["walls"][:k]), s["steps"][-1] / sum(s["walls"])
    print(f"seed {seed}, epochs 1-{k}: fracmesh {fw:.2f} s/epoch ({fs:.0f} steps/s), "
          f"sb3-contrib {sw:.2f} s/epoch ({ss:.0f} steps/s): ratio {sw / fw:.2f}x per epoch, {fs / ss:.2f}x per step")
    print("  epoch  fracmesh  sb3-contrib")
    for e, r in s["evals"].items():
        print(f"  {e:5d} {f['evals'][e]:9.0f} {r:12.0f}")
    return {"seed": seed, "epochs": k, "fracmesh_s_per_epoch": fw, "sb3_s_per_epoch": sw,
            "ratio_per_epoch": sw / fw, "ratio_per_step": fs / ss}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--epochs", type=int, default=300)
    p.add_argument("--every", type=int, default=25, help="print fracmesh's evaluation return every this many epochs")
    p.add_argument("--threads", type=int, default=2, help="MuJoCo threads for fracmesh")
    p.add_argument("--sb3-epochs", type=int, default=None, help="most epochs for sb3-contrib (default: --epochs)")
    p.add_argument("--sb3-minutes", type=float, default=math.inf, help="most training minutes per sb3-contrib run")
    p.add_argument("--sb3-every", type=int, default=5, help="evaluate sb3-contrib every this many epochs")
    p.add_argument("--out", default=None, help="write the raw per-epoch results here (JSON)")
    a = p.parse_args()
    with ProcessPoolExecutor(2, mp_context=mp.get_context("spawn")) as pool:
        fm = pool.submit(run_seeds, fracmesh_run, a.seeds, a.epochs, a.every, a.threads)
        sb = pool.submit(run_seeds, sb3_run, a.seeds, a.sb3_epochs or a.epochs, a.sb3_every, a.sb3_minutes)
        fm, sb = fm.result(), sb.result()
    raw = {s: {"fracmesh": fm[s], "sb3": sb[s]} for s in a.seeds}
    rows = [compare(s, r["fracmesh"], r["sb3"]) for s, r in raw.items()]
    k = min(max(r["sb3"]["evals"], default=0) for r in raw.values())
    if k:
        fr = [r["fracmesh"]["evals"][k] for r in raw.values()]
        sr = [r["sb3"]["evals"][k] for r in raw.values()]
        print(f"at epoch {k}: fracmesh mean {np.mean(fr):.0f} {np.round(fr).tolist()}, "
              f"sb3-contrib mean {np.mean(sr):.0f} {np.round(sr).tolist()}")
    for e in range(a.every, a.epochs + 1, a.every):
        fe = [r["fracmesh"]["evals"][e] for r in raw.values()]
        print(f"fracmesh epoch {e:4d}: mean {np.mean(fe):6.0f} {np.round(fe).tolist()}")
    print(f"side by side, sb3-contrib / fracmesh: per epoch {np.mean([r['ratio_per_epoch'] for r in rows]):.2f}x "
          f"{[round(r['ratio_per_epoch'], 2) for r in rows]} (target >= 3), "
          f"per env step {np.mean([r['ratio_per_step'] for r in rows]):.2f}x")
    if a.out:
        with open(a.out, "w") as fh:
            json.dump({"args": vars(a), "raw": raw, "summary": rows}, fh)


if __name__ == "__main__":
    main()
