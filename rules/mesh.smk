# Reachable meshes: agent x disturbance profile x push strength x box size (resumable).


# One mesh a job, or (rules mesh_group_<i> below) several of one agent in one job, sharing what they simulate.
MESH_LIMITS = " ".join(f"--{k.replace('_', '-')} {config['mesh'][k]}" for k in ("max_states", "max_seconds")
                       if config["mesh"][k] is not None)
MESH_SHELL = (
    "fracmesh mesh --env {params.env:q} --agent {input.policy:q} {params.agent} --seeds {params.seeds:q} --profile {params.profile:q} "
    "--strength {params.strength:q} --box {params.boxes:q} --apex {params.apex:q} "
    "--batch-states {params.m[batch_states]} {params.limits} --checkpoint-seconds {params.m[checkpoint_seconds]} "
    "--out {output:q} --threads {threads} 2> {log:q}"
)


rule mesh:
    input:
        unpack(agent_inputs),
        seeds=res("seeds/{agent}.npz"),
        code=CODE["mesh"],
    output:
        res("mesh/{agent}/{profile}/x{strength}/box{box}.npz"),
    wildcard_constraints:
        agent=MESH_AGENT,
    params:
        env=ENV,
        agent=agent_options,
        profile=lambda w: as_json(config["profiles"][w.profile]),
        seeds=lambda w, input: input.seeds,
        strength=lambda w: w.strength,
        boxes=lambda w: w.box,
        apex=as_json(config["apex"]),
        m=config["mesh"],
        limits=MESH_LIMITS,
    threads: config["threads"]
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("mesh/{agent}/{profile}_x{strength}_box{box}.log"),
    benchmark:
        bench("mesh/{agent}/{profile}_x{strength}_box{box}.tsv")
    shell:
        MESH_SHELL


# The same mesh built on another draw of a random profile's push set (its seed + draw): how far the
# paper estimate moves with the draw of its pushes (config mfpt.mesh_draws, the MFPT decomposition).
use rule mesh as mesh_draw with:
    output:
        res("mesh/{agent}/{profile}/draw{draw}/x{strength}/box{box}.npz"),
    params:
        profile=lambda w: as_json(drawn_profile(w.profile, int(w.draw))),
    log:
        logs("mesh/{agent}/{profile}_draw{draw}_x{strength}_box{box}.log"),
    benchmark:
        bench("mesh/{agent}/{profile}/draw{draw}_x{strength}_box{box}.tsv")


# Several meshes of one agent, push profile and strength in one job (MESH_GROUPS, rules/common.smk): one rule
# each, without wildcards (a wildcard constraint is matched as a prefix of the consumer's agent, so standard_s0
# would claim standard_s0-pooled's meshes).
for _i, (_agent, _profile, _strength, _layout) in enumerate(MESH_GROUPS):
    _view = SimpleNamespace(agent=_agent)

    rule:
        name:  # the index keeps names unique where two agents' names differ only in characters \W replaces
            re.sub(r"\W", "_", f"mesh_group_{_i}_{_agent}_{_profile}_x{_strength}")
        input:
            **agent_inputs(_view),
            seeds=[res(f"seeds/{_agent}{sfx}.npz") for sfx, _ in _layout],
            code=CODE["mesh"],
        output:
            [mesh_path(f"{_agent}{sfx}", _profile, _strength, b) for sfx, b in group_builds(_layout)],
        params:
            env=ENV,
            agent=lambda w, input, v=_view: agent_options(v, input),
            profile=as_json(config["profiles"][_profile]),
            seeds=[res(f"seeds/{_agent}{sfx}.npz") for sfx, _ in group_builds(_layout)],
            strength=_strength,
            boxes=[b for _, b in group_builds(_layout)],
            apex=as_json(config["apex"]),
            m=config["mesh"],
            limits=MESH_LIMITS,
        threads: config["threads"]
        resources:  # a cluster's wall limit (minutes): rule mesh's (fracmesh.slurm_profile.RUNTIME_MIN), whose set-resources
            runtime=4320,  # name no group rule (their names follow the config)
        conda:
            "../envs/fracmesh.yaml"
        log:
            logs(f"mesh/{_agent}/{_profile}_x{_strength}_group.log"),
        benchmark:
            group_bench(_agent, _profile, _strength)
        shell:
            MESH_SHELL


# The best agent's meshes on Table I's grid are its seed's (the same policy, seed states and pushes): copied.
ruleorder: best_mesh > mesh


rule best_mesh:
    input:
        choice=res("select/best_{regime}.json"),
        meshes=lambda w: [mesh_path(f"{w.regime}_s{s}", w.profile, w.strength, w.box) for s in SEEDS_OF[w.regime]],
        code=CODE["select"],
    output:
        res("mesh/best_{regime}/{profile}/x{strength}/box{box}.npz"),
    wildcard_constraints:
        profile=re.escape(TM["profile"]),
        strength=re.escape(fmt(TM["strength"])),
        box="|".join(re.escape(fmt(b)) for b in TM["boxes"]),
    params:
        agents=lambda w: " ".join(f"{w.regime}_s{s}" for s in SEEDS_OF[w.regime]),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("best_mesh/best_{regime}/{profile}_x{strength}_box{box}.log"),
    shell:
        "fracmesh copy-chosen --choice {input.choice:q} --agents {params.agents:q} --files {input.meshes:q} --out {output:q} 2> {log:q}"


# Sampled cell maps (fracmesh.cellmap): k arrival samples per box, each with M fresh pushes.
rule sampled_mesh:
    input:
        unpack(agent_inputs),
        seeds=res("seeds/{agent}.npz"),
        code=CODE["sampled"],
    output:
        res("sampled/{estimator}/{agent}/{profile}/x{strength}/box{box}.npz"),
    params:
        env=ENV,
        agent=agent_options,
        profile=lambda w: as_json(config["profiles"][w.profile]),
        apex=as_json(config["apex"]),
        est=lambda w: ESTIMATORS[w.estimator],
        m=config["mesh"],
        limits=lambda w: " ".join(
            f"--{k.replace('_', '-')} {config['mesh'][k]}" for k in ("max_states", "max_seconds") if config["mesh"][k] is not None
        ),
    threads: config["threads"]
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("sampled_mesh/{estimator}/{agent}/{profile}_x{strength}_box{box}.log"),
    benchmark:
        bench("sampled_mesh/{estimator}/{agent}/{profile}_x{strength}_box{box}.tsv")
    shell:
        "fracmesh sampled-mesh --env {params.env:q} --agent {input.policy:q} {params.agent} --seeds {input.seeds:q} "
        "--profile {params.profile:q} --strength {wildcards.strength:q} --box {wildcards.box:q} --apex {params.apex:q} "
        "--samples-per-box {params.est[samples_per_box]} --pushes-per-sample {params.est[pushes_per_sample]} "
        "--push-seed {params.est[push_seed]} --batch-samples {params.m[batch_states]} {params.limits} "
        "--checkpoint-seconds {params.m[checkpoint_seconds]} --out {output:q} --threads {threads} 2> {log:q}"
