"""A scenario TOML for any robot, that runs as written (``spacerobot template``).

:func:`scenario_template` picks a start pose and writes one ``hold`` task per arm:

* joint values inside the URDF limits: 0 where the limits allow it, else mid-range; when
  the generalized task Jacobian (the tasks' Jacobian with the free-floating base
  eliminated, what the planner solves) is badly conditioned there, a few deterministic
  other values inside the limits are tried;
* per arm, its default end-effector (a branched arm: its first end-effector candidate)
  holds its start position, computed by forward kinematics, along x, y and z; an axis
  whose row of the generalized Jacobian is zero at every tried pose (a planar robot: z)
  is left out, and so is an axis the arm cannot move independently of the others (an arm
  with fewer DOF than rows);
* the satellite at the origin with identity rotation, zero initial momentum, a
  commented-out ``[[loads]]`` example, units in a comment for every number.
"""

from __future__ import annotations

import itertools
import json
import os
import re
import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import ModelError
from .robot import Arm, Robot, RobotOptions, builtin_models

#: Condition number of the generalized task Jacobian under which a start is taken at once
#: (the first tried that has it); else the best tried is taken if it is under
#: START_CONDITION (the planner stops at 1e6 by default: this leaves room for the motion
#: a load causes); else axes are left out.
GOOD_CONDITION = 100.0
START_CONDITION = 1e4
#: Template duration [s] and output step [s].
DURATION = 2.0
DT = 0.01
_AXES = ("x", "y", "z")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: How many other joint vectors are tried when the first one is singular.
_TRIES = 6


@dataclass
class _Task:
    arm: Arm
    frame: str
    axes: list[str]
    position: np.ndarray
    notes: list[str]


def start_joint_candidates(robot: Robot) -> list[np.ndarray]:
    """Joint vectors inside the URDF limits, the preferred first (deterministic).

    The first has 0 where the limits allow it (strictly inside), else the middle of the
    range; the others move every joint by a different amount, kept inside its limits.
    """
    model = robot.model
    joints = [model.joints[jid] for jid in range(2, model.njoints)]  # nq 2: unbounded revolute
    lo = np.array([model.lowerPositionLimit[j.idx_q] if j.nq == 1 else -np.inf for j in joints])
    hi = np.array([model.upperPositionLimit[j.idx_q] if j.nq == 1 else np.inf for j in joints])
    first = np.zeros(robot.nj)
    for j in range(robot.nj):
        if not lo[j] < 0.0 < hi[j]:
            if np.isfinite(lo[j]) and np.isfinite(hi[j]):
                first[j] = 0.5 * (lo[j] + hi[j])
            elif np.isfinite(lo[j]):
                first[j] = lo[j] + 0.5
            elif np.isfinite(hi[j]):
                first[j] = hi[j] - 0.5

    def inside(values: np.ndarray) -> np.ndarray:
        rounded = np.round(values, 4)  # readable numbers where that keeps them inside
        ok = (lo <= rounded) & (rounded <= hi)
        return np.where(ok, rounded, values) + 0.0

    out = [inside(first)]
    pattern = np.array([(-1.0) ** j * (1.0 + 0.5 * (j % 3)) for j in range(robot.nj)])
    for k in range(1, _TRIES):
        delta = 0.3 * k * pattern
        values = first.copy()
        for j in range(robot.nj):
            for candidate in (first[j] + delta[j], first[j] - delta[j]):
                if lo[j] < candidate < hi[j]:
                    values[j] = candidate
                    break
        out.append(inside(values))
    return out


def _task_frames(robot: Robot) -> list[tuple[Arm, str, list[str]]]:
    """Per arm: the frame to hold and the notes about its choice."""
    out = []
    for arm in robot.arms:
        if arm.tip_frame:
            out.append((arm, arm.tip_frame, []))
            continue
        candidates = robot.end_effector_candidates(arm)
        if not candidates:
            raise ModelError(f"arm '{arm.name}' has no end-effector candidate frame")
        chosen = max(candidates, key=_tool_score)  # the first of the most tool-like
        rest = [c for c in candidates if c != chosen]
        others = f" (the others: {', '.join(rest)})" if rest else ""
        out.append((arm, chosen, [
            f"arm '{arm.name}' branches (no default end-effector): this task holds "
            f"'{chosen}', the most tool-like of its end-effector candidates by name{others}"]))
    return out


#: Words of frame names that mark a hand or tool, and a sensor (a camera is no hand).
_TOOL_WORDS = ("tool", "tcp", "ee", "hand", "gripper", "grasp", "palm", "flange", "tip", "finger")
_SENSOR_WORDS = ("camera", "optical", "rgbd", "rgb", "depth", "laser", "lidar", "imu",
                 "sensor", "sonar", "kinect", "stereo", "head", "ft")


def _tool_score(frame: str) -> int:
    words = set(re.split(r"[^a-z0-9]+", frame.lower()))
    return sum(w in words for w in _TOOL_WORDS) - 2 * sum(w in words for w in _SENSOR_WORDS)


def _generalized_rows(robot: Robot, frame_ids: Sequence[int], q: np.ndarray) -> np.ndarray:
    """Linear rows of the generalized Jacobian of each frame, (frames, 3, nj), at ``q``."""
    from ..physics.momentum import centroidal_map
    from ..planning.planner import eliminate_base

    model, data = robot.model, robot.model.createData()
    a_g = centroidal_map(model, data, q)
    pin.computeJointJacobians(model, data, q)
    jac = np.vstack([pin.getFrameJacobian(model, data, fid, _LWA)[:3] for fid in frame_ids])
    return eliminate_base(a_g, jac, None, None)[2].reshape(len(frame_ids), 3, robot.nj)


def _condition(rows: np.ndarray) -> float:
    """Condition number of stacked task rows (inf when they are more than the joints)."""
    if rows.shape[0] == 0 or rows.shape[0] > rows.shape[1]:
        return np.inf
    s = np.linalg.svd(rows, compute_uv=False)
    return float(s[0] / s[-1]) if s[-1] > 0 else np.inf


def choose_start(robot: Robot) -> tuple[np.ndarray, list[_Task], list[str]]:
    """Joint values and hold tasks of the template; notes on the choice of the start.

    Raises:
        ModelError: If no end-effector of the robot can be moved by its joints.
    """
    frames = _task_frames(robot)
    fids = [robot.frame_id(frame) for _, frame, _ in frames]
    candidates = start_joint_candidates(robot)
    gjms = [_generalized_rows(robot, fids, robot.configuration(joints=c)) for c in candidates]
    scale = max(1.0, max(float(np.abs(g).max()) for g in gjms))
    # rows that vanish at every tried pose: the robot cannot move along that axis at all
    moving = np.max([np.linalg.norm(g, axis=2) for g in gjms], axis=0) > 1e-9 * scale
    wanted = [[a for a in range(3) if moving[i, a]] for i in range(len(frames))]

    def stack(g: np.ndarray, keep: list[list[int]]) -> np.ndarray:
        return np.vstack([g[i, rows] for i, rows in enumerate(keep)] or [np.zeros((0, robot.nj))])

    notes: list[str] = []
    conditions = [_condition(stack(g, wanted)) for g in gjms]
    good = [k for k, c in enumerate(conditions) if c < GOOD_CONDITION]
    chosen: int | None = good[0] if good else int(np.argmin(conditions))
    keep = wanted
    if conditions[chosen] >= START_CONDITION:  # type: ignore[index]
        chosen = None
    if chosen is None:  # drop, per task, the axes that make the rows dependent (greedy)
        best: tuple[int, float, int, list[list[int]]] | None = None
        for k, g in enumerate(gjms):
            kept: list[list[int]] = [[] for _ in frames]
            for i in range(len(frames)):  # the most axes, then the best conditioned of them
                for size in range(len(wanted[i]), 0, -1):
                    trials = [[list(axes) if j == i else rows for j, rows in enumerate(kept)]
                              for axes in itertools.combinations(wanted[i], size)]
                    scored = [(_condition(stack(g, t)), t) for t in trials]
                    cond, trial = min(scored, key=lambda pair: pair[0])
                    if cond < START_CONDITION:
                        kept = trial
                        break
            total, cond = sum(map(len, kept)), _condition(stack(g, kept))
            if best is None or (-total, cond) < (-best[0], best[1]):
                best = (total, cond, k, kept)
        assert best is not None
        _, _, chosen, keep = best
    if chosen > 0:
        notes.append(f"the first joint values tried (0, or mid-range outside the limits) "
                     f"are a singular or badly conditioned start for these tasks "
                     f"(condition number {conditions[0]:.3g}); these are try {chosen + 1}, "
                     f"condition number {conditions[chosen]:.3g}")
    joints = candidates[chosen]
    state = robot.state(robot.configuration(joints=joints))
    tasks = []
    for i, (arm, frame, frame_notes) in enumerate(frames):
        task_notes = list(frame_notes)
        for a in range(3):
            if a in keep[i]:
                continue
            if not moving[i, a]:
                task_notes.append(f"{_AXES[a]} not tracked: the generalized Jacobian's "
                                  f"{_AXES[a]} row is zero (the robot cannot move '{frame}' "
                                  f"along {_AXES[a]}, e.g. a planar robot)")
            else:
                task_notes.append(f"{_AXES[a]} not tracked: with the other task rows it makes "
                                  f"the task equations singular ({arm.dof} DOF)")
        if not keep[i]:
            notes.append(f"arm '{arm.name}': no axis of '{frame}' can be held independently; "
                         "no task for it")
            continue
        tasks.append(_Task(arm, frame, [_AXES[a] for a in keep[i]],
                           state.frame_position(frame), task_notes))
    if not tasks:
        raise ModelError(f"{robot.source or 'robot'}: no end-effector can be held: their "
                         "task equations are singular at every start tried")
    return joints, tasks, notes


def _num(x: float) -> str:
    """A float as TOML, exact to 1e-12, short ('0.0', '-1.5708', '1.055')."""
    value = round(float(x), 12) + 0.0
    return repr(value) if np.isfinite(value) else ("inf" if value > 0 else "-inf")


def _vec(values: Sequence[float]) -> str:
    return "[" + ", ".join(_num(v) for v in values) + "]"


def _string(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)  # a valid TOML basic string


def _robot_ref(urdf: str | Path, robot: Robot, out: Path | None) -> tuple[str, str]:
    """The scenario's ``robot =`` value and its comment.

    A URDF near the scenario (at most two folders up from it) is named relative to it, so
    that the two can move together; one further away by its absolute path.
    """
    if not Path(urdf).suffix and str(urdf) in builtin_models():
        return str(urdf), f"built-in model (models/{urdf})"
    source = Path(robot.source if robot.source is not None else urdf).resolve()
    if out is not None:
        folder = Path(out).resolve().parent
        try:
            shared = Path(os.path.commonpath([source, folder]))
        except ValueError:  # another drive (Windows)
            shared = Path(source.anchor)
        rel = Path(os.path.relpath(source, folder)) if shared != Path(shared.anchor) else None
        if rel is not None and rel.parts.count("..") <= 2:  # nearby: the pair moves together
            return rel.as_posix(), "URDF path relative to this file"
    return str(source), "URDF path"


def _commented(line: str, comment: str, width: int = 26) -> str:
    return f"{line:<{width}s} # {comment}"


def _comments(notes: Sequence[str]) -> list[str]:
    return [line for note in notes
            for line in textwrap.wrap(note, 88, initial_indent="# ", subsequent_indent="# ")]


def _joint_line(robot: Robot, j: int, value: float, last: bool) -> str:
    model = robot.model
    jid = j + 2
    joint = model.joints[jid]
    unit = "m" if joint.shortname().startswith("JointModelP") else "rad"
    if joint.nq == 1:
        lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
        limits = f"limits [{lo:.6g}, {hi:.6g}] {unit}"
    else:
        limits = "continuous (no limits)"
    text = f"    {_num(value)}{'' if last else ','}"
    return f"{text:<28s}# {robot.joint_names[j]} [{unit}], {limits}"


def scenario_template(urdf: str | Path, out: str | Path | None = None,
                      robot: Robot | None = None, options: RobotOptions | None = None) -> str:
    """The text of a scenario TOML for the robot ``urdf`` that runs as written.

    Args:
        urdf: URDF path or built-in model name, as the scenario should name it.
        out: Where the file will be written: a URDF path is then written relative to its
            folder (absolute without ``out``).
        robot: The robot already loaded from ``urdf`` with ``options`` (default: loaded).
        options: How the robot file loads (base link, strict, package folders, xacro
            arguments): written as the scenario's ``[robot_options]``.

    Raises:
        ModelError: If the URDF does not load, or no end-effector can be held.
    """
    options = options or RobotOptions()
    if robot is None:
        robot = options.load(urdf)
    joints, tasks, notes = choose_start(robot)
    ref, ref_note = _robot_ref(urdf, robot, Path(out) if out is not None else None)
    name = Path(out).stem if out is not None else f"{Path(str(urdf)).stem}-template"
    zero3 = "[0.0, 0.0, 0.0]"
    description = (f"Template for {Path(str(robot.source or urdf)).stem}: every "
                   "end-effector holds its start")
    lines = [
        f"# spacerobot scenario written by `spacerobot template` for {robot.source or urdf}:",
        "# every end-effector holds its start position while the satellite floats free.",
        "# Edit the tasks (line, spline, ... trajectories) and uncomment the [[loads]] example;",
        "# every key is documented in the README (\"Scenario files\"). SI units, world frame.",
        "",
        f"name = {_string(name)}",
        f"description = {_string(description)}",
        _commented("robot = " + _string(ref), ref_note),
        _commented("duration = " + _num(DURATION), "[s]"),
        _commented("dt = " + _num(DT), "output step [s]"),
        'momentum = "considered"    # or "ignored" (momentum held at its initial value)',
        "",
        "[initial]",
        f"base_position = {zero3}   # satellite root frame position [m]",
        f"base_rpy = {zero3}        # satellite roll, pitch, yaw [rad]",
        "momentum = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # [P; L] about the world origin "
        "[kg·m/s, kg·m²/s]",
        "# Joint values, one per joint DOF in model order: 0 where the URDF limits allow it,",
        "# else mid-range; the tasks below start where these put the end-effectors.",
    ]
    lines += _comments(notes)
    lines.append("joints = [")
    lines += [_joint_line(robot, j, v, j == robot.nj - 1) for j, v in enumerate(joints)]
    lines.append("]")
    for task in tasks:
        lines += [
            "",
            f"# Arm '{task.arm.name}' ({task.arm.dof} DOF): '{task.frame}' holds its start "
            "position (world frame).",
        ]
        lines += _comments(task.notes)
        lines += [
            "[[tasks]]",
            f"frame = {_string(task.frame)}",
            f"axes = [{', '.join(_string(a) for a in task.axes)}]",
            f"trajectory = {{ type = \"hold\", position = {_vec(task.position)} }}  # [m]",
        ]
    root = robot.root_link
    lines += [
        "",
        "# An external load on the satellite (uncomment to use): a constant force and moment",
        "# at its centre of mass, in world axes. Loads act on any frame, at a point in its",
        "# axes, in world or body axes, constant or with a time profile (README: \"Scenario",
        "# files\", \"Time-varying loads\").",
        "# [[loads]]",
        f"# name = {_string('push on ' + root)}",
        f"# frame = {_string(root)}",
        *(f"{key:<30s}# {note}" for key, note in (
            ('# point = "com"', "or [x, y, z] in the frame's axes [m]"),
            ("# force = [0.5, 0.0, 0.0]", "[N]"),
            ("# moment = [0.0, 0.0, 0.05]", "[N·m]"),
            ('# expressed_in = "world"', 'or "body"'))),
        "",
    ]
    table = options.to_dict()
    if table:
        lines += ["# How the robot file loads (the same options as when this file was written).",
                  "[robot_options]"]
        if "base" in table:
            lines.append(_commented(f"base = {_string(str(table['base']))}", "satellite link"))
        if table.get("strict"):
            lines.append(_commented("strict = true", "refuse the file rather than assume"))
        if "package_dirs" in table:
            dirs = [str(Path(d).resolve()) for d in options.package_dirs]
            lines.append(_commented(f"package_dirs = [{', '.join(_string(d) for d in dirs)}]",
                                    "folders holding the packages of package:// paths"))
        if "xacro_args" in table:
            pairs = ", ".join(f"{k} = {_string(v)}" for k, v in options.xacro_args)
            lines.append(_commented(f"xacro_args = {{ {pairs} }}", "arguments of the .xacro"))
        lines.append("")
    return "\n".join(lines)
