"""End-effector tasks: which frame follows which trajectory along which axes.

A task's rows are chosen among the six world-axis twist components of its frame:
``x, y, z`` (linear velocity of the frame origin) and ``rx, ry, rz`` (angular velocity),
as given by Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian. Shortcuts: ``position``
(x, y, z), ``orientation`` (rx, ry, rz), ``pose`` (all six). A subset of the rotational
axes prescribes those components of the world angular velocity (which integrate to an
angle only for a rotation about a fixed axis).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

from .._validate import vector3
from ..errors import ScenarioError, SpaceRobotWarning
from .trajectories import Trajectory

if TYPE_CHECKING:
    from ..model.robot import Robot

AXES = ("x", "y", "z", "rx", "ry", "rz")
_SHORTCUTS = {
    "position": ("x", "y", "z"),
    "orientation": ("rx", "ry", "rz"),
    "pose": AXES,
    "planar": ("x", "y"),
}


def parse_axes(axes: Sequence[str] | str, where: str = "task") -> tuple[int, ...]:
    """Row indices (0..5) of the named axes, in the canonical order x, y, z, rx, ry, rz.

    Raises:
        ScenarioError: On an unknown or repeated axis name, or an empty selection.
    """
    names = [axes] if isinstance(axes, str) else list(axes)
    at = f"{where}: " if where else ""
    rows: list[int] = []
    for name in names:
        expanded = _SHORTCUTS.get(name, (name,))
        for axis in expanded:
            if axis not in AXES:
                raise ScenarioError(f"{at}unknown axis '{axis}'; valid: "
                                    f"{', '.join(AXES + tuple(_SHORTCUTS))}")
            index = AXES.index(axis)
            if index in rows:
                raise ScenarioError(f"{at}axis '{axis}' given twice")
            rows.append(index)
    if not rows:
        raise ScenarioError(f"{at}no axes selected")
    return tuple(sorted(rows))


@dataclass
class EndEffectorTask:
    """One end-effector following a reference trajectory.

    Attributes:
        frame: Name of the end-effector frame in the model; ``None`` takes the tip frame of
            the arm with the same index as the task (see :func:`resolve_tasks`).
        trajectory: Its reference.
        axes: Tracked axes (see module docstring); default x and y (the planar robot).
        offset: Point tracked, in ``frame``'s axes [m]; zero tracks the frame origin.
    """

    frame: str | None
    trajectory: Trajectory
    axes: Sequence[str] | str = ("x", "y")
    offset: Sequence[float] = (0.0, 0.0, 0.0)
    rows: tuple[int, ...] = field(init=False)

    def __post_init__(self) -> None:
        if self.frame is not None and not isinstance(self.frame, str):
            raise ScenarioError(f"task: frame must be a frame name (a string) or None, got "
                                f"{self.frame!r}")
        where = f"task '{self.frame}'" if self.frame is not None else "task (arm tip)"
        if not isinstance(self.trajectory, Trajectory):
            raise ScenarioError(f"{where}: trajectory must be a Trajectory (sr.Line, sr.Hold, "
                                f"sr.Spline, sr.FunctionTrajectory, ...), got "
                                f"{self.trajectory!r}")
        if not (isinstance(self.axes, str) or (isinstance(self.axes, Sequence)
                                               and all(isinstance(a, str) for a in self.axes))):
            raise ScenarioError(f"{where}: axes must be axis names ({', '.join(AXES)}) or "
                                f"shortcuts ({', '.join(_SHORTCUTS)}), got {self.axes!r}")
        self.rows = parse_axes(self.axes, where)
        self.offset = tuple(vector3(self.offset, f"{where}: offset").tolist())
        if hasattr(self.trajectory, "task_label"):  # FunctionTrajectory: name the task
            self.trajectory.task_label = where
        if self.tracks_orientation and not self.trajectory.has_orientation:
            raise ScenarioError(f"{where}: orientation axes are tracked but the trajectory has "
                                "no orientation")

    @property
    def tracks_orientation(self) -> bool:
        """Whether any rotational axis is tracked."""
        return any(r >= 3 for r in self.rows)

    @property
    def tracks_full_orientation(self) -> bool:
        """Whether all three rotational axes are tracked (the orientation itself).

        With only some of them, the task prescribes those components of the world angular
        velocity; they do not integrate to an orientation in 3-D.
        """
        return all(r in self.rows for r in (3, 4, 5))


def resolve_tasks(robot: Robot, tasks: Sequence[EndEffectorTask],
                  source: str = "scenario") -> list[EndEffectorTask]:
    """Tasks with every missing frame replaced by the tip frame of the arm of the same index.

    Raises:
        ScenarioError: If a task without frame has no arm of its index, or two tasks have
            the same frame.
        ModelError: If that arm branches (no unique tip).
    """
    out: list[EndEffectorTask] = []
    first: dict[str, int] = {}
    for i, task in enumerate(tasks):
        if task.frame is None:
            if i >= len(robot.arms):
                raise ScenarioError(f"{source}: tasks[{i}].frame: not given and the robot has "
                                    f"only {len(robot.arms)} arms "
                                    f"({', '.join(a.name for a in robot.arms)})")
            task = replace(task, frame=robot.default_end_effectors()[i])
            note = robot.tip_notes.get(robot.arms[i].name)
            if note:
                warnings.warn(f"{source}: tasks[{i}]: {note}", SpaceRobotWarning, stacklevel=2)
        frame = str(task.frame)
        if frame in first:
            raise ScenarioError(f"{source}: tasks[{i}].frame: '{frame}' is the frame of "
                                f"tasks[{first[frame]}] too; give each end-effector one "
                                "task (its axes choose what is tracked)")
        first[frame] = i
        out.append(task)
    return out
