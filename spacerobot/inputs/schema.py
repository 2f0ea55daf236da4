"""The scenario file, described once: pydantic models of every table and key.

:func:`validate_scenario` checks a parsed TOML table against :class:`ScenarioTable` and
returns the validated model (or raises one-line :class:`ScenarioError`,
``FILE: key.path[0].sub: what is wrong``); :func:`spacerobot.inputs.scenario.scenario_from_dict`
then turns it into the objects the engine uses. What needs the robot (frame names, joint
counts) is checked later, against the loaded robot.

The trajectory and load-profile tables are tagged unions (on ``type``) of the types
registered in :mod:`spacerobot.inputs.tables`
(:func:`~spacerobot.inputs.tables.register_trajectory`,
:func:`~spacerobot.inputs.tables.register_profile`); the models are rebuilt when one is added.
The field types (:data:`Vec3`, :data:`Positive`, ...) and :class:`TableModel` are those of
:mod:`spacerobot.inputs.tables`, re-exported here for the authors of new types.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    AfterValidator,
    BeforeValidator,
    Discriminator,
    Field,
    PlainValidator,
    Tag,
    TypeAdapter,
    ValidationError,
    model_validator,
)

from ..errors import ScenarioError
from ..integrate.limits import DEFAULT_MAX_STEPS, check_tolerance
from ..motion import profiles as _profiles  # noqa: F401  (registers the built-in profile types)
from ..motion import trajectories as _trajectories  # noqa: F401  (registers the trajectory types)
from ..motion.loads import EXPRESSED_IN
from ..planning.planner import MOMENTUM_MODES
from .tables import (
    PROFILES,
    TRAJECTORIES,
    BuildContext,
    Finite,
    Floats,
    Kind,
    NonNegative,
    Positive,
    TableModel,
    Vec3,
    Vec4,
    Vec6,
    format_error,
    problem,
    register_profile,
    register_trajectory,
)

__all__ = [
    "BuildContext", "Finite", "Floats", "Kind", "NonNegative", "Positive", "TableModel", "Vec3",
    "Vec4", "Vec6", "ScenarioTable", "register_profile", "register_trajectory",
    "validate_scenario", "keys_at", "profile_adapter",
]


class _Union:
    """A field type: the tagged union of a registry's models, built when the schema is."""

    def __init__(self, registry: Any, expected: str, vector: bool = False) -> None:
        self.registry, self.expected, self.vector = registry, expected, vector

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> Any:
        if self.vector:  # 3 numbers or a profile table
            union = self.registry.union(
                self.expected, {"vector": Vec3},
                lambda v: "@vector" if isinstance(v, list) else None)
        else:
            union = self.registry.union(self.expected)
        return handler.generate_schema(union)


#: A trajectory table of any registered type.
TrajectoryField = Annotated[Any, _Union(TRAJECTORIES, "a table { type = ... }")]
#: A load's force or moment: 3 numbers or a profile table of any registered type.
LoadVectorField = Annotated[Any, _Union(PROFILES, "3 numbers or a profile table "
                                                  "{ type = ... }", vector=True)]


def _axes(value: list[str]) -> list[str]:
    from ..motion.tasks import parse_axes

    try:
        parse_axes(value, "")
    except ScenarioError as exc:
        raise problem(str(exc)) from None
    return value


#: Tracked axes: names or shortcuts (``"x"`` alone is ``["x"]``).
Axes = Annotated[list[str], BeforeValidator(lambda v: [v] if isinstance(v, str) else v),
                 AfterValidator(_axes)]


def _point_tag(value: Any) -> str | None:
    return "@com" if value == "com" else "@vector" if isinstance(value, list) else None


#: Application point: 3 numbers [m] or ``"com"``.
Point = Annotated[
    Annotated[Vec3, Tag("@vector")] | Annotated[Literal["com"], Tag("@com")],
    Discriminator(_point_tag, custom_error_type="tagged_type", custom_error_message="{expected}",
                  custom_error_context={"what": "", "valid": "", "expected": "3 numbers or 'com'"})]


def _robot(value: str) -> str:
    if not value.strip():
        raise problem("empty; give a URDF path or a built-in model name")
    return value


def _xacro_value(value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise problem(f"expected a string or a number, got {value!r}")
    return str(value)


class InitialTable(TableModel):
    """``[initial]``."""

    base_position: Vec3 = [0.0, 0.0, 0.0]
    base_rpy: Vec3 = [0.0, 0.0, 0.0]
    momentum: Vec6 = [0.0] * 6
    joints: Floats | None = None
    ik_seed: Floats | None = None

    @model_validator(mode="after")
    def _one_start(self) -> InitialTable:
        if self.joints is not None and self.ik_seed is not None:
            raise problem("give either 'joints' or 'ik_seed', not both")
        return self


class TaskTable(TableModel):
    """``[[tasks]]``."""

    frame: str | None = None
    axes: Axes = ["x", "y"]
    offset: Vec3 = [0.0, 0.0, 0.0]
    trajectory: TrajectoryField


class LoadTable(TableModel):
    """``[[loads]]``."""

    name: str = ""
    frame: str
    point: Point = [0.0, 0.0, 0.0]
    force: LoadVectorField = [0.0, 0.0, 0.0]
    moment: LoadVectorField = [0.0, 0.0, 0.0]
    expressed_in: Literal[EXPRESSED_IN] = "world"  # type: ignore[valid-type]


class PostureTable(TableModel):
    """``[planner.posture]``."""

    gain: Positive
    joints: Floats | None = None


class PlannerTable(TableModel):
    """``[planner]``; ``tolerance`` is the default one unless given or ``fixed_step``."""

    max_condition: Annotated[Finite, Field(gt=1)] = 1e6
    max_drift: Positive = 1e-4
    check_joint_limits: bool = True
    fixed_step: bool = False
    tolerance: Positive | None = None
    max_step: Positive | None = None
    damping: NonNegative | Literal["auto"] = "auto"
    strict_accuracy: bool = False
    warn_condition: Annotated[Finite, Field(gt=1)] = 1e3
    posture: PostureTable | None = None
    max_steps: Annotated[int, Field(ge=1)] = DEFAULT_MAX_STEPS
    timeout: Positive | None = None

    @model_validator(mode="after")
    def _steps(self) -> PlannerTable:
        if self.fixed_step and self.tolerance is not None:
            raise problem("not used with fixed_step = true (remove one)", key="tolerance")
        if self.tolerance is not None:
            try:
                check_tolerance(self.tolerance, "tolerance")
            except ValueError as exc:
                raise problem(str(exc).split(": ", 1)[1], key="tolerance") from None
        return self


class RobotOptionsTable(TableModel):
    """``[robot_options]``: how the robot file is loaded."""

    base: str | None = None
    strict: bool = False
    package_dirs: list[str] = []
    xacro_args: dict[str, Annotated[str, PlainValidator(_xacro_value)]] = {}


def _per_joint(positive: bool) -> Any:
    """A field type: one finite number (> 0 or ≥ 0) for every joint, or a list, one per joint."""
    what = "> 0" if positive else "≥ 0"

    def check(value: Any) -> float | tuple[float, ...]:
        items = value if isinstance(value, list) else [value]
        for x in items:
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) \
                    or (x <= 0 if positive else x < 0):
                raise problem(f"expected one finite number {what} or a list of them (one per "
                              f"joint), got {value!r}")
        if isinstance(value, list):
            if not value:
                raise problem("an empty list; give one number or one per joint")
            return tuple(float(x) for x in value)
        return float(value)
    return Annotated[Any, PlainValidator(check)]


#: One number > 0 for every joint, or one per joint.
PerJointPositive = _per_joint(True)
#: One number ≥ 0 for every joint, or one per joint.
PerJointNonNegative = _per_joint(False)


class LimitsTable(TableModel):
    """``[limits]``: actuator limits (instead of the URDF's ``effort`` / ``velocity``)."""

    effort: PerJointPositive | None = None
    velocity: PerJointPositive | None = None


class PerturbLinkTable(TableModel):
    """``[[replay.perturb.links]]``: one body's errors (the rigid body of ``link``'s joint)."""

    link: str
    mass_scale: Positive = 1.0
    inertia_scale: Positive = 1.0
    com_offset: Vec3 = [0.0, 0.0, 0.0]


class PerturbTable(TableModel):
    """``[replay.perturb]``: the plant's inertias against the plan's."""

    mass_scale: Positive = 1.0
    inertia_scale: Positive = 1.0
    com_offset: Vec3 = [0.0, 0.0, 0.0]
    links: list[PerturbLinkTable] = []


class ReplayLoadTable(TableModel):
    """``[[replay.loads]]``: a planned load's error (``name``), or an extra load (``frame``)."""

    name: str = ""
    scale: Finite = 1.0
    force_bias: Vec3 = [0.0, 0.0, 0.0]
    moment_bias: Vec3 = [0.0, 0.0, 0.0]
    frame: str | None = None
    point: Point = [0.0, 0.0, 0.0]
    force: LoadVectorField = [0.0, 0.0, 0.0]
    moment: LoadVectorField = [0.0, 0.0, 0.0]
    expressed_in: Literal[EXPRESSED_IN] = "world"  # type: ignore[valid-type]

    @model_validator(mode="after")
    def _kind(self) -> ReplayLoadTable:
        given = self.model_fields_set
        if self.frame is None:
            if not self.name:
                raise problem("give the 'name' of a planned load (its error) or a 'frame' "
                              "(an extra load)")
            extra = sorted(given & {"point", "force", "moment", "expressed_in"})
            if extra:
                raise problem(f"'{extra[0]}' is for an extra load (give its 'frame'); a "
                              "planned load's error takes scale, force_bias, moment_bias")
        else:
            errors = sorted(given & {"scale", "force_bias", "moment_bias"})
            if errors:
                raise problem(f"'{errors[0]}' is for a planned load's error; an extra load "
                              "(with 'frame') takes point, force, moment, expressed_in")
        return self


class ReplayStartTable(TableModel):
    """``[replay.start]``: errors of the replay's initial state against the plan's."""

    base_position: Vec3 = [0.0, 0.0, 0.0]
    base_rpy: Vec3 = [0.0, 0.0, 0.0]
    base_velocity: Vec6 = [0.0] * 6
    joints: Floats | None = None


class ControllerTable(TableModel):
    """``[replay.controller]``: feedback on top of the planned torques."""

    type: Literal["none", "joint-pd", "computed-torque", "task-space"] = "none"
    kp: PerJointNonNegative = 0.0
    kd: PerJointNonNegative = 0.0
    rate_hz: Positive | None = None
    saturate: bool = False
    noise_joints: PerJointNonNegative = 0.0
    noise_rates: PerJointNonNegative = 0.0
    seed: Annotated[int, Field(ge=0)] = 0

    @model_validator(mode="after")
    def _noise(self) -> ControllerTable:
        noisy = any(k in self.model_fields_set and getattr(self, k) not in (0.0,)
                    for k in ("noise_joints", "noise_rates"))
        if noisy and self.rate_hz is None:
            raise problem("measurement noise needs a 'rate_hz' (it is drawn at the ticks)",
                          key="noise_joints" if "noise_joints" in self.model_fields_set
                          else "noise_rates")
        return self


class ReplayTable(TableModel):
    """``[replay]``: a plant that differs from the plan, and feedback."""

    robot: Annotated[str, AfterValidator(_robot)] | None = None
    perturb: PerturbTable = Field(default_factory=lambda: PerturbTable.model_construct())
    loads: list[ReplayLoadTable] = []
    start: ReplayStartTable = Field(default_factory=lambda: ReplayStartTable.model_construct())
    controller: ControllerTable = Field(default_factory=lambda: ControllerTable.model_construct())


def _absent(model: type[TableModel]) -> Any:
    """The default of a table a file leaves out: ``model()``, its defaults.

    Made with ``model_construct`` (what validating ``{}`` gives: the defaults, no key set),
    so that a file without the table does not build the table's own validator.
    """
    def default() -> TableModel:
        return model.model_construct()
    return default


class ScenarioTable(TableModel):
    """A scenario file."""

    hints: ClassVar[dict[str, str]] = {
        "robot": "give a URDF path or a built-in model name",
        "duration": "give the length of the manoeuvre [s]",
        "tasks": "give at least one [[tasks]] table",
    }
    name: str | None = None
    description: str = ""
    robot: Annotated[str, AfterValidator(_robot)]
    duration: Positive
    dt: Positive = 1e-3
    momentum: Literal[MOMENTUM_MODES] = "considered"  # type: ignore[valid-type]
    initial: InitialTable = Field(default_factory=_absent(InitialTable))
    tasks: Annotated[list[TaskTable], Field(min_length=1)]
    loads: list[LoadTable] = []
    planner: PlannerTable = Field(default_factory=_absent(PlannerTable))
    robot_options: RobotOptionsTable = Field(default_factory=_absent(RobotOptionsTable))
    limits: LimitsTable | None = None
    replay: ReplayTable | None = None


_BUILT = {"versions": (TRAJECTORIES.version, PROFILES.version)}


def refresh_models() -> None:
    """Rebuild the models that hold a tagged union after a type was (un)registered."""
    versions = (TRAJECTORIES.version, PROFILES.version)
    if _BUILT["versions"] != versions:
        for model in (TaskTable, LoadTable, ReplayLoadTable, ReplayTable, ScenarioTable):
            model.model_rebuild(force=True)
        _BUILT.pop("profiles", None)
        _BUILT["versions"] = versions


def validate_scenario(data: Any, source: str = "scenario") -> ScenarioTable:
    """The validated scenario table.

    Raises:
        ScenarioError: ``SOURCE: key.path: message`` for the first problem (one line).
    """
    refresh_models()
    try:
        return ScenarioTable.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(format_error(exc, source)) from None


def profile_adapter() -> TypeAdapter:
    """Validator of one profile table (a tagged union of the registered profile types)."""
    refresh_models()
    if "profiles" not in _BUILT:
        _BUILT["profiles"] = TypeAdapter(PROFILES.union("a profile table { type = ... }"))
    return _BUILT["profiles"]  # type: ignore[return-value]


_TABLES: dict[tuple[str, ...], type[TableModel]] = {
    (): ScenarioTable, ("initial",): InitialTable, ("planner",): PlannerTable,
    ("planner", "posture"): PostureTable, ("robot_options",): RobotOptionsTable,
    ("tasks", "#"): TaskTable, ("loads", "#"): LoadTable, ("limits",): LimitsTable,
    ("replay",): ReplayTable, ("replay", "perturb"): PerturbTable,
    ("replay", "perturb", "links", "#"): PerturbLinkTable,
    ("replay", "loads", "#"): ReplayLoadTable,
    ("replay", "start"): ReplayStartTable, ("replay", "controller"): ControllerTable,
}


def keys_at(table: dict[str, Any], path: tuple[str | int, ...]) -> set[str]:
    """The keys a scenario file may hold in the table at ``path`` of ``table``.

    ``path`` is resolved (list indices as numbers); a trajectory or profile table's keys
    are those of its ``type``.
    """
    shape = tuple("#" if isinstance(p, int) else p for p in path)
    if shape in _TABLES:
        return set(_TABLES[shape].model_fields)
    registry = {("tasks", "#", "trajectory"): TRAJECTORIES, ("loads", "#", "force"): PROFILES,
                ("loads", "#", "moment"): PROFILES, ("replay", "loads", "#", "force"): PROFILES,
                ("replay", "loads", "#", "moment"): PROFILES}.get(shape)
    if registry is None:
        return set()
    node: Any = table
    try:
        for part in path:
            node = node[part]
    except (KeyError, IndexError, TypeError):
        return set()
    kind = registry.get(node.get("type")) if isinstance(node, dict) else None
    return set(kind.model.model_fields) if kind is not None else set()
