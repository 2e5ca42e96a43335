"""The Walker2d smoke grid (config/walker2d-smoke.yaml) in a workflow copy of its own (its own file, so a
second test worker runs it beside the Hopper's smoke grid): every table and figure under
results/Walker2d-v5/, meshes tagged with their robot, and nothing written outside the robot's folders."""

import hashlib
import os

import pandas as pd
import pytest

from workflow_copy import copy_workflow, snakemake

pytestmark = pytest.mark.slow
OUTPUT_DIRS = ("results", "logs", "benchmarks/rules")


def _digests(root):
    """{path under the workflow: sha256} of every output, log and benchmark file."""
    return {os.path.relpath(os.path.join(d, f), root): hashlib.sha256(open(os.path.join(d, f), "rb").read()).hexdigest()
            for top in OUTPUT_DIRS for d, _, files in os.walk(os.path.join(root, top)) for f in files}


def test_walker2d_smoke_runs_beside_the_hopper_and_writes_only_its_own_files(tmp_path):
    wf = copy_workflow(str(tmp_path))
    # a Hopper output (seed states and a mesh, with their logs and benchmarks) that the Walker2d run must not touch
    snakemake(wf, "results/mesh/fixture/linear25/x1/box2.npz", "--cores", "2", "--configfile", "config/smoke.yaml")
    before = _digests(wf)
    snakemake(wf, "all", "--cores", "2", "--configfile", "config/walker2d-smoke.yaml")
    after = _digests(wf)
    assert {p: after.get(p) for p in before} == before  # not one Hopper file changed or removed
    written = [p for p in after if p not in before]
    assert written and [p for p in written if "Walker2d-v5" not in p.split(os.sep)] == []
    res = os.path.join(wf, "results", "Walker2d-v5")
    sizes = pd.read_csv(os.path.join(res, "tables", "mesh_sizes.csv"))
    assert set(sizes.regime) == {"standard", "fractal"} and sizes.paper.isna().all()  # the paper's numbers are the Hopper's
    base = pd.read_csv(os.path.join(res, "tables", "baselines.csv")).set_index("agent")
    assert base.loc["fixture", "gait"] == "walks" and base.loc["fixture", "eval_return"] > 1000
    from fracmesh.mesh import Mesh

    mesh = Mesh.load(os.path.join(res, "mesh", "fixture", "random25", "x1", "box0.6.npz"))
    assert mesh.meta["env"] == "Walker2d-v5" and mesh.representatives.shape[1] == 18 and len(mesh.representatives) > 1
    robust = pd.read_csv(os.path.join(res, "tables", "robustness.csv"))
    assert set(robust.agent) >= {"fixture", "best_standard"}
    assert "loop of Walker2d-v5" in open(os.path.join(res, "cost.md")).read()
    for f in ("mesh_sizes", "mfpt", "robustness", "learning_curves"):
        assert open(os.path.join(res, "figures", f"{f}.png"), "rb").read(4) == b"\x89PNG"
    assert os.path.isdir(os.path.join(wf, "logs", "Walker2d-v5", "mesh"))
