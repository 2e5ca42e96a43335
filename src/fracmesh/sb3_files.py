"""Stable-Baselines3 / sb3-contrib model files and VecNormalize statistics, read without running their code.

An SB3 ``.zip`` holds ``data`` (JSON; some entries are base64 cloudpickles) and ``*.pth``
tensors. ``read_model_file`` decodes every pickled entry through ``safe_pickle`` except
schedules (learning rate, clip range: functions, replaced by constants as rl-zoo's loader
does) and training state inference never reads (dropped), reads the algorithm from the pickled policy class, and checks the spaces against
the robot's. ``load_model`` hands exactly those objects to SB3's own loader as
``custom_objects``, so SB3 unpickles nothing, and loads tensors with ``weights_only=True``.
"""

from __future__ import annotations

import base64
import json
import os
import zipfile
from dataclasses import dataclass
from typing import Any

import numpy as np

from fracmesh import safe_pickle

FUNCTION_TYPES = ("<class 'function'>", "<class 'method'>", "<class 'functools.partial'>",
                  "<class 'builtin_function_or_method'>")


SCHEDULE_KEYS = {"learning_rate", "lr_schedule", "clip_range", "clip_range_vf", "delta_std_schedule",
                 "exploration_schedule"}


# training state that inference never reads: dropped, not unpickled (ARS keeps a torch tensor here)
TRAINING_STATE = {"weights", "_last_obs", "_last_original_obs", "_last_episode_starts"}


def _constant(_: float) -> float:
    return 0.0


@dataclass(frozen=True)
class ModelFile:
    """What a model zip says about itself: ``algo`` (e.g. "PPO"), the SB3 class that loads it, the
    spaces' shapes, and ``custom_objects``: every pickled ``data`` entry, decoded safely or replaced."""

    path: str
    algo: str
    cls: type
    obs_shape: tuple[int, ...]
    act_shape: tuple[int, ...]
    custom_objects: dict[str, Any]


def _algorithm(policy_class: type, data: dict[str, Any]) -> tuple[str, type]:
    """The algorithm that saved a model, from its policy class (and, where several share one, its data)."""
    import sb3_contrib
    import stable_baselines3 as sb3

    name = f"{policy_class.__module__}.{policy_class.__name__}"
    if name.endswith("common.policies.ActorCriticPolicy") or name.endswith("MultiInputActorCriticPolicy"):
        if "cg_max_steps" in data:
            return "TRPO", sb3_contrib.TRPO
        return ("PPO", sb3.PPO) if "clip_range" in data else ("A2C", sb3.A2C)
    if name.endswith("td3.policies.TD3Policy"):
        ddpg = data.get("policy_delay") == 1 and data.get("target_noise_clip") == 0.0
        return ("DDPG", sb3.DDPG) if ddpg else ("TD3", sb3.TD3)
    by_policy = {"sac.policies.SACPolicy": ("SAC", sb3.SAC), "tqc.policies.TQCPolicy": ("TQC", sb3_contrib.TQC),
                 "crossq.policies.CrossQPolicy": ("CrossQ", sb3_contrib.CrossQ),
                 "ars.policies.ARSPolicy": ("ARS", sb3_contrib.ARS),
                 "ars.policies.ARSLinearPolicy": ("ARS", sb3_contrib.ARS)}
    for suffix, found in by_policy.items():
        if name.endswith(suffix):
            return found
    raise ValueError(f"policy class {name} belongs to no Stable-Baselines3 or sb3-contrib algorithm fracmesh knows")


def _decode(key: str, entry: dict[str, Any]) -> Any:
    """One pickled ``data`` entry: a schedule (function or SB3 ``*Schedule`` object) becomes a constant,
    never unpickled; anything else goes through the restricted unpickler."""
    kind = entry.get(":type:", "")
    if kind in FUNCTION_TYPES or kind.endswith("Schedule'>") or key in SCHEDULE_KEYS:
        return _constant
    if key in TRAINING_STATE:
        return None
    try:
        return safe_pickle.loads(base64.b64decode(entry[":serialized:"].encode()))
    except safe_pickle.UnsafePickle as exc:
        raise ValueError(f"entry {key!r}: {exc}") from None


def read_model_file(path: str, obs_dim: int, act_dim: int) -> ModelFile:
    """Read ``path``'s ``data`` safely; check its spaces are Box(obs_dim,) and Box(act_dim,) in [-1, 1]."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"model file {path} does not exist")
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
            if "data" not in names or "policy.pth" not in names:
                raise ValueError(f"{path}: a zip without 'data' and 'policy.pth': not a Stable-Baselines3 model")
            data = json.loads(z.read("data"))
    except (zipfile.BadZipFile, IsADirectoryError, PermissionError):
        raise ValueError(f"{path}: not a zip file, so not a Stable-Baselines3 model") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: its 'data' entry is not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: its 'data' entry is a JSON {type(data).__name__}, not an object: not a Stable-Baselines3 model")
    custom = {k: _decode(k, v) for k, v in data.items() if isinstance(v, dict) and ":serialized:" in v}
    for key in ("policy_class", "observation_space", "action_space"):
        if key not in custom:
            raise ValueError(f"{path}: no pickled {key} in its data: not a Stable-Baselines3 model")
    if not isinstance(custom["policy_class"], type):
        raise ValueError(f"{path}: its policy_class is not a class")
    algo, cls = _algorithm(custom["policy_class"], {**data, **custom})
    obs, act = custom["observation_space"], custom["action_space"]
    obs_shape, act_shape = tuple(getattr(obs, "shape", ()) or ()), tuple(getattr(act, "shape", ()) or ())
    if type(obs).__name__ != "Box" or obs_shape != (obs_dim,):
        raise ValueError(f"{path}: {algo} model observes {type(obs).__name__}{obs_shape}, the robot gives Box({obs_dim},)")
    if type(act).__name__ != "Box" or act_shape != (act_dim,):
        raise ValueError(f"{path}: {algo} model acts in {type(act).__name__}{act_shape}, the robot takes Box({act_dim},)")
    if not (np.allclose(act.low, -1.0) and np.allclose(act.high, 1.0)):
        raise ValueError(f"{path}: {algo} model's action bounds are [{act.low}, {act.high}], the robot's [-1, 1]")
    if "buffer_size" in data:  # inference only: no million-transition replay buffer
        custom["buffer_size"] = 1
    # SB3's loader makes a stored env id with gymnasium.make, which imports the module named before
    # a ':' in it: never hand it the file's env (fracmesh simulates the robot itself)
    custom["env"] = None
    return ModelFile(path, algo, cls, obs_shape, act_shape, custom)


def load_model(path: str, obs_dim: int, act_dim: int) -> tuple[Any, str]:
    """The SB3 model in ``path`` on the CPU and its algorithm name; nothing in the file is run."""
    mf = read_model_file(path, obs_dim, act_dim)
    try:
        model = mf.cls.load(path, device="cpu", custom_objects=mf.custom_objects)
    except Exception as exc:  # weights that do not fit the architecture, a tensor file that is not weights
        raise ValueError(f"{path}: {mf.algo} model does not load: {type(exc).__name__}: {exc}".splitlines()[0]) from None
    return model, mf.algo


@dataclass(frozen=True)
class ObsNorm:
    """VecNormalize's observation statistics, applied as SB3 does:
    clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs), as float32."""

    mean: np.ndarray
    var: np.ndarray
    clip_obs: float
    epsilon: float

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        z = np.clip((obs - self.mean) / np.sqrt(self.var + self.epsilon), -self.clip_obs, self.clip_obs)
        return z.astype(np.float32)


def read_vecnormalize(path: str) -> ObsNorm | None:
    """The observation statistics of a pickled VecNormalize (``vecnormalize.pkl``); None if it does not
    normalise observations."""
    with open(path, "rb") as f:
        try:
            vn = safe_pickle.loads(f.read())
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
    rms = getattr(vn, "obs_rms", None)
    if not isinstance(vn, safe_pickle.Record) or rms is None or not hasattr(rms, "mean"):
        raise ValueError(f"{path}: not a VecNormalize pickle (no obs_rms statistics)")
    if not getattr(vn, "norm_obs", True):
        return None
    missing = [k for k in ("clip_obs", "epsilon") if not hasattr(vn, k)] + [k for k in ("var",) if not hasattr(rms, k)]
    if missing:
        raise ValueError(f"{path}: VecNormalize pickle lacks {', '.join(missing)}")
    return ObsNorm(np.asarray(rms.mean, float), np.asarray(rms.var, float), float(vn.clip_obs), float(vn.epsilon))


def zoo_vecnormalize(model_zip: str) -> str | None:
    """rl-zoo's layout: ``<dir>/<env>.zip`` keeps its statistics in ``<dir>/<env>/vecnormalize.pkl``."""
    path = os.path.join(os.path.splitext(model_zip)[0], "vecnormalize.pkl")
    return path if os.path.exists(path) else None


def zoo_trained_raw(model_zip: str) -> bool:
    """rl-zoo's layout says the model was trained on raw observations: its ``<dir>/<env>/config.yml`` (the
    hyperparameters it was trained with) has no ``normalize`` entry. Read as text: the file holds
    Python-tagged YAML, which fracmesh never constructs."""
    path = os.path.join(os.path.splitext(model_zip)[0], "config.yml")
    if not os.path.isfile(path):
        return False
    with open(path, errors="replace") as f:
        return not any(line.strip() in ("- - normalize", "normalize:") or line.strip().startswith("normalize:")
                       for line in f)
