"""One run: load the robot, find the start, plan, compute torques, replay, collect.

:func:`run` is what ``spacerobot run`` calls; :func:`compare` runs both momentum modes.
"""

from __future__ import annotations

import json
import math
import platform
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._version import __version__
from ..errors import (
    AccuracyError,
    CompareError,
    InverseKinematicsError,
    JointLimitError,
    ScenarioError,
    SpaceRobotError,
    SpaceRobotWarning,
)
from ..inputs.scenario import Scenario, initial_base, load_scenario
from ..inputs.tables import trajectory_key
from ..integrate.limits import check_output_size
from ..integrate.stepping import PiecewiseCubic
from ..model.robot import Robot, RobotOptions
from ..motion import guard
from ..motion.loads import LoadSet
from ..motion.tasks import resolve_tasks
from ..physics.control import ComputedTorque, JointPD, TaskSpace, check_task_axes
from ..physics.dynamics import Replay, plan_torques, replay, replay_many
from ..physics.limits import JointLimits, joint_limits, per_joint
from ..physics.momentum import about_origin_rows, centroidal_map
from ..physics.plant import replay_plant, start_state
from ..planning.ik import joint_box, solve_ik, task_errors
from ..planning.planner import (
    MOMENTUM_MODES,
    Plan,
    Planner,
    grid_size,
    plan_many,
    task_frame_id,
)
from .executability import executability
from .progress import StageProgress, stage
from .results import Result


def initial_configuration(robot: Robot, scenario: Scenario) -> np.ndarray:
    """The scenario's initial configuration: base pose plus joints (given or from IK).

    With the scenario's ``check_joint_limits``, the start is inside the URDF joint limits:
    IK keeps its iterates inside them, and given joints outside them are an error.

    Raises:
        InverseKinematicsError: If IK cannot reach the start points (inside the limits).
        JointLimitError: If given joints are outside the limits.
        ScenarioError: If given joints do not put the end-effectors at their starts.
    """
    position, rotation = initial_base(scenario.initial)
    q_base = robot.configuration(position, rotation)
    init = scenario.initial
    for key, value in (("joints", init.joints), ("ik_seed", init.ik_seed)):
        if value is not None and len(value) != robot.nj:
            raise ScenarioError(
                f"{scenario.source or scenario.name}: initial.{key}: expected {robot.nj} "
                f"numbers (one per joint: {', '.join(robot.joint_names)}), got {len(value)}"
            )
    if init.joints is None:
        try:
            return solve_ik(robot, scenario.tasks, q_base, seed=init.ik_seed,
                            limits=scenario.check_joint_limits)
        except InverseKinematicsError as exc:
            raise InverseKinematicsError(f"{scenario.source or scenario.name}: {exc}") from exc
    if scenario.check_joint_limits:
        _check_start_joints(robot, scenario, np.asarray(init.joints, dtype=float))
    q = q_base.copy()
    robot.set_joints(q, init.joints)
    for task, err in zip(scenario.tasks, task_errors(robot, scenario.tasks, q)):
        miss = float(np.linalg.norm(err[list(task.rows)]))
        if miss > 1e-6:
            raise ScenarioError(
                f"{scenario.source or scenario.name}: initial.joints put '{task.frame}' "
                f"{miss:.3g} from the start of its trajectory; use ik_seed instead"
            )
    return q


def _check_start_joints(robot: Robot, scenario: Scenario, joints: np.ndarray) -> None:
    """Raise if the scenario's ``initial.joints`` [rad, m] are outside the URDF limits."""
    box = joint_box(robot)
    for k in np.flatnonzero(box.outside(joints)):
        lo, hi, value = box.lower[k], box.upper[k], joints[k]
        turned = float(box.wrapped(joints)[k])  # the same pose, 2π turns away
        hint = ""
        if lo <= turned <= hi:
            turns = round(abs(turned - value) / (2.0 * np.pi))
            hint = (f"; {value:.6g} {'-' if turned < value else '+'} {turns}·2π = "
                    f"{turned:.6g} is inside")
        raise JointLimitError(
            f"{_source(scenario)}: initial.joints: joint '{box.names[k]}' = {value:.6g} "
            f"outside [{lo:.6g}, {hi:.6g}] (limits from the URDF){hint}; the start must be "
            "inside the limits (or set planner.check_joint_limits = false)"
        )


#: Samples whose centroidal maps :func:`_frame_states` holds at once (6 x nv floats each).
_CHUNK = 1024


def _frame_states(robot: Robot, frame_ids: list[int], qs: np.ndarray,
                  vs: np.ndarray | None, rotations: bool = True,
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Positions (N, k, 3), rotations (N, k, 3, 3) of frames and the momentum (N, 6).

    One pass of forward kinematics per sample (the centroidal map computes it when the
    momentum is asked for, with velocities ``vs``). Without ``rotations`` they stay NaN.
    The momenta are one stacked product per chunk of samples (the same ``A_g v`` products
    as one per sample, bit for bit: each is the same matrix-vector call).
    """
    model, data = robot.model, robot.data
    n = len(qs)
    pos = np.empty((n, len(frame_ids), 3))
    rot = np.full((n, len(frame_ids), 3, 3), np.nan)
    update = pin.updateFramePlacement
    frames = list(enumerate(frame_ids))

    def place(k: int) -> None:
        for i, fid in frames:
            pose = update(model, data, fid)
            pos[k, i] = pose.translation
            if rotations:
                rot[k, i] = pose.rotation

    if vs is None:
        kinematics = pin.forwardKinematics
        for k in range(n):
            kinematics(model, data, qs[k])
            place(k)
        return pos, rot, None
    h_com = np.empty((n, 6))
    com = np.empty((n, 3))
    ag = np.empty((min(n, _CHUNK), 6, model.nv))
    centres = data.com  # the data's own vector (updated in place): one lookup, not one a sample
    for start in range(0, n, _CHUNK):
        stop = min(start + _CHUNK, n)
        for k in range(start, stop):
            ag[k - start] = centroidal_map(model, data, qs[k])
            com[k] = centres[0]
            place(k)
        h_com[start:stop] = np.matmul(ag[:stop - start], vs[start:stop, :, None])[:, :, 0]
    return pos, rot, about_origin_rows(h_com, com)  # about the CoM -> about the origin


#: What :func:`run` returns: every array, or what the summary needs.
OUTPUTS = ("all", "summary")


class RunCache:
    """What runs of one batch share: loaded robots and initial configurations.

    Many scenarios of a study use the same robot and the same start (e.g. a sweep over the
    loads): the URDF is then loaded and checked once, and the inverse kinematics solved
    once. Every run still plans, computes torques and replays on its own, so its result is
    the one a single :func:`run` gives.
    """

    def __init__(self) -> None:
        self._robots: dict[str, Robot] = {}
        self._starts: dict[tuple, np.ndarray] = {}

    def robot(self, ref: str | Path, options: RobotOptions | None = None) -> Robot:
        """The robot of a scenario's ``robot`` entry (a path or a built-in name)."""
        options = options or RobotOptions()
        path = Path(ref)
        if path.is_file():  # a file: its content may change between batches
            stat = path.stat()
            key = f"{path.resolve()}@{stat.st_mtime_ns}:{stat.st_size}"
        else:
            key = str(ref)
        key += repr(options)
        if key not in self._robots:
            self._robots[key] = options.load(ref)
        return self._robots[key]

    def initial_configuration(self, robot: Robot, scenario: Scenario) -> np.ndarray:
        """:func:`initial_configuration`, solved once per robot and start."""
        key = _start_key(robot, scenario)
        if key not in self._starts:
            self._starts[key] = initial_configuration(robot, scenario)
        return self._starts[key].copy()


def _start_key(robot: Robot, scenario: Scenario) -> tuple:
    """What the initial configuration depends on: robot, base pose, joints/seed, task starts."""
    init = scenario.initial
    tasks = []
    for task in scenario.tasks:
        rot = task.trajectory.start_rotation()
        tasks.append((task.frame, tuple(task.rows), tuple(task.offset),
                      tuple(task.trajectory.start_position().tolist()),
                      None if rot is None else tuple(rot.ravel().tolist())))
    return (id(robot), tuple(init.base_position), tuple(init.base_rpy),
            None if init.joints is None else tuple(init.joints),
            None if init.ik_seed is None else tuple(init.ik_seed), tuple(tasks),
            bool(scenario.check_joint_limits))  # the IK keeps inside the limits or not


def run(
    scenario: Scenario | str | Path,
    momentum_mode: str | None = None,
    dt: float | None = None,
    robot: Robot | None = None,
    progress: StageProgress | None = None,
    cache: RunCache | None = None,
    outputs: str = "all",
) -> Result:
    """Plan, compute torques and replay one scenario.

    Args:
        scenario: A :class:`Scenario`, a built-in scenario name or a TOML path.
        momentum_mode: Override the scenario's mode (``"considered"`` or ``"ignored"``).
        dt: Override the scenario's time step [s].
        robot: A robot already loaded from the scenario's URDF (saves reloading).
        progress: ``progress(stage, done, total)``, called every few steps of the plan and
            of the replay (``stage`` is ``"plan"`` or ``"replay"``); see
            :func:`spacerobot.runs.progress.terminal_progress`.
        cache: Robots and initial configurations shared with other runs (batches).
        outputs: ``"all"`` (every array of the result file) or ``"summary"`` (only what
            :meth:`Result.summary` needs: no planned end-effectors, wrench or momenta, and
            ``v`` not projected onto the momentum equation; the summary numbers are the
            same). A summary result cannot be saved.

    The result's ``meta["accuracy"]`` says whether the run kept its tolerance. A run that
    misses it with the default ``max_step`` is re-run with smaller steps (up to 3 times);
    one that still misses warns (:class:`SpaceRobotWarning`), or raises with
    ``strict_accuracy``.

    Returns:
        The :class:`Result` (call ``.save(dir)`` to write ``result.npz``).

    Raises:
        AccuracyError: With ``strict_accuracy``, if the tolerance was missed.
        SpaceRobotError: On any invalid input, unreachable start or singular task.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    deadline = scenario.work_limits.deadline()  # of the whole run, refinements included
    with guard.deadline(deadline):  # (user functions stop by it too)
        try:
            setup = prepare(scenario, momentum_mode, dt, robot, cache, outputs)
            result = _run_one(setup, progress, deadline)
            for _ in range(REFINEMENTS):  # the tolerance missed with the default steps: smaller
                new_step = refined_step(setup.scenario, result)
                if new_step is None:
                    break
                again = prepare(replace(setup.scenario, max_step=new_step), robot=setup.robot,
                                cache=cache, outputs=outputs)
                result = _refined(_run_one(again, progress, deadline), setup.scenario,
                                  result)
        except SpaceRobotError as exc:
            raise _located(exc, scenario) from None
    check_accuracy(setup.scenario, result, warn=True)
    check_conditioning(setup.scenario, result)
    check_torques(setup.scenario, result)
    return result


def _run_one(setup: RunSetup, progress: StageProgress | None,
             deadline: float | None = None) -> Result:
    """Plan, torques, replay and result of one prepared run (stopped by ``deadline``)."""
    planner, robot = setup.planner, setup.robot
    limits = setup.scenario.work_limits
    plan = planner.plan(setup.q0, setup.scenario.initial.momentum, setup.scenario.duration,
                        setup.scenario.dt, tol=setup.plan_tol,
                        max_step=setup.scenario.internal_max_step,
                        progress=stage(progress, "plan", setup.samples),
                        dense=setup.outputs == "all", max_steps=limits.max_steps,
                        deadline=deadline)
    setup.check_plan(plan)
    tau, residual, torque = torques(robot, setup.loads, plan, setup.replay_tol)
    sim, control = setup.replay(plan, tau, torque, progress=stage(progress, "replay",
                                                                  setup.samples),
                                max_steps=limits.max_steps, deadline=deadline)
    return setup.result(plan, tau, residual, sim, torque, control)


@dataclass
class RunSetup:
    """One run ready to plan: checked scenario, robot, loads, planner and start.

    Attributes:
        scenario: The scenario (mode and step applied, tasks resolved on the robot).
        robot: The robot.
        loads: Its loads.
        planner: Its planner.
        q0: Initial configuration.
        outputs: ``"all"`` or ``"summary"`` (see :func:`run`).
        limits: The joints' actuator limits (given or the URDF's).
        plant: The robot the replay runs on (``robot`` unless ``[replay]`` gives a
            ``robot`` or a ``perturb``).
        actual: The loads that act in the replay (``loads`` unless ``[replay]``).
        plant_frames: The tracked frames' indices in the plant's model (``None``: the
            planner's).
    """

    scenario: Scenario
    robot: Robot
    loads: LoadSet
    planner: Planner
    q0: np.ndarray
    outputs: str
    limits: JointLimits | None = None
    plant: Robot | None = None
    actual: LoadSet | None = None
    plant_frames: list[int] | None = None

    def replay(self, plan: Plan, tau: np.ndarray, torque: PiecewiseCubic | None,
               progress: Callable[[int], None] | None = None, max_steps: int | None = None,
               deadline: float | None = None) -> tuple[Replay, JointPD | None]:
        """The replay of ``plan`` and its feedback controller (``None`` if open loop).

        On the plant, under the actual loads, from the actual start, with the feedback;
        today's open-loop replay without ``[replay]``. ``max_steps`` and ``deadline`` bound
        it.
        """
        spec = self.scenario.replay
        if spec is None or self.plant is None or self.actual is None:
            return replay_with(self.robot, self.loads, self.planner, plan, tau, torque,
                               self.replay_tol, self.scenario.internal_max_step,
                               progress=progress, max_steps=max_steps,
                               deadline=deadline), None
        source = _source(self.scenario)
        q0, v0 = start_state(self.plant, plan.q[0], plan.v[0], spec.start, source)
        control = None
        c = spec.controller
        if c.type != "none":
            joints = self.robot.joints(plan.q)
            limit = self.limits.effort if c.saturate and self.limits is not None else None
            kp = per_joint(c.kp, self.robot, f"{source}: replay.controller.kp")
            kd = per_joint(c.kd, self.robot, f"{source}: replay.controller.kd")
            noise = np.array([per_joint(c.noise_joints, self.robot, source),
                              per_joint(c.noise_rates, self.robot, source)])
            if c.type == "task-space":  # on the plan's model, with the predicted loads
                rows = [np.asarray(task.rows) for task in self.scenario.tasks]
                control = TaskSpace(self.robot, self.loads, plan.t, joints, plan.v[:, 6:],
                                    list(self.planner.frame_ids), rows,
                                    [task.trajectory for task in self.scenario.tasks],
                                    float(kp[0]), float(kd[0]), c.rate_hz, limit, noise, c.seed,
                                    accelerations=plan.a)
            elif c.type == "computed-torque":  # on the plan's model, with the predicted loads
                control = ComputedTorque(self.robot, self.loads, plan.t, joints,
                                         plan.v[:, 6:], plan.a[:, 6:], kp, kd, c.rate_hz, limit,
                                         noise, c.seed)
            else:
                control = JointPD(self.plant, plan.t, joints, plan.v[:, 6:], kp, kd,
                                  c.rate_hz, limit, noise, c.seed)
        return replay_with(self.plant, self.actual, self.planner, plan, tau, torque,
                           self.replay_tol, self.scenario.internal_max_step, progress=progress,
                           max_steps=max_steps, deadline=deadline, q0=q0, v0=v0,
                           controller=control), control

    @property
    def samples(self) -> int:
        """Samples of the output grid."""
        return grid_size(self.scenario.duration, self.scenario.dt)

    @property
    def plan_tol(self) -> float | None:
        """The plan's share of the tolerance [m] (``None``: fixed steps)."""
        # the tolerance bounds the replayed end-effector error. The plan's momentum error
        # reaches the replay about doubled (measured on paper-1..3: the plan's own
        # end-effector error stays ~100x smaller, its tasks are enforced), so the plan gets
        # a quarter of it; the replay's step-doubling estimate is close to its own error
        # (measured 0.03-0.54 of its share at tolerances 2e-8 and 1e-10; less where
        # max_step caps the steps)
        tol = self.scenario.tolerance
        return None if tol is None else tol / 4.0

    @property
    def replay_tol(self) -> float | None:
        """The replay's share of the tolerance [m] (``None``: fixed steps)."""
        tol = self.scenario.tolerance
        return None if tol is None else 3.0 * tol / 4.0

    def check_plan(self, plan: Plan) -> None:
        """Joint limits along the plan, when the scenario asks for them."""
        if self.scenario.check_joint_limits:
            self.robot.check_joint_limits(plan.q, plan.t, f"{_source(self.scenario)}: the plan")

    def result(self, plan: Plan, tau: np.ndarray, residual: np.ndarray, sim: Replay,
               torque: PiecewiseCubic | None = None, control: JointPD | None = None,
               ) -> Result:
        """The :class:`Result` of this run.

        From its plan, torques (and their splines, if any), replay and its feedback
        controller (if any).
        """
        result = _result(self.scenario, self.robot, self.planner, plan, tau, residual, sim,
                         self.outputs, torque, self.plant, self.plant_frames)
        limits = self.limits or joint_limits(self.robot, self.scenario.limits,
                                             _source(self.scenario))
        nodes = None
        if torque is not None and torque.node_values is not None:
            nodes = torque.node_values  # the nodes' and knots' times, torques and rates
        result.meta["executability"] = executability(
            limits, self.robot.joint_names, plan.t, tau, plan.v[:, 6:], nodes)
        if control is not None:
            feedback, applied = control.on_grid(plan.t, sim.q, sim.v, tau)
            result.arrays["tau_feedback"] = feedback
            result.arrays["tau_applied"] = applied
            if control.limit is not None:  # saturate: the limits the torques were clipped to
                result.meta["saturation"] = {"effort": [
                    float(x) if math.isfinite(x) else None for x in control.limit]}
        return result


def _source(scenario: Scenario) -> str:
    return str(scenario.source or scenario.name)


def _located(exc: BaseException, scenario: Scenario) -> BaseException:
    """A run's error with its scenario's file (or name) in front of the message, once.

    The planner and the integrator say what failed and when ("task singular at t = ...");
    the run names the scenario. The class and the attributes of the error stay.
    """
    source = _source(scenario)
    if isinstance(exc, SpaceRobotError) and len(exc.args) == 1 and isinstance(exc.args[0], str) \
            and not exc.args[0].startswith(source):
        exc.args = (f"{source}: {exc.args[0]}",)
    return exc


def prepare(
    scenario: Scenario | str | Path,
    momentum_mode: str | None = None,
    dt: float | None = None,
    robot: Robot | None = None,
    cache: RunCache | None = None,
    outputs: str = "all",
) -> RunSetup:
    """Check one run and build its planner and start (arguments as in :func:`run`).

    Raises:
        SpaceRobotError: On any invalid input or unreachable start.
    """
    if outputs not in OUTPUTS:
        raise ScenarioError(f"outputs '{outputs}' unknown; valid: {', '.join(OUTPUTS)}")
    if not isinstance(scenario, (Scenario, str, Path)):
        raise ScenarioError(f"scenario: expected a Scenario, a built-in scenario name or a "
                            f"TOML path, got {scenario!r}")
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    scenario = scenario.with_options(momentum_mode, dt)
    scenario.check_limits()
    if robot is None:
        robot = (cache.robot(scenario.robot, scenario.robot_options) if cache is not None
                 else scenario.robot_options.load(scenario.robot))
    source = _source(scenario)
    scenario = replace(scenario, tasks=resolve_tasks(robot, scenario.tasks, source))
    loads = LoadSet(robot, scenario.loads, source=source)
    planner = Planner(robot, scenario.tasks, loads, momentum=scenario.momentum,
                      max_condition=scenario.max_condition, max_drift=scenario.max_drift,
                      damping=scenario.damping, source=source, redundancy=scenario.redundancy)
    samples = grid_size(scenario.duration, scenario.dt)
    try:  # the output's memory, before anything is allocated
        check_output_size(samples, robot.model.nq, robot.model.nv, robot.nj,
                          len(scenario.tasks), f"{source}: duration / dt")
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None
    if robot.plane is not None:  # before the start solve: a tilted axis is the real cause
        from ..model.planar import check_joint_axes

        check_joint_axes(robot, source)
    limits = joint_limits(robot, scenario.limits, source)
    plant, actual, plant_frames = robot, loads, None
    if scenario.replay is not None:
        options = scenario.robot_options

        def load(ref: str | Path) -> Robot:  # (as the scenario's robot is loaded)
            return cache.robot(ref, options) if cache is not None else options.load(ref)
        plant, actual = replay_plant(
            robot, scenario.replay, scenario.loads, scenario.tolerance is not None, source,
            load, [(str(task.frame), f"tasks[{i}]") for i, task in enumerate(scenario.tasks)])
        plant_frames = [task_frame_id(plant, task, f"{source}: replay.robot")
                        for task in scenario.tasks]
        if scenario.replay.controller.type == "task-space":
            check_task_axes(scenario.tasks, source)
    q0 = (cache.initial_configuration(robot, scenario) if cache is not None
          else initial_configuration(robot, scenario))
    if robot.plane is not None:
        from ..model.planar import check_run

        check_run(robot, scenario.tasks, loads, q0, scenario.initial.momentum,
                  np.linspace(0.0, scenario.duration, min(samples, 1001)), source)
    return RunSetup(scenario, robot, loads, planner, q0, outputs, limits, plant, actual,
                    plant_frames)


def _result(scenario: Scenario, robot: Robot, planner: Planner, plan: Plan, tau: np.ndarray,
            residual: np.ndarray, sim: Replay, outputs: str,
            torque: PiecewiseCubic | None = None, plant: Robot | None = None,
            plant_frames: list[int] | None = None) -> Result:
    """The :class:`Result` of a run: the plan on ``robot``, the replay on ``plant``.

    ``plant_frames`` are the tracked frames in the plant's model (default: the planner's).
    """
    frame_ids = planner.frame_ids
    refs = [task.trajectory.sample(plan.t) for task in scenario.tasks]
    desired = np.stack([ref.position for ref in refs], axis=1)
    full = outputs == "all"
    oriented = any(ref.rotation is not None and task.tracks_full_orientation
                   for ref, task in zip(refs, scenario.tasks))
    simulated, sim_rot, momentum_simulated = _frame_states(
        plant or robot, frame_ids if plant_frames is None else plant_frames, sim.q,
        sim.v if full else None, rotations=oriented)
    rot_err = np.full((len(plan.t), len(refs)), np.nan)
    for i, (ref, task) in enumerate(zip(refs, scenario.tasks)):
        if ref.rotation is not None and task.tracks_full_orientation:
            rel = np.einsum("nji,njk->nik", ref.rotation, sim_rot[:, i])
            rot_err[:, i] = [np.linalg.norm(pin.log3(r)) for r in rel]
    axes = np.zeros((len(refs), 6), dtype=bool)
    for i, task in enumerate(scenario.tasks):
        axes[i, list(task.rows)] = True
    accuracy = _accuracy(scenario, plan, simulated, desired, axes, rot_err)
    diagnostics = _diagnostics(robot, planner, plan, tau, sim,
                               torque.jumps if torque is not None else [])
    if not full:
        return Result(arrays={
            "t": plan.t, "q": plan.q, "tau": tau, "joint_names": np.array(robot.joint_names),
            "ee_names": np.array([task.frame for task in scenario.tasks]),
            "ee_desired": desired, "ee_simulated": simulated, "q_simulated": sim.q,
            "base_residual": residual, "task_axes": axes, "ee_orientation_error": rot_err,
        }, meta={**_meta(scenario, robot), "outputs": "summary", "accuracy": accuracy,
                 "diagnostics": diagnostics})
    planned = plan.ee_position
    if planned is None:
        planned = _frame_states(robot, frame_ids, plan.q, None, rotations=False)[0]
    assert plan.wrench is not None and momentum_simulated is not None  # dense outputs
    arrays = {
        "t": plan.t,
        "q": plan.q,
        "v": plan.v,
        "a": plan.a,
        "tau": tau,
        "joint_names": np.array(robot.joint_names),
        "joint_units": np.array(robot.joint_units),
        "ee_names": np.array([task.frame for task in scenario.tasks]),
        "ee_desired": desired,
        "ee_planned": planned,
        "ee_simulated": simulated,
        "q_simulated": sim.q,
        "v_simulated": sim.v,
        "momentum": plan.momentum,
        "momentum_simulated": momentum_simulated,
        "wrench": plan.wrench,
        "base_residual": residual,
        "task_axes": axes,
        "ee_orientation_error": rot_err,
        "condition": plan.condition,
    }
    return Result(arrays=arrays, meta={**_meta(scenario, robot), "accuracy": accuracy,
                                       "diagnostics": diagnostics})


def _accuracy(scenario: Scenario, plan: Plan, simulated: np.ndarray, desired: np.ndarray,
              axes: np.ndarray, rot_err: np.ndarray) -> dict[str, Any]:
    """Whether the run kept its tolerance: the figures of ``meta["accuracy"]``.

    The plan's largest deviation from its references at its nodes, and (momentum
    considered: the replay should track) the replay's largest end-effector error on the
    tracked axes, angles times the plan's reach [m]. With ``[replay]`` (a plant that
    differs from the plan) the replay's error is a tracking error: recorded, not held to
    the tolerance (``replay_checked = False``).
    """
    tol = scenario.tolerance
    out: dict[str, Any] = {"tolerance": tol, "plan_deviation": float(plan.deviation),
                           "replay_error": None, "max_step": scenario.internal_max_step}
    error = None
    if scenario.momentum == "considered":
        error = np.zeros(len(plan.t))
        lin = np.abs(simulated - desired)[:, axes[:, :3]]
        if lin.size:
            error = lin.reshape(len(plan.t), -1).max(axis=1)
        if np.isfinite(rot_err).any():
            error = np.fmax(error, np.nanmax(np.where(np.isfinite(rot_err), rot_err, 0.0),
                                             axis=1) * plan.reach)
        out["replay_error"] = float(error.max()) if error.size else 0.0
    if tol is None:
        out["status"], out["exceeded_by"] = "unchecked (fixed steps)", None
        return out
    checked = [out["plan_deviation"], out["replay_error"]]
    if scenario.replay is not None:  # a plant that differs from the plan: a tracking error
        checked, out["replay_checked"] = checked[:1], False
    worst = max(v for v in checked if v is not None)
    met = worst <= tol
    out["status"] = "met" if met else "exceeded"
    out["exceeded_by"] = None if met else (worst / tol if math.isfinite(worst) else math.inf)
    if not met and len(checked) > 1 and error is not None and worst == out["replay_error"]:
        growth = replay_growth(plan.t, error, tol)
        if growth is not None:
            out["replay_growth"] = growth
    return out


#: The replay's error grows exponentially if, over the last half of the run (windows 5-8
#: of 8), its largest value in each window is at least GROWTH_STEP times the one before,
#: the last at least GROWTH_HALF times the first, from at least GROWTH_FLOOR of the
#: tolerance, and the growth does not fade (the last window's factor at least the square
#: root of the first's). A growth like (t - t0)^p passes only for p > 4.3: the fade rule
#: needs t0 at least 1.56 windows before window 5 ends (u^2 + u >= 4, u in windows), and
#: then the last is ((u + 3) / u)^p <= 2.92^p times the first.
GROWTH_STEP, GROWTH_HALF, GROWTH_FLOOR = 2.0, 100.0, 1e-3
#: An unstable replay's refinements stop at this fraction of the first run's step.
GROWTH_REFINE = 16.0


def replay_growth(t: np.ndarray, error: np.ndarray, tol: float) -> dict[str, Any] | None:
    """An exponential growth of the replay's error ``error`` [m] at times ``t`` [s].

    ``None``, or ``rate`` [1/s] (error ~ exp(rate t)), ``tenfold`` [s] (the time it takes
    to grow tenfold) and ``from`` / ``to``: [t, error] of the largest errors of the
    second half's first and last windows. Such a replay is unstable in open loop: the
    error of anything (the plan's steps, the replay's) grows by the same factor, so
    smaller steps shrink the miss much less than their order promises.
    """
    if len(t) < 16 or not np.isfinite(error).all():
        return None
    windows = np.array_split(np.arange(len(t)), 8)[4:]
    at = [w[int(np.argmax(error[w]))] for w in windows]
    peaks = error[at]
    if not peaks[0] >= GROWTH_FLOOR * tol or peaks[-1] < GROWTH_HALF * peaks[0] \
            or (peaks[1:] < GROWTH_STEP * peaks[:-1]).any() or t[at[-1]] <= t[at[0]] \
            or peaks[3] / peaks[2] < math.sqrt(peaks[1] / peaks[0]):
        return None
    rate = math.log(peaks[-1] / peaks[0]) / float(t[at[-1]] - t[at[0]])
    return {"rate": rate, "tenfold": math.log(10.0) / rate,
            "from": [float(t[at[0]]), float(peaks[0])], "to": [float(t[at[-1]]), float(peaks[-1])]}


#: A joint's peak |τ| this many times its rms over the run is a torque spike (a warning).
SPIKE_FACTOR = 10.0
#: ... among the joints whose peak is at least this share of the largest joint's peak.
SPIKE_FLOOR = 0.01


def _diagnostics(robot: Robot, planner: Planner, plan: Plan, tau: np.ndarray,
                 sim: Replay, jumps: Sequence[tuple[float, float, np.ndarray]] = ()
                 ) -> dict[str, Any]:
    """Where a run came near trouble: ``meta["diagnostics"]``.

    The largest condition number of the generalized Jacobian at the plan's nodes, its time
    [s] and closest task; the internal and rejected steps of plan and replay; per joint
    the peak |τ| [N·m or N] and its time [s]; torque spikes (a joint's peak |τ| at least
    :data:`SPIKE_FACTOR` times its rms over the run) and unannounced torque jumps
    (:meth:`~spacerobot.integrate.stepping.Nodes.jumps`: the largest change, its joint
    and the step [s] that holds it).
    """
    cond, when, task = planner.worst_condition()
    nodes = plan.nodes
    peaks = np.abs(tau).max(axis=0) if len(tau) else np.zeros(robot.nj)
    at = np.abs(tau).argmax(axis=0) if len(tau) else np.zeros(robot.nj, dtype=int)
    rms = np.sqrt(np.mean(tau * tau, axis=0)) if len(tau) else np.zeros(robot.nj)
    names = robot.joint_names
    floor = SPIKE_FLOOR * (float(peaks.max()) if len(peaks) else 0.0)
    spikes = {names[j]: [float(peaks[j]), float(plan.t[at[j]]), float(peaks[j] / rms[j])]
              for j in range(robot.nj) if peaks[j] > floor and peaks[j] >= SPIKE_FACTOR * rms[j]}
    jump_list = []
    for t0, t1, change in jumps:
        j = int(np.abs(change).argmax())
        jump_list.append({"t": [t0, t1], "joint": names[j], "change": float(change[j]),
                          "unit": robot.joint_units[j]})
    return {
        "tau_spikes": spikes,
        "tau_jumps": jump_list,
        "condition_max": float(cond), "condition_time": None if math.isnan(when) else when,
        "condition_task": task or None,
        "condition_arm": robot.arm_of_frame(task) if task else None,
        "plan_steps": int(nodes.step.sum()) if nodes is not None else len(plan.t) - 1,
        "plan_rejected": int(nodes.rejected) if nodes is not None else 0,
        "replay_steps": int(sim.steps), "replay_rejected": int(sim.rejected),
        "tau_peak": {name: [float(peaks[j]), float(plan.t[at[j]])]
                     for j, name in enumerate(robot.joint_names)},
    }


def check_torques(scenario: Scenario, result: Result) -> None:
    """Warn on torque spikes and on torques that jump where no breakpoint is known."""
    diag = result.meta.get("diagnostics") or {}
    where = f"{_source(scenario)}: momentum {scenario.momentum}"
    spikes = diag.get("tau_spikes") or {}
    if spikes:
        name, (peak, when, ratio) = max(spikes.items(), key=lambda kv: kv[1][0])
        others = len(spikes) - 1
        more = (f" (and {others} more joint{'s' if others > 1 else ''})" if others else "")
        warnings.warn(
            f"{where}: torque spike: peak |tau| {peak:.3g} at t = {when:.4g} s ({name}) is "
            f"{ratio:.3g}x its rms over the run{more} (a near-singular passage or a load "
            f"peak; spike: >= {SPIKE_FACTOR:g}x)", SpaceRobotWarning, stacklevel=3)
    jumps = diag.get("tau_jumps") or []
    if jumps:
        big = max(jumps, key=lambda j: abs(j["change"]))
        more = f" (and {len(jumps) - 1} more)" if len(jumps) > 1 else ""
        warnings.warn(
            f"{where}: the torques jump by {big['change']:.3g} {big['unit']} ({big['joint']}) "
            f"at t = {0.5 * (big['t'][0] + big['t'][1]):.6g} s (within a step of "
            f"{big['t'][1] - big['t'][0]:.2g} s) where no breakpoint is known{more}: a load "
            "given as a plain function of time? The replay error grows with that step times "
            "the jump; a Step or Pulse profile announces its breakpoints",
            SpaceRobotWarning, stacklevel=3)


def check_conditioning(scenario: Scenario, result: Result) -> None:
    """Warn when the plan passed near a singularity (``warn_condition``)."""
    diag = result.meta.get("diagnostics") or {}
    cond = diag.get("condition_max", 0.0)
    if not cond > scenario.warn_condition:
        return
    name, (peak, when) = max(diag["tau_peak"].items(), key=lambda kv: kv[1][0])
    warnings.warn(
        f"{_source(scenario)}: momentum {scenario.momentum}: near a singularity: condition "
        f"number {cond:.3g} at t = {diag['condition_time']:.4g} s (closest: end-effector "
        f"'{diag['condition_task']}' of arm '{diag['condition_arm']}'; warn_condition = "
        f"{scenario.warn_condition:g}); peak |tau| {peak:.3g} at t = {when:.4g} s "
        f"({name})", SpaceRobotWarning, stacklevel=3)


#: How many times a run that misses its tolerance is re-run with smaller steps.
REFINEMENTS = 3
#: A refinement that left the miss above this share of the last one's did not help: no
#: more (a miss that does not shrink with the steps is not theirs). Short of the
#: asymptotic rate the miss can shrink slowly: the 3-D test robot's missed by 2.19x at
#: ``max_step`` 0.02 s, 1.29x at 0.01 s and met it at 0.005 s.
HELPED = 0.8


def refined_step(scenario: Scenario, result: Result) -> float | None:
    """A smaller ``max_step`` [s] for a run of ``scenario`` that missed its tolerance.

    ``None`` if it was kept, if the user gave the ``max_step`` (it is kept), if the last
    refinement did not shrink the miss below :data:`HELPED` of the one before, if the torques
    jump where no breakpoint is known (the miss is the jump's: smaller steps do not cure
    it), or if the smaller step would need more than ``max_steps`` steps. The error
    of the torques between the plan's nodes falls as about the cube of the step or faster,
    so the step of ``result`` shrinks by ``(0.5 / exceeded_by)^(1/3)``, to between 1/8
    and 1/2 of it. Where the replay's error grows exponentially (:func:`replay_growth`: an
    unstable open loop amplifies every error alike, so a miss can shrink much less than
    that order promises) the steps go down to 1/:data:`GROWTH_REFINE` of the first run's
    and no further (refinements of about 25 times the first run's work at most, instead
    of 585 times: 1/8 three times).
    """
    acc = result.meta.get("accuracy") or {}
    if acc.get("status") != "exceeded" or scenario.max_step is not None \
            or scenario.tolerance is None:
        return None
    ratio = acc["exceeded_by"]
    if acc.get("refined_from") is not None and not ratio < HELPED * acc["last_exceeded_by"]:
        return None  # smaller steps did not help (e.g. a load that jumps unannounced)
    if (result.meta.get("diagnostics") or {}).get("tau_jumps"):
        return None  # the miss is the unannounced jump's (its warning says so), not the steps
    factor = 0.125 if not math.isfinite(ratio) else min(0.5, max(0.125, (0.5 / ratio) ** (1 / 3)))
    step = float(acc["max_step"]) * factor
    if acc.get("replay_growth"):  # an unstable replay: the miss shrinks less than promised
        first = acc.get("refined_from") or float(acc["max_step"])
        step = max(step, first / GROWTH_REFINE)
        if step >= float(acc["max_step"]):
            return None
    if scenario.duration / step > scenario.max_steps:
        return None  # (below the max_step floor: the run would stop on max_steps)
    return step


def _refined(result: Result, first: Scenario, last: Result) -> Result:
    """``result`` of a re-run with smaller steps than ``last``, saying so in its meta."""
    result.meta["accuracy"]["refined_from"] = first.internal_max_step
    result.meta["accuracy"]["last_exceeded_by"] = last.meta["accuracy"]["exceeded_by"]
    return result


def accuracy_message(scenario: Scenario, result: Result) -> str | None:
    """One line on a missed tolerance (``None`` if it was kept or not checked)."""
    acc = result.meta.get("accuracy") or {}
    if acc.get("status") != "exceeded":
        return None
    figures = [f"plan deviation {acc['plan_deviation']:.3g} m"]
    if acc.get("replay_error") is not None:
        figures.append(f"replay error {acc['replay_error']:.3g} m")
    tried = (f" (also with max_step = {acc['max_step']:.3g} s)"
             if acc.get("refined_from") is not None else "")
    head = (f"{_source(scenario)}: momentum {scenario.momentum}: accuracy exceeded by "
            f"{acc['exceeded_by']:.3g}x: {', '.join(figures)} vs. tolerance "
            f"{acc['tolerance']:.3g} m{tried}; ")
    growth = acc.get("replay_growth")
    if growth:
        (t0, e0), (t1, e1) = growth["from"], growth["to"]
        return head + (
            f"the replay's error grows tenfold every {growth['tenfold']:.3g} s ({e0:.2g} m "
            f"at t = {t0:.3g} s, {e1:.2g} m at t = {t1:.3g} s): the open-loop replay is "
            "unstable under these loads and smaller steps only shrink what it amplifies; "
            "give the replay feedback ([replay.controller], e.g. computed-torque) or set "
            "the tolerance larger")
    return head + "set [planner] max_step smaller or the tolerance larger"


def check_accuracy(scenario: Scenario, result: Result, warn: bool) -> None:
    """Raise :class:`AccuracyError` (``strict_accuracy``) or warn on a missed tolerance."""
    message = accuracy_message(scenario, result)
    if message is None:
        return
    if scenario.strict_accuracy:
        raise AccuracyError(message + " (strict_accuracy = true)")
    if warn:
        warnings.warn(message, SpaceRobotWarning, stacklevel=3)


def run_many(
    scenarios: Sequence[Scenario | str | Path],
    cache: RunCache | None = None,
    outputs: str = "summary",
    batch_size: int = 64,
    refine: bool = True,
) -> list[Result | BaseException]:
    """Many runs, advanced together where they share a robot and tasks (batch studies).

    The runs are grouped by robot, tracked frames and trajectories, duration, step and
    tolerance; each group is planned and replayed in lock-step by
    one integrator (``batch_size`` runs at a time), so that the Python work of
    each integration step is paid once for the group. Every run's result is the one
    :func:`run` gives it (to rounding).

    Args:
        scenarios: The runs (scenarios, built-in names or TOML paths).
        cache: Robots and initial configurations shared with other runs.
        outputs: As in :func:`run`.
        batch_size: Largest number of runs advanced together.
        refine: Re-run with smaller steps the runs that missed their tolerance with the
            default ``max_step`` (as :func:`run` does).

    Returns:
        Per scenario, in order, its :class:`Result` or the exception that stopped it
        (a :class:`SpaceRobotError` for a bad input, a singular task, ...).
    """
    if outputs not in OUTPUTS:
        raise ScenarioError(f"outputs '{outputs}' unknown; valid: {', '.join(OUTPUTS)}")
    if isinstance(scenarios, (str, bytes, Path, Scenario)) or not isinstance(scenarios, Sequence):
        raise ScenarioError(f"scenarios: expected a list of scenarios (Scenario objects, "
                            f"built-in names or TOML paths), got {scenarios!r}; for one "
                            "scenario use run(), or run_many([scenario])")
    if not (isinstance(batch_size, int) and batch_size >= 1):
        raise ScenarioError(f"batch_size must be an integer ≥ 1, got {batch_size!r}")
    cache = cache if cache is not None else RunCache()
    out: list[Result | BaseException | None] = [None] * len(scenarios)
    groups: dict[tuple, list[tuple[int, RunSetup]]] = {}
    setups: dict[int, RunSetup] = {}
    for k, scenario in enumerate(scenarios):
        try:
            setup = prepare(scenario, cache=cache, outputs=outputs)
        except Exception as exc:
            out[k] = exc
            continue
        setups[k] = setup
        sc, planner = setup.scenario, setup.planner
        key = (id(setup.robot), tuple(planner.frame_ids),
               tuple(tuple(r.tolist()) for r in planner.rows),
               tuple(trajectory_key(task.trajectory) for task in sc.tasks),
               sc.duration, sc.dt, sc.tolerance, sc.internal_max_step, sc.work_limits,
               None if sc.redundancy is None else json.dumps(sc.redundancy.to_dict(),
                                                             sort_keys=True))
        groups.setdefault(key, []).append((k, setup))
    for members in groups.values():
        for start in range(0, len(members), batch_size):
            part = members[start: start + batch_size]
            for k, result in zip([k for k, _ in part],
                                 _run_together([setup for _, setup in part])):
                out[k] = result
    if refine:  # runs that missed the tolerance with the default steps: smaller ones
        current = {k: r for k, r in enumerate(out) if isinstance(r, Result)}
        for _ in range(REFINEMENTS):
            steps = {k: refined_step(setups[k].scenario, r) for k, r in current.items()}
            todo = [k for k, step in steps.items() if step is not None]
            if not todo:
                break
            redone = run_many([replace(setups[k].scenario, max_step=steps[k]) for k in todo],
                              cache, outputs, batch_size, refine=False)
            current_k, current = current, {}
            for k, result in zip(todo, redone):
                out[k] = result
                if isinstance(result, Result):
                    current[k] = out[k] = _refined(result, setups[k].scenario, current_k[k])
        for k, result in enumerate(out):
            if isinstance(result, Result):
                try:
                    check_accuracy(setups[k].scenario, result, warn=False)
                except AccuracyError as exc:
                    out[k] = exc
    return [_located(r, setups[k].scenario) if k in setups and isinstance(r, BaseException)
            else r if r is not None else ScenarioError("run not done") for k, r in enumerate(out)]


def _run_together(setups: list[RunSetup]) -> list[Result | BaseException]:
    """Plan, torques, replay and result of runs that share a robot and tasks."""
    with guard.deadline(setups[0].scenario.work_limits.deadline(len(setups))):
        return _run_group(setups)


def _run_group(setups: list[RunSetup]) -> list[Result | BaseException]:
    first = setups[0]
    sc = first.scenario
    limits = sc.work_limits  # (the same for the group: part of its key)
    deadline = guard.current_deadline()
    plans = plan_many(
        [s.planner for s in setups], [s.q0 for s in setups],
        [s.scenario.initial.momentum for s in setups], sc.duration, sc.dt,
        tol=first.plan_tol, max_step=sc.internal_max_step, dense=first.outputs == "all",
        max_steps=limits.max_steps, deadline=deadline)
    results: list[Result | BaseException] = [
        p if isinstance(p, BaseException) else ScenarioError("not replayed") for p in plans]
    ready: list[tuple[int, Plan, np.ndarray, np.ndarray, PiecewiseCubic | None]]
    ready = []
    for k, (setup, plan) in enumerate(zip(setups, plans)):
        if isinstance(plan, BaseException):
            continue
        try:
            setup.check_plan(plan)
            tau, residual, torque = torques(setup.robot, setup.loads, plan, setup.replay_tol)
        except Exception as exc:
            results[k] = exc
            continue
        ready.append((k, plan, tau, residual, torque))
    special = [r for r in ready if setups[r[0]].scenario.replay is not None]
    ready = [r for r in ready if setups[r[0]].scenario.replay is None]
    for k, plan, tau, residual, torque in special:  # their own plants: one at a time
        try:
            sim, control = setups[k].replay(plan, tau, torque, max_steps=limits.max_steps,
                                            deadline=deadline)
            results[k] = setups[k].result(plan, tau, residual, sim, torque, control)
        except Exception as exc:
            results[k] = exc
    if not ready:
        return results
    fixed = first.replay_tol is None
    sims = replay_many(
        first.robot, [setups[k].loads for k, *_ in ready], ready[0][1].t,
        [plan.q[0] for _, plan, *_ in ready], [plan.v[0] for _, plan, *_ in ready],
        [tau for _, _, tau, _, _ in ready], tol=first.replay_tol,
        max_step=sc.internal_max_step,
        breakpoints=None if fixed else [setups[k].planner.breakpoints() for k, *_ in ready],
        torque=None if fixed else [torque for *_, torque in ready],
        reach=None if fixed else [plan.reach for _, plan, *_ in ready],
        max_steps=limits.max_steps, deadline=deadline)
    for (k, plan, tau, residual, torque), sim in zip(ready, sims):
        if isinstance(sim, BaseException):
            results[k] = sim
            continue
        try:
            results[k] = setups[k].result(plan, tau, residual, sim, torque)
        except Exception as exc:
            results[k] = exc
    return results


def torques_and_replay(
    robot: Robot, loads: LoadSet, planner: Planner, plan: Plan, tol: float | None,
    max_step: float | None = None, progress: Callable[[int], None] | None = None,
    max_steps: int | None = None, deadline: float | None = None,
) -> tuple[np.ndarray, np.ndarray, Replay]:
    """Torques and base residual on the plan's grid, and the replay with those torques.

    With internal steps (``plan.nodes``), RNEA runs at the plan's nodes and at its knots
    inside the steps (``plan.midpoints``), and the torques between them are cubic splines
    through those values (split at the breakpoints); the replay uses the same splines at
    its own steps. ``max_steps`` and ``deadline`` bound
    the replay (:func:`spacerobot.physics.dynamics.replay`).
    """
    tau, residual, torque = torques(robot, loads, plan, tol)
    return tau, residual, replay_with(robot, loads, planner, plan, tau, torque, tol, max_step,
                                      progress, max_steps, deadline)


def replay_with(robot: Robot, loads: LoadSet, planner: Planner, plan: Plan, tau: np.ndarray,
                torque: PiecewiseCubic | None, tol: float | None, max_step: float | None = None,
                progress: Callable[[int], None] | None = None, max_steps: int | None = None,
                deadline: float | None = None, q0: np.ndarray | None = None,
                v0: np.ndarray | None = None, controller: JointPD | None = None) -> Replay:
    """The replay of ``plan`` with its torques ``tau`` on the grid (or their splines).

    From ``(q0, v0)`` (default: the plan's start), with a feedback ``controller`` (if any);
    ``max_steps`` and ``deadline`` bound it (:func:`spacerobot.physics.dynamics.replay`).
    """
    q0 = plan.q[0] if q0 is None else q0
    v0 = plan.v[0] if v0 is None else v0
    if torque is None:
        return replay(robot, loads, plan.t, q0, v0, tau, progress=progress,
                      deadline=deadline, controller=controller)
    return replay(robot, loads, plan.t, q0, v0, tau, tol=tol, max_step=max_step,
                  breakpoints=planner.breakpoints(), torque=torque, reach=plan.reach,
                  progress=progress, max_steps=max_steps, deadline=deadline,
                  controller=controller)


def torques(robot: Robot, loads: LoadSet, plan: Plan, tol: float | None,
            ) -> tuple[np.ndarray, np.ndarray, PiecewiseCubic | None]:
    """Torques and base residual on the plan's grid, and the torques as a function of time.

    With internal steps, RNEA at the plan's nodes and its knots inside the steps
    (:class:`~spacerobot.planning.planner.Midpoints`, none in the step of a torque jump)
    and cubic splines through them (returned, for the replay; their ``node_values`` are
    the times, torques and joint rates of those knots, for the executability check); with
    fixed steps, RNEA on the grid (no splines: the replay
    interpolates the samples).
    """
    nodes = plan.nodes
    if tol is None or nodes is None or plan.node_a is None:
        tau, residual = plan_torques(robot, loads, plan.t, plan.q, plan.v, plan.a)
        return tau, residual, None
    tau_n, residual_n = plan_torques(robot, loads, nodes.t_eval, nodes.q, nodes.v, plan.node_a)
    jumps = nodes.jumps(tau_n)  # unannounced jumps: splines on either side (Nodes.jumps)
    mid = plan.midpoints
    tau_extra = residual_extra = None
    if mid is not None:  # RNEA at the knots inside the steps too (none in a jump's step)
        keep = ~np.isin(mid.steps, jumps)
        steps, t_mid = mid.steps[keep], mid.t[keep]
        tau_mid, residual_mid = plan_torques(robot, loads, t_mid, mid.q[keep], mid.v[keep],
                                             mid.a[keep])
        tau_extra, residual_extra = (steps, t_mid, tau_mid), (steps, t_mid, residual_mid)
    tau_spline = nodes.spline(tau_n, jumps, tau_extra)
    tau_spline.jumps = [(float(nodes.t[i]), float(nodes.t[i + 1]), tau_n[i + 1] - tau_n[i])
                        for i in jumps]
    # (executability at the nodes and the knots inside the steps: a peak between nodes)
    knots_t, knots_tau, knots_rate = [nodes.t], [tau_n], [nodes.v[:, 6:]]
    if tau_extra is not None:
        knots_t.append(tau_extra[1])
        knots_tau.append(tau_extra[2])
        knots_rate.append(mid.v[keep][:, 6:])
    tau_spline.node_values = (np.concatenate(knots_t), np.concatenate(knots_tau),
                              np.concatenate(knots_rate))
    residual_spline = nodes.spline(residual_n, jumps, residual_extra)
    return tau_spline(plan.t), residual_spline(plan.t), tau_spline


def compare(scenario: Scenario | str | Path, dt: float | None = None,
            progress: StageProgress | None = None) -> dict[str, Result]:
    """Run a scenario with the momentum ignored and considered; results by mode.

    ``progress(stage, done, total)`` gets stages ``"ignored plan"``, ``"ignored replay"``,
    ``"considered plan"``, ...

    Both modes are run even when the first fails. An error of the scenario itself (the same
    error in both modes, e.g. an unknown frame) is raised as it is.

    Raises:
        CompareError: If one mode fails (or both, with different errors): names the mode,
            carries the successful results (``results``) and the errors (``failures``).
        SpaceRobotError: On an invalid scenario or robot.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    robot = scenario.robot_options.load(scenario.robot)

    def prefixed(mode: str) -> StageProgress | None:
        if progress is None:
            return None
        return lambda name, done, total: progress(f"{mode} {name}", done, total)

    results: dict[str, Result] = {}
    failures: dict[str, SpaceRobotError] = {}
    for mode in ("ignored", "considered"):
        try:
            results[mode] = run(scenario, mode, dt, robot=robot, progress=prefixed(mode))
        except SpaceRobotError as exc:
            failures[mode] = exc
    if not failures:
        return results
    errors = list(failures.values())
    if not results and all(type(e) is type(errors[0]) and str(e) == str(errors[0])
                           for e in errors):
        raise errors[0]  # not about the mode: the scenario itself is wrong
    raise CompareError(failures, results)


def _meta(scenario: Scenario, robot: Robot) -> dict[str, Any]:
    return {
        "scenario": scenario.to_dict(),
        "scenario_name": scenario.name,
        "scenario_file": str(scenario.source) if scenario.source else None,
        "robot": str(robot.source) if robot.source else None,
        "momentum": scenario.momentum,
        "dt": scenario.dt,
        "duration": scenario.duration,
        "versions": {
            "spacerobot": __version__,
            "pinocchio": pin.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
        },
        "modes": list(MOMENTUM_MODES),
    }
