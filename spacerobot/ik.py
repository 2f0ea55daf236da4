"""Initial configuration by inverse kinematics.

Finds the joints that put each end-effector at the start of its trajectory, with the
satellite at a given pose.

Levenberg-Marquardt on the joint angles only (the base is fixed), over the tracked axes of
every task. The branch (e.g. elbow up or down) is chosen by the seed.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .errors import InverseKinematicsError
from .planner import task_frame_id
from .robot import Robot
from .tasks import EndEffectorTask

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def task_errors(robot: Robot, tasks: Sequence[EndEffectorTask], q: np.ndarray,
                t: float = 0.0) -> list[np.ndarray]:
    """Per task, the 6-D error ``[p_des − p; log(R_des Rᵀ)]`` (world axes) at time ``t``.

    The rotational part is zero for trajectories without orientation.
    """
    fids = [task_frame_id(robot, task) for task in tasks]  # may add offset frames
    state = robot.state(q)
    out = []
    for task, fid in zip(tasks, fids):
        ref = task.trajectory.sample(np.array([t]))
        frame = state.data.oMf[fid]
        err = np.zeros(6)
        err[:3] = ref.position[0] - frame.translation
        if ref.rotation is not None:
            err[3:] = pin.log3(ref.rotation[0] @ frame.rotation.T)
        out.append(err)
    return out


def solve_ik(
    robot: Robot,
    tasks: Sequence[EndEffectorTask],
    q_base: np.ndarray,
    seed: Sequence[float] | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> np.ndarray:
    """Configuration with the base of ``q_base`` and the tasks at their start points.

    Args:
        robot: The robot.
        tasks: Tasks; only their tracked axes at ``t = 0`` are solved for.
        q_base: Configuration whose base pose is kept (its joints are ignored).
        seed: Initial joint values (one per DOF) [rad]; chooses the branch.
        tol: Accepted residual norm [m, rad].
        max_iter: Iteration limit.

    Raises:
        InverseKinematicsError: If the start points cannot be reached.
    """
    fids = [task_frame_id(robot, task) for task in tasks]  # may add frames (new data)
    model, data = robot.model, robot.data
    q = np.asarray(q_base, dtype=float).copy()
    robot.set_joints(q, np.zeros(robot.nj) if seed is None else seed)
    mu = 1e-3
    err_norm = np.inf
    for _ in range(max_iter):
        errs = task_errors(robot, tasks, q)
        err = np.concatenate([e[list(task.rows)] for e, task in zip(errs, tasks)])
        err_norm = float(np.linalg.norm(err))
        if err_norm < tol:
            return q
        pin.computeJointJacobians(model, data, q)
        jac = np.vstack([
            pin.getFrameJacobian(model, data, fid, _LWA)[list(task.rows), 6:]
            for fid, task in zip(fids, tasks)
        ])
        step = np.linalg.solve(jac.T @ jac + mu * np.eye(robot.nj), jac.T @ err)
        dq = np.zeros(model.nv)
        dq[6:] = step
        q_new = pin.integrate(model, q, dq)
        new_err = np.concatenate([
            e[list(task.rows)] for e, task in zip(task_errors(robot, tasks, q_new), tasks)
        ])
        if np.linalg.norm(new_err) < err_norm:
            q, mu = q_new, max(mu / 3.0, 1e-12)
        else:
            mu *= 4.0
    worst = max(
        zip(tasks, task_errors(robot, tasks, q)),
        key=lambda pair: float(np.linalg.norm(pair[1][list(pair[0].rows)])),
    )
    task, e = worst
    start = task.trajectory.start_position()
    raise InverseKinematicsError(
        f"unreachable start: end-effector '{task.frame}' cannot reach "
        f"({start[0]:.4g}, {start[1]:.4g}, {start[2]:.4g}) m from the initial satellite pose; "
        f"closest miss {np.linalg.norm(e[list(task.rows)]):.3g} after {max_iter} iterations"
    )
