# Training: ARS regimes x seeds, the best seed per regime, and the SB3 baselines.


rule train_ars:
    input:
        unpack(ars_inputs),
        code=CODE["train"],
    output:
        policy=res("train/ars/{regime}/seed{seed}/policy.npz"),
        metrics=res("train/ars/{regime}/seed{seed}/metrics.csv"),
    params:
        env=ENV,
        hyper=lambda w: as_json(ars_hyper(w.regime)),
        epochs=ars_epochs,
        init=lambda w, input: f"--init {shlex.quote(input.init)}" if "init" in input.keys() else "",
        work=res("work/train/ars/{regime}/seed{seed}"),
    threads: config["threads"]
    priority: 10  # the head of the longest chain (train, fine-tune, mesh, tables): started first
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("train_ars/{regime}_seed{seed}.log"),
    benchmark:
        bench("train_ars/{regime}_seed{seed}.tsv")
    shell:
        "mkdir -p {params.work:q} && fracmesh train-ars --env {params.env:q} --regime {wildcards.regime:q} --seed {wildcards.seed:q} "
        "--epochs {params.epochs} {params.init} --hyper {params.hyper:q} --out {output.policy:q} "
        "--metrics {params.work:q}/metrics.csv --checkpoint {params.work:q}/checkpoint.npz --threads {threads} "
        "2> {log:q} && cp {params.work:q}/metrics.csv {output.metrics:q}"


rule select_best:
    input:
        analyses=lambda w: [analysis_path(f"{w.regime}_s{s}", TM["profile"], TM["strength"], config["best"]["box"]) for s in SEEDS_OF[w.regime]],
        policies=lambda w: [policy_path(f"{w.regime}_s{s}") for s in SEEDS_OF[w.regime]],
        code=CODE["select"],
    output:
        choice=res("select/best_{regime}.json"),
        policy=res("train/best/{regime}/policy.npz"),
    params:
        agents=lambda w: " ".join(f"{w.regime}_s{s}" for s in SEEDS_OF[w.regime]),
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("select_best/{regime}.log"),
    shell:
        "fracmesh select-best --agents {params.agents:q} --analyses {input.analyses:q} --policies {input.policies:q} "
        "--out {output.choice:q} --out-policy {output.policy:q} 2> {log:q}"


rule train_sb3:
    input:
        code=CODE["train"],
    output:
        model=res("train/sb3/{algo}/seed{seed}/model.zip"),
        summary=res("train/sb3/{algo}/seed{seed}/summary.json"),
    params:
        env=ENV,
        timesteps=lambda w: config["sb3"]["timesteps"][w.algo],
        eval_every=config["sb3"]["eval_every"],
        hyper=lambda w: as_json(config["sb3"]["hyperparams"].get(w.algo, {})),
    threads: 1
    priority: 10
    conda:
        "../envs/fracmesh.yaml"
    log:
        logs("train_sb3/{algo}_seed{seed}.log"),
    benchmark:
        bench("train_sb3/{algo}_seed{seed}.tsv")
    shell:
        "fracmesh train-sb3 --env {params.env:q} --algo {wildcards.algo:q} --seed {wildcards.seed:q} --timesteps {params.timesteps} "
        "--eval-every {params.eval_every} "
        "--hyperparams {params.hyper:q} --out {output.model:q} --summary {output.summary:q} 2> {log:q}"


rule train_all:
    input:
        [f"{RES}/train/ars/{r}/seed{s}/{f}" for r in REGIMES for s in SEEDS_OF[r] for f in ("policy.npz", "metrics.csv")],
        [f"{RES}/train/sb3/{a}/seed{s}/model.zip" for a in config["sb3"]["algos"] for s in config["sb3"]["seeds"]],
