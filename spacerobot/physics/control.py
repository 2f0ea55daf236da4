"""Feedback on top of the planned torques during the replay (``[replay.controller]``).

:class:`JointPD` adds ``τ_fb = K_p (θ_plan − θ) + K_d (θ̇_plan − θ̇)`` to the planned
(feed-forward) torques, per joint. With a ``rate_hz`` the feedback is a zero-order hold:
computed at the ticks ``k / rate_hz`` from the state there and held until the next tick
(the ticks are breakpoints of the replay's integration, so a step starts at each); without
one it is continuous (every evaluation). With ``saturate``, the applied torque
``τ_ff + τ_fb`` is clipped to the effort limits.

:class:`ComputedTorque` computes, on the plan's model with the predicted loads, the joint
torques that give the joint accelerations ``θ̈_plan + K_d ė + K_p e`` with the satellite
floating (its rows of the equations of motion unactuated):
``a_b = −M_bb⁻¹ (M_bj a_j + h_b)``, ``τ = M_jb a_b + M_jj a_j + h_j`` (``h`` = RNEA with
zero acceleration and the loads); its feedback is that torque minus the planned one.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..errors import ScenarioError
from ..integrate.rowwise import solve_rows
from ..integrate.stepping import PiecewiseCubic
from ..model.robot import Robot
from ..motion.loads import LoadSet
from ..motion.tasks import AXES, EndEffectorTask

#: Controller types of ``[replay.controller] type``.
CONTROLLERS = ("none", "joint-pd", "computed-torque", "task-space")


_LOWER: dict[int, np.ndarray] = {}  # nv -> the mask of its strict lower triangle


def mass_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """The joint-space mass matrix at ``q`` (CRBA fills the upper triangle; mirrored)."""
    m = pin.crba(model, data, q)  # (a copy of data.M, its own array)
    lower = _LOWER.get(model.nv)
    if lower is None:
        lower = _LOWER[model.nv] = np.tri(model.nv, k=-1, dtype=bool)
    np.copyto(m, m.T, where=lower)  # (numpy reads the overlapping source before writing)
    return m


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x = b`` for one square system (numpy's solver without its per-call checks)."""
    return solve_rows(a[None], b[None])[0][0]


class Samples:
    """The plan's values on its uniform grid, at any time.

    At a time within rounding (``1e-12 dt``) of a sample, that sample: the ticks of a rate
    that divides the grid read the plan's own values, not an interpolation. Between
    samples, a cubic spline (not-a-knot) through them, built at the first such time.

    Args:
        t: The uniform grid (N,) [s].
        values: The values on it (N, d).
    """

    def __init__(self, t: np.ndarray, values: np.ndarray) -> None:
        self.t, self.values = np.asarray(t, dtype=float), np.asarray(values, dtype=float)
        self.dt = float(self.t[1] - self.t[0]) if len(self.t) > 1 else 1.0
        self._times = self.t.tolist()
        self._spline: PiecewiseCubic | None = None

    def at(self, t: float) -> np.ndarray:
        """The values at ``t`` [s] (d,)."""
        n = min(max(int(round(t / self.dt)), 0), len(self._times) - 1)
        if abs(self._times[n] - t) <= 1e-12 * self.dt:
            return self.values[n]
        if self._spline is None:
            self._spline = PiecewiseCubic.from_samples(self.t, self.values)
        return self._spline.at(t)


class JointPD:
    """Joint-space PD feedback about the plan, with zero-order hold and saturation.

    Args:
        robot: The robot (the plant's: the same joints as the plan's).
        t: The plan's times (N,) [s].
        joints: The plan's joint values (N, nj) [rad or m].
        rates: The plan's joint rates (N, nj) [rad/s or m/s].
        kp: Stiffness per joint (nj,) [N·m/rad or N/m].
        kd: Damping per joint (nj,) [N·m·s/rad or N·s/m].
        rate_hz: Control rate [Hz], or ``None`` (continuous).
        limit: Effort limit per joint (nj,) [N·m or N] to clip the applied torque to, or
            ``None`` (no saturation).
        noise: Standard deviations of the measured joint values and rates, (2, nj)
            [rad, rad/s], drawn at each tick (with a rate only), or ``None``.
        seed: Seed of the noise.
    """

    #: The controller's ``type`` in a scenario's ``[replay.controller]``.
    kind = "joint-pd"

    def __init__(self, robot: Robot, t: np.ndarray, joints: np.ndarray, rates: np.ndarray,
                 kp: np.ndarray, kd: np.ndarray, rate_hz: float | None,
                 limit: np.ndarray | None, noise: np.ndarray | None = None,
                 seed: int = 0) -> None:
        self.robot = robot
        self.reference = Samples(t, np.hstack([joints, rates]))
        self.nj = robot.nj
        self.kp, self.kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
        self.rate_hz = rate_hz
        self.limit = limit
        self.duration = float(t[-1])
        #: Tick times [s] and the feedback held from each (filled during the replay).
        self.ticks: list[float] = []
        self.held: list[np.ndarray] = []
        self.noise = noise if noise is not None and np.any(noise) and rate_hz else None
        self.rng = np.random.default_rng(seed)
        self._measured: np.ndarray | None = None  # the noise of the tick being computed
        # the joint values' slice of q when every joint has one coordinate, in order
        model = robot.model
        slots = [(model.joints[j].idx_q, model.joints[j].nq) for j in range(2, model.njoints)]
        start = slots[0][0] if slots else 0
        self._joint_slice = (slice(start, start + len(slots))
                             if slots == [(start + k, 1) for k in range(len(slots))] else None)

    def breakpoints(self) -> tuple[float, ...]:
        """The tick times strictly inside the run [s] (none when continuous)."""
        if self.rate_hz is None:
            return ()
        n = int(math.floor(self.duration * self.rate_hz * (1.0 + 1e-12)))
        return tuple(k / self.rate_hz for k in range(1, n + 1) if k / self.rate_hz < self.duration)

    def measured_state(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(q, v)`` as measured at the tick being computed (copies with its noise added)."""
        if self._measured is None:
            return q, v
        q = q.copy()
        self.robot.set_joints(q, self.robot.joints(q) + self._measured[0])
        v = v.copy()
        v[6:] += self._measured[1]
        return q, v

    def feedback(self, t: float, q: np.ndarray, v: np.ndarray,
                 tau_ff: np.ndarray) -> np.ndarray:
        """``K_p e + K_d ė`` at time ``t`` [s] from the state ``(q, v)`` [N·m or N]."""
        ref = self.reference.at(t)
        theta = self.robot.joints(q) if self._joint_slice is None else q[self._joint_slice]
        e = ref[:self.nj] - theta
        de = ref[self.nj:] - v[6:]
        if self._measured is not None:  # measured = true + noise
            e = e - self._measured[0]
            de = de - self._measured[1]
        return self.kp * e + self.kd * de

    def _tick(self, t: float) -> int:
        """Index of the tick interval holding ``t`` (with a rate)."""
        rate = float(self.rate_hz or 0.0)
        k = int(math.floor(t * rate))
        if (k + 1) / rate <= t:  # (rounding of t · rate)
            k += 1
        elif k / rate > t:
            k -= 1
        return k

    def torque(self, t: float, q: np.ndarray, v: np.ndarray, tau_ff: np.ndarray,
               start: bool) -> np.ndarray:
        """The applied torque at ``t``: feed-forward plus feedback, clipped.

        ``start`` says the state is an accepted one at the start of a segment (where a
        tick's feedback is computed).
        """
        if self.rate_hz is None:
            fb = self.feedback(t, q, v, tau_ff)
        else:
            if start and (not self.ticks or self.ticks[-1] < t) and (
                    t == 0.0 or self._tick(t) / self.rate_hz == t):
                self.ticks.append(t)
                if self.noise is not None:  # one draw per tick, in tick order
                    self._measured = self.noise * self.rng.standard_normal(self.noise.shape)
                self.held.append(self.feedback(t, q, v, tau_ff))
                self._measured = None
            fb = self.held[self._held_index(t)]
        out = tau_ff + fb
        if self.limit is not None:
            out = np.clip(out, -self.limit, self.limit)
        return out

    def held_torques(self, t: float, tau_ff: np.ndarray) -> np.ndarray:
        """Applied torques (K, nj) [N·m or N] for feed-forward rows ``tau_ff`` (K, nj).

        With a rate, at times from ``t`` [s] to before the next tick: the feedback held
        from the last tick at or before ``t`` (as :meth:`torque` gives each row).
        """
        out = tau_ff + self.held[self._held_index(t)]
        if self.limit is not None:
            out = np.clip(out, -self.limit, self.limit)
        return out

    def _held_index(self, t: float) -> int:
        """The last tick at or before ``t``."""
        i = len(self.ticks) - 1
        while i > 0 and self.ticks[i] > t:
            i -= 1
        return i

    def on_grid(self, t: np.ndarray, q: np.ndarray, v: np.ndarray,
                tau_ff: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Feedback and applied torques (N, nj) on the grid ``t`` from the replay's states.

        With a rate, the feedback held at each sample (from the last tick at or before it);
        continuous, the feedback of the replayed state there.
        """
        fb = np.empty((len(t), self.nj))
        for n, tn in enumerate(t.tolist()):
            if self.rate_hz is None or not self.ticks:
                fb[n] = self.feedback(tn, q[n], v[n], tau_ff[n])
            else:
                # (a sample within rounding of a tick has that tick's feedback)
                slack = 1e-9 / float(self.rate_hz)
                i = max(bisect.bisect_right(self.ticks, tn + slack) - 1, 0)
                fb[n] = self.held[i]
        applied = tau_ff + fb
        if self.limit is not None:
            applied = np.clip(applied, -self.limit, self.limit)
        return fb, applied


class ComputedTorque(JointPD):
    """Computed-torque feedback on the plan's model (see the module's description).

    Args:
        robot: The plan's robot (its model is the controller's model of the plant).
        loads: The predicted loads (on ``robot``).
        accelerations: The plan's joint accelerations (N, nj) [rad/s² or m/s²].
        Others: As :class:`JointPD` (``kp`` [1/s²], ``kd`` [1/s]: gains of the error
            dynamics ``ë + K_d ė + K_p e = 0``).
    """

    #: The controller's ``type`` in a scenario's ``[replay.controller]``.
    kind = "computed-torque"

    def __init__(self, robot: Robot, loads: LoadSet, t: np.ndarray, joints: np.ndarray,
                 rates: np.ndarray, accelerations: np.ndarray, kp: np.ndarray,
                 kd: np.ndarray, rate_hz: float | None, limit: np.ndarray | None,
                 noise: np.ndarray | None = None, seed: int = 0) -> None:
        super().__init__(robot, t, joints, rates, kp, kd, rate_hz, limit, noise, seed)
        self.acceleration = Samples(t, accelerations)
        self.loads = loads
        self.model = robot.model
        self.data = robot.model.createData()
        self._zero = np.zeros(robot.model.nv)

    def feedback(self, t: float, q: np.ndarray, v: np.ndarray,
                 tau_ff: np.ndarray) -> np.ndarray:
        """The computed torque at ``(q, v)`` minus the planned ``tau_ff`` [N·m or N]."""
        a_j = self.acceleration.at(t) + super().feedback(t, q, v, tau_ff)
        q, v = self.measured_state(q, v)  # (what the model sees)
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q)
        h = pin.rnea(model, data, q, v, self._zero, self.loads.f_ext(data, t))
        m = mass_matrix(model, data, q)
        a_b = -_solve(m[:6, :6], m[:6, 6:] @ a_j + h[:6])
        return m[6:, :6] @ a_b + m[6:, 6:] @ a_j + h[6:] - tau_ff


class TaskSpace(JointPD):
    """Resolved-acceleration feedback in task space (the paper's method at acceleration level).

    The end-effector accelerations ``ẍ_des + K_d ė + K_p e`` on the tracked rows of the
    tasks and the satellite's rows of the equations of motion with the predicted loads (the
    momentum rate equal to the predicted wrench) are solved together for ``v̇``; the torques
    are RNEA's joint rows with the predicted loads: ``τ = M_j v̇ + h_j``. The feedback is
    that torque minus the planned one.

    The errors are the planner's (``LOCAL_WORLD_ALIGNED``, world axes): on position rows
    ``e = p_des − p`` [m], ``ė = v_des − J v`` [m/s]; on orientation rows (a task holds all
    three, see :func:`check_task_axes`) ``e = log3(R_des Rᵀ)`` [rad] and
    ``ė = ω_des − ω`` [rad/s], with the reference's angular acceleration as ``ẍ_des``
    [rad/s²] and the angular rows of the frame's classical acceleration as ``J̇ v``. (For an
    error about one fixed axis, the rotation error then follows the second-order law
    exactly; otherwise to first order in the error.) A square system is solved exactly; a
    redundant one by least squares about the plan's acceleration ``a_plan``:
    ``v̇ = a_plan + A⁺ (b − A a_plan)`` (without mismatch the correction is zero, and the
    null-space motion stays the plan's).

    Args:
        robot: The plan's robot (the controller's model).
        loads: The predicted loads (on ``robot``).
        frame_ids: The tasks' frames (their tracked points).
        rows: Per task, the tracked rows (0, 1, 2 for x, y, z; 3, 4, 5 for rx, ry, rz).
        trajectories: Per task, its reference (``sample(t)``).
        accelerations: The plan's accelerations ``a`` (N, nv) [m/s², rad/s²], the
            reference of a redundant system's solution (``None``: the least-norm ``v̇``).
        Others: As :class:`JointPD`; ``kp`` [1/s²] and ``kd`` [1/s] are one number each.
    """

    #: The controller's ``type`` in a scenario's ``[replay.controller]``.
    kind = "task-space"

    def __init__(self, robot: Robot, loads: LoadSet, t: np.ndarray, joints: np.ndarray,
                 rates: np.ndarray, frame_ids: list[int], rows: list[np.ndarray],
                 trajectories: list, kp: float, kd: float, rate_hz: float | None,
                 limit: np.ndarray | None, noise: np.ndarray | None = None,
                 seed: int = 0, accelerations: np.ndarray | None = None) -> None:
        super().__init__(robot, t, joints, rates, np.zeros(robot.nj), np.zeros(robot.nj),
                         rate_hz, limit, noise, seed)
        self.loads, self.model = loads, robot.model
        self.data = robot.model.createData()
        self.tasks = [(fid, np.asarray(r), traj, bool((np.asarray(r) >= 3).any()))
                      for fid, r, traj in zip(frame_ids, rows, trajectories)]
        self.kp_task, self.kd_task = float(kp), float(kd)
        # the spline of the plan's accelerations, made when a redundant system first needs
        # it (a square one never does; its construction costs ~0.1 s on 5 001 samples)
        self._plan_samples = None if accelerations is None else (t, accelerations)
        self._plan_acceleration: PiecewiseCubic | None = None
        # with a rate, the references at the ticks (sampled at once; the feedback is
        # computed there): tick time [s] -> its row
        ticks = (0.0, *self.breakpoints()) if rate_hz is not None else ()
        self._tick_row = {tk: k for k, tk in enumerate(ticks)}
        self._tick_refs = self._references(np.array(ticks))
        self._zero = np.zeros(robot.model.nv)
        # the stacked system (satellite rows, then the tasks' rows), filled at each feedback
        n_rows = 6 + sum(len(r) for _, r, _, _ in self.tasks)
        self._a, self._b = np.empty((n_rows, robot.model.nv)), np.empty(n_rows)
        self._e, self._jdv, self._jv = (np.empty(n_rows - 6) for _ in range(3))

    def _references(self, times: np.ndarray) -> tuple[list, np.ndarray, np.ndarray]:
        """The tasks' references at ``times`` [s], their tracked rows stacked.

        Returns:
            Per task its positions (K, 3) [m] and rotations (K, 3, 3) or ``None``; the
            tracked rows of all tasks' twists (K, R) [m/s, rad/s] and of their rates
            (K, R) [m/s², rad/s²].
        """
        poses, twists, rates = [], [], []
        for _, rows, trajectory, _ in self.tasks:
            ref = trajectory.sample(times)
            poses.append((ref.position, ref.rotation))
            twists.append(np.hstack([ref.velocity, ref.angular_velocity])[:, rows])
            rates.append(np.hstack([ref.acceleration, ref.angular_acceleration])[:, rows])
        return poses, np.hstack(twists), np.hstack(rates)

    def feedback(self, t: float, q: np.ndarray, v: np.ndarray,
                 tau_ff: np.ndarray) -> np.ndarray:
        """The resolved-acceleration torque at ``(q, v)`` minus the planned one [N·m or N]."""
        q, v = self.measured_state(q, v)
        model, data = self.model, self.data
        nv = model.nv
        pin.computeJointJacobians(model, data, q)
        pin.forwardKinematics(model, data, q, v, self._zero)
        pin.updateFramePlacements(model, data)
        world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        a, b, e, jdv, jv = self._a, self._b, self._e, self._jdv, self._jv
        n = self._tick_row.get(t)
        poses, twist, rate = (self._tick_refs if n is not None
                              else self._references(np.array([t])))
        n = 0 if n is None else n
        error = np.zeros(6)
        first = 0
        for (fid, rows, _, oriented), (position, rotation) in zip(self.tasks, poses):
            last = first + len(rows)
            j = a[6 + first:6 + last] = pin.getFrameJacobian(model, data, fid, world)[rows]
            jv[first:last] = j @ v  # (per task: the bits of its own product)
            frame = data.oMf[fid]
            error[:3] = position[n] - frame.translation
            if oriented:  # world axes: log3(R_des Rᵀ)
                error[3:] = 0.0 if rotation is None else pin.log3(rotation[n] @ frame.rotation.T)
            e[first:last] = error[rows]
            jdv[first:last] = pin.getFrameClassicalAcceleration(model, data, fid,
                                                                world).vector[rows]
            first = last
        a_des = rate[n] + self.kd_task * (twist[n] - jv) + self.kp_task * e
        b[6:] = a_des - jdv
        h = pin.rnea(model, data, q, v, self._zero, self.loads.f_ext(data, t))
        m = mass_matrix(model, data, q)
        a[:6] = m[:6]
        b[:6] = -h[:6]
        if a.shape[0] == nv:
            vdot = _solve(a, b)
        elif self._plan_samples is None:
            vdot = np.linalg.lstsq(a, b, rcond=None)[0]
        else:  # about the plan's acceleration: its null-space part stays
            if self._plan_acceleration is None:
                self._plan_acceleration = PiecewiseCubic.from_samples(*self._plan_samples)
            a_ref = self._plan_acceleration.at(t)
            vdot = a_ref + np.linalg.lstsq(a, b - a @ a_ref, rcond=None)[0]
        return m[6:] @ vdot + h[6:] - tau_ff


def check_task_axes(tasks: Sequence[EndEffectorTask], where: str = "scenario") -> None:
    """Check that ``task-space`` feedback can hold every task's axes.

    Any position axes; rotational axes all three or none (a part of the angular velocity
    does not integrate to an orientation, so it has no orientation error to feed back).

    Raises:
        ScenarioError: On a task that tracks one or two of ``rx, ry, rz``.
    """
    for i, task in enumerate(tasks):
        if task.tracks_orientation and not task.tracks_full_orientation:
            held = ", ".join(AXES[r] for r in task.rows if r >= 3)
            raise ScenarioError(
                f"{where}: replay.controller.type: 'task-space' feeds back an orientation on "
                f"all three rotational axes together; tasks[{i}] ('{task.frame}') tracks only "
                f"{held}; valid for task-space: any of x, y, z with all of rx, ry, rz "
                "('orientation', 'pose') or none")
