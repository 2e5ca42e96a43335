"""A thin wrapper over ``mujoco.batch.Batch`` for the Hopper: restore, control, push, step.

Knows nothing of policies, ARS or meshes. All simulations live in one batch;
calls take sorted int ids of the simulations they touch.
"""

from __future__ import annotations

import mujoco
import numpy as np
from mujoco.batch import Batch, SimulationError

from fracmesh import hopper


def _check_finite(name: str, array: np.ndarray) -> None:
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ValueError(f"{name} has a non-finite value at index {tuple(int(i) for i in bad)}")


_PHYSICS_STEPS = 0  # physics steps taken by every HopperBatch of this process (cost accounting)


def policy_steps_taken() -> float:
    """Physics steps taken in this process so far, in policy steps (frame skip 4): a job's cost."""
    return _PHYSICS_STEPS / hopper.FRAME_SKIP


class HopperBatch:
    """``nsim`` Hopper-v5 simulations stepped on ``nthread`` threads (0: all CPUs).

    Exact restore (``restore``): reset the simulation (``mj_resetData``), write
    qpos/qvel, ``mj_forward`` -- bit-identical transitions from the same state
    whatever the batch size, position and thread count.
    """

    def __init__(self, nsim: int, nthread: int = 0, model: mujoco.MjModel | None = None):
        if nsim < 1:
            raise ValueError(f"nsim must be >= 1, got {nsim}")
        self.model = model if model is not None else hopper.load_model()
        self.batch = Batch(self.model, int(nsim), int(nthread))
        self.qpos = self.batch.bind("qpos")
        self.qvel = self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        self.xfrc = self.batch.bind("xfrc_applied")
        self.ncon = self.batch.bind("ncon")
        self.dt = hopper.policy_dt(self.model)
        self.timestep = float(self.model.opt.timestep)

    @property
    def nsim(self) -> int:
        return self.batch.nsim

    def restore(self, ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Set simulations ``ids`` (n,) to (qpos (n, 6), qvel (n, 6)) exactly, forces cleared."""
        ids = np.asarray(ids, dtype=np.int32)
        if qpos.shape != (len(ids), hopper.NQ) or qvel.shape != (len(ids), self.model.nv):
            raise ValueError(
                f"restore expects qpos and qvel of shape ({len(ids)}, 6), got {qpos.shape} and {qvel.shape}"
            )
        _check_finite("qpos", qpos)
        _check_finite("qvel", qvel)
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        self.qpos[ids] = qpos
        self.qvel[ids] = qvel
        self.batch.forward(ids)

    def restore_states(self, ids: np.ndarray, states: np.ndarray) -> None:
        """Restore (n, 12) mesh states (x zeroed) into simulations ``ids``."""
        if states.ndim != 2 or states.shape[1] != hopper.STATE_DIM:
            raise ValueError(f"states must have shape (n, {hopper.STATE_DIM}), got {states.shape}")
        self.restore(ids, states[:, : hopper.NQ], states[:, hopper.NQ :])

    def observe(self, ids: np.ndarray) -> np.ndarray:
        """(n, 11) observations of simulations ``ids``."""
        return hopper.observation(self.qpos[ids], self.qvel[ids])

    def set_push(self, ids: np.ndarray, force: np.ndarray | None) -> None:
        """World-frame force on the torso, (n, 2) of (Fx, Fz) newtons; None clears it."""
        self.xfrc[ids, hopper.TORSO_BODY, :] = 0.0
        if force is not None:
            self.xfrc[ids, hopper.TORSO_BODY, 0] = force[:, 0]
            self.xfrc[ids, hopper.TORSO_BODY, 2] = force[:, 1]

    def step(self, ids: np.ndarray, action: np.ndarray | None, nstep: int = hopper.FRAME_SKIP, contacts: bool = False) -> np.ndarray:
        """Write controls (n, 3) (None: keep them) and advance ``nstep`` physics steps.

        ``contacts=True`` also runs collision at the new state so ``ncon`` is current.
        Returns the (n,) bool mask of simulations MuJoCo raised an error in
        (they keep their previous state; callers treat them as failed).
        """
        errored = np.zeros(len(ids), dtype=bool)
        if len(ids) == 0 or nstep == 0:
            return errored
        global _PHYSICS_STEPS
        _PHYSICS_STEPS += len(ids) * nstep
        if action is not None:
            self.ctrl[ids] = action
        stage = mujoco.mjtStage.mjSTAGE_POS if contacts else mujoco.mjtStage.mjSTAGE_NONE
        try:
            self.batch.step(ids, nstep=nstep, stage=stage)
        except SimulationError as exc:
            errored = np.isin(ids, exc.ids)
        return errored
