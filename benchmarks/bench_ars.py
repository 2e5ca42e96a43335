"""ARS learning and speed: fracmesh's ARS V2-t against sb3-contrib's ARS on Hopper-v5.

Both with N = 50 directions, b = 20, alpha = 0.02, nu = 0.025, observation
normalisation, no bias, alive-bonus shift 1, from zero weights, same seeds.
Prints the evaluation return (3 noiseless episodes, true reward) every
``--every`` epochs, final returns side by side and wall time per epoch.

    python benchmarks/bench_ars.py --seeds 0 1 2 --epochs 300
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def fracmesh_run(seed: int, epochs: int, every: int) -> tuple[list[float], float]:
    from fracmesh import ars

    cfg = ars.ARSConfig()
    state = ars.initial_state(cfg, seed)
    sim = ars.HopperBatch(2 * cfg.n_directions)
    curve, wall = [], 0.0
    for e in range(1, epochs + 1):
        t0 = time.perf_counter()
        row = ars.epoch(state, cfg, sim)
        wall += time.perf_counter() - t0
        if e % every == 0:
            curve.append(row["eval_return"])
            print(f"  fracmesh    seed {seed} epoch {e:4d}: eval {row['eval_return']:7.0f}, {wall / e:.2f} s/epoch", flush=True)
    return curve, wall / epochs


def sb3_run(seed: int, epochs: int, every: int) -> tuple[list[float], float]:
    import gymnasium as gym
    from sb3_contrib import ARS
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = VecNormalize(DummyVecEnv([lambda: gym.make("Hopper-v5")]), norm_obs=True, norm_reward=False)
    env.seed(seed)
    model = ARS("LinearPolicy", env, n_delta=50, n_top=20, learning_rate=0.02, delta_std=0.025,
                alive_bonus_offset=-1, policy_kwargs={"with_bias": False}, seed=seed, device="cpu")
    eval_env = VecNormalize(DummyVecEnv([lambda: gym.make("Hopper-v5")]), norm_obs=True, norm_reward=False, training=False)
    eval_env.seed(seed + 1000)
    curve, wall = [], 0.0
    for e in range(1, epochs + 1):
        t0 = time.perf_counter()
        model.learn(total_timesteps=model.num_timesteps + 1, reset_num_timesteps=False)
        wall += time.perf_counter() - t0
        if e % every == 0:
            eval_env.obs_rms = env.obs_rms
            mean, _ = evaluate_policy(model, eval_env, n_eval_episodes=3, deterministic=True)
            curve.append(float(mean))
            print(f"  sb3-contrib seed {seed} epoch {e:4d}: eval {mean:7.0f}, {wall / e:.2f} s/epoch", flush=True)
    return curve, wall / epochs


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--epochs", type=int, default=300)
    p.add_argument("--sb3-epochs", type=int, default=None, help="epochs for sb3-contrib (default: --epochs)")
    p.add_argument("--every", type=int, default=25)
    a = p.parse_args()
    sb3_epochs = a.sb3_epochs or a.epochs
    results = {}
    for s in a.seeds:
        fc, fw = fracmesh_run(s, a.epochs, a.every)
        sc, sw = sb3_run(s, sb3_epochs, a.every)
        results[s] = (fc, fw, sc, sw)
        print(f"seed {s}: fracmesh {fw:.2f} s/epoch, sb3-contrib {sw:.2f} s/epoch, speed ratio {sw / fw:.2f}x", flush=True)
        print("  epoch  fracmesh  sb3-contrib", flush=True)
        for i in range(max(len(fc), len(sc))):
            f = f"{fc[i]:9.0f}" if i < len(fc) else " " * 9
            c = f"{sc[i]:12.0f}" if i < len(sc) else ""
            print(f"  {(i + 1) * a.every:5d} {f} {c}", flush=True)
    k = min(len(r[2]) for r in results.values())
    ff = np.array([r[0][k - 1] for r in results.values()])
    sf = np.array([r[2][k - 1] for r in results.values()])
    fw = np.mean([r[1] for r in results.values()])
    sw = np.mean([r[3] for r in results.values()])
    print(f"at epoch {k * a.every}: fracmesh mean {ff.mean():.0f} {ff.round().tolist()}, "
          f"sb3-contrib mean {sf.mean():.0f} {sf.round().tolist()}")
    print(f"wall per epoch: fracmesh {fw:.2f} s, sb3-contrib {sw:.2f} s, ratio {sw / fw:.2f}x (target >= 3)")


if __name__ == "__main__":
    main()
