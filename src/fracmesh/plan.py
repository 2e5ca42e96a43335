"""Cost before a run: policy steps and hours per stage of the jobs Snakemake plans, on N cores.

``estimate`` reads the ``fracmesh ...`` shell commands of a dry run (``snakemake -n -p``), so it
prices what will really run (cached outputs cost nothing). Each command's policy steps come from
its arguments and a size model; core-seconds from a per-job overhead plus the steps over the
physics bound (``BOUND``, one core) times a measured efficiency per stage. The models' constants
are fitted to the reference run by ``benchmarks/fit_plan_model.py``, per agent group (ARS regime
or SB3 algorithm, read from a command's ``--seeds`` file): mesh sizes by profile, push strength
and box, and how long a gait survives a push strength (Monte Carlo).

A published run (``Published``, ``reference/``) prices better than the model: a planned output it holds is
priced by the policy steps its file records, and an agent it does not hold (a new seed) by the mean of its
regime's seeds that it holds at the same output. The model is left for what neither covers.
"""

from __future__ import annotations

import json
import os
import re
import shlex
from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np

BOUND = 15_300.0  # policy steps/s of one core: a bare Hopper mj_step(nstep=4) loop (design notes)
# Core-seconds of a job = overhead + policy steps / (BOUND x efficiency). Mesh and Monte Carlo: least squares
# over the reference run's timed jobs (benchmarks/fit_plan_model.py); the others from the design notes.
EFFICIENCY = {"train-ars": 0.95, "seeds": 0.5, "mesh": 0.87, "montecarlo": 0.81, "trajectory-dim": 0.8}
JOB_OVERHEAD_S = {"mesh": 3.6, "montecarlo": 9.8}
# A sampled cell map (fracmesh.cellmap) against the paper mesh at the same box, measured on one agent
# (the best fractal noise agent at x30, boxes 0.9-0.5, 10 x 10): 0.6-0.9x the boxes, ~4 arrivals a box.
# Not yet fitted by benchmarks/fit_plan_model.py.
SAMPLED_BOX_RATIO, SAMPLED_ARRIVALS = 0.75, 4
# Of a mesh's transitions in a job of several (fracmesh mesh --box b1 b2 ...: finest box first in each scale),
# the share the memo serves: a coarser box of the scale just built, the finest box of the next scale.
# Measured (reused_transitions) on the groups the workflow builds (best.box alone, benchmarks/bench_mesh_group.py):
# standard noise s1 0.17-0.36 of its coarser own-scale meshes of 14 states or more, all of the 2-state ones,
# 0.25 of its pooled box 0.1; standard s0 0.40 and 0.67, and 0.08 of its pooled box 0.1 (236 states); PPO s0's
# capped meshes 0.07-0.16. Set low: the meshes that cost the most reuse the least.
MEMO_REUSE = {"coarser": 0.3, "other scale": 0.2}
LIGHT_JOB_S = 1.6  # a job without simulation (analyse, table, figure: 0.6 s measured) + Snakemake's 0.5 s between jobs x 2 cores
SB3_RATE = {"ppo": 900.0, "sac": 60.0}  # env steps/s of SB3 training on one core (gradient steps dominate)
STEPS_PER_HOP = 83.2  # policy steps per apex of a Monte Carlo rollout (reference run)
STEPS_PER_TRANSITION = 57.7  # policy steps per mesh transition (state x push; failures end early; reference run)
EPISODE_FILL = {"standard": 0.70, "fine-tune": 0.95}  # mean perturbed episode length / 1000 during ARS training
# Mesh size of a hopping gait of agent group g: N = max(MESH_FLOOR, MESH_AT_01[k] GROUP_MESH[g] s^STRENGTH_EXP
# (0.1 / d)^MESH_DIM[k]) at push strength s (multiple of the paper's newtons), box d and profile kind k. Least
# squares in log space over the reference run's 130 complete meshes, times Duan's smearing factor (2.19), so
# that it prices the mean mesh of a group, not its geometric mean. Within a group agents still differ
# ~15-fold (seed 4's fractal agent): the model prices a grid's sum, not one agent.
MESH_AT_01 = {"linear": 151.9, "random_xz": 116.8}
MESH_DIM = {"linear": 1.86, "random_xz": 2.26}
STRENGTH_EXP = 1.68
GROUP_MESH = {"fractal": 1.0, "fractal_noise": 0.948, "ppo": 9.384, "sac": 0.813, "standard": 4.121,
              "standard_noise": 2.874}
MESH_FLOOR = 3.0
# Mean apexes to failure under random pushes, per group and strength: the pooled geometric MLE
# sum(apexes) / falls of the reference run's Monte Carlo (no fall: the lower bound, sum(apexes)). Log-log
# interpolation, extrapolated with the end slopes. An agent outside these groups is priced by their mean.
APEXES_TO_FAILURE = {
    "fractal": {1: 1e4, 5: 1e4, 10: 1e4, 20: 8.9, 30: 5.4, 40: 4.3},
    "fractal_noise": {1: 1.1e5, 5: 1e4, 10: 1e4, 20: 1e4, 30: 54.1, 40: 12.6},
    "ppo": {1: 1e4, 5: 1967.6, 10: 57.9, 20: 8.9, 30: 5.8, 40: 5.2},
    "sac": {1: 1.5, 5: 1.5, 10: 1.4, 20: 1.3, 30: 1.3, 40: 1.4},
    "standard": {1: 1e4, 5: 1e4, 10: 4935.5, 20: 22.1, 30: 7.8, 40: 5.7},
    "standard_noise": {1: 1e4, 5: 4964.5, 10: 21.4, 20: 7.1, 30: 5.3, 40: 4.8},
}


def agent_group(agent: str) -> str:
    """The group whose cost an agent's jobs are priced by: its ARS regime or SB3 algorithm
    (``fractal_noise_s3``, ``best_fractal_noise``, its pooled-scale view ``fractal_noise_s3-pooled`` ->
    ``fractal_noise``; ``ppo_s0``, ``zoo_ppo`` -> ``ppo``)."""
    return re.sub(r"^(best_|zoo_)|_s\d+(-pooled)?$", "", agent)


@dataclass
class Stage:
    jobs: int = 0
    policy_steps: float = 0.0
    core_seconds: float = 0.0
    longest_s: float = 0.0  # the longest single job (core-seconds / its threads): no core count beats it
    notes: set[str] = field(default_factory=set)


# A run's output (results/<stage>/...) and the published file that records its policy steps (reference/<folder>/...).
PUBLISHED_FOLDER = {"mesh": ("analysis", ".npz"), "sampled": ("sampled_analysis", ".npz"),
                    "montecarlo": ("montecarlo", ".json"), "montecarlo_pushset": ("montecarlo_pushset", ".json")}


class Published:
    """What the outputs of a published run cost (``root``: ``reference/``), keyed by the path a run writes them to
    (``results/mesh/<agent>/<profile>/x<s>/box<d>.npz`` for ``analysis/<agent>/...json``), with what the price
    holds for: a mesh's size and completeness, a Monte Carlo's rollouts, cap and censored count.

    ``steps(out, max_states)``: a mesh's policy steps as if built alone (its own plus the memo's lookups,
    ``reused_transitions``, at its steps per transition), scaled down where it holds more than the planned cap;
    that output's, else the mean over the published seeds of its regime and scale at the same output
    (``standard_s7/...`` from ``standard_s0/...``, ...); None where none is published, or where a published mesh
    stopped at a cap below the planned one (what it would cost beyond is not known). ``monte_carlo(out)``: the
    record of a Monte Carlo output, or None."""

    def __init__(self, root: str):
        self.exact: dict[str, dict] = {}
        self.pooled: dict[str, list[dict]] = defaultdict(list)
        for stage, (folder, ext) in PUBLISHED_FOLDER.items():
            base = os.path.join(root, folder)
            for dirpath, _, files in os.walk(base):
                for name in files:
                    if not name.endswith(".json"):
                        continue
                    rel = os.path.relpath(os.path.join(dirpath, name), base)
                    try:
                        with open(os.path.join(dirpath, name)) as f:
                            rec = json.load(f)
                    except (OSError, ValueError):
                        continue
                    if not isinstance(rec, dict) or not isinstance(rec.get("policy_steps"), (int, float)):
                        continue
                    out = f"results/{stage}/{rel[:-len('.json')]}{ext}"
                    self.exact[out] = {"steps": float(rec["policy_steps"]) + float(rec.get("reused_transitions") or 0)
                                       * float(rec.get("steps_per_transition") or 0),
                                       **{k: rec.get(k) for k in ("n_states", "complete", "n", "cap", "censored", "status")}}
                    self.pooled[_seedless(out)].append(self.exact[out])

    def steps(self, out: str, max_states: float = float("inf")) -> float | None:
        recs = [self.exact[out]] if out in self.exact else self.pooled.get(_seedless(out))
        if not recs:
            return None
        priced = []
        for r in recs:
            n = r.get("n_states")
            if n and r.get("complete") is False and max_states > n:
                return None  # stopped at a lower cap than this run's: its cost beyond that is unknown
            priced.append(r["steps"] * (min(1.0, max_states / n) if n else 1.0))
        return float(np.mean(priced))

    def monte_carlo(self, out: str) -> dict | None:
        return self.exact.get(out)


def _seedless(out: str) -> str:
    """An output path with its agent's seed number dropped (``results/mesh/standard_s3-pooled/...`` ->
    ``results/mesh/standard_sN-pooled/...``)."""
    return re.sub(r"_s\d+(?=(-pooled)?/)", "_sN", out, count=1)


def _args(cmd: str) -> tuple[str, dict[str, str]]:
    """``fracmesh <sub> --key value ...`` -> (sub, {key: value}) (flags without a value map to ""; an option
    of several values, ``fracmesh mesh --box 0.1 0.2``, maps to them joined by spaces)."""
    words = shlex.split(cmd)
    sub, opts, i = words[1], {}, 2
    while i < len(words):
        if words[i].startswith("--"):
            key, j = words[i][2:], i + 1
            while j < len(words) and not words[j].startswith("--"):
                j += 1
            opts[key] = " ".join(words[i + 1 : j])
            i = j
        else:
            i += 1
    return sub, opts


def mesh_states(profile: dict, strength: float, box: float, group: str | None = None) -> float:
    """Expected mesh size of a hopping gait of agent ``group`` (None: the groups' mean) at ``box`` under
    ``profile`` scaled by ``strength``."""
    kind = profile.get("kind", "linear")
    factor = GROUP_MESH[group] if group in GROUP_MESH else float(np.mean(list(GROUP_MESH.values())))
    return max(MESH_FLOOR, MESH_AT_01[kind] * factor * strength**STRENGTH_EXP * (0.1 / box) ** MESH_DIM[kind])


def apexes_to_failure(strength: float, group: str) -> float:
    """Expected apexes before a hopping gait of ``group`` falls at ``strength`` (uncapped; log-log in
    APEXES_TO_FAILURE[group])."""
    curve = APEXES_TO_FAILURE[group]
    s = np.log(sorted(curve))
    h = np.log([curve[k] for k in sorted(curve)])
    x = np.log(strength)
    i = int(np.clip(np.searchsorted(s, x) - 1, 0, len(s) - 2))  # the segment (end segments extrapolate)
    return float(np.exp(h[i] + (h[i + 1] - h[i]) * (x - s[i]) / (s[i + 1] - s[i])))


def capped_apexes(strength: float, cap: int, group: str | None = None) -> float:
    """Mean of min(cap, K) for K geometric with mean ``apexes_to_failure(strength, group)``; for a group
    outside APEXES_TO_FAILURE, the mean over its groups."""
    if group not in APEXES_TO_FAILURE:
        return float(np.mean([capped_apexes(strength, cap, g) for g in APEXES_TO_FAILURE]))
    mean = max(1.0, apexes_to_failure(strength, group))
    return mean * (1.0 - (1.0 - 1.0 / mean) ** cap) if mean > 1.0 else 1.0


def censored_probability(strength: float, cap: int, rollouts: int, group: str | None = None) -> float:
    """Probability that some of ``rollouts`` rollouts (apexes to failure geometric with mean
    ``apexes_to_failure(strength, group)``) reach ``cap``: a Monte Carlo that is only a lower bound. For a
    group outside APEXES_TO_FAILURE, the mean over its groups."""
    if group not in APEXES_TO_FAILURE:
        return float(np.mean([censored_probability(strength, cap, rollouts, g) for g in APEXES_TO_FAILURE]))
    mean = max(1.0, apexes_to_failure(strength, group))
    one = (1.0 - 1.0 / mean) ** cap if mean > 1.0 else 0.0
    return 1.0 - (1.0 - one) ** rollouts


def _group(o: dict[str, str]) -> str:
    """The agent group of a mesh / Monte Carlo command, from its ``--seeds`` file (``results/seeds/<agent>.npz``)."""
    return agent_group(os.path.splitext(os.path.basename((o.get("seeds") or " ").split()[0]))[0])


def job_cost(sub: str, o: dict[str, str], bound: float = BOUND,
             published: Published | None = None) -> tuple[str, float, float]:
    """(stage, policy steps, core-seconds) of one planned fracmesh command, on cores whose bare physics loop
    runs ``bound`` policy steps/s (the model's reference machine by default; ``machine_bound`` measures this one);
    a mesh or Monte Carlo by what ``published`` records of its output where it records it."""
    max_states = float(o.get("max-states") or "inf")
    known = (lambda out: published.steps(out, max_states)) if published is not None else (lambda out: None)
    if sub == "train-ars":
        hyper = json.loads(o.get("hyper", "{}"))
        epochs = int(o["epochs"])
        fill = EPISODE_FILL["fine-tune" if "init" in o else "standard"]
        if "init" in o:
            epochs = max(1, epochs - hyper.get("base_epochs", 200))
        per_epoch = 2 * hyper.get("n_directions", 50) + hyper.get("eval_episodes", 3)
        steps = epochs * per_epoch * 1000 * fill
        return sub, steps, steps / (bound * EFFICIENCY[sub])
    if sub == "train-sb3":
        steps = float(o["timesteps"])
        return sub, steps, steps / SB3_RATE.get(o["algo"], 100.0)
    if sub == "seeds":
        steps = int(o.get("n-initial", 10)) * (int(o.get("drop", 5)) + int(o.get("keep", 3))) * 120 + 10_000
        return sub, steps, steps / (bound * EFFICIENCY[sub])
    if sub == "mesh":  # a build stops at --max-states (then flagged incomplete); several boxes share a memo
        profile = json.loads(o["profile"])
        boxes = [float(b) for b in o["box"].split()]
        strength, group = float(o.get("strength", 1)), _group(o)
        outs = o.get("out", "").split()
        steps = 0.0
        for i, box in enumerate(boxes):
            alone = known(outs[i]) if i < len(outs) else None
            if alone is None:
                alone = min(mesh_states(profile, strength, box, group), max_states) * profile.get("n", 25) * STEPS_PER_TRANSITION
            reused = 0.0 if i == 0 else MEMO_REUSE["coarser" if box > boxes[i - 1] else "other scale"]
            steps += (1.0 - reused) * alone
        return sub, steps, JOB_OVERHEAD_S[sub] + steps / (bound * EFFICIENCY[sub])
    if sub == "sampled-mesh":  # boxes like the paper mesh's; each gets min(k, SAMPLED_ARRIVALS) samples of M pushes
        profile = json.loads(o["profile"])
        steps = known(o.get("out", ""))
        if steps is None:
            boxes = min(SAMPLED_BOX_RATIO * mesh_states(profile, float(o.get("strength", 1)), float(o["box"]), _group(o)),
                        max_states)
            samples = boxes * min(int(o.get("samples-per-box", 10)), SAMPLED_ARRIVALS)
            steps = samples * int(o.get("pushes-per-sample", 10)) * STEPS_PER_TRANSITION
        return "mesh", steps, JOB_OVERHEAD_S["mesh"] + steps / (bound * EFFICIENCY["mesh"])
    if sub == "montecarlo":  # with --push-set too: the same rollouts, pushes from a fixed set
        strength, cap, rollouts = float(o.get("strength", 1)), int(o["cap"]), int(o["rollouts"])
        most = int(o.get("max-rollouts") or rollouts)  # a second stage: up to most rollouts, rollouts x cap apexes,

        def same(r: dict | None) -> bool:  # a published run of these settings (its rollouts: the first stage's or more)
            return bool(r) and r.get("status") == "ok" and r.get("cap") == cap and rollouts <= (r.get("n") or 0) <= most

        if published is not None:
            fresh = published.monte_carlo(o["unless-censored"]) if "unless-censored" in o else None
            if same(fresh) and fresh.get("censored"):  # the fresh run it stands beside is censored: it is skipped
                return sub, 0.0, LIGHT_JOB_S
            own = published.monte_carlo(o.get("out", ""))
            if same(own):
                return sub, own["steps"], JOB_OVERHEAD_S[sub] + own["steps"] / (bound * EFFICIENCY[sub])
        apexes = capped_apexes(strength, cap, _group(o))
        total = min(most, rollouts * cap / apexes)  # and only where it at least doubles the rollouts
        steps = (total if total >= 2 * rollouts else rollouts) * apexes * STEPS_PER_HOP
        if "unless-censored" in o:  # skipped where the fresh one beside it (the same cap; these rollouts stand for its) was censored
            steps *= 1.0 - censored_probability(strength, cap, rollouts, _group(o))
        return sub, steps, JOB_OVERHEAD_S[sub] + steps / (bound * EFFICIENCY[sub])
    if sub == "trajectory-dim":
        steps = float(o.get("steps", 10000))
        return sub, steps, steps / (bound * EFFICIENCY[sub])
    return sub, 0.0, LIGHT_JOB_S


def estimate(dry_run: str, bound: float = BOUND, published: Published | None = None) -> dict[str, Stage]:
    """Per stage: jobs, policy steps and core-seconds of the fracmesh commands in ``dry_run``'s text, on cores of
    physics bound ``bound`` (``job_cost``; the outputs ``published`` records priced by it)."""
    stages: dict[str, Stage] = defaultdict(Stage)
    base_epochs = {}
    cmds = [m.group(0) for line in dry_run.splitlines() for m in [re.search(r"fracmesh [a-z0-9-]+ .*?(?= 2> |$)", line)] if m]
    parsed = [_args(c) for c in cmds]
    for sub, o in parsed:  # a fine-tuning run trains epochs beyond its base agent's
        if sub == "train-ars" and "init" not in o:
            base_epochs[o["seed"]] = int(o["epochs"])
    for sub, o in parsed:
        if sub == "train-ars" and "init" in o:
            o = {**o, "hyper": json.dumps({**json.loads(o.get("hyper", "{}")), "base_epochs": base_epochs.get(o["seed"], 200)})}
        stage, steps, secs = job_cost(sub, o, bound, published)
        st = stages[stage]
        st.jobs += 1
        st.policy_steps += steps
        st.core_seconds += secs
        st.longest_s = max(st.longest_s, secs / max(1, int(o.get("threads", "1") or 1)))
    return dict(stages)


def machine_bound(seconds: float = 2.0, robot=None) -> float:
    """This machine's physics bound now: policy steps/s of one core's bare ``mj_step`` loop
    (``physics_bound.physics_bound`` with a zero linear policy, ``robot`` Hopper by default; a robot that falls
    and lies in contact runs ~15 % slower than a hopping one, measured: 2537 against 2936 steps/s). Shared
    machines drift several-fold from day to day; a plan priced at the model's ``BOUND`` assumes the machine
    its constants were fitted on."""
    from fracmesh.physics_bound import physics_bound
    from fracmesh.policies import LinearPolicy
    from fracmesh.robots import HOPPER

    robot = robot or HOPPER
    policy = LinearPolicy(np.zeros((robot.act_dim, robot.obs_dim)), np.zeros(robot.obs_dim), np.ones(robot.obs_dim))
    return physics_bound(policy, seconds, robot)


def render(stages: dict[str, Stage], cores: list[int]) -> str:
    """A Markdown table: stage, jobs, policy steps, hours on each of ``cores`` (jobs packed perfectly,
    but never below the stage's longest job)."""
    head = "| stage | jobs | policy steps | longest job (h) | " + " | ".join(f"hours on {c} cores" for c in cores) + " |"
    lines = [head, "|---|---|---|---|" + "---|" * len(cores)]
    total = Stage()
    for name, st in sorted(stages.items(), key=lambda kv: -kv[1].core_seconds):
        lines.append(f"| {name} | {st.jobs} | {st.policy_steps:.3g} | {st.longest_s / 3600:.2f} | "
                     + " | ".join(f"{max(st.core_seconds / c, st.longest_s) / 3600:.2f}" for c in cores) + " |")
        total.jobs += st.jobs
        total.policy_steps += st.policy_steps
        total.core_seconds += st.core_seconds
    longest = max((st.longest_s for st in stages.values()), default=0.0)
    lines.append(f"| **total** | {total.jobs} | {total.policy_steps:.3g} | {longest / 3600:.2f} | "
                 + " | ".join(f"**{max(total.core_seconds / c, longest) / 3600:.2f}**" for c in cores) + " |")
    return "\n".join(lines) + "\n"


def dry_run(target: str, configfiles: list[str], root: str) -> str:
    """The text of ``snakemake TARGET -n -p`` (every planned job's shell command) in ``root``; many cores, so that
    no job's threads are scaled down in the plan."""
    import subprocess

    from fracmesh.analyse_policy import snakemake_exe

    cmd = [snakemake_exe(), target, "-n", "-p", "--forceall", "--cores", "256"] + \
        (["--configfile", *configfiles] if configfiles else [])
    p = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    if p.returncode != 0:
        tail = [line for line in (p.stdout + p.stderr).splitlines() if line.strip()][-6:]
        raise ValueError("the dry run failed: " + " | ".join(tail))
    return p.stdout
