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

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

from .errors import NonFiniteError, ScenarioError, SingularityError
from .lie import rkmk4_step
from .loads import LoadSet
from .momentum import about_com, momentum_matrix
from .robot import Robot
from .tasks import EndEffectorTask

MomentumMode = Literal["considered", "ignored"]
MOMENTUM_MODES = ("considered", "ignored")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Largest number of samples of a plan (memory: about 1 kB per sample for a small robot).
MAX_SAMPLES = 5_000_000
_DRIFT_EVERY = 10  # samples between two checks of the plan against its references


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
        max_drift: Largest distance [m] / angle [rad] accepted between a tracked axis of
            a planned end-effector and its reference before the plan stops with
            :class:`SingularityError`. The sampled condition number alone misses a task
            that crosses a singularity between two samples (e.g. leaves the workspace):
            the integration then steps past it and no longer follows the task.
        damping: Largest damping [same units as the singular values] for non-square
            systems; applied only to singular values below ``damping_threshold``.
        damping_threshold: Singular value below which damping starts.
        source: Where the tasks come from (a scenario file), for error messages.

    Raises:
        ScenarioError: On an unknown momentum mode or no tasks.
        FrameNotFound: On an unknown task frame.
    """

    def __init__(
        self,
        robot: Robot,
        tasks: Sequence[EndEffectorTask],
        loads: LoadSet | None = None,
        momentum: MomentumMode | str = "considered",
        max_condition: float = 1e6,
        max_drift: float = 1e-4,
        damping: float = 1e-3,
        damping_threshold: float = 1e-2,
        source: str = "",
    ) -> None:
        if momentum not in MOMENTUM_MODES:
            raise ScenarioError(
                f"momentum mode '{momentum}' unknown; valid: {', '.join(MOMENTUM_MODES)}"
            )
        if not tasks:
            raise ScenarioError("at least one end-effector task is needed")
        if not (max_condition > 1):
            raise ScenarioError(f"max_condition must be > 1, got {max_condition}")
        if not (max_drift > 0 and np.isfinite(max_drift)):
            raise ScenarioError(f"max_drift must be a finite number > 0, got {max_drift}")
        self.robot = robot
        self.tasks = list(tasks)
        self.loads = loads if loads is not None else LoadSet(robot, ())
        self.mode = momentum
        self.max_condition = float(max_condition)
        self.max_drift = float(max_drift)
        self._largest_condition = 0.0
        self.damping = float(damping)
        self.damping_threshold = float(damping_threshold)
        if any(task.frame is None for task in self.tasks):
            raise ScenarioError("every task needs a frame (see spacerobot.tasks.resolve_tasks)")
        self.frame_names: list[str] = [str(task.frame) for task in self.tasks]
        self.frame_ids = [
            task_frame_id(robot, task, f"{source}: tasks[{i}].frame" if source else None)
            for i, task in enumerate(self.tasks)
        ]
        self.rows = [np.array(task.rows) for task in self.tasks]
        self.m = sum(len(r) for r in self.rows)
        self.square = self.m == robot.nj
        # slices of each task in the stacked rows
        bounds = np.cumsum([0] + [len(r) for r in self.rows])
        self.task_slices = [slice(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]
        self._stacked_slices = [slice(sl.start + 6, sl.stop + 6) for sl in self.task_slices]
        # contiguous row selections become slices (no fancy-indexing copy)
        self._row_index = [
            slice(int(r[0]), int(r[-1]) + 1) if np.all(np.diff(r) == 1) else r for r in self.rows
        ]
        self._stacked = np.empty((6 + self.m, robot.nv))
        self._rhs = np.empty(6 + self.m)
        self._zero_nv = np.zeros(robot.nv)
        self._now = float("nan")  # time of the stage being evaluated, for error messages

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

        The momentum rows may be taken about any point, as long as ``a_o`` and ``h`` agree
        (the planner itself uses the centroidal map and the momentum at the CoM).

        Args:
            a_o: Momentum map (6, nv).
            jac: Task Jacobian (m, nv).
            h: Momentum right-hand side (6,).
            xdot: Task right-hand side (m,).
            t: Time [s]; when given, the conditioning is checked and reported at it.

        Raises:
            SingularityError: If ``t`` is given and the generalized Jacobian is too badly
                conditioned, or if the square system is exactly singular.
        """
        if self.square and t is None:  # one LAPACK call on the stacked system
            _, _, v, info = lapack.dgesv(np.vstack([a_o, jac]), np.concatenate([h, xdot]))
            if info == 0:
                return v
            t = self._now  # exactly singular: report it through the checked path
        base_h, base_m, gjm = _eliminate_base(a_o, jac, h, t)
        rhs = xdot - jac[:, :6] @ base_h
        u, s, vt, _ = lapack.dgesdd(gjm, full_matrices=0)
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

    def velocity(self, q: np.ndarray, h: np.ndarray, xdot: np.ndarray,
                 t: float | None = None) -> np.ndarray:
        """Planned velocity ``v`` at ``q`` for momentum ``h`` and task rates ``xdot``.

        ``h`` is about the world origin; the conditioning is checked when the time ``t``
        [s] is given.

        Side effect: ``robot.data`` holds the forward kinematics of ``q``.
        """
        model, data = self.robot.model, self.robot.data
        stacked = self._stacked
        stacked[:6] = pin.computeCentroidalMap(model, data, q)
        pin.computeJointJacobians(model, data)
        for fid, rows, sl in zip(self.frame_ids, self._row_index, self._stacked_slices):
            stacked[sl] = pin.getFrameJacobian(model, data, fid, _LWA)[rows]
        rhs = self._rhs
        rhs[:6] = about_com(h, data.com[0])  # the centroidal map's rows need [P; L_G]
        rhs[6:] = xdot
        if not self.square:
            return self.solve(stacked[:6], stacked[6:], rhs[:6], xdot, t)
        if t is not None:
            self._check_square(stacked, t)
        _, _, v, info = lapack.dgesv(stacked, rhs)
        if info != 0:  # exactly singular: let the checked path report it
            return self.solve(stacked[:6], stacked[6:], rhs[:6], xdot,
                              t if t is not None else self._now)
        return v

    def _check_square(self, stacked: np.ndarray, t: float) -> None:
        """Condition of the generalized Jacobian ``J_m − J_b A_b⁻¹ A_m`` (square case)."""
        gjm = _eliminate_base(stacked[:6], stacked[6:], None, t)[2]
        sv = lapack.dgesdd(gjm, compute_uv=0)[1]
        if sv[-1] > 0:
            self._largest_condition = max(self._largest_condition, float(sv[0] / sv[-1]))
        if not (sv[-1] * self.max_condition >= sv[0]):  # also catches NaN
            self._check_condition(gjm, sv, t)

    def _check_condition(self, gjm: np.ndarray, s: np.ndarray, t: float) -> None:
        cond = s[0] / s[-1] if s[-1] > 0 else np.inf
        if not (np.isfinite(s[0]) and np.isfinite(s[-1])):
            raise NonFiniteError(f"non-finite generalized Jacobian at t = {t:.4f} s")
        self._largest_condition = max(self._largest_condition, cond)
        if cond <= self.max_condition:
            return
        worst, worst_cond = self.frame_names[0], -1.0
        for name, sl in zip(self.frame_names, self.task_slices):
            sv = np.linalg.svd(gjm[sl], compute_uv=False)
            c = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
            if c > worst_cond:
                worst, worst_cond = name, c
        arm = self.robot.arm_of_frame(worst)
        raise SingularityError(t, cond, worst, arm, self.max_condition)

    def _drift(self, refs: list, j: int) -> tuple[float, str]:
        """Largest deviation of a tracked axis from its reference at fine index ``j``.

        ``robot.data`` must hold the forward kinematics of the configuration. Returns the
        deviation [m or rad] (NaN propagates) and the end-effector frame name.
        """
        model, data = self.robot.model, self.robot.data
        worst, worst_name = -1.0, self.frame_names[0]
        for task, name, ref, fid, rows in zip(self.tasks, self.frame_names, refs,
                                              self.frame_ids, self.rows):
            frame = pin.updateFramePlacement(model, data, fid)
            err = ref.position[j] - frame.translation
            check = rows[rows < 3]
            if task.tracks_full_orientation:  # a part of ω does not integrate to an angle
                err = np.concatenate([err, pin.log3(ref.rotation[j] @ frame.rotation.T)])
                check = rows
            if check.size == 0:
                continue
            drift = float(np.abs(err[check]).max())
            if not drift <= worst:  # NaN wins
                worst, worst_name = drift, name
        return worst, worst_name

    def _check_drift(self, refs: list, qs: np.ndarray, t: np.ndarray, k: int,
                     last_ok: int, dt: float) -> None:
        """Raise at the first sample after ``last_ok`` (up to ``k``) that is off its reference.

        ``robot.data`` holds the kinematics of sample ``k`` on entry.
        """
        drift, name = self._drift(refs, 2 * k)
        if drift <= self.max_drift:
            return
        model, data = self.robot.model, self.robot.data
        for i in range(max(last_ok + 1, 0), k):  # find the first bad sample
            pin.forwardKinematics(model, data, qs[i])
            drift_i, name_i = self._drift(refs, 2 * i)
            if not drift_i <= self.max_drift:
                k, drift, name = i, drift_i, name_i
                break
        raise SingularityError(t[k], self._largest_condition, name,
                               self.robot.arm_of_frame(name), self.max_drift,
                               drift=drift, dt=dt)

    # -- planning ----------------------------------------------------------------------------
    def plan(self, q0: np.ndarray, h0: Sequence[float], duration: float, dt: float,
             progress: Callable[[int], None] | None = None) -> Plan:
        """Plan the motion from ``q0`` with initial momentum ``h0``.

        Args:
            q0: Initial configuration (the end-effectors at their start points).
            h0: Initial momentum ``[P; L]`` about the world origin [kg·m/s, kg·m²/s].
            duration: Length of the plan [s].
            dt: Output (and integration) step [s].
            progress: Called with the number of samples done, every few steps.

        Raises:
            SingularityError: Near a singular task.
            NonFiniteError: If the integration produces NaN or infinity.
        """
        n = grid_size(duration, dt)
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
        self._largest_condition = 0.0

        no_wrench = np.zeros(6)

        def rhs(qs_: np.ndarray, h_: np.ndarray, stage: int) -> tuple[np.ndarray, np.ndarray]:
            j = 2 * k + stage_index[stage]
            self._now = t_fine[j]
            v = self.velocity(qs_, h_, xdot[j], t_fine[j] if stage == 0 else None)
            w = self.loads.wrench_origin(data, t_fine[j]) if consider else no_wrench
            return v, w

        acc = np.empty((n, nv))
        for k in range(n):
            first = rhs(q, h, 0)
            qs[k], vs[k], hs[k] = q, first[0], h
            if k % _DRIFT_EVERY == 0 or k == n - 1:  # robot.data holds the kinematics of q
                self._check_drift(refs, qs, t, k, k - _DRIFT_EVERY, dt)
            ws[k] = first[1] if consider else self.loads.wrench_origin(data, t[k])
            if k % 100 == 99 or k == n - 1:
                _check_finite(t, vs, k, "plan")
            if self.square:  # self._stacked still holds the system at (q_k, t_k)
                acc[k] = self._acceleration(q, first[0], first[1], xddot[2 * k])
            if progress is not None and (k % 50 == 49 or k == n - 1):
                progress(k + 1)
            if k + 1 < n:
                q, h = rkmk4_step(model, q, h, dt, rhs, first)
        if not self.square:
            # minimum-norm / damped solutions: differentiate v (second order)
            acc = np.gradient(vs, dt, axis=0, edge_order=2 if n > 2 else 1)
        return Plan(t=t, q=qs, v=vs, a=acc, momentum=hs, wrench=ws, mode=self.mode)

    def _acceleration(
        self, q: np.ndarray, v: np.ndarray, rate: np.ndarray, xddot: np.ndarray
    ) -> np.ndarray:
        """Analytic ``a = dv/dt`` of a square system.

        From the time derivative of the stacked equations:
        ``[A_g; J] a = [dh_G/dt − dA_g/dt·v; ẍ − J̇v]``.

        ``self._stacked`` must hold ``[A_g; J]`` at ``q``; ``rate`` is ``dh_O/dt`` (the
        external wrench about the origin, or zero when the momentum is ignored).
        """
        model, data = self.robot.model, self.robot.data
        pin.forwardKinematics(model, data, q, v, self._zero_nv)
        rhs = self._rhs
        for fid, rows, sl in zip(self.frame_ids, self._row_index, self._stacked_slices):
            rhs[sl] = pin.getFrameClassicalAcceleration(model, data, fid, _LWA).vector[rows]
        rhs[6:] = xddot - rhs[6:]
        pin.computeCentroidalMapTimeVariation(model, data, q, v)
        # dh_G/dt = [F; M_O - c x F] (c' is parallel to P), minus the dA_g/dt v part
        rhs[:6] = about_com(rate, data.com[0]) - data.dAg @ v
        _, _, acc, info = lapack.dgesv(self._stacked, rhs)
        if info != 0:
            raise NonFiniteError("singular stacked system while differentiating the plan")
        return acc


def task_frame_id(robot: Robot, task: EndEffectorTask, where: str | None = None) -> int:
    """Frame index tracked by ``task``: its frame, or a frame added at its offset.

    ``where`` names the task in the error for an unknown frame.
    """
    if task.frame is None:
        raise ScenarioError("task without frame: resolve it first (spacerobot.tasks.resolve_tasks)")
    fid = robot.frame_id(task.frame, where=where or f"task '{task.frame}'")
    if not any(task.offset):
        return fid
    name = f"{task.frame}+offset({task.offset[0]!r},{task.offset[1]!r},{task.offset[2]!r})"
    if robot.model.existFrame(name):
        return robot.model.getFrameId(name)
    return robot.add_point_frame(name, task.frame, task.offset)


def _eliminate_base(
    a: np.ndarray, jac: np.ndarray, h: np.ndarray | None, t: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eliminate the base velocity from the momentum rows (eq. 29).

    Returns ``(A_b⁻¹ h, A_b⁻¹ A_m, J* = J_m − J_b A_b⁻¹ A_m)``; the first is empty when
    ``h`` is ``None``.
    """
    rhs = a[:, 6:] if h is None else np.column_stack([h, a[:, 6:]])
    _, _, sol, info = lapack.dgesv(a[:, :6], rhs)
    if info != 0:
        when = f" at t = {t:.4f} s" if t is not None else ""
        raise NonFiniteError(f"momentum matrix of the base is singular{when} (zero mass?)")
    base_h, base_m = (np.empty(0), sol) if h is None else (sol[:, 0], sol[:, 1:])
    return base_h, base_m, jac[:, 6:] - jac[:, :6] @ base_m


def _check_finite(t: np.ndarray, values: np.ndarray, k: int, what: str) -> None:
    """Raise at the first non-finite sample among ``values[: k + 1]``."""
    block = values[max(0, k - 99): k + 1]
    if np.isfinite(block).all():
        return
    bad = max(0, k - 99) + int(np.argmin(np.isfinite(block).all(axis=1)))
    raise NonFiniteError(f"non-finite state in the {what} at t = {t[bad]:.4f} s (step {bad})")


def grid_size(duration: float, dt: float) -> int:
    """Number of samples of a plan of ``duration`` [s] with step ``dt`` [s] (both ends).

    Raises:
        ScenarioError: If either is not a finite number > 0, or dt does not divide duration.
    """
    if not (np.isfinite(dt) and dt > 0):
        raise ScenarioError(f"dt must be a finite number > 0, got {dt}")
    if not (np.isfinite(duration) and duration > 0):
        raise ScenarioError(f"duration must be a finite number > 0, got {duration}")
    steps = duration / dt
    if steps + 1 > MAX_SAMPLES:
        raise ScenarioError(
            f"duration {duration} s with dt = {dt} s makes {steps + 1:.3g} samples; "
            f"at most {MAX_SAMPLES:,} are allowed (choose a larger dt)"
        )
    if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
        raise ScenarioError(f"duration {duration} s is not a whole number of steps dt = {dt} s")
    return int(round(steps)) + 1
