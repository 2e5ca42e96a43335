"""Load any agent the workflow analyses: a fracmesh linear policy (.npz) or an SB3 model (.zip)."""

from __future__ import annotations

import os

from fracmesh.policies import LinearPolicy, Policy


def load_agent(path: str, normalization: str | None = None) -> Policy:
    """A policy from ``path``: ``.npz`` -> LinearPolicy, ``.zip`` -> SB3Policy (with its observation
    statistics ``normalization``, or those found beside it)."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"agent file {path} does not exist")
    if path.endswith(".npz"):
        return LinearPolicy.load(path)
    if path.endswith(".zip"):
        from fracmesh.baselines import SB3Policy

        return SB3Policy.load(path, normalization)
    raise ValueError(f"{path}: an agent is a fracmesh linear policy (.npz) or a Stable-Baselines3 model (.zip)")
