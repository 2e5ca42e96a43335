# The Markov chain of each mesh (lambda_2, MFPT eigen and exact) and Monte Carlo validation.


rule analyse_mesh:
    input:
        mesh=res("mesh/{agent}/{profile}/x{strength}/box{box}.npz"),
        code=CODE["markov"],
    output:
        res("analysis/{agent}/{profile}/x{strength}/box{box}.json"),
    params:
        draws=config["posterior"]["draws"],
        start=config["chain"]["start"],
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("analyse_mesh/{agent}/{profile}_x{strength}_box{box}.log"),
    benchmark:
        bench("analyse_mesh/{agent}/{profile}_x{strength}_box{box}.tsv")
    shell:
        "fracmesh analyse --mesh {input.mesh:q} --draws {params.draws} --start {params.start} --out {output:q} 2> {log:q}"


use rule analyse_mesh as analyse_mesh_draw with:
    input:
        mesh=res("mesh/{agent}/{profile}/draw{draw}/x{strength}/box{box}.npz"),
        code=CODE["markov"],
    output:
        res("analysis/{agent}/{profile}/draw{draw}/x{strength}/box{box}.json"),
    log:
        logs("analyse_mesh/{agent}/{profile}_draw{draw}_x{strength}_box{box}.log"),
    benchmark:
        bench("analyse_mesh/{agent}/{profile}/draw{draw}_x{strength}_box{box}.tsv")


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
        stage_two=mc_stage_two,
        seed=config["montecarlo"]["seed"],
    threads: config["threads"]
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("montecarlo/{agent}/{profile}_x{strength}.log"),
    benchmark:
        bench("montecarlo/{agent}/{profile}_x{strength}.tsv")
    shell:
        "fracmesh montecarlo --env {params.env:q} --agent {input.policy:q} {params.agent} --seeds {input.seeds:q} --profile {params.profile:q} "
        "--strength {wildcards.strength:q} --apex {params.apex:q} --rollouts {params.mc[rollouts]} "
        "--cap {params.mc[cap]} {params.stage_two} --seed {params.seed} --out {output.summary:q} "
        "--out-dist {output.dist:q} --threads {threads} 2> {log:q}"


rule analyse_sampled:
    input:
        mesh=res("sampled/{estimator}/{agent}/{profile}/x{strength}/box{box}.npz"),
        code=CODE["markov"],
    output:
        res("sampled_analysis/{estimator}/{agent}/{profile}/x{strength}/box{box}.json"),
    params:
        draws=config["posterior"]["draws"],
        start=config["chain"]["start"],
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("analyse_sampled/{estimator}/{agent}/{profile}_x{strength}_box{box}.log"),
    shell:
        "fracmesh analyse --mesh {input.mesh:q} --draws {params.draws} --start {params.start} --out {output:q} 2> {log:q}"


# Monte Carlo in the true dynamics drawing only from the profile's own finite push set (the paper
# mesh's): what that set alone changes. Run beside the fresh Monte Carlo its row reads (a sweep row may
# read the MFPT validation's or a convergence case's, pushset_fresh), to that one's cap; skipped (a JSON saying so) where some
# fresh rollout was censored: its mean is then a lower bound, no finite truth to split an error against.
rule montecarlo_pushset:
    input:
        unpack(agent_inputs),
        seeds=res("seeds/{agent}.npz"),
        fresh=pushset_fresh,
        code=CODE["montecarlo"],
    output:
        summary=res("montecarlo_pushset/{agent}/{profile}/x{strength}.json"),
        dist=res("montecarlo_pushset/{agent}/{profile}/x{strength}.npz"),
    params:
        env=ENV,
        agent=agent_options,
        profile=lambda w: as_json(config["profiles"][w.profile]),
        apex=as_json(config["apex"]),
        mc=pushset_settings,
        seed=config["montecarlo"]["seed"],
    threads: config["threads"]
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("montecarlo_pushset/{agent}/{profile}_x{strength}.log"),
    benchmark:
        bench("montecarlo_pushset/{agent}/{profile}_x{strength}.tsv")
    shell:
        "fracmesh montecarlo --push-set --unless-censored {input.fresh:q} --env {params.env:q} --agent {input.policy:q} "
        "{params.agent} --seeds {input.seeds:q} --profile {params.profile:q} --strength {wildcards.strength:q} "
        "--apex {params.apex:q} --rollouts {params.mc[rollouts]} --cap {params.mc[cap]} --seed {params.seed} "
        "--out {output.summary:q} --out-dist {output.dist:q} --threads {threads} 2> {log:q}"


# The same, drawing from another draw of a random profile's push set (its seed + draw): the spread of
# the push-set factor between draws of the set (config montecarlo.pushset_draws).
use rule montecarlo_pushset as montecarlo_pushset_draw with:
    output:
        summary=res("montecarlo_pushset/{agent}/{profile}/draw{draw}/x{strength}.json"),
        dist=res("montecarlo_pushset/{agent}/{profile}/draw{draw}/x{strength}.npz"),
    params:
        profile=lambda w: as_json(drawn_profile(w.profile, int(w.draw))),
    log:
        logs("montecarlo_pushset/{agent}/{profile}_draw{draw}_x{strength}.log"),
    benchmark:
        bench("montecarlo_pushset/{agent}/{profile}/draw{draw}_x{strength}.tsv")
