import os

import numpy as np
import pytest

from fracmesh.policies import LinearPolicy
from fracmesh.simulator import RobotBatch

DATA = os.path.join(os.path.dirname(__file__), "data")


@pytest.fixture(scope="session")
def hopping_policy() -> LinearPolicy:
    """A 3250-return ARS V2-t policy (standard regime, seed 0, 66 epochs) that hops."""
    return LinearPolicy.load(os.path.join(DATA, "hopper_ars_seed0.npz"))


@pytest.fixture(scope="session")
def sim() -> RobotBatch:
    return RobotBatch(256, 2)


@pytest.fixture(scope="session")
def hop_seeds(sim, hopping_policy) -> np.ndarray:
    from fracmesh.rollouts import seed_states

    return seed_states(sim, hopping_policy, n_initial=4, drop=3, keep=1)
