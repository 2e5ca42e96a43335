"""One agent's Table I meshes (its own scale and the pooled one) built as the workflow builds them, one
`fracmesh mesh` process per mesh (the baseline), against one process for them all whose builds share a
transition memo (`fracmesh.mesh.TransitionMemo`, rules mesh_group_<i>), in the same run; the meshes are
checked equal, array by array.

    python benchmarks/bench_mesh_group.py reference/agents/ars/standard_noise/seed1/policy.npz \
        --boxes 0.1 0.119 0.141 0.168 0.2 0.238 0.3 0.336 0.4 --pooled-boxes 0.1 0.2 0.3 0.4

Prints wall seconds and policy steps of each way and their ratios (grouped / one process a mesh).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from fracmesh.mesh import Mesh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
APEX = {"failure": "height", "max_steps": 250, "min_steps": 10, "push_duration": 0.01, "require_flight": False}
PROFILE = {"axis": "x", "high": 15.0, "kind": "linear", "low": -15.0, "n": 25}  # Table I's 25 pushes of +-15 N


def fracmesh(*args: str) -> None:
    exe = os.path.join(os.path.dirname(sys.executable), "fracmesh")
    subprocess.run([exe, *args], check=True, stderr=subprocess.DEVNULL)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy")
    ap.add_argument("--boxes", type=float, nargs="+", default=[0.1, 0.2, 0.3, 0.4])
    ap.add_argument("--pooled-boxes", type=float, nargs="*", default=[0.1, 0.2, 0.3, 0.4],
                    help="boxes in the pooled scale of reference/scale/pooled.json (none: own scale only)")
    ap.add_argument("--max-states", type=int, default=2500)
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        seeds, pooled = os.path.join(tmp, "s.npz"), os.path.join(tmp, "sp.npz")
        fracmesh("seeds", "--agent", a.policy, "--apex", json.dumps(APEX), "--n-initial", "10", "--drop", "5",
                 "--keep", "3", "--out", seeds, "--threads", str(a.threads))
        builds = [(seeds, b) for b in sorted(a.boxes)]
        if a.pooled_boxes:
            fracmesh("rescale-seeds", "--seeds", seeds, "--scale", os.path.join(ROOT, "reference", "scale", "pooled.json"),
                     "--out", pooled)
            builds += [(pooled, b) for b in sorted(a.pooled_boxes)]
        common = ["--agent", a.policy, "--profile", json.dumps(PROFILE), "--apex", json.dumps(APEX),
                  "--max-states", str(a.max_states), "--threads", str(a.threads)]
        alone = [os.path.join(tmp, f"alone{i}.npz") for i in range(len(builds))]
        t0 = time.perf_counter()
        for (s, b), out in zip(builds, alone):
            fracmesh("mesh", *common, "--seeds", s, "--box", str(b), "--out", out)
        t_alone = time.perf_counter() - t0
        grouped = [os.path.join(tmp, f"group{i}.npz") for i in range(len(builds))]
        t0 = time.perf_counter()
        fracmesh("mesh", *common, "--seeds", *[s for s, _ in builds], "--box", *[str(b) for _, b in builds],
                 "--out", *grouped)
        t_group = time.perf_counter() - t0
        print(f"{'mesh':>22} {'states':>6} {'steps alone':>12} {'steps grouped':>13} reused")
        total = [0.0, 0.0]
        for (s, b), pa, pg in zip(builds, alone, grouped):
            ma, mg = Mesh.load(pa), Mesh.load(pg)
            if not all(np.array_equal(getattr(ma, k), getattr(mg, k)) for k in Mesh.ARRAYS):
                raise SystemExit(f"the grouped mesh at box {b} ({os.path.basename(s)}) differs from its own build's")
            total[0] += ma.meta["policy_steps"]
            total[1] += mg.meta["policy_steps"]
            reused = mg.meta["reused_transitions"] / max(1, mg.transitions[: mg.expanded].size)
            scale = "pooled" if s == pooled else "own"
            print(f"{scale + ' box ' + f'{b:g}':>22} {mg.n_states:>6} {ma.meta['policy_steps']:>12.3g} "
                  f"{mg.meta['policy_steps']:>13.3g} {reused:.2f}")
    print(f"\n{len(builds)} meshes, equal array by array. One process a mesh: {t_alone:.1f} s, "
          f"{total[0]:.3g} policy steps; one process, shared memo: {t_group:.1f} s, {total[1]:.3g} steps")
    print(f"ratio grouped / one process a mesh: wall {t_group / t_alone:.2f}, policy steps {total[1] / total[0]:.2f}")


if __name__ == "__main__":
    main()
