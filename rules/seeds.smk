# Seed states of every agent (the apexes of 10 settled trajectories) and its evaluation return.


rule seed_states:
    input:
        unpack(agent_inputs),
        code=CODE["sim"],
    output:
        res("seeds/{agent}.npz"),
    wildcard_constraints:
        agent=UNPOOLED_AGENT,  # a pooled view's seeds are rescaled, not simulated
    params:
        env=ENV,
        agent=agent_options,
        apex=as_json(config["apex"]),
        s=config["seed_states"],
    threads: config["threads"]
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("seed_states/{agent}.log"),
    benchmark:
        bench("seed_states/{agent}.tsv")
    shell:
        "fracmesh seeds --env {params.env:q} --agent {input.policy:q} {params.agent} --apex {params.apex:q} --n-initial {params.s[n_initial]} "
        "--drop {params.s[drop]} --keep {params.s[keep]} --seed {params.s[seed]} --out {output:q} "
        "--threads {threads} 2> {log:q}"


rule trajectory_dim:
    input:
        unpack(agent_inputs),
        code=CODE["dims"],
    output:
        res("dims/{agent}.json"),
    params:
        env=ENV,
        agent=agent_options,
        t=config["trajectory"],
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("trajectory_dim/{agent}.log"),
    benchmark:
        bench("trajectory_dim/{agent}.tsv")
    shell:
        "fracmesh trajectory-dim --env {params.env:q} --agent {input.policy:q} {params.agent} --steps {params.t[steps]} --transient {params.t[transient]} "
        "--seed {params.t[seed]} --out {output:q} --threads 1 2> {log:q}"


# One box scale for Table I's agents: the pooled statistics of the agents of table_mesh_sizes.pooled_regimes
# (fracmesh.scales), and
# each agent's seed states in it (the `<agent>-pooled` view: same states and policy, common boxes).
rule pooled_scale:
    input:
        policies=[policy_path(a) for a in POOL_AGENTS],
        code=CODE["scale"],
    output:
        res(POOLED_SCALE),
    params:
        env=ENV,
        agents=POOL_AGENTS,
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("pooled_scale.log"),
    shell:
        "fracmesh pooled-scale --env {params.env:q} --agents {params.agents:q} --policies {input.policies:q} "
        "--out {output:q} 2> {log:q}"


rule rescale_seeds:
    input:
        seeds=res("seeds/{agent}.npz"),
        scale=res(POOLED_SCALE),
        code=CODE["scale"],
    output:
        res("seeds/{agent}-pooled.npz"),
    wildcard_constraints:
        agent=UNPOOLED_AGENT,
    params:
        env=ENV,
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("rescale_seeds/{agent}.log"),
    shell:
        "fracmesh rescale-seeds --env {params.env:q} --seeds {input.seeds:q} --scale {input.scale:q} --out {output:q} 2> {log:q}"
