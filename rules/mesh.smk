# Reachable meshes: agent x disturbance profile x push strength x box size (resumable).


rule mesh:
    input:
        unpack(agent_inputs),
        seeds=res("seeds/{agent}.npz"),
        code=CODE["mesh"],
    output:
        res("mesh/{agent}/{profile}/x{strength}/box{box}.npz"),
    params:
        env=ENV,
        agent=agent_options,
        profile=lambda w: as_json(config["profiles"][w.profile]),
        apex=as_json(config["apex"]),
        m=config["mesh"],
        limits=lambda w: " ".join(
            f"--{k.replace('_', '-')} {config['mesh'][k]}" for k in ("max_states", "max_seconds") if config["mesh"][k] is not None
        ),
    threads: config["threads"]
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("mesh/{agent}/{profile}_x{strength}_box{box}.log"),
    benchmark:
        bench("mesh/{agent}/{profile}_x{strength}_box{box}.tsv")
    shell:
        "fracmesh mesh --env {params.env} --agent {input.policy} {params.agent} --seeds {input.seeds} --profile '{params.profile}' "
        "--strength {wildcards.strength} --box {wildcards.box} --apex '{params.apex}' "
        "--batch-states {params.m[batch_states]} {params.limits} --checkpoint-seconds {params.m[checkpoint_seconds]} "
        "--out {output} --threads {threads} 2> {log}"
