"""Publishing a run (reference/) and checking a regenerated run against it; the results page."""

import os

import pytest

from fracmesh import publish, results_page


def tree(root, files):
    for rel, text in files.items():
        os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
        with open(os.path.join(root, rel), "w") as f:
            f.write(text)


def test_publish_copies_the_small_artefacts_only(tmp_path):
    src, dst = str(tmp_path / "results"), str(tmp_path / "ref")
    tree(src, {"tables/a.csv": "x\n1\n", "tables/a.md": "# A\n", "analysis/s/p/x1/box0.1.json": "{}",
               "mesh/s/p/x1/box0.1.npz": "big", "RESULTS.md": "# R\n", "seeds/s.npz": "small"})
    files = publish.publish_results(src, dst)
    assert "mesh/s/p/x1/box0.1.npz" not in files and not os.path.exists(os.path.join(dst, "mesh"))
    # the seed states too: the baselines table reads them, so a redraw on a fresh clone needs them
    assert set(files) == {"tables/a.csv", "tables/a.md", "analysis/s/p/x1/box0.1.json", "RESULTS.md", "seeds/s.npz"}
    assert publish.compare(src, dst) == []
    tree(src, {"tables/a.csv": "x\n2\n"})
    assert publish.compare(src, dst) == [f"tables/a.csv: differs from {dst}/tables/a.csv"]
    os.remove(os.path.join(src, "tables", "a.md"))
    assert f"tables/a.md: missing from {src}" in publish.compare(src, dst)
    with pytest.raises(FileNotFoundError, match="nothing to publish"):
        publish.publish_agents(src, dst)


def test_results_page_sections_and_relative_figures(tmp_path):
    tree(tmp_path, {"t/mesh_sizes.md": "# Table I: x\n\nbody one\n\n## sub\n", "t/robustness.md": "# R\n\nbody two\n",
                    "notes.md": "## Notes\n\nhand-written\n"})
    spec = {"title": "T", "config": "c.yaml", "agents": "a", "notes": str(tmp_path / "notes.md"),
            "tables": {"mesh_sizes": str(tmp_path / "t/mesh_sizes.md"), "robustness": str(tmp_path / "t/robustness.md")},
            "figures": {"robustness": str(tmp_path / "figs/robustness.png")}}
    md = results_page.render(spec, str(tmp_path))
    assert md.startswith("# T\n")
    assert "## Table I: mesh sizes across seeds and regimes\n\nbody one\n\n### sub" in md
    assert "# Table I: x" not in md and "![robustness](figs/robustness.png)" in md
    assert md.index("body one") < md.index("body two") < md.index("hand-written")
    assert "Table II" not in md  # no table, no section


def test_the_page_summary_quotes_every_tables_generated_findings_and_nothing_else(tmp_path):
    from fracmesh import findings

    tree(tmp_path, {"t/mesh_sizes.md": f"# Table I\n\nrows\n\n{findings.block('- fractal below standard at 4 of 4 boxes.')}\n",
                    "t/robustness.md": "# R\n\nhand-written remark\n"})
    spec = {"title": "T", "config": "c.yaml", "agents": "a", "figures": {},
            "tables": {"mesh_sizes": str(tmp_path / "t/mesh_sizes.md"), "robustness": str(tmp_path / "t/robustness.md")}}
    md = results_page.render(spec, str(tmp_path))
    summary = md[md.index("## Findings"):md.index("## Table I")]
    assert "**Table I: mesh sizes across seeds and regimes.**\n\n- fractal below standard at 4 of 4 boxes." in summary
    assert "hand-written remark" not in summary and "Robustness" not in summary


def test_redraw_reads_the_published_copies_and_runs_nothing_else(tmp_path):
    """From a dry-run plan: table/figure/page commands only, results/ inputs mapped to their published copies,
    outputs written to the published folder, mesh figures skipped without their mesh."""
    import json
    import shlex

    from fracmesh import redraw

    published = {"reference/analysis/a.json"}
    spec = json.dumps({"regimes": {"s": {"0": {"0.4": "results/analysis/a.json"}}}, "x": "results/analysis/missing.json"})
    plan = "\n".join([
        "fracmesh mesh --agent p.npz --out results/mesh/a.npz 2> logs/m.log",
        f"fracmesh table --which mesh_sizes --spec {shlex.quote(spec)} --out-csv results/tables/m.csv --out-md results/tables/m.md 2> l",
        f"fracmesh table --which mesh_sizes --spec {shlex.quote(spec)} --out-csv results/tables/m.csv --out-md results/tables/m.md 2> l",
        "fracmesh figure --which pca --spec '{\"mesh\": \"results/mesh/b.npz\"}' --out-png results/figures/p.png 2> l",
        # a table reading meshes (the high-resolution numbers), one of them nested, is skipped without them too
        "fracmesh table --which high_res --spec '{\"mesh\": \"results/mesh/c.npz\", \"pca\": {\"mesh\": "
        "\"results/mesh/b.npz\"}}' --out-csv results/tables/h.csv --out-md results/tables/h.md 2> l",
        "fracmesh figure --which new --spec '{}' --out-png results/figures/new.png 2> l",
        "fracmesh results-page --spec '{\"figures\": [\"results/figures/new.png\", \"results/figures/p.png\"]}' "
        "--out results/RESULTS.md --front results/report/front.rst 2> l",
        f"fracmesh summary --spec {shlex.quote(spec)} --out results/summary.md 2> l",
    ])
    cmds = redraw.redraw_commands(plan, exists=lambda p: p in published)
    assert [c[1] for c in cmds] == ["table", "figure", "results-page", "summary"]  # the mesh is not redrawn; pca has no mesh
    assert cmds[3][cmds[3].index("--out") + 1] == "reference/summary.md"
    # the summary reads the published copy alone: an unpublished file is read from there (absent), no benchmarks
    summary_plan = "fracmesh summary --spec " + shlex.quote(json.dumps({"agents": {"a": {
        "seeds": "results/seeds/a.npz", "benchmarks": ["benchmarks/rules/mesh/a.tsv"]}}})) + " --out results/summary.md 2> l"
    s_spec = json.loads(redraw.redraw_commands(summary_plan, exists=lambda p: False)[0][3])
    assert s_spec["agents"]["a"] == {"seeds": "reference/seeds/a.npz", "benchmarks": []}
    names = lambda here: [c[3] for c in redraw.redraw_commands(plan, exists=lambda p: p in published | here)  # noqa: E731
                          if c[1] not in ("results-page", "summary")]
    assert names({"results/mesh/c.npz"}) == ["mesh_sizes", "new"]  # the high_res table's pca mesh b.npz is absent
    assert names({"results/mesh/b.npz", "results/mesh/c.npz"}) == ["mesh_sizes", "pca", "high_res", "new"]
    table = cmds[0]
    s = json.loads(table[table.index("--spec") + 1])
    assert s["regimes"]["s"]["0"]["0.4"] == "reference/analysis/a.json" and s["x"] == "results/analysis/missing.json"
    assert table[table.index("--out-md") + 1] == "reference/tables/m.md"
    assert "--front" not in cmds[2]
    # the page reads a figure the redraw writes from the published folder, even where it is new there; the
    # skipped figure, never published, stays where the run would write it
    page = json.loads(cmds[2][cmds[2].index("--spec") + 1])
    assert page["figures"] == ["reference/figures/new.png", "results/figures/p.png"]
    with pytest.raises(ValueError, match="no table, figure, results-page or summary command"):
        (tmp_path / "plan.txt").write_text("fracmesh mesh --out x 2> y")
        redraw.main(str(tmp_path / "plan.txt"), "results", "reference")


def test_high_res_numbers_name_each_figures_mesh_and_measure_how_clustered_the_failures_are(tmp_path):
    """A 6-state Hopper mesh whose failures all come from two nearly equal states: the PCA line names its
    mesh, the paper's numbers stand beside ours, and the two failing states' spread is a small share."""
    import json
    import re

    import numpy as np

    from fracmesh import high_res
    from fracmesh.experiments import key_points
    from fracmesh.mesh import Mesh, box_keys

    rng = np.random.default_rng(0)
    states = rng.normal(size=(6, 12))
    states[5] = states[4] + 1e-3  # the two failing states: one spot
    center, scale = np.zeros(11), np.ones(11)
    keys = box_keys(key_points(states), center, scale, 0.01)
    # 1 -> 2 -> 3 -> 4 -> 5 -> 6 -> 1 under push 0; push 1 stays, except at 5 and 6, where it fails
    trans = np.array([[2, 1], [3, 2], [4, 3], [5, 4], [6, 0], [1, 0]], np.int32)
    mesh = Mesh(states, keys, trans, states[:1], np.zeros((2, 2)), 0.01, center, scale, 6, True, {"env": "Hopper-v5"})
    path = str(tmp_path / "m.npz")
    mesh.save(path)
    analysis = tmp_path / "a.json"
    analysis.write_text(json.dumps({"status": "ok", "n_states": 6, "box_size": 0.01, "n_disturbances": 2,
                                    "complete": True, "failure_fraction": 2 / 12, "states_for_90pct_mass": 0.5}))
    df, text = high_res.table({"mesh": path, "analysis": str(analysis), "label": "A's mesh",
                               "pca": {"mesh": path, "label": "B's mesh", "start": "seed_states"}})
    assert df.failure_states.tolist() == [2] and df.n_states.tolist() == [6] and text.startswith("# The high-res")
    assert ("- transition matrix and mass figures: A's mesh, 6 states at box 0.01, 2 pushes, complete, failing "
            "transitions 16.67 %") in text
    assert "- mass concentration: 50.0 % of the states carry 90 % of the transition mass (the paper: 20 %)" in text
    assert "- PCA figure: B's mesh, 6 states at box 0.01; the top 3 principal components carry" in text
    assert "(the paper: more than 97 %)" in text
    spread = re.search(r"; 2 states \(33 %\) carry 99 % of the failures, spread over (\d+) % of the whole mesh's", text)
    assert spread and int(spread.group(1)) < 5, text


def test_a_summary_redrawn_without_benchmark_files_says_so_instead_of_a_zero_wall_time(tmp_path):
    """The summary's wall times come from benchmark files; a published copy keeps none, so its redrawn summary
    prints no per-agent time and points to cost.md, while one benchmark file of 12.5 s is summed."""
    from fracmesh import atomic, summary

    atomic.save_npz(tmp_path / "s.npz", {"kind": "seeds", "eval_return": 1000.0, "status": "ok"})
    bench = tmp_path / "b.tsv"
    spec = {"agents": {"a": {"seeds": str(tmp_path / "s.npz"), "analyses": {}, "benchmarks": [str(bench)]}}}
    summary.main(spec, str(tmp_path / "none.md"))
    text = (tmp_path / "none.md").read_text()
    assert "wall time of this agent" not in text and "No benchmark files here" in text and "0 s" not in text
    bench.write_text("s\th:m:s\n12.5\t0:00:12\n")
    summary.main(spec, str(tmp_path / "one.md"))
    text = (tmp_path / "one.md").read_text()
    assert "seed-state and Table I mesh jobs: 12 s" in text and "mesh jobs above: 12 s" in text
    spec["agents"]["b"] = {"seeds": str(tmp_path / "absent.npz"), "analyses": {}}
    summary.main(spec, str(tmp_path / "two.md"))
    assert "## b\n\n- seed states: not in this copy" in (tmp_path / "two.md").read_text()
