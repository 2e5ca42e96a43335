"""Not a timing: what the chain's start distribution changes, for meshes still on disk.

The published analyses started each chain at every seed *box* once (config ``chain.start: seed_boxes``); the Monte
Carlo starts its rollouts round robin over the seed *states*, several of which can share a box. This prints, per
mesh, the exact MFPT, the mean apexes stopped at the Monte Carlo's cap (E[min(T, cap)], which the rollouts' mean is)
and the chance of a fall within 10 and 20 apexes from either start
(``experiments.chain_starts``), beside the mesh's Monte Carlo (mean ± SE, share fallen with its exact 95 %
interval): where an agent's seed states fall into boxes of unequal counts, the state-weighted start
(``seed_states``, the library's default) is the one the Monte Carlo measures.

    python benchmarks/start_weighting.py --meshes 'results/sampled/sampled/*/random25/x*/box1.npz' \
        --montecarlo reference/montecarlo
"""

from __future__ import annotations

import argparse
import glob
import json
import os

import numpy as np

from fracmesh import markov
from fracmesh.cli import load_any_mesh
from fracmesh.experiments import chain_starts
from fracmesh.montecarlo import share_fallen


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--meshes", required=True, help="a glob of mesh files: .../<agent>/<profile>/x<s>/box<d>.npz")
    p.add_argument("--montecarlo", required=True, help="the Monte Carlo root: <root>/<agent>/<profile>/x<s>.json")
    a = p.parse_args()
    for path in sorted(glob.glob(a.meshes)):
        mesh = load_any_mesh(path)
        if mesh.n_states == 0 or not mesh.complete:
            continue
        agent, profile, xs = path.split(os.sep)[-4:-1]
        mc_path = os.path.join(a.montecarlo, agent, profile, f"{xs}.json")
        if not os.path.exists(mc_path):
            continue
        mc = json.load(open(mc_path))
        every, boxes = chain_starts(mesh, "seed_states"), chain_starts(mesh, "seed_boxes")
        T = markov.from_counts(mesh.counts())
        exact = markov.mfpt_exact(T)
        out = {"mesh": path, "seed_boxes": len(boxes), "mc": f"{mc['mean']:.3g} ± {mc['stderr']:.2g} ({mc['censored']} censored)",
               "mfpt_boxes": round(float(np.mean(exact[boxes - 1])), 3), "mfpt_states": round(float(np.mean(exact[every - 1])), 3),
               "capped_boxes": round(float(markov.restricted_mean(T, boxes, [mc["cap"]])[0]), 3),
               "capped_states": round(float(markov.restricted_mean(T, every, [mc["cap"]])[0]), 3)}
        fw = mc.get("falls_within") or {}
        for k, falls in zip(fw.get("apexes", []), fw.get("falls", [])):
            if k <= 20 and 0 < falls < mc["n"]:
                share, lo, hi = share_fallen(mc["n"], mc["n"] - falls)
                by_box, by_state = markov.fall_within(T, boxes, [k])[0], markov.fall_within(T, every, [k])[0]
                out[f"within {k}"] = f"MC {share:.3f} [{lo:.3f}, {hi:.3f}]; boxes {by_box:.3f}, states {by_state:.3f}"
        print(json.dumps(out, ensure_ascii=False))


if __name__ == "__main__":
    main()
