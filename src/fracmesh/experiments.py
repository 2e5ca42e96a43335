"""Per-agent experiments the workflow runs: seed states, meshes, their analysis,
Monte Carlo and trajectory dimensions. Pure orchestration of the library; the
CLI does the file I/O."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from fracmesh import disturbances, markov, robots
from fracmesh.dimension import mesh_dimension_fit
from fracmesh.mesh import Mesh, build_mesh
from fracmesh.montecarlo import MonteCarlo, steps_to_failure
from fracmesh.policies import Policy
from fracmesh.rollouts import ApexConfig, apex_map, run_episodes, seed_states
from fracmesh.robots import HOPPER, Robot
from fracmesh.simulator import RobotBatch


def apex_config(cfg: dict[str, Any]) -> ApexConfig:
    """An ApexConfig from the config's ``apex`` mapping; ValueError naming an unknown key."""
    try:
        return ApexConfig(**cfg)
    except TypeError as exc:
        raise ValueError(f"apex options: {exc}") from None


PROFILE_KINDS = {"linear": disturbances.linear, "random_xz": disturbances.random_xz}


def _check_profile(profile: dict[str, Any]) -> None:
    """ValueError naming what is wrong with a profile mapping (a missing kind, an unknown key)."""
    if not isinstance(profile, dict) or profile.get("kind") not in PROFILE_KINDS:
        raise ValueError(f"profile {profile!r}: needs kind, one of {', '.join(PROFILE_KINDS)}")
    import inspect

    known = set(inspect.signature(PROFILE_KINDS[profile["kind"]]).parameters) - {"strength"}
    unknown = set(profile) - known - {"kind", "strength"}
    if unknown:
        raise ValueError(f"profile {profile!r}: unknown key {', '.join(sorted(unknown))} "
                         f"(a {profile['kind']} profile takes {', '.join(sorted(known))})")


def profile_forces(profile: dict[str, Any], strength: float) -> np.ndarray:
    """(K, 2) pushes of a profile (config ``profiles.<name>``) scaled by ``strength``."""
    _check_profile(profile)
    p = {k: v for k, v in profile.items() if k not in ("kind", "strength")}
    return PROFILE_KINDS[profile["kind"]](strength=strength, **p)


def profile_sampler(profile: dict[str, Any], strength: float):
    """The Monte Carlo sampler of a profile: a fresh draw of the same distribution each apex
    (for the linear profile: uniform over its pushes)."""
    _check_profile(profile)
    if profile["kind"] == "random_xz":
        return disturbances.xz_sampler(profile["low"], profile["high"], strength)
    return disturbances.set_sampler(profile_forces(profile, strength))


def key_points(states: np.ndarray, robot: Robot = HOPPER) -> np.ndarray:
    """Apex observation (n, obs_dim) of mesh states (n, state_dim): what the boxes are keyed on."""
    return robot.observation(*robot.split_state(states))


def robot_of(mesh: Mesh) -> Robot:
    """The robot a mesh was built for (its ``env`` meta; meshes from before it are the Hopper's)."""
    return robots.get(mesh.meta.get("env", HOPPER.env_id))


@dataclass
class Seeds:
    """Seed states (m, state_dim) (empty if the agent does not hop), the key statistics and
    the agent's evaluation return."""

    states: np.ndarray
    mu: np.ndarray
    sigma: np.ndarray
    eval_return: float
    status: str


def make_seeds(policy: Policy, apex: ApexConfig, n_initial: int, drop: int, keep: int, seed: int,
               eval_episodes: int = 10, nthread: int = 0, robot: Robot = HOPPER) -> Seeds:
    sim = RobotBatch(max(n_initial, eval_episodes), nthread, robot)
    qpos, qvel = robot.reset_states(sim.model, np.random.SeedSequence(seed + 7).generate_state(eval_episodes))
    ret = float(run_episodes(sim, policy, qpos, qvel).returns.mean())
    try:
        states = seed_states(sim, policy, n_initial, seed, drop, keep, apex)
        status = "ok"
    except ValueError as exc:
        states, status = np.zeros((0, robot.state_dim)), f"no_hop: {exc}"
    return Seeds(states, np.asarray(policy.mu, float), np.asarray(policy.sigma, float), ret, status)


def make_mesh(policy: Policy, seeds: Seeds, forces: np.ndarray, box: float, apex: ApexConfig, *,
              batch_states: int, max_states: int | None, max_seconds: float | None,
              checkpoint: str | None, checkpoint_seconds: float, nthread: int = 0, progress: bool = True,
              meta: dict | None = None, robot: Robot = HOPPER) -> Mesh:
    """Algorithm 1 for ``robot``; an empty mesh (status no_hop) for an agent without seeds."""
    meta = {**(meta or {}), "status": seeds.status, "env": robot.env_id}
    if len(seeds.states) == 0:
        return Mesh(np.zeros((0, robot.state_dim)), np.zeros((0, robot.obs_dim), np.int32),
                    np.zeros((0, len(forces)), np.int32), seeds.states, forces, box, seeds.mu, seeds.sigma, 0, True, meta)
    sim = RobotBatch(min(batch_states * len(forces), 4096), nthread, robot)
    step = apex_map(sim, policy, apex)
    t0 = time.perf_counter()
    mesh = build_mesh(step, seeds.states, forces, box, center=seeds.mu, scale=seeds.sigma,
                      key_of=lambda states: key_points(states, robot),
                      batch_states=batch_states, max_states=max_states, max_seconds=max_seconds,
                      checkpoint=checkpoint, checkpoint_seconds=checkpoint_seconds, progress=progress, meta=meta)
    wall = time.perf_counter() - t0
    mesh.meta.update(wall_s=wall, policy_steps=step.policy_steps, transitions=step.transitions,
                     steps_per_transition=step.policy_steps / max(step.transitions, 1))
    return mesh


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def analyse_mesh(mesh: Mesh) -> dict[str, Any]:
    """Mesh size, failure fraction, lambda_2, MFPT (eigen; exact at the seeds), mass curve summary.

    Infinite MFPTs are reported as None with ``never_fail`` > 0; an incomplete or
    empty mesh reports its size and status only.
    """
    out: dict[str, Any] = {"n_states": mesh.n_states, "complete": mesh.complete, "box_size": mesh.box_size,
                           "status": mesh.meta.get("status", "ok"), "n_disturbances": len(mesh.disturbances),
                           "wall_s": mesh.meta.get("wall_s"), "policy_steps": mesh.meta.get("policy_steps"),
                           "steps_per_transition": mesh.meta.get("steps_per_transition")}
    if mesh.n_states == 0 or not mesh.complete:
        return out
    T = markov.transition_matrix(mesh)
    r = markov.analyse(T)
    seed_ids = np.arange(1, min(len(mesh.seeds), mesh.n_states) + 1)
    at_seeds = r.exact[seed_ids - 1]
    frac, mass = markov.mass_concentration(T)
    out.update(
        failure_fraction=mesh.failure_fraction, lambda2=r.lambda2, mfpt_eigen=_finite(r.eigen),
        mfpt_exact_seeds=_finite(float(np.mean(at_seeds))), mfpt_exact_min=_finite(float(np.min(r.exact))),
        never_fail=int(len(r.never_fail)),
        states_for_90pct_mass=float(frac[np.searchsorted(mass, 0.9)]) if len(mass) else None,
    )
    return out


def run_montecarlo(policy: Policy, seeds: Seeds, profile: dict, strength: float, apex: ApexConfig, rollouts: int,
                   cap: int, seed: int, nthread: int = 0, progress: bool = True,
                   robot: Robot = HOPPER) -> MonteCarlo | None:
    """Steps to failure from the seed states (round robin), a fresh push at every apex."""
    if len(seeds.states) == 0:
        return None
    sim = RobotBatch(min(rollouts, 4096), nthread, robot)
    starts = seeds.states[np.arange(rollouts) % len(seeds.states)]
    step = apex_map(sim, policy, apex)
    return steps_to_failure(step, starts, profile_sampler(profile, strength), np.random.default_rng(seed), cap,
                            progress=progress)


def trajectory_dimension(policy: Policy, steps: int, transient: int, seed: int, nthread: int = 0,
                         robot: Robot = HOPPER) -> dict[str, Any]:
    """D_m of the raw observations of one long undisturbed rollout (Table II, left column)."""
    sim = RobotBatch(1, nthread, robot)
    qpos, qvel = robot.reset_states(sim.model, [seed])
    ep = run_episodes(sim, policy, qpos, qvel, max_steps=steps, record=True)
    n = int(ep.lengths[0])
    obs = ep.observations[0, transient:n]
    fit = mesh_dimension_fit(obs) if len(obs) > 1 else None
    return {"length": n, "fell": n < steps, "points": len(obs),
            "trajectory_dim": (fit.dimension if fit else 0.0) if len(obs) > 1 else None,
            "trajectory_dim_se": _finite(fit.stderr) if fit else None}
