"""A bad config key or value stops the workflow before any job, naming it."""

import os
import subprocess
import sys

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)


def dry(tmp_path, overlay):
    path = tmp_path / "overlay.yaml"
    path.write_text(yaml.safe_dump(overlay))
    env = {**os.environ, "PATH": BIN + os.pathsep + os.environ["PATH"]}
    return subprocess.run([os.path.join(BIN, "snakemake"), "-n", "--rerun-incomplete", "--configfile", str(path)], cwd=ROOT, env=env,
                          capture_output=True, text=True)


@pytest.mark.parametrize("overlay, named", [
    ({"no_such_key": 1}, "no_such_key"),
    ({"threads": 0}, "threads"),
    ({"apex": {"failure": "bogus"}}, "bogus"),
    ({"apex": {"min_dip": 0.002}}, "apex.min_dip"),
    ({"ars": {"hyper": {"alpah": 0.1}}}, "alpah"),
    ({"profiles": {"linear25": {"kind": "linear", "n": 25, "low": 15, "high": -15}}}, "profiles.linear25"),
    ({"best": {"box": 0.33}}, "best.box"),
    ({"external_agents": {"mine": "missing.npz"}}, "external_agents.mine"),
    # an agent name becomes a wildcard and a folder: one that leaves results/ or holds a command is refused
    ({"external_agents": {"../../config": "tests/data/hopper_ars_seed0.npz"}}, "'../../config' does not match"),
    ({"external_agents": {"a$(touch PWNED)": "tests/data/hopper_ars_seed0.npz"}}, "'a$(touch PWNED)' does not match"),
    ({"high_res": {"agent": "nobody"}}, "high_res.agent"),
    ({"external_agents": {"mine-pooled": "tests/data/hopper_ars_seed0.npz"}}, "external_agents.mine-pooled"),
    ({"ars": {"regime_seeds": {"standard": [42]}}}, "ars.regime_seeds.standard"),
    ({"ars": {"regimes": ["standard", "standard_long"], "regime_seeds": {"fractal": [0]}}}, "ars.regime_seeds.fractal"),
    ({"larger_meshes": {"per_seed": {"regimes": ["fractal"], "profile": "linear25", "boxes": [0.4]}},
      "ars": {"regimes": ["standard"]}}, "larger_meshes.per_seed.regimes"),
    ({"table_mesh_sizes": {"pooled_scale": "yes"}}, "pooled_scale"),
    ({"robustness": {"estimators": ["sampled"]}}, "robustness.estimators must include paper"),
    ({"robustness": {"estimators": ["paper", "nosuch"]}}, "robustness.estimators names estimator 'nosuch'"),
    ({"robustness": {"rollouts": 100, "max_rollouts": 50}}, "robustness.max_rollouts must not be below"),
    ({"chain": {"start": "seed_box"}}, "seed_box"),
    ({"env": "Ant-v5"}, "config: env 'Ant-v5' is not a robot fracmesh knows: one of Hopper-v5, Walker2d-v5"),
])
def test_bad_config_fails_before_any_job(tmp_path, overlay, named):
    p = dry(tmp_path, overlay)
    assert p.returncode != 0
    text = p.stdout + p.stderr
    assert named in text
    assert "Job stats" not in text


@pytest.mark.parametrize("name", ["smoke.yaml", "walker2d-smoke.yaml", "walker2d.yaml"])
def test_overlay_is_valid(tmp_path, name):
    p = dry(tmp_path, yaml.safe_load(open(os.path.join(ROOT, "config", name))))
    assert p.returncode == 0, p.stderr[-2000:]


def test_the_schema_offers_exactly_the_robots_of_fracmesh_robots():
    from fracmesh import robots

    schema = yaml.safe_load(open(os.path.join(ROOT, "config", "schema.yaml")))
    assert schema["properties"]["env"]["enum"] == list(robots.ROBOTS)
    assert schema["properties"]["env"]["default"] == robots.HOPPER.env_id


def test_the_schema_offers_exactly_the_regimes_of_fracmesh_ars():
    from fracmesh import ars

    schema = yaml.safe_load(open(os.path.join(ROOT, "config", "schema.yaml")))
    assert schema["definitions"]["regime"]["enum"] == list(ars.REGIMES)  # the workflow reads its list from here


def test_each_robot_writes_under_its_own_root(tmp_path):
    """Hopper paths stay results/..., Walker2d's are results/Walker2d-v5/..., logs and benchmarks too."""
    from fracmesh.analyse_policy import results_root

    p = dry(tmp_path, {**yaml.safe_load(open(os.path.join(ROOT, "config", "walker2d-smoke.yaml")))})
    planned = [line.split(": ", 1)[1] for line in p.stdout.splitlines() if line.strip().startswith(("output:", "log:"))]
    assert planned and all(x.startswith(("results/Walker2d-v5/", "logs/Walker2d-v5/")) for x in planned), planned[:5]
    assert results_root("Walker2d-v5") == "results/Walker2d-v5" and results_root("Hopper-v5") == "results"


def test_the_chain_starts_the_schema_admits_are_the_librarys_and_each_has_its_words():
    from fracmesh.experiments import CHAIN_STARTS
    from fracmesh.mfpt_tables import START_WORDS

    schema = yaml.safe_load(open(os.path.join(ROOT, "config", "schema.yaml")))
    start = schema["properties"]["chain"]["properties"]["start"]
    assert tuple(start["enum"]) == CHAIN_STARTS == tuple(START_WORDS) and start["default"] == CHAIN_STARTS[0]


def test_a_sweep_row_reads_the_mfpt_validations_monte_carlo_where_that_one_caps_later(tmp_path):
    """The smoke grid's fixture is the MFPT case's agent (random100 pushes); with the sweep on random25, which draws
    from the same push distribution, its x15 is a row of both. With the MFPT case capped later (120 against the
    sweep's 60) the sweep's table and figures read the MFPT case's Monte Carlo and say whose; at the sweep's own cap
    they read the sweep's."""
    smoke = yaml.safe_load(open(os.path.join(ROOT, "config", "smoke.yaml")))

    def plan(caps):
        p = tmp_path / "o.yaml"
        p.write_text(yaml.safe_dump({**smoke, "mfpt": {**smoke["mfpt"], "caps": caps},
                                     "robustness": {**smoke["robustness"], "profile": "random25"}}))
        out = subprocess.run([os.path.join(BIN, "snakemake"), "-n", "-p", "--forceall", "--configfile", str(p), "--",
                              "results/tables/robustness.md", "results/tables/mfpt_decomposition.md"], cwd=ROOT,
                             capture_output=True, text=True, env={**os.environ, "PATH": BIN + os.pathsep + os.environ["PATH"]})
        return out.stdout.splitlines()

    def robustness_spec(caps):
        return next(x for x in plan(caps) if "table --which robustness" in x)

    later = robustness_spec([60, 120])
    assert "results/montecarlo/fixture/random100/x15.json" in later and "results/montecarlo/fixture/random25/x15.json" not in later
    assert "(random100, 20 rollouts, cap 120)" in later and '"montecarlo_of": "the MFPT validation' in later
    assert "results/montecarlo/fixture/random25/x30.json" in later  # not an MFPT strength
    # the decomposition reads the same Monte Carlo, and that row's push-set Monte Carlo runs beside it, to its cap
    lines = plan([60, 120])
    decomposition = next(x for x in lines if "table --which mfpt_decomposition" in x)
    assert '"montecarlo": "results/montecarlo/fixture/random100/x15.json", "montecarlo_of": "the MFPT' in decomposition
    pushset = next(x for x in lines if "--push-set" in x and "--out results/montecarlo_pushset/fixture/random25/x15.json" in x)
    assert "--unless-censored results/montecarlo/fixture/random100/x15.json" in pushset and "--cap 120" in pushset
    same = robustness_spec([60, 60])
    assert "results/montecarlo/fixture/random25/x15.json" in same and "montecarlo_of" not in same
    # another push distribution (random25 at 5-30 N) is another Monte Carlo, whatever its cap
    smoke["profiles"] = {**smoke["profiles"], "random25": {**smoke["profiles"]["random25"], "high": 30.0}}
    other = robustness_spec([60, 120])
    assert "results/montecarlo/fixture/random25/x15.json" in other and "montecarlo_of" not in other


def test_a_sweep_row_reads_a_convergence_cases_monte_carlo_of_its_agent_or_its_published_seed(tmp_path):
    """A convergence case of the sweep's agent at a sweep strength, on another push set of the same distribution, capped
    later (200 against the sweep's 60): the sweep's row reads its Monte Carlo and its push-set Monte Carlo runs beside
    it, to its cap. Where the convergence analyses are published, a case of the seed agent the published selection
    names as a best agent is that agent's too; a case capped no later, or of another seed, is not read."""
    smoke = yaml.safe_load(open(os.path.join(ROOT, "config", "smoke.yaml")))
    published = tmp_path / "published"
    (published / "select").mkdir(parents=True)
    choice = published / "select" / "best_fractal_noise.json"
    choice.write_text('{"best": "fractal_noise_s0", "candidates": {"fractal_noise_s0": 9}, '
                      '"policy": "results/train/ars/fractal_noise/seed0/policy.npz"}')
    case = {"strength": 30, "profiles": ["random100"], "boxes": [1.0], "rollouts": 20}

    def plan(cases, analyses=None):
        p = tmp_path / "o.yaml"
        p.write_text(yaml.safe_dump({**smoke, "robustness": {**smoke["robustness"], "profile": "random25",
                                                               "agents": ["fixture", "best_fractal_noise"]},
                                     "convergence": {"cases": cases, **({"analyses": analyses} if analyses else {})}}))
        out = subprocess.run([os.path.join(BIN, "snakemake"), "-n", "-p", "--forceall", "--configfile", str(p), "--",
                              "results/tables/robustness.md", "results/tables/mfpt_decomposition.md"], cwd=ROOT,
                             capture_output=True, text=True,
                             env={**os.environ, "PATH": BIN + os.pathsep + os.environ["PATH"]})
        assert out.returncode == 0, out.stderr[-2000:]
        return out.stdout.splitlines()

    lines = plan([{**case, "agent": "fixture", "cap": 200}])
    spec = next(x for x in lines if "table --which robustness" in x)
    assert ('"montecarlo": "results/montecarlo/fixture/random100/x30.json", "montecarlo_of": "the convergence case '
            "fixture") in spec and "(random100, 20 rollouts, cap 200)" in spec  # the shell quotes its apostrophe
    pushset = next(x for x in lines if "--push-set" in x and "--out results/montecarlo_pushset/fixture/random25/x30.json" in x)
    assert "--unless-censored results/montecarlo/fixture/random100/x30.json" in pushset and "--cap 200" in pushset
    assert "results/montecarlo/fixture/random25/x30.json" in next(
        x for x in plan([{**case, "agent": "fixture", "cap": 60}]) if "table --which robustness" in x)
    borrowed = published / "montecarlo" / "fractal_noise_s0" / "random100" / "x30.json"
    borrowed.parent.mkdir(parents=True)
    borrowed.write_text('{"status": "ok", "n": 30, "cap": 300, "mean": 50.0, "censored": 0}')  # its own settings
    lines = plan([{**case, "agent": "fractal_noise_s0", "cap": 200}], str(published))
    spec = next(x for x in lines if "table --which robustness" in x)
    assert f'"montecarlo": "{borrowed}", "montecarlo_of": "the convergence case fractal_noise_s0' in spec
    assert "(fractal_noise_s0 is best_fractal_noise: its seed, by " in spec and "(random100, 30 rollouts, cap 300)" in spec
    pushset = next(x for x in lines if "--out results/montecarlo_pushset/best_fractal_noise/random25/x30.json" in x)
    assert f"--unless-censored {borrowed}" in pushset and "--cap 300" in pushset
    # a published selection that chose among other seeds (or names another policy) is not this run's: not read
    choice.write_text('{"best": "fractal_noise_s0", "candidates": {"fractal_noise_s0": 9, "fractal_noise_s1": 7}, '
                      '"policy": "results/train/ars/fractal_noise/seed0/policy.npz"}')
    spec = next(x for x in plan([{**case, "agent": "fractal_noise_s0", "cap": 200}], str(published))
                if "table --which robustness" in x)
    assert "results/montecarlo/best_fractal_noise/random25/x30.json" in spec and "fractal_noise_s0" not in spec
    spec = next(x for x in plan([{**case, "agent": "fractal_noise_s1", "cap": 200}], str(published))
                if "table --which robustness" in x)
    assert "results/montecarlo/best_fractal_noise/random25/x30.json" in spec and "fractal_noise_s1" not in spec


def test_other_draws_are_read_where_published_for_this_runs_agent_and_settings_else_computed(tmp_path):
    """With the convergence analyses published (convergence.analyses), the sweep's other-draw mesh and push-set
    Monte Carlo of an agent are read from there where every file is present, the Monte Carlo of this run's rollouts
    and cap, and a best agent's only where the published selection is this run's; else the run plans its own."""
    smoke = yaml.safe_load(open(os.path.join(ROOT, "config", "smoke.yaml")))
    published = tmp_path / "published"

    def put(rel, text):
        (published / rel).parent.mkdir(parents=True, exist_ok=True)
        (published / rel).write_text(text)

    for agent in ("fixture", "best_fractal_noise"):
        put(f"analysis/{agent}/random25/draw1/x15/box1.json", "{}")
        put(f"montecarlo_pushset/{agent}/random25/draw1/x15.json", '{"status": "ok", "n": 20, "cap": 60}')
    put("select/best_fractal_noise.json", '{"best": "fractal_noise_s0", "candidates": {"fractal_noise_s0": 9, '
        '"fractal_noise_s1": 7}, "policy": "results/train/ars/fractal_noise/seed0/policy.npz"}')  # not this run's seeds

    def plan():
        p = tmp_path / "o.yaml"
        p.write_text(yaml.safe_dump({**smoke, "robustness": {**smoke["robustness"], "profile": "random25", "mesh_draws": 1,
                                                               "agents": ["fixture", "best_fractal_noise"]},
                                     "convergence": {"cases": [], "analyses": str(published)}}))
        out = subprocess.run([os.path.join(BIN, "snakemake"), "-n", "-p", "--forceall", "--configfile", str(p), "--",
                              "results/tables/robustness.md", "results/tables/mfpt_decomposition.md"], cwd=ROOT,
                             capture_output=True, text=True, env={**os.environ, "PATH": BIN + os.pathsep + os.environ["PATH"]})
        assert out.returncode == 0, out.stderr[-2000:]
        return out.stdout

    def planned(text, agent, strength):
        return (f"--out results/montecarlo_pushset/{agent}/random25/draw1/x{strength}.json" in text,
                f"results/mesh/{agent}/random25/draw1/x{strength}/box1.npz" in text)

    text = plan()
    assert planned(text, "fixture", 15) == (False, False)  # both read: no job
    assert f"{published}/analysis/fixture/random25/draw1/x15/box1.json" in text and '"draws_read_from"' in text
    assert planned(text, "fixture", 30) == (True, True)  # not published: computed
    assert planned(text, "best_fractal_noise", 15) == (True, True)  # another selection's best agent: computed
    put("montecarlo_pushset/fixture/random25/draw1/x15.json", '{"status": "ok", "n": 20, "cap": 30}')  # another cap
    assert planned(plan(), "fixture", 15) == (True, False)
