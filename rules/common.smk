# Config validation, the grid, agent resolution, wildcard constraints and target lists.
import functools
import json
import os
import re
import shlex
import sys
from collections import defaultdict

import yaml
from types import SimpleNamespace
from snakemake.utils import validate

# The rules call the `fracmesh` command: prefer the one installed beside the Python running
# Snakemake (`.venv/bin/snakemake ...` works without activating the venv; conda envs put theirs first).
_BIN = os.path.dirname(sys.executable)
if os.path.exists(os.path.join(_BIN, "fracmesh")):
    os.environ.update(PATH=os.pathsep.join([_BIN, os.getenv("PATH", "")]))

# The robot first: an unknown env is one line naming the choices (the schema's enum lists them).
_SCHEMA = yaml.safe_load(open(os.path.join(workflow.basedir, "config", "schema.yaml")))
_ENVS = _SCHEMA["properties"]["env"]["enum"]
if config.get("env", _ENVS[0]) not in _ENVS:
    raise ValueError(f"config: env {config['env']!r} is not a robot fracmesh knows: one of {', '.join(_ENVS)}")
def _non_finite(obj, where="config"):
    """The first key holding NaN or an infinity (YAML reads .nan and .inf as numbers the schema accepts)."""
    if isinstance(obj, dict):
        return next((k for key, v in obj.items() if (k := _non_finite(v, f"{where}.{key}"))), None)
    if isinstance(obj, list):
        return next((k for i, v in enumerate(obj) if (k := _non_finite(v, f"{where}[{i}]"))), None)
    return where if isinstance(obj, float) and obj != obj or obj in (float("inf"), float("-inf")) else None


if (_bad := _non_finite(config)):
    raise ValueError(f"{_bad}: NaN and infinities are not config values")
try:
    validate(config, "../config/schema.yaml")
except Exception as _exc:  # Snakemake wraps jsonschema's message (the whole schema) in a WorkflowError
    _why = next((l.split(":", 1)[1] for l in str(_exc).splitlines() if l.startswith("ValidationError:")), str(_exc))
    _at = re.search(r"On instance((?:\[[^\]]*\])*)", str(_exc))
    raise ValueError(f"config{_at.group(1) if _at else ''}: {_why.strip()}") from None

# Each robot's outputs, logs and rule benchmarks have their own root, so two robots never overwrite
# each other: the default robot (Hopper-v5) keeps results/, logs/, benchmarks/rules/; any other robot
# gets a folder named by its env id inside each (results/Walker2d-v5/...).
ENV = config["env"]
RES, LOGS, BENCH = (d if ENV == _ENVS[0] else f"{d}/{ENV}" for d in ("results", "logs", "benchmarks/rules"))


def res(path):
    """An output path under this robot's results root."""
    return f"{RES}/{path}"


def logs(path):
    return f"{LOGS}/{path}"


def bench(path):
    return f"{BENCH}/{path}"


# The physics bound's yardstick (the cost table): a committed agent that walks, closed loop.
BOUND_POLICY = {"Hopper-v5": "tests/data/hopper_ars_seed0.npz", "Walker2d-v5": "tests/data/walker2d_ars_seed0.npz"}[ENV]

# Checks the schema cannot express; each names the offending key.
_profiles = config["profiles"]
for _key, _name in [
    ("table_mesh_sizes.profile", config["table_mesh_sizes"]["profile"]),
    ("larger_meshes.profile", config["larger_meshes"]["profile"]),
    ("larger_meshes.per_seed.profile", config["larger_meshes"].get("per_seed", {}).get("profile", config["larger_meshes"]["profile"])),
    ("high_res.profile", config["high_res"]["profile"]),
    ("pca.profile", config.get("pca", config["high_res"])["profile"]),
    ("mfpt.profile", config["mfpt"]["profile"]),
    ("robustness.profile", config["robustness"]["profile"]),
]:
    if _name not in _profiles:
        raise ValueError(f"config: {_key} names profile {_name!r}, which is not in profiles ({', '.join(_profiles)})")
for _name, _p in _profiles.items():
    if _p["low"] > _p["high"]:
        raise ValueError(f"config: profiles.{_name}: low ({_p['low']}) is above high ({_p['high']})")
if config["ars"]["hyper"]["top_b"] > config["ars"]["hyper"]["n_directions"]:
    raise ValueError("config: ars.hyper.top_b must not exceed ars.hyper.n_directions")
if config["apex"]["min_steps"] >= config["apex"]["max_steps"]:
    raise ValueError("config: apex.min_steps must be below apex.max_steps")
if config["apex"].get("min_dip") and config["apex"]["failure"] != "one_peak":
    raise ValueError("config: apex.min_dip is one_peak's tolerance: set it only with apex.failure one_peak")
if config["robustness"].get("max_rollouts", config["robustness"]["rollouts"]) < config["robustness"]["rollouts"]:
    raise ValueError("config: robustness.max_rollouts must not be below robustness.rollouts")
ESTIMATORS = config.get("estimators", {})
if "paper" in ESTIMATORS:
    raise ValueError("config: estimators.paper: `paper` is Algorithm 1 itself, not a configurable estimator")
if "paper" not in config["robustness"].get("estimators", ["paper"]):
    raise ValueError("config: robustness.estimators must include paper: the sweep's mesh columns and draws are Algorithm 1's")
for _key, _names in [("mfpt.estimators", config["mfpt"].get("estimators", ["paper"])),
                     ("robustness.estimators", config["robustness"].get("estimators", ["paper"])),
                     ("convergence.estimators", config.get("convergence", {}).get("estimators", ["paper"]))] + [
        (f"convergence.cases[{_i}].estimators", _c["estimators"])
        for _i, _c in enumerate(config.get("convergence", {}).get("cases", [])) if "estimators" in _c]:
    for _name in _names:
        if _name != "paper" and _name not in ESTIMATORS:
            raise ValueError(f"config: {_key} names estimator {_name!r}, which is neither paper nor in estimators")
for _i, _case in enumerate(config.get("convergence", {}).get("cases", [])):
    for _name in _case["profiles"]:
        if _name not in _profiles:
            raise ValueError(f"config: convergence.cases[{_i}].profiles names profile {_name!r}, which is not in profiles")
if config["best"]["box"] not in config["table_mesh_sizes"]["boxes"]:
    raise ValueError(f"config: best.box ({config['best']['box']}) must be one of table_mesh_sizes.boxes")
# external agents: `name: model` or `name: {model: ..., normalization: ...}`
EXTERNAL = {k: v if isinstance(v, str) else v["model"] for k, v in config["external_agents"].items()}
EXTERNAL_NORM = {k: v["normalization"] for k, v in config["external_agents"].items() if isinstance(v, dict) and "normalization" in v}
for _name, _path in list(EXTERNAL.items()) + [(f"{k}.normalization", v) for k, v in EXTERNAL_NORM.items() if v != "none"]:
    if not os.path.exists(_path):
        raise ValueError(f"config: external_agents.{_name}: file {_path} does not exist")

REGIMES = config["ars"]["regimes"]
SEEDS = config["ars"]["seeds"]
# a regime's seeds: ars.seeds, or fewer (ars.regime_seeds) while a regime's agents are still being trained
SEEDS_OF = {r: config["ars"].get("regime_seeds", {}).get(r, SEEDS) for r in REGIMES}
for _r, _s in config["ars"].get("regime_seeds", {}).items():
    if _r not in REGIMES or not set(_s) <= set(SEEDS):
        raise ValueError(f"config: ars.regime_seeds.{_r} must name a regime of ars.regimes and seeds of ars.seeds")
for _r in config["larger_meshes"].get("per_seed", {}).get("regimes", []):
    if _r not in REGIMES:
        raise ValueError(f"config: larger_meshes.per_seed.regimes names {_r}, which is not in ars.regimes")
ARS_REGIMES = tuple(_SCHEMA["definitions"]["regime"]["enum"])  # the schema's list (fracmesh.ars.REGIMES)
# the fine-tuned regimes and the agent each starts from (the *_long controls: as many epochs, plain reward)
BASE_REGIME = {"fractal": "standard", "fractal_noise": "standard_noise",
               "standard_long": "standard", "standard_noise_long": "standard_noise"}
for _r, _b in BASE_REGIME.items():
    if _r in REGIMES and _b not in REGIMES:
        raise ValueError(f"config: ars.regimes has {_r} but not {_b}, which it is fine-tuned from")
SB3_AGENTS = [f"{a}_s{s}" for a in config["sb3"]["algos"] for s in config["sb3"]["seeds"]]
ARS_AGENTS = [f"{r}_s{s}" for r in REGIMES for s in SEEDS_OF[r]]
# the *_long controls are compared in Table I seed by seed; a "best" agent is picked for the paper's regimes only
CONTROLS = tuple(r for r in BASE_REGIME if r.endswith("_long"))
BEST_AGENTS = [f"best_{r}" for r in REGIMES if r not in CONTROLS]
for _name in EXTERNAL:
    if _name in ARS_AGENTS + SB3_AGENTS + BEST_AGENTS or _name == "sb3":
        raise ValueError(f"config: external_agents.{_name} clashes with a trained agent's name")
    if _name.endswith("-pooled"):
        raise ValueError(f"config: external_agents.{_name}: a name ending in -pooled is an agent's pooled-scale view")

# `<agent>-pooled`: the agent's meshes boxed in the pooled scale of Table I's ARS agents (fracmesh.scales),
# a view with its own seed states file; its policy is the agent's.
POOLED = "-pooled"
UNPOOLED_AGENT = r"[A-Za-z][A-Za-z0-9_\-]*(?<!-pooled)"
POOLED_SCALE = "scale/pooled.json"  # under RES: the pooled statistics of the agents of POOL_AGENTS
POOL_AGENTS = [f"{r}_s{s}" for r in REGIMES if r in config["table_mesh_sizes"]["pooled_regimes"] for s in SEEDS_OF[r]]
if config["table_mesh_sizes"]["pooled_scale"] and not POOL_AGENTS:
    raise ValueError("config: table_mesh_sizes.pooled_regimes names no regime of ars.regimes")


def base_agent(agent):
    """The agent a name refers to: a pooled-scale view's own agent, else the name itself."""
    return agent[: -len(POOLED)] if agent.endswith(POOLED) else agent


def fmt(x):
    """Canonical wildcard text of a number (1.0 -> '1', 0.01292 -> '0.01292')."""
    return f"{float(x):g}"


# Where the trained agents are read from: RES/train (trained by this workflow), or a folder of
# published agents in the same layout (reference/agents): then the DAG has no training job.
TRAINED = (config.get("trained_agents") or f"{RES}/train").rstrip("/")


def trained_path(kind, name, seed, file):
    """A trained agent's file: ars/<regime>/seed<seed>/<file> or sb3/<algo>/seed<seed>/<file> under TRAINED."""
    return f"{TRAINED}/{kind}/{name}/seed{seed}/{file}"


def policy_path(agent):
    """The policy file of any agent name."""
    agent = base_agent(agent)
    if agent in EXTERNAL:
        return EXTERNAL[agent]
    if agent.startswith("best_"):
        return f"{RES}/train/best/{agent[5:]}/policy.npz"
    name, _, seed = agent.rpartition("_s")
    if name in ("ppo", "sac"):
        return trained_path("sb3", name, seed, "model.zip")
    if name in ARS_REGIMES:
        return trained_path("ars", name, seed, "policy.npz")
    raise ValueError(f"unknown agent {agent!r}: not trained by this config and not in external_agents")


def agent_inputs(w):
    """A rule's agent files: the policy, and an external SB3 agent's explicit normalization file."""
    norm = EXTERNAL_NORM.get(base_agent(w.agent))
    return {"policy": policy_path(w.agent), **({"norm": norm} if norm and norm != "none" else {})}


def agent_options(w, input):
    if EXTERNAL_NORM.get(base_agent(w.agent)) == "none":  # declared: a model trained on raw observations
        return "--normalization none"
    return f"--normalization {shlex.quote(input.norm)}" if "norm" in input.keys() else ""


def agent_source(agent):
    """Where an agent came from, for the tables."""
    if agent in EXTERNAL:
        return f"external file {EXTERNAL[agent]}"
    where = "trained here" if TRAINED == res("train") else f"published ({TRAINED})"
    if agent.startswith("best_"):
        return f"{where}, best seed of {agent[5:]}"
    if agent in SB3_AGENTS:  # the budget, and which model was kept (baselines.train_sb3)
        steps, every = config["sb3"]["timesteps"][agent.rpartition("_s")[0]], config["sb3"]["eval_every"]
        kept = f"best of {steps // every} evaluations" if steps >= every else "final model"
        return f"{where}, {steps:.0e} steps, {kept}"
    return where


def known_agent(agent, key):
    if agent == "sb3":
        return
    if agent not in ARS_AGENTS + SB3_AGENTS + BEST_AGENTS and agent not in EXTERNAL:
        raise ValueError(f"config: {key} names agent {agent!r}, which this config neither trains nor lists in external_agents")


for _i, _a in enumerate(config["larger_meshes"]["agents"]):
    known_agent(_a["agent"], f"larger_meshes.agents[{_i}].agent")
known_agent(config["high_res"]["agent"], "high_res.agent")
if "pca" in config:
    known_agent(config["pca"]["agent"], "pca.agent")
known_agent(config["mfpt"]["agent"], "mfpt.agent")
for _a in config["robustness"]["agents"]:
    known_agent(_a, "robustness.agents")

ROBUST_AGENTS = [a2 for a in config["robustness"]["agents"] for a2 in (SB3_AGENTS if a == "sb3" else [a])]
ALL_AGENTS = list(dict.fromkeys(BEST_AGENTS + SB3_AGENTS + list(EXTERNAL)))

# library modules each stage depends on: a change to them reruns the stage
SRC = "src/fracmesh/"
_SIM = [f"{SRC}{m}" for m in ("robots.py", "simulator.py", "policies.py", "rollouts.py", "agents.py", "baselines.py")]
CODE = {
    "train": _SIM + [f"{SRC}{x}" for x in ("ars.py", "dimension.py", "cli.py")],
    "sim": _SIM + [f"{SRC}{x}" for x in ("experiments.py", "cli.py", "disturbances.py")],
    "mesh": _SIM + [f"{SRC}{x}" for x in ("experiments.py", "cli.py", "disturbances.py", "mesh.py", "fingerprint.py")],
    "markov": [f"{SRC}{x}" for x in ("markov.py", "mesh.py", "cellmap.py", "experiments.py", "cli.py")],
    "sampled": _SIM + [f"{SRC}{x}" for x in ("experiments.py", "cli.py", "disturbances.py", "cellmap.py", "fingerprint.py")],
    "montecarlo": _SIM + [f"{SRC}{x}" for x in ("experiments.py", "cli.py", "disturbances.py", "montecarlo.py")],
    "tables": [f"{SRC}{x}" for x in ("tables.py", "selection.py", "mfpt_tables.py", "verdict.py", "findings.py", "capped_findings.py",
                                     "stats.py", "high_res.py", "dimension.py", "montecarlo.py", "cli.py")],
    "figures": [f"{SRC}{x}" for x in ("figures.py", "mfpt_tables.py", "verdict.py", "markov.py", "montecarlo.py", "cli.py")],
    "summary": [f"{SRC}{x}" for x in ("summary.py", "mfpt_tables.py", "cli.py")],
    "dims": _SIM + [f"{SRC}{x}" for x in ("experiments.py", "cli.py", "dimension.py")],
    "select": [f"{SRC}{x}" for x in ("selection.py", "cli.py")],
    "scale": [f"{SRC}{x}" for x in ("scales.py", "agents.py", "cli.py")],
}


def analysis_path(agent, profile, strength, box):
    return f"{RES}/analysis/{agent}/{profile}/x{fmt(strength)}/box{fmt(box)}.json"


def mesh_path(agent, profile, strength, box):
    return f"{RES}/mesh/{agent}/{profile}/x{fmt(strength)}/box{fmt(box)}.npz"


def copied_mesh(agent, profile, strength, box):
    """Whether rule best_mesh copies this mesh from the best agent's seed (Table I's grid)."""
    return (agent in BEST_AGENTS and profile == TM["profile"] and fmt(strength) == fmt(TM["strength"])
            and fmt(box) in map(fmt, TM["boxes"]))


def mc_path(agent, profile, strength, kind="montecarlo", root=None):
    """A Monte Carlo summary: fresh pushes each apex (montecarlo) or the profile's own set (montecarlo_pushset)."""
    return f"{root or RES}/{kind}/{agent}/{profile}/x{fmt(strength)}.json"


def drawable(profile):
    """Whether a profile is a random draw (it has other draws, seeds + 1, + 2, ...), not a fixed set."""
    return config["profiles"][profile]["kind"] == "random_xz"


def drawn_profile(profile, draw):
    """Another draw of a random profile's push set: the same distribution, its seed + ``draw``."""
    prof = config["profiles"][profile]
    if not drawable(profile):
        raise ValueError(f"profile {profile} is a fixed set ({prof['kind']}): it has no other draws")
    return {**prof, "seed": prof.get("seed", 0) + draw}


def pushset_draw_paths(agent, profile, strength, root=None):
    """The push-set Monte Carlo of each other draw of a random profile (config montecarlo.pushset_draws)."""
    if not drawable(profile):
        return []
    return [f"{root or RES}/montecarlo_pushset/{agent}/{profile}/draw{d}/x{fmt(strength)}.json"
            for d in range(1, config["montecarlo"].get("pushset_draws", 0) + 1)]


def mesh_draw_paths(agent, profile, strength, box, draws, root=None):
    """The analyses of the paper mesh built on each of ``draws`` other draws of a random profile (config
    mfpt.mesh_draws, robustness.mesh_draws)."""
    if not drawable(profile):
        return []
    return [f"{root or RES}/analysis/{agent}/{profile}/draw{d}/x{fmt(strength)}/box{fmt(box)}.json"
            for d in range(1, draws + 1)]


def estimate_path(estimator, agent, profile, strength, box, root=None):
    """The analysis of a mesh by an estimator: `paper` (Algorithm 1) or a sampled cell map of config `estimators`."""
    if estimator == "paper":
        return f"{root or RES}/analysis/{agent}/{profile}/x{fmt(strength)}/box{fmt(box)}.json"
    return f"{root or RES}/sampled_analysis/{estimator}/{agent}/{profile}/x{fmt(strength)}/box{fmt(box)}.json"


def as_json(obj):
    return json.dumps(obj, sort_keys=True)


wildcard_constraints:
    agent=r"[A-Za-z][A-Za-z0-9_\-]*",
    regime="|".join(ARS_REGIMES),
    algo=r"ppo|sac",
    seed=r"\d+",
    draw=r"\d+",
    profile=r"[A-Za-z][A-Za-z0-9\-]*",
    strength=r"[0-9.e+\-]+",
    box=r"[0-9.e\-]+",
    estimator=r"[A-Za-z][A-Za-z0-9]*",


# ---- the grid of each target, and the specs tables and figures are built from ----
TM = config["table_mesh_sizes"]
LM = config["larger_meshes"]
RB = config["robustness"]
HR = config["high_res"]
MF = config["mfpt"]
if "caps" in MF and len(MF["caps"]) != len(MF["strengths"]):
    raise ValueError(f"config: mfpt.caps has {len(MF['caps'])} values for {len(MF['strengths'])} mfpt.strengths")
MF_CAPS = {float(s): c for s, c in zip(MF["strengths"], MF.get("caps") or [config["montecarlo"]["cap"]] * len(MF["strengths"]))}

# Meshes of one agent under one push profile and strength at several boxes (and scales) are built by one job
# of the mesh_group_<i> rules of rules/mesh.smk, whose builds share a transition memo (fracmesh.mesh.TransitionMemo),
# so a state that several of them expand is simulated once. Table I (both scales), Table II on every seed and
# the larger meshes; not a mesh the best agent copies from its seed, nor the one it is chosen by (best.box,
# its own scale: built alone, so that a change to the other boxes reruns their group, not the choice and
# all that the best agents feed).
def _mesh_groups():
    """[(agent, profile, strength, ((scale suffix, boxes finest first), ...))], groups of two meshes or more."""
    need = defaultdict(lambda: defaultdict(set))
    chosen_by = (TM["profile"], fmt(TM["strength"]), fmt(config["best"]["box"]))

    def add(agent, suffix, profile, strength, boxes):
        for b in boxes:
            alone = suffix == "" and (profile, fmt(strength), fmt(b)) == chosen_by
            if not alone and not copied_mesh(agent, profile, strength, b):
                need[(agent, profile, fmt(strength))][suffix].add(fmt(b))

    for a in ARS_AGENTS + [a for a in ALL_AGENTS if a not in ARS_AGENTS]:
        add(a, "", TM["profile"], TM["strength"], TM["boxes"])
        if TM.get("pooled_scale") and a in ARS_AGENTS:
            add(a, POOLED, TM["profile"], TM["strength"], TM["boxes"])
    ps = LM.get("per_seed") or {}
    for r in ps.get("regimes", []):
        for s in SEEDS_OF[r]:
            add(f"{r}_s{s}", "", ps["profile"], LM["strength"], ps["boxes"])
    for a in LM["agents"]:
        add(a["agent"], "", LM["profile"], LM["strength"], a["boxes"])
    groups = []
    for (agent, profile, strength), scales in need.items():
        layout = tuple((sfx, tuple(sorted(boxes, key=float))) for sfx, boxes in sorted(scales.items()))
        if sum(len(b) for _, b in layout) > 1:
            groups.append((agent, profile, strength, layout))
    return groups


MESH_GROUPS = _mesh_groups()


def group_builds(layout):
    """The (scale suffix, box) of each mesh of a group layout, in build order (its outputs' and seeds' order)."""
    return [(sfx, b) for sfx, boxes in layout for b in boxes]


def group_bench(agent, profile, strength):
    """The benchmark file of an agent's mesh group job (which times all its meshes)."""
    return bench(f"mesh/{agent}/{profile}_x{strength}_group.tsv")


GROUP_BENCH = {(a + sfx, p, st, b): group_bench(a, p, st) for a, p, st, layout in MESH_GROUPS for sfx, b in group_builds(layout)}


def mesh_bench(agent, profile, strength, box):
    """The benchmark file of the job that builds a mesh: its own, or its group's (which times all its meshes)."""
    return GROUP_BENCH.get((agent, profile, fmt(strength), fmt(box)),
                           bench(f"mesh/{agent}/{profile}_x{fmt(strength)}_box{fmt(box)}.tsv"))


# Rule mesh's agent wildcard: any agent, but not in the name of a mesh a group builds (the lookahead reads the
# rest of the file name), so that no mesh has two rules to make it (a ruleorder is not enough: a DAG that
# trains agents first can still plan both).
_GROUPED = [f"{re.escape(a + sfx)}/{re.escape(p)}/x{re.escape(s)}/box{re.escape(b)}\\.npz$"
            for a, p, s, layout in MESH_GROUPS for sfx, b in group_builds(layout)]
MESH_AGENT = (f"(?!{'|'.join(_GROUPED)})" if _GROUPED else "") + r"[A-Za-z][A-Za-z0-9_\-]*"


TABLE_NAMES = ("mesh_sizes", "mesh_dims", "high_res", "robustness", "baselines", "mfpt_validation", "mfpt_decomposition") + (
    ("mesh_sizes_pooled",) if TM.get("pooled_scale") else ())
TABLE_TARGETS = [f"{RES}/tables/{t}.{ext}" for t in TABLE_NAMES for ext in ("csv", "md")]
FIGURE_NAMES = ("table_one", "mesh_sizes", "mfpt", "survival", "transition_matrix", "mass", "pca", "robustness",
                "fall_within", "learning_curves")
CONVERGENCE_FIGURES = ("convergence", "convergence_survival")
CONVERGENCE_TARGETS = [f"{RES}/tables/convergence.{ext}" for ext in ("csv", "md")] + [
    f"{RES}/figures/{f}.{ext}" for f in CONVERGENCE_FIGURES for ext in ("png", "pdf")]
FIGURE_TARGETS = [f"{RES}/figures/{f}.{ext}" for f in FIGURE_NAMES for ext in ("png", "pdf")]
FRONT_PAGE = res("report/front.rst")  # the HTML report's front page, written beside the results page
ALL_TARGETS = TABLE_TARGETS + FIGURE_TARGETS + [res("summary.md"), res("cost.md"), res("RESULTS.md"), FRONT_PAGE]
if config.get("convergence", {}).get("cases"):
    ALL_TARGETS += CONVERGENCE_TARGETS


def ars_hyper(regime):
    h = dict(config["ars"]["hyper"])
    if "noise" in regime:
        h.update(action_noise=config["ars"]["noise"]["action"], obs_noise=config["ars"]["noise"]["obs"])
    return h


def ars_inputs(w):
    base = BASE_REGIME.get(w.regime)
    return {"init": f"{RES}/train/ars/{base}/seed{w.seed}/policy.npz"} if base else {}


def ars_epochs(w):
    """Total epochs of the run (a fine-tuning run counts on from its base agent's)."""
    if w.regime in BASE_REGIME:
        return config["ars"]["epochs"] + config["ars"]["fractal_epochs"]
    return config["ars"]["epochs"]


def mc_settings(w):
    """Monte Carlo rollouts and cap: the MFPT validation's for its agent at its strengths (the cap of
    that strength, `mfpt.caps`), else the robustness sweep's.

    One file per agent, profile and strength serves both uses: where they meet, the validation's
    (larger) settings win.
    """
    s = float(w.strength)
    for c in config.get("convergence", {}).get("cases", []):
        if w.agent == c["agent"] and w.profile == c["profiles"][0] and s == float(c["strength"]):
            return {"rollouts": c.get("rollouts", config["montecarlo"]["rollouts"]), "cap": c.get("cap", config["montecarlo"]["cap"])}
    if w.agent == MF["agent"] and w.profile == MF["profile"] and s in MF_CAPS:
        return {"rollouts": config["montecarlo"]["rollouts"], "cap": MF_CAPS[s]}
    if in_sweep(w):
        return {"rollouts": RB["rollouts"], "cap": RB["cap"]}
    return {"rollouts": config["montecarlo"]["rollouts"], "cap": config["montecarlo"]["cap"]}


def in_sweep(w):
    """Whether a Monte Carlo's agent, profile and strength are a robustness-sweep row."""
    return w.agent in ROBUST_AGENTS and w.profile == RB["profile"] and float(w.strength) in map(float, RB["strengths"])


def mc_stage_two(w):
    """``--max-rollouts N`` for a robustness-sweep Monte Carlo with `robustness.max_rollouts` (a second stage
    where the first fell early), else nothing: the sweep's settings only, where mc_settings gives them."""
    if "max_rollouts" not in RB or not in_sweep(w) or mc_settings(w) != {"rollouts": RB["rollouts"], "cap": RB["cap"]}:
        return ""
    return f"--max-rollouts {RB['max_rollouts']}"


def paths_in(obj):
    """Every results/ or trained-agent path inside a spec (the rule's inputs)."""
    if isinstance(obj, dict):
        return [p for v in obj.values() for p in paths_in(v)]
    if isinstance(obj, list):
        return [p for v in obj for p in paths_in(v)]
    return [obj] if isinstance(obj, str) and obj.startswith((res(""), f"{TRAINED}/", f"{CV_ROOT}/")) else []


def spec_mesh_sizes(suffix=""):
    """Table I's analyses (regime -> seed -> box -> path); suffix POOLED: in the pooled scale."""
    return {
        "env": ENV,
        "boxes": TM["boxes"],
        "order": REGIMES,
        "regimes": {
            r: {s: {str(b): analysis_path(f"{r}_s{s}{suffix}", TM["profile"], TM["strength"], b) for b in TM["boxes"]}
                for s in SEEDS_OF[r]}
            for r in REGIMES
        },
        "returns": {r: {str(s): trained_path("ars", r, s, "metrics.csv") for s in SEEDS_OF[r]} for r in REGIMES},
        "eval_episodes": config["ars"]["hyper"].get("eval_episodes", 3),
        "best": {"box": config["best"]["box"], "regimes": [r for r in REGIMES if r not in CONTROLS]},
    }


def spec_mesh_sizes_pooled():
    """Table I in the pooled scale, with the per-agent table's analyses to say what changes."""
    return {**spec_mesh_sizes(POOLED), "per_agent": spec_mesh_sizes()["regimes"], "pool": res(POOLED_SCALE)}


def spec_larger():
    """The larger meshes (random pushes, many box sizes) of the best agents."""
    return {
        "env": ENV,
        "profile": LM["profile"],
        "agents": {
            a["agent"]: {
                "regime": a["agent"][5:] if a["agent"].startswith("best_") else "",
                "trajectory": f"{RES}/dims/{a['agent']}.json",
                "analyses": {fmt(b): analysis_path(a["agent"], LM["profile"], LM["strength"], b) for b in a["boxes"]},
                **({"choice": res(f"select/{a['agent']}.json")} if a["agent"] in BEST_AGENTS else {}),
            }
            for a in LM["agents"]
        },
        **({"per_seed": spec_dims_per_seed(LM["per_seed"]), "per_seed_order": LM["per_seed"]["regimes"],
            "per_seed_profile": LM["per_seed"]["profile"]} if LM.get("per_seed") else {}),
    }


def spec_dims_per_seed(ps):
    """Table II on every seed (larger_meshes.per_seed): each regime's seeds, trajectory and meshes."""
    return {r: {str(s): {"trajectory": f"{RES}/dims/{r}_s{s}.json",
                         "analyses": {fmt(b): analysis_path(f"{r}_s{s}", ps["profile"], LM["strength"], b) for b in ps["boxes"]}}
                for s in SEEDS_OF[r]} for r in ps["regimes"]}


def same_distribution(p, q):
    """Whether two push profiles draw fresh pushes from one distribution: random profiles that differ only in the
    size and seed of their finite set (what a Monte Carlo draws from does not depend on those)."""
    a, b = (dict(config["profiles"][x]) for x in (p, q))
    return a["kind"] == b["kind"] == "random_xz" and {**a, "n": 0, "seed": 0} == {**b, "n": 0, "seed": 0}


@functools.cache
def published_seed_of(agent):
    """The seed agent a best agent is by the published selection under the convergence analyses' folder, where those
    are published and that selection is this run's to make: it chose among this run's seeds of the regime and names
    the policy this run holds for that seed (one policy and seed set under two names). Else None."""
    p = f"{CV_ROOT}/select/{agent}.json"
    if not CV_PUBLISHED or agent not in BEST_AGENTS or not os.path.exists(p):
        return None
    with open(p) as f:
        sel = json.load(f)
    regime = agent[len("best_"):]
    ours = {f"{regime}_s{s}" for s in SEEDS_OF.get(regime, [])}
    return sel["best"] if set(sel.get("candidates", {})) == ours and sel.get("policy") == policy_path(sel["best"]) else None


def published_mc_settings(path):
    """A published Monte Carlo's rollouts and cap, read from its file (None where it is absent or not a run)."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        mc = json.load(f)
    return {"rollouts": mc["n"], "cap": mc["cap"]} if mc.get("status") == "ok" else None


def sweep_mc_source(agent, strength):
    """Where a sweep row's Monte Carlo comes from: the sweep's own file, or another case's of the same agent,
    strength and push distribution whose settings reach further (a higher cap and at least as many rollouts: a
    long-lived agent's censored rollouts then bound less). The candidates, each replacing the choice so far where it
    reaches further than that: the MFPT validation's (``mc_settings``), then the convergence cases in config order,
    under the agent's name or its published seed's (``published_seed_of``; a published file is read for its settings,
    and a best agent's published files count only where its published selection is this run's). A dict: ``path``,
    ``rollouts``, ``cap`` and ``of``, another case's description (None for the sweep's own)."""
    own = {"path": mc_path(agent, RB["profile"], strength), "of": None,
           **mc_settings(SimpleNamespace(agent=agent, profile=RB["profile"], strength=fmt(strength)))}
    seed = published_seed_of(agent)
    names = {agent} | ({seed} if seed else set())
    cases = ([(agent, MF["profile"], RES, "the MFPT validation's")]
             if agent == MF["agent"] and float(strength) in MF_CAPS else []) + [
        (c["agent"], c["profiles"][0], CV_ROOT, f"the convergence case {c['agent']}'s" + (
            f" ({c['agent']} is {agent}: its seed, by {CV_ROOT}/select)" if c["agent"] != agent else ""))
        for c in CV.get("cases", []) if float(c["strength"]) == float(strength)]
    best = own
    for a, p, root, what in cases:
        if a not in names or (a, p) == (agent, RB["profile"]) or not same_distribution(RB["profile"], p):
            continue
        path = mc_path(a, p, strength, root=root)
        if root == CV_ROOT and CV_PUBLISHED:
            if a in BEST_AGENTS and not seed:
                continue  # a published best agent may be another seed than this run's
            theirs = published_mc_settings(path)
        else:
            theirs = mc_settings(SimpleNamespace(agent=a, profile=p, strength=fmt(strength)))
        if theirs and theirs["cap"] > best["cap"] and theirs["rollouts"] >= best["rollouts"]:
            best = {"path": path, **theirs, "of": f"{what} ({p}, {theirs['rollouts']} rollouts, cap {theirs['cap']})"}
    return best


def sweep_mc(agent, strength):
    """A sweep row's spec entries for its Monte Carlo (``sweep_mc_source``'s): ``montecarlo``, and where that is
    another case's, ``montecarlo_of``, its description."""
    src = sweep_mc_source(agent, strength)
    return {"montecarlo": src["path"], **({"montecarlo_of": src["of"]} if src["of"] else {})}


def pushset_fresh(w):
    """The fresh Monte Carlo a push-set Monte Carlo is run beside: the one its row reads (a sweep row's
    ``sweep_mc_source``), else its own."""
    return sweep_mc_source(w.agent, w.strength)["path"] if in_sweep(w) else mc_path(w.agent, w.profile, w.strength)


def pushset_settings(w):
    """A push-set Monte Carlo's rollouts (its own row's, ``mc_settings``) and cap: the cap of the fresh Monte Carlo it
    is run beside (``pushset_fresh``), so that no rollout is censored sooner than the truth it is split against."""
    cap = sweep_mc_source(w.agent, w.strength)["cap"] if in_sweep(w) else mc_settings(w)["cap"]
    return {**mc_settings(w), "cap": cap}


def published_draws(agent, paths, settings=None):
    """Whether a case's other-draw files are read from the published folder (``CV_ROOT``, convergence.analyses)
    instead of computed in this run: where that folder is published, holds every one of ``paths`` (Monte Carlo ones,
    with ``settings``, of those rollouts and cap, or skipped as censored) and is this run's agent's (a best agent's
    only where its published selection is this run's, ``published_seed_of``). Read as they are: a changed push
    profile is not seen (publish the draws of a run with it, `make reference-publish`)."""
    if not CV_PUBLISHED or not paths or (agent in BEST_AGENTS and not published_seed_of(agent)):
        return False
    for p in paths:
        if not os.path.exists(p):
            return False
        if settings is not None:
            with open(p) as f:
                mc = json.load(f)
            if mc.get("status") != "skipped" and {"rollouts": mc.get("n"), "cap": mc.get("cap")} != settings:
                return False
    return True


def drawn(paths_of, agent, settings=None):
    """The other-draw files ``paths_of(root)`` of ``agent``: the published ones where ``published_draws``, else this
    run's to compute."""
    theirs = paths_of(CV_ROOT)
    return theirs if CV_PUBLISHED and published_draws(agent, theirs, settings) else paths_of(RES)


def draws_note(spec):
    """``spec`` with ``draws_read_from``, the published folder, where some of its other-draw files are read from it."""
    text = json.dumps(spec)
    return {**spec, "draws_read_from": CV_ROOT} if CV_PUBLISHED and re.search(rf'"{re.escape(CV_ROOT)}/[^"]*/draw\d+/', text) else spec


def spec_robustness(agents=None):
    """The robustness sweep (agent -> strength -> its paper analysis, Monte Carlo (``sweep_mc``; ``montecarlo_of``
    names another case's), other draws' analyses and the other estimators' analyses of robustness.estimators at the
    same box)."""
    return draws_note({
        "env": ENV,
        "profile": config["profiles"][RB["profile"]],  # for the pushes in newtons
        "agents": {
            a: {
                fmt(s): {"analysis": analysis_path(a, RB["profile"], s, RB["box"]),
                         **sweep_mc(a, s),
                         "draws": drawn(lambda root: mesh_draw_paths(a, RB["profile"], s, RB["box"], RB.get("mesh_draws", 0),
                                                                     root), a),
                         "estimates": {e: estimate_path(e, a, RB["profile"], s, RB["box"])
                                       for e in RB.get("estimators", ["paper"]) if e != "paper"}}
                for s in RB["strengths"]
            }
            for a in (ROBUST_AGENTS if agents is None else agents)
        }
    })


def cv_cases_of(agent, strength=None):
    """The convergence cases that are ``agent``'s (at ``strength``, where given): under its name, or under its published
    seed's (``published_seed_of``); a best agent's own-name cases only where its published selection is this run's
    (read from a published folder, a best agent may be another seed than this run's)."""
    seed = published_seed_of(agent)
    own_ok = not (agent in BEST_AGENTS and CV_PUBLISHED and not seed)
    return [c for c in CV.get("cases", [])
            if (c["agent"] == seed or (c["agent"] == agent and own_ok))
            and (strength is None or float(c["strength"]) == float(strength))]


def agent_mc_runs(agent):
    """Every Monte Carlo of this page that rolls ``agent`` out with fresh pushes, each file once: the robustness
    sweep's rows (the file each reads, ``sweep_mc``), the MFPT validation's and the convergence cases' (under the
    agent's name, or a best agent's published seed's, ``published_seed_of``). Dicts of ``path``, ``profile`` (the
    file's push profile) and ``strength``."""
    runs = {}
    if agent in ROBUST_AGENTS:
        runs.update({sweep_mc(agent, s)["montecarlo"]: s for s in RB["strengths"]})
    if agent == MF["agent"]:
        runs.update({mc_path(agent, MF["profile"], s): s for s in MF["strengths"]})
    for c in cv_cases_of(agent):
        runs[mc_path(c["agent"], c["profiles"][0], c["strength"], root=CV_ROOT)] = c["strength"]
    return [{"path": p, "profile": os.path.basename(os.path.dirname(p)), "strength": fmt(s)} for p, s in runs.items()]


def spec_baselines(agents=None):
    return {
        "env": ENV,
        "agents": {
            a: {
                "seeds": f"{RES}/seeds/{a}.npz",
                "policy": policy_path(a),
                "source": agent_source(a),
                "trajectory": f"{RES}/dims/{a}.json",
                "analyses": {fmt(b): analysis_path(a, TM["profile"], TM["strength"], b) for b in TM["boxes"]},
                "montecarlo": agent_mc_runs(a),
            }
            for a in (ALL_AGENTS if agents is None else agents)
        }
    }


def spec_summary():
    agents = {}
    for a in ALL_AGENTS + ARS_AGENTS:
        analyses = {f"{TM['profile']} x{fmt(TM['strength'])} box {fmt(b)}": analysis_path(a, TM["profile"], TM["strength"], b) for b in TM["boxes"]}
        mc = {}
        if a in ROBUST_AGENTS:
            for s in RB["strengths"]:
                analyses[f"{RB['profile']} x{fmt(s)} box {fmt(RB['box'])}"] = analysis_path(a, RB["profile"], s, RB["box"])
                read = sweep_mc(a, s)  # the Monte Carlo the sweep's row reads, and whose where it is another case's
                mc[f"{RB['profile']} x{fmt(s)}" + (f" ({read['montecarlo_of']})" if "montecarlo_of" in read else "")] = \
                    read["montecarlo"]
        agents[a] = {"seeds": f"{RES}/seeds/{a}.npz", "analyses": analyses, "montecarlo": mc,
                     "trajectory": f"{RES}/dims/{a}.json" if a in ALL_AGENTS else None,
                     "benchmarks": [f"{BENCH}/seed_states/{a}.tsv"]  # a mesh group's file once: it times all its meshes
                     + list(dict.fromkeys(mesh_bench(a, TM["profile"], TM["strength"], b) for b in TM["boxes"]))}
    return {"agents": agents, "config": config_files()}


MF_ESTIMATORS = MF.get("estimators", ["paper"])


def mfpt_case(agent, profile, strength, boxes, estimators, more_profiles=(), root=None, pushset=True):
    """One MFPT case: per estimator and box its analysis, the fresh Monte Carlo and (``pushset``) the
    push-set Monte Carlo; under ``root`` (default this run's results). ``more_profiles``: the paper
    estimator also with these push sets, at the coarsest box (the push-count axis)."""
    est = {}
    for e in estimators:
        label = e if (e != "paper" or not more_profiles) else f"paper {profile}"
        est[label] = {fmt(b): estimate_path(e, agent, profile, strength, b, root) for b in boxes}
        if e == "paper":
            for p in more_profiles:
                est[f"paper {p}"] = {fmt(boxes[0]): estimate_path(e, agent, p, strength, boxes[0], root)}
    case = {"agent": agent, "profile": profile, "strength": fmt(strength), "estimators": est,
            "montecarlo": mc_path(agent, profile, strength, root=root),
            **({"estimator_profiles": {f"paper {p}": p for p in more_profiles}} if more_profiles else {})}
    if pushset:
        case["montecarlo_pushset"] = {profile: mc_path(agent, profile, strength, "montecarlo_pushset", root)}
    return case


def other_push_sets(agent, profile, strength):
    """The paper estimates of ``agent`` at ``strength`` that this page builds on push sets other than ``profile`` of the
    same push distribution (the robustness sweep's mesh; the convergence cases' further push sets, under the agent's
    name or its published seed's), so that the validation can set its own push set's error beside theirs:
    {'<profile> box <b>': analysis path}."""
    out = {}
    if agent in ROBUST_AGENTS and float(strength) in [float(s) for s in RB["strengths"]] \
            and RB["profile"] != profile and same_distribution(RB["profile"], profile):
        out[f"{RB['profile']} box {fmt(RB['box'])}"] = analysis_path(agent, RB["profile"], strength, RB["box"])
    for c in cv_cases_of(agent, strength):
        if "paper" not in c.get("estimators", CV.get("estimators", ["paper"])):
            continue
        for p in c["profiles"]:
            if p != profile and same_distribution(p, profile):
                box = max(c["boxes"])
                out[f"{p} box {fmt(box)}"] = estimate_path("paper", c["agent"], p, strength, box, CV_ROOT)
    return out


def spec_mfpt(agent=None, pushset=False):
    """The MFPT validation's cases (``pushset``: with the push-set Monte Carlo, for the decomposition), each with the
    paper estimates of the same agent and strength on this page's other push sets (``other_push_sets``)."""
    agent = agent or MF["agent"]
    cases = []
    for s in MF["strengths"]:
        case, others = mfpt_case(agent, MF["profile"], s, MF["boxes"], MF_ESTIMATORS, pushset=pushset), \
            other_push_sets(agent, MF["profile"], s)
        cases.append({**case, "other_push_sets": others} if others else case)
    return draws_note({"env": ENV, "cases": [with_mesh_draws(c, MF.get("mesh_draws", 0)) for c in cases]})


def with_mesh_draws(case, draws):
    """``case`` with its coarsest paper mesh also built on ``draws`` other draws of its push set."""
    if "paper" not in case["estimators"]:
        return case
    box = max(case["estimators"]["paper"], key=float)
    paths = drawn(lambda root: mesh_draw_paths(case["agent"], case["profile"], case["strength"], box, draws, root),
                  case["agent"])
    return {**case, "mesh_draws": {box: paths}}


CV = config.get("convergence", {})
# Where the convergence runs' analyses are read from: this run's results (`make convergence` computes
# them), or a published folder (reference/): then the table and figure are redrawn from committed files.
CV_ROOT = (CV.get("analyses") or RES).rstrip("/")
CV_PUBLISHED = os.path.realpath(CV_ROOT) != os.path.realpath(RES)  # analyses read from a published folder


def spec_convergence():
    """`make convergence`: MFPT against box size and push count for config `convergence.cases`; ``choices``, where the
    analyses are read from a published folder: its best agents' selection files, so that a case agent which is a
    best agent's seed is named as both (not from this run's: selecting every best agent would add Table I meshes to
    a convergence run only to name its cases)."""
    return {"cases": [mfpt_case(c["agent"], c["profiles"][0], c["strength"], sorted(c["boxes"], reverse=True),
                                c.get("estimators", CV.get("estimators", ["paper"])), c["profiles"][1:], CV_ROOT,
                                pushset=False)
                      for c in CV.get("cases", [])],
            **({"choices": {b: f"{CV_ROOT}/select/{b}.json" for b in BEST_AGENTS
                            if os.path.exists(f"{CV_ROOT}/select/{b}.json")}} if CV_PUBLISHED else {})}


def spec_decomposition():
    """Every MFPT case of this run (the MFPT validation's and the robustness sweep's, each sweep row with the Monte
    Carlo it reads, ``sweep_mc``), paper estimator."""
    validation = spec_mfpt(pushset=True)["cases"]
    sweep = [with_mesh_draws({**mfpt_case(a, RB["profile"], s, [RB["box"]], ["paper"]), **sweep_mc(a, s)},
                             RB.get("mesh_draws", 0))
             for a in ROBUST_AGENTS for s in RB["strengths"]]
    for c in validation + sweep:
        w = SimpleNamespace(agent=c["agent"], profile=c["profile"], strength=c["strength"])
        c["montecarlo_pushset_draws"] = drawn(lambda root: pushset_draw_paths(w.agent, w.profile, w.strength, root),
                                              w.agent, pushset_settings(w))
    return draws_note({"cases": validation + sweep})


def config_files():
    """The config files of this run, relative to the workflow folder."""
    return ", ".join(["config/config.yaml"] + [os.path.relpath(str(f)) for f in workflow.overwrite_configfiles or []])


def page_texts(wildcards=None):
    """The results page's hand-written Markdown (intro, notes) that exists: inputs, so an edit reruns the page."""
    return [p for p in (config["results_page"]["intro"], config["results_page"]["notes"]) if p and os.path.exists(p)]


def spec_results_page():
    """The results page: every table (the high-resolution mesh's numbers among them) and figure, and the notes."""
    ars = ", ".join(f"{r} seeds {', '.join(map(str, SEEDS_OF[r]))}" for r in REGIMES)
    others = ", ".join(SB3_AGENTS + [f"{k} ({v})" for k, v in EXTERNAL.items()])
    return {
        "title": config["results_page"]["title"],
        "intro": config["results_page"]["intro"],
        "notes": config["results_page"]["notes"],
        "config": config_files(),
        "agents": f"ARS {ars}; agents read from {TRAINED}/" + (f"; also {others}" if others else ""),
        "tables": {t: f"{RES}/tables/{t}.md" for t in TABLE_NAMES + (("convergence",) if CV.get("cases") else ())},
        "figures": {f: f"{RES}/figures/{f}.png" for f in FIGURE_NAMES + (CONVERGENCE_FIGURES if CV.get("cases") else ())},
        "cost": res("cost.md"),
    }


def spec_agent_report(agent):
    """One agent's report (`fracmesh analyse-policy`): its Table I meshes, MFPT validation, robustness sweep."""
    d = f"{RES}/agents/{agent}"
    tables = {"baselines": spec_baselines([agent]), "mfpt_validation": spec_mfpt(agent), "robustness": spec_robustness([agent])}
    figures = {"mfpt": spec_mfpt(agent), "survival": spec_mfpt(agent), "robustness": spec_robustness([agent]), "fall_within": spec_robustness([agent])}
    return {
        "page": {"title": f"fracmesh analysis of {agent} ({policy_path(agent)})", "intro": None, "notes": None,
                 "config": config_files(),
                 "agents": agent, "tables": {t: f"{d}/tables/{t}.md" for t in tables},
                 "figures": {f: f"{d}/figures/{f}.png" for f in figures}},
        "tables": tables,
        "figures": figures,
    }


def spec_cost():
    """Every simulation job of this run's targets, by stage: its output (policy steps) and benchmark file
    (wall), the ARS runs' metrics (a fine-tuning run's base agent's metrics beside it). The best agents'
    Table I meshes are copies (rule best_mesh), not jobs."""
    _RES = re.escape(RES)
    tables = TABLE_NAMES + (("convergence",) if CV.get("cases") else ())  # this run's tables only
    paths = set(paths_in([TABLE_SPECS[t]() for t in tables] + [spec_results_page()]))
    # every analysed agent's seed states (the per-seed Table I agents' are inputs of their meshes only)
    # (a pooled view's seeds are a rescaled copy, not simulated: its own agent's count)
    paths |= {f"{RES}/seeds/{base_agent(m.group(1))}.npz" for p in paths
              if (m := re.fullmatch(rf"{_RES}/(?:analysis|montecarlo|montecarlo_pushset)/([^/]+)/.+\.json", p))
              or (m := re.fullmatch(rf"{_RES}/sampled_analysis/[^/]+/([^/]+)/.+\.json", p))}
    stages = {"train_ars": [], "seed_states": [], "mesh": [], "sampled_mesh": [], "montecarlo": [],
              "montecarlo_pushset": [], "trajectory_dim": []}
    grouped_outputs = {}
    for p in sorted(paths):
        if m := re.fullmatch(rf"{_RES}/sampled_analysis/(.+)/(.+)/(.+)/x(.+)/box(.+)\.json", p):
            stages["sampled_mesh"].append({"output": p, "benchmark": bench("sampled_mesh/{}/{}/{}_x{}_box{}.tsv").format(*m.groups())})
        elif m := re.fullmatch(rf"{_RES}/montecarlo_pushset/([^/]+)/([^/]+)/draw(\d+)/x(.+)\.json", p):
            stages["montecarlo_pushset"].append({"output": p, "benchmark": bench("montecarlo_pushset/{}/{}/draw{}_x{}.tsv").format(*m.groups())})
        elif m := re.fullmatch(rf"{_RES}/montecarlo_pushset/([^/]+)/([^/]+)/x(.+)\.json", p):
            stages["montecarlo_pushset"].append({"output": p, "benchmark": bench("montecarlo_pushset/{}/{}_x{}.tsv").format(*m.groups())})
        elif m := re.fullmatch(rf"{_RES}/analysis/([^/]+)/([^/]+)/draw(\d+)/x(.+)/box(.+)\.json", p):
            stages["mesh"].append({"output": p, "benchmark": bench("mesh/{}/{}/draw{}_x{}_box{}.tsv").format(*m.groups())})
        elif m := re.fullmatch(rf"{_RES}/analysis/(.+)/(.+)/x(.+)/box(.+)\.json", p):
            if copied_mesh(*m.groups()):
                continue
            if m.groups() in GROUP_BENCH:  # one job built it with others: one entry with all their analyses
                grouped_outputs.setdefault(GROUP_BENCH[m.groups()], []).append(p)
                continue
            stages["mesh"].append({"output": p, "benchmark": bench("mesh/{}/{}_x{}_box{}.tsv").format(*m.groups())})
        elif m := re.fullmatch(rf"{_RES}/montecarlo/(.+)/(.+)/x(.+)\.json", p):
            stages["montecarlo"].append({"output": p, "benchmark": bench("montecarlo/{}/{}_x{}.tsv").format(*m.groups())})
        elif m := re.fullmatch(rf"{_RES}/seeds/(.+)\.npz", p):
            stages["seed_states"].append({"output": p, "benchmark": f"{BENCH}/seed_states/{m.group(1)}.tsv"})
        elif m := re.fullmatch(rf"{_RES}/dims/(.+)\.json", p):
            stages["trajectory_dim"].append({"output": p, "benchmark": f"{BENCH}/trajectory_dim/{m.group(1)}.tsv"})
    stages["mesh"] += [{"outputs": outs, "benchmark": b} for b, outs in sorted(grouped_outputs.items())]
    for r in REGIMES:
        for s in SEEDS_OF[r]:
            base = BASE_REGIME.get(r)
            stages["train_ars"].append({"metrics": trained_path("ars", r, s, "metrics.csv"),
                                        "base_metrics": trained_path("ars", base, s, "metrics.csv") if base else None})
    earlier = [] if TRAINED == res("train") else ["train_ars"]  # published agents: their training is not this run's
    return {"bound": res("cost/bound.json"), "threads": config["threads"], "stages": stages, "earlier": earlier}


def spec_high_res():
    return {"mesh": mesh_path(HR["agent"], HR["profile"], HR["strength"], HR["box"])}


def mesh_label(p):
    """A mesh named in words: agent, push profile and strength, box."""
    return f"{p['agent']}'s {p['profile']} ×{p.get('strength', 1):g} mesh at box {p['box']:g}"


def spec_pca():
    """The failure-state PCA's mesh: config `pca` (one with failures), else the high-resolution one."""
    p = config.get("pca", HR)
    return {"mesh": mesh_path(p["agent"], p["profile"], p.get("strength", 1), p["box"]), "start": config["chain"]["start"]}


def spec_transition():
    """The transition matrices drawn: the high-resolution mesh's and, where it is another, the PCA's (one with failures)."""
    meshes = {spec_high_res()["mesh"]: mesh_label(HR), spec_pca()["mesh"]: mesh_label(config.get("pca", HR))}
    return {"panels": [{"mesh": m, "label": label} for m, label in meshes.items()]}


def spec_learning():
    """The training curves (metrics.csv) of every ARS run."""
    return {"order": REGIMES, "regimes": {r: {str(s): trained_path("ars", r, s, "metrics.csv") for s in SEEDS_OF[r]}
                                          for r in REGIMES}}


def spec_high_res_numbers():
    """The high-resolution mesh's numbers (fracmesh.high_res): its mesh and analysis, and the failure-state PCA's mesh."""
    return {**spec_high_res(), "analysis": analysis_path(HR["agent"], HR["profile"], HR["strength"], HR["box"]),
            "label": mesh_label(HR), "pca": {**spec_pca(), "label": mesh_label(config.get("pca", HR))}}


TABLE_SPECS = {"high_res": spec_high_res_numbers, "mesh_sizes": spec_mesh_sizes, "mesh_sizes_pooled": spec_mesh_sizes_pooled, "mesh_dims": spec_larger, "robustness": spec_robustness,
               "baselines": spec_baselines, "mfpt_validation": lambda: spec_mfpt(pushset=True),
               "mfpt_decomposition": spec_decomposition,
               "convergence": spec_convergence}
FIGURE_SPECS = {
    "table_one": spec_mesh_sizes,
    "mesh_sizes": lambda: {"agents": {k: v["analyses"] for k, v in spec_larger()["agents"].items()}},
    "mfpt": spec_mfpt,
    "survival": spec_mfpt,
    "convergence": spec_convergence,
    "convergence_survival": spec_convergence,
    "transition_matrix": spec_transition,
    "mass": spec_high_res,
    "pca": spec_pca,
    "robustness": spec_robustness,
    "fall_within": spec_robustness,
    "learning_curves": spec_learning,
}
