"""A restricted unpickler: reads the pickles inside SB3 model files and VecNormalize files without
running their code.

``pickle`` calls whatever a file names. ``loads`` resolves a global only from ``ALLOWED`` —
numpy arrays, dtypes, scalars and random states, gym/gymnasium spaces (old ``gym.*`` names read
as ``gymnasium.*``), SB3's policy, buffer and train-frequency classes, torch activation and
optimizer classes, plain containers — and stands a plain ``Record`` in for SB3's ``VecNormalize``/``RunningMeanStd``
(their state is data; their classes never run). Anything else raises ``UnsafePickle`` naming it.
"""

from __future__ import annotations

import importlib
import io
import pickle
from typing import Any


class UnsafePickle(ValueError):
    """A pickle names a class or function outside the allowlist."""


class Record:
    """Stand-in for a pickled object whose class is not run: its state, as attributes."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        pass

    def __setstate__(self, state: Any) -> None:
        if isinstance(state, tuple) and len(state) == 2:  # (dict state, slot state)
            state = {**(state[0] or {}), **(state[1] or {})}
        self.__dict__.update(state if isinstance(state, dict) else {"state": state})


RECORDS = {
    ("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize"),
    ("stable_baselines3.common.running_mean_std", "RunningMeanStd"),
}
_NUMPY = [("numpy", n) for n in ("ndarray", "dtype")] + [
    ("numpy._core.multiarray", n) for n in ("_reconstruct", "scalar")] + [("numpy._core.numeric", "_frombuffer")] + [
    ("numpy.random._pickle", n) for n in ("__randomstate_ctor", "__generator_ctor", "__bit_generator_ctor")] + [
    ("numpy.random.mtrand", "RandomState"), ("numpy.random._generator", "Generator"),
    ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"), ("numpy.random.bit_generator", "SeedSequence"),
    ("numpy.random._mt19937", "MT19937"), ("numpy.random._pcg64", "PCG64"), ("numpy.random._pcg64", "PCG64DXSM")] + [
    ("numpy.dtypes", n) for n in ("Float64DType", "Float32DType", "Int64DType", "Int32DType", "BoolDType")]
_SPACES = [("gymnasium.spaces.box", "Box"), ("gymnasium.spaces.discrete", "Discrete"),
           ("gymnasium.spaces.multi_discrete", "MultiDiscrete"), ("gymnasium.spaces.multi_binary", "MultiBinary"),
           ("gymnasium.spaces.dict", "Dict"), ("gymnasium.spaces.tuple", "Tuple")]
_SB3 = [("stable_baselines3.common.policies", n) for n in ("ActorCriticPolicy", "MultiInputActorCriticPolicy")] + [
    ("stable_baselines3.sac.policies", "SACPolicy"), ("stable_baselines3.td3.policies", "TD3Policy"),
    ("stable_baselines3.common.buffers", "ReplayBuffer"), ("stable_baselines3.common.buffers", "RolloutBuffer"),
    ("stable_baselines3.common.type_aliases", "TrainFreq"),
    ("stable_baselines3.common.type_aliases", "TrainFrequencyUnit"),
    ("sb3_contrib.tqc.policies", "TQCPolicy"), ("sb3_contrib.crossq.policies", "CrossQPolicy"),
    ("sb3_contrib.ars.policies", "ARSPolicy"), ("sb3_contrib.ars.policies", "ARSLinearPolicy")]
_TORCH = [("torch.nn.modules.activation", n) for n in
          ("ReLU", "Tanh", "ELU", "LeakyReLU", "Sigmoid", "GELU", "SiLU", "Softplus")] + [
    ("torch.nn.modules.linear", "Identity")] + [
    (f"torch.optim.{m}", n) for m, n in (("rmsprop", "RMSprop"), ("adam", "Adam"), ("adamw", "AdamW"), ("sgd", "SGD"))]
_BUILTINS = [("builtins", n) for n in ("object", "dict", "list", "tuple", "set", "frozenset", "slice", "complex")] + [
    ("collections", "OrderedDict"), ("collections", "deque"), ("copyreg", "_reconstructor")]
ALLOWED = set(_NUMPY + _SPACES + _SB3 + _TORCH + _BUILTINS)
RENAMES = {"gym.spaces.box": "gymnasium.spaces.box", "gym.spaces.discrete": "gymnasium.spaces.discrete",
           "gym.spaces.multi_discrete": "gymnasium.spaces.multi_discrete",
           "gym.spaces.multi_binary": "gymnasium.spaces.multi_binary", "gym.spaces.dict": "gymnasium.spaces.dict",
           "gym.spaces.tuple": "gymnasium.spaces.tuple", "numpy.core.multiarray": "numpy._core.multiarray",
           "numpy.core.numeric": "numpy._core.numeric"}


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in RECORDS:
            return Record
        module = RENAMES.get(module, module)
        if (module, name) not in ALLOWED:
            raise UnsafePickle(f"refused to unpickle {module}.{name}: not a class such files hold")
        return getattr(importlib.import_module(module), name)


def loads(data: bytes) -> Any:
    """Unpickle ``data`` allowing only ``ALLOWED`` globals (``Record`` for VecNormalize/RunningMeanStd)."""
    try:
        return _Unpickler(io.BytesIO(data)).load()
    except UnsafePickle:
        raise
    except Exception as exc:  # a truncated or corrupt pickle
        raise ValueError(f"not a readable pickle ({type(exc).__name__}: {exc})") from None
