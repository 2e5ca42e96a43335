"""The report tables: Markdown rendering, Table I statistics, failure onset, MFPT validation."""

import re
import json

import numpy as np
import pandas as pd
import pytest

from fracmesh import tables


def test_markdown_cells():
    df = pd.DataFrame({"agent": ["a", "b"], "complete": [True, False], "n_states": [12.0, 7.0],
                       "mfpt": [133.14, np.nan], "flag": [np.bool_(True), None]})
    md = tables._markdown(df, "T", "note")
    lines = md.splitlines()
    assert lines[2] == "| agent | complete | n_states | mfpt | flag |"
    assert lines[4:6] == ["| a | yes | 12 | 133.1 | yes |", "| b | no | 7 | n/a | n/a |"]
    lam = tables._markdown(pd.DataFrame({"lambda2": [0.99961, 0.5]}), "L")
    assert lam.splitlines()[4:6] == ["| 0.9996 |", "| 0.5000 |"]
    assert md.startswith("# T\n") and md.rstrip().endswith("note")


def write(tmp_path, name, obj):
    import json

    p = tmp_path / name
    p.write_text(json.dumps(obj))
    return str(p)


def analysis(n, complete=True, status="ok", **kw):
    return {"n_states": n, "complete": complete, "status": status, **kw}


def test_table_one_per_seed_values_std_and_p_values(tmp_path):
    sizes = {"standard": [100, 120, 140], "fractal": [10, 20, 30], "standard_noise": [90, 95, 99],
             "fractal_noise": [5, 6, 7]}
    spec = {"boxes": [0.4], "regimes": {r: {str(s): {"0.4": write(tmp_path, f"{r}{s}.json", analysis(v))}
                                            for s, v in enumerate(vals)} for r, vals in sizes.items()}}
    df, md = tables.mesh_sizes(spec)
    std = df[df.regime == "standard"].iloc[0]
    assert std["mean"] == 120 and std["std"] == pytest.approx(20.0)  # sample std (n - 1)
    assert std["per_seed"] == "s0=100 s1=120 s2=140" and std["seeds"] == 3
    # paired (fine-tuned from the same seed): Wilcoxon, 3 pairs of one sign -> exact p = 2 / 2^3
    assert std["p_standard_vs_fractal"] == pytest.approx(0.25) and std["p_standard_vs_standard_noise"] == pytest.approx(0.1)
    # Holm over the table's 4 tests (0.1, 0.1, 0.25, 0.25): 0.4, 0.4, 0.5, 0.5
    assert std["p_standard_vs_fractal_holm"] == pytest.approx(0.5)
    assert std["p_standard_vs_standard_noise_holm"] == pytest.approx(0.4)
    assert np.isnan(df[df.regime == "fractal"].iloc[0]["p_standard_vs_standard_noise"])  # not in that test
    assert "| standard vs fractal | Wilcoxon (paired) | 0.25 / 0.5 |" in md
    assert "| standard | 0.4 | 100 | 120 | 140 |" in md
    assert "| standard | 3 | 120.0 ± 20.0 (64.9); geo 119 [78.2, 181] |" in md
    # a capped mesh (a lower bound) makes both means lower bounds, shown without a spread
    spec["regimes"]["standard"]["2"]["0.4"] = write(tmp_path, "capped.json", analysis(140, complete=False))
    md = tables.mesh_sizes(spec)[1]
    assert "| standard | 3 | ≥ 120.0 (64.9); geo ≥ 119 [1 of 3 capped] |" in md
    # per seed it is marked a bound, and the tests it enters say so (its order against 30 and 99 is known)
    assert "| standard | 0.4 | 100 | 120 | ≥ 140 |" in md
    assert "| standard vs fractal | Wilcoxon (paired) | 0.25 / 0.5 ‡ |" in md
    assert "| standard vs standard noise | Mann-Whitney | 0.1 / 0.4 ‡ |" in md
    # a bound below its pair's size leaves that pair's order unknown: a tie, so 2 known pairs of 3 (p = 0.5; as
    # if 140 were the size, the pair's -860 the largest rank, p would be 1)
    spec["regimes"]["fractal"]["2"]["0.4"] = write(tmp_path, "big.json", analysis(1000))
    assert "| standard vs fractal | Wilcoxon (paired) | 0.5 / " in tables.mesh_sizes(spec)[1]
    assert std["geo_mean"] == pytest.approx((100 * 120 * 140) ** (1 / 3))
    # its interval: the t interval of the logs (4.605, 4.787, 4.942: mean 4.778, s 0.1684, t(0.975, 2) = 4.303), so
    # exp(4.778 -+ 4.303 x 0.1684 / sqrt 3) reaches beyond the three sizes, as a bootstrap of them cannot
    assert (std["geo_lo"], std["geo_hi"]) == (pytest.approx(78.23, abs=0.01), pytest.approx(180.6, abs=0.1))
    # the findings are the table's: fractal below standard, standard noise below standard, nothing survives Holm
    assert "- standard vs fractal: fractal's geometric mean is below standard's at 1 of 1 boxes." in md
    assert "- fractal vs fractal noise: fractal noise's geometric mean is below fractal's at 1 of 1 boxes." in md
    assert "the smallest p is 0.1 (standard vs standard noise, box 0.4; 0.4 after Holm); 0 of 4 tests" in md
    # 3 pairs all one way: p = 0.25 is the floor of 3 pairs, said so
    assert ("- standard vs fractal: every seed's pair differs in the same direction at box 0.4, the smallest p that "
            "3 pairs allow (0.25): no paired test of 3 seeds can pass 0.05.") in md


def test_table_one_shows_each_seeds_return_and_how_it_goes_with_mesh_size(tmp_path):
    sizes = {"standard": [100, 120, 140], "fractal": [10, 20, 30]}
    last = {"standard": [3000, 2000, 1000], "fractal": [3500, 3400, 3300]}  # smaller mesh, higher return: rho = -1
    spec = {"boxes": [0.4], "regimes": {r: {str(s): {"0.4": write(tmp_path, f"{r}{s}.json", analysis(v))}
                                            for s, v in enumerate(vals)} for r, vals in sizes.items()}}
    spec["returns"] = {r: {} for r in sizes}
    for r, vals in last.items():
        for s, v in enumerate(vals):
            p = tmp_path / f"{r}{s}.csv"
            p.write_text(f"epoch,eval_return\n1,5\n2,{v}\n")  # the last epoch's evaluation counts
            spec["returns"][r][str(s)] = str(p)
    md = tables.mesh_sizes(spec)[1]
    assert "| standard | return | 3000 | 2000 | 1000 |" in md and "| fractal | return | 3500 | 3400 | 3300 |" in md
    assert ("- Evaluation return against mesh size at box 0.4 over the 6 agents: Spearman rho = -1.00 (p = 0.0028): "
            "smaller meshes go with higher returns (agents of one seed") in md
    # exact permutation p: 2 of 6! pairings over the 6 agents, 2 of 3! within a regime of 3
    assert "; within each regime: rho = standard -1.00 (p = 0.33), fractal -1.00 (p = 0.33) (exact permutation p)." in md
    # each best agent's margin over the runner-up: standard s0's 100 states against s1's 120, fractal's 10 against 20
    assert ("rank by return (1: highest): standard s0 (100 states, the next s1 120: ×1.20; return 3000, 1 of 3); "
            "fractal s0 (10 states, the next s1 20: ×2.00; return 3500, 1 of 3).") in md
    # the smallest fractal mesh on the lowest-return seed, and no relation over the 6 agents
    spec["returns"]["fractal"]["0"] = str(tmp_path / "low.csv")
    (tmp_path / "low.csv").write_text("epoch,eval_return\n1,900\n")
    md = tables.mesh_sizes(spec)[1]
    assert "fractal s0 (10 states, the next s1 20: ×2.00; return 900, 3 of 3)" in md and "no monotone relation detected at 0.05 (" in md
    assert "within each regime: rho = standard -1.00 (p = 0.33), fractal 0.50 (p = 1)" in md


def test_table_one_findings_name_the_boxes_where_an_ordering_fails_and_the_papers_side(tmp_path):
    sizes = {"standard": {"0.4": [60, 70], "0.3": [100, 140]}, "fractal": {"0.4": [80, 90], "0.3": [20, 30]}}
    spec = {"env": "Hopper-v5", "boxes": [0.4, 0.3], "order": ["standard", "fractal"],
            "regimes": {r: {str(s): {b: write(tmp_path, f"{r}{s}{b}.json", analysis(v[s])) for b, v in per.items()}
                            for s in range(2)} for r, per in sizes.items()}}
    _, md = tables.mesh_sizes(spec)
    assert "fractal's geometric mean is below standard's at 1 of 2 boxes (not at 0.4)." in md
    # the paper's standard means are 64.9 (0.4) and 129 (0.3): ours 65 and 120
    # 65 +- 12.7 x 7.07 / sqrt 2 and 120 +- 12.7 x 28.3 / sqrt 2 (two seeds: t(0.975, 1) = 12.7) both cover the paper's
    assert ("- standard against the paper's means: ours below at boxes 0.3; at or above at 0.4; the paper's mean lies "
            "outside our mean's 95 % t interval at none of 2 boxes.") in md
    # 120 - 12.7 x 28.3 / sqrt 2 < 0 at 0.3 (65 - 63.5 > 0 at 0.4): that interval is named as reaching below 0
    assert ("  - standard: that interval (mean ± t s / √n, not in the table) reaches below 0 at 0.3: a symmetric "
            "interval on sizes this skewed is an order, not a test.") in md
    assert "its meshes built with pushes along z" in md
    # 30 and 31 at 0.4: 30.5 +- 6.4 lies below 64.9
    low = {**spec, "regimes": {**spec["regimes"], "standard": {s: {**spec["regimes"]["standard"][s], "0.4": write(
        tmp_path, f"low{s}.json", analysis(30 + int(s)))} for s in ("0", "1")}}}
    assert ("ours below at boxes 0.4, 0.3; at or above at none; the paper's mean lies outside our mean's 95 % t interval "
            "at 0.4 of 2 boxes.") in tables.mesh_sizes(low)[1]
    # a capped standard mesh at 0.3: its mean (120) is a lower bound below the paper's 129, so undetermined there,
    # and fractal's smaller mean is unaffected; capped fractal meshes make fractal's lower mean a bound only
    spec["regimes"]["standard"]["1"]["0.3"] = write(tmp_path, "capped.json", analysis(140, complete=False))
    md = tables.mesh_sizes(spec)[1]
    assert ("- standard against the paper's means: ours below at boxes none; at or above at 0.4; undetermined at 0.3 "
            "(our mean there counts capped meshes, a lower bound below the paper's); the paper's mean lies outside our "
            "mean's 95 % t interval at none (none at 0.3, where some meshes are capped).") in md
    assert "below standard's at 1 of 2 boxes (not at 0.4)." in md
    spec["regimes"]["fractal"]["0"]["0.3"] = write(tmp_path, "capped2.json", analysis(20, complete=False))
    assert ("at 1 of 2 boxes (not at 0.4); at 0.3 the smaller one counts capped meshes, so that order is a bound only."
            in tables.mesh_sizes(spec)[1])


@pytest.mark.parametrize("env, paper", [("Hopper-v5", 64.9), ("Walker2d-v5", None)])
def test_the_papers_values_stand_beside_the_hoppers_only(tmp_path, env, paper):
    spec = {"env": env, "boxes": [0.4], "regimes": {"standard": {"0": {"0.4": write(tmp_path, "s.json", analysis(50))}}}}
    df, md = tables.mesh_sizes(spec)
    assert (df.paper.iloc[0] == paper) if paper else pd.isna(df.paper.iloc[0])
    assert ("(64.9)" in md) == bool(paper)


def test_failure_onset_per_agent():
    df = pd.DataFrame({"agent": ["a"] * 3 + ["b"] * 2, "strength": [1.0, 10.0, 30.0, 1.0, 10.0],
                       "n_states": [2.0, 5.0, 9.0, 3.0, 4.0],
                       "failure_fraction": [0.0, 0.0, 0.2, 0.0, 0.0], "mc_mean": [50.0, 50.0, 20.0, 50.0, 50.0],
                       "mc_n": [10] * 5, "mc_censored": [10, 9, 0, 10, 10]})
    onset = tables.failure_onset(df).set_index("agent")
    assert onset.loc["a", "mesh_fails_from"] == 30 and onset.loc["a", "rollouts_fall_from"] == 10
    assert pd.isna(onset.loc["b", "mesh_fails_from"]) and pd.isna(onset.loc["b", "rollouts_fall_from"])
    assert onset.loc["a", "mesh states"] == "x1: 2, x10: 5, x30: 9"
    # never-failing meshes under SMALL_MESH states are named: a at x1 and x10 (its x30 mesh fails), b at both
    assert tables.small_mesh_findings(df) == [
        "- Never-failing meshes of fewer than 20 states: a at x1, x10 (2–5 states); b at x1, x10 (3–4 states). A mesh "
        "that small says the box is coarse beside the gait's spread, not that the gait is safe: mesh_fails_from is where "
        "this box first resolves a failure, not a robustness threshold; read the rollouts' columns for that."]
    assert tables.small_mesh_findings(df.assign(n_states=df.n_states * 10)) == []
    # a mesh with no failure share (no analysis) or no states is not a never-failing mesh
    assert tables.small_mesh_findings(df.assign(failure_fraction=np.nan)) == []
    assert tables.small_mesh_findings(df.assign(n_states=0.0)) == []


def _case(tmp_path, mc, per_box, estimator="paper"):
    return {"agent": "a", "profile": "p", "strength": "30", "montecarlo": mc,
            "estimators": {estimator: {box: write(tmp_path, f"{estimator}{box}.json", r) for box, r in per_box.items()}},
            "montecarlo_pushset": {"p": mc}}


def test_a_censored_monte_carlo_cell_gives_its_bound_and_the_constant_rate_reading():
    from fracmesh.mfpt_tables import mc_text

    # no fall in 1000 x 100 apexes: the rate is below 3.689 / 1e5 (95 %, exact Poisson), so >= 2.71e4 if constant
    assert mc_text({"status": "ok", "n": 1000, "censored": 1000, "mean": 100.0, "cap": 100}) == (
        "≥ 100 (1000/1000 censored at 100; no fall in 1e+05 apexes: ≥ 2.71e+04 at a constant rate)")
    # 86 falls in 4380 apexes: 4380 / 86 = 50.9 apexes a fall
    assert mc_text({"status": "ok", "n": 100, "censored": 14, "mean": 43.8, "cap": 100}) == (
        "≥ 43.8 (14/100 censored at 100; exp. fit 50.9 [41.2, 63.7])")
    assert mc_text({"status": "ok", "n": 100, "censored": 0, "mean": 8.9, "stderr": 0.7, "cap": 100}) == "8.9 ± 0.7"


def test_a_point_above_its_own_posterior_interval_is_flagged(tmp_path):
    from fracmesh import mfpt_tables

    # the best fractal noise agent's 25-push mesh at x30: 1.91e3 against its posterior [34.2, 1.62e3]
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 54.4, "stderr": 1.7, "n": 1000, "censored": 0, "cap": 500})
    per_box = {"0.9": analysis(114, mfpt_exact_seeds=1910.0, mfpt_exact_ci=[34.2, 1620.0], never_fail=0)}
    md = mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})[1]
    # and how far it is: 1910 / 54.4 = 35x Monte Carlo, the interval's ends 1620 / 34.2 = 47x apart
    assert "| 35x MC, interval 47x wide, point above its interval |" in md
    per_box["0.9"] = analysis(114, mfpt_exact_seeds=60.0, mfpt_exact_ci=[34.2, 1620.0], never_fail=0)
    assert "point above its interval |" not in mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})[1]


def test_the_mfpt_table_gives_the_chains_mean_stopped_at_the_cap_where_its_analyses_hold_it(tmp_path):
    from fracmesh import mfpt_tables

    # 1000 rollouts at cap 500, 40 censored: mean 180 +- 6 bounds the MFPT below, E[min(T, 500)] exactly
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 180.0, "stderr": 6.0, "n": 1000, "censored": 40, "cap": 500})
    per_box = {"0.9": analysis(10, mfpt_exact_seeds=260.0, mfpt_exact_ci=[200.0, 330.0], never_fail=0,
                               restricted_mean={"apexes": [100, 500], "mean": [80.0, 198.0]}),
               "0.7": analysis(30, mfpt_exact_seeds=240.0, mfpt_exact_ci=[200.0, 300.0], never_fail=0)}
    df, md = mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})
    assert df.restricted_mesh.tolist()[0] == 198.0 and np.isnan(df.restricted_mesh.tolist()[1])
    assert "| 1.10 (500: mesh 198, MC 180 ± 6) | - |" in md and "(500) | n/a | convergence unresolved |" in md
    assert mfpt_tables.RESTRICTED_NOTE in md
    # and says so: 960 of 1000 fell, 198 lies above 180 + 2 x 6 (optimistic); its chain starts its two seed boxes once,
    # which hold 2 and 1 seed states
    assert ("E[min(T, cap)], the mesh's chain against the rollouts' mean, which is it (a censored rollout counts the "
            "cap): 1 row, 1 of them with censored rollouts, none left out for censoring; not counted: 1 row with a Monte "
            "Carlo but no such chain value (an incomplete mesh, or an analysis written before it was kept), so these rows "
            "are not the whole table. Where 10 or more rollouts fell "
            "and they last 2 apexes or more (1 row) it lies above the mean + 2 SE (optimistic) in 1, below the mean - 2 "
            "SE in 0, within them in 0; mesh ÷ MC: paper a x30 box 0.9 1.10.") in md
    within = {"0.9": {**per_box["0.9"], "restricted_mean": {"apexes": [100, 500], "mean": [80.0, 185.0]}}}
    assert ("in 0, below the mean - 2 SE in 0, within them in 1; mesh ÷ MC: paper a x30 box 0.9 1.03."
            in mfpt_tables.validation({"cases": [_case(tmp_path, mc, within)]})[1])
    per_box["0.9"]["seed_box_states"] = [2, 1]
    assert "In 1 row (paper a x30 box 0.9) the chain starts each seed box once" in mfpt_tables.validation(
        {"cases": [_case(tmp_path, mc, per_box)]})[1]
    del per_box["0.9"]["restricted_mean"]
    md = mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})[1]
    assert "E[min(T, cap)]" not in md


def test_mfpt_validation_shows_every_estimate_with_interval_and_verdict(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 50.0, "stderr": 1.0, "n": 100, "censored": 0, "cap": 500})
    per_box = {"0.9": analysis(10, mfpt_exact_seeds=20.0, mfpt_exact_ci=[15.0, 26.0], never_fail=0),
               "0.7": analysis(30, mfpt_exact_seeds=48.0, mfpt_exact_ci=[44.0, 52.0], never_fail=0),
               "0.5": analysis(90, mfpt_exact_seeds=51.0, mfpt_exact_ci=[47.0, 55.0], never_fail=0),
               "0.3": analysis(300, mfpt_exact_seeds=50.0, mfpt_exact_ci=[36.0, 64.0], never_fail=0)}
    df, md = mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})
    assert df.box.tolist() == [0.9, 0.7, 0.5, 0.3]
    # 20 -> 48: apart; 48 -> 51 (6 %) within ±8 % intervals; 51 -> 50 with a ±28 % interval: not resolved
    assert df.converged.tolist()[1:] == ["not converged", "converged", "unresolved"]
    assert df.covers_mc.tolist() == [False, True, True, True]
    assert "| 51 [47, 55] |" in md and "interval misses MC" in md and "convergence unresolved" in md
    # three of the four estimates are within 15 % (0.7, 0.5 and 0.3), each box's ratio shown; the cheapest converged
    # one is named, with its interval and verdict
    assert ("- **paper**: within 15% of Monte Carlo, interval covering it, at 3 of its 4 estimates, in 1 of 1 cases "
            "(1 of them at a converged box); estimate ÷ Monte Carlo per box: a x30: box 0.9: 0.40, box 0.7: 0.96 (hit), "
            "box 0.5: 1.02 (hit), box 0.3: 1.00 (hit). The cheapest hit of each case: a x30 (box 0.5, 90 states, cost "
            "not recorded: 51 [47, 55] against 50; converged) (a box found by looking at Monte Carlo: without it, a "
            "user has only the case's spread across boxes, the ratios above).") in md
    assert "n/a" not in md.split("\n")[4].split("|")[8]  # the exact cell is never bare
    # a point above its own interval (few falls seen): the per-box ratio says so, with the interval's ratios
    above = {"0.9": analysis(10, mfpt_exact_seeds=100.0, mfpt_exact_ci=[20.0, 80.0], never_fail=0)}
    assert ("a x30: box 0.9: 2.00 (the point above its own 95 % interval, ×0.4–1.6)." in
            mfpt_tables.validation({"cases": [_case(tmp_path, mc, above)]})[1])
    # the chance of a fall within the Monte Carlo's cap of 500: all 100 rollouts fell, [0.964, 1]; a mesh that
    # computed it at 500 shows its own, one that did not shows n/a
    per_box["0.9"]["fall_within"] = {"apexes": [100, 500], "p": [0.7, 0.999]}
    df, md = mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})
    assert df.p_fall_mesh.tolist()[0] == 0.999 and df.p_fall_mesh[1:].isna().all() and (df.p_fall_mc == 1.0).all()
    assert "| 0.999 · 1 [0.964, 1] (500) |" in md and "| n/a · 1 [0.964, 1] (500) |" in md
    assert "**Survival**" not in md  # the Monte Carlo kept no survival counts (and some rollouts fell)
    # with them: 30 of 100 fell within 10 apexes [0.212, 0.400], 90 within 100 [0.824, 0.951]; the box-0.9 chain
    # (0.7 and 0.999) is above both, the box-0.7 chain (0.35, 0.9) inside both
    write(tmp_path, "mc.json", {"status": "ok", "mean": 50.0, "stderr": 1.0, "n": 100, "censored": 0, "cap": 500,
                                "falls_within": {"apexes": [10, 100, 500], "falls": [30, 90, 100]}})
    per_box["0.9"]["fall_within"] = {"apexes": [10, 100], "p": [0.7, 0.999]}
    per_box["0.7"]["fall_within"] = {"apexes": [10, 100], "p": [0.35, 0.9]}
    md = mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})[1]
    # k = 500 (all 100 fell) is left out: a 1 asks little of a chain
    # the simultaneous band of 100 rollouts: ± sqrt(ln 40 / 200) = 0.136: the box-0.9 chain is 0.4 above the share at
    # 10 apexes and 0.099 above it at 100 (inside); the box-0.7 chain at most 0.05 off
    assert ("- **Survival**, a x30 (the chance of a fall within k apexes at k = 10, 100, where some but not all rollouts "
            "had fallen, against the rollouts' pointwise exact 95 % interval: the horizons are nested, so these counts are "
            "not independent evidence; and at every counted horizon up to the cap (10, 100, 500) against the simultaneous "
            "95 % band of the rollouts' curve, ± 0.14 (DKW), one test of the whole curve; with 100 rollouts the band is "
            "wide: a chain passes wherever it is within 0.14 of the share fallen, a never-failing one wherever fewer than "
            "14 fell, so it tests little): paper box 0.9: inside at 0 of "
            "2, below (optimistic) at 0, above (pessimistic) at 2; outside the band at k = 10 (pessimistic); paper box "
            "0.7: inside at 2 of 2, below (optimistic) at 0, above (pessimistic) at 0; inside the band at every "
            "horizon.") in md


def test_the_paper_estimate_over_draws_of_its_push_set_is_a_row_with_the_interval_between_draws(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 50.0, "stderr": 1.0, "n": 1000, "censored": 0, "cap": 500})
    own = {"0.9": analysis(200, mfpt_exact_seeds=15.0, mfpt_exact_ci=[11.0, 20.0], mfpt_eigen=14.0, never_fail=0,
                           policy_steps=1000)}
    case = _case(tmp_path, mc, own)
    # exact MFPTs 15, 36, 42, 70 (the own first): geometric mean sqrt(1260) = 35.5, t interval of the logs [12.8, 98.4]
    case["mesh_draws"] = {"0.9": [write(tmp_path, f"m{d}.json", analysis(200 + d, mfpt_exact_seeds=e, mfpt_eigen=e,
                                                                          never_fail=0, policy_steps=1000))
                                  for d, e in enumerate([36.0, 42.0, 70.0], 1)]}
    df, md = mfpt_tables.validation({"cases": [case]})
    row = df[df.estimator == "paper, 4 draws"].iloc[0]
    assert row.mfpt_exact_seeds == pytest.approx(35.50, abs=0.01) and row.n_states == 203 and row.policy_steps == 4000
    assert (row.exact_lo, row.exact_hi) == (pytest.approx(12.8, abs=0.1), pytest.approx(98.4, abs=0.1))
    assert row.covers_mc and not row.false_safe and row.exact_over_mc == pytest.approx(0.709, abs=0.001)
    assert "| paper, 4 draws | p | 0.9 | 203 | 4.00e+03 | 35.5 [12.8, 98.4] |" in md
    assert ("- **paper, 4 draws**: within 15% of Monte Carlo, interval covering it, at 0 of its 1 estimates, in 0 of 1 "
            "cases; estimate ÷ Monte Carlo per box: a x30: box 0.9: 0.71.") in md
    # one draw whose mesh never fails: the estimate over draws is infinite, and false-safe where rollouts fall
    case["mesh_draws"]["0.9"][0] = write(tmp_path, "inf.json", analysis(300, mfpt_exact_seeds=None, never_fail=12))
    df, md = mfpt_tables.validation({"cases": [case]})
    row = df[df.estimator == "paper, 4 draws"].iloc[0]
    assert pd.isna(row.mfpt_exact_seeds) and row.never_fail == 1 and row.false_safe
    assert "| paper, 4 draws | p | 0.9 | 300 | 3.00e+03 | ∞ (never fails) |" in md
    # no draws: no row
    case["mesh_draws"]["0.9"] = []
    assert "paper, 1 draws" not in mfpt_tables.validation({"cases": [case]})[1]


def test_the_trust_rule_is_counted_from_the_rows_and_excludes_a_fixed_push_set(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 50.0, "stderr": 1.0, "n": 1000, "censored": 0, "cap": 500})
    # the paper's: converged and narrow, but to its push set's 16; the sampled: converged on the truth
    paper = {"0.9": analysis(200, mfpt_exact_seeds=16.3, mfpt_exact_ci=[15.0, 17.5], never_fail=0),
             "0.7": analysis(580, mfpt_exact_seeds=16.2, mfpt_exact_ci=[15.2, 17.2], never_fail=0)}
    sampled = {"0.9": analysis(190, mfpt_exact_seeds=47.0, mfpt_exact_ci=[44.0, 51.0], never_fail=0),
               "0.7": analysis(420, mfpt_exact_seeds=49.0, mfpt_exact_ci=[45.0, 53.0], never_fail=0)}
    case = _case(tmp_path, mc, paper)
    case["estimators"]["sampled"] = _case(tmp_path, mc, sampled, "sampled")["estimators"]["sampled"]
    _, md = mfpt_tables.convergence({"cases": [case]})
    assert "Of the 4 estimates above, 1 pass this rule; 1 of those" in md
    assert "and 1 are within 15% of it with an interval covering it (sampled a x30 box 0.7 (0.98 of MC))" in md
    assert "Of the paper estimator's, 1 pass checks 1–4 with a finite Monte Carlo mean, and 0 of them" in md


def test_a_never_failing_mesh_whose_rollouts_fall_is_false_safe(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 62.0, "stderr": 4.5, "n": 100, "censored": 0, "cap": 100})
    per_box = {"1": analysis(39, mfpt_exact_seeds=None, mfpt_exact_ci=[310.0, 9000.0], never_fail=39)}
    df, md = mfpt_tables.validation({"cases": [_case(tmp_path, mc, per_box)]})
    assert df.false_safe.tolist() == [True]
    assert "∞ (never fails; ≥ 310)" in md and "FALSE-SAFE" in md


def test_decomposition_names_the_dominant_cause_from_its_rows(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 58.4, "stderr": 2.0, "n": 500, "censored": 0, "cap": 500})
    push = write(tmp_path, "push.json", {"status": "ok", "mean": 20.7, "stderr": 1.0, "n": 500, "censored": 0, "cap": 500})
    r = analysis(500, mfpt_exact_seeds=10.0, mfpt_eigen=15.0, chain_mc={"mean": 10.2, "censored": 0}, never_fail=0)
    case = _case(tmp_path, mc, {"0.5": r})
    case["montecarlo_pushset"] = {"p": push}
    df, md = mfpt_tables.decomposition({"cases": [case]})
    assert df.dominant.tolist() == ["push set"]
    assert "Largest cause: **push set**" in md
    # a censored truth cannot be split, and says why
    cens = write(tmp_path, "cens.json", {"status": "ok", "mean": 100.0, "stderr": 0.0, "n": 100, "censored": 100, "cap": 100})
    df, _ = mfpt_tables.decomposition({"cases": [_case(tmp_path, cens, {"0.5": r})]})
    assert df.dominant.isna().all() and df.not_split.tolist() == ["Monte Carlo gives only a lower bound"]


def test_a_censored_push_set_monte_carlo_bounds_the_push_sets_factor_and_a_shared_truth_is_named(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 54.4, "stderr": 1.7, "n": 1000, "censored": 0, "cap": 500})
    push = write(tmp_path, "push.json", {"status": "ok", "mean": 435.2, "stderr": 19.0, "n": 100, "censored": 74, "cap": 500})
    r = analysis(59, mfpt_exact_seeds=1890.0, mfpt_eigen=1890.0, chain_mc={"mean": 1960.0, "censored": 0}, never_fail=0)
    case = {**_case(tmp_path, mc, {"1": r}), "montecarlo_of": "the MFPT validation's (q, 1000 rollouts, cap 500)"}
    case["montecarlo_pushset"] = {"p": push}
    df, md = mfpt_tables.decomposition({"cases": [case]})
    # 435.2 / 54.4 = 8.0 at least from the push set; 1890 / 435.2 = 4.34 at most from the mesh's stages after it
    assert df.not_split.tolist() == ["push-set Monte Carlo gives only a lower bound (factor push set ≥ 8)"]
    assert "No case has finite fresh and push-set Monte Carlo means and a failing mesh" in md
    assert ("its bound bounds the split: a x30 (p) box 1: the exact MFPT 1.89e+03 is ×34.7 Monte Carlo's 54.4; the push set alone makes ≥ ×8 of it "
            "(push-set mean ≥ 435, 74 of 100 rollouts reached the cap of 500), the stages after it at most ×4.34.") in md
    assert "| 54.4 | ≥ 435 |" in md and "mc_pushset ≥: its rollouts were censored" in md
    assert "mc_fresh of a x30 (p): the MFPT validation's (q, 1000 rollouts, cap 500), the same agent" in md
    # a push-set Monte Carlo skipped beside a censored fresh one says so, and bounds nothing
    case["montecarlo_pushset"] = {"p": write(tmp_path, "skip.json", {"status": "skipped", "strength": 30.0})}
    df, md = mfpt_tables.decomposition({"cases": [case]})
    assert df.not_split.tolist() == ["push-set Monte Carlo skipped beside another, censored, fresh Monte Carlo (stale: rerun it)"]
    assert "its bound bounds the split" not in md


def test_decomposition_weighs_each_case_once_sets_aside_instant_falls_and_shows_other_push_set_draws(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 58.4, "stderr": 2.0, "n": 500, "censored": 0, "cap": 500})
    push = write(tmp_path, "push.json", {"status": "ok", "mean": 20.7, "stderr": 1.0, "n": 500, "censored": 0, "cap": 500})
    draws = [write(tmp_path, f"d{i}.json", {"status": "ok", "mean": m, "stderr": 1.0, "n": 500, "censored": c, "cap": 500})
             for i, (m, c) in enumerate([(29.2, 0), (17.5, 0), (52.6, 3)])]
    r = analysis(500, mfpt_exact_seeds=10.0, mfpt_eigen=15.0, chain_mc={"mean": 10.2, "censored": 0}, never_fail=0)
    case = _case(tmp_path, mc, {"0.5": r, "0.7": r})  # one case at two boxes: it counts once
    case["montecarlo_pushset"], case["montecarlo_pushset_draws"] = {"p": push}, draws
    fast_mc = write(tmp_path, "fast.json", {"status": "ok", "mean": 1.5, "stderr": 0.05, "n": 100, "censored": 0, "cap": 100})
    fast = {**_case(tmp_path, fast_mc, {"1": analysis(3, mfpt_exact_seeds=1.5, mfpt_eigen=1.0, never_fail=0,
                                                        chain_mc={"mean": 1.5, "censored": 0})}), "agent": "fast"}
    df, md = mfpt_tables.decomposition({"cases": [case, fast]})
    # |log| errors: push set 1.04, discretisation 0.71, solve 0.02, start states 0.41 (each box alike), and the
    # fast agent's start states 0.41: counted per case 40 / 27 / 1 / 31 % (per row it would be 44 / 30 / 1 / 26 %)
    assert "summed |log factor| over the 2 split cases" in md
    assert "Shares: push set 40%, state discretisation 27%, chain solve 1%, start states 31%" in md
    assert "The largest factor of each case: push set in 1, start states in 1 of 2" in md
    assert ("Without the 1 case whose rollouts fall within 2 apexes on average (fast x30), where the chain has little "
            "to estimate: push set 48%, state discretisation 33%, chain solve 1%, start states 19% (largest: push set).") in md
    # other draws: 29.2, 17.5 and a censored 52.6 of 58.4 -> 0.50, 0.30, >= 0.90 (draw order); the mesh's own 0.35 lies among them
    assert "a x30 0.35 against 0.50, 0.30, ≥ 0.90" in md
    assert "above every other draw's in 0, below every other draw's in 0, and within their range in 1 of 1 cases." in md
    assert "its mesh was built on" not in md
    # every other draw more benign than the mesh's own: the own set is the extreme one, and the page says what follows
    case["montecarlo_pushset_draws"] = [write(tmp_path, f"e{i}.json", {"status": "ok", "mean": m, "stderr": 1.0, "n": 500,
                                                                       "censored": 0, "cap": 500}) for i, m in enumerate([30, 35, 40])]
    md = mfpt_tables.decomposition({"cases": [case, fast]})[1]
    assert "below every other draw's in 1, and within their range in 0 of 1 cases: the mesh's own set is the most extreme" in md
    # and the headline share says it is that one draw's (not said above, where the own draw lay among the others)
    assert ("counts once, its boxes' mean), each on the one draw of pushes its mesh was built on, whose push-set factor "
            "is the most extreme of the case's draws in 1 of 1 cases with other draws (below)") in md
    assert "| factor push set | push set, other draws | factor state discretisation |" in md


def test_decomposition_shows_the_paper_mesh_rebuilt_on_other_push_set_draws(tmp_path):
    from fracmesh import mfpt_tables

    def mc(name, mean, censored=0):
        return write(tmp_path, name, {"status": "ok", "mean": mean, "stderr": 1.0, "n": 500, "censored": censored, "cap": 500})

    r = analysis(200, mfpt_exact_seeds=15.0, mfpt_exact_ci=[11.0, 20.0], mfpt_eigen=14.0,
                 chain_mc={"mean": 16.0, "censored": 0}, never_fail=0)
    case = _case(tmp_path, mc("mc.json", 50.0), {"0.9": r})
    case["montecarlo_pushset"] = {"p": mc("push.json", 20.0)}
    # push-set Monte Carlo of draws 1-3: 40, 45 and a censored 80 of the fresh 50 -> 0.80, 0.90, >= 1.60
    case["montecarlo_pushset_draws"] = [mc("d1.json", 40.0), mc("d2.json", 45.0), mc("d3.json", 80.0, censored=3)]
    # the paper mesh on draws 1-3: exact MFPT 36, 42, 70 -> 0.72, 0.84, 1.40 of Monte Carlo (own: 15 -> 0.30)
    case["mesh_draws"] = {"0.9": [write(tmp_path, f"m{d}.json", analysis(200 + d, mfpt_exact_seeds=e, never_fail=0))
                                  for d, e in enumerate([36.0, 42.0, 70.0], 1)]}
    df, md = mfpt_tables.decomposition({"cases": [case]})
    assert "| push set, other draws | estimate ÷ MC, other draws |" in md and "| 0.80, 0.90, ≥ 1.60 | 0.72, 0.84, 1.40 |" in md
    assert df.draws_estimate2.tolist() == [pytest.approx(0.84)] and df.draws_bound3.tolist() == [True]
    # estimates 0.30, 0.72, 0.84, 1.40: logs' mean -0.343, sd 0.641, t_{0.975,3} = 3.18 -> geometric mean 0.71
    # [0.26, 1.97], which covers Monte Carlo; the own posterior [11, 20] / 50 does not. Over each draw's own
    # push-set Monte Carlo 15/20, 36/40, 42/45 = 0.75-0.93 (x1.2; the censored draw left out) against x4.7
    assert ("Over the 1 case whose rollouts last 2 apexes or more on average, the estimate over the draws (geometric "
            "mean) is within 15% of Monte Carlo in 0 and above it in 0 of the 1 finite ones (0.71–0.71 of Monte Carlo), "
            "and its interval between draws meets Monte Carlo's mean ± 2 SE in 1; the own draw alone is within 15% in 0 "
            "and its posterior interval meets Monte Carlo's mean ± 2 SE in 0 of 1. The own draw is strictly the farthest "
            "from Monte Carlo of its case's draws in 1 of 1. The interval between draws is wide (its upper end ×7.7–×7.7 "
            "its lower): 4 draws leave the Student-t quantile large") in md
    assert "it keeps the paper estimator's bias" in md and "the sampled cell map, by construction: it is no evidence for that estimator" in md
    assert "| a x30 box 0.9 | 0.30 | 0.72, 0.84, 1.40 | 0.71 [0.26, 1.97] | ×1.2 | ×4.7 |" in md
    # a draw whose mesh never fails makes the estimate over draws infinite; a farther draw takes "farthest" away
    case["mesh_draws"]["0.9"][0] = write(tmp_path, "inf.json", analysis(300, mfpt_exact_seeds=None, never_fail=12))
    case["mesh_draws"]["0.9"][1] = write(tmp_path, "far.json", analysis(300, mfpt_exact_seeds=5.0, never_fail=0))
    md = mfpt_tables.decomposition({"cases": [case]})[1]
    assert "| a x30 box 0.9 | 0.30 | ∞, 0.10, 1.40 | ∞ | ×6.7 | ×14.0 |" in md
    assert "within 15% of Monte Carlo in 0, and its interval between draws meets Monte Carlo's mean ± 2 SE in 0;" in md
    assert "strictly the farthest from Monte Carlo of its case's draws in 0 of 1." in md
    # an own push-set factor that is not finite is left out of the span, never printed as nan
    case["mesh_draws"]["0.9"] = [write(tmp_path, f"s{d}.json", analysis(200, mfpt_exact_seeds=e, never_fail=0))
                                 for d, e in enumerate([15.5, 16.0, 60.0], 1)]
    case["montecarlo_pushset"] = {"p": mc("pcens.json", 60.0, censored=5)}
    md = mfpt_tables.decomposition({"cases": [case]})[1]
    # own: no finite push-set factor; draws 0.31 / 0.80, 0.32 / 0.90 (the censored third left out): x1.1
    assert not re.search(r"\bnan\b", md.split("| case |")[1]) and "| a x30 box 0.9 | 0.30 | 0.31, 0.32, 1.20 | " in md and "| ×1.1 | ×4.0 |" in md
    # an agent that falls at once is in the table but not in the counts; two cases on one profile share one draw
    fast = {**_case(tmp_path, mc("fast.json", 1.5), {"1": analysis(3, mfpt_exact_seeds=1.5, never_fail=0)}), "agent": "fast"}
    fast["mesh_draws"] = {"1": [write(tmp_path, "f1.json", analysis(3, mfpt_exact_seeds=1.5, never_fail=0))]}
    (tmp_path / "o").mkdir()
    other = {**case, **_case(tmp_path / "o", mc("mc.json", 50.0), {"0.9": r}), "strength": "20",
             "montecarlo_pushset": case["montecarlo_pushset"]}
    md = mfpt_tables.decomposition({"cases": [case, other, fast]})[1]
    assert "Over the 2 cases whose rollouts last 2 apexes" in md and "| fast x30 box 1 (falls at once) | 1.00 | 1.00 |" in md
    assert "in 2 of 2; 2 of them use one profile's draws (p): the same push sets in every one of those cases" in md
    # without mesh draws, neither the column nor the table
    del case["mesh_draws"]
    md = mfpt_tables.decomposition({"cases": [case]})[1]
    assert "estimate ÷ MC, other draws" not in md and "rebuilt on other draws" not in md


def test_robustness_shows_no_mesh_for_an_agent_that_does_not_hop(tmp_path):
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 1.0, "n": 10, "censored": 0})
    spec = {"agents": {"faller": {"1": {"analysis": write(tmp_path, "a.json", analysis(0, status="no_hop: fell")),
                                        "montecarlo": mc}},
                       "hopper": {"1": {"analysis": write(tmp_path, "b.json", analysis(7)), "montecarlo": mc}}}}
    df, md = tables.robustness(spec)
    assert "| faller | 1 | n/a | n/a |" in md and "| hopper | 1 | 7 | yes |" in md
    assert "| faller | no | n/a |" in md and "| hopper | yes |" in md
    # every rollout reached the cap: the mean is a bound and the cap's zero spread is no std or SE
    capped = write(tmp_path, "cap.json", {"status": "ok", "mean": 100.0, "std": 0.0, "stderr": 0.0, "n": 10,
                                          "censored": 10, "cap": 100})
    spec["agents"]["hopper"]["1"]["montecarlo"] = capped
    md = tables.robustness(spec)[1]
    row = next(ln for ln in md.splitlines() if ln.startswith("| hopper | 1 |"))
    head = next(ln for ln in md.splitlines() if ln.startswith("| agent | strength |") and "mc_std" in ln)
    cells = dict(zip([c.strip() for c in head.split("|")], [c.strip() for c in row.split("|")]))
    assert (cells["mc_mean"], cells["mc_std"], cells["mc_stderr"]) == ("≥ 100.0", "n/a", "n/a")


def test_robustness_shows_each_mesh_on_other_push_set_draws_and_whether_a_false_safe_one_fails_there(tmp_path):
    # a mesh that never fails while 2 of 100 rollouts fall (FALSE-SAFE); on draws 1-3 it fails with MFPT 40 and 90
    # on two of them and never on the third
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 98.7, "stderr": 1.0, "n": 100, "censored": 98, "cap": 100})
    never = analysis(10, mfpt_exact_seeds=None, mfpt_exact_ci=[40.0, 9000.0], never_fail=10, failure_fraction=0.0)
    draws = [analysis(12, mfpt_exact_seeds=40.0, never_fail=0), analysis(11, mfpt_exact_seeds=None, never_fail=11),
             analysis(14, mfpt_exact_seeds=90.0, never_fail=0)]
    row = {"analysis": write(tmp_path, "own.json", never), "montecarlo": mc,
           "draws": [write(tmp_path, f"d{d}.json", a) for d, a in enumerate(draws, 1)]}
    df, md = tables.robustness({"agents": {"a": {"10": row}}})
    assert df.draws_mfpt1.tolist() == [40.0] and df.draws_mfpt2.tolist() == [float("inf")]
    assert "| mfpt_exact, other draws |" in md and "| 40, ∞, 90 |" in md and "FALSE-SAFE" in md
    assert ("- The false-safe meshes built on other draws of their push set (the same seeds, strength and box): a x10 "
            "fails on 2 of 3 (40, ∞, 90 apexes against Monte Carlo's ≥ 98.7). 1 of 1 fail on some other draw: for those, "
            "some draw of the pushes finds a failure the own draw does not.") in md
    assert "cannot resolve" not in md  # without the push count, no expectation and no such sentence
    # with the push count known: 10 states x 25 pushes at 2 falls over 9870 apexes expect 0.051 failing transitions
    md = tables.robustness({"profile": {"kind": "random_xz", "n": 25, "low": 5.0, "high": 15.0},
                            "agents": {"a": {"10": row}}})[1]
    assert "≥ 98.7; at the rollouts' 0.0002 falls per apex its 250 transitions expect 0.051 failing ones)" in md
    assert "cannot resolve that rate on any draw: it needs a finer box or more pushes, not another draw." in md
    # never failing on any draw either: said so; without draws, no column and no sentence
    row["draws"] = [write(tmp_path, f"n{d}.json", draws[1]) for d in (1, 2, 3)]
    assert "0 of 1 fail on some other draw: at this box no draw of the push set finds" in tables.robustness(
        {"agents": {"a": {"10": row}}})[1]
    del row["draws"]
    md = tables.robustness({"agents": {"a": {"10": row}}})[1]
    assert "other draws" not in md


def test_robustness_sets_another_estimators_mesh_beside_the_paper_mesh_and_judges_it_the_same_way(tmp_path):
    # 100 rollouts, mean 18 +- 1.8, 40 fell within 10 apexes (k = 10, the largest horizon not above the mean):
    # exact 95 % [0.30, 0.50]. The paper mesh never fails (FALSE-SAFE, P = 0); the sampled one has MFPT 21
    # [15, 29], meeting 18 +- 3.6, and P(fall within 10) = 0.38, inside
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 18.0, "stderr": 1.8, "n": 100, "censored": 0, "cap": 100,
                                     "falls_within": {"apexes": [10, 20, 50, 100], "falls": [40, 63, 92, 100]}})
    fw = lambda p: {"apexes": [10, 20, 50, 100], "p": [p, p, p, p]}  # noqa: E731
    paper = analysis(4, mfpt_exact_seeds=None, mfpt_exact_ci=[30.0, 900.0], never_fail=4, failure_fraction=0.0,
                     fall_within=fw(0.0))
    sampled = analysis(30, mfpt_exact_seeds=21.0, mfpt_exact_ci=[15.0, 29.0], never_fail=0, fall_within=fw(0.38),
                       failure_fraction=0.04)
    row = {"analysis": write(tmp_path, "p.json", paper), "montecarlo": mc,
           "estimates": {"sampled": write(tmp_path, "s.json", sampled)}}
    df, md = tables.robustness({"agents": {"a": {"10": row}}})
    assert df["sampled_mfpt"].tolist() == [21.0] and df["sampled_p_fall"].tolist() == [0.38]
    assert "| sampled n_states | sampled mfpt_exact [95 %] | sampled P(fall within k) | sampled verdict |" in md
    # its interval meets Monte Carlo, but 21 is 17 % above 18: outside the 15 % band, said so
    assert "| 30 | 21 [15, 29] | 0.38; cap: 0.38 | 1.2x MC |" in md and "| FALSE-SAFE, interval misses MC |" in md
    # at the cap of 100 every rollout had fallen [0.964, 1]: both meshes' 0 and 0.38 lie below it, optimistic
    assert ("- The same at the Monte Carlo's cap, where k is below it and some rollout fell by the cap (1 row): "
            "the mesh's chance lies inside the rollouts' exact 95 % interval in 0, below it (optimistic) in 1, above it "
            "(pessimistic) in 0: a x10: mesh 0, rollouts 1 [0.964, 1] (100), optimistic.") in md
    assert "the sampled mesh's chance lies inside the rollouts' exact 95 % interval in 0, below it (optimistic) in 1" in md
    assert "- The sampled mesh at the same box (the columns after the paper's): FALSE-SAFE at none." in md
    # what each cost: the sampled map 3e5 policy steps against the paper mesh's 1e5 at this row
    paper["policy_steps"], sampled["policy_steps"] = 1e5, 3e5
    row = {**row, "analysis": write(tmp_path, "p2.json", paper), "estimates": {"sampled": write(tmp_path, "s2.json", sampled)}}
    assert ("It simulated 3x the paper mesh's policy steps (median 3, 1 row): the two are compared at unequal cost."
            in tables.robustness({"agents": {"a": {"10": row}}})[1])
    # where each starts to fail: the paper mesh never at x10, the sampled one (a failing transition) there
    assert "| agent | hops | mesh_fails_from | sampled mesh_fails_from | rollouts_fall_from |" in md
    assert "| a | yes | n/a | 10 | 10 |" in md
    assert ("the sampled mesh against rollouts (k per row, in the table; 1 row, none left out for censoring or a "
            "never-failing mesh). Where some but not all rollouts fell within k (1 row), the mesh's lies inside the "
            "rollouts' exact 95 % interval in 1, below it (optimistic) in 0") in md
    assert "a x10 within 10: the sampled mesh 0.38, rollouts 0.4 [0.3, 0.5], inside" in md
    assert "a x10 within 10: mesh 0, rollouts 0.4 [0.3, 0.5], optimistic" in md
    assert ("- The sampled mesh's exact MFPT against Monte Carlo, where both are finite and the rollouts last 2 apexes or "
            "more (1 row): it is above Monte Carlo's mean + 2 standard errors in 0 (optimistic, the unsafe side), below "
            "its mean - 2 SE in 0, within them in 1; its 95 % interval (1 row)") in md
    assert ("sampled ÷ MC is 1.17 [×0.833–1.61], above it in 1 of 1 rows (rows of one agent share it: not independent, "
            "the count is not a test).") in md
    # the sampled mesh never failing where rollouts fall is FALSE-SAFE too, in its own verdict and sentence
    row["estimates"]["sampled"] = write(tmp_path, "s2.json", paper)
    df, md = tables.robustness({"agents": {"a": {"10": row}}})
    assert df["sampled verdict"].tolist() == ["FALSE-SAFE, interval misses MC"]
    assert "- The sampled mesh at the same box (the columns after the paper's): FALSE-SAFE at a x10." in md
    # without other estimators: no such column
    del row["estimates"]
    assert "sampled" not in tables.robustness({"agents": {"a": {"10": row}}})[1]


def test_a_false_safe_mesh_whose_rollouts_fall_only_after_k_is_not_counted_as_safe_agreement(tmp_path):
    # 100 rollouts, mean 99.3: k = 50, by which none had fallen; 2 fell before the cap of 100. The mesh never fails
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 99.3, "stderr": 0.5, "n": 100, "censored": 98, "cap": 100,
                                     "falls_within": {"apexes": [10, 20, 50, 100], "falls": [0, 0, 0, 2]}})
    never = analysis(4, mfpt_exact_seeds=None, mfpt_exact_ci=[30.0, 900.0], never_fail=4, failure_fraction=0.0,
                     fall_within={"apexes": [10, 20, 50, 100], "p": [0.0, 0.0, 0.0, 0.0]})
    md = tables.robustness({"agents": {"a": {"5": {"analysis": write(tmp_path, "n.json", never), "montecarlo": mc}}}})[1]
    assert ("Where none or all fell (1 row), the mesh agrees in 0; 1 FALSE-SAFE row whose rollouts fell only after k "
            "(a x5) lies inside at k and is not counted as agreeing:") in md
    # at the cap the 2 late falls show: the mesh's 0 lies below the rollouts' 0.02 [0.0024, 0.07]
    assert ("- The same at the Monte Carlo's cap, where k is below it and some rollout fell by the cap (1 row): the "
            "mesh's chance lies inside the rollouts' exact 95 % interval in 0, below it (optimistic) in 1, above it (pessimistic) "
            "in 0: a x5: mesh 0, rollouts 0.02 [0.0024, 0.07] (100), optimistic.") in md


def test_a_censored_sweep_row_still_compares_the_chains_mean_stopped_at_the_cap_with_the_rollouts_mean(tmp_path):
    # two rows: at x10, 11 of 452 rollouts censored (mean 44.1 +- 1.5, a lower bound of the MFPT): the sampled
    # chain's E[min(T, 100)] = 52 lies above 44.1 + 2 x 1.5 (optimistic); at x5 none fell (mean = cap 100): the
    # chain's 98.5 is 1.5 % short of it, within the 3.6 % that no fall in 100 rollouts allows (exact 95 %). The paper
    # analysis is from before restricted_mean: no paper column
    # at x7, 2 of 100 fell (mean 99.3 +- 0.5): too few for the mean to tell a chain that never fails (100); at x40
    # the rollouts fall at once (1.4 +- 0.02) and the chain's 1.5 is optimistic. The x10 chain starts each of its
    # two seed boxes once, which hold 20 and 10 seed states: not the rollouts' start
    def mc(mean, se, n, censored):
        return {"status": "ok", "mean": mean, "stderr": se, "n": n, "censored": censored, "cap": 100,
                "falls_within": {"apexes": [10, 20, 50, 100], "falls": [n - censored] * 4}}

    rm = lambda m: {"apexes": [10, 20, 50, 100, 200], "mean": [9.0, 17.0, 40.0, m, m + 1]}  # noqa: E731
    paper = analysis(40, mfpt_exact_seeds=60.0, mfpt_exact_ci=[50.0, 70.0], never_fail=0)
    agents = {"a": {s: {"analysis": write(tmp_path, f"p{s}.json", paper),
                        "montecarlo": write(tmp_path, f"m{s}.json", m),
                        "estimates": {"sampled": write(tmp_path, f"s{s}.json", analysis(
                            50, mfpt_exact_seeds=60.0, mfpt_exact_ci=[50.0, 70.0], never_fail=0, restricted_mean=rm(r),
                            seed_box_states=counts))}}
                    for s, m, r, counts in (("10", mc(44.1, 1.5, 452, 11), 52.0, [20, 10]),
                                            ("5", mc(100.0, 0.0, 100, 100), 98.5, [30]),
                                            ("7", mc(99.3, 0.5, 100, 98), 100.0, [30]),
                                            ("40", mc(1.4, 0.02, 100, 0), 1.5, [30]))}}
    df, md = tables.robustness({"agents": agents})
    assert df["sampled_restricted"].tolist() == [98.5, 100.0, 52.0, 1.5] and "restricted_mesh" not in df
    assert "| sampled E[min(T, cap)]: mesh ÷ MC (cap: mesh, MC ± SE) |" in md
    assert "| 1.18 (100: mesh 52, MC 44.1 ± 1.5) |" in md and "| 0.98 (100: mesh 98.5, MC 100 none fell) |" in md
    assert ("- Mean apexes to failure with every rollout stopped at the cap, E[min(T, cap)], the sampled mesh's chain "
            "against the rollouts' mean, which is it (a censored rollout counts the cap): 4 rows, 3 of them with censored "
            "rollouts, none left out for censoring. Where 10 or more rollouts fell and they last 2 apexes or more (1 row) "
            "it lies above the mean + 2 SE (optimistic) in 1, below the mean - 2 SE in 0, within them in 0; mesh ÷ MC: "
            "a x10 1.18. With fewer than 10 falls (a x7 2 of 100) the mean ± 2 SE passes even a chain that never fails: "
            "read P(fall within k) there. Where the rollouts fall at once (mean below 2 apexes, 1 row) it is within in 0, "
            "not in a x40 1.07 (optimistic). Where none fell (1 row, the mean is the cap) the chain falls short of the cap "
            "by no more than the rollouts allow (the exact 95 % bound on a fall within the cap) in 1. In 1 row (a at x10) "
            "the chain starts each seed box once while the rollouts start round robin over the seed states") in md
    assert "E[min(T, cap)]: the mean apexes to failure with every rollout stopped" in md
    # a chain 10 % short of the cap where no rollout fell: more than the rollouts allow
    agents["a"]["5"]["estimates"]["sampled"] = write(tmp_path, "s5b.json", analysis(
        50, mfpt_exact_seeds=60.0, mfpt_exact_ci=[50.0, 70.0], never_fail=0, restricted_mean=rm(90.0)))
    assert "fall within the cap) in 0, not in a x5 (pessimistic)." in tables.robustness({"agents": agents})[1]
    # analyses from before restricted_mean: no such column, sentence or note
    for row in agents["a"].values():
        del row["estimates"]
    md = tables.robustness({"agents": agents})[1]
    assert "E[min(T, cap)]" not in md


def test_a_sweep_row_gives_the_chains_posterior_interval_where_its_analysis_kept_one(tmp_path):
    # 1000 rollouts, mean 7.19 +- 0.19, 791 fell within 10 [0.764, 0.816]: the sampled chain's points (0.738; 8.21)
    # are optimistic, its intervals ([0.70, 0.77]; [7.0, 9.5]) meet the rollouts' (and their mean +- 2 SE)
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 7.19, "stderr": 0.19, "n": 1000, "censored": 0, "cap": 100,
                                     "falls_within": {"apexes": [10, 20, 50, 100], "falls": [791, 952, 999, 1000]}})
    sampled = analysis(250, mfpt_exact_seeds=8.21, mfpt_exact_ci=[6.9, 9.7], never_fail=0, failure_fraction=0.1,
                       fall_within={"apexes": [10, 20, 50, 100], "p": [0.738, 0.94, 0.999, 1.0],
                                    "ci": [[0.70, 0.77], [0.9, 0.96], [0.99, 1.0], [1.0, 1.0]]},
                       restricted_mean={"apexes": [10, 20, 50, 100], "mean": [5.0, 7.0, 8.1, 8.21],
                                        "ci": [None, None, None, [7.0, 9.5]]})
    row = {"analysis": write(tmp_path, "p.json", analysis(100, mfpt_exact_seeds=14.0, mfpt_exact_ci=[9.0, 20.0],
                                                          never_fail=0)),
           "montecarlo": mc, "estimates": {"sampled": write(tmp_path, "s.json", sampled)}}
    df, md = tables.robustness({"agents": {"a": {"20": row}}})
    assert df["sampled_p_fall_lo"].tolist() == [0.70] and df["sampled_restricted_hi"].tolist() == [9.5]
    assert "| 0.74 [0.7, 0.77]; cap: 1 |" in md and "| 1.14 (100: mesh 8.21 [7, 9.5], MC 7.19 ± 0.19) |" in md
    assert ("below it (optimistic) in 1, above it (pessimistic) in 0: a x20 within 10: the sampled mesh 0.74, rollouts "
            "0.79 [0.76, 0.82], optimistic; its 95 % posterior interval meets the rollouts' in 1 of the 1 rows that kept "
            "one.") in md
    assert "mesh ÷ MC: a x20 1.14; its 95 % posterior interval meets the mean ± 2 SE in 1 of 1." in md
    from fracmesh import mfpt_tables

    assert mfpt_tables.POSTERIOR_NOTE in md
    assert "Monte Carlo of another case" not in md
    row["montecarlo_of"] = "the MFPT validation's (random100, 1000 rollouts, cap 500)"
    md = tables.robustness({"agents": {"a": {"20": row}}})[1]
    assert ("Monte Carlo of another case, of the same agent (by name, or by the published selection of its seed), "
            "strength and push distribution, with a higher cap and at least as many rollouts (mc_censored says how many "
            "still reached it): a x20: the MFPT validation's (random100, 1000 rollouts, cap 500).") in md
    assert "| 7.2 |" in md.split("# Per agent")[-1]  # an uncensored mean is a value...
    row["montecarlo"] = write(tmp_path, "mc2.json", {**json.load(open(mc)), "censored": 3, "lower_bound": True})
    assert "| ≥ 7.2 |" in tables.robustness({"agents": {"a": {"20": row}}})[1]  # ...a censored one a bound


def test_the_sign_test_counts_the_side_of_monte_carlo_each_estimate_falls_on():
    # 7 of 7 above: two-sided p = 2 / 2^7 = 0.0156; rows exactly at 1 are left out
    # dependent rows (one agent's strengths, one push draw): a count, no test
    assert tables.sign_text(pd.Series([1.2] * 7)) == "above it in 7 of 7 rows"
    assert tables.sign_text(pd.Series([1.2, 0.8, 1.0])) == "above it in 1 of 2 rows"


def test_mesh_cell_flags_incomplete_meshes():
    assert tables.mesh_cell(analysis(2500, complete=False)) == ">= 2500"
    assert tables.mesh_cell(analysis(12)) == "12"
    assert tables.mesh_cell(analysis(0, status="no_hop: fell")) == "n/a"


@pytest.mark.parametrize("env, cycle", [("Hopper-v5", "hop"), ("Walker2d-v5", "stride")])
def test_robustness_caption_names_the_robots_cycle(tmp_path, env, cycle):
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 1.0, "n": 10, "censored": 0})
    spec = {"env": env, "agents": {"a": {"1": {"analysis": write(tmp_path, "a.json", analysis(7)), "montecarlo": mc}}}}
    _, md = tables.robustness(spec)
    other = {"hop": "stride", "stride": "hop"}[cycle]
    assert f"apexes ({cycle}s)" in md and f"no steady {cycle} (it falls" in md and f"steady {other}" not in md


def test_table_csv_is_equal_across_last_bit_noise(tmp_path):
    """Two runs whose eigen solves differ in the last bits (BLAS threads) write the same CSV."""
    def write_with(lam, name):
        a = write(tmp_path, f"{name}.json", analysis(7, lambda2=lam, mfpt_eigen=1 / (1 - lam)))
        mc = write(tmp_path, f"{name}_mc.json", {"status": "ok", "mean": 1.0, "n": 10, "censored": 0})
        spec = {"agents": {"a": {"1": {"analysis": a, "montecarlo": mc}}}}
        tables.main("robustness", spec, str(tmp_path / f"{name}.csv"), str(tmp_path / f"{name}.md"))
        return (tmp_path / f"{name}.csv").read_text()

    one, two = write_with(0.9962974215534038, "one"), write_with(0.9962974215534033, "two")
    assert one == two and "0.9962974216" in one


def test_a_rare_first_fall_is_said_to_be_possibly_chance_and_all_fallen_strengths_order_by_mean():
    # a: 2 of 100 fall at x5 (against 0 of 100, Fisher's two-sided p = 0.497), b: first at x20; at x20 both fall
    # every time, b sooner (10 apexes) than a (23.5): the other order
    df = pd.DataFrame({"agent": ["a", "a", "b", "b"], "strength": [5.0, 20.0, 5.0, 20.0],
                       "n_states": [2.0, 5.0, 3.0, 4.0], "failure_fraction": [0.0, 0.1, 0.0, 0.2],
                       "mc_mean": [99.0, 23.5, 100.0, 10.0], "mc_n": [100] * 4, "mc_censored": [98, 0, 100, 0],
                       "verdict": ["-"] * 4})
    text = tables.onset_findings(tables.failure_onset(df), df)
    assert ("- Rollouts first fall at: a x5 (2 of 100 rollouts; against 0 of 100, Fisher's p = 0.5: a fall this rare "
            "could be chance); b x20 (100 of 100 rollouts).") in text
    assert "the order by how long they last can differ: mean apexes to a fall, soonest first, x20: b 10, a 23.5." in text


def test_robustness_findings_order_the_agents_by_where_rollouts_first_fall():
    df = pd.DataFrame({"agent": ["a"] * 2 + ["b"] * 2 + ["c"], "strength": [1.0, 10.0, 1.0, 10.0, 1.0],
                       "n_states": [2.0, 5.0, 3.0, 4.0, 3.0], "failure_fraction": [0.0, 0.1, 0.0, 0.0, 0.0],
                       "mc_mean": [50.0, 9.0, 40.0, 50.0, 50.0], "mc_n": [10] * 5, "mc_censored": [10, 0, 4, 10, 10],
                       "verdict": ["-", "-", "FALSE-SAFE", "-", "-"]})
    text = tables.onset_findings(tables.failure_onset(df), df)
    assert ("- Rollouts first fall at: b x1 (6 of 10 rollouts); a x10 (10 of 10 rollouts). An order of these agents, "
            "each one seed") in text
    # no strength at which two agents' rollouts all fell: no order by mean, and the sentence ends there
    assert "not of their regimes, on the strengths tried.\n" in text
    assert "- No rollout fell up to the strongest push tried: c." in text
    assert "- FALSE-SAFE (the mesh never fails, rollouts fall): b x1." in text
    # a's x10 row: mesh 18 against Monte Carlo 9 (uncensored): optimistic; 10 rollouts capped at 60 resolve ~200
    df["mfpt_exact_seeds"] = [None, 18.0, None, None, None]
    df["mc_cap"], df["mc_stderr"] = 60, 2.0
    text = tables.onset_findings(tables.failure_onset(df), df)
    assert ("- The mesh's exact MFPT on its own push set against Monte Carlo, where both are finite and the rollouts last 2 "
            "apexes or more (1 row): it is above Monte Carlo's mean + 2 standard errors in 1 (optimistic, the unsafe "
            "side), below its mean - 2 SE in 0, within them in 0; mesh ÷ MC is 2, above it in 1 of 1 rows (rows of one "
            "agent share it, and every row's mesh is built on the same draw of the profile's pushes, so they share that "
            "draw's error: the rows are not independent, and the count is not a test; the draws below vary the draw). "
            "No row") in text
    df["exact_lo"], df["exact_hi"] = [None, 8.0, None, None, None], [None, 30.0, None, None, None]  # [8, 30] meets 9 ± 4
    assert ("within them in 0; its 95 % interval (1 row) above Monte Carlo's mean + 2 standard errors in 0 (optimistic, "
            "the unsafe side), below its mean - 2 SE in 0, meeting them in 1; mesh ÷ MC") in tables.onset_findings(
        tables.failure_onset(df), df)
    df["exact_hi"] = [None, 15.0, None, None, None]  # the point 18 above its own interval [8, 15]: the interval's ratio
    assert ("mesh ÷ MC is 2 [×0.889–1.67] (the point lies above its own 95 % interval in 1 row, its ratio an overstatement: the "
            "interval's, a x10: ×0.889–1.67), above it") in tables.onset_findings(tables.failure_onset(df), df)
    df["exact_hi"] = [None, 30.0, None, None, None]
    df["mc_stderr"] = 5.0  # 18 against 9 ± 2 x 5: within Monte Carlo's own noise
    assert "in 0 (optimistic, the unsafe side), below its mean - 2 SE in 0, within them in 1;" in tables.onset_findings(
        tables.failure_onset(df), df)
    # no fall in 600 apexes: below 3.689 / 600 = 0.0061 per apex (exact 95 %), an MFPT above ~163 looks like never
    assert "a strength with no fall bounds the fall rate below 0.0061 per apex" in text and "above ~163 cannot" in text


def test_the_sweep_counts_agents_that_fall_at_once_apart_flags_bounded_ratios_and_judges_the_draws():
    nan = float("nan")
    df = pd.DataFrame({"agent": ["a", "a", "sac", "b"], "strength": [20.0, 30.0, 1.0, 30.0],
                       "mfpt_exact_seeds": [27.0, 11.7, 1.5, 1895.0], "mc_mean": [22.1, 7.8, 1.3, 43.8],
                       "mc_stderr": [1.9, 0.6, 0.05, 3.4], "mc_n": [100] * 4, "mc_censored": [0, 0, 0, 14],
                       "mc_cap": [100] * 4,
                       # over the draws: a x20 1.13x [0.88, 1.45] of 22.1 meets it; a x30 1.3x [1.1, 1.6] is above
                       "draws_over": [25.0, 10.1, 1.5, float("inf")], "draws_over_lo": [19.5, 8.6, 1.45, nan],
                       "draws_over_hi": [32.0, 12.5, 1.55, nan]})
    text = "\n".join(tables.mesh_against_mc(df))
    # own draw: 27 > 22.1 + 3.8 and 11.7 > 7.8 + 1.2: both optimistic
    assert "(2 rows): it is above Monte Carlo's mean + 2 standard errors in 2" in text
    # over the draws: 25 within 22.1 ± 3.8, 10.1 above 9.0; the intervals: [19.5, 32] meets, [8.6, 12.5] meets 7.8 ± 1.2
    assert ("Over the draws of its push set (the geometric mean, 2 rows with a finite one) the estimate is above Monte "
            "Carlo's mean + 2 standard errors in 1 (optimistic, the unsafe side), below its mean - 2 SE in 0, within them "
            "in 1, its interval between draws above Monte Carlo's mean + 2 standard errors in 0") in text
    assert "meeting them in 2; ÷ MC ranges 1.13–1.29" in text
    # the extremes of the own draw's ratios (11.7 / 7.8 = 1.5, 27 / 22.1 = 1.22) with their intervals' ratios
    df["exact_lo"], df["exact_hi"] = [13.0, 5.0, nan, nan], [60.0, 20.0, nan, nan]
    assert "mesh ÷ MC ranges 1.22 [×0.588–2.71]–1.5 [×0.641–2.56], above it" in "\n".join(tables.mesh_against_mc(df))
    assert ("- The 1 row whose rollouts fall within 2 apexes on average (sac x1): the mesh is above Monte Carlo's mean + "
            "2 standard errors in 1") in text
    # 14 of 100 censored at 100: fit 43.8 x 100 / 86 = 50.9, its interval far below 1895
    assert ("- A bounded ratio, not counted above: b x30, mesh 1895 against Monte Carlo ≥ 43.8 (14 of 100 rollouts "
            "censored), so mesh ÷ MC ≤ 43.3; against the constant-rate fit of its falls (50.9 [") in text
    assert "the mesh is above the fit's interval (optimistic, if the rate is constant)." in text


def _table_one_spec(tmp_path, sizes, tag=""):
    return {r: {str(s): {"0.4": write(tmp_path, f"{tag}{r}{s}.json", analysis(v))} for s, v in enumerate(vals)}
            for r, vals in sizes.items()}


def test_table_one_tests_the_equal_training_control_seed_by_seed(tmp_path):
    """standard_long (as many plain-reward epochs as fractal) against fractal: paired by seed."""
    sizes = {"standard": [100, 120, 140], "fractal": [10, 20, 30], "standard_long": [50, 15, 60]}
    df, md = tables.mesh_sizes({"boxes": [0.4], "regimes": _table_one_spec(tmp_path, sizes)})
    frac = df[df.regime == "fractal"].iloc[0]
    # differences 40, -5, 30: ranks 3, 1, 2 -> W- = 1, exact two-sided p = 2 * 2 / 8 = 0.5
    assert frac["p_standard_long_vs_fractal"] == pytest.approx(0.5)
    assert "| standard long vs fractal | Wilcoxon (paired) | 0.5 /" in md
    assert "- standard long vs fractal: fractal's geometric mean is below standard long's at 1 of 1 boxes." in md
    assert "standard vs standard noise" not in md  # a comparison is tested only where the table has both regimes
    # a regime with fewer seeds so far (ars.regime_seeds): its missing seeds are "-", the row as wide as the header
    sizes["standard_long"] = sizes["standard_long"][:2]
    md = tables.mesh_sizes({"boxes": [0.4], "regimes": _table_one_spec(tmp_path, sizes)})[1]
    assert "| standard_long | 0.4 | 50 | 15 | - |" in md and "| Training | d | s0 | s1 | s2 |" in md
    # a paired comparison orders the seeds both regimes have: standard long's one seed (15) against fractal's s0
    # (10), not against fractal's three-seed mean (18.2, which is above 15)
    sizes["standard_long"] = [15]
    md = tables.mesh_sizes({"boxes": [0.4], "regimes": _table_one_spec(tmp_path, sizes)})[1]
    assert ("- standard long vs fractal (paired: over the 1 seed both have, s0): fractal's geometric mean is below "
            "standard long's at 1 of 1 boxes.") in md


def test_pooled_table_one_says_what_the_common_scale_changes(tmp_path):
    own = {"standard": [100, 120, 140], "fractal": [10, 20, 30]}
    pooled = {"standard": [10, 12, 14], "fractal": [20, 30, 40]}  # in common units fractal is the larger
    pool = write(tmp_path, "pool.json", {"kind": "pooled_scale", "agents": ["standard_s0", "fractal_s0"], "mu": [0.0], "sigma": [0.5]})
    spec = {"boxes": [0.4], "regimes": _table_one_spec(tmp_path, pooled, "p"), "per_agent": _table_one_spec(tmp_path, own),
            "pool": pool}
    _, md = tables.mesh_sizes(spec)
    assert md.startswith("# Table I in one scale: every agent boxed in the pooled statistics of the 2 agents of "
                         "standard, fractal (fracmesh.scales)")
    # three seeds a regime: no test can pass Holm, so the flip is between orders the data cannot tell apart
    assert ("The common scale changes the order of standard vs fractal. At the boxes where it flips no test is "
            "significant at 0.05 after Holm in either scale (raw p 0.25): neither order was established") in md
    # the paper's means are in each agent's own scale: the pooled table sets nothing against them
    assert "against the paper's means" not in md and "against the paper's means" in tables.mesh_sizes(
        {"boxes": [0.4], "regimes": spec["per_agent"]})[1]
    assert ("- standard vs fractal: the second's geometric mean is below at 1 of 1 boxes in each agent's own scale, "
            "0 of 1 in the pooled scale (the order flips at 0.4).") in md
    # both scales ask the one question: Holm over their 2 tests together doubles the smallest p (0.25)
    assert ("- Tests significant at 0.05 after Holm: 0 in the own scales, 0 in the pooled scale; with Holm over both "
            "scales' 2 tests as one family (the same questions asked in two scales): 0, the smallest adjusted p 0.5.") in md
    spec["per_agent"] = spec["regimes"]
    assert "The common scale changes no comparison's order at any box." in tables.mesh_sizes(spec)[1]
    # the table rule's name for it (rules/common.smk TABLE_SPECS) is one the table command knows
    tables.main("mesh_sizes_pooled", spec, str(tmp_path / "t.csv"), str(tmp_path / "t.md"))
    assert (tmp_path / "t.md").read_text().startswith("# Table I in one scale")


def test_table_two_on_every_seed_recovers_known_dimensions_and_tests_seed_by_seed(tmp_path, monkeypatch):
    """Meshes of exactly N = 10 (1/box)^D: the fit returns D; fractal noise lower at every seed."""
    boxes = [0.4, 0.3, 0.2, 0.1]
    dims = {"standard_noise": [3.0, 3.5, 4.0], "fractal_noise": [2.0, 2.5, 3.0]}

    def agent(tag, d):
        return {"trajectory": write(tmp_path, f"t{tag}.json", {"trajectory_dim": d / 2, "trajectory_dim_se": 0.01}),
                "analyses": {str(b): write(tmp_path, f"{tag}_{b}.json", analysis(int(round(10 * (1 / b) ** d * 1000))))
                             for b in boxes}}

    per_seed = {r: {str(s): agent(f"{r}{s}", d) for s, d in enumerate(ds)} for r, ds in dims.items()}
    spec = {"agents": {"best_fractal_noise": {**agent("best", 2.0), "regime": "fractal_noise"}}, "per_seed": per_seed,
            "per_seed_order": ["standard_noise", "fractal_noise"]}
    df, md = tables.mesh_dims(spec)
    seeds = df[df.kind == "seed"].set_index("agent")
    assert seeds.loc["fractal_noise_s1", "reachable_dim"] == pytest.approx(2.5, abs=1e-3)
    means = df[df.kind == "regime mean"].set_index("agent")
    assert len(means) == 2  # one row per regime, both dimensions on it
    mean = means.loc["standard_noise"]
    assert mean.trajectory_dim == pytest.approx(1.75)
    # the 95 % t interval of 3, 3.5, 4: 3.5 -+ t(0.975, 2) 0.5 / sqrt(3) = 3.5 -+ 4.3027 * 0.28868
    assert mean.reachable_dim == pytest.approx(3.5, abs=1e-3)
    assert (mean.reachable_dim_lo, mean.reachable_dim_hi) == pytest.approx((2.2579, 4.7421), abs=2e-3)
    assert "## Table II on every seed: 4 boxes, 0.4, 0.3, 0.2, 0.1 (4x)" in md
    # three pairs of one sign: exact two-sided Wilcoxon p = 0.25, Holm over the two columns 0.5
    assert "- reachable dim: n = 3, p = 0.25 (Holm 0.5)" in md
    assert ("- reachable dim: fractal noise's mean 2.5 is below standard noise's 3.5 (p = 0.25, Holm 0.5; every seed's "
            "pair in the same direction, the smallest p 3 pairs allow).") in md
    # one seed of the paper's against our 3 (2, 2.5, 3): the prediction interval 2.5 ± 4.303 x 0.5 x sqrt(4/3)
    assert ("- fractal noise reachable dim against the paper's 3.16 (its best seed, at its own pushes and boxes): outside "
            "our seeds' range [2, 3], inside the 95 % prediction interval of one more of our seeds [0.0159, 4.98]") in md
    assert "| fractal_noise | 3 | 1.25 [" in md and "(1.16) |" in md  # trajectory mean with the paper's beside it
    assert [line.endswith("| 4 of 4 |") for line in md.splitlines() if line.startswith("| fractal_noise_s1 |")] == [True]
    best = [line for line in md.splitlines() if line.startswith("| best_fractal_noise |")]  # the best agent's row too
    assert "| meshes fitted |" in md and len(best) == 1 and "| 4 of 4 |" in best[0]
    # a single-state mesh (the floor) and an incomplete one (a lower bound) are left out of the fit, and named
    a = per_seed["fractal_noise"]["0"]["analyses"]
    a["0.4"], a["0.1"] = write(tmp_path, "one.json", analysis(1)), write(tmp_path, "cap.json", analysis(9999, complete=False))
    assert "| 2 of 4; left out: 0.4 (1 state), 0.1 (incomplete) |" in tables.mesh_dims(spec)[1]
    # the best agent is seed 0 (its selection file): its dimension here (2.4, other pushes and boxes) against the
    # same agent's 2 on every seed: moved 0.4, against 1 between the regimes' means; and against the paper's 3.16
    spec["profile"], spec["per_seed_profile"] = "random100", "linear25"
    spec["agents"]["best_fractal_noise"] = {**agent("best", 2.4), "regime": "fractal_noise",
                                            "choice": write(tmp_path, "choice.json", {"best": "fractal_noise_s1"})}
    md = tables.mesh_dims(spec)[1]
    assert ("- One agent, two settings: fractal_noise_s1's reachable dim is 2.4 here and 2.5 in Table II on every seed "
            "(linear25 pushes, boxes 0.4–0.1): the push set and box range move it by 0.1, against 1 between the regimes' "
            "means there.") in md
    assert ("- best_fractal_noise (it is fractal_noise_s1; random100 pushes, 4 boxes 0.4–0.1: Table II's setting, over "
            "a narrower box range than the paper's): trajectory dim") in md
    assert "trajectory dim 1.2 ± 0.01 against the paper's 1.16 (4.0 se above, the least-squares se, which understates)" in md
    # within half a unit of the paper's last printed digit (1.16: +- 0.005) no z is shown: its rounding decides
    spec["agents"]["best_fractal_noise"] = {**agent("best2", 2.326), "regime": "fractal_noise"}  # trajectory 1.163
    assert "trajectory dim 1.16 ± 0.01 against the paper's 1.16 (within the paper's rounding)" in tables.mesh_dims(spec)[1]
    # a value printed with a trailing zero keeps its decimals: 1.160 is rounded to +- 0.0005, and 1.163 is 0.3 se above
    monkeypatch.setitem(tables.PAPER_MESH_DIMS, "fractal_noise", ("1.160", "3.16"))
    assert "trajectory dim 1.16 ± 0.01 against the paper's 1.160 (0.3 se above, the least-squares se" in tables.mesh_dims(spec)[1]
    # a paper value equal to our range's end as printed is at its edge, not outside it
    assert tables._against(1.16, 1.16026, 1.34) == "at the edge of" and tables._against(1.15, 1.16026, 1.34) == "outside"


def test_a_mesh_that_fails_on_its_own_pushes_but_never_on_another_draw_is_false_safe_there(tmp_path):
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 43.8, "stderr": 3.4, "n": 100, "censored": 14, "cap": 100})
    own = write(tmp_path, "own.json", analysis(59, mfpt_exact_seeds=1895.0, mfpt_exact_ci=[36.0, 2580.0], never_fail=0))
    never = write(tmp_path, "never.json", analysis(60, mfpt_exact_seeds=None, mfpt_exact_ci=[50.0, 900.0], never_fail=3))
    fails = write(tmp_path, "fails.json", analysis(61, mfpt_exact_seeds=111.0, mfpt_exact_ci=[60.0, 200.0], never_fail=0))
    spec = {"agents": {"a": {"30": {"analysis": own, "montecarlo": mc, "draws": [fails, never]}}}}
    df, md = tables.robustness(spec)
    # the own interval [36, 2580] is 72x wide; the censored Monte Carlo (a lower bound 43.8) bounds no ratio of 1895
    assert df.verdict.tolist() == ["interval 72x wide, FALSE-SAFE on 1 of 3 draws"]
    assert "- FALSE-SAFE (the mesh never fails, rollouts fall): none." in md
    assert "- FALSE-SAFE on another draw of the push set only (the own mesh fails, some other draw's never does, " \
           "rollouts fall): a x30 (1 of 3 draws)." in md
    assert "| ∞ (1 of 3 draws never fail) |" in md
    # every draw fails: no clause, and the estimate over the draws is finite
    spec["agents"]["a"]["30"]["draws"] = [fails, fails]
    df, md = tables.robustness(spec)
    assert df.verdict.tolist() == ["interval 72x wide"] and "FALSE-SAFE on" not in md and pd.notna(df.draws_over[0])


def test_the_sweep_gives_falls_per_apex_from_monte_carlo_with_or_without_a_fall(tmp_path):
    # 4 falls in 10 rollouts of mean 100 apexes: 0.004 [0.0011, 0.010], P(fall within 100) = 1 - e^-0.4 = 33 %
    fell = write(tmp_path, "mc.json", {"status": "ok", "mean": 100.0, "stderr": 5.0, "n": 10, "censored": 6, "cap": 150})
    none = write(tmp_path, "none.json", {"status": "ok", "mean": 100.0, "stderr": 0.0, "n": 100, "censored": 100, "cap": 100})
    a = write(tmp_path, "a.json", analysis(7, mfpt_exact_seeds=None, never_fail=7))
    spec = {"agents": {"a": {"1": {"analysis": a, "montecarlo": none}, "30": {"analysis": a, "montecarlo": fell}}}}
    df, md = tables.robustness(spec)
    assert df.fall_rate.tolist() == [0.0, pytest.approx(0.004)]
    assert "| 0 (< 0.000369) |" in md and "| 0.004 [0.0011, 0.01] |" in md
    # the pushes in newtons, where the spec names the profile: 5-15 N at x1, 150-450 N at x30
    spec["profile"] = {"kind": "random_xz", "n": 25, "low": 5.0, "high": 15.0, "seed": 0}
    df = tables.robustness(spec)[0]
    assert df["push (N)"].tolist() == ["5–15", "150–450"]
    assert tables.push_newtons({"kind": "linear", "low": -15.0, "high": 15.0, "axis": "x"}, 2.0) == "±30 (x)"
    del spec["profile"]
    assert "- Falls per apex at x1, from Monte Carlo" in md and "a < 0.00037 (< 4%)." in md
    assert "- Falls per apex at x30, from Monte Carlo" in md and "a 0.004 [0.0011, 0.01] (33%)." in md
    header = next(ln for ln in md.split("# Per agent and strength")[1].splitlines() if ln.startswith("| agent |"))
    assert "mc_cap" in header and "mc_lost_apex" not in header  # not recorded: no column
    # a Monte Carlo that counted its lost apexes (1 of its 4 failures): the column appears
    write(tmp_path, "mc.json", {"status": "ok", "mean": 100.0, "stderr": 5.0, "n": 10, "censored": 6, "cap": 150,
                                "lost_apex": 1})
    df, md = tables.robustness(spec)
    assert df.mc_lost_apex.tolist()[1] == 1 and "| mc_lost_apex |" in md


def test_the_sweep_compares_the_chance_of_a_fall_within_the_cap_of_mesh_and_rollouts(tmp_path):
    # 86 of 100 rollouts fell within the cap of 100 apexes: 0.86 [0.78, 0.921]. Meshes: one never fails (0:
    # optimistic), one gives 0.85 (inside), one 0.99 at that cap (above); an incomplete mesh has no chain
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 60.0, "stderr": 3.0, "n": 100, "censored": 14, "cap": 100})
    fw = lambda p: {"apexes": [10, 100, 500], "p": [0.1, p, 1.0]}  # noqa: E731
    rows = {"1": analysis(9, mfpt_exact_seeds=None, never_fail=9, fall_within=fw(0.0)),
            "5": analysis(9, mfpt_exact_seeds=55.0, never_fail=0, fall_within=fw(0.85)),
            "10": analysis(9, mfpt_exact_seeds=20.0, never_fail=0, fall_within=fw(0.99)),
            "20": analysis(2500, complete=False)}
    spec = {"agents": {"a": {s: {"analysis": write(tmp_path, f"a{s}.json", r), "montecarlo": mc} for s, r in rows.items()}}}
    df, md = tables.robustness(spec)
    assert df.p_fall_mesh.tolist()[:3] == [0.0, 0.85, 0.99] and pd.isna(df.p_fall_mesh[3])
    assert df.p_fall_mc_lo[0] == pytest.approx(0.776, abs=1e-3) and df.p_fall_mc_hi[0] == pytest.approx(0.921, abs=1e-3)
    # no survival counts in the summary: k is the cap
    assert "| 0 · 0.86 [0.78, 0.921] (100) |" in md and "| 0.85 · 0.86 [0.78, 0.921] (100) |" in md
    assert "| n/a · 0.86 [0.78, 0.921] (100) |" in md
    assert ("Where some but not all rollouts fell within k (3 rows), the mesh's lies inside the rollouts' exact 95 % "
            "interval in 1, below it (optimistic) in 1, above it (pessimistic) in 1: a x1 within 100: mesh 0, rollouts "
            "0.86 [0.78, 0.921], optimistic; a x5 within 100: mesh 0.85, rollouts 0.86 [0.78, 0.921], inside; a x10 "
            "within 100: mesh 0.99, rollouts 0.86 [0.78, 0.921], pessimistic. Where none or all fell (0 rows), the mesh "
            "agrees in 0") in md
    # with them, k is the largest counted horizon not above the mean of 60 apexes: 50 (40 of 100 fell within it)
    write(tmp_path, "mc.json", {"status": "ok", "mean": 60.0, "stderr": 3.0, "n": 100, "censored": 14, "cap": 100,
                                "falls_within": {"apexes": [10, 20, 50, 100], "falls": [5, 15, 40, 86]}})
    for s_, r in rows.items():
        if r.get("fall_within"):
            r["fall_within"] = {"apexes": [10, 50, 100], "p": [0.1, 0.41, 0.9]}
        write(tmp_path, f"a{s_}.json", r)
    df = tables.robustness(spec)[0]
    assert df.p_fall_k.tolist()[:3] == [50] * 3 and df.p_fall_mc[0] == 0.4 and df.p_fall_mesh[0] == 0.41
    assert "{no_gait" not in md  # the note names the gait, not its code
    # a cap the analysis did not compute the chance at: no mesh value, never a neighbouring horizon's
    write(tmp_path, "mc.json", {"status": "ok", "mean": 60.0, "stderr": 3.0, "n": 100, "censored": 14, "cap": 150})
    assert tables.robustness(spec)[0].p_fall_mesh.isna().all()


def test_the_mfpt_note_says_where_its_chains_start_read_from_their_analyses():
    from fracmesh import mfpt_tables

    published = mfpt_tables.note([{"_start": mfpt_tables.chain_start({"status": "ok"})}])  # from before the field
    assert "averaged over the seed boxes (each seed box once; the Monte Carlo starts round robin over" in published
    weighted = mfpt_tables.note([{"_start": "seed_states"}, {"_start": None}])
    assert "boxes (each seed box weighted by the seed states in it, as the rollouts start; the Monte" in weighted
    assert mfpt_tables.start_text(["seed_states", "seed_boxes"]).startswith("each seed box once; in others, each seed box w")


def test_the_baselines_table_flags_agents_whose_mesh_fails_in_most_transitions(tmp_path):
    # an agent that hops but falls: 11 of 12 transitions fail at the finest box, MFPT 1.5 [1.4, 1.7] apexes; one
    # that never fails; one whose finest mesh is incomplete (no share, no MFPT)
    from fracmesh import atomic

    def agent(name, finest):
        seeds = str(tmp_path / f"{name}.npz")
        atomic.save_npz(seeds, {"kind": "seeds", "eval_return": 1000.0, "status": "ok"})
        return {"seeds": seeds, "source": "test", "policy": "p.npz",
                "trajectory": write(tmp_path, f"{name}_t.json", {"trajectory_dim": 1.2}),
                "analyses": {"0.2": write(tmp_path, f"{name}_2.json", analysis(8, failure_fraction=0.9)),
                             "0.1": write(tmp_path, f"{name}_1.json", finest)}}

    spec = {"agents": {
        "faller": agent("faller", analysis(12, failure_fraction=11 / 12, mfpt_exact_seeds=1.5, mfpt_exact_ci=[1.4, 1.7],
                                           never_fail=0)),
        "safe": agent("safe", analysis(235, failure_fraction=0.0, mfpt_exact_seeds=None, mfpt_exact_ci=[310.0, 9e3],
                                       never_fail=235)),
        "big": agent("big", analysis(2706, complete=False))}}
    df, md = tables.baselines(spec)
    assert df["failing_0.1"].tolist() == ["92%", "0%", "n/a"]
    assert df["mfpt_0.1"].tolist() == ["1.5 [1.4, 1.7]", "∞ (never fails; ≥ 310)", "n/a"]
    assert ("- Falling under Table I's pushes (more than 50% of the finest mesh's transitions fail): faller (92% at 0.1, "
            "MFPT 1.5 [1.4, 1.7] apexes). Their small meshes") in md
    assert "Falling with no push" not in md and set(df.gait) == {"hops"}
    assert df["rollouts"].tolist() == ["no Monte Carlo"] * 3
    assert "No Monte Carlo of this page checks the ∞ of safe." in md
    # the safe agent's rollouts: none fall at x1, 4 of 100 at x5 (the weakest strength with a fall), all at x30
    runs = [(1, 100), (30, 0), (5, 96)]  # (strength, rollouts censored at the cap of 100)
    spec["agents"]["safe"]["montecarlo"] = [
        {"profile": "random25", "strength": str(st), "path": write(tmp_path, f"mc{st}.json", {
            "status": "ok", "n": 100, "censored": cens, "cap": 100, "mean": 50.0})} for st, cens in runs]
    df, md = tables.baselines(spec)
    assert df.set_index("agent").rollouts["safe"] == "x5 random25: 4 of 100 fell within 100 apexes"
    assert ("With fresh random pushes these agents' rollouts fall, at the weakest strength at which any did: safe (x5 "
            "random25: 4 of 100 fell within 100 apexes).") in md and "No Monte Carlo" not in md
    skipped = [{"profile": "random25", "strength": "5", "path": write(tmp_path, "skip.json", {"status": "skipped"})}]
    df, md = tables.baselines({"agents": {"safe": {**spec["agents"]["safe"], "montecarlo": skipped}}})
    assert df.rollouts.tolist() == ["no Monte Carlo"] and "No Monte Carlo of this page checks the ∞ of safe." in md
    spec["agents"]["safe"]["montecarlo"] = spec["agents"]["safe"]["montecarlo"][:1]  # only x1, where none fell
    df, md = tables.baselines(spec)
    assert df.set_index("agent").rollouts["safe"] == "none of 100 fell (x1)" and "∞ at the finest box" not in md
    del spec["agents"]["faller"]
    assert "fail): none." in tables.baselines(spec)[1]
    # an agent whose undisturbed trajectory ends in a fall hops, then falls: said in its gait and a sentence
    spec["agents"]["safe"]["trajectory"] = write(tmp_path, "slow_t.json", {"trajectory_dim": 1.4, "fell": True, "length": 1075})
    df, md = tables.baselines(spec)
    assert df.set_index("agent").gait["safe"] == "hops, then falls unpushed"
    assert ("- Falling with no push at all (the trajectory-dimension run's undisturbed episode, from its one start, ends in "
            "a fall): safe (its episode fell after 1075 steps).") in md


def test_a_convergence_case_of_a_best_agents_seed_is_named_as_both(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 50.0, "stderr": 1.0, "n": 100, "censored": 0, "cap": 500})
    case = _case(tmp_path, mc, {"0.9": analysis(10, mfpt_exact_seeds=48.0, mfpt_exact_ci=[44.0, 52.0], never_fail=0)})
    spec = {"cases": [case], "choices": {"best_x": write(tmp_path, "sel.json", {"best": "a"}),
                                         "best_y": write(tmp_path, "sel2.json", {"best": "b"})}}
    df, md = mfpt_tables.convergence(spec)
    assert "a (= best_x) x30: box 0.9: 0.96 (hit)" in md
    assert df.agent.tolist() == ["a"] and df.same_as.tolist() == ["best_x"]  # the CSV keeps the id
    # both names as cases: each is shown with the other
    spec["cases"].append({**case, "agent": "best_x"})
    assert "best_x (= a) x30" in mfpt_tables.convergence(spec)[1]
    del spec["choices"]
    df = mfpt_tables.convergence(spec)[0]
    assert df.agent.tolist() == ["a", "best_x"] and df.same_as.isna().all()


def test_the_mfpt_findings_split_the_paper_estimates_miss_at_its_push_set(tmp_path):
    """Fresh pushes: 50 apexes; the mesh's own pushes only: 20 (factor 0.40); the mesh's exact MFPT 16 at box 0.9
    and 10 at 0.7, so 16 / 20 = 0.80 and 10 / 20 = 0.50 of the rest: 0.40 x 0.80 = 0.32 = 16 / 50. A censored
    push-set run bounds the push set's factor below and the mesh's part above; a skipped one gives no sentence."""
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 50.0, "stderr": 1.0, "n": 1000, "censored": 0, "cap": 500})
    per_box = {"0.9": analysis(10, mfpt_exact_seeds=16.0, mfpt_exact_ci=[12.0, 20.0], never_fail=0),
               "0.7": analysis(30, mfpt_exact_seeds=10.0, mfpt_exact_ci=[8.0, 12.0], never_fail=0)}
    case = _case(tmp_path, mc, per_box)
    case["montecarlo_pushset"] = {"p": write(tmp_path, "ps.json", {"status": "ok", "mean": 20.0, "n": 100, "cap": 500,
                                                                   "censored": 0, "lower_bound": False})}
    md = mfpt_tables.validation({"cases": [case]})[1]
    assert ("a x30: rollouts drawing only the mesh's own p pushes fall after 20 apexes against 50 with fresh pushes, "
            "a factor 0.40 from the push set alone; the mesh ÷ those rollouts (the rest of the ratio): box 0.9: 0.80, "
            "box 0.7: 0.50.") in md
    assert "box 0.9: 0.32, box 0.7: 0.20" in md  # the product: estimate ÷ Monte Carlo, as the verdicts give it
    case["montecarlo_pushset"] = {"p": write(tmp_path, "ps.json", {"status": "ok", "mean": 400.0, "n": 100, "cap": 500,
                                                                   "censored": 60, "lower_bound": True})}
    assert "fall after ≥ 400 apexes against 50 with fresh pushes, a factor ≥ 8.00" in mfpt_tables.validation(
        {"cases": [case]})[1]
    case["montecarlo_pushset"] = {"p": write(tmp_path, "ps.json", {"status": "skipped", "why": "censored"})}
    assert "push set alone" not in mfpt_tables.validation({"cases": [case]})[1]
    # the paper's own estimate stands beside a Hopper's (the default robot), not beside another robot's
    assert "the paper's own" in mfpt_tables.validation({"cases": [case]})[1]
    assert "the paper's own" not in mfpt_tables.validation({"env": "Walker2d-v5", "cases": [case]})[1]


def test_the_mfpt_findings_hold_the_papers_own_estimate_to_the_same_rule():
    """The paper's 110.2 against 85 (sd 80, 2500 rollouts: SE 1.6) is 1.30 of it: outside 15 % and outside 85 ± 3.2;
    an estimate of 90 against the same rollouts would be within 15 % but still outside the mean ± 2 SE."""
    from fracmesh import mfpt_tables

    assert mfpt_tables.paper_validation_sentence() == (
        "- **the paper's own** (its fractal noise agent at its pushes; no interval given): 1/(1 - λ₂) = 110.2 against a "
        "Monte Carlo mean of 85 ± 1.6 (sd 80 over 2500 rollouts), 1.30 of it: outside 15% of Monte Carlo and outside "
        "its mean ± 2 SE (the point, for want of an interval), so by this table's rule no hit.")
    near = mfpt_tables.paper_validation_sentence(paper={**mfpt_tables.PAPER_VALIDATION, "estimate": 90.0})
    assert "1.06 of it: within 15% of Monte Carlo and outside its mean ± 2 SE (the point, for want of an interval), so by this table's rule no hit" in near
    hit = mfpt_tables.paper_validation_sentence(paper={**mfpt_tables.PAPER_VALIDATION, "estimate": 86.0})
    assert hit.endswith("within 15% of Monte Carlo and within its mean ± 2 SE (the point, for want of an interval), so by "
                        "this table's rule a hit.")


def test_the_trust_rule_counts_why_each_sampled_estimate_fails_it():
    """Three sampled estimates: converged with a 1.5x interval (passes), unresolved with a 4x interval, and one that
    never fails (no finite estimate, so its interval's width is not counted as a reason) at the coarsest box."""
    from fracmesh import mfpt_tables

    def row(box, exact, ci, converged):
        return {"estimator": "sampled", "agent": "a", "strength": 30.0, "box": box, "mfpt_exact_seeds": exact,
                "_ci": ci, "converged": converged, "false_safe": False, "exact_over_mc": exact / 50 if exact else None,
                "covers_mc": True}

    rows = [row(1.0, None, [80.0, 900.0], None), row(0.7, 40.0, [20.0, 80.0], "unresolved"),
            row(0.5, 50.0, [40.0, 60.0], "converged")]
    text = mfpt_tables.trust_guide(rows)
    assert "Of the 3 estimates above, 1 pass this rule; 1 of those have a finite Monte Carlo mean" in text
    assert ("The 2 sampled estimates that fail it fail on: no convergence shown (not converged, unresolved, or the "
            "coarsest box) 2, a finite estimate's interval wider than 2x 1, infinite 1 (an estimate can fail on "
            "several).") in text


def test_the_common_scale_says_where_it_picks_another_best_seed(tmp_path):
    """Standard's smallest mesh at 0.1 is seed 3 in the own scales; in the pooled one seed 0's 30 states are capped,
    so seed 10 (35, complete) is picked, as select-best would (complete first, then states; not seed '10' < '2' by
    name). Fractal: seed 1 in both (a tie at 10 goes to the first seed). The control has no best agent."""
    def regimes(sizes):
        return {r: {s: {"0.1": write(tmp_path, f"{id(sizes)}{r}{s}.json", analysis(n, complete=c))}
                    for s, (n, c) in seeds.items()} for r, seeds in sizes.items()}

    own = regimes({"standard": {"0": (50, True), "3": (40, True), "10": (45, True)},
                   "fractal": {"1": (10, True), "2": (10, True)}, "standard_long": {"0": (5, True), "3": (9, True)}})
    pooled = regimes({"standard": {"0": (30, False), "3": (40, True), "10": (35, True)},
                      "fractal": {"1": (12, True), "2": (20, True)}, "standard_long": {"0": (9, True), "3": (5, True)}})
    best = {"box": 0.1, "regimes": ["standard", "fractal"]}
    assert tables.smallest_seed_change(own, pooled, best) == [
        "- The smallest mesh at box 0.1, by which a regime's best agent is chosen (in each agent's own scale): another "
        "seed's in the pooled scale in 1 of 2 regimes (standard s3 → s10): the best agents' analyses (Table II's, the "
        "MFPT validation, the sweep) would describe other agents in the common scale."]
    assert tables.smallest_seed_change(own, own, best)[0].endswith("in the pooled scale in 0 of 2 regimes.")


def test_table_one_reports_equal_geometric_means_as_a_tie_not_an_order(tmp_path):
    # fractal noise's seeds are fractal's in another order: equal geometric means at 0.4, below at 0.3
    sizes = {"standard": {"0.4": [100, 120, 140], "0.3": [200, 220, 240]}, "fractal": {"0.4": [10, 20, 30], "0.3": [40, 50, 60]},
             "standard_noise": {"0.4": [90, 95, 99], "0.3": [190, 195, 199]},
             "fractal_noise": {"0.4": [30, 20, 10], "0.3": [20, 25, 30]}}
    spec = {"boxes": [0.4, 0.3], "regimes": {r: {str(s): {b: write(tmp_path, f"{r}{s}_{b}.json", analysis(v[s]))
                                                          for b, v in by_box.items()} for s in range(3)}
                                             for r, by_box in sizes.items()}}
    md = tables.mesh_sizes(spec)[1]
    assert ("- fractal vs fractal noise: fractal noise's geometric mean is below fractal's at 1 of 2 boxes; the two "
            "are equal at 0.4.") in md


def test_the_scale_change_p_range_counts_strict_flips_not_moves_to_a_tie():
    # fractal vs fractal noise: below at 0.4 and 0.3 in the own scales; in the pooled one a tie at 0.4, a flip at 0.3
    def frame(geo):
        return pd.DataFrame([{"regime": r, "box": b, "geo_mean": g} for (r, b), g in geo.items()])

    own = frame({("fractal", 0.4): 10.0, ("fractal_noise", 0.4): 5.0, ("fractal", 0.3): 10.0, ("fractal_noise", 0.3): 5.0})
    pooled = frame({("fractal", 0.4): 10.0, ("fractal_noise", 0.4): 10.0, ("fractal", 0.3): 5.0, ("fractal_noise", 0.3): 10.0})
    test = lambda b, p: {"comparison": "fractal vs fractal noise", "box": b, "p_value": p, "p_holm": 1.0}  # noqa: E731
    text = tables.scale_change_findings(own, [test(0.4, 0.9), test(0.3, 0.3)], pooled, [test(0.4, 0.91), test(0.3, 0.46)])
    assert "(the order flips at 0.3); the two are equal at 0.4 in the pooled scale." in text
    assert "after Holm in either scale (raw p 0.3–0.46)" in text  # the tie's 0.9 and 0.91 are no flip's


def test_an_agents_cases_under_its_two_names_share_one_panel_only_where_their_rollouts_are_one_run(tmp_path):
    from fracmesh import mfpt_tables

    def write(name: str, rec: dict) -> str:
        path = tmp_path / name
        path.write_text(json.dumps(rec))
        return str(path)

    mc = {"status": "ok", "n": 1000, "cap": 500, "mean": 54.4, "censored": 0}
    choice = write("select.json", {"best": "fractal_noise_s3"})
    case = lambda agent, est, mc_file, s="30": {"agent": agent, "strength": s, "profile": "random100",  # noqa: E731
                                                "montecarlo": mc_file, "estimators": {est: {"0.9": "a.json"}}}
    same, other = write("mc_a.json", mc), write("mc_b.json", mc)
    spec = {"choices": {"best_fractal_noise": choice},
            "cases": [case("best_fractal_noise", "paper", same), case("fractal_noise_s3", "sampled", other),
                      case("fractal_noise_s3", "sampled", other, s="25"),  # another strength: its own panel
                      case("standard_s3", "sampled", same)]}  # another agent
    panels = mfpt_tables.panel_cases(spec)
    assert [p["agent"] for p in panels] == ["best_fractal_noise (= fractal_noise_s3)", "fractal_noise_s3 (= best_fractal_noise)",
                                            "standard_s3"]
    assert list(panels[0]["estimators"]) == ["paper", "sampled"] and panels[1]["strength"] == "25"
    write("mc_b.json", {**mc, "mean": 60.0})  # the two names' rollouts differ: two panels
    assert len(mfpt_tables.panel_cases(spec)) == 4
    spec["cases"][1]["estimators"] = {"paper": {"0.7": "b.json"}}  # an estimator in common: two panels
    write("mc_b.json", mc)
    assert len(mfpt_tables.panel_cases(spec)) == 4


def test_the_validation_sets_the_paper_estimate_on_the_pages_other_push_sets_beside_its_own(tmp_path):
    from fracmesh import mfpt_tables

    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 50.0, "stderr": 1.0, "n": 1000, "censored": 0, "cap": 500})
    case = _case(tmp_path, mc, {"0.9": analysis(200, mfpt_exact_seeds=15.0, mfpt_exact_ci=[12.0, 19.0], never_fail=0),
                                "0.7": analysis(500, mfpt_exact_seeds=16.0, mfpt_exact_ci=[13.0, 20.0], never_fail=0)})
    case["other_push_sets"] = {
        "q box 0.9": write(tmp_path, "q.json", analysis(60, mfpt_exact_seeds=1750.0, mfpt_exact_ci=[40.0, 2e3], never_fail=0)),
        "r box 1": write(tmp_path, "r.json", analysis(3, mfpt_exact_seeds=None, mfpt_exact_ci=[9.0, 99.0], never_fail=3))}
    md = mfpt_tables.validation({"cases": [case]})[1]
    assert ("- **paper**, on every push set of this page for the same agent and strength (the case's own at each box, the "
            "robustness sweep's, the convergence cases'; one distribution, other finite sets), estimate ÷ this Monte Carlo: "
            "a x30: 0.30 (p box 0.9), 0.32 (p box 0.7), 35.00 (q box 0.9), ∞ (r box 1: never fails); from 0.3x to 35x, "
            "on both sides of Monte Carlo. Where these spread beyond 15 % of each other (a x30), the size, and where it "
            "changes side the sign, of the paper estimator's error follow the push set drawn") in md
    # estimates that agree (0.98 and 1.02 of Monte Carlo, every mesh failing) draw no conclusion from the push set
    case["other_push_sets"] = {"q box 0.9": write(tmp_path, "q2.json", analysis(60, mfpt_exact_seeds=51.0,
                                                                                mfpt_exact_ci=[40.0, 60.0], never_fail=0))}
    case["estimators"]["paper"] = {"0.9": write(tmp_path, "own2.json", analysis(200, mfpt_exact_seeds=49.0,
                                                                               mfpt_exact_ci=[40.0, 60.0], never_fail=0))}
    md = mfpt_tables.validation({"cases": [case]})[1]
    assert "a x30: 0.98 (p box 0.9), 1.02 (q box 0.9); from 0.98x to 1x." in md and "follow the push set" not in md
    # an own mesh that never fails is shown as ∞, not dropped
    case["estimators"]["paper"] = {"0.9": write(tmp_path, "own3.json", analysis(3, mfpt_exact_seeds=None,
                                                                               mfpt_exact_ci=[9.0, 99.0], never_fail=3))}
    assert "a x30: ∞ (p box 0.9: never fails), 1.02 (q box 0.9)." in mfpt_tables.validation({"cases": [case]})[1]
    del case["other_push_sets"]
    assert "on every push set of this page" not in mfpt_tables.validation({"cases": [case]})[1]
