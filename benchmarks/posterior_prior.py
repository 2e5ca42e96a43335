"""Not a timing: how much of the chain's posterior interval is its prior, for meshes still on disk.

The posterior draws each row of the chain from Dirichlet(counts + prior / |support|) (``markov``'s docstring), a
total prior weight of ``prior`` transitions a row, part of it on failure. This redraws, per mesh and for prior weights
0.1, 1 (the library's) and 10, the 95 % intervals of the chance of a fall within k apexes (k as the robustness table
picks it: the largest of 10, 20, 50, 100 not above the rollouts' mean) and of E[min(T, cap)] where the cap is at
most 100 apexes, from each seed box once (the published analyses' start), and says whether each meets the rollouts'
(the exact 95 % interval of the share fallen; the mean ± 2 SE). It reads each mesh's own Monte Carlo
(<root>/<agent>/<profile>/x<s>.json), not another case's that the robustness table may borrow for a row. It prints the rows' median transition count beside
them: with ~100 counts a row a prior of 1 is a 1 % pull; with a handful it is most of the interval.

    python benchmarks/posterior_prior.py --meshes 'results/sampled/sampled/*/random25/x*/box1.npz' \
        --montecarlo reference/montecarlo
"""

from __future__ import annotations

import argparse
import glob
import json
import os

import numpy as np

from fracmesh import markov, verdict
from fracmesh.capped_findings import FEW_FALLS
from fracmesh.cli import load_any_mesh
from fracmesh.experiments import chain_starts
from fracmesh.mfpt_tables import fall_horizon
from fracmesh.montecarlo import falls_within_of, share_fallen

PRIORS = (0.1, 1.0, 10.0)


def meets(ci: tuple[float, float], lo: float, hi: float) -> bool:
    return ci[1] >= lo and ci[0] <= hi


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--meshes", required=True, help="a glob of mesh files: .../<agent>/<profile>/x<s>/box<d>.npz")
    p.add_argument("--montecarlo", required=True, help="the Monte Carlo root: <root>/<agent>/<profile>/x<s>.json")
    p.add_argument("--draws", type=int, default=200)
    a = p.parse_args()
    tally = {prior: [0, 0, 0, 0] for prior in PRIORS}  # fall-within meets, rows; capped-mean meets, rows
    for path in sorted(glob.glob(a.meshes)):
        mesh = load_any_mesh(path)
        agent, profile, xs = path.split(os.sep)[-4:-1]
        mc_path = os.path.join(a.montecarlo, agent, profile, f"{xs}.json")
        if mesh.n_states == 0 or not mesh.complete or not os.path.exists(mc_path):
            continue
        mc = json.load(open(mc_path))
        fw = falls_within_of(mc)
        k = fall_horizon(mc, fw)
        falls = dict(zip(fw["apexes"], fw["falls"])).get(k) if fw else None
        if (falls is None or not 0 < falls < mc["n"] or mc["n"] - mc["censored"] < FEW_FALLS
                or mc["mean"] < verdict.DEGENERATE_MC):
            continue  # the robustness table's informative rows only
        share, lo, hi = share_fallen(mc["n"], mc["n"] - falls)
        C, starts = mesh.counts(), chain_starts(mesh, "seed_boxes")
        row_counts = np.asarray(C[1:].sum(axis=1)).ravel()
        horizons = sorted({k, mc["cap"]}) if mc["cap"] <= 100 else [k]
        out = {"mesh": f"{agent} {xs}", "states": mesh.n_states, "median counts a row": float(np.median(row_counts)),
               f"MC within {k}": f"{share:.3f} [{lo:.3f}, {hi:.3f}]", "MC mean": f"{mc['mean']:.3g} ± {mc['stderr']:.2g}"}
        for prior in PRIORS:
            fall, lived = markov.posterior_survival(C, starts, horizons, a.draws, np.random.default_rng(0), prior=prior)
            ci = markov.interval(fall[:, horizons.index(k)])
            hit = meets(ci, lo, hi)
            tally[prior][0] += hit
            tally[prior][1] += 1
            cell = f"[{ci[0]:.3f}, {ci[1]:.3f}]{'' if hit else ' misses'}"
            if mc["cap"] in horizons:
                cm = markov.interval(lived[:, horizons.index(mc["cap"])])
                band = (mc["mean"] - verdict.MC_SE * mc["stderr"], mc["mean"] + verdict.MC_SE * mc["stderr"])
                hit_m = meets(cm, *band)
                tally[prior][2] += hit_m
                tally[prior][3] += 1
                cell += f"; E[min] [{cm[0]:.3g}, {cm[1]:.3g}]{'' if hit_m else ' misses'}"
            out[f"prior {prior:g}"] = cell
        print(json.dumps(out, ensure_ascii=False))
    for prior, (f_hit, f_n, m_hit, m_n) in tally.items():
        print(f"prior {prior:g}: P(fall within k) interval meets the rollouts' in {f_hit} of {f_n}; "
              f"E[min(T, cap)] interval meets the mean ± 2 SE in {m_hit} of {m_n}")


if __name__ == "__main__":
    main()
