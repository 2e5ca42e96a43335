"""Policies: maps from a (n, obs_dim) observation batch to a (n, act_dim) action batch (Hopper 11 -> 3,
Walker2d 17 -> 6; the rollouts check a policy against its robot).

``act(obs, rows)``: ``rows`` (n,) int picks each simulation's parameter set (a
batch of perturbed policies, as ARS needs); a shared policy ignores it. ``mu``
and ``sigma`` (obs_dim,) are the state statistics used both to normalise the policy
input and to key mesh boxes.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from fracmesh import atomic


class Policy(Protocol):
    mu: np.ndarray
    sigma: np.ndarray

    def act(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(n, obs_dim) observations, (n,) parameter rows -> (n, act_dim) actions before clipping.

        The rollouts add any action noise and then clip to [-1, 1].
        """
        ...


def _real(name: str, x) -> np.ndarray:
    """``x`` as float64; ValueError for complex or non-numeric values (never a silently dropped imaginary part)."""
    x = np.asarray(x)
    if np.iscomplexobj(x) or not (np.issubdtype(x.dtype, np.number) or x.dtype == bool):
        raise ValueError(f"{name} must be real numbers, got {x.dtype}")
    return x.astype(np.float64)


def _check_vector(name: str, v: np.ndarray, n: int) -> np.ndarray:
    v = _real(name, v)
    if v.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} has non-finite entries")
    return v


@dataclass
class LinearPolicy:
    """``a = clip(W (o - mu) / sigma + b, -1, 1)``; W (act_dim, obs_dim) or a batch (P, act_dim, obs_dim).

    ``act`` returns the output before the clip (the rollouts clip, after any action noise).

    ``bias`` (act_dim,) or (P, act_dim) is the original code's optional bias term (zeros by default).
    """

    W: np.ndarray
    mu: np.ndarray
    sigma: np.ndarray
    bias: np.ndarray | None = None
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.W = _real("W", self.W)
        if self.W.ndim not in (2, 3):
            raise ValueError(f"W must have shape (act_dim, obs_dim) or (P, act_dim, obs_dim), got {self.W.shape}")
        if not np.all(np.isfinite(self.W)):
            raise ValueError("W has non-finite entries")
        self.mu = _check_vector("mu", self.mu, self.W.shape[-1])
        self.sigma = _check_vector("sigma", self.sigma, self.W.shape[-1])
        if np.any(self.sigma <= 0):
            raise ValueError("sigma must be positive")
        if self.bias is not None:
            self.bias = _real("bias", self.bias)
            if self.bias.shape != self.W.shape[:-1]:
                raise ValueError(f"bias must have shape {self.W.shape[:-1]}, got {self.bias.shape}")
            if not np.all(np.isfinite(self.bias)):
                raise ValueError("bias has non-finite entries")

    @property
    def batched(self) -> bool:
        return self.W.ndim == 3

    def act(self, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        # an explicit row-wise sum, not a BLAS product: each row's bits must not
        # depend on the batch size (a gemm's summation order does)
        z = (obs - self.mu) / self.sigma
        W = self.W[rows] if self.batched else self.W[None]
        a = np.sum(W * z[:, None, :], axis=2)
        if self.bias is not None:
            a += self.bias[rows] if self.batched else self.bias
        return a

    def save(self, path: str | os.PathLike) -> None:
        """Write an ``.npz`` (W, mu, sigma, optional bias, JSON metadata), atomically."""
        arrays = {"W": self.W, "mu": self.mu, "sigma": self.sigma}
        if self.bias is not None:
            arrays["bias"] = self.bias
        atomic.save_npz(path, {**self.meta, "kind": "linear_policy"}, **arrays)

    @classmethod
    def load(cls, path: str | os.PathLike) -> "LinearPolicy":
        """Load a policy file without unpickling; ValueError naming the file if it is not one."""
        meta, arrays = atomic.load_npz(path, "linear_policy", ("W", "mu", "sigma"))
        meta.pop("kind")
        try:
            return cls(arrays["W"], arrays["mu"], arrays["sigma"], arrays.get("bias"), meta)
        except ValueError as exc:
            raise ValueError(f"{os.fspath(path)}: {exc}") from None
