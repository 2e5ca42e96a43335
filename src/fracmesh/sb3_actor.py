"""The deterministic action of an SB3 / sb3-contrib policy, evaluated in numpy one row at a time.

``policy.predict`` runs torch's float32 matrix products, whose summation order depends on the batch's
shape and the CPU's kernels: a row's action differs in its last bits with the batch it is evaluated in
(244 of 257 rows of our PPO agent), so a mesh of an SB3 agent was not batch-invariant (``fracmesh.mesh``)
and a rerun on another machine left the chaotic hopping elsewhere. ``actor`` reads the actor's layers
(Linear, ReLU, Tanh, ...) once, in float32 as trained; ``Actor.__call__`` applies them with a row-wise
(pairwise) sum, as ``LinearPolicy`` does: each row's bits depend on that row alone, on any CPU (an SB3
agent's rollout step costs 1.4-1.6x torch's: ``benchmarks/bench_sb3_actor.py``). Shapes: observations (B, obs_dim),
already normalised as the model saw them; actions (B, act_dim) in the action space, as ``predict`` gives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

ROW_CHUNK = 16  # rows a layer multiplies at once: bounds the (rows, out, in) product, not the result
DTYPE = np.float32  # the layers' precision: the model's own, and half the memory traffic of float64


def _relu(x: np.ndarray) -> np.ndarray:
    return np.maximum(x, 0.0)


def _tanh(x: np.ndarray) -> np.ndarray:
    # math.tanh, not numpy's: numpy dispatches tanh to SIMD kernels by CPU, whose last bits differ
    return np.array([math.tanh(v) for v in x.ravel()], dtype=x.dtype).reshape(x.shape)


def _identity(x: np.ndarray) -> np.ndarray:
    return x


ACTIVATIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "ReLU": _relu, "Tanh": _tanh, "Identity": _identity, "Flatten": _identity}


def _dense(x: np.ndarray, W: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x (B, in) -> x W^T + b (B, out), each output an explicit row-wise (pairwise) sum."""
    out = np.empty((len(x), len(W)), dtype=x.dtype)
    for i in range(0, len(x), ROW_CHUNK):
        out[i:i + ROW_CHUNK] = np.sum(W[None] * x[i:i + ROW_CHUNK, None, :], axis=2)
    return out + b


def _norm(x: np.ndarray, mean: np.ndarray, std: np.ndarray, scale: np.ndarray, shift: np.ndarray) -> np.ndarray:
    """A batch (re)normalisation layer in evaluation mode: its running statistics, then its affine map."""
    return scale * ((x - mean) / std) + shift


Layer = tuple[str, tuple[np.ndarray, ...]]  # ("dense", (W (out, in), b (out,))), ("norm", (mean, std, scale,
# shift) (n,)) or (an activation's name, ()), arrays in DTYPE


@dataclass(frozen=True)
class Actor:
    """The layers, then the output map: ``squash`` (tanh, then from [-1, 1] to [low, high]) or a clip to
    [low, high] (act_dim,)."""

    layers: tuple[Layer, ...]
    squash: bool
    low: np.ndarray
    high: np.ndarray

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        h = np.asarray(obs, dtype=DTYPE).reshape(len(obs), -1)
        for kind, arrays in self.layers:
            h = _dense(h, *arrays) if kind == "dense" else _norm(h, *arrays) if kind == "norm" else ACTIVATIONS[kind](h)
        h = h.astype(np.float64)
        if self.squash:
            return self.low + 0.5 * (_tanh(h) + 1.0) * (self.high - self.low)
        return np.clip(h, self.low, self.high)


def _array(t: Any) -> np.ndarray:
    return t.detach().cpu().numpy().astype(DTYPE)


def _modules(module: Any) -> list[Layer]:
    """A torch Sequential / Linear / batch (re)norm / activation as layers; ValueError for any other module."""
    name = type(module).__name__
    if name == "Sequential":
        return [layer for m in module for layer in _modules(m)]
    if name == "Linear":
        W = _array(module.weight)
        return [("dense", (W, _array(module.bias) if module.bias is not None else np.zeros(len(W), DTYPE)))]
    if name in ("BatchRenorm1d", "BatchNorm1d"):  # sb3-contrib's CrossQ; torch's, in evaluation mode
        mean, var = (module.ra_mean, module.ra_var) if name == "BatchRenorm1d" else (module.running_mean, module.running_var)
        n, scale = len(mean), module.scale if name == "BatchRenorm1d" else module.weight
        return [("norm", (_array(mean), np.sqrt(_array(var) + DTYPE(module.eps)),
                          _array(scale) if module.affine else np.ones(n, DTYPE),
                          _array(module.bias) if module.affine else np.zeros(n, DTYPE)))]
    if name in ACTIVATIONS:
        return [(name, ())]
    if name == "FlattenExtractor":
        return []
    raise ValueError(f"an SB3 actor layer of type {name}: fracmesh evaluates Linear, BatchNorm1d, BatchRenorm1d, "
                     f"{', '.join(sorted(ACTIVATIONS))} and FlattenExtractor layers only")


def actor(policy: Any) -> Actor:
    """The deterministic actor of a loaded SB3 policy (``model.policy``): ActorCriticPolicy (PPO, A2C, TRPO:
    the policy net, then the action net, the Gaussian's mean), ARS's one action net, an actor with ``latent_pi``
    and ``mu`` (SAC, TQC, CrossQ: tanh of the mean) or with a ``mu`` network (TD3, DDPG: it ends in its own Tanh);
    ValueError otherwise (a recurrent policy, gSDE, a CNN, a discrete action space)."""
    space = policy.action_space
    if not hasattr(space, "low"):
        raise ValueError(f"an SB3 policy with a {type(space).__name__} action space: fracmesh needs a Box")
    low, high = np.asarray(space.low, np.float64), np.asarray(space.high, np.float64)
    if getattr(policy, "use_sde", False):
        raise ValueError("an SB3 policy trained with gSDE: its deterministic action is not evaluated by fracmesh")
    squash = bool(getattr(policy, "squash_output", False))
    if hasattr(policy, "mlp_extractor") and hasattr(policy, "action_net"):  # the Gaussian's mean, clipped
        extractor = getattr(policy, "pi_features_extractor", policy.features_extractor)
        layers = _modules(extractor) + _modules(policy.mlp_extractor.policy_net) + _modules(policy.action_net)
        return Actor(tuple(layers), squash, low, high)
    if hasattr(policy, "action_net"):  # sb3-contrib's ARS: one network; with squash_output it ends in Tanh
        layers = _modules(policy.features_extractor) + _modules(policy.action_net)
        return _rescaled(layers, low, high) if squash else Actor(tuple(layers), False, low, high)
    net = getattr(policy, "actor", None)
    if net is not None and hasattr(net, "latent_pi") and hasattr(net, "mu"):  # SAC, TQC, CrossQ: tanh of the mean
        layers = _modules(net.features_extractor) + _modules(net.latent_pi) + _modules(net.mu)
        return Actor(tuple(layers), True, low, high)
    if net is not None and hasattr(net, "mu"):  # TD3, DDPG: mu ends in Tanh; predict rescales to the space
        return _rescaled(_modules(net.features_extractor) + _modules(net.mu), low, high)
    raise ValueError(f"an SB3 policy of type {type(policy).__name__}: fracmesh evaluates actor-critic "
                     "(PPO, A2C, TRPO), SAC/TQC and TD3/DDPG policies")


def _rescaled(layers: list[Layer], low: np.ndarray, high: np.ndarray) -> Actor:
    """A TD3/DDPG actor whose last layer is its own Tanh: predict maps [-1, 1] to [low, high] without another
    tanh; the Tanh is dropped here and applied by the squash."""
    if not layers or layers[-1][0] != "Tanh":
        raise ValueError("a TD3/DDPG actor that does not end in Tanh")
    return Actor(tuple(layers[:-1]), True, low, high)
