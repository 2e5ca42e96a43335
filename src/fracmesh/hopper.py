"""gymnasium's Hopper-v5 as arrays: model, state layout, observation, reward, health.

Everything here is a pure function of (qpos, qvel) batches so that the batched
simulator and its tests can reproduce ``gymnasium.make("Hopper-v5")`` exactly
(default arguments). Units: metres, radians, seconds, newtons.

State layout used across fracmesh: a (B, 12) array ``[qpos (6) with x = 0, qvel (6)]``.
Observation: (B, 11) ``[qpos[1:], clip(qvel, -10, 10)]``.
"""

from __future__ import annotations

import os

import gymnasium
import mujoco
import numpy as np
from gymnasium.utils import seeding

XML_PATH = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "hopper.xml")
FRAME_SKIP = 4
MAX_EPISODE_STEPS = 1000
FORWARD_REWARD_WEIGHT = 1.0
CTRL_COST_WEIGHT = 1e-3
HEALTHY_REWARD = 1.0
HEALTHY_STATE_RANGE = (-100.0, 100.0)
HEALTHY_Z_RANGE = (0.7, float("inf"))
HEALTHY_ANGLE_RANGE = (-0.2, 0.2)
RESET_NOISE_SCALE = 5e-3
OBS_DIM = 11
ACT_DIM = 3
STATE_DIM = 12
NQ = 6
TORSO_BODY = 1


def load_model() -> mujoco.MjModel:
    """Gymnasium's ``hopper.xml`` (RK4, timestep 0.002 s)."""
    return mujoco.MjModel.from_xml_path(XML_PATH)


def policy_dt(model: mujoco.MjModel) -> float:
    """Seconds per policy step (frame_skip x timestep = 0.008 s)."""
    return float(model.opt.timestep) * FRAME_SKIP


def observation(qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """(B, 6), (B, 6) -> (B, 11) Hopper-v5 observation."""
    return np.concatenate([qpos[:, 1:], np.clip(qvel, -10.0, 10.0)], axis=1)


def is_healthy(qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """(B,) bool, Hopper-v5's ``is_healthy`` (z > 0.7, |angle| < 0.2, |state[2:]| < 100)."""
    z, angle = qpos[:, 1], qpos[:, 2]
    rest = np.concatenate([qpos[:, 2:], qvel], axis=1)
    lo, hi = HEALTHY_STATE_RANGE
    ok_state = np.all((lo < rest) & (rest < hi), axis=1)
    ok_z = (HEALTHY_Z_RANGE[0] < z) & (z < HEALTHY_Z_RANGE[1])
    ok_angle = (HEALTHY_ANGLE_RANGE[0] < angle) & (angle < HEALTHY_ANGLE_RANGE[1])
    return ok_state & ok_z & ok_angle


def reward(x_before: np.ndarray, x_after: np.ndarray, action: np.ndarray, healthy: np.ndarray, dt: float) -> np.ndarray:
    """(B,) Hopper-v5 step reward: forward velocity + healthy bonus - 1e-3 |a|^2."""
    forward = FORWARD_REWARD_WEIGHT * (x_after - x_before) / dt
    ctrl_cost = CTRL_COST_WEIGHT * np.sum(np.square(action), axis=1)
    return forward + HEALTHY_REWARD * healthy - ctrl_cost


def init_state(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """The model's default (qpos0, zero qvel), as gymnasium's ``init_qpos``/``init_qvel``."""
    return model.qpos0.copy(), np.zeros(model.nv)


def reset_states(model: mujoco.MjModel, seeds: np.ndarray | list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Reset (qpos, qvel), each (K, 6), identical to ``env.reset(seed=s)`` for each seed s.

    Uses gymnasium's own seeding so that fracmesh and gymnasium start from the
    same bits; qpos keeps its x (gymnasium's is noise around 0).
    """
    qpos0, qvel0 = init_state(model)
    qpos, qvel = [], []
    for s in seeds:
        rng, _ = seeding.np_random(int(s))
        qpos.append(qpos0 + rng.uniform(-RESET_NOISE_SCALE, RESET_NOISE_SCALE, size=model.nq))
        qvel.append(qvel0 + rng.uniform(-RESET_NOISE_SCALE, RESET_NOISE_SCALE, size=model.nv))
    return np.array(qpos), np.array(qvel)


def pack_state(qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """(B, 6), (B, 6) -> (B, 12) mesh state with x zeroed."""
    state = np.concatenate([qpos, qvel], axis=1)
    state[:, 0] = 0.0
    return state
