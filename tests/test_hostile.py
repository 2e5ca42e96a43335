"""Untrusted names, files and stale state (issue 21): each case is refused in one line or handled,
writes nothing it should not, and runs nothing from a name or a file."""

import json
import os
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from workflow_copy import BIN, ROOT, copy_workflow, snakemake

FIXTURE = os.path.join(ROOT, "tests", "data", "hopper_ars_seed0.npz")


def fracmesh(*args, cwd=None):
    return subprocess.run([os.path.join(BIN, "fracmesh"), *args], cwd=cwd, capture_output=True, text=True, timeout=600)


def _env_zip(path):
    """An untrained SB3 PPO model whose ``data`` names ``env: "this:Nope-v0"``: gymnasium.make would
    import the module ``this``, which prints the Zen of Python."""
    from stable_baselines3 import PPO

    PPO("MlpPolicy", "Hopper-v5", n_steps=16, batch_size=8, device="cpu").save(path)
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist()}
    data = json.loads(members["data"])
    data["env"] = "this:Nope-v0"
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as z:
        for n, b in members.items():
            z.writestr(n, b)
    return path


ZEN = "Beautiful is better than ugly"


@pytest.mark.slow
def test_untrusted_files_through_the_workflow(tmp_path):
    """Through an ``external_agents`` config and the rules' shell lines: a file name holding a command
    and one holding a space are paths; a model file's env id is never made; a mesh checkpoint left by
    one policy file is discarded, not resumed, once the file's content changes."""
    from fracmesh.mesh import Mesh
    from fracmesh.policies import LinearPolicy

    (tmp_path / "wf").mkdir()
    wf = copy_workflow(str(tmp_path / "wf"))
    shutil.copy(FIXTURE, os.path.join(wf, "p$(touch PWNED).npz"))
    shutil.copy(FIXTURE, os.path.join(wf, "a policy.npz"))
    _env_zip(os.path.join(wf, "env $(touch PWNED).zip"))
    overlay = os.path.join(wf, "hostile.yaml")
    with open(overlay, "w") as f:
        json.dump({"external_agents": {"evil": "p$(touch PWNED).npz", "spaced": "a policy.npz",
                                       "envzip": {"model": "env $(touch PWNED).zip", "normalization": "none"}},
                   "mesh": {"max_states": 30, "batch_states": 1, "checkpoint_seconds": 0.001}}, f)
    mesh = "results/mesh/spaced/random100/x1/box0.05.npz"
    run = snakemake(wf, "results/seeds/evil.npz", "results/seeds/envzip.npz", mesh, "--cores", "2",
                    "--configfile", "config/smoke.yaml", overlay)
    assert not os.path.exists(os.path.join(wf, "PWNED"))
    for f in ("results/seeds/evil.npz", "results/seeds/envzip.npz", mesh, mesh + ".partial.npz"):
        assert os.path.exists(os.path.join(wf, f)), f
    assert ZEN not in run.stdout + run.stderr + open(os.path.join(wf, "logs/seed_states/envzip.log")).read()
    # the size limit left the checkpoint; the agent file's content changes, and its mesh is rebuilt afresh
    before = Mesh.load(os.path.join(wf, mesh)).meta["fingerprint"]
    pol = LinearPolicy.load(FIXTURE)
    LinearPolicy(pol.W * 1.001, pol.mu, pol.sigma, pol.bias).save(os.path.join(wf, "a policy.npz"))  # still hops
    snakemake(wf, mesh, "--cores", "2", "--configfile", "config/smoke.yaml", overlay)
    log = open(os.path.join(wf, "logs/mesh/spaced/random100_x1_box0.05.log")).read()
    assert "discarding checkpoint" in log and "resuming" not in log
    assert Mesh.load(os.path.join(wf, mesh)).meta["fingerprint"] != before


@pytest.mark.slow
def test_analyse_policy_takes_a_hostile_file_name_as_a_path(tmp_path):
    """``fracmesh analyse-policy 'p$(touch PWNED) x.npz'``, run for real on a tiny grid: its report, and no PWNED."""
    (tmp_path / "wf").mkdir()
    wf = copy_workflow(str(tmp_path / "wf"))
    hostile = os.path.join(wf, "p$(touch PWNED) x.npz")
    shutil.copy(FIXTURE, hostile)
    tiny = os.path.join(wf, "tiny.yaml")
    with open(tiny, "w") as f:
        f.write("profiles: {random25: {kind: random_xz, n: 25, low: 5.0, high: 15.0, seed: 0}}\n"
                "table_mesh_sizes: {boxes: [1.0]}\nbest: {box: 1.0}\n"
                "mfpt: {profile: random25, boxes: [1.0], estimators: [paper]}\n"
                "seed_states: {n_initial: 4, drop: 3, keep: 2, seed: 0}\nmontecarlo: {rollouts: 10, cap: 20}\n"
                "robustness: {profile: random25, box: 1.0, strengths: [2], rollouts: 10, cap: 20}\n")
    p = fracmesh("analyse-policy", hostile, "--strengths", "2", "--configfile", "config/policy.yaml", tiny, cwd=wf)
    assert p.returncode == 0, p.stderr[-3000:]
    assert not os.path.exists(os.path.join(wf, "PWNED"))
    assert os.path.exists(os.path.join(wf, "results/agents/p-touch-PWNED-x/REPORT.md"))


def test_a_name_that_leaves_results_is_refused_before_anything_is_written(tmp_path):
    (tmp_path / "wf").mkdir()
    wf = copy_workflow(str(tmp_path / "wf"))
    before = open(os.path.join(wf, "config/config.yaml")).read()
    p = fracmesh("analyse-policy", FIXTURE, "--name", "../../config", "--dry-run", cwd=wf)
    assert p.returncode == 1
    assert p.stderr.strip().count("\n") == 0 and "--name '../../config'" in p.stderr
    assert "Traceback" not in p.stderr
    assert open(os.path.join(wf, "config/config.yaml")).read() == before
    assert not os.path.exists(os.path.join(wf, "results"))


def _stop_early(tmp_path, agent, out):
    """A mesh run that stops at a size limit, leaving its checkpoint behind."""
    seeds = str(tmp_path / "seeds.npz")
    if not os.path.exists(seeds):
        assert fracmesh("seeds", "--agent", FIXTURE, "--out", seeds, "--n-initial", "2", "--drop", "2",
                        "--keep", "1").returncode == 0
    return fracmesh("mesh", "--agent", agent, "--seeds", seeds, "--profile", '{"kind": "linear", "n": 5, "low": -15, "high": 15}',
                    "--box", "0.05", "--max-states", "8", "--batch-states", "1", "--checkpoint-seconds", "0", "--out", out)


def test_a_checkpoint_is_not_resumed_for_another_policy(tmp_path):
    from fracmesh.mesh import Mesh
    from fracmesh.policies import LinearPolicy

    out = str(tmp_path / "mesh.npz")
    assert _stop_early(tmp_path, FIXTURE, out).returncode == 0
    assert os.path.exists(out + ".partial.npz")
    pol = LinearPolicy.load(FIXTURE)
    other = str(tmp_path / "negated.npz")
    LinearPolicy(-pol.W, pol.mu, pol.sigma, pol.bias).save(other)
    p = _stop_early(tmp_path, other, out)
    assert p.returncode == 0 and "discarding checkpoint" in p.stderr and "resuming" not in p.stderr
    fresh = str(tmp_path / "fresh.npz")
    assert _stop_early(tmp_path, other, fresh).returncode == 0
    np.testing.assert_array_equal(Mesh.load(out).transitions, Mesh.load(fresh).transitions)


def test_a_model_files_env_id_is_never_made(tmp_path):
    from fracmesh.baselines import SB3Policy

    path = _env_zip(str(tmp_path / "model.zip"))
    code = (f"from fracmesh.baselines import SB3Policy; SB3Policy.load({path!r}, 'none'); import sys; "
            "print('this' in sys.modules)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert ZEN not in p.stdout and p.stdout.strip().endswith("False")
    assert SB3Policy.load(path, "none").algo == "PPO"


def _bad_inputs(tmp):
    """(name, argv) of bad inputs that each deserve one line."""
    meta_list = str(tmp / "meta_list.npz")
    np.savez(meta_list, meta=np.array(json.dumps([1, 2])), W=np.zeros((3, 11)))
    os.makedirs(tmp / "dir.zip", exist_ok=True)
    data_list = str(tmp / "data_list.zip")
    with zipfile.ZipFile(data_list, "w") as z:
        z.writestr("data", "[1, 2]")
        z.writestr("policy.pth", b"")
    from fracmesh.policies import LinearPolicy

    pol = LinearPolicy.load(FIXTURE)
    nan_bias = str(tmp / "nan_bias.npz")
    np.savez(nan_bias, meta=np.array(json.dumps({"kind": "linear_policy"})), W=pol.W, mu=pol.mu, sigma=pol.sigma,
             bias=np.full(3, np.nan))
    complex_w = str(tmp / "complex.npz")
    np.savez(complex_w, meta=np.array(json.dumps({"kind": "linear_policy"})), W=pol.W + 1j, mu=pol.mu, sigma=pol.sigma)
    text = str(tmp / "text.npz")
    open(text, "w").write("not a policy\n")
    seeds = ("seeds", "--out", str(tmp / "s.npz"), "--agent")
    os.makedirs(tmp / "outdir", exist_ok=True)
    return [
        ("meta is a JSON list", (*seeds, meta_list)),
        ("a directory named .zip", (*seeds, str(tmp / "dir.zip"))),
        ("zip data is a JSON list", (*seeds, data_list)),
        ("NaN bias", (*seeds, nan_bias)),
        ("complex W", (*seeds, complex_w)),
        ("text file named .npz", (*seeds, text)),
        ("--normalization with a linear policy", (*seeds, FIXTURE, "--normalization", text)),
        ("negative threads", (*seeds, FIXTURE, "--threads", "-3")),
        ("no initial states", (*seeds, FIXTURE, "--n-initial", "0")),
        ("--out is a directory", ("seeds", "--agent", FIXTURE, "--out", str(tmp / "outdir"))),
        ("--spec without keys", ("table", "--which", "robustness", "--spec", "{}", "--out-csv", str(tmp / "t.csv"),
                                 "--out-md", str(tmp / "t.md"))),
        ("bad JSON", ("table", "--which", "robustness", "--spec", "{", "--out-csv", str(tmp / "t.csv"),
                      "--out-md", str(tmp / "t.md"))),
        ("analyse-policy on a text file", ("analyse-policy", text, "--dry-run")),
        ("analyse-policy with a missing config", ("analyse-policy", FIXTURE, "--configfile", "missing.yaml", "--dry-run")),
        ("non-finite box", ("mesh", "--agent", FIXTURE, "--seeds", "x", "--profile", "{}", "--box", "nan", "--out", "m")),
    ]


def test_bad_inputs_get_one_line_and_write_nothing(tmp_path):
    for name, argv in _bad_inputs(tmp_path):
        before = set(os.listdir(tmp_path))
        p = fracmesh(*argv, cwd=str(tmp_path))
        err = p.stderr.strip()
        assert p.returncode in (1, 2), f"{name}: rc {p.returncode}: {err[-500:]}"
        assert "Traceback" not in err and "\n" not in err, f"{name}: {err[-800:]}"
        assert set(os.listdir(tmp_path)) == before, f"{name} wrote {set(os.listdir(tmp_path)) - before}"


def test_an_interrupted_write_leaves_no_temporary_file_behind(tmp_path):
    from fracmesh import atomic

    target = tmp_path / "out.json"
    with pytest.raises(KeyboardInterrupt):
        with atomic.atomic_path(target) as tmp:
            open(tmp, "w").write("half")
            raise KeyboardInterrupt
    # a write killed outright (SIGKILL: no cleanup) leaves its temporary file; the next write removes it
    (tmp_path / ".tmp-out.json-abc123.json").write_text("stale")
    atomic.write_json(target, {"ok": True})
    assert sorted(os.listdir(tmp_path)) == ["out.json"]
