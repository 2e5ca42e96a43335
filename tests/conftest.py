import os

import numpy as np
import pytest

from fracmesh.policies import LinearPolicy
from fracmesh.simulator import RobotBatch

DATA = os.path.join(os.path.dirname(__file__), "data")

# Snakemake's SLURM plugin runs `scontrol show config` whenever Snakemake starts (its help text asks
# for MinJobAge). Where SLURM is installed but no controller answers (as after tests/test_slurm.py),
# that waits 9-10 s per Snakemake start; on an empty configuration it fails at once. Every Snakemake
# the tests start inherits this; the cluster tests give theirs the cluster's own SLURM_CONF.
os.environ["SLURM_CONF"] = os.path.join(os.path.dirname(__file__), "tools", "no-cluster.conf")


# `make test` runs two xdist workers, one file per worker at a time (--dist loadfile: a file's module
# fixtures, the smoke grid and the SLURM cluster, exist once), handed out in collection order: the
# longest files first (longest first, ~18, 8, 7 and 6 min on 2 cores), so none of them starts last.
FIRST = ("test_workflow.py", "test_slurm.py", "test_walker2d.py", "test_analyse_policy.py")


def pytest_collection_modifyitems(items):
    items.sort(key=lambda item: FIRST.index(item.path.name) if item.path.name in FIRST else len(FIRST))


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
