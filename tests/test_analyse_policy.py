"""`fracmesh analyse-policy` on rl-zoo's published PPO file: a researcher's agent through the same
rules, in a workflow copy of its own (its own file, so a second test worker runs it beside the smoke grid)."""

import os
import subprocess

import pandas as pd
import pytest

from workflow_copy import BIN, SHARED, copy_workflow

pytestmark = pytest.mark.slow


def test_analyse_policy_runs_the_zoo_ppo_through_the_same_rules(tmp_path):
    zoo_ppo = os.path.join(SHARED, "agents", "rl-zoo", "ppo", "Hopper-v3_1", "Hopper-v3.zip")
    if not os.path.exists(zoo_ppo):
        pytest.skip(f"{zoo_ppo} absent (shared/ not beside the checkout)")
    tiny = tmp_path / "tiny.yaml"
    tiny.write_text("profiles: {random25: {kind: random_xz, n: 25, low: 5.0, high: 15.0, seed: 0}}\n"
                    "table_mesh_sizes: {boxes: [0.6]}\nbest: {box: 0.6}\n"
                    "mfpt: {profile: random25, boxes: [0.6], estimators: [paper]}\nmontecarlo: {rollouts: 20, cap: 50}\n"
                    "robustness: {profile: random25, box: 0.6, strengths: [1, 2], rollouts: 20, cap: 50, estimators: [paper]}\n")
    out, wf = tmp_path / "report", tmp_path / "wf"
    wf.mkdir()
    p = subprocess.run([os.path.join(BIN, "fracmesh"), "analyse-policy", zoo_ppo, "--name", "zoo-ppo", "--strengths", "2",
                        "--configfile", "config/policy.yaml", str(tiny), "--out", str(out)],
                       cwd=copy_workflow(str(wf)), capture_output=True, text=True)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert f"report:  {out}/REPORT.md" in p.stdout
    base = pd.read_csv(out / "tables" / "baselines.csv").iloc[0]
    assert base.algorithm == "PPO" and base.source.startswith("external file") and base.eval_return >= 2000
    assert base.gait == "hops" and base["mesh_0.6"] > 0
    mfpt = pd.read_csv(out / "tables" / "mfpt_validation.csv")
    assert list(mfpt.strength) == [2.0] and list(mfpt.estimator) == ["paper"] and mfpt.mc_n.iloc[0] == 20
    page = (out / "REPORT.md").read_text()
    assert "## Robustness" in page and "figures/robustness.png" in page
    for f in ("mfpt", "robustness"):
        assert (out / "figures" / f"{f}.png").read_bytes()[:4] == b"\x89PNG"
