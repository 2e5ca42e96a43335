# Config validation, the grid, agent resolution, wildcard constraints and target lists.
import json
import os

from snakemake.utils import validate

validate(config, "../config/schema.yaml")

# Checks the schema cannot express; each names the offending key.
_profiles = config["profiles"]
for _key, _name in [
    ("table_mesh_sizes.profile", config["table_mesh_sizes"]["profile"]),
    ("larger_meshes.profile", config["larger_meshes"]["profile"]),
    ("high_res.profile", config["high_res"]["profile"]),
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
if config["best"]["box"] not in config["table_mesh_sizes"]["boxes"]:
    raise ValueError(f"config: best.box ({config['best']['box']}) must be one of table_mesh_sizes.boxes")
for _name, _path in config["external_agents"].items():
    if not os.path.exists(_path):
        raise ValueError(f"config: external_agents.{_name}: file {_path} does not exist")

REGIMES = config["ars"]["regimes"]
SEEDS = config["ars"]["seeds"]
BASE_REGIME = {"fractal": "standard", "fractal_noise": "standard_noise"}
for _r, _b in BASE_REGIME.items():
    if _r in REGIMES and _b not in REGIMES:
        raise ValueError(f"config: ars.regimes has {_r} but not {_b}, which it is fine-tuned from")
SB3_AGENTS = [f"{a}_s{s}" for a in config["sb3"]["algos"] for s in config["sb3"]["seeds"]]
ARS_AGENTS = [f"{r}_s{s}" for r in REGIMES for s in SEEDS]
BEST_AGENTS = [f"best_{r}" for r in REGIMES]
EXTERNAL = dict(config["external_agents"])
for _name in EXTERNAL:
    if _name in ARS_AGENTS + SB3_AGENTS + BEST_AGENTS or _name == "sb3":
        raise ValueError(f"config: external_agents.{_name} clashes with a trained agent's name")


def fmt(x):
    """Canonical wildcard text of a number (1.0 -> '1', 0.01292 -> '0.01292')."""
    return f"{float(x):g}"


def policy_path(agent):
    """The policy file of any agent name."""
    if agent in EXTERNAL:
        return EXTERNAL[agent]
    if agent.startswith("best_"):
        return f"results/train/best/{agent[5:]}/policy.npz"
    name, _, seed = agent.rpartition("_s")
    if name in ("ppo", "sac"):
        return f"results/train/sb3/{name}/seed{seed}/model.zip"
    if name in ("standard", "standard_noise", "fractal", "fractal_noise"):
        return f"results/train/ars/{name}/seed{seed}/policy.npz"
    raise ValueError(f"unknown agent {agent!r}: not trained by this config and not in external_agents")


def known_agent(agent, key):
    if agent == "sb3":
        return
    if agent not in ARS_AGENTS + SB3_AGENTS + BEST_AGENTS and agent not in EXTERNAL:
        raise ValueError(f"config: {key} names agent {agent!r}, which this config neither trains nor lists in external_agents")


for _i, _a in enumerate(config["larger_meshes"]["agents"]):
    known_agent(_a["agent"], f"larger_meshes.agents[{_i}].agent")
known_agent(config["high_res"]["agent"], "high_res.agent")
known_agent(config["mfpt"]["agent"], "mfpt.agent")
for _a in config["robustness"]["agents"]:
    known_agent(_a, "robustness.agents")

ROBUST_AGENTS = [a2 for a in config["robustness"]["agents"] for a2 in (SB3_AGENTS if a == "sb3" else [a])]
ALL_AGENTS = list(dict.fromkeys(BEST_AGENTS + SB3_AGENTS + list(EXTERNAL)))

# library modules each stage depends on: a change to them reruns the stage
SRC = "src/fracmesh/"
_SIM = [SRC + m for m in ("hopper.py", "simulator.py", "policies.py", "rollouts.py", "agents.py", "baselines.py")]
CODE = {
    "train": _SIM + [SRC + m for m in ("ars.py", "dimension.py", "cli.py")],
    "sim": _SIM + [SRC + m for m in ("experiments.py", "cli.py", "disturbances.py")],
    "mesh": _SIM + [SRC + m for m in ("experiments.py", "cli.py", "disturbances.py", "mesh.py")],
    "markov": [SRC + m for m in ("markov.py", "mesh.py", "experiments.py", "cli.py")],
    "montecarlo": _SIM + [SRC + m for m in ("experiments.py", "cli.py", "disturbances.py", "montecarlo.py")],
    "tables": [SRC + m for m in ("tables.py", "dimension.py", "cli.py")],
    "figures": [SRC + m for m in ("figures.py", "markov.py", "cli.py")],
    "summary": [SRC + m for m in ("summary.py", "cli.py")],
}


def analysis_path(agent, profile, strength, box):
    return f"results/analysis/{agent}/{profile}/x{fmt(strength)}/box{fmt(box)}.json"


def mesh_path(agent, profile, strength, box):
    return f"results/mesh/{agent}/{profile}/x{fmt(strength)}/box{fmt(box)}.npz"


def mc_path(agent, profile, strength):
    return f"results/montecarlo/{agent}/{profile}/x{fmt(strength)}.json"


def as_json(obj):
    return json.dumps(obj, sort_keys=True)


wildcard_constraints:
    agent=r"[A-Za-z][A-Za-z0-9_\-]*",
    regime=r"standard|standard_noise|fractal|fractal_noise",
    algo=r"ppo|sac",
    seed=r"\d+",
    profile=r"[A-Za-z][A-Za-z0-9\-]*",
    strength=r"[0-9.e+\-]+",
    box=r"[0-9.e\-]+",


TM = config["table_mesh_sizes"]
TABLE_TARGETS = [f"results/tables/{t}.{ext}" for t in ("mesh_sizes", "mesh_dims", "robustness", "baselines") for ext in ("csv", "md")]
FIGURE_NAMES = ("mesh_sizes", "mfpt", "transition_matrix", "mass", "pca", "robustness")
FIGURE_TARGETS = [f"results/figures/{f}.{ext}" for f in FIGURE_NAMES for ext in ("png", "pdf")]
ALL_TARGETS = TABLE_TARGETS + FIGURE_TARGETS + ["results/summary.md"]
