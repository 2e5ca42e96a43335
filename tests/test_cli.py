import json
import os

import numpy as np
import pytest

from fracmesh import atomic
from fracmesh.cli import main


def test_bad_agent_file_is_one_clear_line(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_text("not a policy")
    with pytest.raises(SystemExit) as e:
        main(["seeds", "--agent", str(junk), "--out", str(tmp_path / "s.npz")])
    msg = str(e.value)
    assert msg.startswith("fracmesh seeds:") and "not a fracmesh linear_policy file" in msg and "\n" not in msg
    assert not os.path.exists(tmp_path / "s.npz")
    with pytest.raises(SystemExit, match="bad JSON option"):
        main(["seeds", "--agent", str(junk), "--apex", "{oops", "--out", str(tmp_path / "s.npz")])
    with pytest.raises(SystemExit, match="does not exist"):
        main(["seeds", "--agent", str(tmp_path / "missing.npz"), "--out", str(tmp_path / "s.npz")])


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.npz"
    atomic.save_npz(target, {"kind": "x"}, a=np.zeros(3))
    before = target.read_bytes()
    with pytest.raises(RuntimeError):
        with atomic.atomic_path(target) as tmp:
            with open(tmp, "wb") as f:
                f.write(b"half")
            raise RuntimeError("killed")
    assert target.read_bytes() == before
    assert os.listdir(tmp_path) == ["out.npz"]


def test_seeds_mesh_analyse_chain(tmp_path):
    """The CLI chain a Snakemake rule runs, on the fixture policy, at a coarse box."""
    pol = os.path.join(os.path.dirname(__file__), "data", "hopper_ars_seed0.npz")
    seeds, mesh, out = (str(tmp_path / n) for n in ("s.npz", "m.npz", "a.json"))
    main(["seeds", "--agent", pol, "--n-initial", "2", "--drop", "3", "--keep", "1", "--out", seeds])
    profile = json.dumps({"kind": "linear", "n": 5, "low": -15, "high": 15})
    main(["mesh", "--agent", pol, "--seeds", seeds, "--profile", profile, "--box", "0.6", "--out", mesh])
    main(["analyse", "--mesh", mesh, "--out", out])
    r = json.load(open(out))
    assert r["status"] == "ok" and r["complete"] and r["n_states"] >= 1
    assert r["failure_fraction"] == 0.0 and r["never_fail"] == r["n_states"] and r["mfpt_eigen"] is None
    assert not os.path.exists(mesh + ".partial.npz")
    # each seed state's box, repeats kept (the Monte Carlo's start weights); the analysis starts from their set
    from fracmesh.cli import load_any_mesh
    from fracmesh.experiments import seed_state_boxes

    m = load_any_mesh(mesh)
    each = seed_state_boxes(m)
    assert len(each) == len(m.seeds) and ((1 <= each) & (each <= m.n_states)).all()
    assert r["seed_boxes"] == len(np.unique(each))
    # the push-set Monte Carlo runs only against a fresh one with no censored rollout (a finite truth to split)
    mc = ["montecarlo", "--push-set", "--agent", pol, "--seeds", seeds, "--profile", profile, "--rollouts", "4",
          "--cap", "3", "--out-dist", str(tmp_path / "d.npz")]
    for censored, status in ((1, "skipped"), (0, "ok")):
        atomic.write_json(tmp_path / "fresh.json", {"status": "ok", "n": 20, "censored": censored, "mean": 9.0})
        main([*mc, "--unless-censored", str(tmp_path / "fresh.json"), "--out", str(tmp_path / "p.json")])
        assert json.load(open(tmp_path / "p.json"))["status"] == status, censored
    # a second stage where hard pushes fell the rollouts early: its first rollouts are the one-stage run's
    fresh = ["montecarlo", "--agent", pol, "--seeds", seeds, "--profile", profile, "--strength", "60", "--rollouts", "4",
             "--cap", "20", "--out-dist", str(tmp_path / "d.npz")]
    main([*fresh, "--out", str(tmp_path / "one.json")])
    one = np.load(tmp_path / "d.npz")["steps"]
    main([*fresh, "--max-rollouts", "30", "--out", str(tmp_path / "two.json")])
    two, summary = np.load(tmp_path / "d.npz")["steps"], json.load(open(tmp_path / "two.json"))
    assert one.mean() < 20 and len(two) > 4 and summary["stages"] == [4, len(two) - 4] and summary["n"] == len(two)
    assert (two[:4] == one).all() and two.sum() <= 4 * 20 + two.max()


def test_every_subcommand_has_a_help_line():
    from fracmesh.cli import parser

    sub = next(a for a in parser()._actions if a.dest == "command")
    helps = {c.dest: c.help for c in sub._choices_actions}
    assert set(helps) == set(sub.choices) and all(h and len(h) > 10 for h in helps.values()), helps


def test_bad_flag_and_bad_profile_are_one_line(tmp_path, capsys):
    policy = os.path.join(os.path.dirname(__file__), "data", "hopper_ars_seed0.npz")
    base = ["mesh", "--agent", policy, "--seeds", "x.npz", "--box", "0.1", "--out", str(tmp_path / "m.npz")]
    with pytest.raises(SystemExit):
        main(base + ["--profile", "{}", "--bogus", "1"])
    err = capsys.readouterr().err.strip()
    assert "--bogus" in err and "\n" not in err
    with pytest.raises(SystemExit) as e:
        main(base + ["--profile", "{}"])
    assert str(e.value) == "fracmesh mesh: profile {}: needs kind, one of linear, random_xz"
    with pytest.raises(SystemExit, match="unknown key nn"):
        main(base + ["--profile", '{"kind": "linear", "nn": 3}'])


def test_copy_chosen_copies_the_chosen_agents_file_and_refuses_an_unknown_choice(tmp_path):
    files = []
    for name in ("a_s0", "a_s1"):
        files.append(str(tmp_path / f"{name}.bin"))
        open(files[-1], "wb").write(name.encode() * 3)
    choice = str(tmp_path / "choice.json")
    atomic.write_json(choice, {"best": "a_s1"})
    out = str(tmp_path / "best.bin")
    main(["copy-chosen", "--choice", choice, "--agents", "a_s0", "a_s1", "--files", *files, "--out", out])
    assert open(out, "rb").read() == b"a_s1a_s1a_s1"
    atomic.write_json(choice, {"best": "b_s0"})
    with pytest.raises(SystemExit, match="chose 'b_s0', which is not among --agents a_s0 a_s1"):
        main(["copy-chosen", "--choice", choice, "--agents", "a_s0", "a_s1", "--files", *files, "--out", str(tmp_path / "x")])
    assert not os.path.exists(tmp_path / "x")


def test_pooled_scale_boxes_an_agents_mesh_in_common_units(tmp_path):
    """pooled-scale over two agents, rescale-seeds, mesh: the same seed states, keyed in the pooled sigma."""
    from fracmesh import scales
    from fracmesh.mesh import Mesh
    from fracmesh.policies import LinearPolicy

    pols = [os.path.join(os.path.dirname(__file__), "data", "hopper_ars_seed0.npz"),
            os.path.join(os.path.dirname(os.path.dirname(__file__)), "reference", "agents", "ars", "fractal", "seed1", "policy.npz")]
    scale, seeds, pooled, mesh = (str(tmp_path / n) for n in ("scale.json", "s.npz", "sp.npz", "m.npz"))
    main(["pooled-scale", "--agents", "a", "b", "--policies", *pols, "--out", scale])
    ps = [LinearPolicy.load(p) for p in pols]
    np.testing.assert_allclose(scales.load(scale, 11)[1], scales.pooled(np.array([p.mu for p in ps]), np.array([p.sigma for p in ps]))[1])
    main(["seeds", "--agent", pols[0], "--n-initial", "2", "--drop", "3", "--keep", "1", "--out", seeds])
    main(["rescale-seeds", "--seeds", seeds, "--scale", scale, "--out", pooled])
    _, own = atomic.load_npz(seeds, "seeds", ("states", "sigma"))
    _, com = atomic.load_npz(pooled, "seeds", ("states", "sigma"))
    np.testing.assert_array_equal(own["states"], com["states"])
    profile = json.dumps({"kind": "linear", "n": 5, "low": -15, "high": 15})
    main(["mesh", "--agent", pols[0], "--seeds", pooled, "--profile", profile, "--box", "0.6", "--out", mesh])
    np.testing.assert_allclose(Mesh.load(mesh).scale, scales.load(scale, 11)[1])
    with pytest.raises(SystemExit, match="--agents names 1 agents for 2 --policies"):
        main(["pooled-scale", "--agents", "a", "--policies", *pols, "--out", str(tmp_path / "bad.json")])
    assert not os.path.exists(tmp_path / "bad.json")
    with pytest.raises(SystemExit, match="not a fracmesh scale file"):
        main(["rescale-seeds", "--seeds", seeds, "--scale", seeds, "--out", pooled])


def test_mesh_of_several_boxes_and_scales_equals_one_mesh_a_process(tmp_path, capsys):
    """`fracmesh mesh` with several --box, --seeds and --out (one process, a shared memo) writes the meshes
    that one process per mesh writes, simulating fewer transitions; a rerun resumes the finished ones."""
    from fracmesh.mesh import Mesh

    pol = os.path.join(os.path.dirname(__file__), "data", "hopper_ars_seed0.npz")
    scale, seeds, pooled = (str(tmp_path / n) for n in ("scale.json", "s.npz", "sp.npz"))
    main(["seeds", "--agent", pol, "--n-initial", "2", "--drop", "3", "--keep", "1", "--out", seeds])
    other = os.path.join(os.path.dirname(os.path.dirname(__file__)), "reference", "agents", "ars", "fractal", "seed1", "policy.npz")
    main(["pooled-scale", "--agents", "a", "b", "--policies", pol, other, "--out", scale])
    main(["rescale-seeds", "--seeds", seeds, "--scale", scale, "--out", pooled])
    base = ["mesh", "--agent", pol, "--profile", json.dumps({"kind": "linear", "n": 5, "low": -15, "high": 15})]
    plan = [(seeds, "0.5"), (seeds, "0.8"), (pooled, "0.8")]
    alone = []
    for i, (s, box) in enumerate(plan):
        alone.append(str(tmp_path / f"alone{i}.npz"))
        main(base + ["--seeds", s, "--box", box, "--out", alone[-1]])
    together = [str(tmp_path / f"together{i}.npz") for i in range(len(plan))]
    main(base + ["--seeds", *[s for s, _ in plan], "--box", *[b for _, b in plan], "--out", *together])
    err = capsys.readouterr().err
    for a, t in zip(alone, together):
        ma, mt = Mesh.load(a), Mesh.load(t)
        for name in ("representatives", "keys", "transitions", "seeds", "scale"):
            np.testing.assert_array_equal(getattr(mt, name), getattr(ma, name))
        assert mt.meta["fingerprint"] == ma.meta["fingerprint"] and mt.complete == ma.complete
    reused = [Mesh.load(t).meta["reused_transitions"] for t in together]
    assert reused[0] == 0 and sum(reused) > 0 and "transitions reused" in err
    steps = lambda files: sum(Mesh.load(f).meta["policy_steps"] for f in files)
    assert steps(together) < steps(alone)
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".partial.npz")]
    # a killed job's rerun: the meshes written before the kill resume from their checkpoints, simulating nothing
    for t in together[:2]:
        Mesh.load(t).save(t + ".partial.npz")
    os.remove(together[2])
    main(base + ["--seeds", seeds, "--box", "0.5", "0.8", "--out", *together[:2]])
    assert capsys.readouterr().err.count("resuming from") == 2
    with pytest.raises(SystemExit, match="give one distinct --out per --box"):
        main(base + ["--seeds", seeds, pooled, seeds, "--box", "0.5", "0.8", "--out", *together[:2]])
