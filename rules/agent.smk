# One agent's report (`fracmesh analyse-policy PATH`): its tables, figures and page, from the same rules.


rule agent_report:
    input:
        lambda w: paths_in({k: v for k, v in spec_agent_report(w.agent).items() if k != "page"}),
        code=CODE["tables"] + CODE["figures"] + [f"{SRC}results_page.py"],
    output:
        page=res("agents/{agent}/REPORT.md"),
    params:
        spec=lambda w: as_json(spec_agent_report(w.agent)),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("agent_report/{agent}.log"),
    shell:
        "fracmesh agent-report --spec {params.spec:q} --out {output.page:q} 2> {log:q}"
