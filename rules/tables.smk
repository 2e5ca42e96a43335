# Tables (CSV + Markdown, the paper's values beside ours) and the run summary.


rule table:
    input:
        lambda w: paths_in(TABLE_SPECS[w.table]()),
        code=CODE["tables"],
    output:
        csv="results/tables/{table}.csv",
        md="results/tables/{table}.md",
    wildcard_constraints:
        table="|".join(TABLE_SPECS),
    params:
        spec=lambda w: as_json(TABLE_SPECS[w.table]()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        "logs/table/{table}.log",
    shell:
        "fracmesh table --which {wildcards.table} --spec '{params.spec}' --out-csv {output.csv} --out-md {output.md} 2> {log}"


rule summary:
    input:
        lambda w: paths_in(spec_summary()),
        TABLE_TARGETS,
        FIGURE_TARGETS,
        code=CODE["summary"],
    output:
        "results/summary.md",
    params:
        spec=lambda w: as_json(spec_summary()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        "logs/summary.log",
    shell:
        "fracmesh summary --spec '{params.spec}' --out {output} 2> {log}"


rule table_mesh_sizes:
    input:
        "results/tables/mesh_sizes.csv",
        "results/tables/mesh_sizes.md",


rule table_mesh_dims:
    input:
        "results/tables/mesh_dims.csv",
        "results/tables/mesh_dims.md",


rule table_robustness:
    input:
        "results/tables/robustness.csv",
        "results/tables/robustness.md",


rule baselines:
    input:
        "results/tables/baselines.csv",
        "results/tables/baselines.md",


rule table_mfpt_validation:
    input:
        "results/tables/mfpt_validation.csv",
        "results/tables/mfpt_validation.md",


rule results_page:
    input:
        lambda w: paths_in(spec_results_page()),
        code=CODE["summary"] + [f"{SRC}results_page.py", f"{SRC}figures.py", f"{SRC}front_page.py"],
    output:
        page="results/RESULTS.md",
        front=FRONT_PAGE,
    params:
        spec=lambda w: as_json(spec_results_page()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        "logs/results_page.log",
    shell:
        "fracmesh results-page --spec '{params.spec}' --out {output.page} --front {output.front} 2> {log}"


rule physics_bound:
    input:
        policy="tests/data/hopper_ars_seed0.npz",
        code=[f"{SRC}cost.py", f"{SRC}robots.py"],
    output:
        "results/cost/bound.json",
    conda:
        "../envs/fracmesh.yaml"
    log:
        "logs/physics_bound.log",
    shell:
        "fracmesh physics-bound --policy {input.policy} --out {output} 2> {log}"


rule cost:
    input:
        lambda w: paths_in(spec_cost()),
        code=[f"{SRC}cost.py", f"{SRC}cli.py"],
    output:
        csv="results/cost.csv",
        md="results/cost.md",
    params:
        spec=lambda w: as_json(spec_cost()),
    conda:
        "../envs/fracmesh.yaml"
    log:
        "logs/cost.log",
    shell:
        "fracmesh cost --spec '{params.spec}' --out-csv {output.csv} --out-md {output.md} 2> {log}"
