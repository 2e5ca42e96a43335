# Figures (PNG + PDF), each in the HTML report (`snakemake --report results/report.html`).

HR = config["high_res"]
MF = config["mfpt"]


def spec_mfpt():
    return {
        "strengths": {
            fmt(s): {
                "analyses": {fmt(b): analysis_path(MF["agent"], MF["profile"], s, b) for b in MF["boxes"]},
                "montecarlo": mc_path(MF["agent"], MF["profile"], s),
            }
            for s in MF["strengths"]
        }
    }


def spec_high_res():
    return {"mesh": mesh_path(HR["agent"], HR["profile"], HR["strength"], HR["box"])}


FIGURE_SPECS = {
    "mesh_sizes": lambda: {"agents": {k: v["analyses"] for k, v in spec_larger()["agents"].items()}},
    "mfpt": spec_mfpt,
    "transition_matrix": spec_high_res,
    "mass": spec_high_res,
    "pca": spec_high_res,
    "robustness": spec_robustness,
}


rule figure:
    input:
        lambda w: paths_in(FIGURE_SPECS[w.figure]()),
        code=CODE["figures"],
    output:
        png=report("results/figures/{figure}.png", caption="../report/{figure}.rst", category="Figures"),
        pdf="results/figures/{figure}.pdf",
    wildcard_constraints:
        figure="|".join(FIGURE_SPECS),
    params:
        spec=lambda w: as_json(FIGURE_SPECS[w.figure]()),
    log:
        "logs/figure/{figure}.log",
    shell:
        "fracmesh figure --which {wildcards.figure} --spec '{params.spec}' --out-png {output.png} --out-pdf {output.pdf} 2> {log}"


for _f in FIGURE_SPECS:

    rule:
        name:
            f"figure_{_f}"
        input:
            f"results/figures/{_f}.png",
            f"results/figures/{_f}.pdf",
