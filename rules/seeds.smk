# Seed states of every agent (the apexes of 10 settled trajectories) and its evaluation return.


rule seed_states:
    input:
        unpack(agent_inputs),
        code=CODE["sim"],
    output:
        res("seeds/{agent}.npz"),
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
