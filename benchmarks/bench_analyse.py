"""What the posterior intervals of P(fall within k) and E[min(T, cap)] add to a mesh analysis.

``markov.posterior_survival`` (to ``experiments.SURVIVAL_POSTERIOR_APEXES`` apexes) is timed against
``markov.posterior`` (the MFPT's posterior, which every analysis already ran) on the same counts, in the same run:
the ratio is what the new intervals cost beside the old ones. Chains: random counts of ``--states`` states with
``--targets`` observed successors a row, and any mesh files given.

    python benchmarks/bench_analyse.py --states 250 1000 --meshes 'results/sampled/sampled/*/random25/x*/box1.npz'
"""

from __future__ import annotations

import argparse
import glob
import time

import numpy as np
import scipy.sparse as sp

from fracmesh import markov
from fracmesh.experiments import SURVIVAL_POSTERIOR_APEXES
from fracmesh.montecarlo import FALL_HORIZONS


def random_counts(states: int, targets: int, rng: np.random.Generator) -> sp.csr_matrix:
    """(S+1, S+1) counts: each state reaches ``targets`` random states, and fails in about 1 of 20 transitions."""
    rows = np.repeat(np.arange(1, states + 1), targets)
    cols = rng.integers(0, states + 1, size=len(rows))
    cols[rng.random(len(rows)) < 0.05] = 0
    rows, cols = np.concatenate([[0], rows]), np.concatenate([[0], cols])  # failure absorbs
    return sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(states + 1, states + 1))


def timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--states", type=int, nargs="*", default=[250, 1000])
    p.add_argument("--targets", type=int, default=25)
    p.add_argument("--draws", type=int, default=200)
    p.add_argument("--meshes", default=None, help="a glob of mesh files (fracmesh mesh or sampled-mesh)")
    a = p.parse_args()
    rng = np.random.default_rng(0)
    chains = [(f"random {n} x {a.targets}", random_counts(n, a.targets, rng)) for n in a.states]
    if a.meshes:
        from fracmesh.cli import load_any_mesh

        chains += [(path, load_any_mesh(path).counts()) for path in sorted(glob.glob(a.meshes))]
    near = [k for k in FALL_HORIZONS if k <= SURVIVAL_POSTERIOR_APEXES]
    for name, C in chains:
        starts = np.array([1])
        old = timed(lambda: markov.posterior(C, starts, a.draws, np.random.default_rng(1)))
        new = timed(lambda: markov.posterior_survival(C, starts, near, a.draws, np.random.default_rng(1)))
        print(f"{name}: {C.shape[0] - 1} states, posterior {old:.2f} s, posterior_survival {new:.2f} s, "
              f"ratio {new / old:.2f}")


if __name__ == "__main__":
    main()
