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
        "fracmesh figure --which {wildcards.figure:q} --spec {params.spec:q} --out-png {output.png:q} --out-pdf {output.pdf:q} 2> {log:q}"


for _f in FIGURE_SPECS:

    rule:
        name:
            f"figure_{_f}"
        input:
            f"{RES}/figures/{_f}.png",
            f"{RES}/figures/{_f}.pdf",
