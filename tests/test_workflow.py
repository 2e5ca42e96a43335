"""The workflow end to end: lint, a dry run of the full paper grid, the smoke grid for real,
nothing to do on a rerun, and a config change rerunning only what depends on it."""

import os
import shutil
import subprocess
import sys

import pandas as pd
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)
pytestmark = pytest.mark.slow


def snakemake(cwd, *args, check=True):
    # PATH as the user has it: the workflow must find its own `fracmesh` command (README: `make smoke`)
    env = {**os.environ, "PATH": os.pathsep.join(p for p in os.environ["PATH"].split(os.pathsep) if p != BIN)}
    p = subprocess.run([os.path.join(BIN, "snakemake"), *args], cwd=cwd, env=env, capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
    return p


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A copy of the workflow (not results/) so the test never touches the user's outputs."""
    d = tmp_path_factory.mktemp("wf")
    for item in ("Snakefile", "rules", "config", "report", "src", "envs", "tests/data"):
        src = os.path.join(ROOT, item)
        dst = os.path.join(d, item)
        if os.path.isdir(src):
            shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(src, dst)
    return str(d)


def test_lint(workdir):
    p = snakemake(workdir, "--lint", check=False)
    assert p.returncode == 0, p.stdout + p.stderr


def test_full_grid_dry_run_plans_the_paper(workdir):
    out = snakemake(workdir, "-n", "all", "--quiet", "rules").stdout
    counts = dict(line.split()[:2] for line in out.splitlines() if len(line.split()) == 2 and line.split()[1].isdigit())
    assert counts.get("train_ars") == "40" and counts.get("train_sb3") == "2" and counts.get("select_best") == "4"
    assert int(counts["mesh"]) > 200 and int(counts["montecarlo"]) > 20
    for target in ("table_mesh_sizes", "table_mesh_dims", "figure_mfpt", "figure_pca", "figure_robustness", "baselines"):
        snakemake(workdir, "-n", target, "--quiet")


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
    for f in ("mesh_sizes", "mfpt", "transition_matrix", "mass", "pca", "robustness"):
        with open(os.path.join(smoke, f"results/figures/{f}.png"), "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
        with open(os.path.join(smoke, f"results/figures/{f}.pdf"), "rb") as fh:
            assert fh.read(5) == b"%PDF-"
    summary = open(os.path.join(smoke, "results/summary.md")).read()
    assert "## fixture" in summary and "Monte Carlo" in summary
    snakemake(smoke, "--configfile", "config/smoke.yaml", "--report", "results/report.html")
    assert os.path.getsize(os.path.join(smoke, "results/report.html")) > 10_000


def test_rerun_does_nothing(smoke):
    out = snakemake(smoke, "-n", "all", "--configfile", "config/smoke.yaml").stdout
    assert "Nothing to be done" in out


def test_changing_a_box_size_reruns_only_its_dependents(smoke):
    cfg = os.path.join(smoke, "config/smoke_more_boxes.yaml")
    with open(os.path.join(smoke, "config/smoke.yaml")) as f:
        text = f.read().replace("boxes: [0.5, 0.4]", "boxes: [0.5, 0.4, 0.3]")
    with open(cfg, "w") as f:
        f.write(text)
    out = snakemake(smoke, "-n", "all", "--configfile", cfg, "--quiet", "rules").stdout
    planned = {line.split()[0] for line in out.splitlines() if len(line.split()) == 2 and line.split()[1].isdigit()}
    assert {"mesh", "analyse_mesh", "table"} <= planned
    assert not planned & {"train_ars", "train_sb3", "seed_states", "montecarlo", "trajectory_dim", "figure"}
