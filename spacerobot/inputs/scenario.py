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

from .._validate import check_nesting, read_toml, vector3
from ..errors import ScenarioError, UnknownScenario
from ..integrate.limits import (
    DEFAULT_MAX_STEPS,
    WorkLimits,
    check_frequency,
    check_max_step,
    check_tolerance,
)
from ..model.robot import RobotOptions
from ..motion.loads import Load
from ..motion.profiles import Profile, Table
from ..motion.tasks import AXES, EndEffectorTask
from ..motion.trajectories import Trajectory
from ..physics.limits import Limits
from ..physics.plant import (
    BodyError,
    ControllerSpec,
    LoadError,
    Perturbation,
    ReplaySpec,
    StartError,
)
from ..planning.planner import MOMENTUM_MODES, grid_size
from ..planning.redundancy import Posture
from .schema import validate_scenario
from .tables import PROFILES, TRAJECTORIES, BuildContext, build

SCENARIO_DIR = Path(__file__).resolve().parents[1] / "scenarios"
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
        max_step: Largest internal step [s] (``None``: :data:`DEFAULT_MAX_STEP`; a run that
            misses its tolerance with it is re-run with smaller steps).
        damping: Damping of least-squares (redundant) solves: a number [m/s per rad/s],
            or ``"auto"`` (reduced where it would cost the tolerance).
        strict_accuracy: A run that misses its tolerance is an error, not a warning.
        warn_condition: A plan whose generalized Jacobian's condition number passes this
            warns (near a singularity).
        source: The TOML file it came from, if any.
        redundancy: Null-space objective for redundant task systems
            (:class:`~spacerobot.planning.redundancy.Posture`), or ``None`` for minimum-norm rates.
        robot_options: How the robot file is loaded (satellite link, strict, package
            folders, xacro arguments).
        max_steps: Largest number of internal and rejected steps of the plan and of the
            replay (each; see :mod:`spacerobot.integrate.limits`).
        timeout: Wall-time limit of the run [s] (``None``: none).
        limits: Actuator limits given instead of the URDF's (``None``: the URDF's).
        replay: How the replay's plant differs from the plan, and its feedback
            (``None``: the plan's model, loads and start, open loop).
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
    damping: float | str = "auto"
    strict_accuracy: bool = False
    warn_condition: float = 1e3
    source: Path | None = None
    redundancy: Posture | None = None
    robot_options: RobotOptions = field(default_factory=RobotOptions)
    max_steps: int = DEFAULT_MAX_STEPS
    timeout: float | None = None

    @property
    def work_limits(self) -> WorkLimits:
        """The limits of this run's work (steps, wall time)."""
        return WorkLimits(self.max_steps, self.timeout)

    def check_limits(self, where: str | None = None) -> None:
        """Refuse limits and settings no integration can meet, before anything runs.

        The tolerance floor, ``max_steps`` ≥ 1, ``timeout`` > 0, the ``max_step`` floor
        (``duration / max_steps``), a fixed-step run within ``max_steps``, and sine loads
        whose periods fit in ``max_steps`` (:mod:`spacerobot.integrate.limits`).

        Raises:
            ScenarioError: ``SOURCE: planner.KEY: ...`` (one line, naming the floor).
        """
        where = where or str(self.source or self.name)
        n = self.max_steps
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ScenarioError(f"{where}: planner.max_steps: expected a whole number ≥ 1, "
                                f"got {n!r}")
        if self.timeout is not None:
            _positive(self.timeout, "planner.timeout", where)
        try:
            if self.tolerance is not None:
                check_tolerance(self.tolerance, "planner.tolerance")
                if self.max_step is not None:
                    check_max_step(self.max_step, self.duration, n, "planner.max_step")
            elif self.duration / self.dt > n:
                raise ValueError(f"planner.fixed_step: {self.duration / self.dt:.6g} steps of "
                                 f"dt = {self.dt:g} s are more than max_steps = {n}")
            for k, load in enumerate(self.loads):
                for key in ("force", "moment"):
                    f = getattr(getattr(load, key), "frequency", None)
                    if isinstance(f, (int, float)) and f > 0:
                        check_frequency(f, self.duration, n, f"loads[{k}].{key}.frequency")
        except ValueError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
    limits: Limits | None = None
    replay: ReplaySpec | None = None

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
        initial = _initial_table(self.initial)
        tasks = []
        for task in self.tasks:
            entry: dict[str, Any] = {
                "axes": [AXES[r] for r in task.rows],
                "offset": list(task.offset),
                "trajectory": trajectory_table(task.trajectory),
            }
            if task.frame is not None:
                entry["frame"] = task.frame
            tasks.append(entry)
        loads = [load_table(load) for load in self.loads]
        robot = str(self.robot)
        planner: dict[str, Any] = {"max_condition": float(self.max_condition),
                                   "max_drift": float(self.max_drift),
                                   "check_joint_limits": bool(self.check_joint_limits),
                                   "fixed_step": self.tolerance is None}
        if self.tolerance is not None:
            planner["tolerance"] = float(self.tolerance)
        if self.max_step is not None:
            planner["max_step"] = float(self.max_step)
        if self.damping != "auto":  # (the defaults are left out: the same run hashes)
            planner["damping"] = float(self.damping)
        if self.strict_accuracy:
            planner["strict_accuracy"] = True
        if self.warn_condition != 1e3:
            planner["warn_condition"] = float(self.warn_condition)
        if self.redundancy is not None:
            planner["posture"] = self.redundancy.to_dict()
        if self.max_steps != DEFAULT_MAX_STEPS:
            planner["max_steps"] = int(self.max_steps)
        if self.timeout is not None:
            planner["timeout"] = float(self.timeout)
        out = {
            "name": self.name, "description": self.description, "robot": robot,
            "duration": float(self.duration), "dt": float(self.dt), "momentum": self.momentum,
            "initial": initial, "tasks": tasks, "loads": loads, "planner": planner,
        }
        options = self.robot_options.to_dict()
        if options:
            out["robot_options"] = options
        if self.limits is not None:
            out["limits"] = self.limits.to_dict()
        if self.replay is not None:
            out["replay"] = self.replay.to_dict(load_table)
        return out


def _initial_table(initial: InitialState) -> dict[str, Any]:
    """An initial state as written in a scenario table."""
    out: dict[str, Any] = {
        "base_position": [float(x) for x in initial.base_position],
        "base_rpy": [float(x) for x in initial.base_rpy],
        "momentum": [float(x) for x in initial.momentum],
    }
    for key in ("joints", "ik_seed"):
        value = getattr(initial, key)
        if value is not None:
            out[key] = [float(x) for x in value]
    return out


def load_table(load: Load) -> dict[str, Any]:
    """A load as written in a scenario table."""
    entry: dict[str, Any] = {"name": load.name, "frame": load.frame}
    entry["point"] = load.point if isinstance(load.point, str) else list(map(float, load.point))
    for key in ("force", "moment"):
        entry[key] = load_vector_table(getattr(load, key))
    entry["expressed_in"] = load.expressed_in
    return entry


def load_vector_table(value: Any) -> Any:
    """A load's force or moment as written in a scenario table."""
    if isinstance(value, Profile):
        try:
            return value.to_dict()
        except NotImplementedError:  # a table built in Python: no file to point to
            pass
    if callable(value):
        return f"<callable {getattr(value, '__name__', type(value).__name__)}>"
    return [float(x) for x in value]


def trajectory_table(trajectory: Trajectory) -> dict[str, Any]:
    """A task's trajectory as written in a scenario table."""
    try:
        return trajectory.to_dict()
    except NotImplementedError:  # a user's own Trajectory subclass: recorded by name
        return {"type": f"<{type(trajectory).__name__} (Python)>"}


# -- from a validated file to the engine's objects ---------------------------------------------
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


def robot_ref(robot: str, base_dir: Path | None) -> str | Path:
    """A ``robot`` entry resolved: a relative file path against ``base_dir``, a name as is.

    Used for the scenario's ``robot`` and for ``replay.robot``.
    """
    if Path(robot).suffix and not Path(robot).is_absolute() and base_dir is not None:
        return (base_dir / robot).resolve()
    return robot


def task_of(task: Any, trajectory: Trajectory, where: str) -> EndEffectorTask:
    """The task of a validated ``[[tasks]]`` table with its built trajectory.

    Raises:
        ScenarioError: ``WHERE: ...``: what the task and its trajectory say together.
    """
    try:
        return EndEffectorTask(task.frame, trajectory, task.axes, task.offset)
    except ScenarioError as exc:
        raise ScenarioError(f"{where}: {exc}") from exc


def load_vector(value: Any, context: BuildContext, duration: float) -> Any:
    """A load's force or moment: 3 numbers as given, or its validated profile table built.

    Args:
        value: The validated value (a list, or a profile table model).
        context: Where it is (``loads[0].force``).
        duration: The scenario's duration [s] (a table profile must cover it).

    Raises:
        ScenarioError: The profile's builder's error, or a table that does not cover
            ``0 .. duration``.
    """
    if not isinstance(value, list):
        value = build(PROFILES, value, context)
    if isinstance(value, Table) and not (value.times[0] <= 0.0 and value.times[-1] >= duration):
        raise ScenarioError(
            f"{context.source}: {context.where}.file: table '{value.file}' covers t = "
            f"{value.times[0]:g} .. {value.times[-1]:g} s; the scenario needs "
            f"0 .. {duration:g} s")
    return value


def controller_of(c: Any, tolerance: float | None, source: str) -> ControllerSpec:
    """The replay's feedback of a validated ``[replay.controller]`` table.

    Raises:
        ScenarioError: A controller without the internal steps of a tolerance.
    """
    if c.type != "none" and tolerance is None:
        raise ScenarioError(f"{source}: replay.controller.type: '{c.type}' needs the "
                            "internal steps of a tolerance (remove planner.fixed_step)")
    return ControllerSpec(c.type, c.kp, c.kd, c.rate_hz, c.saturate, c.noise_joints,
                          c.noise_rates, c.seed)


def scenario_from_dict(data: dict[str, Any], source: str = "scenario",
                       base_dir: Path | None = None) -> Scenario:
    """Build a :class:`Scenario` from a parsed TOML table.

    The table is validated against :class:`spacerobot.inputs.schema.ScenarioTable`, then
    converted once into the engine's objects.

    Args:
        data: The table.
        source: Name used in error messages (the file path).
        base_dir: Folder that relative paths (robot, replay.robot, load tables, trajectory
            files) are resolved against; relative table and trajectory paths use the
            current directory when it is ``None``.

    Raises:
        ScenarioError: On any invalid key or value.
    """
    check_nesting(data, source, ScenarioError)
    table = validate_scenario(data, source)
    robot = robot_ref(table.robot, base_dir)
    _check_grid(table.duration, table.dt, f"{source}: dt")

    def context(where: str) -> BuildContext:
        return BuildContext(source, where, base_dir)

    tasks = []
    for i, task in enumerate(table.tasks):
        trajectory = build(TRAJECTORIES, task.trajectory, context(f"tasks[{i}].trajectory"))
        tasks.append(task_of(task, trajectory, f"{source}: tasks[{i}]"))

    def load_of(load: Any, where: str) -> Load:
        vectors = {key: load_vector(getattr(load, key), context(f"{where}.{key}"),
                                    table.duration) for key in ("force", "moment")}
        return Load(frame=load.frame, force=vectors["force"], moment=vectors["moment"],
                    point=load.point, name=load.name, expressed_in=load.expressed_in)

    loads = [load_of(load, f"loads[{i}]") for i, load in enumerate(table.loads)]

    planner = table.planner
    tolerance = None if planner.fixed_step else (
        planner.tolerance if planner.tolerance is not None else DEFAULT_TOLERANCE)
    posture = planner.posture
    # the table's values as model_dump() gives them, without building its serializer
    initial = {key: getattr(table.initial, key) for key in type(table.initial).model_fields}
    options = table.robot_options
    dirs = [str((base_dir / d).resolve()) if base_dir is not None and not Path(d).is_absolute()
            else d for d in options.package_dirs]
    limits = None if table.limits is None else Limits(table.limits.effort,
                                                      table.limits.velocity)
    replay = None
    if table.replay is not None:
        r = table.replay
        p = r.perturb
        errors = []
        for i, err in enumerate(r.loads):
            if err.frame is not None:
                errors.append(LoadError(name=err.name, extra=load_of(err, f"replay.loads[{i}]")))
            else:
                errors.append(LoadError(err.name, err.scale, tuple(err.force_bias),
                                        tuple(err.moment_bias)))
        controller = controller_of(r.controller, tolerance, source)
        replay = ReplaySpec(
            perturb=Perturbation(p.mass_scale, p.inertia_scale, tuple(p.com_offset),
                                 tuple(BodyError(b.link, b.mass_scale, b.inertia_scale,
                                                 tuple(b.com_offset)) for b in p.links)),
            loads=tuple(errors),
            start=StartError(tuple(r.start.base_position), tuple(r.start.base_rpy),
                             tuple(r.start.base_velocity),
                             None if r.start.joints is None else tuple(r.start.joints)),
            controller=controller,
            robot=None if r.robot is None else robot_ref(r.robot, base_dir))
    scenario = Scenario(
        name=table.name if table.name is not None else Path(source).stem,
        robot=robot,
        tasks=tasks,
        loads=loads,
        duration=table.duration,
        dt=table.dt,
        momentum=table.momentum,
        initial=InitialState(**initial),
        description=table.description,
        max_condition=planner.max_condition,
        max_drift=planner.max_drift,
        check_joint_limits=planner.check_joint_limits,
        tolerance=tolerance,
        max_step=planner.max_step,
        damping=planner.damping,
        strict_accuracy=planner.strict_accuracy,
        warn_condition=planner.warn_condition,
        redundancy=None if posture is None else Posture(posture.gain, posture.joints),
        robot_options=RobotOptions(base=options.base, strict=options.strict,
                                   package_dirs=tuple(dirs),
                                   xacro_args=tuple(options.xacro_args.items())),
        max_steps=planner.max_steps,
        timeout=planner.timeout,
        limits=limits,
        replay=replay,
    )
    scenario.check_limits(source)
    return scenario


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
