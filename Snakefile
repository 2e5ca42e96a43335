# fracmesh: reproduce Gillen & Byl, "Mesh Based Analysis of Low Fractal Dimension RL Policies",
# on gymnasium's Hopper-v5. `snakemake all`, one target (`snakemake table_mesh_sizes`), or the
# reduced grid (`--configfile config/smoke.yaml`). All science lives in src/fracmesh.

configfile: "config/config.yaml"


include: "rules/common.smk"


# The report's front page: the results page once `snakemake all` has written it, else the one-line intro.
report: FRONT_PAGE if os.path.exists(FRONT_PAGE) else "report/workflow.rst"


include: "rules/train.smk"
include: "rules/seeds.smk"
include: "rules/mesh.smk"
include: "rules/analysis.smk"
include: "rules/tables.smk"
include: "rules/figures.smk"
include: "rules/agent.smk"


rule all:
    input:
        ALL_TARGETS,
    default_target: True
