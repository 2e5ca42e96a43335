# Tables (CSV + Markdown, the paper's values beside ours) and the run summary.


def paths_in(obj):
    """Every results/ or external agent path inside a spec (the rule's inputs)."""
    if isinstance(obj, dict):
        return [p for v in obj.values() for p in paths_in(v)]
    if isinstance(obj, list):
        return [p for v in obj for p in paths_in(v)]
    return [obj] if isinstance(obj, str) and obj.startswith("results/") else []


def spec_mesh_sizes():
    return {
        "boxes": TM["boxes"],
        "regimes": {
            r: {s: {str(b): analysis_path(f"{r}_s{s}", TM["profile"], TM["strength"], b) for b in TM["boxes"]} for s in SEEDS}
            for r in REGIMES
        },
    }


LM = config["larger_meshes"]


def spec_larger():
    """The larger meshes (random pushes, many box sizes) of the best agents."""
    return {
        "agents": {
            a["agent"]: {
                "regime": a["agent"][5:] if a["agent"].startswith("best_") else "",
                "trajectory": f"results/dims/{a['agent']}.json",
                "analyses": {fmt(b): analysis_path(a["agent"], LM["profile"], LM["strength"], b) for b in a["boxes"]},
            }
            for a in LM["agents"]
        }
    }


RB = config["robustness"]


def spec_robustness():
    return {
        "agents": {
            a: {
                fmt(s): {"analysis": analysis_path(a, RB["profile"], s, RB["box"]), "montecarlo": mc_path(a, RB["profile"], s)}
                for s in RB["strengths"]
            }
            for a in ROBUST_AGENTS
        }
    }


def spec_baselines():
    return {
        "agents": {
            a: {
                "seeds": f"results/seeds/{a}.npz",
                "trajectory": f"results/dims/{a}.json",
                "analyses": {fmt(b): analysis_path(a, TM["profile"], TM["strength"], b) for b in TM["boxes"]},
            }
            for a in ALL_AGENTS
        }
    }


TABLE_SPECS = {"mesh_sizes": spec_mesh_sizes, "mesh_dims": spec_larger, "robustness": spec_robustness, "baselines": spec_baselines}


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
    log:
        "logs/table/{table}.log",
    shell:
        "fracmesh table --which {wildcards.table} --spec '{params.spec}' --out-csv {output.csv} --out-md {output.md} 2> {log}"


def spec_summary():
    agents = {}
    for a in ALL_AGENTS + ARS_AGENTS:
        analyses = {f"{TM['profile']} x{fmt(TM['strength'])} box {fmt(b)}": analysis_path(a, TM["profile"], TM["strength"], b) for b in TM["boxes"]}
        mc = {}
        if a in ROBUST_AGENTS:
            for s in RB["strengths"]:
                analyses[f"{RB['profile']} x{fmt(s)} box {fmt(RB['box'])}"] = analysis_path(a, RB["profile"], s, RB["box"])
                mc[f"{RB['profile']} x{fmt(s)}"] = mc_path(a, RB["profile"], s)
        agents[a] = {"seeds": f"results/seeds/{a}.npz", "analyses": analyses, "montecarlo": mc,
                     "trajectory": f"results/dims/{a}.json" if a in ALL_AGENTS else None,
                     "benchmarks": [f"benchmarks/rules/seed_states/{a}.tsv"]
                     + [f"benchmarks/rules/mesh/{a}/{TM['profile']}_x{fmt(TM['strength'])}_box{fmt(b)}.tsv" for b in TM["boxes"]]}
    return {"agents": agents, "config": ", ".join(workflow.overwrite_configfiles or ["config/config.yaml"])}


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
