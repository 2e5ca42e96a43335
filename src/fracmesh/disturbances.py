"""Push disturbance sets: (k, 2) arrays of (Fx, Fz) in newtons, applied at each apex.

``linear`` is the paper's Table I profile; ``random_xz`` the 100-push profile of
its later sections (magnitude U(low, high), angle U(0, 2 pi) in the x-z plane);
``xz_sampler`` draws from the same distribution afresh, for Monte Carlo.
``strength`` multiplies every force (1 = the paper's newtons).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def linear(n: int = 25, low: float = -15.0, high: float = 15.0, axis: str = "x", strength: float = 1.0) -> np.ndarray:
    """n pushes ``linspace(low, high)`` newtons along ``axis`` ("x" or "z")."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if axis not in ("x", "z"):
        raise ValueError(f"axis must be 'x' or 'z', got {axis!r}")
    f = np.zeros((n, 2))
    f[:, 0 if axis == "x" else 1] = strength * np.linspace(low, high, n)
    return f


def _xz(magnitude: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return np.stack([magnitude * np.cos(angle), magnitude * np.sin(angle)], axis=1)


def random_xz(n: int = 100, low: float = 5.0, high: float = 15.0, seed: int = 0, strength: float = 1.0) -> np.ndarray:
    """n pushes of magnitude U(low, high) N at angle U(0, 2 pi) in the x-z plane, seeded."""
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    if not 0 <= low <= high:
        raise ValueError(f"need 0 <= low <= high, got {low}, {high}")
    rng = np.random.default_rng(seed)
    mag = rng.uniform(low, high, n)
    ang = rng.uniform(0.0, 2 * np.pi, n)
    return strength * _xz(mag, ang)


def xz_sampler(low: float = 5.0, high: float = 15.0, strength: float = 1.0) -> Callable[[np.random.Generator, int], np.ndarray]:
    """A sampler ``(rng, n) -> (n, 2)`` of the ``random_xz`` distribution."""

    def sample(rng: np.random.Generator, n: int) -> np.ndarray:
        return strength * _xz(rng.uniform(low, high, n), rng.uniform(0.0, 2 * np.pi, n))

    return sample


def set_sampler(forces: np.ndarray) -> Callable[[np.random.Generator, int], np.ndarray]:
    """A sampler drawing uniformly from a fixed (k, 2) set (e.g. the linear profile)."""
    forces = np.asarray(forces, dtype=np.float64)

    def sample(rng: np.random.Generator, n: int) -> np.ndarray:
        return forces[rng.integers(0, len(forces), n)]

    return sample
