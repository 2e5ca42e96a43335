"""What is done with a batched walker (``RobotBatch``) and a policy: episodes, the apex step map,
seed states and steps-to-failure runs.

Shapes: B simulations; observations (B, obs_dim) (Hopper 11, Walker2d 17); mesh states
(B, state_dim) = ``[qpos with x = 0, qvel]`` (12, 18); pushes (B, 2) = (Fx, Fz) in newtons on the
torso. Time: one policy step = 4 physics steps = 0.008 s for both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fracmesh.policies import Policy
from fracmesh.simulator import RobotBatch

FAILURE_RULES = ("height", "unhealthy", "one_peak")


def _rows(rows: np.ndarray | None, n: int) -> np.ndarray:
    return np.zeros(n, dtype=np.int64) if rows is None else np.asarray(rows, dtype=np.int64)


def _check_batch(sim: RobotBatch, n: int) -> None:
    if n > sim.nsim:
        raise ValueError(f"{n} simulations requested but the batch holds {sim.nsim}")


def _check_policy(policy: Policy, robot) -> None:
    if np.shape(policy.mu) != (robot.obs_dim,):
        raise ValueError(f"the policy observes {np.shape(policy.mu)}, {robot.env_id} gives ({robot.obs_dim},)")
    probe = policy.act(np.zeros((1, robot.obs_dim)), np.zeros(1, dtype=np.int64))
    if probe.shape != (1, robot.act_dim):
        raise ValueError(f"policy returns actions of shape {probe.shape[1:]} for one observation, "
                         f"{robot.env_id} expects ({robot.act_dim},)")


@dataclass
class Episodes:
    """Per simulation: ``returns`` (B,) the environment's true return minus ``alive_shift`` x length,
    ``lengths`` (B,) policy steps, ``observations`` (B, T, obs_dim) or None (rows past a
    simulation's length are zero)."""

    returns: np.ndarray
    lengths: np.ndarray
    observations: np.ndarray | None

    @property
    def steps(self) -> int:
        return int(self.lengths.sum())


def run_episodes(
    sim: RobotBatch,
    policy: Policy,
    qpos0: np.ndarray,
    qvel0: np.ndarray,
    rows: np.ndarray | None = None,
    *,
    max_steps: int | None = None,
    action_noise: float = 0.0,
    obs_noise: float = 0.0,
    rng: np.random.Generator | None = None,
    alive_shift: float = 0.0,
    record: bool = False,
) -> Episodes:
    """Closed-loop episodes of ``sim.robot`` from (qpos0 (B, nq), qvel0 (B, nv)), B <= sim.nsim.

    Each step: o (+ N(0, obs_noise)) -> policy -> + N(0, action_noise) -> clip to
    [-1, 1] -> frame-skip physics steps; terminates when unhealthy, truncates at max_steps
    (default: the environment's 1000).
    ``record`` keeps the (noisy) observations the policy saw.
    """
    n, robot = len(qpos0), sim.robot
    max_steps = robot.max_episode_steps if max_steps is None else max_steps
    _check_batch(sim, n)
    _check_policy(policy, robot)
    if (action_noise or obs_noise) and rng is None:
        raise ValueError("action or observation noise needs an rng")
    rows = _rows(rows, n)
    ids = np.arange(n, dtype=np.int32)
    sim.restore(ids, np.asarray(qpos0, dtype=np.float64), np.asarray(qvel0, dtype=np.float64))
    returns = np.zeros(n)
    lengths = np.zeros(n, dtype=np.int64)
    obs_buf = np.zeros((n, max_steps, robot.obs_dim)) if record else None
    active = ids
    for t in range(max_steps):
        if len(active) == 0:
            break
        obs = sim.observe(active)
        if obs_noise:
            obs = obs + rng.normal(0.0, obs_noise, obs.shape)
        if record:
            obs_buf[active, t] = obs
        action = policy.act(obs, rows[active])
        if action_noise:
            action = action + rng.normal(0.0, action_noise, action.shape)
        action = np.clip(action, -1.0, 1.0)
        x_before = sim.qpos[active, 0].copy()
        errored = sim.step(active, action)
        qpos, qvel = sim.qpos[active], sim.qvel[active]
        healthy = robot.is_healthy(qpos, qvel) & ~errored
        returns[active] += robot.reward(x_before, qpos[:, 0], action, healthy, sim.dt) - alive_shift
        lengths[active] += 1
        active = active[healthy]
    return Episodes(returns, lengths, obs_buf)


@dataclass(frozen=True)
class ApexConfig:
    """The apex-to-apex step map's options.

    push_duration: seconds the push is held from the start (a multiple of the 0.002 s timestep).
    min_steps: an apex counts only this many policy steps after the start or later.
    max_steps: no apex within this many policy steps is a failure (the original code: 100).
    failure: "height" (torso z below the robot's failure height, 0.7 m for the Hopper: the paper),
        "unhealthy" (the environment's full health test), or "one_peak" (the original code's: "height" up to the
        first apex, and then exactly one apex in the window of ``max_steps`` policy steps, 100 there; the window is
        simulated to its end, and a second apex in it fails the transition without a fall, a lost apex).
    min_dip: m, "one_peak" only: a later local maximum is a second apex only where torso height fell at least this
        far below both it and the first apex between them (0: every local maximum is one; a peak finder's tolerance,
        which the original code does not publish). The first apex stays the transition's next state even where a
        higher maximum follows it without such a dip (a prominence-based peak finder would keep the higher one).
    require_flight: the apex must be in flight (no contact), the paper's "ballistic phase".
    """

    push_duration: float = 0.01
    min_steps: int = 10
    max_steps: int = 250
    failure: str = "height"
    min_dip: float = 0.0
    require_flight: bool = False

    def __post_init__(self) -> None:
        if self.failure not in FAILURE_RULES:
            raise ValueError(f"failure must be one of {FAILURE_RULES}, got {self.failure!r}")
        if not self.min_dip >= 0 or (self.min_dip and self.failure != "one_peak"):
            raise ValueError(f"min_dip must be >= 0, and set only with failure 'one_peak', got {self.min_dip}")
        if self.push_duration < 0:
            raise ValueError(f"push_duration must be >= 0, got {self.push_duration}")
        if not 1 <= self.min_steps < self.max_steps:
            raise ValueError(f"need 1 <= min_steps < max_steps, got {self.min_steps}, {self.max_steps}")

    def push_substeps(self, timestep: float) -> int:
        k = round(self.push_duration / timestep)
        if abs(k * timestep - self.push_duration) > 1e-9:
            raise ValueError(f"push_duration {self.push_duration} s is not a multiple of the timestep {timestep} s")
        return k


@dataclass
class Transitions:
    """Apex step map output: ``states`` (B, state_dim) next apex states, ``obs`` (B, obs_dim) the
    observation there, ``failed`` (B,) bool, ``steps`` (B,) policy steps simulated, ``lost`` (B,) bool:
    failed without a fall (no apex within ``max_steps`` while upright: a lost apex, not a fall)."""

    states: np.ndarray
    obs: np.ndarray
    failed: np.ndarray
    steps: np.ndarray
    lost: np.ndarray


def _failing(robot, qpos: np.ndarray, qvel: np.ndarray, rule: str) -> np.ndarray:
    finite = np.all(np.isfinite(qpos), axis=1) & np.all(np.isfinite(qvel), axis=1)
    if rule in ("height", "one_peak"):
        ok = qpos[:, 1] >= robot.failure_height
    else:
        ok = robot.is_healthy(qpos, qvel)
    return ~(finite & ok)


def _apex_chunk(sim, policy, states, pushes, rows, cfg, push_sub) -> Transitions:
    n = len(states)
    ids = np.arange(n, dtype=np.int32)
    sim.restore_states(ids, states)
    robot = sim.robot
    out_states = np.zeros((n, robot.state_dim))
    failed = np.zeros(n, dtype=bool)
    lost = np.zeros(n, dtype=bool)
    steps = np.zeros(n, dtype=np.int64)
    prev_state = states.copy()
    prev_z = states[:, 1].copy()
    prev2_z = np.full(n, np.inf)  # the start is an apex: no rise into it
    prev_flight = np.zeros(n, dtype=bool)
    seen = np.zeros(n, dtype=bool)  # one_peak: the window's first apex is found and kept; a second one fails
    dropped = np.zeros(n, dtype=bool)  # one_peak: below the failure height since that apex (a fall, not a lost apex)
    low = np.full(n, np.inf)  # one_peak: the lowest torso height between the first apex and the candidate for a second
    one_peak = cfg.failure == "one_peak"
    active = ids
    sub = robot.frame_skip
    for t in range(cfg.max_steps):
        if len(active) == 0:
            break
        action = np.clip(policy.act(sim.observe(active), rows[active]), -1.0, 1.0)
        first = sub * t
        if first < push_sub:
            k = min(sub, push_sub - first)
            sim.set_push(active, pushes[active])
            errored = sim.step(active, action, nstep=k, contacts=cfg.require_flight and k == sub)
            sim.set_push(active, None)
            errored |= sim.step(active, None, nstep=sub - k, contacts=cfg.require_flight)
        else:
            errored = sim.step(active, action, contacts=cfg.require_flight)
        qpos, qvel = sim.qpos[active], sim.qvel[active]
        z = qpos[:, 1]
        steps[active] = t + 1
        apex = (t >= cfg.min_steps) & (prev_z[active] > prev2_z[active]) & (prev_z[active] >= z) & ~errored
        if cfg.require_flight:
            apex &= prev_flight[active]
        fell = errored | _failing(robot, qpos, qvel, cfg.failure)
        end = t + 1 == cfg.max_steps
        if one_peak:  # after the first apex a second one fails (lost, unless it fell since), as a broken state does
            was = seen[active]
            broken = errored | ~(np.all(np.isfinite(qpos), axis=1) & np.all(np.isfinite(qvel), axis=1))
            dropped[active[was & fell]] = True
            second = apex if cfg.min_dip == 0 else apex & (
                np.minimum(out_states[active, 1], prev_z[active]) - low[active] >= cfg.min_dip)
            fail = (~was & ~apex & (fell | end)) | (was & (second | broken))
            fell = np.where(was, broken | dropped[active], fell)
            low[active[was]] = np.minimum(low[active[was]], prev_z[active[was]])
            kept = active[apex & ~was]
            out_states[kept] = prev_state[kept]
            seen[kept] = True
            done = fail | (seen[active] & end)
        else:
            fail = ~apex & (fell | end)
            out_states[active[apex]] = prev_state[active[apex]]
            done = apex | fail
        failed[active[fail]] = True
        lost[active[fail & ~fell]] = True
        cur = robot.pack_state(qpos, qvel)
        prev2_z[active] = prev_z[active]
        prev_z[active] = z
        prev_state[active] = cur
        if cfg.require_flight:
            prev_flight[active] = sim.ncon[active] == 0
        active = active[~done]
    out_obs = robot.observation(*robot.split_state(out_states))
    out_states[failed] = np.nan
    out_obs[failed] = np.nan
    return Transitions(out_states, out_obs, failed, steps, lost)


def apex_step(
    sim: RobotBatch,
    policy: Policy,
    states: np.ndarray,
    pushes: np.ndarray,
    rows: np.ndarray | None = None,
    cfg: ApexConfig = ApexConfig(),
) -> Transitions:
    """The apex-to-apex map: from apex states (B, state_dim), push (B, 2) newtons, run to the next apex.

    The push is a world-frame force on the torso for ``cfg.push_duration`` seconds
    (exact at physics-step resolution). The next apex is the policy step at which
    the torso height is a local maximum, at least ``cfg.min_steps`` steps in.
    Failed transitions have NaN states. B may exceed ``sim.nsim``: it is chunked.
    """
    states = np.asarray(states, dtype=np.float64)
    pushes = np.asarray(pushes, dtype=np.float64)
    if states.ndim != 2 or states.shape[1] != sim.robot.state_dim:
        raise ValueError(f"states must have shape (B, {sim.robot.state_dim}) for {sim.robot.env_id}, got {states.shape}")
    if pushes.shape != (len(states), 2):
        raise ValueError(f"pushes must have shape ({len(states)}, 2), got {pushes.shape}")
    if not np.all(np.isfinite(states)):
        raise ValueError("states has non-finite values")
    if not np.all(np.isfinite(pushes)):
        raise ValueError("pushes has non-finite values")
    _check_policy(policy, sim.robot)
    push_sub = cfg.push_substeps(sim.timestep)
    rows = _rows(rows, len(states))
    parts = []
    for lo in range(0, len(states), sim.nsim):
        hi = min(lo + sim.nsim, len(states))
        parts.append(_apex_chunk(sim, policy, states[lo:hi], pushes[lo:hi], rows[lo:hi], cfg, push_sub))
    if len(parts) == 1:
        return parts[0]
    return Transitions(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("states", "obs", "failed", "steps", "lost")))


def seed_states(
    sim: RobotBatch,
    policy: Policy,
    n_initial: int = 10,
    seed: int = 0,
    drop: int = 5,
    keep: int = 3,
    cfg: ApexConfig = ApexConfig(),
) -> np.ndarray:
    """Mesh seeds: from ``n_initial`` seeded reset states of ``sim.robot`` run the undisturbed
    policy apex to apex, drop the first ``drop`` apexes, keep the next ``keep``.

    Returns (m, state_dim) states (m <= n_initial x keep, trajectories that fell are left out);
    ValueError if no trajectory reaches a steady gait.
    """
    seeds = np.random.SeedSequence(seed).generate_state(n_initial)
    qpos, qvel = sim.robot.reset_states(sim.model, seeds)
    states = sim.robot.pack_state(qpos, qvel)
    alive = np.ones(n_initial, dtype=bool)
    kept = []
    zero = np.zeros((n_initial, 2))
    for i in range(drop + keep):
        idx = np.flatnonzero(alive)
        if len(idx) == 0:
            break
        tr = apex_step(sim, policy, states[idx], zero[idx], cfg=cfg)
        alive[idx[tr.failed]] = False
        ok = idx[~tr.failed]
        states[ok] = tr.states[~tr.failed]
        if i >= drop:
            kept.append(states[ok].copy())
    if not kept or sum(len(k) for k in kept) == 0:
        raise ValueError(
            f"the policy never reaches a steady {sim.robot.cycle}: all {n_initial} trajectories failed within "
            f"{drop + keep} apexes"
        )
    return np.concatenate(kept)


def apex_map(sim: RobotBatch, policy: Policy, cfg: ApexConfig = ApexConfig()):
    """The robot's step function in the mesh contract: (states (B, state_dim), pushes (B, 2))
    -> (next states, apex observations (B, obs_dim), failed (B,)); it counts the policy steps, the
    transitions and the failures that were a lost apex rather than a fall (``Transitions.lost``)."""

    def step(states: np.ndarray, pushes: np.ndarray):
        tr = apex_step(sim, policy, states, pushes, cfg=cfg)
        step.policy_steps += int(tr.steps.sum())
        step.transitions += len(tr.steps)
        step.lost_apex += int(tr.lost.sum())
        return tr.states, tr.obs, tr.failed

    step.policy_steps = 0
    step.transitions = 0
    step.lost_apex = 0
    return step
