"""Cost before a run (plan) and after it (cost table), on cases with known answers."""

import json
import os

import pytest

from fracmesh import cost, plan


def test_plan_prices_each_planned_command():
    profile = json.dumps({"kind": "linear", "n": 25, "low": -15, "high": 15})
    seeds = "--seeds results/seeds/standard_s0.npz"
    text = "\n".join([
        "    fracmesh train-ars --regime standard --seed 0 --epochs 200 --hyper '{\"n_directions\": 50}' --out x 2> log",
        "    fracmesh train-ars --regime fractal --seed 0 --epochs 450 --init p.npz --hyper '{}' --out y 2> log",
        f"    fracmesh mesh --agent a.npz {seeds} --profile '{profile}' --box 0.1 --out m.npz --threads 2 2> log",
        "    fracmesh montecarlo --agent a.npz --seeds results/seeds/best_fractal.npz --rollouts 10 --cap 50 --out mc.json 2> log",
        f"    fracmesh mesh --agent a.npz {seeds} --profile '{profile}' --box 0.01 --max-states 7 --out n.npz 2> log",
        "    fracmesh train-sb3 --algo sac --seed 0 --timesteps 6000 --out m.zip --summary s.json 2> log",
        "rule all:",
    ])
    st = plan.estimate(text)
    per_epoch = (2 * 50 + 3) * 1000
    assert st["train-ars"].jobs == 2 and st["train-sb3"].core_seconds == pytest.approx(6000 / plan.SB3_RATE["sac"])
    assert st["train-ars"].policy_steps == pytest.approx(200 * per_epoch * 0.70 + 250 * per_epoch * 0.95)
    capped = 7 * 25 * plan.STEPS_PER_TRANSITION  # the box 0.01 mesh stops at its --max-states
    free = plan.mesh_states({"kind": "linear"}, 1, 0.1, "standard") * 25 * plan.STEPS_PER_TRANSITION
    assert st["mesh"].policy_steps == pytest.approx(free + capped)
    rate = plan.BOUND * plan.EFFICIENCY["mesh"]
    assert st["mesh"].core_seconds == pytest.approx(2 * plan.JOB_OVERHEAD_S["mesh"] + (free + capped) / rate)
    # a fractal gait at strength 1 survives far beyond a cap of 50: every rollout runs to the cap
    assert st["montecarlo"].policy_steps == pytest.approx(10 * 50 * plan.STEPS_PER_HOP, rel=5e-3)
    halved = plan.mesh_states({"kind": "linear"}, 1, 0.05, "standard") / plan.mesh_states({"kind": "linear"}, 1, 0.1, "standard")
    assert halved == pytest.approx(2 ** plan.MESH_DIM["linear"])
    md = plan.render(st, [2, 16])
    assert "| montecarlo | 1 |" in md and "hours on 16 cores" in md


def test_plan_prices_an_agent_by_its_group():
    assert [plan.agent_group(a) for a in ("fractal_noise_s3", "best_fractal_noise", "ppo_s0", "zoo_sac", "standard_s12",
                                          "standard_s2-pooled")] == \
        ["fractal_noise", "fractal_noise", "ppo", "sac", "standard", "standard"]
    linear = {"kind": "linear"}
    # the paper's result, as the reference run measured it: fractal noise agents mesh smaller than standard ones
    assert plan.mesh_states(linear, 1, 0.1, "fractal_noise") < plan.mesh_states(linear, 1, 0.1, "standard")
    # an agent of no known group is priced as the groups' mean
    mean = sum(plan.mesh_states(linear, 1, 0.1, g) for g in plan.GROUP_MESH) / len(plan.GROUP_MESH)
    assert plan.mesh_states(linear, 1, 0.1, "my_agent") == pytest.approx(mean)
    groups = list(plan.APEXES_TO_FAILURE)
    assert plan.capped_apexes(20, 100, None) == pytest.approx(sum(plan.capped_apexes(20, 100, g) for g in groups) / len(groups))


def test_plan_models_push_strength():
    random = {"kind": "random_xz"}
    # stronger pushes spread the reachable set: 2^STRENGTH_EXP more states per doubling, never below the floor
    ratio = plan.mesh_states(random, 40, 1.0, "ppo") / plan.mesh_states(random, 20, 1.0, "ppo")
    assert ratio == pytest.approx(2**plan.STRENGTH_EXP)
    assert plan.mesh_states(random, 1, 1.0, "sac") == plan.MESH_FLOOR
    # apexes to failure: the table's values at its strengths, monotone between them
    assert plan.apexes_to_failure(20, "standard") == pytest.approx(plan.APEXES_TO_FAILURE["standard"][20])
    assert plan.apexes_to_failure(10, "standard") > plan.apexes_to_failure(14, "standard") > plan.apexes_to_failure(20, "standard")
    # capped geometric mean: the cap binds for a robust gait, not for a fragile one
    m = plan.APEXES_TO_FAILURE["ppo"][10]
    assert plan.capped_apexes(10, 100, "ppo") == pytest.approx(m * (1 - (1 - 1 / m) ** 100))
    assert plan.capped_apexes(40, 500, "fractal") == pytest.approx(plan.APEXES_TO_FAILURE["fractal"][40], rel=1e-6)


def test_plan_prices_a_push_set_monte_carlo_by_the_chance_its_fresh_one_was_not_censored():
    m = plan.APEXES_TO_FAILURE["ppo"][10]
    one = (1 - 1 / m) ** 100  # one rollout reaches the cap of 100
    assert plan.censored_probability(10, 100, 20, "ppo") == pytest.approx(1 - (1 - one) ** 20)
    mc = {"strength": "10", "cap": "100", "rollouts": "20", "seeds": "results/seeds/ppo_s0.npz"}
    _, full, _ = plan.job_cost("montecarlo", mc)
    _, skippable, _ = plan.job_cost("montecarlo", {**mc, "push-set": "", "unless-censored": "fresh.json"})
    assert skippable == pytest.approx(full * (1 - one) ** 20) and skippable < full
    # a gait that outlasts the cap: the fresh Monte Carlo is censored, the push-set job costs its start only
    assert plan.job_cost("montecarlo", {**mc, "strength": "1", "cap": "500", "rollouts": "1000",
                                        "unless-censored": "f.json"})[2] == pytest.approx(plan.JOB_OVERHEAD_S["montecarlo"], rel=1e-3)


def test_plan_prices_a_second_stage_up_to_a_safe_cases_apexes():
    mc = {"strength": "30", "cap": "100", "rollouts": "100", "seeds": "results/seeds/ppo_s0.npz"}
    m = plan.capped_apexes(30, 100, "ppo")  # a few apexes: the second stage tops up to max-rollouts
    assert plan.job_cost("montecarlo", {**mc, "max-rollouts": "1000"})[1] == pytest.approx(1000 * m * plan.STEPS_PER_HOP)
    assert plan.job_cost("montecarlo", mc)[1] == pytest.approx(100 * m * plan.STEPS_PER_HOP)
    safe = {**mc, "strength": "1", "seeds": "results/seeds/fractal_s0.npz"}  # outlasts the cap: (almost) no second stage
    two = plan.job_cost("montecarlo", {**safe, "max-rollouts": "1000"})[1]
    assert two == pytest.approx(plan.job_cost("montecarlo", safe)[1], rel=0.01) and two <= 100 * 100 * plan.STEPS_PER_HOP


def test_plan_model_fit_recovers_known_constants():
    """benchmarks/fit_plan_model.py on meshes drawn from known exponents and group factors (no noise)."""
    import importlib.util
    import os

    path = os.path.join(os.path.dirname(__file__), "..", "benchmarks", "fit_plan_model.py")
    spec = importlib.util.spec_from_file_location("fit_plan_model", path)
    fit = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fit)
    rows = [{"kind": k, "group": g, "strength": s, "box": d, "complete": True,
             "states": A * f * s**1.5 * (0.1 / d) ** D}
            for k, A, D in (("linear", 200.0, 2.0), ("random_xz", 100.0, 2.5))
            for g, f in (("fractal", 1.0), ("standard", 4.0)) for s in (1, 10, 30) for d in (0.4, 0.2, 0.1)]
    out = fit.fit_mesh(rows)
    assert out["STRENGTH_EXP"] == pytest.approx(1.5) and out["MESH_DIM"] == {"linear": 2.0, "random_xz": 2.5}
    assert out["MESH_AT_01"] == pytest.approx({"linear": 200.0, "random_xz": 100.0}) and out["smearing"] == 1.0
    assert out["GROUP_MESH"] == {"fractal": 1.0, "standard": 4.0}
    # survival: 100 rollouts, 20 censored at the cap 50 -> sum(apexes) / falls
    mc = [{"group": "fractal", "strength": 20.0, "n": 100, "mean": 30.0, "censored": 20}]
    assert fit.fit_survival(mc) == {"fractal": {20.0: 37.5}}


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
    # the run it measured is dated by its last timing file: a published copy says which run it was
    os.utime(tmp_path / "a.tsv", (1765843200, 1765843200))  # 2025-12-16 00:00 UTC
    assert "Physics bound measured in this run (its jobs finished by 2025-12-1" in cost.table(spec)[1]


def test_cost_table_counts_a_job_of_several_meshes_once(tmp_path):
    """A mesh group (one job, several meshes): its outputs' steps summed against its one benchmark file."""
    (tmp_path / "bound.json").write_text(json.dumps({"policy_steps_per_s": 1000.0}))
    for name, steps in (("a", 3000), ("b", 1000)):
        (tmp_path / f"{name}.json").write_text(json.dumps({"policy_steps": steps}))
    (tmp_path / "g.tsv").write_text("s\th:m:s\n2.0\t0:00:02\n")
    spec = {"bound": str(tmp_path / "bound.json"), "threads": 2,
            "stages": {"mesh": [{"outputs": [str(tmp_path / "a.json"), str(tmp_path / "b.json")],
                                 "benchmark": str(tmp_path / "g.tsv")},
                                {"outputs": [str(tmp_path / "a.json"), str(tmp_path / "gone.json")],
                                 "benchmark": str(tmp_path / "g.tsv")}]}}
    (mesh,), md = cost.table(spec)
    assert mesh["jobs"] == 1 and mesh["policy_steps"] == 4000 and mesh["steps_per_s"] == 2000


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


def test_plan_prices_at_the_physics_bound_it_is_given_and_measures_this_machines():
    profile = json.dumps({"kind": "linear", "n": 25, "low": -15, "high": 15})
    text = f"    fracmesh mesh --agent a.npz --seeds results/seeds/standard_s0.npz --profile '{profile}' --box 0.1 --out m.npz 2> log"
    model, slow = plan.estimate(text)["mesh"], plan.estimate(text, bound=plan.BOUND / 4)["mesh"]
    # a machine four times slower: the simulation four times longer, the per-job overhead unchanged
    overhead = plan.JOB_OVERHEAD_S["mesh"]
    assert slow.policy_steps == model.policy_steps
    assert slow.core_seconds - overhead == pytest.approx(4 * (model.core_seconds - overhead))
    measured = plan.machine_bound(seconds=0.2)
    assert 100 < measured < 1e6  # policy steps/s of a bare loop on this machine, whatever its speed today


def test_plan_prices_a_mesh_group_as_one_job_reusing_part_of_its_coarser_meshes():
    profile = json.dumps({"kind": "linear", "n": 25, "low": -15, "high": 15})
    cmd = ("    fracmesh mesh --agent a.npz --seeds results/seeds/standard_s0.npz results/seeds/standard_s0.npz "
           "results/seeds/standard_s0-pooled.npz --profile '{p}' --box {b} --out {o} --threads 2 2> log")
    group = plan.estimate(cmd.format(p=profile, b="0.2 0.3 0.2", o="m1.npz m2.npz m3.npz"))["mesh"]
    alone = plan.estimate("\n".join(cmd.format(p=profile, b=b, o="m.npz") for b in ("0.2", "0.3", "0.2")))["mesh"]
    assert group.jobs == 1 and alone.jobs == 3
    # 0.3 after 0.2 in one scale reuses MEMO_REUSE["coarser"] of its transitions; the pooled 0.2 "other scale"
    one = lambda b: plan.mesh_states(json.loads(profile), 1.0, b, "standard") * 25 * plan.STEPS_PER_TRANSITION
    expected = one(0.2) + (1 - plan.MEMO_REUSE["coarser"]) * one(0.3) + (1 - plan.MEMO_REUSE["other scale"]) * one(0.2)
    assert group.policy_steps == pytest.approx(expected) and group.policy_steps < alone.policy_steps
    assert alone.core_seconds - group.core_seconds > 2 * plan.JOB_OVERHEAD_S["mesh"]


def test_plan_bound_option_is_model_measure_or_a_positive_number():
    from fracmesh.cli import main

    for bad in ("fast", "-3", "0"):
        with pytest.raises(SystemExit):
            main(["plan", "--bound", bad])


def _publish(root, rel: str, **rec) -> None:
    path = root / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"status": "ok", **rec}))


def test_plan_prices_a_published_output_by_its_steps_and_a_new_seed_by_its_regimes_published_seeds(tmp_path):
    _publish(tmp_path, "analysis/standard_s0/linear25/x1/box0.1.json", policy_steps=1000, reused_transitions=10,
             steps_per_transition=50.0)  # built in a group: as if alone, 1000 + 10 x 50
    _publish(tmp_path, "analysis/standard_s1/linear25/x1/box0.1.json", policy_steps=3000)
    _publish(tmp_path, "montecarlo/best_fractal/random25/x1.json", policy_steps=777, n=100, cap=100, censored=3)
    _publish(tmp_path, "montecarlo/best_fractal/random25/x5.json", status="skipped")  # no steps: the model's
    published = plan.Published(str(tmp_path))
    profile = json.dumps({"kind": "linear", "n": 25, "low": -15, "high": 15})
    mesh = {"profile": profile, "strength": "1", "max-states": "2500"}

    def steps(agent: str, boxes: str, outs: str) -> float:
        o = {**mesh, "box": boxes, "seeds": f"results/seeds/{agent}.npz", "out": outs}
        return plan.job_cost("mesh", o, published=published)[1]

    out = "results/mesh/{a}/linear25/x1/box{b}.npz"
    assert steps("standard_s0", "0.1", out.format(a="standard_s0", b=0.1)) == pytest.approx(1500)
    assert steps("standard_s7", "0.1", out.format(a="standard_s7", b=0.1)) == pytest.approx(2250)  # mean of s0, s1
    # a lower cap than the published mesh's size: its build stops there (s1's 3000 steps over 400 states, capped at 100)
    _publish(tmp_path, "analysis/standard_s1/linear25/x1/box0.1.json", policy_steps=3000, n_states=400)
    capped = plan.Published(str(tmp_path)).steps("results/mesh/standard_s1/linear25/x1/box0.1.npz", max_states=100)
    assert capped == pytest.approx(750)
    o = {**mesh, "max-states": "100", "box": "0.1", "seeds": "results/seeds/standard_s1.npz",
         "out": "results/mesh/standard_s1/linear25/x1/box0.1.npz"}
    assert plan.job_cost("mesh", o, published=plan.Published(str(tmp_path)))[1] == pytest.approx(750)  # the command's cap
    model = plan.job_cost("mesh", {**mesh, "box": "0.1", "seeds": "results/seeds/standard_s0-pooled.npz"})[1]
    assert steps("standard_s0-pooled", "0.1", out.format(a="standard_s0-pooled", b=0.1)) == pytest.approx(model)
    coarse = plan.job_cost("mesh", {**mesh, "box": "0.2", "seeds": "results/seeds/standard_s0.npz"})[1]
    group = steps("standard_s0", "0.1 0.2", " ".join(out.format(a="standard_s0", b=b) for b in (0.1, 0.2)))
    assert group == pytest.approx(1500 + (1 - plan.MEMO_REUSE["coarser"]) * coarse)
    mc = {"rollouts": "100", "cap": "100", "strength": "1", "seeds": "results/seeds/best_fractal.npz"}
    assert plan.job_cost("montecarlo", {**mc, "out": "results/montecarlo/best_fractal/random25/x1.json"},
                         published=published)[1] == 777
    assert plan.job_cost("montecarlo", {**mc, "strength": "5", "out": "results/montecarlo/best_fractal/random25/x5.json"},
                         published=published)[1] == plan.job_cost("montecarlo", {**mc, "strength": "5"})[1]
    # other settings than the published run's (a cap of 500, 1000 rollouts): the model prices it, not the record
    for other in ({"cap": "500"}, {"rollouts": "1000"}):
        o = {**mc, **other, "out": "results/montecarlo/best_fractal/random25/x1.json"}
        assert plan.job_cost("montecarlo", o, published=published)[1] == plan.job_cost("montecarlo", {**mc, **other})[1]
    # a push-set run beside a published fresh run of its settings that was censored is skipped: a light job
    ps = {**mc, "push-set": "", "unless-censored": "results/montecarlo/best_fractal/random25/x1.json",
          "out": "results/montecarlo_pushset/best_fractal/random25/x1.json"}
    assert plan.job_cost("montecarlo", ps, published=published) == ("montecarlo", 0.0, plan.LIGHT_JOB_S)
    # a published mesh that stopped at a lower cap than the planned one: not priced by it
    _publish(tmp_path, "analysis/ppo_s0/linear25/x1/box0.1.json", policy_steps=5e6, n_states=2600, complete=False)
    raised = plan.Published(str(tmp_path))
    assert raised.steps("results/mesh/ppo_s0/linear25/x1/box0.1.npz", max_states=1e5) is None
    assert raised.steps("results/mesh/ppo_s0/linear25/x1/box0.1.npz", max_states=1300) == pytest.approx(2.5e6)


def test_plan_refuses_a_published_folder_that_publishes_nothing(tmp_path, capsys):
    from fracmesh.cli import main

    with pytest.raises(SystemExit) as e:
        main(["plan", "--published", str(tmp_path)])
    assert "holds no published analysis" in str(e.value)
