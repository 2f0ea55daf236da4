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
residual stays zero), plus an optional secondary objective projected onto the null
space (:mod:`spacerobot.redundancy`). The configuration and the momentum are integrated
together with RKMK4 on the manifold. Accelerations are the analytic time derivative of ``v`` for
square systems, and second-order differences of ``v`` otherwise.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from .errors import (
    NonFiniteError,
    ScenarioError,
    SingularityError,
    StepSizeError,
)
from .loads import LoadSet
from .momentum import (
    about_com,
    about_com_rows,
    centroidal_map,
    centroidal_map_rate,
    locked_inertia,
    momentum_matrix,
)
from .redundancy import Posture, null_space_rate
from .robot import Robot
from .stepping import ErrorScale, Nodes, integrate
from .tasks import EndEffectorTask

MomentumMode = Literal["considered", "ignored"]
MOMENTUM_MODES = ("considered", "ignored")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Largest number of samples of a plan (memory: about 1 kB per sample for a small robot).
MAX_SAMPLES = 5_000_000


class _Lapack:
    """``scipy.linalg.lapack``, imported at the first call (``import spacerobot`` stays quick).

    The first attribute looked up rebinds the module global ``lapack`` to the real module,
    so the planner's loops then call LAPACK exactly as with a module-level import.
    """

    def __getattr__(self, name: str) -> object:
        global lapack
        from scipy.linalg import lapack as real

        lapack = real
        return getattr(real, name)


lapack: Any = _Lapack()


@dataclass
class Plan:
    """A planned motion sampled on a uniform grid.

    Attributes:
        t: Times (N,) [s].
        q: Configurations (N, nq).
        v: Velocities (N, nv) (root twist in the LOCAL frame, then joint rates).
        a: Accelerations (N, nv), the time derivative of ``v``.
        momentum: Planned momentum ``[P; L]`` about the world origin (N, 6).
        wrench: External wrench about the world origin along the plan (N, 6) [N, N·m]
            (``None`` without dense outputs).
        mode: ``"considered"`` or ``"ignored"``.
        nodes: The integration's own nodes (internal steps), or ``None``.
        node_a: Accelerations at the nodes (M, nv), or ``None``.
        ee_position: Positions of the task frames (N, tasks, 3) [m], or ``None``.
        reach: Distance [m] the plan's error control turned angles into end-effector
            errors with (see :meth:`Planner.error_scale`).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    momentum: np.ndarray
    wrench: np.ndarray | None
    mode: str
    nodes: Nodes | None = None
    node_a: np.ndarray | None = None
    ee_position: np.ndarray | None = None
    reach: float = 1.0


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
        redundancy: Secondary objective in the null space of a redundant task system
            (:class:`~spacerobot.redundancy.Posture`); ``None``: minimum-norm joint rates.

    Raises:
        ScenarioError: On an unknown momentum mode or no tasks, or an objective without
            redundancy (as many task rows as joints, or more).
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
        redundancy: Posture | None = None,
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
        self._dag_data = robot.model.createData()
        self._ref_cache: dict[float, tuple] = {}
        self._full_orientation = [task.tracks_full_orientation for task in self.tasks]
        self._linear_rows = [rows[rows < 3] for rows in self.rows]
        # references that do not move are sampled once
        self._static_refs = [task.trajectory.sample(np.zeros(1)) if task.trajectory.static
                             else None for task in self.tasks]
        self.redundancy = redundancy
        self._source = source
        self._posture: np.ndarray | None = None  # θ_rest of the plan being made
        self._wrap = np.zeros(robot.nj, dtype=bool)  # joints whose angle wraps (continuous)
        if redundancy is not None and self.m >= robot.nj:
            raise ScenarioError(
                f"{source + ': ' if source else ''}planner.posture: the tasks have {self.m} "
                f"rows for {robot.nj} joints; a null-space objective needs fewer rows"
            )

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
        t: float | None = None, secondary: np.ndarray | None = None,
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
            secondary: Joint rates ``z`` (nj,) whose null-space part is added to a
                non-square solution (see :mod:`spacerobot.redundancy`).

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
        if secondary is not None and not self.square:
            thetad += null_space_rate(vt, s, secondary)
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
        stacked[:6] = centroidal_map(model, data, q)
        pin.computeJointJacobians(model, data)
        for fid, rows, sl in zip(self.frame_ids, self._row_index, self._stacked_slices):
            stacked[sl] = pin.getFrameJacobian(model, data, fid, _LWA)[rows]
        rhs = self._rhs
        rhs[:6] = about_com(h, data.com[0])  # the centroidal map's rows need [P; L_G]
        rhs[6:] = xdot
        if not self.square:
            return self.solve(stacked[:6], stacked[6:], rhs[:6], xdot, t,
                              self._secondary(q))
        if t is not None:
            self._check_conditioning(stacked, t)
        _, _, v, info = lapack.dgesv(stacked, rhs)
        if info != 0:  # exactly singular: let the checked path report it
            return self.solve(stacked[:6], stacked[6:], rhs[:6], xdot,
                              t if t is not None else self._now)
        return v

    def _secondary(self, q: np.ndarray) -> np.ndarray | None:
        """Null-space objective ``z = k (θ_rest − θ)`` at ``q`` (None without objective)."""
        if self.redundancy is None or self._posture is None:
            return None
        diff = self._posture - self.robot.joints(q)
        diff[self._wrap] = np.remainder(diff[self._wrap] + np.pi, 2.0 * np.pi) - np.pi
        return self.redundancy.gain * diff

    def set_posture(self, q0: np.ndarray) -> None:
        """Fix ``θ_rest`` of the objective: its joints, or those of ``q0`` if it has none.

        :meth:`plan` calls it with its initial configuration.

        Raises:
            ScenarioError: If the posture does not have one value per joint.
        """
        if self.redundancy is None:
            return
        model = self.robot.model
        self._wrap = np.array([model.joints[j].nq == 2 for j in range(2, model.njoints)],
                              dtype=bool)
        rest = self.redundancy.joints
        if rest is not None and len(rest) != self.robot.nj:
            raise ScenarioError(
                f"{self._source + ': ' if self._source else ''}"
                f"planner.posture.joints: expected {self.robot.nj} numbers (one per joint: "
                f"{', '.join(self.robot.joint_names)}), got {len(rest)}"
            )
        self._posture = self.robot.joints(q0) if rest is None else np.array(rest, float)

    def _check_conditioning(self, stacked: np.ndarray, t: float) -> None:
        """Condition of the generalized Jacobian ``J_m − J_b A_b⁻¹ A_m`` of ``stacked``."""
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
        worst = self._worst_task(gjm)
        arm = self.robot.arm_of_frame(worst)
        raise SingularityError(t, cond, worst, arm, self.max_condition)

    def _drift(self, positions: list, rotations: list,
               data: pin.Data | None = None) -> tuple[float, str]:
        """Largest deviation of a tracked axis from its reference (one sample each).

        ``data`` (default ``robot.data``) must hold the forward kinematics of the
        configuration. Returns the deviation [m or rad] (NaN propagates) and the
        end-effector frame name.
        """
        model = self.robot.model
        data = self.robot.data if data is None else data
        worst, worst_name = -1.0, self.frame_names[0]
        for full, name, position, rotation, fid, rows, lin in zip(
                self._full_orientation, self.frame_names, positions, rotations, self.frame_ids,
                self.rows, self._linear_rows):
            frame = pin.updateFramePlacement(model, data, fid)
            err = position - frame.translation
            check = lin
            if full:  # a part of ω does not integrate to an angle
                err = np.concatenate([err, pin.log3(rotation @ frame.rotation.T)])
                check = rows
            if check.size == 0:
                continue
            drift = float(np.abs(err[check]).max())
            if not drift <= worst:  # NaN wins
                worst, worst_name = drift, name
        return worst, worst_name

    def _references(self, t: float) -> tuple[list, list, np.ndarray, np.ndarray]:
        """References of all tasks at one time.

        Returns positions (per task, (3,)), rotations (per task, (3, 3) or ``None``), the
        stacked task rates ``ẋ`` (m,) and their rates ``ẍ`` (m,).
        """
        cached = self._ref_cache.get(t)
        if cached is None:
            self._prefetch((t,))
            cached = self._ref_cache[t]
        return cached

    def _prefetch(self, times: Sequence[float]) -> None:
        """Sample every moving reference once at all ``times`` [s] (one call per task)."""
        times = [t for t in times if t not in self._ref_cache]
        if not times:
            return
        positions, rotations, xdot, xddot = self.sample_references(np.array(times))
        for j, t in enumerate(times):
            self._ref_cache[t] = ([p[j] for p in positions],
                                  [None if r is None else r[j] for r in rotations],
                                  xdot[j], xddot[j])

    def sample_references(self, times: np.ndarray) -> tuple[list, list, np.ndarray, np.ndarray]:
        """References of all tasks at many times (one call per moving task).

        Returns positions (per task, (n, 3)), rotations (per task, (n, 3, 3) or ``None``),
        the stacked task rates ``ẋ`` (n, m) and their rates ``ẍ`` (n, m).
        """
        n = len(times)
        xdot = np.empty((n, self.m))
        xddot = np.empty((n, self.m))
        positions, rotations = [], []
        for task, rows, sl, fixed in zip(self.tasks, self.rows, self.task_slices,
                                         self._static_refs):
            ref = fixed if fixed is not None else task.trajectory.sample(times)
            k = np.zeros(n, dtype=int) if fixed is not None else np.arange(n)
            xdot[:, sl] = ref.twist()[k][:, rows]
            xddot[:, sl] = ref.twist_rate()[k][:, rows]
            positions.append(ref.position[k])
            rotations.append(None if ref.rotation is None else ref.rotation[k])
        return positions, rotations, xdot, xddot

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where a reference or a load switches (nodes of the integration)."""
        times = set(self.loads.breakpoints())
        for task in self.tasks:
            times.update(task.trajectory.breakpoints())
        return tuple(sorted(times))

    def error_scale(self, q0: np.ndarray, duration: float) -> ErrorScale:
        """End-effector size [m] of the integration errors of ``(q, h)`` from ``q0``.

        Angles count times the reach (root to the farthest task point); a momentum error
        counts as the velocity error it causes (divided by the mass, or by the smallest
        principal inertia of the locked system) times the duration.
        """
        model, data = self.robot.model, self.robot.data
        pin.forwardKinematics(model, data, q0)
        root = data.oMi[1].translation
        reach = max(
            [float(np.linalg.norm(pin.updateFramePlacement(model, data, fid).translation - root))
             for fid in self.frame_ids] + [1e-3])
        locked = locked_inertia(model, data, q0)
        mass = locked.mass
        inertia = float(np.linalg.eigvalsh(locked.inertia).min())
        inertia = max(inertia, 1e-12 * mass)
        y_scale = np.array([duration / mass] * 3 + [duration * reach / inertia] * 3)
        return ErrorScale(reach=reach, y_scale=y_scale, duration=duration)

    # -- planning ----------------------------------------------------------------------------
    def plan(self, q0: np.ndarray, h0: Sequence[float], duration: float, dt: float,
             tol: float | None = None, max_step: float | None = None,
             progress: Callable[[int], None] | None = None, dense: bool = True) -> Plan:
        """Plan the motion from ``q0`` with initial momentum ``h0``.

        Args:
            q0: Initial configuration (the end-effectors at their start points).
            h0: Initial momentum ``[P; L]`` about the world origin [kg·m/s, kg·m²/s].
            duration: Length of the plan [s].
            dt: Output step [s] (the samples of the plan).
            tol: Target integration error at the end-effectors over the plan [m]; the
                internal steps adapt to it (see :mod:`spacerobot.stepping`). ``None``
                integrates with fixed steps of ``dt``.
            max_step: Largest internal step [s] (default: no limit but the duration).
            progress: Called with the number of samples done, every few steps.
            dense: Also the wrench, the task frames and ``v`` projected onto the momentum
                equation at every sample (``False``: ``wrench`` and ``ee_position`` are
                ``None``, ``v`` is the interpolated one).

        Raises:
            SingularityError: Near a singular task.
            NonFiniteError: If the integration produces NaN or infinity.
        """
        t = self.start(q0, duration, dt, tol, max_step)
        n = len(t)
        model, data = self.robot.model, self.robot.data
        consider = self.mode == "considered"
        no_wrench = np.zeros(6)
        if tol is None:  # fixed steps: all stage times are known, sample them at once
            fine = np.arange(2 * n - 1) * (0.5 * dt)
            fine[-1] = duration
            try:
                self._prefetch(fine.tolist())
            except Exception:  # a (user) trajectory fails at some time: sample as the
                self._ref_cache = {}  # steps go, so that the first failure is reported
        accelerations: list[np.ndarray] = []

        def rhs(q_: np.ndarray, h_: np.ndarray, time: float) -> tuple[np.ndarray, np.ndarray]:
            self._now = time
            v = self.velocity(q_, h_, self._references(time)[2])
            w = self.loads.wrench_origin(data, time) if consider else no_wrench
            return v, w

        def on_node(time: float, q_: np.ndarray, h_: np.ndarray, v: np.ndarray,
                    w: np.ndarray, start: bool) -> None:
            # self._stacked and robot.data hold the system and kinematics of the last
            # evaluation: this node's, except for a node that starts a segment (the
            # smallest step over a jump starts after a rejected trial)
            if start:
                self.velocity(q_, h_, self._references(time)[2])
            if not np.isfinite(v).all():
                raise NonFiniteError(f"non-finite state in the plan at t = {time:.4f} s")
            self._check_conditioning(self._stacked, time)
            positions, rotations, _, xddot = self._references(time)
            drift, name = self._drift(positions, rotations)
            if not drift <= self.max_drift:
                raise SingularityError(time, self._largest_condition, name,
                                       self.robot.arm_of_frame(name), self.max_drift,
                                       drift=drift, dt=dt if tol is None else None)
            if self.square:
                accelerations.append(self._acceleration(q_, v, w, xddot))
            else:
                accelerations.append(self._fd_acceleration(q_, h_, v, w, time, start))
            if tol is not None:  # adaptive: the next steps' times are new
                self._ref_cache = {time: self._ref_cache[time]}

        try:
            nodes = integrate(
                model, q0, np.asarray(h0, dtype=float), duration, rhs, self._error, tol, dt,
                max_step if max_step is not None else duration, self.breakpoints(), on_node,
                what="plan", progress=progress, prefetch=self._prefetch)
        except StepSizeError as exc:  # v grows without bound: a singular task ahead
            raise self.step_size_error(exc) from exc
        return self.finish(nodes, np.array(accelerations), t, dense)

    def finish(self, nodes: Nodes, node_a: np.ndarray, t: np.ndarray, dense: bool) -> Plan:
        """The plan on the output grid ``t`` from the integration's nodes (dense output).

        ``node_a`` are the accelerations at the nodes (M, nv); ``dense`` as in :meth:`plan`.
        """
        model, data = self.robot.model, self.robot.data
        consider = self.mode == "considered"
        n = len(t)
        qs = nodes.configurations(model, t, node_a)
        a_spline = nodes.spline(node_a)
        acc = a_spline(t)
        starts = np.flatnonzero(nodes.step)
        vs = a_spline.integral(nodes.v[starts], nodes.v[starts + 1], t)  # dv/dt = a
        hs = nodes.hermite(nodes.y, nodes.f, t) if consider else np.tile(nodes.y[0], (n, 1))
        if not dense:
            return Plan(t=t, q=qs, v=vs, a=acc, momentum=hs, wrench=None, mode=self.mode,
                        nodes=nodes, node_a=node_a, reach=self._error.reach)
        # the momentum equation holds at every instant: project the interpolated v onto it
        # (the base part absorbs the interpolation error, ~1e-10 of v) and take the wrench
        ag = np.empty((n, 6, model.nv))
        com = np.empty((n, 3))
        joints = self.loads.loaded_joints
        rot = {j: np.empty((n, 3, 3)) for j in joints}
        pos = {j: np.empty((n, 3)) for j in joints}
        oMi = data.oMi
        frames = np.empty((n, len(self.frame_ids), 3))
        for k in range(n):
            ag[k] = centroidal_map(model, data, qs[k])
            com[k] = data.com[0]
            for j in joints:
                rot[j][k] = oMi[j].rotation
                pos[j][k] = oMi[j].translation
            for i, fid in enumerate(self.frame_ids):
                frames[k, i] = pin.updateFramePlacement(model, data, fid).translation
        ws = self.loads.wrench_origin_many(rot, pos, t)
        h_com = about_com_rows(hs, com)  # [P; L_O] -> [P; L_G]
        miss = h_com - np.einsum("nij,nj->ni", ag, vs)
        vs[:, :6] += np.linalg.solve(ag[:, :, :6], miss[:, :, None])[:, :, 0]
        _check_finite(t, vs, n - 1, "plan")
        return Plan(t=t, q=qs, v=vs, a=acc, momentum=hs, wrench=ws, mode=self.mode,
                    nodes=nodes, node_a=node_a, ee_position=frames, reach=self._error.reach)

    def start(self, q0: np.ndarray, duration: float, dt: float, tol: float | None,
              max_step: float | None) -> np.ndarray:
        """Check the options of a plan from ``q0`` and reset the planner for it.

        Returns the output grid [s].

        Raises:
            ScenarioError: On a bad duration, step, tolerance or largest step.
        """
        t = output_grid(duration, dt, grid_size(duration, dt))
        if tol is not None and not (np.isfinite(tol) and tol > 0):
            raise ScenarioError(f"tolerance must be a finite number > 0, got {tol}")
        if max_step is not None and not (np.isfinite(max_step) and max_step > 0):
            raise ScenarioError(f"max_step must be a finite number > 0, got {max_step}")
        self.set_posture(np.asarray(q0, dtype=float))
        self._largest_condition = 0.0
        self._ref_cache = {}
        self._error = self.error_scale(np.asarray(q0, dtype=float), duration)
        return t

    def step_size_error(self, exc: StepSizeError, gjm: np.ndarray | None = None
                        ) -> SingularityError:
        """The singular task behind a collapsing step size (``v`` grows without bound)."""
        name = self._worst_task(gjm)
        return SingularityError(exc.time, self._largest_condition, name,
                                self.robot.arm_of_frame(name), self.max_condition,
                                step=exc.step)

    def _worst_task(self, gjm: np.ndarray | None = None) -> str:
        """The task whose rows of ``gjm`` are the worst conditioned (default: last system)."""
        if gjm is None:
            gjm = _eliminate_base(self._stacked[:6], self._stacked[6:], None, self._now)[2]
        worst, worst_cond = self.frame_names[0], -1.0
        for name, sl in zip(self.frame_names, self.task_slices):
            sv = np.linalg.svd(gjm[sl], compute_uv=False)
            c = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
            if not c <= worst_cond:
                worst, worst_cond = name, c
        return worst

    def _fd_acceleration(self, q: np.ndarray, h: np.ndarray, v: np.ndarray, w: np.ndarray,
                         time: float, forward: bool) -> np.ndarray:
        """``a = dv/dt`` at a node from two more solves along the motion (2nd order in ε).

        Used where ``v`` has no closed-form derivative (least squares). The states at
        ``t ± ε`` are ``q ⊕ ±εv`` and ``h ± εW``: the missing ``ε²a/2`` is the same on both
        sides and cancels. At the start of a segment the one-sided formula looks forward,
        at its end backward, never across a breakpoint.
        """
        model = self.robot.model
        eps = 1e-5 * max(1.0, abs(time))
        sign = 1.0 if forward else -1.0
        rates = []
        for step in (sign * eps, 2.0 * sign * eps):
            q_s = pin.integrate(model, q, step * v)
            rates.append(self.velocity(q_s, h + step * w, self._references(time + step)[2]))
        return sign * (-3.0 * v + 4.0 * rates[0] - rates[1]) / (2.0 * eps)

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
        # a Data of its own: dAg depends on what ran before on a shared Data (Pinocchio
        # 4.1, e.g. after computeCentroidalMomentum; see spacerobot.momentum.momentum)
        dag_data = self._dag_data
        dag = centroidal_map_rate(model, dag_data, q, v)
        # dh_G/dt = [F; M_O - c x F] (c' is parallel to P), minus the dA_g/dt v part
        rhs[:6] = about_com(rate, dag_data.com[0]) - dag @ v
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


def output_grid(duration: float, dt: float, n: int) -> np.ndarray:
    """The ``n`` sample times ``k · dt`` of a plan, the last one exactly ``duration`` [s].

    (``k · dt`` alone can end an ulp past the duration, outside a load table's range.)
    """
    t = np.arange(n) * dt
    t[-1] = duration
    return t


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
