"""Actuator limits of the joints: effort [N·m or N] and velocity [rad/s or m/s].

:class:`Limits` holds the limits a scenario gives (``[limits]``: one number for every joint
or one per joint); :func:`joint_limits` resolves them against a robot, falling back on the
URDF's ``effort`` and ``velocity`` attributes. A URDF limit that is missing, zero or
infinite means "no limit" for that joint (``inf``), and the joints without one are named.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ScenarioError
from ..model.robot import Robot

#: The kinds of limit, in the order they are reported.
KINDS = ("effort", "velocity")
#: A URDF value at or above this is Pinocchio's "no limit" (its default is 1.8e308).
_NO_LIMIT = 1e300


@dataclass(frozen=True)
class Limits:
    """Given joint limits (``None``: the URDF's).

    Attributes:
        effort: Largest |τ| [N·m or N]: one number for every joint or one per joint.
        velocity: Largest |θ̇| [rad/s or m/s]: one number or one per joint.
    """

    effort: float | tuple[float, ...] | None = None
    velocity: float | tuple[float, ...] | None = None

    def to_dict(self) -> dict[str, object]:
        """The ``[limits]`` table (the given keys only)."""
        out: dict[str, object] = {}
        for kind in KINDS:
            value = getattr(self, kind)
            if value is not None:
                out[kind] = list(value) if isinstance(value, tuple) else float(value)
        return out


@dataclass(frozen=True)
class JointLimits:
    """Limits resolved against a robot, per joint (``inf``: none).

    Attributes:
        effort: (nj,) [N·m or N].
        velocity: (nj,) [rad/s or m/s].
        source: Per kind, ``"given"`` or ``"urdf"``.
        unlimited: Per kind, the joints with no limit.
    """

    effort: np.ndarray
    velocity: np.ndarray
    source: dict[str, str]
    unlimited: dict[str, list[str]]


def joint_limits(robot: Robot, limits: Limits | None, where: str = "scenario") -> JointLimits:
    """The limits of ``robot``'s joints: the given ones, else the URDF's.

    Args:
        robot: The robot.
        limits: Given limits, or ``None``.
        where: The scenario file, for error messages.

    Raises:
        ScenarioError: If a per-joint list has not one value per joint.
    """
    model = robot.model
    idx = [model.joints[j].idx_v for j in range(2, model.njoints)]
    urdf = {"effort": np.asarray(model.effortLimit)[idx],
            "velocity": np.asarray(model.velocityLimit)[idx]}
    out: dict[str, np.ndarray] = {}
    source: dict[str, str] = {}
    for kind in KINDS:
        given = getattr(limits, kind) if limits is not None else None
        if given is None:
            values = np.array([v if 0.0 < v < _NO_LIMIT else math.inf for v in urdf[kind]])
            source[kind] = "urdf"
        else:
            values = _per_joint(given, robot, f"{where}: limits.{kind}")
            source[kind] = "given"
        out[kind] = values
    unlimited = {kind: [robot.joint_names[j] for j in range(robot.nj)
                        if not math.isfinite(out[kind][j])] for kind in KINDS}
    return JointLimits(out["effort"], out["velocity"], source, unlimited)


def _per_joint(value: float | Sequence[float], robot: Robot, where: str) -> np.ndarray:
    """One value per joint from one number or a list (checked against the joint count)."""
    if isinstance(value, (int, float)):
        return np.full(robot.nj, float(value))
    if len(value) != robot.nj:
        raise ScenarioError(f"{where}: expected one number or {robot.nj} (one per joint: "
                            f"{', '.join(robot.joint_names)}), got {len(value)}")
    return np.asarray(value, dtype=float)


def per_joint(value: float | Sequence[float], robot: Robot, where: str) -> np.ndarray:
    """A gain or limit given as one number or one per joint, as (nj,).

    Raises:
        ScenarioError: If a list has not one value per joint.
    """
    return _per_joint(value, robot, where)
