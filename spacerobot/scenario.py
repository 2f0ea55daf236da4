"""Scenarios: robot, tasks, loads, time grid, momentum mode and initial state.

A scenario is a TOML file (see ``spacerobot/scenarios/*.toml`` and the README for the
format) or a :class:`Scenario` built in Python. Built-in scenarios are the TOML files
shipped in the package (``paper-1``, ``paper-2``, ``paper-3``). Every key is checked:
an unknown key, a wrong type, a vector of the wrong length or a non-finite number is a
:class:`ScenarioError` naming the file and the key.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._validate import read_toml, vector3
from .errors import ScenarioError, UnknownScenario
from .loads import EXPRESSED_IN, Load
from .planner import MOMENTUM_MODES, grid_size
from .profiles import Profile, Table, profile_from_table
from .redundancy import Posture
from .robot import RobotOptions
from .tasks import AXES, EndEffectorTask, parse_axes
from .trajectories import FunctionTrajectory, Hold, Line, Spline, Trajectory, import_function

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
#: Default target of the replayed end-effector error from the integration [m].
DEFAULT_TOLERANCE = 2e-8
#: Default largest internal step [s] (the replay's half steps). With longer steps the
#: error approaches the tolerance while the estimates stay below it: on paper-1..3 at a
#: tolerance of 1e-6 m, replay errors up to 5.5e-8, 2.6e-7, 5.2e-7 m at 0.02, 0.03, 0.04 s.
DEFAULT_MAX_STEP = 0.02



@dataclass
class InitialState:
    """Initial state of a scenario.

    Attributes:
        base_position: Satellite position [m].
        base_rpy: Satellite roll, pitch, yaw [rad].
        momentum: Initial system momentum ``[P; L]`` about the world origin
            [kg·m/s, kg·m²/s]; the initial velocities follow from it and the tasks.
        joints: Initial joint values [rad]; when ``None`` they come from inverse kinematics.
        ik_seed: Seed of the inverse kinematics (chooses the branch, e.g. elbow up/down).
    """

    base_position: Sequence[float] = (0.0, 0.0, 0.0)
    base_rpy: Sequence[float] = (0.0, 0.0, 0.0)
    momentum: Sequence[float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    joints: Sequence[float] | None = None
    ik_seed: Sequence[float] | None = None

    def __post_init__(self) -> None:
        self.base_position = tuple(vector3(self.base_position, "initial.base_position"))
        self.base_rpy = tuple(vector3(self.base_rpy, "initial.base_rpy"))
        h0 = np.asarray(self.momentum, dtype=float)
        if h0.shape != (6,) or not np.isfinite(h0).all():
            raise ScenarioError(
                f"initial.momentum: expected 6 finite numbers [P; L], got {list(self.momentum)}"
            )
        self.momentum = tuple(h0.tolist())
        for key in ("joints", "ik_seed"):
            value = getattr(self, key)
            if value is not None:
                arr = np.asarray(value, dtype=float)
                if arr.ndim != 1 or not np.isfinite(arr).all():
                    raise ScenarioError(f"initial.{key}: expected finite numbers, got {value}")
                setattr(self, key, tuple(arr.tolist()))


@dataclass
class Scenario:
    """Everything a run needs.

    Attributes:
        name: Short name.
        robot: URDF path or built-in model name.
        tasks: End-effector tasks.
        loads: External loads.
        duration: Length of the manoeuvre [s].
        dt: Time step of the output grid [s].
        momentum: ``"considered"`` or ``"ignored"``.
        initial: Initial state.
        description: One line of text.
        max_condition: Singularity threshold of the planner.
        max_drift: Largest deviation of the plan from the references [m, rad].
        check_joint_limits: Stop with :class:`JointLimitError` when the plan leaves the
            URDF's joint position limits.
        tolerance: Target of the replayed end-effector error over the run [m], a quarter
            for the plan and the rest for the replay; their internal steps adapt to it
            (``None``: fixed steps of ``dt``).
        max_step: Largest internal step [s] (``None``: :data:`DEFAULT_MAX_STEP`).
        source: The TOML file it came from, if any.
        redundancy: Null-space objective for redundant task systems
            (:class:`~spacerobot.redundancy.Posture`), or ``None`` for minimum-norm rates.
        robot_options: How the robot file is loaded (satellite link, strict, package
            folders, xacro arguments).
    """

    name: str
    robot: str | Path
    tasks: list[EndEffectorTask]
    loads: list[Load] = field(default_factory=list)
    duration: float = 5.0
    dt: float = 1e-3
    momentum: str = "considered"
    initial: InitialState = field(default_factory=InitialState)
    description: str = ""
    max_condition: float = 1e6
    max_drift: float = 1e-4
    check_joint_limits: bool = True
    tolerance: float | None = DEFAULT_TOLERANCE
    max_step: float | None = None
    source: Path | None = None
    redundancy: Posture | None = None
    robot_options: RobotOptions = field(default_factory=RobotOptions)

    @property
    def internal_max_step(self) -> float | None:
        """The largest internal step in use [s] (``None`` with fixed steps)."""
        if self.tolerance is None:
            return None
        return self.max_step if self.max_step is not None else DEFAULT_MAX_STEP

    def with_options(self, momentum: str | None = None, dt: float | None = None) -> Scenario:
        """Copy with another momentum mode and/or time step."""
        out = copy.copy(self)
        if momentum is not None:
            if momentum not in MOMENTUM_MODES:
                raise ScenarioError(
                    f"momentum mode '{momentum}' unknown; valid: {', '.join(MOMENTUM_MODES)}"
                )
            out.momentum = momentum
        if dt is not None:
            out.dt = _positive(dt, "dt", "options")
            _check_grid(out.duration, out.dt, f"{self.source or self.name}: dt (option)")
        return out

    def to_dict(self) -> dict[str, Any]:
        """The scenario as a TOML-like table (what :func:`scenario_from_dict` reads).

        Time-dependent loads given as Python callables are recorded by name only.
        """
        initial: dict[str, Any] = {
            "base_position": [float(x) for x in self.initial.base_position],
            "base_rpy": [float(x) for x in self.initial.base_rpy],
            "momentum": [float(x) for x in self.initial.momentum],
        }
        for key in ("joints", "ik_seed"):
            value = getattr(self.initial, key)
            if value is not None:
                initial[key] = [float(x) for x in value]
        tasks = []
        for task in self.tasks:
            entry: dict[str, Any] = {
                "axes": [AXES[r] for r in task.rows],
                "offset": list(task.offset),
                "trajectory": _trajectory_table(task.trajectory),
            }
            if task.frame is not None:
                entry["frame"] = task.frame
            tasks.append(entry)
        loads = []
        for load in self.loads:
            entry = {"name": load.name, "frame": load.frame}
            entry["point"] = load.point if isinstance(load.point, str) else list(
                map(float, load.point))
            for key in ("force", "moment"):
                value = getattr(load, key)
                entry[key] = _load_vector_table(value)
            entry["expressed_in"] = load.expressed_in
            loads.append(entry)
        robot = str(self.robot)
        planner: dict[str, Any] = {"max_condition": float(self.max_condition),
                                   "max_drift": float(self.max_drift),
                                   "check_joint_limits": bool(self.check_joint_limits),
                                   "fixed_step": self.tolerance is None}
        if self.tolerance is not None:
            planner["tolerance"] = float(self.tolerance)
        if self.max_step is not None:
            planner["max_step"] = float(self.max_step)
        if self.redundancy is not None:
            planner["posture"] = self.redundancy.to_dict()
        out = {
            "name": self.name, "description": self.description, "robot": robot,
            "duration": float(self.duration), "dt": float(self.dt), "momentum": self.momentum,
            "initial": initial, "tasks": tasks, "loads": loads, "planner": planner,
        }
        options = self.robot_options.to_dict()
        if options:
            out["robot_options"] = options
        return out


def _load_vector_table(value: Any) -> Any:
    """A load's force or moment as written in a scenario table."""
    if isinstance(value, Profile):
        try:
            return value.to_dict()
        except NotImplementedError:  # a table built in Python: no file to point to
            pass
    if callable(value):
        return f"<callable {getattr(value, '__name__', type(value).__name__)}>"
    return [float(x) for x in value]


def _trajectory_table(trajectory: Trajectory) -> dict[str, Any]:
    try:
        return trajectory.to_dict()
    except NotImplementedError:  # a user's own Trajectory subclass: recorded by name
        return {"type": f"<{type(trajectory).__name__} (Python)>"}


# -- the TOML reader --------------------------------------------------------------------------
_TOP = {"name", "description", "robot", "duration", "dt", "momentum", "initial", "tasks",
        "loads", "planner", "robot_options"}
_ROBOT_OPTIONS = {"base", "strict", "package_dirs", "xacro_args"}
_INITIAL = {"base_position", "base_rpy", "momentum", "joints", "ik_seed"}
_TASK = {"frame", "axes", "offset", "trajectory"}
_TRAJ = {
    "line": {"type", "start", "end", "t_accel", "t_cruise", "t_decel", "t_start", "start_rpy",
             "end_rpy"},
    "hold": {"type", "position", "rpy"},
    "spline": {"type", "waypoints"},
    "function": {"type", "file", "module", "function", "orientation"},
}
_WAYPOINT = {"t", "position", "rpy", "quaternion"}
_LOAD = {"name", "frame", "point", "force", "moment", "expressed_in"}
_PLANNER = {"max_condition", "max_drift", "check_joint_limits", "posture", "tolerance",
            "fixed_step", "max_step"}
_POSTURE = {"gain", "joints"}


class _Reader:
    """Typed access to a TOML table with key paths in the error messages."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, message: str) -> ScenarioError:
        return ScenarioError(f"{self.source}: {key}: {message}")

    def keys(self, table: Any, allowed: set[str], path: str) -> dict[str, Any]:
        if not isinstance(table, dict):
            raise self.fail(path or "(top level)", "expected a table")
        for key in table:
            if key not in allowed:
                where = f"{path}.{key}" if path else key
                raise self.fail(where, f"unknown key; valid keys: {', '.join(sorted(allowed))}")
        return table

    def number(self, table: dict, key: str, path: str, default: float | None = None) -> float:
        where = f"{path}.{key}" if path else key
        if key not in table:
            if default is None:
                raise self.fail(where, "missing")
            return default
        value = table[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise self.fail(where, f"non-finite number {value}")
        return float(value)

    def vector(self, table: dict, key: str, path: str, size: int | None,
               default: Sequence[float] | None = None) -> list[float] | None:
        where = f"{path}.{key}" if path else key
        if key not in table:
            if default is None and size is not None:
                raise self.fail(where, "missing")
            return None if default is None else list(default)
        value = table[key]
        if not isinstance(value, list) or any(
            isinstance(x, bool) or not isinstance(x, (int, float)) for x in value
        ):
            raise self.fail(where, f"expected a list of numbers, got {value!r}")
        if size is not None and len(value) != size:
            raise self.fail(where, f"expected {size} numbers, got {len(value)}")
        if not all(math.isfinite(x) for x in value):
            raise self.fail(where, f"non-finite number in {value}")
        return [float(x) for x in value]

    def vec(self, table: dict, key: str, path: str, size: int,
            default: Sequence[float] | None = None) -> list[float]:
        """A required (or defaulted) vector of ``size`` numbers."""
        out = self.vector(table, key, path, size, default)
        if out is None:  # pragma: no cover - vector() raises for a missing required key
            raise self.fail(f"{path}.{key}" if path else key, "missing")
        return out

    def string(self, table: dict, key: str, path: str, default: str | None = None) -> str:
        where = f"{path}.{key}" if path else key
        if key not in table:
            if default is None:
                raise self.fail(where, "missing")
            return default
        if not isinstance(table[key], str):
            raise self.fail(where, f"expected a string, got {table[key]!r}")
        return table[key]


def _positive(value: float, key: str, source: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value <= 0:
        raise ScenarioError(f"{source}: {key}: must be a finite number > 0, got {value!r}")
    return float(value)


def _check_grid(duration: float, dt: float, where: str) -> None:
    try:
        grid_size(duration, dt)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc}") from None


def _trajectory(r: _Reader, table: Any, path: str, base_dir: Path | None = None) -> Trajectory:
    if not isinstance(table, dict):
        raise r.fail(path, "expected a table")
    kind = r.string(table, "type", path)
    if kind not in _TRAJ:
        raise r.fail(f"{path}.type", f"unknown trajectory type '{kind}'; valid: {', '.join(_TRAJ)}")
    r.keys(table, _TRAJ[kind], path)
    try:
        if kind == "spline":
            return _spline(r, table, path)
        if kind == "function":
            return _function(r, table, path, base_dir)
        if kind == "line":
            for key in ("t_accel", "t_cruise", "t_decel", "t_start"):
                if key in table and r.number(table, key, path) < 0:
                    raise r.fail(f"{path}.{key}", f"must be ≥ 0, got {table[key]}")
            return Line(
                r.vec(table, "start", path, 3), r.vec(table, "end", path, 3),
                r.number(table, "t_accel", path), r.number(table, "t_cruise", path),
                r.number(table, "t_decel", path), r.number(table, "t_start", path, 0.0),
                r.vector(table, "start_rpy", path, 3, None) if "start_rpy" in table else None,
                r.vector(table, "end_rpy", path, 3, None) if "end_rpy" in table else None,
            )
        return Hold(
            r.vec(table, "position", path, 3),
            r.vector(table, "rpy", path, 3, None) if "rpy" in table else None,
        )
    except ScenarioError as exc:
        if str(exc).startswith(r.source):
            raise
        raise r.fail(path, str(exc)) from exc


def _spline(r: _Reader, table: dict, path: str) -> Spline:
    """``type = "spline"``: ``waypoints = [{t, position, rpy | quaternion}, ...]``."""
    waypoints = table.get("waypoints")
    if not isinstance(waypoints, list) or len(waypoints) < 2:
        raise r.fail(f"{path}.waypoints", "expected a list of at least 2 tables "
                                          "{ t = ..., position = [...] }")
    times: list[float] = []
    positions: list[list[float]] = []
    rotations: list[np.ndarray | None] = []
    for i, wp in enumerate(waypoints):
        where = f"{path}.waypoints[{i}]"
        r.keys(wp, _WAYPOINT, where)
        times.append(r.number(wp, "t", where))
        positions.append(r.vec(wp, "position", where, 3))
        if "rpy" in wp and "quaternion" in wp:
            raise r.fail(where, "give either 'rpy' or 'quaternion', not both")
        if "rpy" in wp:
            rotations.append(np.asarray(r.vec(wp, "rpy", where, 3)))
        elif "quaternion" in wp:
            quat = np.asarray(r.vec(wp, "quaternion", where, 4))
            norm = float(np.linalg.norm(quat))
            if abs(norm - 1.0) > 1e-3:
                raise r.fail(f"{where}.quaternion", f"norm {norm:.6g}; expected a unit "
                                                    "quaternion [qx, qy, qz, qw]")
            import pinocchio as pin

            x, y, z, w = quat / norm
            rotations.append(pin.Quaternion(w, x, y, z).toRotationMatrix())
        else:
            rotations.append(None)
    given = [rot is not None for rot in rotations]
    if any(given) and not all(given):
        i = given.index(not given[0])
        raise r.fail(f"{path}.waypoints[{i}]", "give an orientation ('rpy' or 'quaternion') "
                                               "on every waypoint or on none")
    return Spline(times, positions, [rot for rot in rotations if rot is not None]
                  if all(given) else None)


def _function(r: _Reader, table: dict, path: str, base_dir: Path | None) -> FunctionTrajectory:
    """``type = "function"``: ``file`` (or ``module``), ``function``, ``orientation``."""
    name = r.string(table, "function", path)
    orientation = table.get("orientation", False)
    if not isinstance(orientation, bool):
        raise r.fail(f"{path}.orientation", f"expected true or false, got {orientation!r}")
    if ("file" in table) == ("module" in table):
        raise r.fail(path, "give either 'file' (a .py path) or 'module' (an importable name)")
    spec: dict[str, str]
    if "file" in table:
        file = Path(r.string(table, "file", path))
        if not file.is_absolute():
            file = (base_dir if base_dir is not None else Path.cwd()) / file
        file = file.resolve()
        func = import_function(name, file=file, where=f"{r.source}: {path}")
        spec = {"file": str(file), "function": name}
    else:
        module = r.string(table, "module", path)
        func = import_function(name, module=module, where=f"{r.source}: {path}")
        spec = {"module": module, "function": name}
    return FunctionTrajectory(func, orientation=orientation, name=name, spec=spec)


def _load_vector(r: _Reader, load: dict, key: str, path: str,
                 base_dir: Path | None) -> Any:
    """A load's ``force`` or ``moment``: 3 numbers or a profile table."""
    value = load.get(key)
    if isinstance(value, dict):
        return profile_from_table(value, f"{r.source}: {path}.{key}", base_dir)
    return r.vec(load, key, path, 3, (0.0, 0.0, 0.0))


def scenario_from_dict(data: dict[str, Any], source: str = "scenario",
                       base_dir: Path | None = None) -> Scenario:
    """Build a :class:`Scenario` from a parsed TOML table.

    Args:
        data: The table.
        source: Name used in error messages (the file path).
        base_dir: Folder that relative paths (robot, load tables, trajectory files) are
            resolved against; relative table and trajectory paths use the current
            directory when it is ``None``.

    Raises:
        ScenarioError: On any invalid key or value.
    """
    r = _Reader(source)
    r.keys(data, _TOP, "")
    robot = r.string(data, "robot", "")
    if not robot.strip():
        raise r.fail("robot", "empty; give a URDF path or a built-in model name")
    if Path(robot).suffix and not Path(robot).is_absolute() and base_dir is not None:
        robot_ref: str | Path = (base_dir / robot).resolve()
    else:
        robot_ref = robot
    robot_options = _robot_options(r, data.get("robot_options", {}), base_dir)
    momentum = r.string(data, "momentum", "", "considered")
    if momentum not in MOMENTUM_MODES:
        raise r.fail("momentum", f"unknown mode '{momentum}'; valid: {', '.join(MOMENTUM_MODES)}")
    duration = r.number(data, "duration", "")
    dt = r.number(data, "dt", "", 1e-3)
    for key, value in (("duration", duration), ("dt", dt)):
        if value <= 0:
            raise r.fail(key, f"must be > 0, got {value}")
    _check_grid(duration, dt, f"{source}: dt")

    initial_table = r.keys(data.get("initial", {}), _INITIAL, "initial")
    initial = InitialState(
        base_position=r.vec(initial_table, "base_position", "initial", 3, (0.0, 0.0, 0.0)),
        base_rpy=r.vec(initial_table, "base_rpy", "initial", 3, (0.0, 0.0, 0.0)),
        momentum=r.vec(initial_table, "momentum", "initial", 6, (0.0,) * 6),
        joints=r.vector(initial_table, "joints", "initial", None),
        ik_seed=r.vector(initial_table, "ik_seed", "initial", None),
    )
    if initial.joints is not None and initial.ik_seed is not None:
        raise r.fail("initial", "give either 'joints' or 'ik_seed', not both")

    tasks_table = data.get("tasks")
    if not isinstance(tasks_table, list) or not tasks_table:
        raise r.fail("tasks", "expected at least one [[tasks]] table")
    tasks = []
    for i, task in enumerate(tasks_table):
        path = f"tasks[{i}]"
        r.keys(task, _TASK, path)
        axes = task.get("axes", ["x", "y"])
        if isinstance(axes, str):
            axes = [axes]
        if not isinstance(axes, list) or not all(isinstance(a, str) for a in axes):
            raise r.fail(f"{path}.axes", f"expected a list of axis names, got {axes!r}")
        parse_axes(axes, f"{source}: {path}.axes")
        if "trajectory" not in task:
            raise r.fail(f"{path}.trajectory", "missing")
        try:
            tasks.append(EndEffectorTask(
                frame=r.string(task, "frame", path) if "frame" in task else None,
                trajectory=_trajectory(r, task["trajectory"], f"{path}.trajectory", base_dir),
                axes=axes,
                offset=r.vec(task, "offset", path, 3, (0.0, 0.0, 0.0)),
            ))
        except ScenarioError as exc:
            if str(exc).startswith(source):
                raise
            raise r.fail(path, str(exc)) from exc

    loads = []
    loads_table = data.get("loads", [])
    if not isinstance(loads_table, list):
        raise r.fail("loads", "expected [[loads]] tables")
    for i, load in enumerate(loads_table):
        path = f"loads[{i}]"
        r.keys(load, _LOAD, path)
        point: Any = load.get("point", [0.0, 0.0, 0.0])
        if isinstance(point, str):
            if point != "com":
                raise r.fail(f"{path}.point", f"expected 3 numbers or 'com', got '{point}'")
        else:
            point = r.vec(load, "point", path, 3, (0.0, 0.0, 0.0))
        expressed_in = r.string(load, "expressed_in", path, "world")
        if expressed_in not in EXPRESSED_IN:
            raise r.fail(f"{path}.expressed_in", f"unknown '{expressed_in}'; valid: "
                                                 f"{', '.join(EXPRESSED_IN)}")
        force = _load_vector(r, load, "force", path, base_dir)
        moment = _load_vector(r, load, "moment", path, base_dir)
        for key, value in (("force", force), ("moment", moment)):
            if isinstance(value, Table) and not (value.times[0] <= 0.0
                                                 and value.times[-1] >= duration):
                raise r.fail(f"{path}.{key}.file", f"table '{value.file}' covers t = "
                             f"{value.times[0]:g} .. {value.times[-1]:g} s; the scenario "
                             f"needs 0 .. {duration:g} s")
        loads.append(Load(
            frame=r.string(load, "frame", path),
            force=force,
            moment=moment,
            point=point,
            name=r.string(load, "name", path, ""),
            expressed_in=expressed_in,
        ))

    planner = r.keys(data.get("planner", {}), _PLANNER, "planner")
    max_condition = r.number(planner, "max_condition", "planner", 1e6)
    if max_condition <= 1:
        raise r.fail("planner.max_condition", f"must be > 1, got {max_condition}")
    check_limits = planner.get("check_joint_limits", True)
    if not isinstance(check_limits, bool):
        raise r.fail("planner.check_joint_limits", f"expected true or false, got {check_limits!r}")
    max_drift = r.number(planner, "max_drift", "planner", 1e-4)
    if max_drift <= 0:
        raise r.fail("planner.max_drift", f"must be > 0, got {max_drift}")
    fixed = planner.get("fixed_step", False)
    if not isinstance(fixed, bool):
        raise r.fail("planner.fixed_step", f"expected true or false, got {fixed!r}")
    tolerance: float | None = r.number(planner, "tolerance", "planner", DEFAULT_TOLERANCE)
    if tolerance is not None and tolerance <= 0:
        raise r.fail("planner.tolerance", f"must be > 0, got {tolerance}")
    if fixed:
        if "tolerance" in planner:
            raise r.fail("planner.tolerance", "not used with fixed_step = true (remove one)")
        tolerance = None
    max_step: float | None = None
    if "max_step" in planner:
        max_step = r.number(planner, "max_step", "planner")
        if max_step <= 0:
            raise r.fail("planner.max_step", f"must be > 0, got {max_step}")
    redundancy = None
    if "posture" in planner:
        posture = r.keys(planner["posture"], _POSTURE, "planner.posture")
        gain = r.number(posture, "gain", "planner.posture")
        if gain <= 0:
            raise r.fail("planner.posture.gain", f"must be > 0 [1/s], got {gain}")
        redundancy = Posture(gain, r.vector(posture, "joints", "planner.posture", None))
    return Scenario(
        name=r.string(data, "name", "", Path(source).stem),
        robot=robot_ref,
        tasks=tasks,
        loads=loads,
        duration=duration,
        dt=dt,
        momentum=momentum,
        initial=initial,
        description=r.string(data, "description", "", ""),
        max_condition=max_condition,
        max_drift=max_drift,
        check_joint_limits=check_limits,
        tolerance=tolerance,
        max_step=max_step,
        redundancy=redundancy,
        robot_options=robot_options,
    )


def _robot_options(r: _Reader, table: Any, base_dir: Path | None) -> RobotOptions:
    """``[robot_options]``: ``base``, ``strict``, ``package_dirs``, ``xacro_args``."""
    table = r.keys(table, _ROBOT_OPTIONS, "robot_options")
    base = r.string(table, "base", "robot_options") if "base" in table else None
    strict = table.get("strict", False)
    if not isinstance(strict, bool):
        raise r.fail("robot_options.strict", f"expected true or false, got {strict!r}")
    dirs = table.get("package_dirs", [])
    if not isinstance(dirs, list) or not all(isinstance(d, str) for d in dirs):
        raise r.fail("robot_options.package_dirs", f"expected a list of folders, got {dirs!r}")
    if base_dir is not None:
        dirs = [str((base_dir / d).resolve()) if not Path(d).is_absolute() else d
                for d in dirs]
    args = table.get("xacro_args", {})
    if not isinstance(args, dict) or not all(isinstance(v, (str, int, float))
                                             and not isinstance(v, bool)
                                             for v in args.values()):
        raise r.fail("robot_options.xacro_args", "expected a table of name = value "
                                                 f"(strings or numbers), got {args!r}")
    return RobotOptions(base=base, strict=strict, package_dirs=tuple(dirs),
                        xacro_args=tuple((str(k), str(v)) for k, v in args.items()))


def builtin_scenarios() -> dict[str, Path]:
    """Built-in scenario names and their TOML files."""
    return {p.stem: p for p in sorted(SCENARIO_DIR.glob("*.toml"))}


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name, or a scenario TOML file.

    Raises:
        UnknownScenario: If it is neither a built-in name nor an existing file.
        ScenarioError: If the file is not valid TOML or not a valid scenario.
    """
    builtins = builtin_scenarios()
    key = str(name_or_path)
    path = builtins.get(key, Path(name_or_path))
    if not path.is_file():
        raise UnknownScenario(key, builtins)
    data = read_toml(path, ScenarioError)
    scenario = scenario_from_dict(data, source=str(path), base_dir=path.parent)
    scenario.source = path.resolve()
    return scenario


def initial_base(initial: InitialState) -> tuple[np.ndarray, np.ndarray]:
    """Base position [m] and rotation matrix of an initial state."""
    import pinocchio as pin

    return np.asarray(initial.base_position, float), pin.rpy.rpyToMatrix(
        np.asarray(initial.base_rpy, float)
    )
