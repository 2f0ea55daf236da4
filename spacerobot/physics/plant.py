"""The plant the replay runs on, when it differs from the plan's model (``[replay]``).

A :class:`ReplaySpec` says how the real system differs from what the plan assumed:

* ``robot`` — another URDF (or built-in model) of the same joint structure: the same
  root link, the same joint names in the same order with the same types and parents, the
  task and load frames present (:func:`check_same_structure`); its masses, inertias and
  link lengths may differ. The perturbation below applies on top of it;
* :class:`Perturbation` — the inertias: a global scale of every body's mass and of its
  rotational inertia about its CoM, a CoM offset [m] (in the body's joint frame), and per
  body (named by a link: the rigid body its joint carries, fixed children merged) the same
  again, applied after the global ones;
* :class:`LoadError` — the actual loads: each planned load (by name) as ``scale · F +
  force_bias`` and ``scale · M + moment_bias``, plus extra loads the plan did not know of;
* :class:`StartError` — the initial state: base position [m] (world), base attitude
  (roll, pitch, yaw [rad] turned after the planned one, about the base's own axes), base
  velocity (6, Pinocchio's LOCAL ``[v; ω]``) [m/s, rad/s], joint angles [rad or m].

:func:`plant_robot`, :func:`actual_loads` and :func:`start_state` build them; the replay
then integrates ABA on the plant with the actual loads from the perturbed start.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import ScenarioError, SpaceRobotError
from ..model.robot import Robot
from ..motion.loads import Load, LoadSet
from .limits import per_joint


@dataclass(frozen=True)
class BodyError:
    """Errors of one body's inertia (see :class:`Perturbation`).

    Attributes:
        link: The link whose joint carries the body.
        mass_scale: Factor on its mass.
        inertia_scale: Factor on its rotational inertia about its CoM.
        com_offset: Added to its CoM, in its joint frame [m].
    """

    link: str
    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Perturbation:
    """Errors of the plant's inertias: global, then per body.

    Attributes:
        mass_scale: Factor on every body's mass.
        inertia_scale: Factor on every body's rotational inertia about its CoM.
        com_offset: Added to every body's CoM, in its joint frame [m].
        links: Per-body errors.
    """

    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    links: tuple[BodyError, ...] = ()


@dataclass(frozen=True)
class LoadError:
    """The actual value of a planned load (``name``), or an extra load (``extra``).

    Attributes:
        name: The planned load's name (empty for an extra load).
        scale: Factor on its force and moment.
        force_bias: Added force [N] (in the load's axes).
        moment_bias: Added moment [N·m].
        extra: An extra load the plan did not know of.
    """

    name: str = ""
    scale: float = 1.0
    force_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    moment_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    extra: Load | None = None


@dataclass(frozen=True)
class StartError:
    """Errors of the replay's initial state (see the module's description).

    Attributes:
        base_position: Added to the base position [m].
        base_rpy: Roll, pitch, yaw turned after the planned attitude [rad].
        base_velocity: Added to the base velocity (LOCAL ``[v; ω]``) [m/s, rad/s].
        joints: Added to the joint values [rad or m] (``None``: none).
    """

    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_velocity: tuple[float, ...] = (0.0,) * 6
    joints: tuple[float, ...] | None = None


@dataclass(frozen=True)
class ControllerSpec:
    """Feedback on top of the planned torques (``[replay.controller]``).

    Attributes:
        type: ``"none"`` or ``"joint-pd"``.
        kp: Joint stiffness [N·m/rad or N/m]: one number or one per joint.
        kd: Joint damping [N·m·s/rad or N·s/m]: one number or one per joint.
        rate_hz: Control rate [Hz] (zero-order hold between ticks); ``None``: continuous.
        saturate: Clip the applied torques to the effort limits (``[limits]`` or the URDF's).
        noise_joints: Standard deviation of the measured joint values [rad or m] (one
            number or per joint), drawn at each tick.
        noise_rates: Standard deviation of the measured joint rates [rad/s or m/s].
        seed: Seed of the noise.
    """

    type: str = "none"
    kp: float | tuple[float, ...] = 0.0
    kd: float | tuple[float, ...] = 0.0
    rate_hz: float | None = None
    saturate: bool = False
    noise_joints: float | tuple[float, ...] = 0.0
    noise_rates: float | tuple[float, ...] = 0.0
    seed: int = 0


@dataclass(frozen=True)
class ReplaySpec:
    """How the replay's plant differs from the plan (``[replay]``).

    Attributes:
        perturb: Inertia errors (on top of ``robot``'s inertias).
        loads: Load errors and extra loads.
        start: Initial-state errors.
        controller: Feedback.
        robot: The plant's URDF path or built-in model name, loaded with the scenario's
            ``robot_options`` (``None``: the plan's robot).
    """

    perturb: Perturbation = field(default_factory=Perturbation)
    loads: tuple[LoadError, ...] = ()
    start: StartError = field(default_factory=StartError)
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    robot: str | Path | None = None

    def to_dict(self, load_table: Callable[[Load], dict[str, Any]]) -> dict[str, Any]:
        """The ``[replay]`` table (every key, so that study axes find them)."""
        p = self.perturb
        loads = []
        for err in self.loads:
            if err.extra is not None:
                loads.append(load_table(err.extra))
            else:
                loads.append({"name": err.name, "scale": float(err.scale),
                              "force_bias": list(err.force_bias),
                              "moment_bias": list(err.moment_bias)})
        start: dict[str, Any] = {"base_position": list(self.start.base_position),
                                 "base_rpy": list(self.start.base_rpy),
                                 "base_velocity": list(self.start.base_velocity)}
        if self.start.joints is not None:
            start["joints"] = list(self.start.joints)
        c = self.controller
        controller: dict[str, Any] = {
            "type": c.type, "kp": list(c.kp) if isinstance(c.kp, tuple) else c.kp,
            "kd": list(c.kd) if isinstance(c.kd, tuple) else c.kd, "saturate": c.saturate}
        if c.rate_hz is not None:
            controller["rate_hz"] = c.rate_hz
        for key in ("noise_joints", "noise_rates"):
            value = getattr(c, key)
            if value != 0.0:
                controller[key] = list(value) if isinstance(value, tuple) else value
        if c.noise_joints != 0.0 or c.noise_rates != 0.0:
            controller["seed"] = c.seed
        out: dict[str, Any] = {
            "perturb": {"mass_scale": p.mass_scale, "inertia_scale": p.inertia_scale,
                        "com_offset": list(p.com_offset),
                        "links": [{"link": b.link, "mass_scale": b.mass_scale,
                                   "inertia_scale": b.inertia_scale,
                                   "com_offset": list(b.com_offset)} for b in p.links]},
            "loads": loads, "start": start, "controller": controller,
        }
        if self.robot is not None:  # (absent when not given: the same runs hash the same)
            out["robot"] = str(self.robot)
        return out


def body_links(robot: Robot) -> dict[str, int]:
    """The links that name a body: per joint (satellite included) its first link -> joint."""
    model = robot.model
    out: dict[str, int] = {}
    for jid in range(1, model.njoints):
        for frame in model.frames:
            if frame.parentJoint == jid and frame.type == pin.FrameType.BODY:
                out[frame.name] = jid
                break
    return out


def joint_type(robot: Robot, jid: int) -> str:
    """The URDF type of joint ``jid``: ``revolute``, ``continuous`` or ``prismatic``."""
    name = robot.model.joints[jid].shortname()
    if "Unbounded" in name:
        return "continuous"
    if name.startswith("JointModelR"):
        return "revolute"
    if name.startswith("JointModelP"):
        return "prismatic"
    return name.removeprefix("JointModel")


def check_same_structure(robot: Robot, other: Robot, frames: Sequence[tuple[str, str]] = (),
                         where: str = "scenario") -> None:
    """Refuse a plant whose joint structure is not the plan's robot's.

    The same root link (the satellite, on the free-flyer root joint), the same joints in the
    same order, each with the same name, type and parent joint, and every frame of
    ``frames`` (``(frame, what uses it)``, e.g. ``("arm1_ee", "tasks[0]")``) present.

    Raises:
        ScenarioError: ``WHERE: replay.robot: FILE: ...``, naming the first difference
            (expected vs found).
    """
    at = f"{where}: replay.robot: {other.source or 'model'}"
    if other.root_link != robot.root_link:
        raise ScenarioError(f"{at}: root link (satellite) expected '{robot.root_link}', found "
                            f"'{other.root_link}'")
    mine, theirs = robot.model, other.model

    def parent(model: pin.Model, jid: int) -> str:
        return str(model.names[model.parents[jid]])

    for jid in range(2, max(mine.njoints, theirs.njoints)):
        k = jid - 2
        if jid >= theirs.njoints:
            raise ScenarioError(f"{at}: joint {k}: expected '{mine.names[jid]}' "
                                f"({joint_type(robot, jid)}), found none (the file has "
                                f"{other.nj} joints, the plan's robot {robot.nj})")
        if jid >= mine.njoints:
            raise ScenarioError(f"{at}: joint {k}: found '{theirs.names[jid]}' "
                                f"({joint_type(other, jid)}), which the plan's robot has not "
                                f"(it has {robot.nj} joints)")
        expected = (mine.names[jid], joint_type(robot, jid))
        found = (theirs.names[jid], joint_type(other, jid))
        if expected != found:
            raise ScenarioError(f"{at}: joint {k}: expected '{expected[0]}' ({expected[1]}), "
                                f"found '{found[0]}' ({found[1]})")
        if parent(mine, jid) != parent(theirs, jid):
            raise ScenarioError(f"{at}: joint {k} '{expected[0]}': expected on joint "
                                f"'{parent(mine, jid)}', found on '{parent(theirs, jid)}'")
    for name, what in frames:
        if not theirs.existFrame(name):
            raise ScenarioError(f"{at}: no frame '{name}' (of {what}); frames: "
                                + ", ".join(f.name for f in theirs.frames
                                            if f.name != "universe"))


def perturbed_inertia(inertia: pin.Inertia, mass_scale: float, inertia_scale: float,
                      com_offset: Sequence[float]) -> pin.Inertia:
    """One body's inertia, perturbed.

    Its mass and its rotational inertia about the CoM scaled, its CoM moved by
    ``com_offset`` [m].
    """
    return pin.Inertia(inertia.mass * mass_scale, inertia.lever + np.asarray(com_offset, float),
                       inertia.inertia * inertia_scale)


def plant_robot(robot: Robot, perturb: Perturbation, where: str = "scenario") -> Robot:
    """A copy of ``robot`` whose model has the perturbed inertias (the plan's is untouched).

    Raises:
        ScenarioError: If a per-body error names a link that is no body's first link.
    """
    model = pin.Model(robot.model)
    bodies = body_links(robot)
    for jid in range(1, model.njoints):
        model.inertias[jid] = perturbed_inertia(model.inertias[jid], perturb.mass_scale,
                                                perturb.inertia_scale, perturb.com_offset)
    for k, body in enumerate(perturb.links):
        if body.link not in bodies:
            raise ScenarioError(f"{where}: replay.perturb.links[{k}].link: '{body.link}' is "
                                f"not the first link of a body; valid: {', '.join(bodies)}")
        jid = bodies[body.link]
        model.inertias[jid] = perturbed_inertia(model.inertias[jid], body.mass_scale,
                                                body.inertia_scale, body.com_offset)
    plant = copy.copy(robot)
    plant.model = model
    plant.data = model.createData()
    return plant


class _Scaled:
    """``scale · f(t) + bias`` of a load profile (keeps its breakpoints)."""

    def __init__(self, profile: Callable[[float], Any], scale: float, bias: np.ndarray) -> None:
        self.profile, self.scale, self.bias = profile, scale, bias

    def __call__(self, t: float) -> np.ndarray:
        return self.scale * np.asarray(self.profile(t), dtype=float) + self.bias

    def breakpoints(self) -> tuple[float, ...]:
        report = getattr(self.profile, "breakpoints", None)
        return tuple(report()) if callable(report) else ()


def _scaled(value: Any, scale: float, bias: Sequence[float]) -> Any:
    b = np.asarray(bias, dtype=float)
    if callable(value):
        return _Scaled(value, scale, b)
    return scale * np.asarray(value, dtype=float) + b


def actual_loads(planned: Sequence[Load], errors: Sequence[LoadError],
                 where: str = "scenario") -> list[Load]:
    """The loads that really act: the planned ones with their errors, then the extra ones.

    Raises:
        ScenarioError: If an error names no planned load (or one twice).
    """
    names = [ld.name for ld in planned]
    by_name: dict[str, LoadError] = {}
    extra: list[Load] = []
    for k, err in enumerate(errors):
        if err.extra is not None:
            extra.append(err.extra)
            continue
        if err.name not in names:
            raise ScenarioError(f"{where}: replay.loads[{k}].name: no planned load '{err.name}'; "
                                f"valid: {', '.join(repr(n) for n in names) or '(no loads)'}")
        if names.count(err.name) > 1:
            raise ScenarioError(f"{where}: replay.loads[{k}].name: {names.count(err.name)} "
                                f"planned loads are named '{err.name}'; name them apart")
        if err.name in by_name:
            raise ScenarioError(f"{where}: replay.loads[{k}].name: '{err.name}' has an error "
                                "already")
        by_name[err.name] = err
    out = []
    for load in planned:
        err = by_name.get(load.name)
        if err is None:
            out.append(load)
            continue
        out.append(Load(frame=load.frame, force=_scaled(load.force, err.scale, err.force_bias),
                        moment=_scaled(load.moment, err.scale, err.moment_bias),
                        point=load.point, name=load.name, expressed_in=load.expressed_in))
    return out + extra


def start_state(robot: Robot, q0: np.ndarray, v0: np.ndarray, start: StartError,
                where: str = "scenario") -> tuple[np.ndarray, np.ndarray]:
    """The replay's initial ``(q, v)``: the plan's with the start errors.

    Raises:
        ScenarioError: If ``joints`` has not one value per joint.
    """
    q = np.array(q0, dtype=float)
    v = np.array(v0, dtype=float)
    q[:3] += np.asarray(start.base_position, dtype=float)
    if any(start.base_rpy):
        rot = pin.Quaternion(q[3:7]).matrix() @ pin.rpy.rpyToMatrix(
            np.asarray(start.base_rpy, dtype=float))
        q[3:7] = pin.Quaternion(rot).coeffs()
    v[:6] += np.asarray(start.base_velocity, dtype=float)
    if start.joints is not None:
        if len(start.joints) != robot.nj:
            raise ScenarioError(f"{where}: replay.start.joints: expected {robot.nj} numbers "
                                f"(one per joint: {', '.join(robot.joint_names)}), got "
                                f"{len(start.joints)}")
        robot.set_joints(q, robot.joints(q) + np.asarray(start.joints, dtype=float))
    return q, v


def check_controller(c: ControllerSpec, robot: Robot, steps: bool,
                     where: str = "scenario") -> None:
    """Check the replay's feedback against the robot (the controller part of :func:`replay_plant`).

    Raises:
        ScenarioError: On a controller without internal steps, gains of the wrong length,
            a list of gains for task-space, or noise without a rate.
    """
    if c.type != "none" and not steps:
        raise ScenarioError(f"{where}: replay.controller.type: '{c.type}' needs the internal "
                            "steps of a tolerance (not fixed steps)")
    for name in ("kp", "kd", "noise_joints", "noise_rates"):
        per_joint(getattr(c, name), robot, f"{where}: replay.controller.{name}")
        if c.type == "task-space" and name in ("kp", "kd") and isinstance(getattr(c, name),
                                                                          tuple):
            raise ScenarioError(f"{where}: replay.controller.{name}: task-space takes one "
                                f"number (its gain on every tracked axis), got a list")
    if (c.noise_joints != 0.0 or c.noise_rates != 0.0) and c.rate_hz is None:
        raise ScenarioError(f"{where}: replay.controller.noise_joints: measurement noise needs "
                            "a rate_hz (it is drawn at the ticks)")


def replay_plant(robot: Robot, spec: ReplaySpec, planned: Sequence[Load], steps: bool,
                 where: str = "scenario", load: Callable[[str | Path], Robot] | None = None,
                 frames: Sequence[tuple[str, str]] = ()) -> tuple[Robot, LoadSet]:
    """The checked plant of ``spec`` and its actual loads (what :func:`spacerobot.run` uses).

    Args:
        robot: The plan's robot.
        spec: The ``[replay]`` table.
        planned: The planned loads.
        steps: Whether the run has internal steps (a tolerance; a controller needs them).
        where: The scenario file, for error messages.
        load: Loads ``spec.robot`` (the scenario's robot loader, with its
            ``robot_options``); needed when ``spec.robot`` is given.
        frames: The task frames, ``(frame, what uses it)``, that ``spec.robot`` must have
            (the planned loads' frames are added).

    Raises:
        ScenarioError: On a controller without internal steps, gains or start joints of the
            wrong length, an unknown link, load name or frame, a ``robot`` that cannot be
            loaded or whose structure differs from the plan's robot.
    """
    check_controller(spec.controller, robot, steps, where)
    if spec.start.joints is not None:
        start_state(robot, robot.configuration(), np.zeros(robot.nv), spec.start, where)
    base = robot
    if spec.robot is not None:
        if load is None:
            raise ValueError("replay_plant: give the loader of replay.robot (load=...)")
        try:
            base = load(spec.robot)
        except SpaceRobotError as exc:
            raise ScenarioError(f"{where}: replay.robot: {exc}") from exc
        check_same_structure(robot, base, [*frames, *((ld.frame, f"loads[{i}]")
                                                      for i, ld in enumerate(planned))], where)
    plant = plant_robot(base, spec.perturb, where)
    for k, err in enumerate(spec.loads):
        if err.extra is not None:
            plant.frame_id(err.extra.frame, where=f"{where}: replay.loads[{k}].frame")
    return plant, LoadSet(plant, actual_loads(planned, spec.loads, where), source=where)
