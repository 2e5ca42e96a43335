"""One box scale for the meshes of several agents (issue 20): the pooled observation statistics.

A mesh boxes apex observations normalised by its agent's own training statistics (mu, sigma), so
a box of 0.1 is a different length for agents whose sigma differ. The pooled scale is the mean and
standard deviation of the equal-weight mixture of the agents' state distributions,
``mu = mean_i mu_i`` and ``sigma^2 = mean_i (sigma_i^2 + (mu_i - mu)^2)`` (obs_dim,), so every mesh
of a table is boxed in the same units. Only the boxing changes: each policy keeps its own statistics.
"""

from __future__ import annotations

import numpy as np

from fracmesh import atomic

KIND = "pooled_scale"


def pooled(mus: np.ndarray, sigmas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mu, sigma) (n,) of the equal-weight mixture of A agents' statistics, mus and sigmas (A, n)."""
    mus, sigmas = np.atleast_2d(np.asarray(mus, float)), np.atleast_2d(np.asarray(sigmas, float))
    if mus.shape != sigmas.shape or len(mus) == 0:
        raise ValueError(f"need mus and sigmas of one shape (agents, obs_dim), got {mus.shape} and {sigmas.shape}")
    if np.any(sigmas <= 0):
        raise ValueError("every sigma must be positive")
    mu = mus.mean(axis=0)
    return mu, np.sqrt((sigmas**2 + (mus - mu) ** 2).mean(axis=0))


def save(path: str, mu: np.ndarray, sigma: np.ndarray, agents: list[str]) -> None:
    """Write a scale file (JSON: the agents it pools, mu, sigma), atomically."""
    atomic.write_json(path, {"kind": KIND, "agents": list(agents), "mu": [float(x) for x in mu],
                             "sigma": [float(x) for x in sigma]})


def load(path: str, obs_dim: int) -> tuple[np.ndarray, np.ndarray]:
    """(mu, sigma) of a scale file, checked against the robot's observation size."""
    try:
        d = atomic.read_json(path)
    except ValueError:  # not JSON (UnicodeDecodeError and JSONDecodeError are ValueErrors)
        d = None
    if not isinstance(d, dict) or d.get("kind") != KIND:
        raise ValueError(f"{path}: not a fracmesh scale file")
    mu, sigma = np.asarray(d["mu"], float), np.asarray(d["sigma"], float)
    if mu.shape != (obs_dim,) or sigma.shape != (obs_dim,) or np.any(sigma <= 0):
        raise ValueError(f"{path}: a scale needs mu and positive sigma of {obs_dim} values")
    return mu, sigma
