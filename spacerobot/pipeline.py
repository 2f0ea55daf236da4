"""One run: load the robot, find the start, plan, compute torques, replay, collect.

:func:`run` is what ``spacerobot run`` calls; :func:`compare` runs both momentum modes.
"""

from __future__ import annotations

import platform
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ._version import __version__
from .dynamics import Replay, plan_torques, replay
from .errors import InverseKinematicsError, ScenarioError
from .ik import solve_ik, task_errors
from .loads import LoadSet
from .momentum import momentum
from .planner import MOMENTUM_MODES, Plan, Planner, grid_size
from .progress import StageProgress, stage
from .results import Result
from .robot import Robot, load_robot
from .scenario import Scenario, initial_base, load_scenario
from .tasks import resolve_tasks


def initial_configuration(robot: Robot, scenario: Scenario) -> np.ndarray:
    """The scenario's initial configuration: base pose plus joints (given or from IK).

    Raises:
        InverseKinematicsError: If IK cannot reach the start points.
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
            return solve_ik(robot, scenario.tasks, q_base, seed=init.ik_seed)
        except InverseKinematicsError as exc:
            raise InverseKinematicsError(f"{scenario.source or scenario.name}: {exc}") from exc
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


def _frame_states(robot: Robot, frame_ids: list[int], qs: np.ndarray) -> tuple[np.ndarray, ...]:
    model, data = robot.model, robot.data
    pos = np.empty((len(qs), len(frame_ids), 3))
    rot = np.empty((len(qs), len(frame_ids), 3, 3))
    for k, q in enumerate(qs):
        pin.forwardKinematics(model, data, q)
        for i, fid in enumerate(frame_ids):
            pose = pin.updateFramePlacement(model, data, fid).homogeneous
            pos[k, i] = pose[:3, 3]
            rot[k, i] = pose[:3, :3]
    return pos, rot


def run(
    scenario: Scenario | str | Path,
    momentum_mode: str | None = None,
    dt: float | None = None,
    robot: Robot | None = None,
    progress: StageProgress | None = None,
) -> Result:
    """Plan, compute torques and replay one scenario.

    Args:
        scenario: A :class:`Scenario`, a built-in scenario name or a TOML path.
        momentum_mode: Override the scenario's mode (``"considered"`` or ``"ignored"``).
        dt: Override the scenario's time step [s].
        robot: A robot already loaded from the scenario's URDF (saves reloading).
        progress: ``progress(stage, done, total)``, called every few steps of the plan and
            of the replay (``stage`` is ``"plan"`` or ``"replay"``); see
            :func:`spacerobot.progress.terminal_progress`.

    Returns:
        The :class:`Result` (call ``.save(dir)`` to write ``result.npz``).

    Raises:
        SpaceRobotError: On any invalid input, unreachable start or singular task.
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    scenario = scenario.with_options(momentum_mode, dt)
    if robot is None:
        robot = load_robot(scenario.robot)
    source = str(scenario.source or scenario.name)
    scenario = replace(scenario, tasks=resolve_tasks(robot, scenario.tasks, source))
    loads = LoadSet(robot, scenario.loads, source=source)
    planner = Planner(robot, scenario.tasks, loads, momentum=scenario.momentum,
                      max_condition=scenario.max_condition, max_drift=scenario.max_drift,
                      source=source, redundancy=scenario.redundancy)
    q0 = initial_configuration(robot, scenario)
    n = grid_size(scenario.duration, scenario.dt)
    plan = planner.plan(q0, scenario.initial.momentum, scenario.duration, scenario.dt,
                        tol=scenario.tolerance, max_step=scenario.max_step,
                        progress=stage(progress, "plan", n))
    if scenario.check_joint_limits:
        robot.check_joint_limits(plan.q, plan.t, f"{source}: the plan")
    tau, residual, sim = torques_and_replay(robot, loads, planner, plan, scenario.tolerance,
                                            scenario.max_step,
                                            progress=stage(progress, "replay", n))

    frame_ids = planner.frame_ids
    refs = [task.trajectory.sample(plan.t) for task in scenario.tasks]
    desired = np.stack([ref.position for ref in refs], axis=1)
    planned, _ = _frame_states(robot, frame_ids, plan.q)
    simulated, sim_rot = _frame_states(robot, frame_ids, sim.q)
    rot_err = np.full((len(plan.t), len(refs)), np.nan)
    for i, (ref, task) in enumerate(zip(refs, scenario.tasks)):
        if ref.rotation is not None and task.tracks_full_orientation:
            rel = np.einsum("nji,njk->nik", ref.rotation, sim_rot[:, i])
            rot_err[:, i] = [np.linalg.norm(pin.log3(r)) for r in rel]
    axes = np.zeros((len(refs), 6), dtype=bool)
    for i, task in enumerate(scenario.tasks):
        axes[i, list(task.rows)] = True
    model, data = robot.model, robot.data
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
        "momentum_simulated": np.array(
            [momentum(model, data, q, v) for q, v in zip(sim.q, sim.v)]
        ),
        "wrench": plan.wrench,
        "base_residual": residual,
        "task_axes": axes,
        "ee_orientation_error": rot_err,
    }
    return Result(arrays=arrays, meta=_meta(scenario, robot))


def torques_and_replay(
    robot: Robot, loads: LoadSet, planner: Planner, plan: Plan, tol: float | None,
    max_step: float | None = None, progress: Callable[[int], None] | None = None,
) -> tuple[np.ndarray, np.ndarray, Replay]:
    """Torques and base residual on the plan's grid, and the replay with those torques.

    With internal steps (``plan.nodes``), RNEA runs at the plan's nodes and the torques
    between them are cubic splines through those values (split at the breakpoints); the
    replay uses the same splines at its own steps.
    """
    nodes = plan.nodes
    if tol is None or nodes is None or plan.node_a is None:
        tau, residual = plan_torques(robot, loads, plan.t, plan.q, plan.v, plan.a)
        return tau, residual, replay(robot, loads, plan.t, plan.q[0], plan.v[0], tau,
                                     progress=progress)
    tau_n, residual_n = plan_torques(robot, loads, nodes.t_eval, nodes.q, nodes.v, plan.node_a)
    tau_spline = nodes.spline(tau_n)
    tau = tau_spline(plan.t)
    residual = nodes.spline(residual_n)(plan.t)
    sim = replay(robot, loads, plan.t, plan.q[0], plan.v[0], tau, tol=tol, max_step=max_step,
                 breakpoints=planner.breakpoints(), torque=tau_spline.at,
                 reach=planner.error_scale(plan.q[0], float(plan.t[-1])).reach,
                 progress=progress)
    return tau, residual, sim


def compare(scenario: Scenario | str | Path, dt: float | None = None,
            progress: StageProgress | None = None) -> dict[str, Result]:
    """Run a scenario with the momentum ignored and considered; results by mode.

    ``progress(stage, done, total)`` gets stages ``"ignored plan"``, ``"ignored replay"``,
    ``"considered plan"``, ...
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    robot = load_robot(scenario.robot)

    def prefixed(mode: str) -> StageProgress | None:
        if progress is None:
            return None
        return lambda name, done, total: progress(f"{mode} {name}", done, total)

    return {mode: run(scenario, mode, dt, robot=robot, progress=prefixed(mode))
            for mode in ("ignored", "considered")}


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
