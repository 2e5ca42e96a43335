"""The physics bound: policy steps/s of a bare single-thread ``mj_step(nstep=frame_skip)`` loop.

The per-core ceiling of any simulator here, closed loop with a linear policy and reset on a fall
or every 1000 steps. The cost table (``fracmesh.cost``) and ``benchmarks/bench_sim.py`` measure
their speeds against it, in the same run, because absolute times drift on shared machines.
"""

from __future__ import annotations

import time

import numpy as np

from fracmesh.robots import HOPPER, Robot


def physics_bound(policy, seconds: float = 5.0, robot: Robot = HOPPER) -> float:
    """Policy steps/s of a bare ``mj_step(nstep=frame_skip)`` loop of ``robot`` on one thread, closed loop with
    a linear ``policy``."""
    import mujoco

    model = robot.load_model()
    data = mujoco.MjData(model)
    q, v = robot.reset_states(model, [0])
    data.qpos[:], data.qvel[:] = q[0], v[0]
    mujoco.mj_forward(model, data)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        o = np.concatenate([data.qpos[1:], np.clip(data.qvel, -10, 10)])
        data.ctrl[:] = np.clip(policy.W @ ((o - policy.mu) / policy.sigma), -1, 1)
        mujoco.mj_step(model, data, nstep=robot.frame_skip)
        n += 1
        if data.qpos[1] < robot.failure_height or n % 1000 == 0:
            mujoco.mj_resetData(model, data)
            data.qpos[:], data.qvel[:] = q[0], v[0]
            mujoco.mj_forward(model, data)
    return n / (time.perf_counter() - t0)
