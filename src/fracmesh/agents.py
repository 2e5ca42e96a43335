"""Load any agent the workflow analyses: a fracmesh linear policy (.npz) or an SB3 model (.zip)."""

from __future__ import annotations

import os

from fracmesh.policies import LinearPolicy, Policy
from fracmesh.robots import HOPPER, Robot


def load_agent(path: str, normalization: str | None = None, robot: Robot = HOPPER) -> Policy:
    """A policy for ``robot`` from ``path``: ``.npz`` -> LinearPolicy, ``.zip`` -> SB3Policy (with its
    observation statistics ``normalization``, or those found beside it). A policy of another robot's
    shape is refused with one line."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"agent file {path} does not exist")
    if path.endswith(".npz"):
        if normalization and normalization != "none":
            raise ValueError(f"{path}: a fracmesh linear policy keeps its own statistics; --normalization "
                             f"{normalization} is for an SB3 model (.zip)")
        if os.path.isdir(path):
            raise ValueError(f"{path} is a directory, not a policy file")
        pol = LinearPolicy.load(path)
        if pol.W.shape[-2:] != (robot.act_dim, robot.obs_dim):
            raise ValueError(f"{path}: a linear policy of shape {pol.W.shape[-2:]}, {robot.env_id} needs "
                             f"({robot.act_dim}, {robot.obs_dim})")
        return pol
    if path.endswith(".zip"):
        from fracmesh.baselines import SB3Policy

        return SB3Policy.load(path, normalization, robot)
    raise ValueError(f"{path}: an agent is a fracmesh linear policy (.npz) or a Stable-Baselines3 model (.zip)")
