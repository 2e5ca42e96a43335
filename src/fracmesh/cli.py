"""Command-line entry points the Snakemake rules call: ``fracmesh <command> ...``.

Each command reads its inputs, calls the library and writes its outputs
atomically. Structured options (configs, profiles) are JSON strings.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any

import numpy as np

from fracmesh import atomic


def _json(s: str) -> Any:
    try:
        return json.loads(s)
    except json.JSONDecodeError as exc:
        raise SystemExit(f"fracmesh: bad JSON option {s!r}: {exc}") from None


def _versions() -> dict[str, str]:
    import gymnasium
    import mujoco

    import fracmesh

    return {"fracmesh": fracmesh.__version__, "mujoco": mujoco.__version__, "gymnasium": gymnasium.__version__,
            "numpy": np.__version__}


def _steps() -> float:
    from fracmesh.simulator import policy_steps_taken

    return policy_steps_taken()


def _robot(a):
    """The robot of ``--env`` (a gymnasium id; an unknown one is a ValueError naming the choices, which
    ``main`` turns into one line)."""
    from fracmesh import robots

    return robots.get(a.env)


def _save_seeds(path: str, s, robot) -> None:
    atomic.save_npz(path, {"kind": "seeds", "env": robot.env_id, "eval_return": s.eval_return, "status": s.status,
                           "policy_steps": _steps()},
                    states=s.states, mu=s.mu, sigma=s.sigma)


def _load_seeds(path: str):
    from fracmesh.experiments import Seeds

    meta, a = atomic.load_npz(path, "seeds", ("states", "mu", "sigma"))
    return Seeds(a["states"], a["mu"], a["sigma"], float(meta["eval_return"]), meta["status"])


def cmd_train_ars(a) -> None:
    """Train an ARS V2-t linear policy in one regime (standard, noise, fractal), resumable."""
    from fracmesh import ars
    from fracmesh.policies import LinearPolicy

    cfg = ars.ARSConfig.for_regime(a.regime, **_json(a.hyper))
    init = LinearPolicy.load(a.init) if a.init else None
    robot = _robot(a)
    meta = {"regime": a.regime, "seed": a.seed, "versions": _versions(),
            "init": os.path.basename(os.path.dirname(a.init)) if a.init else None}
    from fracmesh.fingerprint import STEP_MODULES, digest

    fp = digest([a.init], STEP_MODULES + ("fracmesh.ars", "fracmesh.dimension"), regime=a.regime, seed=a.seed,
                hyper=_json(a.hyper), env=robot.env_id)
    pol = ars.train(cfg, a.seed, a.epochs, init=init, checkpoint=a.checkpoint, metrics=a.metrics,
                    nthread=a.threads, meta={**meta, "env": robot.env_id}, robot=robot, fingerprint=fp)
    pol.save(a.out)
    if a.checkpoint and os.path.exists(a.checkpoint):
        os.remove(a.checkpoint)


def cmd_train_sb3(a) -> None:
    """Train a Stable-Baselines3 baseline (PPO or SAC) on the robot (--env, default Hopper-v5)."""
    from fracmesh.baselines import train_sb3

    info = train_sb3(a.algo, a.seed, a.out, _json(a.hyperparams), n_timesteps=a.timesteps, env_id=_robot(a).env_id,
                     eval_every=a.eval_every)
    kept = info["kept"]
    if kept["eval_return"] is not None:
        print(f"kept the best evaluation: step {kept['timestep']}, return {kept['eval_return']:.1f}", file=sys.stderr)
    atomic.write_json(a.summary, {**info, "versions": _versions()})


def cmd_seeds(a) -> None:
    """Settle an agent into its gait and write its apex seed states and evaluation return."""
    from fracmesh.agents import load_agent
    from fracmesh.experiments import apex_config, make_seeds

    apex = apex_config(_json(a.apex))
    robot = _robot(a)
    s = make_seeds(load_agent(a.agent, a.normalization, robot), apex, a.n_initial, a.drop, a.keep, a.seed,
                   nthread=a.threads, robot=robot)
    print(f"seeds: {len(s.states)} states, eval return {s.eval_return:.1f}, status {s.status}", file=sys.stderr)
    _save_seeds(a.out, s, robot)


def cmd_pooled_scale(a) -> None:
    """The pooled observation statistics of several agents (fracmesh.scales): one box scale for all their meshes."""
    from fracmesh import scales
    from fracmesh.agents import load_agent

    if len(a.agents) != len(a.policies):
        raise ValueError(f"--agents names {len(a.agents)} agents for {len(a.policies)} --policies")
    robot = _robot(a)
    pols = [load_agent(p, None, robot) for p in a.policies]
    mu, sigma = scales.pooled(np.array([p.mu for p in pols]), np.array([p.sigma for p in pols]))
    print(f"pooled-scale: {len(pols)} agents, sigma {np.array2string(sigma, precision=3)}", file=sys.stderr)
    scales.save(a.out, mu, sigma, a.agents)


def cmd_rescale_seeds(a) -> None:
    """An agent's seed states with another box scale (a scale file of pooled-scale): the same states, boxed in common units."""
    import dataclasses

    from fracmesh import scales

    robot = _robot(a)
    mu, sigma = scales.load(a.scale, robot.obs_dim)
    _save_seeds(a.out, dataclasses.replace(_load_seeds(a.seeds), mu=mu, sigma=sigma), robot)


def _fingerprint(a, code: tuple[str, ...], **options) -> str:
    """The digest a checkpoint of this command must carry to be resumed: the agent's, its
    normalisation's and the seeds' content, the step's and the builder's code, and every option."""
    from fracmesh.fingerprint import STEP_MODULES, digest

    norm = None if a.normalization in (None, "none") else a.normalization
    return digest([a.agent, norm, a.seeds], STEP_MODULES + code, env=a.env, apex=_json(a.apex),
                  profile=_json(a.profile), strength=a.strength, box=a.box, **options)


def cmd_mesh(a) -> None:
    """Build the reachable apex mesh of an agent under a push profile (Algorithm 1, resumable). With several
    --box and --out (and one --seeds, or one per box), the meshes are built in one process that simulates a
    state they share once; each is written as it is done, and the finished ones resume at once until the
    last is. --max-states and --max-seconds hold for each mesh. A grouped mesh's policy steps and wall seconds
    are what its build simulated after the memo (meta reused_transitions: what it looked up)."""
    from fracmesh.agents import load_agent
    from fracmesh.experiments import MeshBuild, apex_config, make_meshes, profile_forces

    boxes, outs, seeds = a.box, a.out, a.seeds
    if len(outs) != len(boxes) or len(seeds) not in (1, len(boxes)) or len(set(outs)) != len(outs):
        raise SystemExit(f"fracmesh mesh: {len(boxes)} --box, {len(outs)} --out and {len(seeds)} --seeds: give one "
                         "distinct --out per --box, and one --seeds or one per --box")
    seeds = seeds * len(boxes) if len(seeds) == 1 else seeds
    profile = _json(a.profile)
    forces = profile_forces(profile, a.strength)
    apex = apex_config(_json(a.apex))
    robot = _robot(a)
    loaded = {path: _load_seeds(path) for path in dict.fromkeys(seeds)}
    builds = [MeshBuild(loaded[s], box, out + ".partial.npz", _fingerprint(
        argparse.Namespace(**{**vars(a), "seeds": s, "box": box}), ("fracmesh.mesh",), max_states=a.max_states))
        for s, box, out in zip(seeds, boxes, outs)]
    meshes = make_meshes(load_agent(a.agent, a.normalization, robot), builds, forces, apex,
                         batch_states=a.batch_states, max_states=a.max_states, max_seconds=a.max_seconds,
                         checkpoint_seconds=a.checkpoint_seconds, nthread=a.threads,
                         meta={"profile": profile, "strength": a.strength, "agent": a.agent}, robot=robot)
    for build, out, mesh in zip(builds, outs, meshes):
        reused = mesh.meta.get("reused_transitions")
        print(f"mesh {out}: {mesh.n_states} states, complete {mesh.complete}, failing transitions "
              f"{mesh.failure_fraction:.4f}" + (f", {reused} transitions reused" if reused is not None else ""),
              file=sys.stderr)
        mesh.save(out)
        if len(builds) > 1:  # a killed job's rerun resumes the finished ones from here
            mesh.save(build.checkpoint)
    if len(builds) > 1:
        for build in builds:
            if os.path.exists(build.checkpoint):
                os.remove(build.checkpoint)


def cmd_sampled_mesh(a) -> None:
    """Build the sampled cell map of an agent (Ulam / generalised cell mapping: k arrival samples
    per box, each expanded with M pushes drawn afresh from the profile; resumable)."""
    from fracmesh.agents import load_agent
    from fracmesh.experiments import apex_config, make_sampled_mesh

    profile, apex, robot = _json(a.profile), apex_config(_json(a.apex)), _robot(a)
    fp = _fingerprint(a, ("fracmesh.cellmap",), max_states=a.max_states, samples_per_box=a.samples_per_box,
                      pushes_per_sample=a.pushes_per_sample, push_seed=a.push_seed)
    mesh = make_sampled_mesh(load_agent(a.agent, a.normalization, robot), _load_seeds(a.seeds), profile, a.strength,
                             a.box, apex, samples_per_box=a.samples_per_box, pushes_per_sample=a.pushes_per_sample,
                             push_seed=a.push_seed, batch_samples=a.batch_samples, max_states=a.max_states,
                             max_seconds=a.max_seconds, checkpoint=a.out + ".partial.npz",
                             checkpoint_seconds=a.checkpoint_seconds, fingerprint=fp, nthread=a.threads,
                             meta={"profile": profile, "strength": a.strength, "agent": a.agent}, robot=robot)
    print(f"sampled mesh: {mesh.n_states} boxes, {len(mesh.samples)} samples, complete {mesh.complete}, "
          f"failing transitions {mesh.failure_fraction:.4f}", file=sys.stderr)
    mesh.save(a.out)


def load_any_mesh(path: str):
    """A paper mesh or a sampled cell map, by the kind its file says it is."""
    from fracmesh.cellmap import SampledMesh
    from fracmesh.mesh import Mesh

    meta, _ = atomic.load_npz(path, None, ())
    return SampledMesh.load(path) if meta.get("kind") == "sampled_mesh" else Mesh.load(path)


def cmd_analyse(a) -> None:
    """Analyse a mesh's Markov chain: lambda_2, 1/(1 - lambda_2), exact MFPT with posterior
    intervals, the chain's own Monte Carlo, mass concentration."""
    from fracmesh.experiments import analyse_mesh

    atomic.write_json(a.out, analyse_mesh(load_any_mesh(a.mesh), draws=a.draws, start=a.start))


def cmd_montecarlo(a) -> None:
    """Monte Carlo apexes to failure from the seed states, a fresh push at every apex (with
    --push-set: drawn from the profile's own finite set of pushes, the paper mesh's)."""
    from fracmesh.agents import load_agent
    from fracmesh.experiments import apex_config, run_montecarlo

    if a.unless_censored:
        fresh = atomic.read_json(a.unless_censored)
        if fresh.get("status") != "ok" or fresh.get("censored"):
            atomic.write_json(a.out, {"status": "skipped", "strength": a.strength,
                                      "why": "the fresh-push Monte Carlo has censored rollouts (its mean is a lower "
                                             "bound: no error to split against), or the agent does not hop"})
            atomic.save_npz(a.out_dist, {"kind": "montecarlo"}, steps=np.zeros(0, np.int64), censored=np.zeros(0, bool))
            return
    profile, apex = _json(a.profile), apex_config(_json(a.apex))
    robot = _robot(a)
    mc = run_montecarlo(load_agent(a.agent, a.normalization, robot), _load_seeds(a.seeds), profile, a.strength, apex,
                        a.rollouts, a.cap, a.seed, nthread=a.threads, robot=robot, push_set=a.push_set,
                        max_rollouts=a.max_rollouts)
    if mc is None:
        atomic.write_json(a.out, {"status": "no_hop", "strength": a.strength})
        atomic.save_npz(a.out_dist, {"kind": "montecarlo"}, steps=np.zeros(0, np.int64), censored=np.zeros(0, bool))
        return
    atomic.write_json(a.out, {**mc.summary(), "status": "ok", "strength": a.strength, "policy_steps": _steps()})
    atomic.save_npz(a.out_dist, {"kind": "montecarlo", "cap": a.cap}, steps=mc.steps, censored=mc.censored)


def cmd_trajectory_dim(a) -> None:
    """Mesh dimension D_m of one long undisturbed rollout (Table II, left column)."""
    from fracmesh.agents import load_agent
    from fracmesh.experiments import trajectory_dimension

    robot = _robot(a)
    out = trajectory_dimension(load_agent(a.agent, a.normalization, robot), a.steps, a.transient, a.seed, a.threads,
                               robot)
    atomic.write_json(a.out, {**out, "policy_steps": _steps()})


def cmd_select_best(a) -> None:
    """The agent with the smallest mesh (complete meshes first, then fewest states)."""
    import shutil

    from fracmesh.selection import rank

    rows = []
    for name, path, pol in zip(a.agents, a.analyses, a.policies, strict=True):
        with open(path) as f:
            r = json.load(f)
        rows.append((rank(r), name, pol, r["n_states"]))
    rows.sort(key=lambda t: t[0])  # stable: a tie goes to the first agent given
    best = rows[0]
    if best[0][0]:
        print("select-best: no agent of this regime hops; taking the first", file=sys.stderr)
    with atomic.atomic_path(a.out_policy) as tmp:
        shutil.copyfile(best[2], tmp)
    atomic.write_json(a.out, {"best": best[1], "policy": best[2], "n_states": best[3],
                              "candidates": {r[1]: r[3] for r in rows}})


def cmd_copy_chosen(a) -> None:
    """Copy the file of the agent a select-best choice names (the best agent's Table I meshes are its seed's)."""
    import shutil

    best = atomic.read_json(a.choice)["best"]
    files = dict(zip(a.agents, a.files, strict=True))
    if best not in files:
        raise ValueError(f"{a.choice} chose {best!r}, which is not among --agents {' '.join(a.agents)}")
    with atomic.atomic_path(a.out) as tmp:
        shutil.copyfile(files[best], tmp)
    print(f"copy-chosen: {files[best]} -> {a.out}", file=sys.stderr)


def cmd_tables(a) -> None:
    """Write one report table (CSV + Markdown) from its spec."""
    from fracmesh import tables

    tables.main(a.which, _json(a.spec), a.out_csv, a.out_md)


def cmd_figure(a) -> None:
    """Write one report figure (PNG + PDF) from its spec."""
    from fracmesh import figures

    figures.main(a.which, _json(a.spec), a.out_png, a.out_pdf)


def cmd_summary(a) -> None:
    """Write the run summary (per agent: return, meshes, MFPTs, wall times)."""
    from fracmesh import summary

    summary.main(_json(a.spec), a.out)


def cmd_results_page(a) -> None:
    """Write the results page (Markdown) and the HTML report's front page: every table and figure, the
    paper's values beside ours."""
    from fracmesh import results_page

    results_page.main(_json(a.spec), a.out, a.front)


def cmd_publish(a) -> None:
    """Copy a run's results (tables, figures, analysis JSONs) or trained agents to a published folder."""
    from fracmesh import publish

    files = (publish.publish_agents if a.agents else publish.publish_results)(a.source, a.to)
    print(f"published {len(files)} files from {a.source} to {a.to}", file=sys.stderr)


def cmd_compare(a) -> None:
    """Check that a regenerated run's tables equal the published ones (exit 1 naming each that differs)."""
    from fracmesh import publish

    bad = publish.compare(a.ours, a.published)
    if bad:
        raise SystemExit("fracmesh compare: tables differ from the published ones:\n  " + "\n  ".join(bad))
    print(f"fracmesh compare: every published table in {a.published}/tables is reproduced in {a.ours}/tables")


def cmd_redraw(a) -> None:
    """Redraw a published run's tables, figures and page from its committed JSONs (fracmesh.redraw): the
    table, figure, results-page and summary commands of a forced dry-run plan, reading the published copies."""
    from fracmesh import redraw

    redraw.main(a.plan, a.results, a.published)


def cmd_slurm_profile(a) -> None:
    """Write a SLURM profile whose per-rule memory comes from the benchmark files' measured peaks."""
    from fracmesh import slurm_profile

    peaks = slurm_profile.peak_rss(a.benchmarks)
    if not peaks:
        raise SystemExit(f"fracmesh slurm-profile: no benchmark files under {a.benchmarks} (run the workflow first)")
    prof = slurm_profile.profile(peaks, a.partition, a.account)
    atomic.write_text(a.out, slurm_profile.render(prof, peaks, a.benchmarks))
    print(f"wrote {a.out}: mem_mb for {len(peaks)} measured rules", file=sys.stderr)


def cmd_agent_report(a) -> None:
    """Write one agent's tables, figures and report page (the analyse-policy target)."""
    from fracmesh import figures, results_page, tables

    spec, root = _json(a.spec), os.path.dirname(a.out)
    for name, t in spec["tables"].items():
        tables.main(name, t, os.path.join(root, "tables", f"{name}.csv"), os.path.join(root, "tables", f"{name}.md"))
    for name, f in spec["figures"].items():
        figures.main(name, f, os.path.join(root, "figures", f"{name}.png"), os.path.join(root, "figures", f"{name}.pdf"))
    results_page.main(spec["page"], a.out)


def cmd_analyse_policy(a) -> None:
    """Run one policy file (fracmesh .npz, any SB3 .zip) through seeds, Table I meshes, MFPT, Monte Carlo
    and the robustness sweep, by the workflow's own rules and cache."""
    from fracmesh import analyse_policy

    analyse_policy.run(a.path, name=a.name, strengths=a.strengths, normalization=a.normalization, cores=a.cores,
                       configfiles=a.configfile, out=a.out, dry_run=a.dry_run, env_id=_robot(a).env_id)


DESCRIPTION = ("fracmesh: mesh-based reachability analysis of locomotion policies (Gillen & Byl). "
               "The workflow's rules call these commands; each reads its inputs, calls the library and writes its "
               "outputs atomically. Options marked JSON take a JSON string.")
EXAMPLES = """examples:
  fracmesh analyse-policy path/to/Hopper-v3.zip --strengths 1 15      one policy through the whole analysis
  fracmesh seeds --agent policy.npz --out seeds.npz                    apex seed states of a policy
  fracmesh mesh --agent policy.npz --seeds seeds.npz --box 0.2 \\
      --profile '{"kind": "random_xz", "n": 100, "low": 5, "high": 15, "seed": 0}' --out mesh.npz
  fracmesh sampled-mesh ... --samples-per-box 10 --pushes-per-sample 10 --out cellmap.npz
  fracmesh analyse --mesh mesh.npz --out analysis.json                 lambda_2, MFPT with 95 % intervals
  fracmesh <command> --help                                            every option of a command"""
OPTION_HELP = {
    "agent": "the policy file: a fracmesh linear policy (.npz) or a Stable-Baselines3 / rl-zoo model (.zip)",
    "normalization": "an SB3 agent's observation statistics (fracmesh _norm.npz or vecnormalize.pkl), if not beside it; "
                     "'none' for a model trained on raw observations (required then: missing statistics are an error)",
    "env": "the robot: a gymnasium id (Hopper-v5, Walker2d-v5)",
    "seeds": "the seed states file written by `fracmesh seeds`",
    "profile": 'JSON push profile, e.g. {"kind": "linear", "n": 25, "low": -15, "high": 15, "axis": "x"} or '
               '{"kind": "random_xz", "n": 100, "low": 5, "high": 15, "seed": 0} (newtons)',
    "strength": "multiplier of every push force (1 = the paper's newtons)",
    "box": "box side in normalised units: (state - mu) / sigma of the policy's training statistics",
    "apex": 'JSON apex-map options: {"push_duration": s, "min_steps": n, "max_steps": n, "failure": "height"|"unhealthy"|"one_peak", '
            '"min_dip": m (one_peak\'s tolerance), "require_flight": bool}',
    "out": "the output file (written atomically)",
    "threads": "simulation threads (0: all cores)",
    "max_states": "stop the build at this many states (the result is flagged incomplete, never analysed as complete)",
    "max_seconds": "stop the build after this many seconds (flagged incomplete)",
    "checkpoint_seconds": "save progress this often; a rerun with the same inputs resumes, other inputs discard it",
    "batch_states": "queued states expanded per batched simulator call",
    "batch_samples": "queued samples expanded per batched simulator call",
    "samples_per_box": "k: arrival states kept per box, each expanded",
    "pushes_per_sample": "M: pushes drawn afresh from the profile's distribution for each sample",
    "push_seed": "seed of the fresh pushes (sample q draws from default_rng([seed, q]))",
    "draws": "Dirichlet posterior draws for the MFPT's 95 %% interval",
    "start": "where the chain starts: seed_states (each seed box weighted by its seed states, as the Monte Carlo "
             "starts) or seed_boxes (each seed box once: the published reference run's)",
    "rollouts": "Monte Carlo rollouts (started round robin from the seed states)",
    "max_rollouts": "with it, a second stage of rollouts where the first fell early, up to this many in all, at "
                    "most rollouts x cap apexes (a safe case's cost; fracmesh.montecarlo.second_stage)",
    "cap": "apexes after which a rollout is censored (its mean is then a lower bound)",
    "seed": "random seed",
    "push_set": "draw each apex's push from the profile's own finite set (the paper mesh's) instead of afresh",
    "unless_censored": "a fresh Monte Carlo summary: if any of its rollouts was censored, write 'skipped' instead of running",
    "spec": "JSON spec naming the input files (built by the workflow)",
    "strengths": "push strengths (multipliers) of the MFPT validation and robustness sweep",
    "name": "the agent's name in the results (a letter, then letters, digits, '-' or single '_')",
    "cores": "cores Snakemake may use",
    "configfile": "config files overlaid on config/policy.yaml (default: that file alone)",
    "dry_run": "plan the jobs and print them, run nothing",
    "hyper": "JSON ARS hyperparameters (config ars.hyper keys)",
    "hyperparams": "JSON SB3 hyperparameters",
    "bound": "policy steps/s of one core's bare physics loop to price jobs at: 'model' (the machine the plan's "
             "constants were fitted on), 'measure' (this machine now, 2 s), or a number",
    "published": "a published run's folder (reference): compare and redraw read its files; plan prices each output it "
                 "records by the policy steps recorded where the settings match, and a seed it lacks by its regime's "
                 "seeds at the same output",
}


def _number(kind: type, least: float | None = None, strict: bool = False):
    """An argparse type: a finite ``kind`` at least (or, ``strict``, above) ``least``; a bad value is one usage line."""

    def parse(text: str):
        try:
            x = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a{'n integer' if kind is int else ' number'}") from None
        if isinstance(x, float) and not np.isfinite(x):
            raise argparse.ArgumentTypeError(f"{text!r} is not finite")
        if least is not None and (x <= least if strict else x < least):
            raise argparse.ArgumentTypeError(f"{text!r} must be {'above' if strict else 'at least'} {least:g}")
        return x

    return parse


NONNEG, POSITIVE, POSITIVE_REAL = _number(int, 0), _number(int, 1), _number(float, 0, strict=True)


class _Parser(argparse.ArgumentParser):
    """A bad flag is one line naming it (``--help`` shows the usage)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def cmd_plan(a) -> None:
    """Print the planned policy steps and hours per stage of a config's run, on N cores."""
    from fracmesh import plan
    from fracmesh.analyse_policy import workflow_root

    published = plan.Published(a.published) if a.published else None
    if a.published and not published.exact:
        raise SystemExit(f"fracmesh plan: --published {a.published!r} holds no published analysis or Monte Carlo")
    text = plan.dry_run(a.target, a.configfile, workflow_root())
    bound = plan.machine_bound() if a.bound == "measure" else plan.BOUND if a.bound == "model" else float(a.bound)
    print(f"Plan of `snakemake {a.target}` with {' '.join(a.configfile) or 'config/config.yaml'} (every job, "
          f"cached or not), on cores of physics bound {bound:.3g} policy steps/s"
          + (f" (measured now: x{bound / plan.BOUND:.2f} the model's {plan.BOUND:.3g})" if a.bound == "measure" else "")
          + (f"; meshes and Monte Carlo priced by {a.published}/ where it publishes them or their regime's other seeds"
             if a.published else "") + ":\n")
    print(plan.render(plan.estimate(text, bound, published), a.cores))


def cmd_physics_bound(a) -> None:
    """Measure the physics bound: policy steps/s of a bare single-thread mj_step loop (the cost table's yardstick)."""
    from fracmesh.physics_bound import physics_bound
    from fracmesh.policies import LinearPolicy

    robot = _robot(a)
    atomic.write_json(a.out, {"policy_steps_per_s": physics_bound(LinearPolicy.load(a.policy), a.seconds, robot),
                              "env": robot.env_id, "seconds": a.seconds, "versions": _versions()})


def cmd_cost(a) -> None:
    """Write the cost table of a run: per stage policy steps, wall time, steps/s against the bound."""
    from fracmesh import cost

    cost.main(_json(a.spec), a.out_csv, a.out_md)


def _bound(text: str) -> str:
    """--bound: 'model', 'measure' or a positive number (as its text); anything else is one usage line."""
    if text not in ("model", "measure"):
        _number(float, 0.0, strict=True)(text)
    return text


def parser() -> argparse.ArgumentParser:
    from fracmesh.baselines import EVAL_EVERY
    from fracmesh.experiments import CHAIN_STARTS

    p = _Parser(prog="fracmesh", description=DESCRIPTION, epilog=EXAMPLES,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def cmd(command, fn, **kw):
        doc = " ".join((fn.__doc__ or "").split()).replace("``", "")
        s = sub.add_parser(command, help=doc.split(". ")[0].rstrip("."), description=doc, parents=[],
                           formatter_class=argparse.ArgumentDefaultsHelpFormatter)
        s.set_defaults(fn=fn)
        for flag, opts in kw.items():
            s.add_argument("--" + flag.replace("_", "-"), dest=flag, **{"help": OPTION_HELP.get(flag, " "), **opts})
        return s

    req = lambda t=str: {"type": t, "required": True}
    opt = lambda t, d: {"type": t, "default": d}
    threads = opt(NONNEG, 0)
    norm = opt(str, None)  # an SB3 agent's observation statistics (.npz or vecnormalize.pkl), if not beside it
    env = opt(str, "Hopper-v5")  # the robot: a gymnasium id (fracmesh.robots)
    cmd("train-ars", cmd_train_ars, regime=req(), seed=req(NONNEG), epochs=req(POSITIVE), init=opt(str, None),
        hyper=opt(str, "{}"), out=req(), metrics=req(), checkpoint=opt(str, None), threads=threads, env=env)
    cmd("train-sb3", cmd_train_sb3, algo=req(), seed=req(NONNEG), timesteps=req(POSITIVE), hyperparams=opt(str, "{}"),
        eval_every=opt(POSITIVE, EVAL_EVERY), out=req(), summary=req(), env=env)
    cmd("seeds", cmd_seeds, agent=req(), normalization=norm, env=env, apex=opt(str, "{}"), n_initial=opt(POSITIVE, 10), drop=opt(NONNEG, 5),
        keep=opt(POSITIVE, 3), seed=opt(NONNEG, 0), out=req(), threads=threads)
    cmd("pooled-scale", cmd_pooled_scale, agents={"nargs": "+", "required": True},
        policies={"nargs": "+", "required": True}, out=req(), env=env)
    cmd("rescale-seeds", cmd_rescale_seeds, seeds=req(), scale=req(), out=req(), env=env)
    several = lambda t, what: {"type": t, "nargs": "+", "required": True, "help": what}
    cmd("mesh", cmd_mesh, agent=req(), normalization=norm, env=env,
        seeds=several(str, "seed state files of `fracmesh seeds`: one, or one per --box (their mu and sigma are the scale)"),
        profile=req(), strength=opt(POSITIVE_REAL, 1.0),
        box=several(POSITIVE_REAL, "box sides in normalised units ((state - mu) / sigma of the seeds' statistics), one per mesh"),
        apex=opt(str, "{}"), batch_states=opt(POSITIVE, 64), max_states=opt(POSITIVE, None), max_seconds=opt(POSITIVE_REAL, None),
        checkpoint_seconds=opt(_number(float, 0), 300.0),
        out=several(str, "the output files, one per --box (each written atomically)"), threads=threads)
    cmd("sampled-mesh", cmd_sampled_mesh, agent=req(), normalization=norm, env=env, seeds=req(), profile=req(),
        strength=opt(POSITIVE_REAL, 1.0), box=req(POSITIVE_REAL), apex=opt(str, "{}"), samples_per_box=opt(POSITIVE, 10),
        pushes_per_sample=opt(POSITIVE, 10), push_seed=opt(NONNEG, 0), batch_samples=opt(POSITIVE, 64), max_states=opt(POSITIVE, None),
        max_seconds=opt(POSITIVE_REAL, None), checkpoint_seconds=opt(_number(float, 0), 300.0), out=req(), threads=threads)
    cmd("analyse", cmd_analyse, mesh=req(), out=req(), draws=opt(POSITIVE, 200),
        start={"choices": CHAIN_STARTS, "default": CHAIN_STARTS[0]})
    cmd("montecarlo", cmd_montecarlo, agent=req(), normalization=norm, env=env, seeds=req(), profile=req(), strength=opt(POSITIVE_REAL, 1.0),
        apex=opt(str, "{}"), rollouts=req(POSITIVE), max_rollouts=opt(POSITIVE, None), cap=req(POSITIVE), seed=opt(NONNEG, 0),
        out=req(), out_dist=req(),
        threads=threads, push_set={"action": "store_true"}, unless_censored=opt(str, None))
    cmd("trajectory-dim", cmd_trajectory_dim, agent=req(), normalization=norm, env=env, steps=opt(POSITIVE, 10000), transient=opt(NONNEG, 200),
        seed=opt(NONNEG, 0), out=req(), threads=threads)
    cmd("select-best", cmd_select_best, agents={"nargs": "+", "required": True},
        analyses={"nargs": "+", "required": True}, policies={"nargs": "+", "required": True}, out=req(),
        out_policy=req())
    cmd("copy-chosen", cmd_copy_chosen, choice=req(), agents={"nargs": "+", "required": True},
        files={"nargs": "+", "required": True}, out=req())
    cmd("table", cmd_tables, which=req(), spec=req(), out_csv=req(), out_md=req())
    cmd("figure", cmd_figure, which=req(), spec=req(), out_png=req(), out_pdf=req())
    cmd("summary", cmd_summary, spec=req(), out=req())
    cmd("results-page", cmd_results_page, spec=req(), out=req(), front=opt(str, None))
    cmd("publish", cmd_publish, source=req(), to=req(), agents={"action": "store_true"})
    cmd("compare", cmd_compare, ours=req(), published=req())
    cmd("redraw", cmd_redraw, plan=req(), results=opt(str, "results"), published=req())
    cmd("slurm-profile", cmd_slurm_profile, benchmarks=opt(str, "benchmarks/rules"), partition=opt(str, "compute"),
        account=opt(str, None), out=opt(str, "profiles/slurm/config.yaml"))
    cmd("agent-report", cmd_agent_report, spec=req(), out=req())
    cmd("physics-bound", cmd_physics_bound, policy=req(), env=env, seconds=opt(float, 5.0), out=req())
    cmd("cost", cmd_cost, spec=req(), out_csv=req(), out_md=req())
    cmd("plan", cmd_plan, target=opt(str, "all"), configfile={"nargs": "*", "default": []},
        cores={"type": int, "nargs": "+", "default": [2, 16, 64]}, bound=opt(_bound, "model"), published=opt(str, None))
    ap = cmd("analyse-policy", cmd_analyse_policy, name=opt(str, None), strengths={"type": float, "nargs": "+", "default": None},
             normalization=norm, env=env, cores=opt(POSITIVE, 2), configfile={"nargs": "*", "default": []}, out=opt(str, None),
             dry_run={"action": "store_true"})
    ap.add_argument("path", help="the policy file: a fracmesh .npz or an SB3 / rl-zoo .zip")
    return p


def main(argv: list[str] | None = None) -> None:
    a = parser().parse_args(argv)
    for k, v in vars(a).items():  # an output named like an existing folder: say so before any work
        if not k.startswith("out") or a.command == "analyse-policy":
            continue
        for path in (v if isinstance(v, list) else [v]):
            if isinstance(path, str) and os.path.isdir(path):
                raise SystemExit(f"fracmesh {a.command}: --{k.replace('_', '-')} {path} is a directory, not a file to write")
    try:
        a.fn(a)
    except (ValueError, FileNotFoundError, IsADirectoryError) as exc:
        raise SystemExit(f"fracmesh {a.command}: {exc}".splitlines()[0]) from None
    except KeyError as exc:  # a JSON option or file without a key the command needs
        raise SystemExit(f"fracmesh {a.command}: a JSON option or input file lacks the key {exc}") from None


if __name__ == "__main__":
    main()
