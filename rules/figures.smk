# Figures (PNG + PDF), each in the HTML report (`snakemake --report results/report.html`).


rule figure:
    input:
        lambda w: paths_in(FIGURE_SPECS[w.figure]()),
        code=CODE["figures"],
    output:
        png=report(res("figures/{figure}.png"), caption="../report/figure.rst", category="Figures"),
        pdf=res("figures/{figure}.pdf"),
    wildcard_constraints:
        figure="|".join(FIGURE_SPECS),
    params:
        spec=lambda w: as_json(FIGURE_SPECS[w.figure]()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("figure/{figure}.log"),
    shell:
        "fracmesh figure --which {wildcards.figure} --spec '{params.spec}' --out-png {output.png} --out-pdf {output.pdf} 2> {log}"


for _f in FIGURE_SPECS:

    rule:
        name:
            f"figure_{_f}"
        input:
            f"{RES}/figures/{_f}.png",
            f"{RES}/figures/{_f}.pdf",
