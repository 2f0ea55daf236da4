"""End-effector reference trajectories: position, velocity, acceleration (and orientation).

All trajectories are evaluated vectorised over an array of times and are expressed in the
world frame. Angular velocities and accelerations are world-frame vectors, matching
Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobians.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ._validate import vector3
from .errors import ScenarioError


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

    @abstractmethod
    def sample(self, t: np.ndarray) -> Reference:
        """Evaluate the trajectory at the times ``t`` [s] (1-D array)."""

    def to_dict(self) -> dict:
        """The trajectory as a scenario-file table."""
        raise NotImplementedError(f"{type(self).__name__} cannot be written to a scenario file")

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
    arr = np.asarray(value, dtype=float)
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


def smoothstep_profile(
    t: np.ndarray, t_accel: float, t_cruise: float, t_decel: float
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
    s = np.zeros_like(t)
    sd = np.zeros_like(t)
    sdd = np.zeros_like(t)

    def step(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # integral of smoothstep, smoothstep, its derivative
        return (2.5 * u**4 - 3.0 * u**5 + u**6, 10 * u**3 - 15 * u**4 + 6 * u**5,
                30 * u**2 - 60 * u**3 + 30 * u**4)

    t1, t2, t3 = t_accel, t_accel + t_cruise, t_accel + t_cruise + t_decel
    m = (t > 0) & (t < t1)
    if m.any():
        i, sm, dsm = step(t[m] / t_accel)
        s[m], sd[m], sdd[m] = speed * t_accel * i, speed * sm, speed * dsm / t_accel
    m = (t >= t1) & (t < t2)
    s[m], sd[m] = speed * (0.5 * t_accel + (t[m] - t1)), speed
    m = (t >= t2) & (t < t3)
    if m.any():
        u = (t[m] - t2) / t_decel
        i, sm, dsm = step(u)
        s[m] = speed * (0.5 * t_accel + t_cruise + t_decel * (u - i))
        sd[m], sdd[m] = speed * (1.0 - sm), -speed * dsm / t_decel
    s[t >= t3] = 1.0
    return s, sd, sdd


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

    def __init__(
        self,
        start: Sequence[float],
        end: Sequence[float],
        t_accel: float,
        t_cruise: float,
        t_decel: float,
        t_start: float = 0.0,
        start_rotation: np.ndarray | Sequence[float] | None = None,
        end_rotation: np.ndarray | Sequence[float] | None = None,
    ) -> None:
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
            pin.log3(self.r0.T @ r1) if (self.r0 is not None and r1 is not None) else np.zeros(3)
        )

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
        return Reference(
            self.start + s[:, None] * d, sd[:, None] * d, sdd[:, None] * d, rot, w, dw
        )


class Hold(Trajectory):
    """Keep the end-effector at a fixed point (and orientation).

    Args:
        position: The point [m].
        rotation: Orientation to hold (rotation matrix or roll-pitch-yaw [rad]), optional.
    """

    def __init__(
        self, position: Sequence[float], rotation: np.ndarray | Sequence[float] | None = None
    ) -> None:
        self.position = vector3(position, "hold position")
        self.rotation = _rotation(rotation, "hold rotation")
        self._rpy = _given_rpy(rotation)
        self.has_orientation = self.rotation is not None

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
