"""Figures a reader trusts: legends name only what is drawn, and say what each marker means."""

import json

import matplotlib.pyplot as plt
import numpy as np

from fracmesh import figures


def write(tmp_path, name, obj):
    p = tmp_path / name
    p.write_text(json.dumps(obj))
    return str(p)


def test_robustness_has_a_panel_per_agent_with_arrows_for_what_is_not_a_value(tmp_path):
    fell = write(tmp_path, "mc.json", {"status": "ok", "mean": 12.0, "stderr": 1.0, "censored": 0, "n": 100})
    capped = write(tmp_path, "cap.json", {"status": "ok", "mean": 100.0, "stderr": 0.0, "censored": 100, "n": 100, "cap": 100})
    empty = write(tmp_path, "none.json", {"status": "no_hop: fell"})
    fails = write(tmp_path, "a.json", {"status": "ok", "complete": True, "mfpt_exact_seeds": 10.0,
                                       "mfpt_exact_ci": [8.0, 13.0], "never_fail": 0})
    safe = write(tmp_path, "b.json", {"status": "ok", "complete": True, "mfpt_exact_seeds": None,
                                      "mfpt_exact_ci": [300.0, 5000.0], "never_fail": 2})
    spec = {"agents": {"hops": {"1": {"analysis": safe, "montecarlo": capped}, "30": {"analysis": fails, "montecarlo": fell}},
                       "no_data": {"1": {"analysis": empty, "montecarlo": empty}}}}
    fig = plt.figure()
    figures.robustness(spec, fig)
    shown = [ax for ax in fig.axes if ax.axison]
    assert [ax.get_title() for ax in shown] == ["hops"]
    assert [t.get_text() for t in shown[0].texts if t.get_text()] == ["∞"]  # the censored mean's arrow has no text
    labels = shown[0].get_legend_handles_labels()[1]
    assert "Monte Carlo, censored: ≥ (arrow)" in labels and "mesh exact MFPT [95 %], own push set" in labels
    # no fall in 100 x 100 apexes: the rate is below 3.689e-4 (exact 95 %), so an MFPT above 2711 looks like never
    res = next(ln for ln in shown[0].lines if ln.get_label().startswith("Monte Carlo's resolution"))
    assert np.allclose(res.get_ydata(), [1e4 / 3.6889] * 2, rtol=1e-4) and res.get_xdata()[0] < 1 < res.get_xdata()[1]
    assert any("No gait" in t.get_text() and "no_data" in t.get_text() for t in fig.texts)
    plt.close(fig)
    # five agents on a 4-wide grid, one of them false-safe (never fails at x1 while its rollouts fall): every
    # panel has its own x label, and the false-safe panel says so
    spec = {"agents": {f"a{k}": {"1": {"analysis": safe if k == 2 else fails, "montecarlo": fell}} for k in range(5)}}
    fig = plt.figure()
    figures.robustness(spec, fig)
    shown = [ax for ax in fig.axes if ax.axison]
    assert all(ax.get_xlabel() for ax in shown)
    assert [t.get_text() for t in shown[2].texts if "FALSE" in t.get_text()] == ["∞\nFALSE-\nSAFE"]
    assert not [t for ax in shown if ax is not shown[2] for t in ax.texts if "FALSE" in t.get_text()]
    plt.close(fig)
    # the false-safe mesh on two other draws of its push set: one fails (10 apexes), one never does (counted at ∞);
    # a failing mesh on draws of 10 and 2e4 apexes: a diamond at their geometric mean with the own 10, the 2e4 at the top
    spec["agents"]["a2"]["1"]["draws"] = [fails, safe]
    far = write(tmp_path, "far.json", {"status": "ok", "complete": True, "mfpt_exact_seeds": 2e4, "mfpt_exact_ci": [1e4, 3e4],
                                       "never_fail": 0})
    spec["agents"]["a0"]["1"]["draws"] = [fails, far]
    spec["agents"]["a1"]["1"]["draws"] = [safe, fails]  # the own mesh fails, another draw's never does
    fig = plt.figure()
    figures.robustness(spec, fig)
    a0, a1, a2 = [ax for ax in fig.axes if ax.axison][:3]
    assert [t.get_text() for t in a2.texts if t.get_text()] == ["∞ 2/3\nFALSE-\nSAFE"]
    (only,) = [t for t in a1.texts if t.get_text()]  # only another draw never fails: over the crosses, not the circle
    assert only.get_text() == "∞ 1/3\nFALSE-\nSAFE" and np.isclose(only.get_position()[0], figures.DODGE["draws"])
    line = next(ln for ln in a2.lines if ln.get_label() == "mesh on another push-set draw")
    assert list(line.get_ydata()) == [10.0] and np.allclose(line.get_xdata(), [figures.DODGE["draws"]])
    crosses = next(ln for ln in a0.lines if ln.get_label() == "mesh on another push-set draw")
    assert list(crosses.get_ydata()) == [10.0, 1.5e4] and "2e+04" in [t.get_text() for t in a0.texts]
    diamond = next(c for c in a0.containers if c.get_label() == "mesh over the push-set draws [95 %]")
    assert np.allclose(diamond.lines[0].get_ydata(), [(10 * 10 * 2e4) ** (1 / 3)])
    plt.close(fig)
    # two strengths without a fall, in 100 and in 1000 rollouts of 100 apexes: each its own resolution, over its marks
    many = write(tmp_path, "many.json", {"status": "ok", "mean": 100.0, "stderr": 0.0, "censored": 1000, "n": 1000, "cap": 100})
    spec = {"agents": {"hops": {"1": {"analysis": safe, "montecarlo": capped}, "10": {"analysis": safe, "montecarlo": many}}}}
    fig = plt.figure()
    figures.robustness(spec, fig)
    dashes = [ln for ln in fig.axes[0].lines if ln.get_linestyle() == "--"]
    assert [round(ln.get_ydata()[0]) for ln in dashes] == [2711, 27109]
    assert [ln.get_xdata()[0] < s < ln.get_xdata()[1] for ln, s in zip(dashes, (1, 10))] == [True, True]
    plt.close(fig)


def test_mfpt_figure_draws_ratios_and_a_never_failing_mesh_as_an_arrow(tmp_path):
    ok = write(tmp_path, "ok.json", {"status": "ok", "complete": True, "n_states": 40, "mfpt_eigen": 10.0,
                                     "mfpt_exact_seeds": 9.0, "mfpt_exact_ci": [8.0, 10.0], "never_fail": 0})
    inf = write(tmp_path, "inf.json", {"status": "ok", "complete": True, "n_states": 4, "mfpt_eigen": None,
                                       "mfpt_exact_seeds": None, "mfpt_exact_ci": [50.0, 900.0], "never_fail": 4})
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 11.0, "stderr": 0.5, "n": 100, "censored": 0, "cap": 500})
    quiet_mc = write(tmp_path, "q.json", {"status": "ok", "mean": 100.0, "stderr": 0.0, "n": 100, "censored": 100, "cap": 100})
    case = {"agent": "a", "profile": "p", "strength": "20", "montecarlo": mc,
            "estimators": {"paper": {"0.5": ok, "1": inf}}}
    quiet = {**case, "strength": "1", "montecarlo": quiet_mc, "estimators": {"paper": {"1": inf}}}
    fig = plt.figure()
    figures.mfpt({"cases": [case, quiet]}, fig)
    assert len(fig.axes) == 1  # the case where nothing falls is a sentence, not a panel
    # the mesh at box 1 never fails while all 100 rollouts fell: FALSE-SAFE, said in the panel
    assert [t.get_text() for t in fig.axes[0].texts] == ["∞", "FALSE-SAFE: a mesh never fails (∞)\nwhile rollouts fall"]
    assert any("Nothing falls" in t.get_text() and "a x1" in t.get_text() for t in fig.texts)
    ys = [y for line in fig.axes[0].lines for y in line.get_ydata()]
    assert 9.0 / 11.0 in ys
    plt.close(fig)
    # a ratio above the axis (35x: the 25-push mesh) is an arrow at the top, labelled with its value
    high = write(tmp_path, "high.json", {"status": "ok", "complete": True, "n_states": 59, "mfpt_eigen": 380.0,
                                         "mfpt_exact_seeds": 385.0, "mfpt_exact_ci": [30.0, 900.0], "never_fail": 0})
    fig = plt.figure()
    figures.mfpt({"cases": [{**case, "estimators": {"paper": {"0.5": ok, "1": high}}}]}, fig)
    assert [t.get_text() for t in fig.axes[0].texts] == ["35x"]
    assert "within 15 % of Monte Carlo" in fig.axes[0].get_legend_handles_labels()[1]
    plt.close(fig)
    # against a censored Monte Carlo (some of 100 reached the cap: >= 60) the ratio is a bound: no 15 % band, and a
    # panel of arrows only has no (empty) legend
    bounded = write(tmp_path, "b.json", {"status": "ok", "mean": 60.0, "stderr": 2.0, "n": 100, "censored": 30, "cap": 100})
    fig = plt.figure()
    figures.mfpt({"cases": [{**case, "montecarlo": bounded}, {**case, "montecarlo": bounded, "strength": "5",
                                                              "estimators": {"paper": {"1": inf}}}]}, fig)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert texts.count("∞") == 2 and sum("FALSE-SAFE" in t for t in texts) == 2  # 70 of 100 fell: both panels
    labels = [t.get_text() for t in fig.legends[0].get_texts()]  # one legend for the figure, each entry once
    assert labels and "within 15 % of Monte Carlo" not in labels and len(labels) == len(set(labels))
    assert len(fig.legends) == 1 and all(ax.get_legend() is None for ax in fig.axes)
    plt.close(fig)
    # two estimators above the axis at one box (one never fails, one 35x): their labels sit apart, both above 1
    fig = plt.figure()
    figures.mfpt({"cases": [{**case, "estimators": {"paper": {"1": inf}, "sampled": {"1": high}}}]}, fig)
    heights = {t.get_text(): t.xyann[1] for t in fig.axes[0].texts if hasattr(t, "xyann")}  # the arrows' labels
    low, high_y = sorted(heights.values())
    assert set(heights) == {"∞", "35x"} and high_y / low >= 1.5 and low > 1.0  # apart on the log axis, above 1
    plt.close(fig)
    # against a censored Monte Carlo a ratio beyond the axis is a bound: its arrow points down from the top; none of
    # 100 rollouts fell, so a never-failing mesh there is not FALSE-SAFE
    fig = plt.figure()
    everyone = write(tmp_path, "e.json", {"status": "ok", "mean": 30.0, "stderr": 0.0, "n": 100, "censored": 100, "cap": 30})
    figures.mfpt({"cases": [{**case, "montecarlo": everyone, "estimators": {"paper": {"1": high, "0.5": inf}}}]}, fig)
    arrow = next(t for t in fig.axes[0].texts if t.get_text().startswith("≤"))
    assert arrow.get_text() == "≤ 12.8x" and arrow.xy[1] < arrow.xyann[1]  # the tip below the text: down
    assert not [t for t in fig.axes[0].texts if "FALSE" in t.get_text()]
    plt.close(fig)


def test_table_one_draws_each_seed_a_capped_mesh_as_an_arrow_and_the_papers_mean(tmp_path):
    runs = {"standard": [(120, True), (2500, False)], "fractal": [(30, True), (40, True)]}
    spec = {"env": "Hopper-v5", "boxes": [0.4, 0.3], "order": ["standard", "fractal"],
            "regimes": {r: {str(s): {b: write(tmp_path, f"{r}{s}{b}.json", {"status": "ok", "n_states": n,
                                                                           "complete": c})
                                     for b in ("0.4", "0.3")} for s, (n, c) in enumerate(v)} for r, v in runs.items()}}
    fig = plt.figure()
    figures.table_one(spec, fig)
    std, fra = fig.axes
    assert len([t for t in std.texts if t.arrow_patch is not None]) == 2  # the capped seed, at both boxes
    assert not fra.texts
    paper = [line for line in std.lines if line.get_linestyle() == "--"]
    assert len(paper) == 1 and list(paper[0].get_ydata()) == [64.9, 129.0, 289.2, 2975.2]
    geo = [line for line in fra.lines if line.get_label() == "geometric mean (ours)"][0]
    assert np.allclose(geo.get_ydata(), np.sqrt(30 * 40))
    # our arithmetic mean is drawn against the paper's (the same statistic); a mean over a capped mesh is a bound
    assert np.allclose([line for line in std.lines if line.get_label() == "mean (ours)"][0].get_ydata(), (120 + 2500) / 2)
    bound = [line for line in std.lines if line.get_label() == "mean over capped meshes: a lower bound"]
    assert len(bound) == 1 and list(bound[0].get_xdata()) == [0.4, 0.3]
    assert not [line for line in fra.lines if line.get_label() == "mean over capped meshes: a lower bound"]
    plt.close(fig)
    # ten seeds at boxes 0.4 and 0.3, three of them stopped by the cap (just past 2500) at 0.3: one arrow, "3×";
    # the geometric mean over them is marked a bound too; the seeds of 0.4 all sit on the coarse side of 0.3's
    sizes = {"0.4": [10 + k for k in range(10)], "0.3": [20 + k for k in range(7)] + [2523, 2500, 2510]}
    spec = {"env": "Hopper-v5", "boxes": [0.4, 0.3], "order": ["standard"],
            "regimes": {"standard": {str(k): {b: write(tmp_path, f"ten{k}{b}.json", {"status": "ok", "n_states": v[k],
                                                                                    "complete": v[k] < 2500})
                                              for b, v in sizes.items()} for k in range(10)}}}
    fig = plt.figure()
    figures.table_one(spec, fig)
    (ax,) = fig.axes
    assert len([t for t in ax.texts if getattr(t, "arrow_patch", None) is not None]) == 1
    assert [t.get_text() for t in ax.texts if t.get_text()] == ["3×"]
    assert [line.get_ydata()[0] for line in ax.lines if line.get_marker() == "^" and line.get_markerfacecolor() != "white"] \
        == [2500]  # at the least of the three bounds
    seed_x = {round(float(b), 1): [line.get_xdata()[0] for line in ax.lines if line.get_marker() == "o"
                                   and line.get_ydata()[0] in sizes[b]] for b in sizes}
    assert len(seed_x[0.4]) == 10 and min(seed_x[0.4]) > max(seed_x[0.3])
    hollow = [line for line in ax.lines if line.get_marker() == "^" and line.get_markerfacecolor() == "white"]
    geo = next(line for line in ax.lines if line.get_label() == "geometric mean (ours)")
    assert sorted(len(line.get_xdata()) for line in hollow) == [1, 1] and geo.get_ydata()[1] in \
        [line.get_ydata()[0] for line in hollow]
    plt.close(fig)


def test_the_chance_of_a_fall_within_the_cap_is_a_point_for_every_row_never_failing_and_censored_included(tmp_path):
    # x1: none of 100 rollouts fell within the cap of 100 and the mesh never fails (0); x30: all fell, the mesh
    # gives 0.9 on its own push set and 0.5 on another draw; an incomplete mesh has no point
    none = write(tmp_path, "none.json", {"status": "ok", "mean": 100.0, "stderr": 0.0, "censored": 100, "n": 100, "cap": 100})
    fell = write(tmp_path, "fell.json", {"status": "ok", "mean": 12.0, "stderr": 1.0, "censored": 0, "n": 100, "cap": 100})
    fw = lambda p: {"status": "ok", "complete": True, "fall_within": {"apexes": [10, 100], "p": [p / 2, p]}}  # noqa: E731
    spec = {"agents": {"hops": {"1": {"analysis": write(tmp_path, "a1.json", fw(0.0)), "montecarlo": none},
                                "30": {"analysis": write(tmp_path, "a30.json", fw(0.9)), "montecarlo": fell,
                                       "draws": [write(tmp_path, "d.json", fw(0.5))]},
                                "40": {"analysis": write(tmp_path, "inc.json", {**fw(0.7), "complete": False}),
                                       "montecarlo": fell}},
                       "no_data": {"1": {"analysis": write(tmp_path, "e.json", {"status": "no_hop: fell"}),
                                         "montecarlo": write(tmp_path, "en.json", {"status": "no_hop: fell"})}}}}
    fig = plt.figure()
    figures.fall_within(spec, fig)
    shown = [ax for ax in fig.axes if ax.axison]
    assert [ax.get_title() for ax in shown] == ["hops"] and shown[0].get_ylabel() == "P(fall within k apexes)"
    lines = {ln.get_label(): ln for ln in shown[0].lines if not ln.get_label().startswith("_")}
    assert list(lines["mesh, own push set"].get_ydata()) == [0.0, 0.9]  # x40's incomplete mesh: no point
    assert list(lines["mesh on another push-set draw"].get_ydata()) == [0.5]
    mc = shown[0].containers[0]  # the Monte Carlo error bars: 0 of 100 fell at x1, all at x30 and x40
    assert list(mc.lines[0].get_ydata()) == [0.0, 1.0, 1.0]
    assert not [t for t in shown[0].texts if "FALSE" in t.get_text()]  # x1's never-failing mesh: no rollout fell
    # each strength's k under its tick (no survival counts: the cap)
    assert [t.get_text() for t in shown[0].get_xticklabels()] == ["1\n100", "30\n100", "40\n100"]
    assert shown[0].get_xlabel().endswith("under it: k (apexes)")
    plt.close(fig)
    # two agents whose rollouts last differently long: each panel's ticks name its own k
    short = write(tmp_path, "short.json", {"status": "ok", "mean": 12.0, "stderr": 1.0, "censored": 0, "n": 100, "cap": 100,
                                           "falls_within": {"apexes": [10, 100], "falls": [40, 100]}})
    spec["agents"]["fast"] = {"30": {"analysis": write(tmp_path, "f30.json", fw(0.9)), "montecarlo": short}}
    fig = plt.figure()
    figures.fall_within(spec, fig)
    shown = [ax for ax in fig.axes if ax.axison]
    assert [t.get_text() for t in shown[1].get_xticklabels()] == ["30\n10"]
    assert [t.get_text() for t in shown[0].get_xticklabels()][0] == "1\n100"
    assert any("No gait" in t.get_text() and "no_data" in t.get_text() for t in fig.texts)
    plt.close(fig)


def test_survival_draws_the_rollouts_share_fallen_and_each_estimators_chain_against_apexes(tmp_path):
    # 100 rollouts capped at 100: 40 fell within 10, 70 within 20, 95 within 50, 99 within 100; the paper mesh at
    # two boxes and the sampled one at one; a second case's Monte Carlo predates the survival counts
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 15.0, "stderr": 1.0, "n": 100, "censored": 1, "cap": 100,
                                     "falls_within": {"apexes": [10, 20, 50, 100], "falls": [40, 70, 95, 99]}})
    old = write(tmp_path, "old.json", {"status": "ok", "mean": 15.0, "stderr": 1.0, "n": 100, "censored": 1, "cap": 100})
    fw = lambda ps: {"status": "ok", "complete": True, "fall_within": {"apexes": [10, 20, 50, 100, 200], "p": ps}}  # noqa: E731
    est = {"paper": {"0.9": write(tmp_path, "p9.json", fw([0.5, 0.8, 0.99, 1.0, 1.0])),
                     "0.7": write(tmp_path, "p7.json", fw([0.45, 0.75, 0.97, 1.0, 1.0]))},
           "sampled": {"0.9": write(tmp_path, "s9.json", fw([0.38, 0.69, 0.95, 0.99, 1.0]))}}
    quiet = write(tmp_path, "quiet.json", {"status": "ok", "mean": 100.0, "stderr": 0.0, "n": 100, "censored": 100, "cap": 100})
    spec = {"cases": [{"agent": "a", "strength": "30", "profile": "random100", "montecarlo": mc, "estimators": est},
                      {"agent": "b", "strength": "1", "profile": "random100", "montecarlo": old, "estimators": est},
                      {"agent": "c", "strength": "1", "profile": "random100", "montecarlo": quiet, "estimators": est}]}
    fig = plt.figure()
    figures.survival(spec, fig)
    shown = [ax for ax in fig.axes if ax.axison]
    # the panel's numbers in its title: which line style is which box, the band's half-width, the rate
    assert [ax.get_title() for ax in shown] == ["a x30 (MC: 100, cap 100)\nbox 0.9 solid dots, 0.7 dashed open squares; band ±0.14; rate 0.066/apex"]
    bars = shown[0].containers[0]
    assert np.allclose(bars.lines[0].get_ydata(), [0.4, 0.7, 0.95, 0.99])
    chains = [ln for ln in shown[0].lines if len(ln.get_xdata()) and ln.get_color() not in ("0.5", "k") and ln.get_marker() in figures.BOX_MARKERS]
    paper, sampled = (figures.estimator_colours(["paper", "sampled"])[e] for e in ("paper", "sampled"))
    style = {(ln.get_color(), ln.get_linestyle()): list(ln.get_xdata()) for ln in chains}
    assert set(style) == {(paper, "-"), (paper, "--"), (sampled, "-")}  # box 0.9 solid for both estimators
    assert style[(paper, "-")] == [10, 20, 50, 100]  # not beyond the rollouts' cap
    # one legend under the panels, none in a panel (it covered the curves)
    assert shown[0].get_legend() is None and len(fig.legends) == 1
    assert [t.get_text() for t in fig.legends[0].get_texts()] == [
        "the rollouts' simultaneous 95 % band (± in the title)", "constant rate of the rollouts' falls (in the title)",
        "paper's chain", "sampled's chain", "Monte Carlo, share fallen [95 %]"]
    assert [t.get_text() for t in fig.texts] == [
        "No rollout fell within its cap in: c x1. No survival counts in the Monte Carlo of: b x1."]
    plt.close(fig)
    # a case with the sampled map alone draws it in the colour it has beside the paper's elsewhere
    spec["cases"].append({"agent": "d", "strength": "20", "profile": "random100", "montecarlo": mc,
                          "estimators": {"sampled": est["sampled"]}})
    fig = plt.figure()
    figures.survival(spec, fig)
    a, d = [ax for ax in fig.axes if ax.axison]
    colour = lambda ax: next(ln.get_color() for ln in ax.lines if ln.get_label() == "sampled's chain")  # noqa: E731
    assert colour(a) == colour(d) and d.get_ylabel() == ""  # one y label per row, on its first panel
    plt.close(fig)


def test_the_fall_within_figure_marks_a_mesh_that_never_fails_where_rollouts_fall(tmp_path):
    fell = write(tmp_path, "fell.json", {"status": "ok", "mean": 98.0, "stderr": 1.0, "censored": 98, "n": 100, "cap": 100})
    never = write(tmp_path, "never.json", {"status": "ok", "complete": True, "never_fail": 3, "mfpt_exact_seeds": None,
                                           "fall_within": {"apexes": [100], "p": [0.0]}})
    fig = plt.figure()
    figures.fall_within({"agents": {"a": {"10": {"analysis": never, "montecarlo": fell}}}}, fig)
    ax = next(ax for ax in fig.axes if ax.axison)
    assert [t.get_text() for t in ax.texts if "FALSE" in t.get_text()] == ["FALSE-\nSAFE"]
    plt.close(fig)
    # its rollouts fell only after k = 50 (none within it): still FALSE-SAFE, as the table's verdict says
    late = write(tmp_path, "late.json", {"status": "ok", "mean": 99.3, "stderr": 0.5, "censored": 98, "n": 100, "cap": 100,
                                         "falls_within": {"apexes": [10, 50, 100], "falls": [0, 0, 2]}})
    fig = plt.figure()
    figures.fall_within({"agents": {"a": {"5": {"analysis": never, "montecarlo": late}}}}, fig)
    ax = next(ax for ax in fig.axes if ax.axison)
    assert [t.get_text() for t in ax.texts if "FALSE" in t.get_text()] == ["FALSE-\nSAFE"]
    plt.close(fig)
    # the own mesh fails, another draw's never does: that draw's cross is marked, as the table's "FALSE-SAFE on 1 of 2"
    fails = write(tmp_path, "fails.json", {"status": "ok", "complete": True, "never_fail": 0, "mfpt_exact_seeds": 40.0,
                                           "fall_within": {"apexes": [100], "p": [0.9]}})
    fig = plt.figure()
    figures.fall_within({"agents": {"a": {"10": {"analysis": fails, "montecarlo": fell, "draws": [never, fails, never]}}}}, fig)
    ax = next(ax for ax in fig.axes if ax.axison)
    assert [t.get_text() for t in ax.texts if "FALSE" in t.get_text()] == ["FALSE-\nSAFE\n2/3 draws"]  # one mark
    plt.close(fig)


def test_the_sweep_figures_draw_another_estimators_mesh_beside_the_papers_in_its_fixed_colour(tmp_path):
    # x10: the paper mesh never fails, the sampled one gives 20 [15, 28] apexes and P(fall within 10) 0.4 while
    # 45 of 100 rollouts fell within 10; x30: the sampled mesh never fails where every rollout falls (FALSE-SAFE)
    mc10 = write(tmp_path, "m10.json", {"status": "ok", "mean": 18.0, "stderr": 1.8, "censored": 0, "n": 100, "cap": 100,
                                        "falls_within": {"apexes": [10, 100], "falls": [45, 100]}})
    mc30 = write(tmp_path, "m30.json", {"status": "ok", "mean": 5.0, "stderr": 0.5, "censored": 0, "n": 100, "cap": 100,
                                        "falls_within": {"apexes": [10, 100], "falls": [90, 100]}})
    never = {"status": "ok", "complete": True, "mfpt_exact_seeds": None, "mfpt_exact_ci": [300.0, 5000.0], "never_fail": 2,
             "fall_within": {"apexes": [10, 100], "p": [0.0, 0.0]}}
    fails = {"status": "ok", "complete": True, "mfpt_exact_seeds": 20.0, "mfpt_exact_ci": [15.0, 28.0], "never_fail": 0,
             "fall_within": {"apexes": [10, 100], "p": [0.4, 0.99]}}
    spec = {"agents": {"a": {
        "10": {"analysis": write(tmp_path, "p10.json", never), "montecarlo": mc10,
               "estimates": {"sampled": write(tmp_path, "s10.json", fails)}},
        "30": {"analysis": write(tmp_path, "p30.json", fails), "montecarlo": mc30,
               "estimates": {"sampled": write(tmp_path, "s30.json", never)}}}}}
    fig = plt.figure()
    figures.robustness(spec, fig)
    ax = next(ax for ax in fig.axes if ax.axison)
    bars = next(c for c in ax.containers if c.get_label() == "sampled mesh exact MFPT [95 %]")
    assert np.allclose(bars.lines[0].get_xdata(), [10 * figures.DODGE["other"]]) and list(bars.lines[0].get_ydata()) == [20.0]
    assert bars.lines[0].get_color() == "C4"
    assert [t.get_position()[0] for t in ax.texts if "FALSE" in t.get_text()] == [10.0 * figures.DODGE["own"]]  # paper's
    sampled_inf = [t for t in ax.texts if t.get_text() == "∞"]  # the sampled one's, low in the strip, red: false-safe
    assert [(t.get_position()[0], t.get_color()) for t in sampled_inf] == [(30.0 * figures.DODGE["other"], "red")]
    plt.close(fig)
    fig = plt.figure()
    figures.fall_within(spec, fig)
    ax = next(ax for ax in fig.axes if ax.axison)
    tri = next(ln for ln in ax.lines if ln.get_label() == "sampled mesh")
    assert list(tri.get_ydata()) == [0.4, 0.0] and tri.get_color() == "C4"
    assert len([t for t in ax.texts if "FALSE" in t.get_text()]) == 2  # the paper's at x10, the sampled one's at x30
    plt.close(fig)


def test_each_estimator_keeps_its_colour_in_every_figure():
    assert figures.estimator_colours(["paper", "sampled", "paper, 4 draws"]) == {
        "paper": "C0", "sampled": "C4", "paper, 4 draws": "C1"}
    assert figures.estimator_colours(["sampled"]) == {"sampled": "C4"}
    assert figures.estimator_colours(["paper random100", "paper random25"]) == {"paper random100": "C0", "paper random25": "C1"}
    # the bare name keeps the estimator's colour wherever it comes in the list (the convergence figure's order)
    assert figures.estimator_colours(["paper random100", "paper random25", "sampled", "paper"]) == {
        "paper random100": "C1", "paper random25": "C5", "sampled": "C4", "paper": "C0"}


def test_the_mesh_size_figure_draws_each_agents_fit_with_the_slope_table_two_reports(tmp_path):
    # meshes of exactly 10 (1/d)^2 states at four boxes, and a single-state mesh at the coarsest (the floor, left out
    # of Table II's fit): the dashed line's slope is 2, drawn over the four fitted boxes, finer boxes to the right
    from fracmesh.tables import reachable_dimension

    boxes = [0.4, 0.2, 0.1, 0.05, 0.8]
    analyses = {str(b): write(tmp_path, f"{b}.json", {"status": "ok", "complete": True,
                                                     "n_states": 1 if b == 0.8 else round(10 / b**2)}) for b in boxes}
    fig, ax = plt.subplots()
    figures.mesh_sizes({"agents": {"a": analyses}}, ax)
    fit = next(ln for ln in ax.lines if ln.get_linestyle() == "--")
    d = reachable_dimension(analyses)[0]
    assert abs(d - 2) < 0.01 and fit.get_label() == f"a: slope D = {d:.2f} ± 0.00 (4 meshes)"
    assert sorted(fit.get_xdata()) == [0.05, 0.4]
    assert np.allclose(fit.get_ydata(), [10 / b**2 for b in fit.get_xdata()], rtol=0.02)  # through the meshes
    assert ax.xaxis_inverted() and [t.get_text() for t in ax.get_xticklabels()] == ["0.05", "0.1", "0.2", "0.4", "0.8"]
    plt.close(fig)


def test_the_same_figure_drawn_twice_has_the_same_bytes(tmp_path):
    # a redraw that changes nothing must leave reference/figures unchanged in git: no creation date in the PDF
    analyses = {str(b): write(tmp_path, f"{b}.json", {"status": "ok", "complete": True, "n_states": round(10 / b**2)})
                for b in (0.4, 0.2, 0.1)}
    outs = []
    for k in range(2):
        png, pdf = tmp_path / f"f{k}.png", tmp_path / f"f{k}.pdf"
        figures.main("mesh_sizes", {"agents": {"a": analyses}}, str(png), str(pdf))
        outs.append((png.read_bytes(), pdf.read_bytes()))
    assert outs[0] == outs[1] and b"CreationDate" not in outs[0][1]


def test_the_transition_matrix_marks_the_failure_column_and_counts_the_states_that_reach_it(tmp_path):
    from fracmesh.experiments import key_points
    from fracmesh.mesh import Mesh, box_keys

    # three states: 1 fails under one push of two, 2 under both, 3 never (it goes to 1 and to itself)
    states = np.random.default_rng(0).normal(size=(3, 12))
    keys = box_keys(key_points(states), np.zeros(11), np.ones(11), 0.01)
    trans = np.array([[0, 1], [0, 0], [1, 3]], np.int32)
    Mesh(states, keys, trans, states[:1], np.zeros((2, 2)), 0.01, np.zeros(11), np.ones(11), 3, True,
         {"env": "Hopper-v5"}).save(tmp_path / "m.npz")
    fig = plt.figure()
    figures.transition_matrix({"panels": [{"mesh": str(tmp_path / "m.npz"), "label": "toy"}] * 2}, fig)
    assert len(fig.axes) == 2
    ax = fig.axes[0]
    assert ax.get_title().startswith("toy\nT: 3 states; 2 of them fail with some push")
    red = next(ln for ln in ax.lines if ln.get_color() == "red")
    assert list(red.get_xdata()) == [0, 0, 0] and sorted(red.get_ydata()) == [0, 1, 2]  # the absorbing row 0 too
    # the shading is column 0 alone (a wider band put other states' dots inside it)
    band = [p for p in ax.patches if p.get_facecolor()[0] == 1.0 and p.get_facecolor()[1] == 0.0]
    assert len(band) == 1 and band[0].get_x() == -0.5 and band[0].get_width() == 1.0
    assert red.get_markersize() >= 3
    plt.close(fig)
