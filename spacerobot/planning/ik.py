"""Initial configuration by inverse kinematics.

Finds the joints that put each end-effector at the start of its trajectory, with the
satellite at a given pose.

Levenberg-Marquardt on the joint angles only (the base is fixed), over the tracked axes of
every task. The branch (e.g. elbow up or down) is chosen by the seed.

With the joint limits on, every iterate stays inside the URDF limits: a revolute joint that
steps out is moved by a multiple of 2π where that lands inside (the same pose), otherwise it
is clamped to the limit and held there while the step pushes it outwards (an active set).
When the seed does not reach the start points, a few deterministic mid-range seeds are tried.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import InverseKinematicsError
from ..model.robot import Robot
from ..motion.tasks import EndEffectorTask
from .planner import task_frame_id

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_TWO_PI = 2.0 * np.pi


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


@dataclass(frozen=True)
class JointBox:
    """Position limits of the joints, one entry per DOF (model order).

    Attributes:
        names: Joint names.
        lower: Lower limits [rad] or [m]; ``-inf`` where there is none.
        upper: Upper limits [rad] or [m]; ``inf`` where there is none.
        revolute: Whether the joint turns (a value and the value ± 2π are the same pose).
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    revolute: np.ndarray

    @property
    def bounded(self) -> np.ndarray:
        """Joints with finite limits."""
        return np.isfinite(self.lower) & np.isfinite(self.upper)

    def wrapped(self, values: np.ndarray) -> np.ndarray:
        """``values`` with revolute joints outside their limits turned back inside by 2π.

        Each such joint moves by the multiple of 2π (smallest in size) that puts it inside,
        where one does; the other values are unchanged [rad, m].
        """
        out = np.array(values, dtype=float)
        outside = self.revolute & self.bounded & ((out < self.lower) | (out > self.upper))
        for k in np.flatnonzero(outside):
            lo, hi, v = self.lower[k], self.upper[k], out[k]
            turns = np.arange(np.ceil((lo - v) / _TWO_PI), np.floor((hi - v) / _TWO_PI) + 1)
            if turns.size:
                out[k] = v + _TWO_PI * turns[np.argmin(np.abs(turns))]
        return out

    def projected(self, values: np.ndarray) -> np.ndarray:
        """``values`` moved inside the limits [rad, m].

        Revolute joints are wrapped by 2π where that lands inside (the same pose); the rest
        are clamped to the nearest limit.
        """
        return np.clip(self.wrapped(values), self.lower, self.upper)

    def outside(self, values: np.ndarray) -> np.ndarray:
        """Mask of the joints whose ``values`` are outside their limits."""
        return (values < self.lower) | (values > self.upper)


def joint_box(robot: Robot) -> JointBox:
    """The position limits of the robot's joints, one entry per DOF (model order)."""
    model = robot.model
    lower, upper, revolute = [], [], []
    for jid in range(2, model.njoints):
        joint = model.joints[jid]
        lo = hi = np.nan
        if joint.nq == 1:  # revolute or prismatic; nq == 2 is an unbounded revolute
            lo = float(model.lowerPositionLimit[joint.idx_q])
            hi = float(model.upperPositionLimit[joint.idx_q])
        if not (np.isfinite(lo) and np.isfinite(hi) and np.isfinite(hi - lo) and lo <= hi):
            lo, hi = -np.inf, np.inf  # no usable limits (Pinocchio's default is ±DBL_MAX)
        lower.append(lo)
        upper.append(hi)
        revolute.append(joint.shortname().startswith("JointModelR"))
    return JointBox(tuple(robot.joint_names), np.array(lower), np.array(upper),
                    np.array(revolute, dtype=bool))


@dataclass
class _Attempt:
    """One Levenberg-Marquardt solve from one seed."""

    q: np.ndarray
    joints: np.ndarray
    residual: float
    errors: list[np.ndarray]
    converged: bool


def _rows(errs: Sequence[np.ndarray], tasks: Sequence[EndEffectorTask]) -> np.ndarray:
    return np.concatenate([e[list(task.rows)] for e, task in zip(errs, tasks)])


def _solve_from(robot: Robot, tasks: Sequence[EndEffectorTask], fids: Sequence[int],
                q_base: np.ndarray, seed: np.ndarray, box: JointBox | None, tol: float,
                max_iter: int) -> _Attempt:
    """Levenberg-Marquardt from ``seed`` [rad, m], inside ``box`` unless it is ``None``."""
    model, data = robot.model, robot.data
    theta = box.projected(seed) if box is not None else np.array(seed, dtype=float)
    q = np.asarray(q_base, dtype=float).copy()
    robot.set_joints(q, theta)
    mu = 1e-3
    errs = task_errors(robot, tasks, q)
    err = _rows(errs, tasks)
    eye = np.eye(robot.nj)
    for _ in range(max_iter):
        err_norm = float(np.linalg.norm(err))
        if err_norm < tol:
            return _Attempt(q, theta, err_norm, errs, True)
        pin.computeJointJacobians(model, data, q)
        jac = np.vstack([
            pin.getFrameJacobian(model, data, fid, _LWA)[list(task.rows), 6:]
            for fid, task in zip(fids, tasks)
        ])
        free = np.ones(robot.nj, dtype=bool)
        while True:  # active set: drop the joints held at a limit the step pushes beyond
            if free.all():  # the whole Jacobian as it is: the same bits as without limits
                step = np.linalg.solve(jac.T @ jac + mu * eye, jac.T @ err)
            else:
                step = np.zeros(robot.nj)
                jf = jac[:, free]
                step[free] = np.linalg.solve(jf.T @ jf + mu * eye[np.ix_(free, free)],
                                             jf.T @ err)
            if box is None:
                break
            pushed = free & (((theta <= box.lower) & (step < 0.0))
                             | ((theta >= box.upper) & (step > 0.0)))
            pushed &= box.outside(box.wrapped(theta + step))  # a 2π turn does not help
            if not pushed.any():
                break
            free &= ~pushed
            if not free.any():
                break
        theta_new = theta + step if box is None else box.projected(theta + step)
        q_new = q.copy()
        robot.set_joints(q_new, theta_new)
        errs_new = task_errors(robot, tasks, q_new)
        err_new = _rows(errs_new, tasks)
        if np.linalg.norm(err_new) < err_norm:
            theta, q, errs, err, mu = theta_new, q_new, errs_new, err_new, max(mu / 3.0, 1e-12)
        else:
            mu *= 4.0
    err_norm = float(np.linalg.norm(err))
    return _Attempt(q, theta, err_norm, errs, err_norm < tol)


def ik_seeds(box: JointBox, seed: Sequence[float] | None) -> list[np.ndarray]:
    """The seeds tried in turn [rad, m]: ``seed`` (zeros if ``None``), then mid-range ones.

    The mid-range seeds are the middle of each joint's range, then the middle ± a quarter of
    the range (all joints the same way, then alternating); joints without finite limits use
    0 and ± π/2. Repeated seeds are dropped.
    """
    first = np.zeros(len(box.names)) if seed is None else np.asarray(seed, dtype=float)
    bounded = box.bounded
    mid = np.where(bounded, 0.5 * (box.lower + box.upper), 0.0)
    quarter = np.where(bounded, 0.25 * (box.upper - box.lower), 0.5 * np.pi)
    alternate = np.where(np.arange(len(mid)) % 2 == 0, 1.0, -1.0) * quarter
    out: list[np.ndarray] = []
    for candidate in (first, mid, mid + quarter, mid - quarter, mid + alternate, mid - alternate):
        if not any(np.array_equal(candidate, s) for s in out):
            out.append(candidate)
    return out


def solve_ik(
    robot: Robot,
    tasks: Sequence[EndEffectorTask],
    q_base: np.ndarray,
    seed: Sequence[float] | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
    limits: bool = True,
) -> np.ndarray:
    """Configuration with the base of ``q_base`` and the tasks at their start points.

    The seed is tried first and, when it reaches the start points, chooses the branch;
    otherwise the seeds of :func:`ik_seeds` are tried in turn and the first that reaches
    them is kept.

    Args:
        robot: The robot.
        tasks: Tasks; only their tracked axes at ``t = 0`` are solved for.
        q_base: Configuration whose base pose is kept (its joints are ignored).
        seed: Initial joint values (one per DOF) [rad] or [m]; chooses the branch. With
            ``limits``, a value outside its limits is first wrapped by 2π or clamped.
        tol: Accepted residual norm [m, rad].
        max_iter: Iteration limit per seed.
        limits: Keep every joint inside its URDF position limits (revolute joints wrapped
            by multiples of 2π where that lands inside, the rest clamped).

    Raises:
        InverseKinematicsError: If no seed reaches the start points (inside the limits):
            names the end-effector furthest off in the best attempt, its miss [m] and the
            joints held at a limit there.
    """
    fids = [task_frame_id(robot, task) for task in tasks]  # may add frames (new data)
    box = joint_box(robot)
    seeds = ik_seeds(box, seed)
    best: _Attempt | None = None
    for start in seeds:
        attempt = _solve_from(robot, tasks, fids, q_base, start, box if limits else None,
                              tol, max_iter)
        if attempt.converged:
            return attempt.q
        if best is None or attempt.residual < best.residual:
            best = attempt
    assert best is not None
    raise InverseKinematicsError(_unreachable(tasks, best, box if limits else None,
                                              len(seeds), max_iter))


def _unreachable(tasks: Sequence[EndEffectorTask], best: _Attempt, box: JointBox | None,
                 n_seeds: int, max_iter: int) -> str:
    """The one-line message of a start no seed reaches."""
    def miss(pair: tuple[EndEffectorTask, np.ndarray]) -> float:
        return float(np.linalg.norm(pair[1][list(pair[0].rows)]))

    task, e = max(zip(tasks, best.errors), key=miss)
    start = task.trajectory.start_position()
    lin = [r for r in task.rows if r < 3]
    ang = [r for r in task.rows if r >= 3]
    parts = []
    if lin:
        parts.append(f"{np.linalg.norm(e[lin]):.3g} m")
    if ang:
        parts.append(f"{np.linalg.norm(e[ang]):.3g} rad")
    text = (f"unreachable start: end-effector '{task.frame}' cannot reach "
            f"({start[0]:.4g}, {start[1]:.4g}, {start[2]:.4g}) m from the initial satellite "
            f"pose; closest miss {' and '.join(parts)} (best of {n_seeds} seed"
            f"{'s' if n_seeds > 1 else ''}, {max_iter} iterations each)")
    if box is not None:
        held = []
        for k, value in enumerate(best.joints):
            for side, limit in (("lower", box.lower[k]), ("upper", box.upper[k])):
                if np.isfinite(limit) and abs(value - limit) <= 1e-9 * max(1.0, abs(limit)):
                    held.append(f"joint '{box.names[k]}' = {value:.6g} at its {side} limit "
                                f"{limit:.6g}")
        text += "; " + (", ".join(held) if held else "no joint at a limit")
    return text + "; set [initial] ik_seed or joints"
