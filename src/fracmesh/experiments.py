"""Per-agent experiments the workflow runs: seed states, meshes, their analysis,
Monte Carlo and trajectory dimensions. Pure orchestration of the library; the
CLI does the file I/O."""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fracmesh import disturbances, markov, robots
from fracmesh.cellmap import SampledMesh, build_sampled_mesh
from fracmesh.dimension import mesh_dimension_fit
from fracmesh.mesh import Mesh, TransitionMemo, build_mesh
from fracmesh.montecarlo import FALL_HORIZONS, MonteCarlo, second_stage, steps_to_failure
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


@dataclass(frozen=True)
class MeshBuild:
    """One mesh of ``make_meshes``: its seed states (whose mu and sigma are its scale), its box, and the
    checkpoint file and fingerprint that make it resumable."""

    seeds: Seeds
    box: float
    checkpoint: str | None = None
    fingerprint: str = ""


def make_meshes(policy: Policy, builds: Sequence[MeshBuild], forces: np.ndarray, apex: ApexConfig, *,
                batch_states: int, max_states: int | None, max_seconds: float | None, checkpoint_seconds: float,
                nthread: int = 0, progress: bool = True, meta: dict | None = None,
                robot: Robot = HOPPER) -> Iterator[Mesh]:
    """Algorithm 1 for ``robot``, one build after another on one simulator, yielding each mesh when it is
    done. Several builds share a ``TransitionMemo``: a state an earlier build expanded is not simulated again
    (its mesh is the one a build of its own gives; ``meta['reused_transitions']`` counts the lookups). An
    agent without seeds gets an empty mesh (status no_hop)."""
    step = None
    memo = TransitionMemo(forces) if len(builds) > 1 else None
    for b in builds:
        info = {**(meta or {}), "status": b.seeds.status, "env": robot.env_id}
        if len(b.seeds.states) == 0:
            yield Mesh(np.zeros((0, robot.state_dim)), np.zeros((0, robot.obs_dim), np.int32),
                       np.zeros((0, len(forces)), np.int32), b.seeds.states, forces, b.box, b.seeds.mu, b.seeds.sigma,
                       0, True, info)
            continue
        if step is None:
            step = apex_map(RobotBatch(min(batch_states * len(forces), 4096), nthread, robot), policy, apex)
        mesh = build_mesh(step, b.seeds.states, forces, b.box, center=b.seeds.mu, scale=b.seeds.sigma,
                          key_of=lambda states: key_points(states, robot),
                          batch_states=batch_states, max_states=max_states, max_seconds=max_seconds,
                          checkpoint=b.checkpoint, checkpoint_seconds=checkpoint_seconds, fingerprint=b.fingerprint,
                          progress=progress, meta=info, counters=_counters(step, memo), memo=memo)
        yield _record_work(mesh)


def make_mesh(policy: Policy, seeds: Seeds, forces: np.ndarray, box: float, apex: ApexConfig, *,
              checkpoint: str | None = None, fingerprint: str = "", **options) -> Mesh:
    """One mesh of ``make_meshes`` (its keyword ``options``)."""
    return next(make_meshes(policy, [MeshBuild(seeds, box, checkpoint, fingerprint)], forces, apex, **options))


def make_sampled_mesh(policy: Policy, seeds: Seeds, profile: dict, strength: float, box: float, apex: ApexConfig, *,
                      samples_per_box: int, pushes_per_sample: int, push_seed: int, batch_samples: int,
                      max_states: int | None, max_seconds: float | None, checkpoint: str | None,
                      checkpoint_seconds: float, fingerprint: str = "", nthread: int = 0, progress: bool = True,
                      meta: dict | None = None, robot: Robot = HOPPER) -> SampledMesh:
    """The sampled cell map (``fracmesh.cellmap``) for ``robot``, pushes drawn afresh from the
    profile's distribution; an empty one (status no_hop) for an agent without seeds."""
    meta = {**(meta or {}), "status": seeds.status, "env": robot.env_id}
    sampler = profile_sampler(profile, strength)
    if len(seeds.states) == 0:
        n, m = robot.state_dim, robot.obs_dim
        return SampledMesh(np.zeros((0, m), np.int32), np.zeros((0, n)), np.zeros(0, np.int32),
                           np.zeros((0, pushes_per_sample, 2)), np.zeros((0, pushes_per_sample), np.int32),
                           seeds.states, box, seeds.mu, seeds.sigma, 0, True, meta)
    sim = RobotBatch(min(batch_samples * pushes_per_sample, 4096), nthread, robot)
    step = apex_map(sim, policy, apex)
    mesh = build_sampled_mesh(step, seeds.states, sampler, box, center=seeds.mu, scale=seeds.sigma,
                              samples_per_box=samples_per_box, pushes_per_sample=pushes_per_sample, seed=push_seed,
                              key_of=lambda states: key_points(states, robot), batch_samples=batch_samples,
                              max_states=max_states, max_seconds=max_seconds, checkpoint=checkpoint,
                              checkpoint_seconds=checkpoint_seconds, fingerprint=fingerprint, progress=progress,
                              meta=meta, counters=_counters(step))
    return _record_work(mesh)


def _counters(step, memo: TransitionMemo | None = None):
    """The apex map's totals and the wall seconds from now on, for ``meta['work']``; with ``memo``, the
    transitions it serves from now on too."""
    t0, steps0, trans0 = time.perf_counter(), step.policy_steps, step.transitions
    reused0 = memo.reused if memo is not None else 0
    return lambda: {"wall_s": time.perf_counter() - t0, "policy_steps": step.policy_steps - steps0,
                    "transitions": step.transitions - trans0,
                    **({"reused_transitions": memo.reused - reused0} if memo is not None else {})}


def _record_work(mesh):
    """The build's work (summed over resumes) as the meta keys the cost and MFPT tables read."""
    w = mesh.meta["work"]
    mesh.meta.update(wall_s=w["wall_s"], policy_steps=w["policy_steps"], transitions=w["transitions"],
                     steps_per_transition=w["policy_steps"] / max(w["transitions"], 1))
    if "reused_transitions" in w:
        mesh.meta["reused_transitions"] = w["reused_transitions"]
    return mesh


def _intervals(draws: np.ndarray, horizons: int) -> list[list[float] | None]:
    """The 95 % interval of each column of (draws, H) posterior values, then None up to ``horizons`` entries."""
    return [list(markov.interval(column)) for column in draws.T] + [None] * (horizons - draws.shape[1])


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def seed_state_boxes(mesh: Mesh | SampledMesh) -> np.ndarray:
    """The box id (>= 1) of each of a mesh's seed states, in seed order, repeats kept: the weights of the boxes
    its Monte Carlo rollouts start from (round robin over the states)."""
    from fracmesh.mesh import box_keys

    if mesh.n_states == 0:
        return np.zeros(0, dtype=np.int64)
    keys = box_keys(key_points(mesh.seeds, robot_of(mesh)), mesh.center, mesh.scale, mesh.box_size)
    index = {k.tobytes(): i + 1 for i, k in enumerate(np.ascontiguousarray(mesh.keys))}
    return np.array([index[k.tobytes()] for k in np.ascontiguousarray(keys)], dtype=np.int64)


CHAIN_STARTS = ("seed_states", "seed_boxes")  # config `chain.start`; the first is the default
# fall_within and restricted_mean get a 95 % posterior interval up to this many apexes (each draw costs this many
# sparse products: 0.01-0.3 x the MFPT posterior's time for 250-1000 states, benchmarks/bench_analyse.py); beyond, the point
SURVIVAL_POSTERIOR_APEXES = 100


def chain_starts(mesh: Mesh | SampledMesh, by: str = "seed_states") -> np.ndarray:
    """Box ids (>= 1, sorted) the chain starts from, each an equal share, repeats for weight.

    ``seed_states``: each seed box in proportion to the seed states in it, as the Monte Carlo starts (round robin
    over the states), in the fewest repeats (the counts over their gcd, so where every seed box holds as many
    states each box comes once); ``seed_boxes``: each seed box once (the published reference run's start).
    """
    return starts_of(*np.unique(seed_state_boxes(mesh), return_counts=True), by)


def starts_of(boxes: np.ndarray, counts: np.ndarray, by: str) -> np.ndarray:
    """``chain_starts`` from the seed boxes (sorted ids) and the seed states in each."""
    if by not in CHAIN_STARTS:
        raise ValueError(f"chain start {by!r} is not one of {', '.join(CHAIN_STARTS)}")
    if by == "seed_boxes" or len(boxes) == 0:
        return boxes
    return np.repeat(boxes, counts // np.gcd.reduce(counts))


def analyse_mesh(mesh: Mesh | SampledMesh, draws: int = 200, seed: int = 0,
                 chain_rollouts: int = 1000, chain_cap: int = 100_000, start: str = "seed_states") -> dict[str, Any]:
    """Mesh size, failure fraction, lambda_2, MFPT (eigen; exact at the seed boxes) with 95 %
    posterior intervals from the transition counts (``markov.posterior``, ``draws`` draws), a
    Monte Carlo of the chain itself, its chance of a fall within each of
    ``FALL_HORIZONS`` apexes (``markov.fall_within``) and its mean apexes to failure stopped at each
    (``markov.restricted_mean``), each with its 95 % posterior interval up to ``SURVIVAL_POSTERIOR_APEXES`` (``ci``,
    None beyond), and the mass curve summary; every start-dependent number
    from ``chain_starts(mesh, start)``, and the seed states in each seed box (``seed_box_states``, box id order:
    unequal counts are where the two starts differ).

    Infinite MFPTs are reported as None with ``never_fail`` > 0 (their intervals are finite: the
    prior's failure mass); an incomplete or empty mesh reports its size and status only.
    """
    sampled = isinstance(mesh, SampledMesh)
    out: dict[str, Any] = {"n_states": mesh.n_states, "complete": mesh.complete, "box_size": mesh.box_size,
                           "status": mesh.meta.get("status", "ok"),
                           "estimator": "sampled" if sampled else "paper",
                           "n_disturbances": mesh.targets.shape[1] if sampled else len(mesh.disturbances),
                           "samples_per_box": mesh.meta.get("samples_per_box", 1),
                           "wall_s": mesh.meta.get("wall_s"), "policy_steps": mesh.meta.get("policy_steps"),
                           "steps_per_transition": mesh.meta.get("steps_per_transition"),
                           "reused_transitions": mesh.meta.get("reused_transitions", 0)}
    if mesh.n_states == 0 or not mesh.complete:
        return out
    C = mesh.counts()
    T = markov.from_counts(C)
    r = markov.analyse(T)
    seed_boxes, seed_counts = np.unique(seed_state_boxes(mesh), return_counts=True)
    starts = starts_of(seed_boxes, seed_counts, start)
    rng = np.random.default_rng(seed)
    exact_d, eigen_d = markov.posterior(C, starts, draws, rng)
    chain = markov.chain_montecarlo(T, starts, chain_rollouts, chain_cap, rng)
    near = [k for k in FALL_HORIZONS if k <= SURVIVAL_POSTERIOR_APEXES]
    fall_d, lived_d = markov.posterior_survival(C, starts, near, draws, rng)  # after the draws above: they keep theirs
    frac, mass = markov.mass_concentration(T)
    out.update(
        failure_fraction=mesh.failure_fraction, lambda2=r.lambda2, mfpt_eigen=_finite(r.eigen),
        mfpt_exact_seeds=_finite(float(np.mean(r.exact[starts - 1]))), mfpt_exact_min=_finite(float(np.min(r.exact))),
        mfpt_exact_ci=list(markov.interval(exact_d)), mfpt_eigen_ci=list(markov.interval(eigen_d)),
        posterior_draws=draws, seed_boxes=int(len(np.unique(starts))), chain_start=start,
        seed_box_states=seed_counts.tolist(),
        chain_mc=chain.summary(), never_fail=int(len(r.never_fail)),
        fall_within={"apexes": list(FALL_HORIZONS), "p": markov.fall_within(T, starts, list(FALL_HORIZONS)).tolist(),
                     "ci": _intervals(fall_d, len(FALL_HORIZONS))},
        restricted_mean={"apexes": list(FALL_HORIZONS),
                         "mean": markov.restricted_mean(T, starts, list(FALL_HORIZONS)).tolist(),
                         "ci": _intervals(lived_d, len(FALL_HORIZONS))},
        states_for_90pct_mass=float(frac[np.searchsorted(mass, 0.9)]) if len(mass) else None,
    )
    return out


def run_montecarlo(policy: Policy, seeds: Seeds, profile: dict, strength: float, apex: ApexConfig, rollouts: int,
                   cap: int, seed: int, nthread: int = 0, progress: bool = True,
                   robot: Robot = HOPPER, push_set: bool = False, max_rollouts: int | None = None) -> MonteCarlo | None:
    """Steps to failure from the seed states (round robin), a fresh push at every apex: drawn from
    the profile's distribution, or with ``push_set`` from the profile's own finite set of pushes
    (the paper mesh's), to measure what that set alone changes. With ``max_rollouts`` above ``rollouts``,
    a second stage of ``montecarlo.second_stage`` rollouts follows where it has any (the round robin and the
    generator go on), so the first ``rollouts`` are those of a one-stage run, and a run without one is it."""
    if len(seeds.states) == 0:
        return None
    sampler = (disturbances.set_sampler(profile_forces(profile, strength)) if push_set
               else profile_sampler(profile, strength))
    rng = np.random.default_rng(seed)

    def stage(first: int, n: int) -> MonteCarlo:  # rollouts first .. first + n - 1, on a simulator of their own
        step = apex_map(RobotBatch(min(n, 4096), nthread, robot), policy, apex)
        starts = seeds.states[np.arange(first, first + n) % len(seeds.states)]
        return steps_to_failure(step, starts, sampler, rng, cap, progress=progress)

    mc = stage(0, rollouts)
    more = second_stage(mc, max_rollouts) if max_rollouts else 0
    return mc.then(stage(rollouts, more)) if more else mc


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
