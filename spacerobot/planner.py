"""The motion planner: joint rates from end-effector velocities with nonconserved momentum.

At every instant the planner solves the paper's equations (25)-(33) in their general,
stacked form for any number of end-effector tasks::

    [ A_b  A_m ] [ v_b ]   [ h(t)     ]        h(t) = h0 + ∫ W_O dt   (momentum "considered")
    [ J_b  J_m ] [ θ̇   ] = [ ẋ_des(t) ]        h(t) = h0              (momentum "ignored")

``A = [A_b A_m]`` is the momentum map about the world origin (eqs. 26-28), ``J`` the
stacked task rows of the end-effector Jacobians (eq. 18). The momentum block is
eliminated exactly, ``v_b = A_b⁻¹ (h − A_m θ̇)`` (eq. 29), leaving the generalized
Jacobian ``J* = J_m − J_b A_b⁻¹ A_m`` (eqs. 30-31) for the joint rates; for two arms this
elimination is eqs. (32)-(33). A square ``J*`` is solved exactly; a non-square one by
least squares, damped near singular values (the momentum rows stay exact, so the base
residual stays zero). The configuration and the momentum are integrated together with
RKMK4 on the manifold. Accelerations are the analytic time derivative of ``v`` for
square systems, and second-order differences of ``v`` otherwise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin

from .errors import NonFiniteError, ScenarioError, SingularityError
from .lie import rkmk4_step
from .loads import LoadSet
from .momentum import momentum_bias, momentum_matrix
from .robot import Robot
from .tasks import EndEffectorTask

MomentumMode = Literal["considered", "ignored"]
MOMENTUM_MODES = ("considered", "ignored")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass
class Plan:
    """A planned motion sampled on a uniform grid.

    Attributes:
        t: Times (N,) [s].
        q: Configurations (N, nq).
        v: Velocities (N, nv) (root twist in the LOCAL frame, then joint rates).
        a: Accelerations (N, nv), the time derivative of ``v``.
        momentum: Planned momentum ``[P; L]`` about the world origin (N, 6).
        wrench: External wrench about the world origin along the plan (N, 6) [N, N·m].
        mode: ``"considered"`` or ``"ignored"``.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    momentum: np.ndarray
    wrench: np.ndarray
    mode: str


class Planner:
    """Plans joint motions for end-effector tasks under external loads.

    Args:
        robot: The robot.
        tasks: End-effector tasks (frames, trajectories, tracked axes).
        loads: External loads (world frame).
        momentum: ``"considered"`` (the paper's Case 2) or ``"ignored"`` (Case 1: momentum
            assumed to stay at its initial value).
        max_condition: Largest condition number of the generalized Jacobian accepted
            before the plan stops with :class:`SingularityError`.
        damping: Largest damping [same units as the singular values] for non-square
            systems; applied only to singular values below ``damping_threshold``.
        damping_threshold: Singular value below which damping starts.

    Raises:
        ScenarioError: On an unknown momentum mode or no tasks.
        FrameNotFound: On an unknown task frame.
    """

    def __init__(
        self,
        robot: Robot,
        tasks: Sequence[EndEffectorTask],
        loads: LoadSet | None = None,
        momentum: MomentumMode = "considered",
        max_condition: float = 1e6,
        damping: float = 1e-3,
        damping_threshold: float = 1e-2,
    ) -> None:
        if momentum not in MOMENTUM_MODES:
            raise ScenarioError(
                f"momentum mode '{momentum}' unknown; valid: {', '.join(MOMENTUM_MODES)}"
            )
        if not tasks:
            raise ScenarioError("at least one end-effector task is needed")
        if not (max_condition > 1):
            raise ScenarioError(f"max_condition must be > 1, got {max_condition}")
        self.robot = robot
        self.tasks = list(tasks)
        self.loads = loads if loads is not None else LoadSet(robot, ())
        self.mode = momentum
        self.max_condition = float(max_condition)
        self.damping = float(damping)
        self.damping_threshold = float(damping_threshold)
        self.frame_ids = [task_frame_id(robot, task) for task in self.tasks]
        self.rows = [np.array(task.rows) for task in self.tasks]
        self.m = sum(len(r) for r in self.rows)
        self.square = self.m == robot.nj
        # slices of each task in the stacked rows
        bounds = np.cumsum([0] + [len(r) for r in self.rows])
        self.task_slices = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]

    # -- kinematics at one configuration -----------------------------------------------------
    def matrices(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Momentum map ``A_O`` (6, nv) and stacked task Jacobian ``J`` (m, nv) at ``q``.

        Side effect: ``robot.data`` holds the forward kinematics and joint Jacobians of ``q``.
        """
        model, data = self.robot.model, self.robot.data
        a_o = momentum_matrix(model, data, q)
        pin.computeJointJacobians(model, data)
        jac = np.empty((self.m, model.nv))
        for fid, rows, sl in zip(self.frame_ids, self.rows, self.task_slices):
            jac[sl] = pin.getFrameJacobian(model, data, fid, _LWA)[rows]
        return a_o, jac

    def solve(
        self, a_o: np.ndarray, jac: np.ndarray, h: np.ndarray, xdot: np.ndarray,
        t: float | None = None,
    ) -> np.ndarray:
        """Solve the stacked system for ``v`` (see module docstring).

        Args:
            a_o: Momentum map (6, nv).
            jac: Task Jacobian (m, nv).
            h: Momentum right-hand side (6,).
            xdot: Task right-hand side (m,).
            t: Time [s]; when given, the conditioning is checked and reported at it.

        Raises:
            SingularityError: If ``t`` is given and the generalized Jacobian is too badly
                conditioned.
        """
        if self.square and t is None:  # one LAPACK call on the stacked system
            return np.linalg.solve(np.vstack([a_o, jac]), np.concatenate([h, xdot]))
        a_b = a_o[:, :6]
        sol = np.linalg.solve(a_b, np.column_stack([h, a_o[:, 6:]]))
        base_h, base_m = sol[:, 0], sol[:, 1:]
        gjm = jac[:, 6:] - jac[:, :6] @ base_m
        rhs = xdot - jac[:, :6] @ base_h
        if True:
            u, s, vt = np.linalg.svd(gjm, full_matrices=False)
            if t is not None:
                self._check_condition(gjm, s, t)
            if self.square:
                inv = 1.0 / s
            else:
                smin = s[-1]
                lam2 = 0.0
                if smin < self.damping_threshold:
                    lam2 = self.damping**2 * (1.0 - (smin / self.damping_threshold) ** 2)
                inv = s / (s * s + lam2)
            thetad = vt.T @ (inv * (u.T @ rhs))
        v = np.empty(a_o.shape[1])
        v[6:] = thetad
        v[:6] = base_h - base_m @ thetad
        return v

    def _check_condition(self, gjm: np.ndarray, s: np.ndarray, t: float) -> None:
        cond = s[0] / s[-1] if s[-1] > 0 else np.inf
        if not np.isfinite(s).all():
            raise NonFiniteError(f"non-finite generalized Jacobian at t = {t:.4f} s")
        if cond <= self.max_condition:
            return
        worst, worst_cond = self.tasks[0].frame, -1.0
        for task, sl in zip(self.tasks, self.task_slices):
            sv = np.linalg.svd(gjm[sl], compute_uv=False)
            c = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
            if c > worst_cond:
                worst, worst_cond = task.frame, c
        arm = self.robot.arm_of_frame(worst)
        raise SingularityError(t, cond, worst, arm, self.max_condition)

    # -- planning ----------------------------------------------------------------------------
    def plan(self, q0: np.ndarray, h0: Sequence[float], duration: float, dt: float) -> Plan:
        """Plan the motion from ``q0`` with initial momentum ``h0``.

        Args:
            q0: Initial configuration (the end-effectors at their start points).
            h0: Initial momentum ``[P; L]`` about the world origin [kg·m/s, kg·m²/s].
            duration: Length of the plan [s].
            dt: Output (and integration) step [s].

        Raises:
            SingularityError: Near a singular task.
            NonFiniteError: If the integration produces NaN or infinity.
        """
        n = _grid_size(duration, dt)
        t = np.arange(n) * dt
        # references at the samples and the midpoints (index 2k and 2k+1)
        t_fine = np.arange(2 * n - 1) * (0.5 * dt)
        refs = [task.trajectory.sample(t_fine) for task in self.tasks]
        xdot = np.hstack([ref.twist()[:, rows] for ref, rows in zip(refs, self.rows)])
        xddot = np.hstack([ref.twist_rate()[:, rows] for ref, rows in zip(refs, self.rows)])

        model, data = self.robot.model, self.robot.data
        nv = model.nv
        qs = np.empty((n, model.nq))
        vs = np.empty((n, nv))
        hs = np.empty((n, 6))
        ws = np.empty((n, 6))
        consider = self.mode == "considered"
        h = np.asarray(h0, dtype=float).copy()
        q = np.asarray(q0, dtype=float).copy()
        k = 0
        stage_index = (0, 1, 1, 2)

        def rhs(qs_: np.ndarray, h_: np.ndarray, stage: int) -> tuple[np.ndarray, np.ndarray]:
            a_o, jac = self.matrices(qs_)
            j = 2 * k + stage_index[stage]
            w = self.loads.wrench_origin(data, t_fine[j]) if consider else np.zeros(6)
            check = t_fine[j] if stage == 0 else None
            return self.solve(a_o, jac, h_, xdot[j], check), w

        for k in range(n):
            first = rhs(q, h, 0)
            qs[k], vs[k], hs[k] = q, first[0], h
            ws[k] = first[1] if consider else self.loads.wrench_origin(data, t[k])
            if not (np.isfinite(first[0]).all() and np.isfinite(q).all()):
                raise NonFiniteError(f"non-finite state in the plan at t = {t[k]:.4f} s")
            if k + 1 < n:
                q, h = rkmk4_step(model, q, h, dt, rhs, first)
        acc = self._accelerations(t, qs, vs, ws, xddot[::2], dt)
        return Plan(t=t, q=qs, v=vs, a=acc, momentum=hs, wrench=ws, mode=self.mode)

    def _accelerations(
        self, t: np.ndarray, qs: np.ndarray, vs: np.ndarray, ws: np.ndarray,
        xddot: np.ndarray, dt: float,
    ) -> np.ndarray:
        """``a = dv/dt``: analytic for square systems, 2nd-order differences otherwise."""
        if not self.square:
            return np.gradient(vs, dt, axis=0, edge_order=2)
        model, data = self.robot.model, self.robot.data
        zero = np.zeros(model.nv)
        acc = np.empty_like(vs)
        for k in range(len(t)):
            q, v = qs[k], vs[k]
            bias_h = momentum_bias(model, data, q, v)
            rate = ws[k] if self.mode == "considered" else np.zeros(6)
            pin.forwardKinematics(model, data, q, v, zero)
            jdot_v = np.hstack([
                pin.getFrameClassicalAcceleration(model, data, fid, _LWA).vector[rows]
                for fid, rows in zip(self.frame_ids, self.rows)
            ])
            a_o, jac = self.matrices(q)
            acc[k] = self.solve(a_o, jac, rate - bias_h, xddot[k] - jdot_v)
        return acc


def task_frame_id(robot: Robot, task: EndEffectorTask) -> int:
    """Frame index tracked by ``task``: its frame, or a frame added at its offset."""
    fid = robot.frame_id(task.frame, where=f"task '{task.frame}'")
    if not any(task.offset):
        return fid
    name = f"{task.frame}+offset({task.offset[0]:g},{task.offset[1]:g},{task.offset[2]:g})"
    if robot.model.existFrame(name):
        return robot.model.getFrameId(name)
    return robot.add_point_frame(name, task.frame, task.offset)


def _grid_size(duration: float, dt: float) -> int:
    if not (np.isfinite(dt) and dt > 0):
        raise ScenarioError(f"dt must be a finite number > 0, got {dt}")
    if not (np.isfinite(duration) and duration > 0):
        raise ScenarioError(f"duration must be a finite number > 0, got {duration}")
    steps = duration / dt
    if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
        raise ScenarioError(f"duration {duration} s is not a whole number of steps dt = {dt} s")
    return int(round(steps)) + 1
