# The Markov chain of each mesh (lambda_2, MFPT eigen and exact) and Monte Carlo validation.


rule analyse_mesh:
    input:
        mesh=res("mesh/{agent}/{profile}/x{strength}/box{box}.npz"),
        code=CODE["markov"],
    output:
        res("analysis/{agent}/{profile}/x{strength}/box{box}.json"),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("analyse_mesh/{agent}/{profile}_x{strength}_box{box}.log"),
    benchmark:
        bench("analyse_mesh/{agent}/{profile}_x{strength}_box{box}.tsv")
    shell:
        "fracmesh analyse --mesh {input.mesh} --out {output} 2> {log}"


rule montecarlo:
    input:
        unpack(agent_inputs),
        seeds=res("seeds/{agent}.npz"),
        code=CODE["montecarlo"],
    output:
        summary=res("montecarlo/{agent}/{profile}/x{strength}.json"),
        dist=res("montecarlo/{agent}/{profile}/x{strength}.npz"),
    params:
        env=ENV,
        agent=agent_options,
        profile=lambda w: as_json(config["profiles"][w.profile]),
        apex=as_json(config["apex"]),
        mc=mc_settings,
        seed=config["montecarlo"]["seed"],
    threads: config["threads"]
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("montecarlo/{agent}/{profile}_x{strength}.log"),
    benchmark:
        bench("montecarlo/{agent}/{profile}_x{strength}.tsv")
    shell:
        "fracmesh montecarlo --env {params.env} --agent {input.policy} {params.agent} --seeds {input.seeds} --profile '{params.profile}' "
        "--strength {wildcards.strength} --apex '{params.apex}' --rollouts {params.mc[rollouts]} "
        "--cap {params.mc[cap]} --seed {params.seed} --out {output.summary} --out-dist {output.dist} "
        "--threads {threads} 2> {log}"
