"""Cost before a run (plan) and after it (cost table), on cases with known answers."""

import json

import pytest

from fracmesh import cost, plan


def test_plan_prices_each_planned_command():
    profile = json.dumps({"kind": "linear", "n": 25, "low": -15, "high": 15})
    text = "\n".join([
        "    fracmesh train-ars --regime standard --seed 0 --epochs 200 --hyper '{\"n_directions\": 50}' --out x 2> log",
        "    fracmesh train-ars --regime fractal --seed 0 --epochs 450 --init p.npz --hyper '{}' --out y 2> log",
        f"    fracmesh mesh --agent a.npz --seeds s.npz --profile '{profile}' --box 0.1 --out m.npz --threads 2 2> log",
        "    fracmesh montecarlo --agent a.npz --rollouts 10 --cap 50 --out mc.json 2> log",
        f"    fracmesh mesh --agent a.npz --seeds s.npz --profile '{profile}' --box 0.01 --max-states 7 --out n.npz 2> log",
        "    fracmesh train-sb3 --algo sac --seed 0 --timesteps 6000 --out m.zip --summary s.json 2> log",
        "rule all:",
    ])
    st = plan.estimate(text)
    per_epoch = (2 * 50 + 3) * 1000
    assert st["train-ars"].jobs == 2 and st["train-sb3"].core_seconds == pytest.approx(6000 / plan.SB3_RATE["sac"])
    assert st["train-ars"].policy_steps == pytest.approx(200 * per_epoch * 0.70 + 250 * per_epoch * 0.95)
    capped = 7 * 25 * plan.STEPS_PER_TRANSITION  # the box 0.01 mesh stops at its --max-states
    assert st["mesh"].policy_steps == pytest.approx(plan.mesh_states({"kind": "linear"}, 1, 0.1) * 25 * plan.STEPS_PER_TRANSITION + capped)
    # a strength-1 gait survives far beyond a cap of 50: every rollout runs to the cap
    assert st["montecarlo"].policy_steps == pytest.approx(10 * 50 * plan.STEPS_PER_HOP, rel=1e-3)
    assert plan.mesh_states({"kind": "linear"}, 1, 0.05) == pytest.approx(2 ** plan.MESH_DIM["linear"] * 265.0)
    md = plan.render(st, [2, 16])
    assert "| montecarlo | 1 |" in md and "hours on 16 cores" in md


def test_plan_models_push_strength():
    random = {"kind": "random_xz"}
    # stronger pushes spread the reachable set: 2^1.3 more states per doubling, never below the floor
    assert plan.mesh_states(random, 40, 1.0) / plan.mesh_states(random, 20, 1.0) == pytest.approx(2**plan.STRENGTH_EXP)
    assert plan.mesh_states(random, 1, 1.0) == plan.MESH_FLOOR
    # apexes to failure: the table's values at its strengths, monotone between and beyond
    assert plan.apexes_to_failure(20) == pytest.approx(15.5)
    assert plan.apexes_to_failure(10) > plan.apexes_to_failure(14) > plan.apexes_to_failure(20) > plan.apexes_to_failure(80)
    # capped geometric mean: the cap binds for a robust gait, not for a fragile one
    assert plan.capped_apexes(10, 100) == pytest.approx(300 * (1 - (1 - 1 / 300) ** 100))
    assert plan.capped_apexes(40, 500) == pytest.approx(5.0, rel=1e-6)


def test_cost_table_rates_against_the_bound(tmp_path):
    (tmp_path / "bound.json").write_text(json.dumps({"policy_steps_per_s": 1000.0}))
    (tmp_path / "a.json").write_text(json.dumps({"policy_steps": 3000}))
    (tmp_path / "a.tsv").write_text("s\th:m:s\n2.0\t0:00:02\n")
    (tmp_path / "base.csv").write_text("epoch,steps,wall_s\n1,100,1.0\n")
    (tmp_path / "fine.csv").write_text("epoch,steps,wall_s\n2,400,2.0\n3,700,2.0\n")
    spec = {"bound": str(tmp_path / "bound.json"), "threads": 2,
            "stages": {"mesh": [{"output": str(tmp_path / "a.json"), "benchmark": str(tmp_path / "a.tsv")},
                                {"output": str(tmp_path / "missing.json"), "benchmark": str(tmp_path / "x.tsv")}],
                       "train_ars": [{"metrics": str(tmp_path / "fine.csv"), "base_metrics": str(tmp_path / "base.csv")}]}}
    rows, md = cost.table(spec)
    mesh, ars = rows
    assert mesh["jobs"] == 1 and mesh["steps_per_s"] == 1500 and mesh["of_bound"] == pytest.approx(0.75)
    assert ars["policy_steps"] == 600 and ars["wall_s"] == 4.0  # fine-tuning counts on from its base agent
    assert "| mesh | 1 | 3e+03 | 0.0 | 1500 | 75 % |" in md
    assert "Total wall time of these jobs: 0.1 min" in md  # 2 s mesh + 4 s training


def test_cost_table_leaves_the_training_of_published_agents_out_of_the_total(tmp_path):
    (tmp_path / "bound.json").write_text(json.dumps({"policy_steps_per_s": 1000.0}))
    (tmp_path / "a.json").write_text(json.dumps({"policy_steps": 3000}))
    (tmp_path / "a.tsv").write_text("s\th:m:s\n60.0\t0:01:00\n")
    (tmp_path / "m.csv").write_text("epoch,steps,wall_s\n1,100,600.0\n")
    spec = {"bound": str(tmp_path / "bound.json"), "threads": 2, "earlier": ["train_ars"],
            "stages": {"mesh": [{"output": str(tmp_path / "a.json"), "benchmark": str(tmp_path / "a.tsv")}],
                       "train_ars": [{"metrics": str(tmp_path / "m.csv"), "base_metrics": None}]}}
    _, md = cost.table(spec)
    assert "| train_ars (published agents, trained before this run) | 1 |" in md
    assert "Total wall time of these jobs: 1.0 min" in md and "nor the training before this run" in md
