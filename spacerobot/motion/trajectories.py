"""End-effector reference trajectories: position, velocity, acceleration (and orientation).

All trajectories are evaluated vectorised over an array of times and are expressed in the
world frame. Angular velocities and accelerations are world-frame vectors, matching
Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobians.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import pinocchio as pin
from pydantic import Field, model_validator

from .._validate import vector3
from ..errors import ScenarioError
from ..inputs.tables import (
    TRAJECTORIES,
    BuildContext,
    Finite,
    NonNegative,
    TableModel,
    Vec3,
    Vec4,
    problem,
    register_trajectory,
)
from . import guard


@dataclass(frozen=True)
class Reference:
    """A trajectory sampled at ``N`` times.

    Attributes:
        position: (N, 3) [m].
        velocity: (N, 3) [m/s].
        acceleration: (N, 3) [m/s²].
        rotation: (N, 3, 3) rotation matrices, or ``None`` for position-only trajectories.
        angular_velocity: (N, 3) world-frame [rad/s] (zeros without orientation).
        angular_acceleration: (N, 3) world-frame [rad/s²].
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    rotation: np.ndarray | None
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray

    def twist(self) -> np.ndarray:
        """Stacked ``[v; ω]`` per sample, shape (N, 6)."""
        return np.hstack([self.velocity, self.angular_velocity])

    def twist_rate(self) -> np.ndarray:
        """Stacked ``[a; α]`` per sample, shape (N, 6)."""
        return np.hstack([self.acceleration, self.angular_acceleration])


class Trajectory(ABC):
    """Base class: a reference for one end-effector as a function of time."""

    #: Whether the trajectory prescribes an orientation.
    has_orientation: bool = False
    #: Whether the reference is the same at all times (sampled once by the planner).
    static: bool = False

    @abstractmethod
    def sample(self, t: np.ndarray) -> Reference:
        """Evaluate the trajectory at the times ``t`` [s] (1-D array)."""

    def to_dict(self) -> dict:
        """The trajectory as a scenario-file table.

        A registered type (:func:`~spacerobot.inputs.tables.register_trajectory`) writes the
        attributes named as its table's keys; override this when they are not so.
        """
        kind = TRAJECTORIES.of_class(type(self))
        if kind is None:
            raise NotImplementedError(f"{type(self).__name__} cannot be written to a scenario "
                                      "file (not a registered trajectory type)")
        return kind.table_of(self)

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where the reference changes phase (its derivatives may jump there).

        The integrators place a node at each, so that no step straddles a switch.
        """
        return ()

    def start_position(self) -> np.ndarray:
        """Position at ``t = 0`` [m]."""
        return self.sample(np.zeros(1)).position[0]

    def start_rotation(self) -> np.ndarray | None:
        """Rotation at ``t = 0``, or ``None`` without orientation."""
        rot = self.sample(np.zeros(1)).rotation
        return None if rot is None else rot[0]


def _rotation(value: np.ndarray | Sequence[float] | None, what: str) -> np.ndarray | None:
    """Accept None, a 3x3 rotation matrix, or roll-pitch-yaw angles [rad]."""
    if value is None:
        return None
    arr = np.array(value, dtype=float)  # a copy (no view of pin data)
    if not np.all(np.isfinite(arr)):
        raise ScenarioError(f"{what}: non-finite value")
    if arr.shape == (3,):
        return pin.rpy.rpyToMatrix(arr)
    is_rotation = arr.shape == (3, 3) and np.allclose(arr.T @ arr, np.eye(3), atol=1e-9)
    if is_rotation and np.linalg.det(arr) > 0:
        return arr
    raise ScenarioError(f"{what}: expected roll-pitch-yaw (3 numbers) or a rotation matrix")


def _given_rpy(value: np.ndarray | Sequence[float] | None) -> list[float] | None:
    """The roll-pitch-yaw angles as given (so that ``to_dict`` round-trips them exactly)."""
    if value is None or np.shape(value) != (3,):
        return None
    return [float(x) for x in value]


def smoothstep_profile(t: np.ndarray, t_accel: float, t_cruise: float, t_decel: float
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normalised path coordinate ``σ(t)`` in [0, 1] and its first two time derivatives.

    The speed rises over ``t_accel`` as the quintic smoothstep ``10u³ − 15u⁴ + 6u⁵``
    (zero acceleration and jerk at both ends), stays constant for ``t_cruise`` and falls
    the same way over ``t_decel``; the cruise speed makes the path length exactly 1.

    Args:
        t: Times since the start of the motion [s].
        t_accel: Acceleration phase [s] (≥ 0).
        t_cruise: Constant-speed phase [s] (≥ 0).
        t_decel: Deceleration phase [s] (≥ 0).

    Returns:
        ``(σ, σ̇, σ̈)`` arrays shaped like ``t`` [1, 1/s, 1/s²].
    """
    t = np.asarray(t, dtype=float)
    speed = 1.0 / (0.5 * t_accel + t_cruise + 0.5 * t_decel)
    if t.size <= 4:  # the integrators ask for a few times at once: plain floats are faster
        rows = [_smoothstep_one(float(x), t_accel, t_cruise, t_decel, speed) for x in t.flat]
        out = np.array(rows).reshape(t.shape + (3,)) if rows else np.zeros(t.shape + (3,))
        return out[..., 0], out[..., 1], out[..., 2]
    s = np.zeros_like(t)
    sd = np.zeros_like(t)
    sdd = np.zeros_like(t)
    t1, t2, t3 = t_accel, t_accel + t_cruise, t_accel + t_cruise + t_decel
    m = (t > 0) & (t < t1)
    if m.any():
        i, sm, dsm = _smoothstep_terms(t[m] / t_accel)
        s[m], sd[m], sdd[m] = speed * t_accel * i, speed * sm, speed * dsm / t_accel
    m = (t >= t1) & (t < t2)
    s[m], sd[m] = speed * (0.5 * t_accel + (t[m] - t1)), speed
    m = (t >= t2) & (t < t3)
    if m.any():
        u = (t[m] - t2) / t_decel
        i, sm, dsm = _smoothstep_terms(u)
        s[m] = speed * (0.5 * t_accel + t_cruise + t_decel * (u - i))
        sd[m], sdd[m] = speed * (1.0 - sm), -speed * dsm / t_decel
    s[t >= t3] = 1.0
    return s, sd, sdd


def _smoothstep_terms(u: Any) -> tuple[Any, Any, Any]:
    """The integral of the smoothstep, the smoothstep and its derivative at ``u`` in [0, 1].

    The same operations in the same order for a float and an array (the same bits for one
    time or many).
    """
    u2 = u * u
    u3 = u2 * u
    u4 = u3 * u
    return (2.5 * u4 - 3.0 * u4 * u + u4 * u2, 10 * u3 - 15 * u4 + 6 * u4 * u,
            30 * u2 - 60 * u3 + 30 * u4)


def _smoothstep_one(t: float, t_accel: float, t_cruise: float, t_decel: float,
                    speed: float) -> tuple[float, float, float]:
    """:func:`smoothstep_profile` at one time (same formulas, scalar arithmetic)."""
    t1, t2, t3 = t_accel, t_accel + t_cruise, t_accel + t_cruise + t_decel
    if t >= t3:
        return 1.0, 0.0, 0.0
    if 0.0 < t < t1:
        i, sm, dsm = _smoothstep_terms(t / t_accel)
        return speed * t_accel * i, speed * sm, speed * dsm / t_accel
    if t1 <= t < t2:
        return speed * (0.5 * t_accel + (t - t1)), speed, 0.0
    if t2 <= t:
        u = (t - t2) / t_decel
        i, sm, dsm = _smoothstep_terms(u)
        return (speed * (0.5 * t_accel + t_cruise + t_decel * (u - i)), speed * (1.0 - sm),
                -speed * dsm / t_decel)
    return 0.0, 0.0, 0.0  # before the start


class LineTable(TableModel):
    """``type = "line"``: ``start``, ``end``, the three phases, ``t_start``, orientations."""

    start: Vec3
    end: Vec3
    t_accel: NonNegative
    t_cruise: NonNegative
    t_decel: NonNegative
    t_start: NonNegative = 0.0
    start_rpy: Vec3 | None = None
    end_rpy: Vec3 | None = None


def _line(table: LineTable, context: BuildContext) -> Line:
    return Line(table.start, table.end, table.t_accel, table.t_cruise, table.t_decel,
                table.t_start, table.start_rpy, table.end_rpy)


class Line(Trajectory):
    """Straight line from ``start`` to ``end`` with the paper's velocity profile.

    The orientation, when given, turns from ``start_rotation`` to ``end_rotation`` about a
    fixed axis (geodesic on SO(3)) with the same profile. Before ``t_start`` the reference
    holds the start; after the motion it holds the end.

    Args:
        start: Start point [m].
        end: End point [m].
        t_accel: Acceleration phase [s].
        t_cruise: Constant-speed phase [s].
        t_decel: Deceleration phase [s].
        t_start: Time the motion starts [s].
        start_rotation: Orientation at the start (rotation matrix or roll-pitch-yaw [rad]).
        end_rotation: Orientation at the end (defaults to ``start_rotation``).
    """

    def __init__(self, start: Sequence[float], end: Sequence[float], t_accel: float,
                 t_cruise: float, t_decel: float, t_start: float = 0.0,
                 start_rotation: np.ndarray | Sequence[float] | None = None,
                 end_rotation: np.ndarray | Sequence[float] | None = None) -> None:
        self.start = vector3(start, "line start")
        self.end = vector3(end, "line end")
        for name, value in (("t_accel", t_accel), ("t_cruise", t_cruise), ("t_decel", t_decel),
                            ("t_start", t_start)):
            if not np.isfinite(value) or value < 0:
                raise ScenarioError(f"line {name}: must be a finite number ≥ 0, got {value}")
        if t_accel + t_cruise + t_decel <= 0:
            raise ScenarioError("line: t_accel + t_cruise + t_decel must be > 0")
        self.t_accel, self.t_cruise, self.t_decel = float(t_accel), float(t_cruise), float(t_decel)
        self.t_start = float(t_start)
        self.r0 = _rotation(start_rotation, "line start_rotation")
        r1 = _rotation(end_rotation, "line end_rotation")
        self._rpy = (_given_rpy(start_rotation),
                     _given_rpy(end_rotation if end_rotation is not None else start_rotation))
        if self.r0 is None and r1 is not None:
            raise ScenarioError("line: end_rotation given without start_rotation")
        self.has_orientation = self.r0 is not None
        self.axis_angle = (
            pin.log3(self.r0.T @ r1) if (self.r0 is not None and r1 is not None) else np.zeros(3))

    def to_dict(self) -> dict:
        """The line as a scenario-file table (orientations as roll-pitch-yaw [rad])."""
        out = {"type": "line", "start": self.start.tolist(), "end": self.end.tolist(),
               "t_accel": self.t_accel, "t_cruise": self.t_cruise, "t_decel": self.t_decel,
               "t_start": self.t_start}
        if self.r0 is not None:
            out["start_rpy"] = self._rpy[0] or pin.rpy.matrixToRpy(self.r0).tolist()
            out["end_rpy"] = self._rpy[1] or pin.rpy.matrixToRpy(
                self.r0 @ pin.exp3(self.axis_angle)).tolist()
        return out

    @property
    def duration(self) -> float:
        """Duration of the motion [s]."""
        return self.t_accel + self.t_cruise + self.t_decel

    def breakpoints(self) -> tuple[float, ...]:
        """Start, end of acceleration, end of cruise and end of the motion [s]."""
        t0 = self.t_start
        return (t0, t0 + self.t_accel, t0 + self.t_accel + self.t_cruise, t0 + self.duration)

    def sample(self, t: np.ndarray) -> Reference:
        """Evaluate the line at the times ``t`` [s]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        s, sd, sdd = smoothstep_profile(t - self.t_start, self.t_accel, self.t_cruise, self.t_decel)
        d = self.end - self.start
        rot = None
        w = np.zeros((t.size, 3))
        dw = np.zeros((t.size, 3))
        if self.r0 is not None:
            rot = np.array([self.r0 @ pin.exp3(si * self.axis_angle) for si in s])
            axis_world = self.r0 @ self.axis_angle
            w = sd[:, None] * axis_world
            dw = sdd[:, None] * axis_world
        return Reference(self.start + s[:, None] * d, sd[:, None] * d, sdd[:, None] * d, rot, w, dw)


register_trajectory("line", LineTable, _line, Line)


class HoldTable(TableModel):
    """``type = "hold"``: ``position``, optional ``rpy``."""

    position: Vec3
    rpy: Vec3 | None = None


class Hold(Trajectory):
    """Keep the end-effector at a fixed point (and orientation).

    Args:
        position: The point [m].
        rotation: Orientation to hold (rotation matrix or roll-pitch-yaw [rad]), optional.
    """

    def __init__(self, position: Sequence[float],
                 rotation: np.ndarray | Sequence[float] | None = None) -> None:
        self.position = vector3(position, "hold position")
        self.rotation = _rotation(rotation, "hold rotation")
        self._rpy = _given_rpy(rotation)
        self.has_orientation = self.rotation is not None
        self.static = True

    def to_dict(self) -> dict:
        """The hold as a scenario-file table."""
        out: dict = {"type": "hold", "position": self.position.tolist()}
        if self.rotation is not None:
            out["rpy"] = self._rpy or pin.rpy.matrixToRpy(self.rotation).tolist()
        return out

    def sample(self, t: np.ndarray) -> Reference:
        """Evaluate at the times ``t`` [s] (constant)."""
        n = np.atleast_1d(t).size
        zeros = np.zeros((n, 3))
        rot = None if self.rotation is None else np.repeat(self.rotation[None], n, axis=0)
        return Reference(np.repeat(self.position[None], n, axis=0), zeros, zeros.copy(), rot,
                         zeros.copy(), zeros.copy())


register_trajectory("hold", HoldTable, lambda table, context: Hold(table.position, table.rpy), Hold)


def _exp_axis(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotations by the angles (N,) [rad] about one unit ``axis`` (Rodrigues), (N, 3, 3)."""
    k = pin.skew(axis)
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


#: Largest turn between two consecutive spline waypoints [rad]: at π the direction of the
#: shortest turn is undefined.
MAX_WAYPOINT_TURN = np.pi - 1e-3


class WaypointTable(TableModel):
    """A spline waypoint: ``t``, ``position``, and ``rpy`` or ``quaternion`` (or neither)."""

    t: Finite
    position: Vec3
    rpy: Vec3 | None = None
    quaternion: Vec4 | None = None

    @model_validator(mode="after")
    def _orientation(self) -> WaypointTable:
        if self.rpy is not None and self.quaternion is not None:
            raise problem("give either 'rpy' or 'quaternion', not both")
        if self.quaternion is not None:
            norm = float(np.linalg.norm(self.quaternion))
            if abs(norm - 1.0) > 1e-3:
                raise problem(f"norm {norm:.6g}; expected a unit quaternion [qx, qy, qz, qw]",
                              key="quaternion")
        return self

    def rotation(self) -> np.ndarray | list[float] | None:
        """The orientation as given: roll-pitch-yaw, a rotation matrix, or ``None``."""
        if self.quaternion is None:
            return self.rpy
        x, y, z, w = np.asarray(self.quaternion) / np.linalg.norm(self.quaternion)
        return pin.Quaternion(w, x, y, z).toRotationMatrix()


class SplineTable(TableModel):
    """``type = "spline"``: ``waypoints = [{ t, position, rpy | quaternion }, ...]``."""

    waypoints: Annotated[list[WaypointTable], Field(min_length=2)]

    @model_validator(mode="after")
    def _all_or_none(self) -> SplineTable:
        given = [w.rpy is not None or w.quaternion is not None for w in self.waypoints]
        if any(given) and not all(given):
            raise problem("give an orientation ('rpy' or 'quaternion') on every waypoint or "
                          "on none", key=f"waypoints[{given.index(not given[0])}]")
        return self


def _spline(table: SplineTable, context: BuildContext) -> Spline:
    rotations = [w.rotation() for w in table.waypoints]
    return Spline([w.t for w in table.waypoints], [w.position for w in table.waypoints],
                  rotations if rotations[0] is not None else None)


class Spline(Trajectory):
    """A smooth path through waypoints: positions, and optionally orientations.

    Both use the same time weighting: the interpolating quintic spline through the
    waypoints with zero velocity and zero acceleration at the first and the last one
    (``scipy.interpolate.make_interp_spline``, ``k = 5``; C⁴ in time). For two waypoints it
    is the quintic smoothstep ``10u³ − 15u⁴ + 6u⁵``, the same as :class:`Line` without a
    cruise. Let ``B_j(t)`` be the spline's cardinal functions (``B_j(t_i) = δ_ij``) and
    ``s_i(t) = Σ_{j ≥ i} B_j(t)``. Then

    * position ``p(t) = Σ_j B_j(t) p_j``;
    * orientation ``R(t) = R_0 exp(s_1 δ_1) ⋯ exp(s_{n-1} δ_{n-1})`` with the turns
      ``δ_i = log(R_{i-1}ᵀ R_i)`` (each < π): a cumulative spline on SO(3), through every
      ``R_i`` (``s_i(t_j) = 1`` for ``i ≤ j``, else 0), the geodesic for two waypoints, the
      plain angle spline for turns about one fixed axis; world angular velocity
      ``ω = Σ ṡ_i a_i`` and acceleration ``α = Σ (s̈_i a_i + ṡ_i ω_{i-1} × a_i)`` with
      ``a_i = R_0 exp(s_1 δ_1) ⋯ exp(s_{i-1} δ_{i-1}) δ_i`` and ``ω_{i-1}`` the partial sum
      of ``ω`` up to ``i − 1``. Both analytic.

    Before the first waypoint the reference holds it, after the last one it holds that.

    Args:
        times: Waypoint times [s], strictly increasing (at least two).
        positions: Waypoint positions (n, 3) [m], world frame.
        rotations: Optional waypoint orientations: one rotation matrix or roll-pitch-yaw
            triple [rad] per waypoint.

    Raises:
        ScenarioError: On non-increasing or non-finite times, wrong shapes, or a turn of
            π or more between consecutive waypoints.
    """

    def __init__(self, times: Sequence[float] | np.ndarray,
                 positions: Sequence[Sequence[float]] | np.ndarray,
                 rotations: Sequence[np.ndarray | Sequence[float]] | None = None) -> None:
        from scipy.interpolate import make_interp_spline

        tw = np.array(times, dtype=float)
        if tw.ndim != 1 or tw.size < 2:
            raise ScenarioError(f"spline: needs at least 2 waypoint times, got {tw.tolist()}")
        if not np.all(np.isfinite(tw)):
            raise ScenarioError(f"spline: non-finite waypoint time in {tw.tolist()}")
        bad = np.flatnonzero(np.diff(tw) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ScenarioError(f"spline: waypoints[{i}].t = {tw[i]:g} s is not after "
                                f"waypoints[{i - 1}].t = {tw[i - 1]:g} s")
        n = tw.size
        pos = np.array(positions, dtype=float)
        if pos.shape != (n, 3):
            raise ScenarioError(f"spline: expected {n} positions of 3 numbers (one per "
                                f"waypoint time), got shape {pos.shape}")
        for i, p in enumerate(pos):
            vector3(p, f"spline waypoints[{i}].position")
        self.times, self.positions = tw, pos
        self.rotations: np.ndarray | None = None
        self.turns = np.zeros((n - 1, 3))
        if rotations is not None:
            if len(rotations) != n:
                raise ScenarioError(f"spline: expected {n} rotations (one per waypoint), "
                                    f"got {len(rotations)}")
            rots = [_rotation(r, f"spline waypoints[{i}].rotation")
                    for i, r in enumerate(rotations)]
            self.rotations = np.array(rots)
            # roll-pitch-yaw for to_dict, as given when given so (a fixed point of the
            # table round trip)
            self._rpy = [np.asarray(r, dtype=float).tolist() if np.shape(r) == (3,)
                         else pin.rpy.matrixToRpy(m).tolist() for r, m in zip(rotations, rots)]
            for i in range(1, n):
                self.turns[i - 1] = pin.log3(self.rotations[i - 1].T @ self.rotations[i])
                angle = float(np.linalg.norm(self.turns[i - 1]))
                if angle > MAX_WAYPOINT_TURN:
                    raise ScenarioError(
                        f"spline: waypoints[{i - 1}] to waypoints[{i}] turn by {angle:.4f} rad;"
                        f" the turn between two waypoints must be below π (add a waypoint)")
        self.has_orientation = self.rotations is not None
        zero = [(1, np.zeros(n)), (2, np.zeros(n))]
        self._basis = make_interp_spline(tw, np.eye(n), k=5, bc_type=(zero, zero))

    def to_dict(self) -> dict:
        """The spline as a scenario-file table (orientations as roll-pitch-yaw [rad])."""
        waypoints = []
        for i, (t, p) in enumerate(zip(self.times, self.positions)):
            entry: dict = {"t": float(t), "position": p.tolist()}
            if self.rotations is not None:
                entry["rpy"] = list(self._rpy[i])
            waypoints.append(entry)
        return {"type": "spline", "waypoints": waypoints}

    def weights(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Cardinal functions ``B_j`` at ``t`` and their first two derivatives, each (N, n)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tc = np.clip(t, self.times[0], self.times[-1])
        inside = ((t > self.times[0]) & (t < self.times[-1]))[:, None]
        b = self._basis(tc)
        return b, np.where(inside, self._basis(tc, 1), 0.0), np.where(inside, self._basis(tc, 2),
                                                                       0.0)

    def sample(self, t: np.ndarray) -> Reference:
        """Evaluate the spline at the times ``t`` [s]."""
        b, bd, bdd = self.weights(t)
        n = b.shape[0]
        rot = None
        w, dw = np.zeros((n, 3)), np.zeros((n, 3))
        if self.rotations is not None:
            # s_i = sum_{j >= i} B_j, i = 1 .. n-1
            s = np.cumsum(b[:, ::-1], axis=1)[:, ::-1][:, 1:]
            sd = np.cumsum(bd[:, ::-1], axis=1)[:, ::-1][:, 1:]
            sdd = np.cumsum(bdd[:, ::-1], axis=1)[:, ::-1][:, 1:]
            partial = np.repeat(self.rotations[0][None], n, axis=0)
            for i, turn in enumerate(self.turns):
                angle = float(np.linalg.norm(turn))
                if angle == 0.0:
                    continue
                axis_world = partial @ turn  # a_i, (N, 3)
                dw += sdd[:, i, None] * axis_world + sd[:, i, None] * np.cross(w, axis_world)
                w += sd[:, i, None] * axis_world
                partial = partial @ _exp_axis(turn / angle, s[:, i] * angle)
            rot = partial
        return Reference(b @ self.positions, bd @ self.positions, bdd @ self.positions, rot, w, dw)


register_trajectory("spline", SplineTable, _spline, Spline)


class FunctionTable(TableModel):
    """``type = "function"``: ``function`` in a ``file`` or a ``module``; ``orientation``."""

    function: str
    file: str | None = None
    module: str | None = None
    orientation: bool = False

    @model_validator(mode="after")
    def _file_or_module(self) -> FunctionTable:
        if (self.file is None) == (self.module is None):
            raise problem("give either 'file' (a .py path) or 'module' (an importable name)")
        return self


def _function(table: FunctionTable, context: BuildContext) -> FunctionTrajectory:
    spec: dict[str, Any]
    if table.file is not None:
        spec = {"file": str(context.path(table.file))}
    else:
        spec = {"module": table.module}
    func = import_function(table.function, **spec)
    return FunctionTrajectory(func, orientation=table.orientation, name=table.function,
                              spec={**spec, "function": table.function})


class FunctionTrajectory(Trajectory):
    """A reference given by a Python function of time.

    The function is called once per sample time ``t`` [s] (a ``float``) and returns a
    tuple::

        (position, velocity, acceleration)                          # orientation=False
        (position, velocity, acceleration,
         rotation, angular_velocity, angular_acceleration)          # orientation=True

    with 3-vectors in the world frame [m], [m/s], [m/s²], a 3×3 rotation matrix (frame to
    world) and the world-frame angular velocity [rad/s] and acceleration [rad/s²]. The
    planner uses the velocities and accelerations as given: they must be the time
    derivatives of the position and rotation (``Ṙ = [ω]× R``). Every value is checked at
    call time (shape, finite, rotation orthonormal); an error names the task and the time.

    Args:
        function: ``t -> tuple`` as above.
        orientation: Whether the function returns an orientation (6-tuple).
        name: Label in error messages (default: the function's name).
        spec: How a scenario file names the function (``{"file": ..., "function": ...}``
            or ``{"module": ..., "function": ...}``); written back by :meth:`to_dict`.
    """

    def __init__(self, function: Callable[[float], Sequence], orientation: bool = False,
                 name: str | None = None, spec: dict | None = None) -> None:
        if not callable(function):
            raise ScenarioError(f"function trajectory: {function!r} is not callable")
        self.function = function
        self.has_orientation = bool(orientation)
        self.name = name or getattr(function, "__name__", type(function).__name__)
        self.spec = dict(spec) if spec is not None else None
        #: Set by :class:`~spacerobot.motion.tasks.EndEffectorTask`: the task, for error messages.
        self.task_label = ""

    def to_dict(self) -> dict:
        """The trajectory as a scenario-file table (only if it came from one)."""
        if self.spec is None:
            raise NotImplementedError("a function trajectory defined in Python has no table")
        return {"type": "function", **self.spec, "orientation": self.has_orientation}

    def _fail(self, t: float, message: str) -> ScenarioError:
        where = f"{self.task_label}: " if self.task_label else ""
        return ScenarioError(f"{where}trajectory function '{self.name}' at t = {t:.6g} s: "
                             f"{message}")

    def _vector(self, value: object, t: float, what: str) -> np.ndarray:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise self._fail(t, f"{what}: expected 3 numbers, got {value!r}") from None
        if arr.shape != (3,) or not np.all(np.isfinite(arr)):
            raise self._fail(t, f"{what}: expected 3 finite numbers, got {arr.tolist()}")
        return arr

    def sample(self, t: np.ndarray) -> Reference:
        """Call the function at every time of ``t`` [s] and check what it returns."""
        times = np.atleast_1d(np.asarray(t, dtype=float))
        n = times.size
        size = 6 if self.has_orientation else 3
        out = np.zeros((5, n, 3))
        rot = np.empty((n, 3, 3)) if self.has_orientation else None
        names = ("position", "velocity", "acceleration", "rotation", "angular_velocity",
                 "angular_acceleration")
        where = f"{self.task_label}: " if self.task_label else ""
        with guard.Watch(f"{where}trajectory function '{self.name}'") as watch:
            self._sample(watch, times, out, rot, size, names)
        return Reference(out[0], out[1], out[2], rot, out[3], out[4])

    def _sample(self, watch: guard.Watch, times: np.ndarray, out: np.ndarray,
                rot: np.ndarray | None, size: int, names: tuple[str, ...]) -> None:
        """Fill ``out`` (and ``rot``) with the checked values at ``times``."""
        for k, tk in enumerate(times.tolist()):
            values = watch(self.function, tk)  # errors, exits, hangs: one line
            if not isinstance(values, (tuple, list)) or len(values) != size:
                got = len(values) if isinstance(values, (tuple, list)) else type(values).__name__
                raise self._fail(tk, f"expected a tuple of {size} values "
                                     f"({', '.join(names[:size])}), got {got}")
            for i, what in ((0, "position"), (1, "velocity"), (2, "acceleration")):
                out[i, k] = self._vector(values[i], tk, what)
            if rot is not None:
                try:
                    r = np.asarray(values[3], dtype=float)
                except (TypeError, ValueError):
                    r = np.full(1, np.nan)
                if r.shape != (3, 3) or not np.all(np.isfinite(r)) or not np.allclose(
                        r.T @ r, np.eye(3), atol=1e-6) or np.linalg.det(r) <= 0:
                    got = " ".join(repr(values[3]).split())
                    raise self._fail(tk, f"rotation: expected a 3×3 rotation matrix, got {got}")
                rot[k] = r
                out[3, k] = self._vector(values[4], tk, "angular_velocity")
                out[4, k] = self._vector(values[5], tk, "angular_acceleration")


register_trajectory("function", FunctionTable, _function, FunctionTrajectory)


def import_function(function: str, file: str | Path | None = None, module: str | None = None,
                    where: str = "") -> Callable:
    """The object named ``function`` in a Python file or an importable module.

    Importing runs the file's code (as ``import`` does).

    Raises:
        ScenarioError: If the file is missing, the import fails, or the name is not a
            callable of it (the message lists the callables it has).
    """
    import importlib
    import importlib.util

    at = f"{where}: " if where else ""
    if (file is None) == (module is None):
        raise ScenarioError(f"{at}give either 'file' or 'module'")
    try:
        if file is not None:
            path = Path(file)
            if not path.is_file():
                raise ScenarioError(f"{at}file: '{path}' not found")
            name = f"spacerobot_user_{abs(hash(str(path.resolve())))}"
            spec = importlib.util.spec_from_file_location(name, path)
            if spec is None or spec.loader is None:
                raise ScenarioError(f"{at}file: '{path}' is not a Python file")
            mod = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(mod)
            origin = f"'{path}'"
        else:
            mod = importlib.import_module(str(module))
            origin = f"module '{module}'"
    except ScenarioError:
        raise
    except Exception as exc:  # the user's code
        what = f"file '{file}'" if file is not None else f"module '{module}'"
        raise ScenarioError(f"{at}cannot import {what}: {type(exc).__name__}: "
                            f"{str(exc).splitlines()[0] if str(exc) else ''}") from exc
    obj = getattr(mod, function, None)
    if not callable(obj):
        names = sorted(k for k, v in vars(mod).items() if callable(v) and not k.startswith("_"))
        raise ScenarioError(f"{at}function: {origin} has no function '{function}'; "
                            f"callables there: {', '.join(names) or '(none)'}")
    return obj
