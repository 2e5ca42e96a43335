"""The workflow end to end: lint, a dry run of the full paper grid, the smoke grid for real,
nothing to do on a rerun, and a config change rerunning only what depends on it."""

import glob
import json
import os
import re
import shutil
import subprocess

import numpy as np
import pandas as pd
import pytest

from workflow_copy import ROOT, SHARED, copy_workflow, snakemake

pytestmark = pytest.mark.slow


def job_counts(out):
    """Snakemake's `--quiet rules` job table as {rule: count}."""
    return {line.split()[0]: int(line.split()[1]) for line in out.splitlines()
            if len(line.split()) == 2 and line.split()[1].isdigit()}


def group_jobs(counts):
    """Jobs of the mesh_group_<i> rules (several meshes of one agent in one job) in a job table."""
    return sum(n for rule, n in counts.items() if rule.startswith("mesh_group_"))


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A copy of the workflow (not results/) so the test never touches the user's outputs."""
    return copy_workflow(str(tmp_path_factory.mktemp("wf")))


def test_lint(workdir):
    p = snakemake(workdir, "--lint", check=False)
    assert p.returncode == 0, p.stdout + p.stderr


def test_full_grid_dry_run_plans_the_paper(workdir):
    counts = job_counts(snakemake(workdir, "-n", "all", "--quiet", "rules").stdout)
    assert counts.get("train_ars") == 40 and counts.get("train_sb3") == 2 and counts.get("select_best") == 4
    # each ARS agent's Table I mesh at best.box alone, its other boxes in both scales in one group job
    assert counts["mesh"] > 80 and group_jobs(counts) >= 40 and counts["montecarlo"] > 20
    snakemake(workdir, "-n", "table_mesh_sizes", "table_mesh_dims", "figure_mfpt", "figure_pca", "figure_robustness",
              "baselines", "--quiet")  # each named target plans (one DAG for all: the full grid's takes ~15 s)


def test_the_control_the_common_scale_and_table_two_on_every_seed_plan(workdir):
    """Issue 20's additions to the DAG: standard_long fine-tuned from standard, the pooled-scale Table I
    (one pooled scale of the paper's four regimes, every agent's seeds rescaled into it), Table II on every seed."""
    import yaml

    over = os.path.join(workdir, "config", "issue20.yaml")
    with open(over, "w") as f:
        yaml.safe_dump({"ars": {"regimes": ["standard", "standard_noise", "fractal", "fractal_noise", "standard_long"],
                                "seeds": [0, 1, 2], "regime_seeds": {"standard_long": [0, 1]}},
                        "table_mesh_sizes": {"pooled_scale": True},
                        "larger_meshes": {"per_seed": {"regimes": ["standard_noise", "fractal_noise"], "profile": "linear25",
                                                       "boxes": [0.4, 0.3, 0.25, 0.2]}}}, f)
    targets = ["results/tables/mesh_sizes_pooled.md", "results/tables/mesh_dims.md", "--configfile", over]
    out = snakemake(workdir, "-n", "-p", *targets).stdout
    counts = job_counts(snakemake(workdir, "-n", *targets, "--quiet", "rules").stdout)
    assert counts["pooled_scale"] == 1 and counts["rescale_seeds"] == 4 * 3 + 2  # every ARS agent, the control's 2 seeds
    assert counts["train_ars"] == 4 * 3 + 2
    assert "--regime standard_long --seed 1 --epochs 1000 --init results/train/ars/standard/seed1/policy.npz" in out
    assert "results/analysis/fractal_noise_s2/linear25/x1/box0.25.json" in out  # Table II's extra box, every seed
    # the pooled scale is the paper's four regimes' (table_mesh_sizes.pooled_regimes): the control is boxed in it
    pool = next(line for line in out.splitlines() if "fracmesh pooled-scale" in line)
    assert "fractal_noise_s2" in pool and "standard_long" not in pool
    assert "best_standard_long" not in out  # a "best" agent is the paper's regimes' only


def test_reference_plans_no_training_from_the_published_agents(workdir):
    import yaml

    if not os.path.isdir(SHARED):
        pytest.skip(f"{SHARED} absent: the reference grid names rl-zoo's agents there")
    cfg = yaml.safe_load(open(os.path.join(ROOT, "config", "reference.yaml")))
    agents = os.path.join(ROOT, cfg["trained_agents"])
    for regime in ("standard", "standard_noise", "fractal", "fractal_noise"):
        for seed in cfg["ars"]["seeds"]:
            for f in ("policy.npz", "metrics.csv"):
                assert os.path.exists(os.path.join(agents, "ars", regime, f"seed{seed}", f)), (regime, seed, f)
    for algo in cfg["sb3"]["algos"]:
        assert os.path.exists(os.path.join(agents, "sb3", algo, "seed0", "model.zip")), algo
    counts = job_counts(snakemake(workdir, "-n", "all", "--configfile", "config/reference.yaml", "--quiet", "rules").stdout)
    assert "train_ars" not in counts and "train_sb3" not in counts
    assert counts["mesh"] >= 4 * len(cfg["ars"]["seeds"]) and group_jobs(counts) >= 4 * len(cfg["ars"]["seeds"])
    assert counts["results_page"] == 1
    # the MFPT validation's coarsest paper meshes and the sweep's on other draws of their push set, and their analyses:
    # each case's draws either planned (meshes and analyses) or, where every one is published under reference/
    # (convergence.analyses), read from there
    mf, rb = cfg["mfpt"], cfg["robustness"]
    cases = ([(mf["agent"], mf["profile"], s, max(mf["boxes"]), mf["mesh_draws"]) for s in mf["strengths"]]
             + [(a, rb["profile"], s, rb["box"], rb["mesh_draws"]) for a in rb["agents"] for s in rb["strengths"]])
    planned = sum(n for a, prof, s, b, n in cases if not all(os.path.exists(os.path.join(
        ROOT, "reference", "analysis", a, prof, f"draw{d}", f"x{s:g}", f"box{b:g}.json")) for d in range(1, n + 1)))
    assert counts.get("mesh_draw", 0) == counts.get("analyse_mesh_draw", 0) == planned


@pytest.fixture(scope="module")
def smoke(workdir):
    snakemake(workdir, "all", "--cores", "2", "--configfile", "config/smoke.yaml")
    return workdir


def test_smoke_produces_every_table_and_figure(smoke):
    for t in ("mesh_sizes", "mesh_dims", "robustness", "baselines"):
        df = pd.read_csv(os.path.join(smoke, f"results/tables/{t}.csv"))
        assert len(df) > 0
        md = open(os.path.join(smoke, f"results/tables/{t}.md")).read()
        assert md.startswith("# ") and "|" in md
    sizes = pd.read_csv(os.path.join(smoke, "results/tables/mesh_sizes.csv"))
    assert set(sizes.regime) == {"standard", "standard_noise", "fractal", "fractal_noise"}
    assert sizes[sizes.box == 0.4]["paper"].notna().all()  # the paper's value beside ours
    robust = pd.read_csv(os.path.join(smoke, "results/tables/robustness.csv"))
    fixture = robust[robust.agent == "fixture"].set_index("strength")
    # the 3250-return fixture agent falls under x15 pushes: a finite MFPT, confirmed by Monte Carlo
    assert fixture.loc[15.0, "failure_fraction"] > 0 and fixture.loc[15.0, "mfpt_exact_seeds"] > 1
    assert fixture.loc[15.0, "mc_mean"] > 1
    assert 1 <= fixture.loc[15.0, "exact_lo"] < fixture.loc[15.0, "exact_hi"]  # the interval, as numbers
    # the sampled cell map beside it at the same box (robustness.estimators): its own chain, fall chance and verdict
    assert fixture.loc[15.0, "sampled n_states"] > 0 and fixture["sampled_p_fall"].notna().all()
    assert "incomplete" not in fixture.loc[15.0, "sampled verdict"]
    # every mesh MFPT on the page has its interval and verdict; the decomposition splits what it can
    for t in ("mfpt_validation", "mfpt_decomposition"):
        md = open(os.path.join(smoke, f"results/tables/{t}.md")).read()
        assert "[95 %]" in md or "Largest cause" in md or "could be split" in md
    # under x30 every rollout falls within the cap: the error is split, the push set's factor also with one other
    # draw of the set (montecarlo.pushset_draws: 1, its own push-set Monte Carlo); under x15 some are censored
    draw = json.load(open(os.path.join(smoke, "results/montecarlo_pushset/fixture/random100/draw1/x30.json")))
    assert draw["status"] == "ok" and draw["n"] == 20 and draw["censored"] == 0
    decomp = pd.read_csv(os.path.join(smoke, "results/tables/mfpt_decomposition.csv")).set_index("strength")
    fx = decomp[decomp.agent == "fixture"]
    assert fx.loc[30.0, "draws_min"] == pytest.approx(draw["mean"] / fx.loc[30.0, "mc_fresh"])
    assert pd.isna(fx.loc[15.0, "draws_min"])  # some x15 rollouts are censored: nothing to split, no draw factor
    valid = pd.read_csv(os.path.join(smoke, "results/tables/mfpt_validation.csv"))
    assert set(valid.estimator) == {"paper", "sampled"} and valid.exact_lo.notna().any()
    for f in ("table_one", "mesh_sizes", "mfpt", "transition_matrix", "mass", "pca", "robustness"):
        with open(os.path.join(smoke, f"results/figures/{f}.png"), "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
        with open(os.path.join(smoke, f"results/figures/{f}.pdf"), "rb") as fh:
            assert fh.read(5) == b"%PDF-"
    summary = open(os.path.join(smoke, "results/summary.md")).read()
    assert "## fixture" in summary and "Monte Carlo" in summary
    total = re.search(r"Total wall time of the seed-state and Table I mesh jobs above: (\d+) s", summary)
    assert total and int(total.group(1)) > 0
    # the smoke grid has no pooled-scale Table I: nothing (the cost table included) builds its meshes
    assert not os.path.exists(os.path.join(smoke, "results/scale/pooled.json"))
    assert not glob.glob(os.path.join(smoke, "results/mesh/*-pooled"))


def test_best_agents_table_meshes_are_their_seeds_not_recomputed(smoke):
    """Rule best_mesh: the best agent's Table I meshes are byte copies of the chosen seed's, with no mesh job."""
    for r in ("standard", "fractal_noise"):
        chosen = json.load(open(os.path.join(smoke, f"results/select/best_{r}.json")))["best"]
        for box in ("0.5", "0.4"):
            copy = open(os.path.join(smoke, f"results/mesh/best_{r}/linear25/x1/box{box}.npz"), "rb").read()
            assert copy == open(os.path.join(smoke, f"results/mesh/{chosen}/linear25/x1/box{box}.npz"), "rb").read()
            assert not os.path.exists(os.path.join(smoke, f"benchmarks/rules/mesh/best_{r}/linear25_x1_box{box}.tsv"))
    # the best agent's other meshes are its own jobs
    assert os.path.exists(os.path.join(smoke, "results/mesh/best_fractal_noise/random25/x1/box0.6.npz"))


@pytest.fixture(scope="module")
def report(smoke):
    snakemake(smoke, "--configfile", "config/smoke.yaml", "--report", "results/report.html")
    return os.path.join(smoke, "results/report.html")


CHROMIUM = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--virtual-time-budget=15000"]


def test_the_report_front_page_shows_every_table_and_figure_in_a_browser(report, tmp_path):
    """Load report.html in headless Chromium (its page is built by JavaScript), screenshot it, and find
    every figure and table of the results page in the rendered DOM, not in the scripts' data."""
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.skip("no chromium: `make test` installs Debian's chromium where it can (scripts/test-tools.sh)")
    run = [chromium, *CHROMIUM, f"--user-data-dir={tmp_path / 'profile'}"]
    shot = tmp_path / "report.png"
    subprocess.run([*run, "--window-size=1280,3000", f"--screenshot={shot}", f"file://{report}"],
                   capture_output=True, timeout=120, check=True)
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and shot.stat().st_size > 50_000
    dom = subprocess.run([*run, "--dump-dom", f"file://{report}"], capture_output=True, text=True, timeout=120,
                         check=True).stdout
    rendered = re.sub(r"<script[^>]*>.*?</script>", "", dom, flags=re.S)
    for figure in ("table_one", "mesh_sizes", "mfpt", "survival", "transition_matrix", "mass", "pca", "robustness", "fall_within",
                   "learning_curves"):
        assert re.search(rf'<img alt="{figure}" src="data:image/png;base64,', rendered), figure
    headings = re.findall(r"<h2[^>]*>(.*?)</h2>", rendered)
    for section in ("Table I", "Table II", "MFPT", "Robustness", "Every agent", "Learning curves", "Cost"):
        assert any(h.startswith(section) for h in headings), (section, headings)
    assert rendered.count("<table") >= 6  # Table I (+ per seed), II, MFPT, robustness (+ per agent), baselines, cost


def test_a_mesh_on_another_draw_of_the_push_set_is_built_on_that_draws_pushes(smoke):
    """rule mesh_draw (config mfpt.mesh_draws): the same mesh with the random profile's seed + draw."""
    from fracmesh import disturbances
    from fracmesh.mesh import Mesh

    target = "results/analysis/fixture/random25/draw2/x1/box2.json"
    snakemake(smoke, target, "--cores", "2", "--configfile", "config/smoke.yaml")
    mesh = Mesh.load(os.path.join(smoke, "results/mesh/fixture/random25/draw2/x1/box2.npz"))
    assert mesh.meta["profile"]["seed"] == 2 and mesh.box_size == 2
    assert np.allclose(mesh.disturbances, disturbances.random_xz(n=25, low=5.0, high=15.0, seed=2))
    assert not np.allclose(mesh.disturbances, disturbances.random_xz(n=25, low=5.0, high=15.0, seed=0))
    assert json.load(open(os.path.join(smoke, target)))["n_states"] == len(mesh.representatives)


def test_rerun_does_nothing(smoke):
    out = snakemake(smoke, "-n", "all", "--configfile", "config/smoke.yaml").stdout
    assert "Nothing to be done" in out


def test_changing_a_box_size_reruns_only_its_dependents(smoke):
    cfg = os.path.join(smoke, "config/smoke_more_boxes.yaml")
    with open(os.path.join(smoke, "config/smoke.yaml")) as f:
        text = f.read().replace("boxes: [0.5, 0.4]", "boxes: [0.5, 0.4, 0.3]")
    with open(cfg, "w") as f:
        f.write(text)
    counts = job_counts(snakemake(smoke, "-n", "all", "--configfile", cfg, "--quiet", "rules").stdout)
    planned = set(counts)
    # the new box joins each agent's group of Table I meshes: the group reruns, not the mesh the best agent
    # is chosen by (best.box), so not the choice nor what the best agents feed
    assert group_jobs(counts) > 0 and {"analyse_mesh", "table"} <= planned
    assert not planned & {"train_ars", "train_sb3", "seed_states", "montecarlo", "trajectory_dim", "select_best"}
    # of the figures, only Table I's own depends on its boxes
    outputs = [line for line in snakemake(smoke, "-n", "all", "--configfile", cfg).stdout.splitlines()
               if line.strip().startswith("output:")]
    figures = {f for line in outputs for f in re.findall(r"results/figures/(\w+)\.png", line)}
    assert figures == {"table_one"}


def test_the_mfpt_table_gets_the_estimate_over_draws_of_the_push_set(smoke):
    """mfpt.mesh_draws: the MFPT validation's coarsest paper mesh also on other draws, and a row over all of them.
    Last in this file: it rebuilds the validation table under an overlay config."""
    from fracmesh import mfpt_tables

    with open(os.path.join(smoke, "config/draws.yaml"), "w") as f:
        f.write("mfpt: {mesh_draws: 2}\n")
    snakemake(smoke, "results/tables/mfpt_validation.csv", "--cores", "2", "--configfile", "config/smoke.yaml",
              "config/draws.yaml")
    df = pd.read_csv(os.path.join(smoke, "results/tables/mfpt_validation.csv"))
    over = df[df.estimator == "paper, 3 draws"]
    assert sorted(over.strength) == [1.0, 15.0] and set(over.box) == {1.0}
    for s in (1, 15):
        paths = [f"results/analysis/fixture/random100/x{s}/box1.json"] + [
            f"results/analysis/fixture/random100/draw{d}/x{s}/box1.json" for d in (1, 2)]
        mfpts = mfpt_tables.draw_mfpts([json.load(open(os.path.join(smoke, p))) for p in paths])
        row = over[over.strength == s].iloc[0]
        o = mfpt_tables.over_draws(mfpts)
        if np.isfinite(o[0]):
            assert row.mfpt_exact_seeds == pytest.approx(o[0]) and row.exact_lo == pytest.approx(o[1])
        else:  # some draw's mesh never fails
            assert pd.isna(row.mfpt_exact_seeds) and row.never_fail == sum(np.isinf(mfpts))
