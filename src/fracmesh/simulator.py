"""A thin wrapper over ``mujoco.batch.Batch`` for one planar walker (``fracmesh.robots``): restore, control,
push, step.

Knows nothing of policies, ARS or meshes. All simulations live in one batch;
calls take sorted int ids of the simulations they touch.
"""

from __future__ import annotations

import mujoco
import numpy as np
from mujoco.batch import Batch, SimulationError

from fracmesh.robots import HOPPER, Robot


def _check_finite(name: str, array: np.ndarray) -> None:
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name} has a non-finite value at index {tuple(int(i) for i in bad)}")


_POLICY_STEPS = 0.0  # policy steps taken by every RobotBatch of this process (cost accounting)


def policy_steps_taken() -> float:
    """Physics steps taken in this process so far, in policy steps (each robot's frame skip): a job's cost."""
    return _POLICY_STEPS


class RobotBatch:
    """``nsim`` simulations of ``robot`` (default Hopper-v5) stepped on ``nthread`` threads (0: all CPUs).

    Exact restore (``restore``): reset the simulation (``mj_resetData``), write
    qpos/qvel, ``mj_forward`` -- bit-identical transitions from the same state
    whatever the batch size, position and thread count.
    """

    def __init__(self, nsim: int, nthread: int = 0, robot: Robot = HOPPER):
        if nsim < 1:
            raise ValueError(f"nsim must be >= 1, got {nsim}")
        self.robot = robot
        self.model = robot.load_model()
        self.batch = Batch(self.model, int(nsim), int(nthread))
        self.qpos = self.batch.bind("qpos")
        self.qvel = self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        self.xfrc = self.batch.bind("xfrc_applied")
        self.ncon = self.batch.bind("ncon")
        self.dt = robot.policy_dt(self.model)
        self.timestep = float(self.model.opt.timestep)

    @property
    def nsim(self) -> int:
        return self.batch.nsim

    def restore(self, ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Set simulations ``ids`` (n,) to (qpos (n, nq), qvel (n, nv)) exactly, forces cleared."""
        ids = np.asarray(ids, dtype=np.int32)
        r = self.robot
        if qpos.shape != (len(ids), r.nq) or qvel.shape != (len(ids), r.nv):
            raise ValueError(f"restore expects qpos ({len(ids)}, {r.nq}) and qvel ({len(ids)}, {r.nv}) for "
                             f"{r.env_id}, got {qpos.shape} and {qvel.shape}")
        _check_finite("qpos", qpos)
        _check_finite("qvel", qvel)
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        self.qpos[ids] = qpos
        self.qvel[ids] = qvel
        self.batch.forward(ids)

    def restore_states(self, ids: np.ndarray, states: np.ndarray) -> None:
        """Restore (n, state_dim) mesh states (x zeroed) into simulations ``ids``."""
        if states.ndim != 2 or states.shape[1] != self.robot.state_dim:
            raise ValueError(f"states must have shape (n, {self.robot.state_dim}) for {self.robot.env_id}, got {states.shape}")
        self.restore(ids, *self.robot.split_state(states))

    def observe(self, ids: np.ndarray) -> np.ndarray:
        """(n, obs_dim) observations of simulations ``ids``."""
        return self.robot.observation(self.qpos[ids], self.qvel[ids])

    def set_push(self, ids: np.ndarray, force: np.ndarray | None) -> None:
        """World-frame force on the torso, (n, 2) of (Fx, Fz) newtons; None clears it."""
        torso = self.robot.torso_body
        self.xfrc[ids, torso, :] = 0.0
        if force is not None:
            self.xfrc[ids, torso, 0] = force[:, 0]
            self.xfrc[ids, torso, 2] = force[:, 1]

    def step(self, ids: np.ndarray, action: np.ndarray | None, nstep: int | None = None, contacts: bool = False) -> np.ndarray:
        """Write controls (n, act_dim) (None: keep them) and advance ``nstep`` physics steps (default: the
        robot's frame skip, one policy step).

        ``contacts=True`` also runs collision at the new state so ``ncon`` is current.
        Returns the (n,) bool mask of simulations MuJoCo raised an error in
        (they keep their previous state; callers treat them as failed).
        """
        errored = np.zeros(len(ids), dtype=bool)
        nstep = self.robot.frame_skip if nstep is None else nstep
        if len(ids) == 0 or nstep == 0:
            return errored
        global _POLICY_STEPS
        _POLICY_STEPS += len(ids) * nstep / self.robot.frame_skip
        if action is not None:
            self.ctrl[ids] = action
        stage = mujoco.mjtStage.mjSTAGE_POS if contacts else mujoco.mjtStage.mjSTAGE_NONE
        try:
            self.batch.step(ids, nstep=nstep, stage=stage)
        except SimulationError as exc:
            errored = np.isin(ids, exc.ids)
        return errored
