# Tables (CSV + Markdown, the paper's values beside ours) and the run summary.


rule table:
    input:
        lambda w: paths_in(TABLE_SPECS[w.table]()),
        code=CODE["tables"],
    output:
        csv=res("tables/{table}.csv"),
        md=res("tables/{table}.md"),
    wildcard_constraints:
        table="|".join(TABLE_SPECS),
    params:
        spec=lambda w: as_json(TABLE_SPECS[w.table]()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("table/{table}.log"),
    shell:
        "fracmesh table --which {wildcards.table:q} --spec {params.spec:q} --out-csv {output.csv:q} --out-md {output.md:q} 2> {log:q}"


rule summary:
    input:
        lambda w: paths_in(spec_summary()),
        TABLE_TARGETS,
        FIGURE_TARGETS,
        code=CODE["summary"],
    output:
        res("summary.md"),
    params:
        spec=lambda w: as_json(spec_summary()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("summary.log"),
    shell:
        "fracmesh summary --spec {params.spec:q} --out {output:q} 2> {log:q}"


rule table_mesh_sizes:
    input:
        res("tables/mesh_sizes.csv"),
        res("tables/mesh_sizes.md"),


rule table_mesh_dims:
    input:
        res("tables/mesh_dims.csv"),
        res("tables/mesh_dims.md"),


rule table_robustness:
    input:
        res("tables/robustness.csv"),
        res("tables/robustness.md"),


rule baselines:
    input:
        res("tables/baselines.csv"),
        res("tables/baselines.md"),


rule table_mfpt_validation:
    input:
        res("tables/mfpt_validation.csv"),
        res("tables/mfpt_validation.md"),


rule results_page:
    input:
        lambda w: paths_in(spec_results_page()),
        text=page_texts,
        code=CODE["summary"] + [f"{SRC}results_page.py", f"{SRC}figures.py", f"{SRC}front_page.py"],
    output:
        page=res("RESULTS.md"),
        front=FRONT_PAGE,
    params:
        spec=lambda w: as_json(spec_results_page()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("results_page.log"),
    shell:
        "fracmesh results-page --spec {params.spec:q} --out {output.page:q} --front {output.front:q} 2> {log:q}"


rule physics_bound:
    input:
        policy=BOUND_POLICY,
        code=[f"{SRC}physics_bound.py", f"{SRC}robots.py"],
    output:
        res("cost/bound.json"),
    params:
        env=ENV,
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("physics_bound.log"),
    shell:
        "fracmesh physics-bound --env {params.env:q} --policy {input.policy:q} --out {output:q} 2> {log:q}"


rule cost:
    input:
        lambda w: paths_in(spec_cost()),
        code=[f"{SRC}cost.py", f"{SRC}cli.py"],
    output:
        csv=res("cost.csv"),
        md=res("cost.md"),
    params:
        spec=lambda w: as_json(spec_cost()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("cost.log"),
    shell:
        "fracmesh cost --spec {params.spec:q} --out-csv {output.csv:q} --out-md {output.md:q} 2> {log:q}"


rule table_mfpt_decomposition:
    input:
        res("tables/mfpt_decomposition.csv"),
        res("tables/mfpt_decomposition.md"),


# `make convergence`: MFPT against box size and push count for config `convergence.cases`.
rule convergence:
    input:
        CONVERGENCE_TARGETS,
