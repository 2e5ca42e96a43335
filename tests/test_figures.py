"""Figures a reader trusts: legends name only what is drawn, and say what each marker means."""

import json

import matplotlib.pyplot as plt

from fracmesh import figures


def write(tmp_path, name, obj):
    p = tmp_path / name
    p.write_text(json.dumps(obj))
    return str(p)


def test_robustness_legend_lists_agents_with_data_and_explains_markers(tmp_path):
    fell = write(tmp_path, "mc.json", {"status": "ok", "mean": 12.0, "lower_bound": False})
    empty = write(tmp_path, "none.json", {"status": "no_hop: fell"})
    spec = {"agents": {"hops": {"1": {"analysis": write(tmp_path, "a.json", {"mfpt_exact_seeds": 10.0}),
                                      "montecarlo": fell}},
                       "no_data": {"1": {"analysis": empty, "montecarlo": empty}}}}
    fig, ax = plt.subplots()
    figures.robustness(spec, ax)
    legends = [a for a in ax.get_children() if isinstance(a, plt.matplotlib.legend.Legend)]
    texts = {lg.get_title().get_text(): [t.get_text() for t in lg.get_texts()] for lg in legends}
    assert texts["agent"] == ["hops"]
    assert "Monte Carlo, censored (lower bound)" in texts["estimate"]
    assert ax.get_ylabel() == "apexes to failure"
    plt.close(fig)


def test_mfpt_panel_says_when_there_is_no_convergence_line(tmp_path):
    one = write(tmp_path, "one.json", {"status": "ok", "n_states": 40, "lambda2": 0.9, "mfpt_eigen": 10.0,
                                       "mfpt_exact_seeds": 9.0})
    mc = write(tmp_path, "mc.json", {"status": "ok", "mean": 11.0, "stderr": 0.5, "n": 100, "censored": 0, "cap": 500})
    fig = plt.figure()
    figures.mfpt({"strengths": {"20": {"analyses": {"0.5": one}, "montecarlo": mc}}}, fig)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert any(t.startswith("no convergence line") for t in texts)
    plt.close(fig)
