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
space (:mod:`spacerobot.planning.redundancy`). The configuration and the momentum are integrated
together with RKMK4 on the manifold. Accelerations are the analytic time derivative of ``v`` for
square systems, and second-order differences of ``v`` otherwise.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import pinocchio as pin

from ..errors import (
    NonFiniteError,
    ScenarioError,
    SingularityError,
    StepSizeError,
    WorkLimitError,
)
from ..integrate.limits import likely_cause, load_size
from ..integrate.rowwise import integrate_rows, singular_values, solve_rows
from ..integrate.stepping import ErrorScale, Nodes, integrate_runs
from ..model.robot import Robot
from ..motion.loads import LoadBank, LoadSet
from ..motion.tasks import EndEffectorTask
from ..physics.momentum import (
    about_com_rows,
    about_com_values,
    centroidal_map,
    centroidal_map_rate,
    locked_inertia,
    momentum_matrix,
)
from .redundancy import Posture, null_space_rate

MomentumMode = Literal["considered", "ignored"]
MOMENTUM_MODES = ("considered", "ignored")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: The damping [m/s per rad/s] of least-squares solves at a singular value of zero.
AUTO_DAMPING = 1e-3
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
class Midpoints:
    """The plan's state at knots inside its steps: their midpoints, halved where needed.

    The configuration and momentum of the dense output there (quintic and cubic Hermite
    curves of the step), the planner's velocity and acceleration at that state. A spline
    through the nodes alone misses a quantity that turns fast within a few steps (a load's
    ramp) by about 16 times what a spline through nodes and midpoints does; where the
    miss at a knot says the spline through it still errs by more than the plan's own
    error per unit step, its two halves get knots too (:meth:`_PlanBatch.midpoints`).

    Attributes:
        steps: Node index of the start of the step holding each knot (K,), in time order
            (:meth:`Nodes.midpoint_steps`).
        t: Knot times (K,) [s].
        q: Configurations (K, nq).
        v: Velocities (K, nv).
        a: Accelerations (K, nv).
        halved: Knots added by halving (beyond one midpoint per step).
        jumps: The steps the accelerations jump across (:meth:`Nodes.jumps`; no knots).
    """

    steps: np.ndarray
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    halved: int = 0
    jumps: list[int] | None = None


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
        deviation: Largest deviation of a tracked axis from its reference at the
            integration's nodes [m] (angles times ``reach``).
        condition: Condition number of the generalized Jacobian at the samples (N,)
            (``inf`` where singular), or ``None`` (without dense outputs).
        midpoints: The state at knots inside the steps (internal steps; :class:`Midpoints`),
            or ``None``.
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
    deviation: float = 0.0
    condition: np.ndarray | None = None
    midpoints: Midpoints | None = None


def condition_rows(jac: np.ndarray, base_m: np.ndarray) -> np.ndarray:
    """Condition numbers (K,) of the generalized Jacobians ``J_m − J_b A_b⁻¹ A_m``.

    From task Jacobians ``jac`` (K, m, nv) and ``A_b⁻¹ A_m`` (K, 6, nj) of the momentum
    maps; ``inf`` where singular.
    """
    gjm = jac[:, :, 6:] - jac[:, :, :6] @ base_m
    s = np.linalg.svd(gjm, compute_uv=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(s[:, -1] > 0, s[:, 0] / s[:, -1], np.inf)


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
            systems, applied only to singular values below ``damping_threshold``; or
            ``"auto"``: :data:`AUTO_DAMPING`, reduced where it would cost more than the
            tolerance's share of the task rates (see :meth:`_damping2`).
        damping_threshold: Singular value below which damping starts.
        source: Where the tasks come from (a scenario file), for error messages.
        redundancy: Secondary objective in the null space of a redundant task system
            (:class:`~spacerobot.planning.redundancy.Posture`); ``None``: minimum-norm joint rates.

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
        damping: float | str = "auto",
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
        if damping != "auto" and not (isinstance(damping, (int, float))
                                      and not isinstance(damping, bool)
                                      and math.isfinite(damping) and damping >= 0):
            raise ScenarioError(f"{source + ': ' if source else ''}planner.damping: expected "
                                f"a number >= 0 or \"auto\", got {damping!r}")
        #: ``"auto"``: the damping of :data:`AUTO_DAMPING`, reduced so that the damped rows
        #: miss their rates by at most the tolerance's share per second; or a fixed number.
        self.damping = damping if damping == "auto" else float(damping)
        self.damping_threshold = float(damping_threshold)
        self._rate_share: float | None = None  # [m/s], set by start()
        self._largest_deviation = 0.0
        self._condition_at: tuple[float, np.ndarray] | None = None
        if any(task.frame is None for task in self.tasks):
            raise ScenarioError(
                "every task needs a frame (see spacerobot.motion.tasks.resolve_tasks)")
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
        self._zero_nv = np.zeros(robot.nv)
        self._full_orientation = [task.tracks_full_orientation for task in self.tasks]
        self._linear_rows = [rows[rows < 3] for rows in self.rows]
        # references that do not move are sampled once, their task rows taken once
        self._static_refs = [task.trajectory.sample(np.zeros(1)) if task.trajectory.static
                             else None for task in self.tasks]
        self._static_rates = [None if ref is None else (ref.twist()[0, rows],
                                                        ref.twist_rate()[0, rows])
                              for ref, rows in zip(self._static_refs, self.rows)]
        #: Per number of samples, the static tasks' positions and rotations repeated
        #: (read-only, shared by the calls of :meth:`sample_references`).
        self._static_samples: dict[int, tuple[list, list]] = {}
        # the task rows of [v; ω]: from one of the two blocks when they lie in one
        self._twist_rows = [_block_rows(rows) for rows in self.rows]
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
                non-square solution (see :mod:`spacerobot.planning.redundancy`).

        Raises:
            SingularityError: If ``t`` is given and the generalized Jacobian is too badly
                conditioned, or if the square system is exactly singular.
        """
        if self.square and t is None:  # one LAPACK call on the stacked system
            _, _, v, info = lapack.dgesv(np.vstack([a_o, jac]), np.concatenate([h, xdot]))
            if info == 0:
                return v
            t = math.nan  # exactly singular: report it through the checked path (no time)
        base_h, base_m, gjm = eliminate_base(a_o, jac, h, t)
        rhs = xdot - jac[:, :6] @ base_h
        u, s, vt, _ = lapack.dgesdd(gjm, full_matrices=0)
        if t is not None:
            self._check_condition(gjm, s, t)
        if self.square:
            inv = 1.0 / s
        else:
            inv = s / (s * s + self._damping2(s, u.T @ rhs))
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
        [s] is given. One row of the planner's batched right-hand side.

        Raises:
            SingularityError: If ``t`` is given and the task is too badly conditioned, or
                if the square system is exactly singular.
        """
        batch = _PlanBatch([self], 1.0, None, {})
        runs = np.zeros(1, dtype=int)
        times = np.array([math.nan if t is None else float(t)])
        q_row = np.asarray(q, dtype=float)[None]
        stacked, com, _ = batch.system(runs, q_row, times)
        if t is not None:
            batch.check_conditioning(runs, stacked, times)
        if not batch.failed:
            v = batch.solve(runs, q_row, np.asarray(h, dtype=float)[None], times, stacked, com,
                            np.asarray(xdot, dtype=float)[None])
        if batch.failed:
            raise batch.failed[0]
        return v[0]

    def _damping2(self, s: np.ndarray, c: np.ndarray) -> float:
        """The squared damping ``λ²`` of a least-squares solve with singular values ``s``.

        ``c = Uᵀ ẋ*``: the task rates along the left singular vectors. Damping starts
        below ``damping_threshold`` and grows to ``damping²`` at a singular value of zero.
        With ``"auto"`` it is reduced until the damped rows' rate error
        ``‖λ²/(s² + λ²) c‖`` stays within the tolerance's share per second (damping only
        where the undamped rates would be needed beyond that share, i.e. at a singularity).
        """
        smin, threshold = float(s[-1]), self.damping_threshold
        if not smin < threshold:
            return 0.0
        fixed = self.damping != "auto"
        lam = AUTO_DAMPING if not fixed else float(self.damping)
        lam2 = lam * lam * (1.0 - (smin / threshold) ** 2)
        share = self._rate_share
        if fixed or share is None:
            return lam2

        def miss(x: float) -> float:  # rate error of the damped rows [m/s]
            return float(np.linalg.norm(x / (s * s + x) * c))

        if miss(lam2) <= share:
            return lam2
        lo, hi = 0.0, lam2  # the largest damping within the share (miss grows with λ²)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if miss(mid) <= share else (lo, mid)
        return lo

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
        gjm = eliminate_base(stacked[:6], stacked[6:], None, t)[2]
        sv = lapack.dgesdd(gjm, compute_uv=0)[1]
        if sv[-1] > 0:
            self._note_condition(float(sv[0] / sv[-1]), t, stacked)
        if not (sv[-1] * self.max_condition >= sv[0]):  # also catches NaN
            self._check_condition(gjm, sv, t)

    def _note_condition(self, cond: float, t: float, stacked: np.ndarray) -> None:
        """Keep the largest condition number so far, its time [s] and its system."""
        if cond > self._largest_condition:
            self._largest_condition, self._condition_at = cond, (t, stacked)

    def worst_condition(self) -> tuple[float, float, str]:
        """The largest condition number of the last plan, its time [s] and closest task."""
        if self._condition_at is None:
            return self._largest_condition, math.nan, ""
        t, stacked = self._condition_at
        base = np.linalg.solve(stacked[:6, :6], stacked[:6, 6:])  # (numpy: a run needs no scipy)
        gjm = stacked[6:, 6:] - stacked[6:, :6] @ base
        return self._largest_condition, t, self._worst_task(gjm)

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
        end-effector frame name, and records the deviation in metres (angles times the
        reach) for :attr:`Plan.deviation`.
        """
        model = self.robot.model
        data = self.robot.data if data is None else data
        worst, worst_name = -1.0, self.frame_names[0]
        reach = self._error.reach if hasattr(self, "_error") else 1.0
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
            size = np.abs(err[check])
            drift = float(size.max())
            if not drift <= worst:  # NaN wins
                worst, worst_name = drift, name
            metres = float((size * np.where(check < 3, 1.0, reach)).max())
            if not metres <= self._largest_deviation:
                self._largest_deviation = metres
        return worst, worst_name

    def sample_references(self, times: np.ndarray) -> tuple[list, list, np.ndarray, np.ndarray]:
        """References of all tasks at many times (one call per moving task).

        Returns positions (per task, (n, 3)), rotations (per task, (n, 3, 3) or ``None``),
        the stacked task rates ``ẋ`` (n, m) and their rates ``ẍ`` (n, m).
        """
        n = len(times)
        xdot = np.empty((n, self.m))
        xddot = np.empty((n, self.m))
        positions, rotations = [], []
        static = self._static_samples.get(n)
        if static is None:
            static = self._repeat_static(n)
        for task, (block, index), sl, rates, pos, rot in zip(
                self.tasks, self._twist_rows, self.task_slices, self._static_rates, *static):
            if rates is None:
                ref = task.trajectory.sample(times)
                if block == 0:  # linear rows only: no stacked [v; ω] copy
                    xdot[:, sl] = ref.velocity[:, index]
                    xddot[:, sl] = ref.acceleration[:, index]
                elif block == 1:  # angular rows only
                    xdot[:, sl] = ref.angular_velocity[:, index]
                    xddot[:, sl] = ref.angular_acceleration[:, index]
                else:
                    xdot[:, sl] = ref.twist()[:, index]
                    xddot[:, sl] = ref.twist_rate()[:, index]
                positions.append(ref.position)
                rotations.append(ref.rotation)
                continue
            xdot[:, sl], xddot[:, sl] = rates  # the one sample, at every time
            positions.append(pos)
            rotations.append(rot)
        return positions, rotations, xdot, xddot

    def _repeat_static(self, n: int) -> tuple[list, list]:
        """The static tasks' positions (n, 3) and rotations (n, 3, 3) (None elsewhere)."""
        k = np.zeros(n, dtype=int)
        positions: list[np.ndarray | None] = []
        rotations: list[np.ndarray | None] = []
        for fixed in self._static_refs:
            pos = rot = None
            if fixed is not None:
                pos = fixed.position[k]
                pos.setflags(write=False)
                if fixed.rotation is not None:
                    rot = fixed.rotation[k]
                    rot.setflags(write=False)
            positions.append(pos)
            rotations.append(rot)
        if len(self._static_samples) < 8:  # (a few sizes: 1, 2, the batch's)
            self._static_samples[n] = (positions, rotations)
        return positions, rotations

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
             progress: Callable[[int], None] | None = None, dense: bool = True,
             max_steps: int | None = None, deadline: float | None = None) -> Plan:
        """Plan the motion from ``q0`` with initial momentum ``h0``.

        Args:
            q0: Initial configuration (the end-effectors at their start points).
            h0: Initial momentum ``[P; L]`` about the world origin [kg·m/s, kg·m²/s].
            duration: Length of the plan [s].
            dt: Output step [s] (the samples of the plan).
            tol: Target integration error at the end-effectors over the plan [m]; the
                internal steps adapt to it (see :mod:`spacerobot.integrate.stepping`). ``None``
                integrates with fixed steps of ``dt``.
            max_step: Largest internal step [s] (default: no limit but the duration).
            progress: Called with the number of samples done, every few steps.
            dense: Also the wrench, the task frames and ``v`` projected onto the momentum
                equation at every sample (``False``: ``wrench`` and ``ee_position`` are
                ``None``, ``v`` is the interpolated one).
            max_steps: Largest number of internal and rejected steps (``None``: no limit).
            deadline: ``time.monotonic()`` [s] at which the plan stops.

        Raises:
            SingularityError: Near a singular task.
            NonFiniteError: If the integration produces NaN or infinity.
            WorkLimitError: If ``max_steps`` or the deadline is crossed (with its cause).
        """
        out = plan_many([self], [q0], [h0], duration, dt, tol, max_step, dense, progress,
                        max_steps=max_steps, deadline=deadline)[0]
        if isinstance(out, BaseException):
            raise out
        return out

    def finish(self, nodes: Nodes, node_a: np.ndarray, t: np.ndarray, dense: bool,
               midpoints: Midpoints | None = None) -> Plan:
        """The plan on the output grid ``t`` from the integration's nodes (dense output).

        ``node_a`` are the accelerations at the nodes (M, nv); ``dense`` as in :meth:`plan`;
        ``midpoints``: the state at the steps' midpoints, knots of ``a`` and ``v`` too.
        """
        model, data = self.robot.model, self.robot.data
        consider = self.mode == "considered"
        n = len(t)
        qs = nodes.configurations(model, t, node_a)
        if midpoints is None:
            a_spline = nodes.spline(node_a)
            starts = np.flatnonzero(nodes.step)
            v_start, v_end = nodes.v[starts], nodes.v[starts + 1]
        else:  # (no midpoint knot lies in a jump's step: Nodes.midpoint_steps)
            a_spline = nodes.spline(node_a, midpoints.jumps,
                                    (midpoints.steps, midpoints.t, midpoints.a))
            knots, node_pos, mid_pos = nodes.knots(midpoints.steps, midpoints.t)
            v_knots = np.empty((len(knots.t), model.nv))
            v_knots[node_pos], v_knots[mid_pos] = nodes.v, midpoints.v
            starts = np.flatnonzero(knots.step)
            v_start, v_end = v_knots[starts], v_knots[starts + 1]
        acc = a_spline(t)
        vs = a_spline.integral(v_start, v_end, t)  # dv/dt = a
        hs = nodes.hermite(nodes.y, nodes.f, t) if consider else np.tile(nodes.y[0], (n, 1))
        if not dense:
            return Plan(t=t, q=qs, v=vs, a=acc, momentum=hs, wrench=None, mode=self.mode,
                        nodes=nodes, node_a=node_a, reach=self._error.reach,
                        deviation=self._largest_deviation, midpoints=midpoints)
        # the momentum equation holds at every instant: project the interpolated v onto it
        # (the base part absorbs the interpolation error, ~1e-10 of v) and take the wrench
        ag = np.empty((n, 6, model.nv))
        com = np.empty((n, 3))
        joints = self.loads.loaded_joints
        parents = [model.frames[fid].parentJoint for fid in self.frame_ids]
        placed = sorted(set(joints) | set(parents))  # the joints whose placements are read
        column = {j: i for i, j in enumerate(placed)}
        # per placed joint its rotations (n, 3, 3) and origins (n, 3) at the samples
        rotations = [np.empty((n, 3, 3)) for _ in placed]
        origins = [np.empty((n, 3)) for _ in placed]
        oMi, coms = data.oMi, data.com
        loaded = [(column[j], j) for j in joints]
        joint_jac = np.empty((n, 6, model.nv))  # data.J: the joint Jacobians (world frame)
        # the entries of data.oMi, looked up once: they follow the kinematics computed on
        # data (Pinocchio hands out live entries, and their rotation and translation are
        # live views; tests/planning/test_planner.py checks it); so does data.J
        # (centroidal_map computes it; tests/physics/test_manifold_fd.py)
        live = [(rot, oMi[j].rotation, org, oMi[j].translation)
                for j, rot, org in zip(placed, rotations, origins)]
        live_jac, live_com = data.J, coms[0]  # (data.com[0] is a live view too)
        for k, q_k in enumerate(qs):
            ag[k] = centroidal_map(model, data, q_k)
            com[k] = live_com
            joint_jac[k] = live_jac
            for rot, rot_now, org, org_now in live:  # (copies of the views, no calls)
                rot[k] = rot_now
                org[k] = org_now
        # the task frames' positions, data.oMf[f].translation = R p + t of the parent joint
        # (updateFramePlacement's operations, in its order: the same bits)
        frames = np.empty((n, len(self.frame_ids), 3))
        for i, (fid, parent) in enumerate(zip(self.frame_ids, parents)):
            rot, origin = rotations[column[parent]], origins[column[parent]]
            p0, p1, p2 = model.frames[fid].placement.translation.tolist()
            frames[:, i] = (rot[:, :, 0] * p0 + rot[:, :, 1] * p1) + rot[:, :, 2] * p2 + origin
        jac = self.task_jacobians(joint_jac, frames)
        ws = self.loads.wrench_origin_many(
            {j: rotations[i] for i, j in loaded}, {j: origins[i] for i, j in loaded}, t)
        h_com = about_com_rows(hs, com)  # [P; L_O] -> [P; L_G]
        miss = h_com - np.einsum("nij,nj->ni", ag, vs)
        # one solve with the base block of each sample for both: A_b⁻¹ A_m (the
        # generalized Jacobian's) and the base velocity that closes the miss
        solved = np.linalg.solve(ag[:, :, :6], np.concatenate([ag[:, :, 6:], miss[:, :, None]],
                                                              axis=2))
        vs[:, :6] += solved[:, :, -1]
        check_finite(t, vs, n - 1, "plan")
        return Plan(t=t, q=qs, v=vs, a=acc, momentum=hs, wrench=ws, mode=self.mode,
                    nodes=nodes, node_a=node_a, ee_position=frames, reach=self._error.reach,
                    deviation=self._largest_deviation,
                    condition=condition_rows(jac, solved[:, :, :-1]), midpoints=midpoints)

    def task_jacobians(self, joint_jac: np.ndarray, positions: np.ndarray) -> np.ndarray:
        """Stacked task Jacobians (K, m, nv) from the joint Jacobians of K configurations.

        ``pin.getFrameJacobian`` in ``LOCAL_WORLD_ALIGNED`` of each task frame, row-wise
        and with its operations (the same bits): the columns of the joints that support
        the frame, their linear part moved to the frame's point, ``v − p × ω``.

        Args:
            joint_jac: ``data.J`` after the kinematics of each configuration (K, 6, nv).
            positions: The task frames' positions ``data.oMf[f].translation`` (K, k, 3) [m].
        """
        model = self.robot.model
        out = np.zeros((len(joint_jac), self.m, model.nv))
        for i, (fid, rows, sl) in enumerate(zip(self.frame_ids, self.rows, self.task_slices)):
            p = positions[:, i, :, None]  # (K, 3, 1) against the columns (K, 3, c)
            p0, p1, p2 = p[:, 0], p[:, 1], p[:, 2]
            for cols in _support_columns(model, model.frames[fid].parentJoint):
                jc = joint_jac[:, :, cols]  # (a view: the supporting joints' columns in runs)
                w0, w1, w2 = jc[:, 3], jc[:, 4], jc[:, 5]
                # each task row written where it goes (no gathered copy, no scatter)
                for row, axis in zip(range(sl.start, sl.stop), rows.tolist()):
                    dst = out[:, row, cols]
                    if axis == 0:
                        np.subtract(jc[:, 0], p1 * w2 - p2 * w1, out=dst)
                    elif axis == 1:
                        np.subtract(jc[:, 1], p2 * w0 - p0 * w2, out=dst)
                    elif axis == 2:
                        np.subtract(jc[:, 2], p0 * w1 - p1 * w0, out=dst)
                    else:
                        dst[...] = jc[:, axis]
        return out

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
        self._condition_at: tuple[float, np.ndarray] | None = None
        self._largest_deviation = 0.0
        self._error = self.error_scale(np.asarray(q0, dtype=float), duration)
        self._rate_share = None if tol is None else tol / duration
        return t

    def step_size_error(self, exc: StepSizeError, gjm: np.ndarray) -> SingularityError:
        """The singular task behind a collapsing step size (``v`` grows without bound).

        ``gjm``: the generalized Jacobian of the last evaluated system.
        """
        name = self._worst_task(gjm)
        return SingularityError(exc.time, self._largest_condition, name,
                                self.robot.arm_of_frame(name), self.max_condition,
                                step=exc.step)

    def with_cause(self, exc: WorkLimitError, system: np.ndarray | None) -> WorkLimitError:
        """``exc`` with its likely cause appended (a singularity, a fast load, large rates).

        ``system``: the last stacked system of the run (its condition number counts too).
        """
        condition, task = self._largest_condition, None
        if system is not None:
            try:
                gjm = eliminate_base(system[:6], system[6:], None, exc.time)[2]
                s = np.linalg.svd(gjm, compute_uv=False)
                condition = max(condition, float(s[0] / s[-1]) if s[-1] > 0 else math.inf)
                task = self._worst_task(gjm)
            except Exception:  # (a singular base: the condition so far is all there is)
                pass
        cause = likely_cause(exc, self.loads.loads, condition, task=task,
                             load_size=load_size(self.loads, exc.time))
        return exc.with_cause(cause)

    def _worst_task(self, gjm: np.ndarray) -> str:
        """The task whose rows of the generalized Jacobian ``gjm`` are the worst conditioned."""
        worst, worst_cond = self.frame_names[0], -1.0
        for name, sl in zip(self.frame_names, self.task_slices):
            sv = np.linalg.svd(gjm[sl], compute_uv=False)
            c = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
            if not c <= worst_cond:
                worst, worst_cond = name, c
        return worst

def task_frame_id(robot: Robot, task: EndEffectorTask, where: str | None = None) -> int:
    """Frame index tracked by ``task``: its frame, or a frame added at its offset.

    ``where`` names the task in the error for an unknown frame.
    """
    if task.frame is None:
        raise ScenarioError(
            "task without frame: resolve it first (spacerobot.motion.tasks.resolve_tasks)")
    fid = robot.frame_id(task.frame, where=where or f"task '{task.frame}'")
    if not any(task.offset):
        return fid
    name = f"{task.frame}+offset({task.offset[0]!r},{task.offset[1]!r},{task.offset[2]!r})"
    if robot.model.existFrame(name):
        return robot.model.getFrameId(name)
    return robot.add_point_frame(name, task.frame, task.offset)


def _support_columns(model: pin.Model, joint: int) -> list[slice]:
    """The velocity columns of the joints supporting ``joint`` (root excluded), as slices.

    Runs of consecutive columns become one slice each (views of ``data.J``, no copies).
    """
    cols = [c for j in model.supports[joint] if j > 0
            for c in range(model.idx_vs[j], model.idx_vs[j] + model.nvs[j])]
    out: list[slice] = []
    for c in cols:
        if out and out[-1].stop == c:
            out[-1] = slice(out[-1].start, c + 1)
        else:
            out.append(slice(c, c + 1))
    return out


#: The wrench of a run whose momentum is ignored (or that failed): zero [N, N·m].
_NO_WRENCH = (0.0,) * 6


def _block_rows(rows: np.ndarray) -> tuple[int, slice | np.ndarray]:
    """Where the task ``rows`` of a twist ``[v; ω]`` lie, and their index there.

    ``(0, index into v)``, ``(1, index into ω)``, or ``(2, index into [v; ω])`` when they
    take from both; a contiguous index is a slice.
    """
    if rows.size and rows.max() < 3:
        block, index = 0, rows
    elif rows.size and rows.min() >= 3:
        block, index = 1, rows - 3
    else:
        block, index = 2, rows
    if index.size and np.all(np.diff(index) == 1):  # contiguous: a slice (no copy)
        return block, slice(int(index[0]), int(index[-1]) + 1)
    return block, index


def eliminate_base(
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


def check_finite(t: np.ndarray, values: np.ndarray, k: int, what: str) -> None:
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
        ScenarioError: If either is not a finite number > 0, dt is longer than the duration
            or does not divide it.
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
    if steps < 0.5:  # (a tiny steps count passes the whole-number check as 0 steps)
        raise ScenarioError(f"dt = {dt:g} s is longer than the duration {duration:g} s; "
                            "choose dt ≤ duration (the grid needs at least one step)")
    if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
        raise ScenarioError(f"duration {duration} s is not a whole number of steps dt = {dt} s")
    return int(round(steps)) + 1


class _PlanBatch:
    """The planner's right-hand side and node checks for many runs of one robot and tasks."""

    def __init__(self, planners: Sequence[Planner], dt: float, tol: float | None,
                 failed: dict[int, BaseException]) -> None:
        first = planners[0]
        self.planners = list(planners)
        self.first = first
        self.model = first.robot.model
        self.datas = [self.model.createData() for _ in planners]
        self.dag_datas = [self.model.createData() for _ in planners]
        self.consider = [p.mode == "considered" for p in planners]
        self.failed = failed
        self.dt, self.tol = dt, tol
        nv, m = self.model.nv, first.m
        # the stacked systems of the last right-hand side (its rows: last_runs), and of each
        # failed run the last one it had (plan_many names the singular task from it)
        self.last_system = np.zeros((0, 6 + m, nv))
        self.last_runs = np.zeros(0, dtype=int)
        self._final_systems: dict[int, np.ndarray] = {}
        self.accelerations: list[list[np.ndarray]] = [[] for _ in planners]
        self.refs: dict[str, tuple] = {}
        self.consider_rows = np.array(self.consider, dtype=bool)
        self.max_drift = np.array([p.max_drift for p in planners])
        self.position_only = not any(first._full_orientation)
        self.load_bank = LoadBank.of([p.loads for p in planners])
        self._jac_rows = list(zip(first.frame_ids, first._row_index, first._stacked_slices))
        self._system_shape = (6 + m, nv)
        self._loads = [p.loads for p in planners]
        # each Data's CoM (a live view) and its joint placements (live entries: the
        # kinematics overwrite them; tests/planning/test_planner.py) looked up once, not
        # per evaluation
        self._coms = [d.com[0] for d in self.datas]
        self._placements = [list(d.oMi) for d in self.datas]
        self._dag_coms = [d.com[0] for d in self.dag_datas]
        # per task of _drifting: frame, tracked linear axes (Python ints)
        self._drift_rows = [(fid, lin.tolist()) for fid, lin
                            in zip(first.frame_ids, first._linear_rows)]

    # -- references ---------------------------------------------------------------------------
    def prefetch(self, runs: np.ndarray, t_mid: np.ndarray, t_end: np.ndarray) -> None:
        k = len(t_mid)
        pos, rot, xdot, xddot = self.sample(np.concatenate([runs, runs]),
                                            np.concatenate([t_mid, t_end]))
        for name, sl in (("mid", slice(0, k)), ("end", slice(k, 2 * k))):
            self.refs[name] = ([p[sl] for p in pos], [None if r is None else r[sl] for r in rot],
                               xdot[sl], xddot[sl])

    def sample(self, runs: np.ndarray, times: np.ndarray) -> tuple:
        """References at ``times`` (one per row of ``runs``).

        A time a (user) trajectory fails at fails that run only (its rows are NaN).
        """
        try:
            return self.first.sample_references(times)
        except Exception:
            pass
        out = None
        for j, (i, tk) in enumerate(zip(runs.tolist(), times.tolist())):
            try:
                row = self.first.sample_references(np.array([tk]))
            except Exception as exc:
                self.failed.setdefault(i, exc)
                continue
            if out is None:
                out = ([np.full((len(times), 3), np.nan) for _ in row[0]],
                       [None if r is None else np.full((len(times), 3, 3), np.nan)
                        for r in row[1]],
                       np.full((len(times), self.first.m), np.nan),
                       np.full((len(times), self.first.m), np.nan))
            for dst, src in zip(out[0], row[0]):
                dst[j] = src[0]
            for dst_r, src_r in zip(out[1], row[1]):
                if dst_r is not None:
                    dst_r[j] = src_r[0]
            out[2][j], out[3][j] = row[2][0], row[3][0]
        if out is None:  # every row failed
            n, m = len(times), self.first.m
            return ([np.full((n, 3), np.nan) for _ in self.first.tasks],
                    [None for _ in self.first.tasks], np.full((n, m), np.nan),
                    np.full((n, m), np.nan))
        return out

    def references(self, runs: np.ndarray, t: np.ndarray, stage: str | None) -> tuple:
        return self.refs[stage] if stage is not None else self.sample(runs, t)

    # -- the stacked systems --------------------------------------------------------------------
    def system(self, runs: np.ndarray, q: np.ndarray, t: np.ndarray,
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``[A_g; J]`` (K, 6+m, nv), the CoM (K, 3) and the wrench ``W_O`` (K, 6) per row.

        Leaves each run's ``pin.Data`` with the kinematics of its row.
        """
        model = self.model
        k_rows = len(runs)
        stacked = np.empty((k_rows, *self._system_shape))
        com = np.empty((k_rows, 3))
        jac_rows, datas, consider, loads = self._jac_rows, self.datas, self.consider, self._loads
        coms, placements = self._coms, self._placements
        bank = self.load_bank if k_rows > 4 else None  # a few rows: each its own sum (same bits)
        points = np.zeros((k_rows, len(bank.joint_ids), 3)) if bank is not None else None
        wrenches = [_NO_WRENCH] * k_rows  # (a few rows: their sums here, as Python floats)
        centroidal, frame_jacobian = centroidal_map, pin.getFrameJacobian
        for j, i, t_j, q_j in zip(range(k_rows), runs.tolist(), t.tolist(), q):
            data = datas[i]
            try:
                system = stacked[j]
                system[:6] = centroidal(model, data, q_j)  # (and the joint Jacobians)
                for fid, rows, sl in jac_rows:
                    system[sl] = frame_jacobian(model, data, fid, _LWA)[rows]
                com[j] = coms[i]
                if not consider[i]:
                    continue
                if bank is None:
                    wrenches[j] = loads[i].wrench_values(placements[i], t_j)
                else:  # the points now; the forces of all rows at once below
                    oMi = placements[i]
                    for n, (jid, p) in enumerate(zip(bank.joint_ids, bank.points)):
                        points[j, n] = oMi[jid].act(p)
            except Exception as exc:  # recorded for this run only
                self.failed.setdefault(i, exc)
                stacked[j] = np.nan
        wrench = np.array(wrenches, dtype=float).reshape(k_rows, 6)
        if bank is not None:
            consider = self.consider_rows[runs]
            if consider.all():
                wrench[:] = bank.wrench(runs, points)
            elif consider.any():
                wrench[consider] = bank.wrench(runs[consider], points[consider])
        return stacked, com, wrench

    def solve(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
              stacked: np.ndarray, com: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """Planned velocities of the rows (:meth:`Planner.velocity`, batched)."""
        first = self.first
        if first.square:  # [h_G; ẋ]: the centroidal map's rows need [P; L_G]
            if len(h) == 1:  # one row (a single run): its values, no loop
                rhs = np.array([about_com_values(h[0].tolist(), com[0].tolist())
                                + tuple(xdot[0].tolist())])
            elif len(h) <= 4:  # a few rows: Python floats (about_com's), one array
                rhs = np.array([about_com_values(h_j, c_j) + tuple(x_j) for h_j, c_j, x_j
                                in zip(h.tolist(), com.tolist(), xdot.tolist())])
            else:
                rhs = np.concatenate([about_com_rows(h, com), xdot], axis=1)
            h_g = rhs[:, :6]
            v, bad = solve_rows(stacked, rhs)
            if bad is not None and bad.any():  # the planner's own solve reports them
                rows = np.flatnonzero(bad)
                v[rows] = self._per_row(runs[rows], q[rows], h[rows], t[rows], stacked[rows],
                                        h_g[rows], xdot[rows])
            return v
        h_g = about_com_rows(h, com)
        # least squares: row by row through the planner's own solve. Its accelerations are
        # differences of velocities over 1e-5 s, which turn the last bits of another
        # LAPACK's SVD into 1e-9 (see tests/integrate/test_batched_runs.py): the same calls,
        # the same bits
        return self._per_row(runs, q, h, t, stacked, h_g, xdot)

    def _per_row(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
                 stacked: np.ndarray, h_g: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """Row by row through :meth:`Planner.solve`, which reports the singular ones."""
        v = np.full((len(runs), self.model.nv), np.nan)
        for j, i in enumerate(runs.tolist()):
            if i in self.failed or not np.isfinite(stacked[j]).all():
                continue
            p = self.planners[i]
            try:
                if p.square:
                    v[j] = p.solve(stacked[j, :6], stacked[j, 6:], h_g[j], xdot[j],
                                   float(t[j]))
                else:
                    v[j] = p.solve(stacked[j, :6], stacked[j, 6:], h_g[j], xdot[j], None,
                                   p._secondary(q[j]))
            except Exception as exc:
                self.failed.setdefault(i, exc)
        return v

    def velocity(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
                 xdot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Velocities, stacked systems and wrenches of the rows."""
        stacked, com, wrench = self.system(runs, q, t)
        return self.solve(runs, q, h, t, stacked, com, xdot), stacked, wrench

    def rhs(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
            stage: str | None) -> tuple[np.ndarray, np.ndarray]:
        xdot = self.refs[stage][2] if stage is not None else self.sample(runs, t)[2]
        stacked, com, wrench = self.system(runs, q, t)
        v = self.solve(runs, q, h, t, stacked, com, xdot)
        if self.failed:
            self.final_system(-1)  # keep those of runs that failed since the last call
        self.last_system, self.last_runs = stacked, runs  # (on_nodes indexes these rows)
        return v, wrench

    def final_system(self, run: int) -> np.ndarray | None:
        """The last stacked system of a failed ``run`` (None if it had none)."""
        for j, i in enumerate(self.last_runs.tolist()):
            if i in self.failed and i not in self._final_systems:
                self._final_systems[i] = self.last_system[j]
        return self._final_systems.get(run)

    # -- checks and accelerations at the nodes ----------------------------------------------
    def on_nodes(self, runs: np.ndarray, rows: np.ndarray, te: np.ndarray, q: np.ndarray,
                 h: np.ndarray, v: np.ndarray, w: np.ndarray, start: bool,
                 stage: str | None) -> None:
        keep = np.array([int(i) not in self.failed for i in runs], dtype=bool) \
            if self.failed else None
        if keep is not None and not keep.any():
            return
        if keep is not None and not keep.all():
            runs, rows, te, q, h, v, w = (x[keep] for x in (runs, rows, te, q, h, v, w))
        first = self.first
        if stage is None:
            positions, rotations, xdot, xddot = self.sample(runs, te)
        else:
            positions, rotations, xdot, xddot = self.refs[stage]
            if len(rows) != len(xddot):  # (else ``rows`` are all rows, in order)
                positions = [p[rows] for p in positions]
                rotations = [None if r is None else r[rows] for r in rotations]
                xdot, xddot = xdot[rows], xddot[rows]
        if start:  # the last evaluation may have been a rejected trial: this node's system
            stacked = self.velocity(runs, q, h, te, xdot)[1]
        else:  # the systems of the last evaluation, whose rows ``rows`` are these nodes
            stacked = self.last_system
            if len(rows) != len(stacked):
                stacked = stacked[rows]
        ok = self.check_conditioning(runs, stacked, te)
        suspects = self._drifting(runs, positions) if self.position_only else ok
        for j in [j for j, (o, s) in enumerate(zip(ok, suspects)) if o and s]:
            # the planner's own check and message
            i = int(runs[j])
            p = self.planners[i]
            drift, name = p._drift([pp[j] for pp in positions],
                                   [None if r is None else r[j] for r in rotations],
                                   self.datas[i])
            if not drift <= p.max_drift:
                self.failed.setdefault(i, SingularityError(
                    float(te[j]), p._largest_condition, name, p.robot.arm_of_frame(name),
                    p.max_drift, drift=drift, dt=self.dt if self.tol is None else None))
                ok[j] = False
        if first.square:
            acc = self._accelerations(runs, q, v, w, xddot, stacked, ok)
        else:
            acc = self._fd_accelerations(runs, q, h, v, w, te, start)
        for row, run in enumerate(runs.tolist()):
            self.accelerations[run].append(acc[row])

    def _drifting(self, runs: np.ndarray, positions: list[np.ndarray]) -> list[bool]:
        """Rows whose tracked positions are off their references by more than the limit.

        Position-only tasks (:meth:`Planner._drift` checks the others row by row); each
        run's ``pin.Data`` holds the kinematics of its row.
        """
        model = self.model
        update = pin.updateFramePlacement
        tasks = [(fid, lin, pos) for (fid, lin), pos in zip(self._drift_rows, positions)]
        out = [False] * len(runs)
        for j, i in enumerate(runs.tolist()):
            p = self.planners[i]
            data, limit, largest = self.datas[i], p.max_drift, p._largest_deviation
            for fid, lin, pos in tasks:  # Python floats: (not |e| <= limit) also for NaN
                frame = update(model, data, fid).translation.tolist()
                ref = pos[j].tolist()
                for a in lin:
                    e = abs(ref[a] - frame[a])
                    if not e <= limit:
                        out[j] = True
                    if not e <= largest:  # (NaN wins)
                        largest = e
            p._largest_deviation = largest
        return out

    def check_conditioning(self, runs: np.ndarray, stacked: np.ndarray,
                            te: np.ndarray) -> list[bool]:
        """:meth:`Planner._check_conditioning` of every row; False where it failed."""
        ok = [True] * len(runs)
        base_m, bad = solve_rows(stacked[:, :6, :6], stacked[:, :6, 6:])
        gjm = stacked[:, 6:, 6:] - stacked[:, 6:, :6] @ base_m
        if not math.isfinite(np.add.reduce(gjm, None)):
            bad = ~np.isfinite(gjm).all(axis=(1, 2)) | (False if bad is None else bad)
        if bad is not None and bad.any():
            gjm[bad] = np.eye(gjm.shape[1], gjm.shape[2])
        bad_rows = [False] * len(runs) if bad is None else bad.tolist()
        sv = singular_values(gjm) if gjm.dtype == np.float64 else np.linalg.svd(
            gjm, compute_uv=False)
        planners = self.planners
        for j, (i, values) in enumerate(zip(runs.tolist(), sv.tolist())):
            p, largest, smallest = planners[i], values[0], values[-1]
            if bad_rows[j] or not (smallest * p.max_condition >= largest):
                try:  # the single-run check reports it
                    p._check_conditioning(stacked[j], float(te[j]))
                except Exception as exc:
                    self.failed.setdefault(i, exc)
                    ok[j] = False
            elif smallest > 0 and largest > p._largest_condition * smallest:
                p._note_condition(largest / smallest, float(te[j]), stacked[j])
        return ok

    def _accelerations(self, runs: np.ndarray, q: np.ndarray, v: np.ndarray, w: np.ndarray,
                       xddot: np.ndarray, stacked: np.ndarray, ok: list[bool]) -> np.ndarray:
        """:meth:`Planner._acceleration` of every row (square systems; ``ok``: rows checked)."""
        model = self.model
        k_rows = len(runs)
        rhs = np.zeros((k_rows, self._system_shape[0]))
        dag_v = np.zeros((k_rows, 6))
        com = np.zeros((k_rows, 3))
        fk, classical = pin.forwardKinematics, pin.getFrameClassicalAcceleration
        zero, acc_rows, datas, dag_datas = self.first._zero_nv, self._jac_rows, self.datas, \
            self.dag_datas
        dag_coms = self._dag_coms
        every = True
        for j, i, ok_j, q_j, v_j in zip(range(k_rows), runs.tolist(), ok, q, v):
            if not ok_j:
                every = False
                continue
            data, dag = datas[i], dag_datas[i]
            fk(model, data, q_j, v_j, zero)
            rhs_j = rhs[j]
            for fid, rows, sl in acc_rows:
                rhs_j[sl] = classical(model, data, fid, _LWA).vector[rows]
            dag_v[j] = centroidal_map_rate(model, dag, q_j, v_j) @ v_j
            com[j] = dag_coms[i]
        # dh_G/dt = [F; M_O - c x F] minus the dA_g/dt v part (Planner._acceleration)
        rhs[:, :6] = about_com_rows(w, com) - dag_v
        rhs[:, 6:] = xddot - rhs[:, 6:]
        if not every:
            stacked = np.where(np.array(ok)[:, None, None], stacked, np.eye(stacked.shape[1]))
        acc, bad = solve_rows(stacked, rhs)
        for run in ([] if bad is None else runs[bad & np.array(ok)].tolist()):
            self.failed.setdefault(run, NonFiniteError(
                "singular stacked system while differentiating the plan"))
        return acc

    def midpoints(self, runs: dict[int, tuple[Nodes, np.ndarray]],
                  duration: float) -> dict[int, Midpoints]:
        """Knots inside the steps of ``runs`` (run -> nodes, node ``a``) and the state there.

        First every step's midpoint (:meth:`Nodes.midpoint_steps`, none in a step the
        accelerations jump across). The spline of ``a`` through the knots so far misses
        the acceleration at a new knot by ``δ``; the spline through it errs about ``δ/16``
        there, which over the piece ``h`` moves the end-effectors by
        ``|δ/16| h (T − t)`` (angles times the reach). Where that is above the plan's
        error per unit step ``tol h / T``, both halves of the piece get a knot too, up to
        :data:`HALVINGS` times. At each knot, the dense output's configuration and momentum
        and the planner's velocity and acceleration there; each level's knots of all runs
        in one batch. A run whose evaluation fails there gets its error in ``failed``.
        """
        state = {}
        for i, (nodes, node_a) in runs.items():
            jumps = nodes.jumps(node_a)
            steps = nodes.midpoint_steps(jumps)
            state[i] = (nodes, node_a, jumps, [(steps, nodes.t[steps], nodes.t[steps + 1])],
                        [])
        allowed = (self.tol or 0.0) / duration
        for level in range(HALVINGS + 1):
            parts = [(i, *st[3][-1]) for i, st in state.items() if len(st[3][-1][0])]
            if not parts:
                break
            rows = np.concatenate([np.full(len(steps), i) for i, steps, _, _ in parts])
            t = np.concatenate([0.5 * (lo + hi) for _, _, lo, hi in parts])
            q = np.concatenate([state[i][0].configurations(self.model, 0.5 * (lo + hi),
                                                           state[i][1])
                                for i, _, lo, hi in parts])
            h = np.concatenate([state[i][0].hermite(state[i][0].y, state[i][0].f,
                                                    0.5 * (lo + hi)) if self.consider[i]
                                else np.tile(state[i][0].y[0], (len(steps), 1))
                                for i, steps, lo, hi in parts])
            v, acc = self._state_at(rows, q, h, t)
            first = 0
            for i, steps, lo, hi in parts:
                sl = slice(first, first + len(steps))
                first += len(steps)
                nodes, node_a, jumps, pending, done = state[i]
                t_new = 0.5 * (lo + hi)
                if i not in self.failed and not (np.isfinite(v[sl]).all()
                                                 and np.isfinite(acc[sl]).all()):
                    self.failed[i] = NonFiniteError(
                        "plan: non-finite velocity or acceleration inside a step "
                        f"(t = {t_new[0]:.4f} s to {t_new[-1]:.4f} s)")
                if level < HALVINGS:  # the spline without the new knots, at them
                    known = _merged(done)
                    miss = np.abs(nodes.spline(node_a, jumps, known[:3])(t_new) - acc[sl])
                    over = self.planners[i]._error.tangent_rows(
                        miss / 16.0 * (duration - t_new)[:, None])
                    over = np.flatnonzero(over > allowed)
                    pending.append((np.repeat(steps[over], 2),
                                    np.stack([lo[over], t_new[over]], 1).ravel(),
                                    np.stack([t_new[over], hi[over]], 1).ravel()))
                done.append((steps, t_new, acc[sl], q[sl], v[sl]))
        out = {}
        for i, (_, _, jumps, _, done) in state.items():
            if not done:  # (no step to put a knot in)
                continue
            steps, t, acc, q, v = _merged(done)
            out[i] = Midpoints(steps, t, q, v, acc, halved=len(t) - len(done[0][0]),
                               jumps=jumps)
        return out

    def _state_at(self, rows: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
        """The planner's velocities and accelerations of the rows (runs ``rows``)."""
        _, _, xdot, xddot = self.sample(rows, t)
        v, stacked, w = self.velocity(rows, q, h, t, xdot)
        if self.first.square:
            acc = self._accelerations(rows, q, v, w, xddot, stacked,
                                      np.isfinite(stacked).all(axis=(1, 2)))
        else:
            acc = self._fd_accelerations(rows, q, h, v, w, t, True)
        return v, acc

    def _fd_accelerations(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray,
                          v: np.ndarray, w: np.ndarray, te: np.ndarray,
                          start: bool) -> np.ndarray:
        """:meth:`Planner._fd_acceleration` of every row (least-squares systems)."""
        eps = 1e-5 * np.maximum(1.0, np.abs(te))
        sign = 1.0 if start else -1.0
        rates = []
        for factor in (1.0, 2.0):
            step = (factor * sign * eps)[:, None]
            q_s = integrate_rows(self.model, q, step * v)
            t_s = te + step[:, 0]
            xdot = self.sample(runs, t_s)[2]
            rates.append(self.velocity(runs, q_s, h + step * w, t_s, xdot)[0])
        return sign * (-3.0 * v + 4.0 * rates[0] - rates[1]) / (2.0 * eps[:, None])



#: How many times a piece between knots may be halved beyond a step's midpoint
#: (:meth:`_PlanBatch.midpoints`). One: on the ramp of
#: ``tests/motion/test_loads_profiles.py`` a second and third halving change the torque
#: splines' miss by nothing (5.8e-9 N·m), and each costs two splines of ``a`` more.
HALVINGS = 1


def _merged(parts: list[tuple[np.ndarray, ...]]) -> tuple[np.ndarray, ...]:
    """Knot arrays ``(steps, t, ...)`` of several levels, concatenated in time order."""
    if not parts:
        return (np.zeros(0, dtype=int), np.zeros(0), np.zeros((0, 0)))
    cat = [np.concatenate(col) for col in zip(*parts)]
    order = np.argsort(cat[1], kind="stable")
    return tuple(c[order] for c in cat)


def plan_many(planners: Sequence[Planner], q0: Sequence[np.ndarray],
              h0: Sequence[Sequence[float]], duration: float, dt: float,
              tol: float | None = None, max_step: float | None = None,
              dense: bool = True, progress: Callable[[int], None] | None = None,
              max_steps: int | None = None, deadline: float | None = None,
              ) -> list[Plan | BaseException]:
    """:meth:`Planner.plan` of many planners at once (one robot, the same tasks).

    The planners may differ in their loads, momentum mode, and limits; ``q0`` and ``h0``
    per planner. Returns per planner its :class:`Plan`, or the exception its single plan
    would raise.

    Raises:
        ScenarioError: If the planners do not share one robot and one set of tasks, or on
            bad options (as :meth:`Planner.plan`).
    """
    if not planners:
        return []
    check_batchable(planners)
    failed: dict[int, BaseException] = {}
    grids = {}
    for i, (p, q) in enumerate(zip(planners, q0)):
        try:
            grids[i] = p.start(np.asarray(q, dtype=float), duration, dt, tol, max_step)
        except Exception as exc:
            failed[i] = exc
    batch = _PlanBatch(planners, dt, tol, failed)
    model = batch.model
    errors = [p._error if i in grids else ErrorScale(1.0, np.ones(6))
              for i, p in enumerate(planners)]
    nodes = integrate_runs(
        model, np.array([np.asarray(q, dtype=float) for q in q0]),
        np.array([np.asarray(h, dtype=float) for h in h0]), duration, batch.rhs, errors,
        tol, dt, max_step if max_step is not None else duration,
        [p.breakpoints() for p in planners], failed, batch.on_nodes, what="plan",
        prefetch=batch.prefetch, progress=progress, max_steps=max_steps, deadline=deadline)
    node_a = {i: np.array(batch.accelerations[i]) for i, node in enumerate(nodes)
              if node is not None and i not in failed}  # (the nodes' accelerations)
    mids = {} if tol is None else batch.midpoints(
        {i: (nodes[i], a) for i, a in node_a.items()}, duration)
    out: list[Plan | BaseException] = []
    for i, (p, node) in enumerate(zip(planners, nodes)):
        error = failed.get(i)
        if isinstance(error, WorkLimitError):
            error = p.with_cause(error, batch.final_system(i))
        if isinstance(error, StepSizeError):  # v grows without bound: a singular task ahead
            system = batch.final_system(i)
            try:
                gjm = eliminate_base(system[:6], system[6:], None, error.time)[2]
                error = p.step_size_error(error, gjm)
            except Exception as other:
                error = other
        if error is not None or node is None:
            out.append(error if error is not None else NonFiniteError("plan failed"))
            continue
        try:
            out.append(p.finish(node, node_a[i], grids[i], dense, mids.get(i)))
        except Exception as exc:
            out.append(exc)
    return out



def check_batchable(planners: Sequence[Planner]) -> None:
    """Raise :class:`ScenarioError` unless the planners share a robot and their tasks."""
    if len(planners) < 2:
        return
    from ..inputs.tables import trajectory_key

    first = planners[0]
    keys = [trajectory_key(t.trajectory) for t in first.tasks]
    for k, p in enumerate(planners[1:], start=1):
        if p.robot.model is not first.robot.model:
            raise ScenarioError(f"plan_many: planner {k} has another robot than planner 0")
        if p.frame_ids != first.frame_ids or any(
                not np.array_equal(a, b) for a, b in zip(p.rows, first.rows)):
            raise ScenarioError(f"plan_many: planner {k} tracks other frames or axes than "
                                "planner 0")
        if [trajectory_key(t.trajectory) for t in p.tasks] != keys:
            raise ScenarioError(f"plan_many: planner {k} has other trajectories than planner 0")

