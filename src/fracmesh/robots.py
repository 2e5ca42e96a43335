"""gymnasium's planar MuJoCo walkers as arrays: one ``Robot`` per environment (Hopper-v5, Walker2d-v5).

A ``Robot`` holds what differs between the walkers -- model XML, frame skip, observation, reward,
health test and its ranges, reset noise, torso body, sizes, the failure height of the paper's rule --
as pure functions of (qpos, qvel) batches, so that the batched simulator reproduces
``gymnasium.make(env_id)`` (default arguments) exactly. Units: metres, radians, seconds, newtons.

State layout across fracmesh: a (B, nq + nv) array ``[qpos with x = 0, qvel]``.
Observation: (B, nq - 1 + nv) ``[qpos[1:], clip(qvel, -10, 10)]``. Actions: (B, act_dim) in [-1, 1].
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import gymnasium
import mujoco
import numpy as np
from gymnasium.utils import seeding

ASSETS = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")


@dataclass(frozen=True)
class Robot:
    """One gymnasium planar walker (its v5 defaults)."""

    env_id: str
    xml: str  # file name in gymnasium's MuJoCo assets
    nq: int
    nv: int
    act_dim: int
    healthy_z_range: tuple[float, float]
    healthy_angle_range: tuple[float, float]
    healthy_state_range: tuple[float, float] | None  # bounds on qpos[2:] and qvel (the Hopper's), or none
    failure_height: float  # the paper's failure rule: torso height below this at an apex search
    frame_skip: int = 4
    max_episode_steps: int = 1000
    forward_reward_weight: float = 1.0
    ctrl_cost_weight: float = 1e-3
    healthy_reward: float = 1.0
    reset_noise_scale: float = 5e-3
    torso_body: int = 1
    moves: str = "hops"  # its gait, in words (tables)
    cycle: str = "hop"  # one apex-to-apex transition of the step map, in words

    @property
    def obs_dim(self) -> int:
        return self.nq - 1 + self.nv

    @property
    def state_dim(self) -> int:
        return self.nq + self.nv

    @property
    def xml_path(self) -> str:
        return os.path.join(ASSETS, self.xml)

    def load_model(self) -> mujoco.MjModel:
        return mujoco.MjModel.from_xml_path(self.xml_path)

    def policy_dt(self, model: mujoco.MjModel) -> float:
        """Seconds per policy step (frame_skip x timestep)."""
        return float(model.opt.timestep) * self.frame_skip

    def observation(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """(B, nq), (B, nv) -> (B, obs_dim)."""
        return np.concatenate([qpos[:, 1:], np.clip(qvel, -10.0, 10.0)], axis=1)

    def is_healthy(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """(B,) bool, the environment's ``is_healthy``."""
        z, angle = qpos[:, 1], qpos[:, 2]
        ok = (self.healthy_z_range[0] < z) & (z < self.healthy_z_range[1])
        ok &= (self.healthy_angle_range[0] < angle) & (angle < self.healthy_angle_range[1])
        if self.healthy_state_range is not None:
            lo, hi = self.healthy_state_range
            rest = np.concatenate([qpos[:, 2:], qvel], axis=1)
            ok &= np.all((lo < rest) & (rest < hi), axis=1)
        return ok

    def reward(self, x_before: np.ndarray, x_after: np.ndarray, action: np.ndarray, healthy: np.ndarray,
               dt: float) -> np.ndarray:
        """(B,) step reward: forward velocity + healthy bonus - ctrl_cost_weight |a|^2."""
        forward = self.forward_reward_weight * (x_after - x_before) / dt
        ctrl_cost = self.ctrl_cost_weight * np.sum(np.square(action), axis=1)
        return forward + self.healthy_reward * healthy - ctrl_cost

    def reset_states(self, model: mujoco.MjModel, seeds: np.ndarray | list[int]) -> tuple[np.ndarray, np.ndarray]:
        """Reset (qpos (K, nq), qvel (K, nv)), identical to ``env.reset(seed=s)`` for each seed s (gymnasium's
        own seeding, so fracmesh and gymnasium start from the same bits)."""
        qpos, qvel = [], []
        for s in seeds:
            rng, _ = seeding.np_random(int(s))
            qpos.append(model.qpos0 + rng.uniform(-self.reset_noise_scale, self.reset_noise_scale, size=model.nq))
            qvel.append(np.zeros(model.nv) + rng.uniform(-self.reset_noise_scale, self.reset_noise_scale, size=model.nv))
        return np.array(qpos), np.array(qvel)

    def pack_state(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """(B, nq), (B, nv) -> (B, state_dim) mesh state with x zeroed."""
        state = np.concatenate([qpos, qvel], axis=1)
        state[:, 0] = 0.0
        return state

    def split_state(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(B, state_dim) -> (qpos (B, nq), qvel (B, nv))."""
        return states[:, : self.nq], states[:, self.nq :]


HOPPER = Robot("Hopper-v5", "hopper.xml", nq=6, nv=6, act_dim=3, healthy_z_range=(0.7, float("inf")),
               healthy_angle_range=(-0.2, 0.2), healthy_state_range=(-100.0, 100.0), failure_height=0.7)
WALKER2D = Robot("Walker2d-v5", "walker2d_v5.xml", nq=9, nv=9, act_dim=6, healthy_z_range=(0.8, 2.0),
                 healthy_angle_range=(-1.0, 1.0), healthy_state_range=None, failure_height=0.8,
                 moves="walks", cycle="stride")
ROBOTS = {r.env_id: r for r in (HOPPER, WALKER2D)}


def get(env_id: str) -> Robot:
    """The robot of a gymnasium environment id; a one-line error naming the choices otherwise."""
    if env_id not in ROBOTS:
        raise ValueError(f"unknown env {env_id!r}: one of {', '.join(ROBOTS)}")
    return ROBOTS[env_id]


def of_spec(spec: dict) -> Robot:
    """The robot a table's or figure's spec is for (``spec['env']``; the Hopper, the paper's, when absent)."""
    return get(spec.get("env", HOPPER.env_id))
