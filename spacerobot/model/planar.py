"""Planar robots: a run must keep the motion in the robot's plane.

A link with a planar-only inertia (only ``izz``, as planar models such as the paper's
give it) leaves ``ixx`` and ``iyy`` undefined. They never enter a motion in the plane
normal to that axis — the angular velocity stays along the normal, and ``ω × Iω = 0`` for
any ``ixx``, ``iyy`` — so the loader puts placeholders there and marks the robot planar
(:class:`~spacerobot.model.robot.Plane`). Everything that could drive the robot out of that plane
is then an error, before any planning:

* a joint whose axis is not along the normal (revolute) or not in the plane (prismatic);
* a tracked task axis out of the plane (a position axis along the normal, an angular
  axis across it);
* an external wrench with a force component along the normal, or a moment about the
  system's centre of mass that is not along the normal;
* an initial momentum with such components.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..errors import ScenarioError
from ..motion.loads import LoadSet
from ..motion.tasks import AXES, EndEffectorTask
from ..physics.momentum import about_com
from .robot import Robot

#: Relative tolerance of "parallel" and "in the plane".
PLANAR_RTOL = 1e-9


def _hint(robot: Robot) -> str:
    plane = robot.plane
    assert plane is not None
    return (f"the robot is planar (planar-only inertias on {', '.join(plane.links)}; their "
            "ixx and iyy are undefined): give those links full inertia tensors to plan "
            "out-of-plane motion")


def check_joint_axes(robot: Robot, where: str) -> None:
    """Every joint axis of a planar robot along its normal (revolute) or in its plane.

    Raises:
        ScenarioError: Naming the first joint that is not.
    """
    plane = robot.plane
    if plane is None:
        return
    model = robot.model
    data = model.createData()
    q = pin.neutral(model)
    pin.computeJointJacobians(model, data, q)
    for jid in range(2, model.njoints):
        iv = model.joints[jid].idx_v
        column = pin.getJointJacobian(model, data, jid, pin.ReferenceFrame.WORLD)[:, iv]
        linear, angular = column[:3], column[3:]
        if np.linalg.norm(angular) > 0:  # revolute: the axis along the normal
            off = np.linalg.norm(np.cross(angular / np.linalg.norm(angular), plane.normal))
            kind, axis = "turns about", angular / np.linalg.norm(angular)
        else:  # prismatic: the direction in the plane
            off = abs(float(linear @ plane.normal)) / max(np.linalg.norm(linear), 1e-300)
            kind, axis = "slides along", linear / max(np.linalg.norm(linear), 1e-300)
        if off > PLANAR_RTOL:
            raise ScenarioError(
                f"{where}: joint '{model.names[jid]}' {kind} {np.round(axis, 6).tolist()}, "
                f"which leaves the plane normal to {np.round(plane.normal, 6).tolist()} "
                f"(satellite frame); {_hint(robot)}")


def check_run(robot: Robot, tasks: Sequence[EndEffectorTask], loads: LoadSet, q0: np.ndarray,
              momentum: Sequence[float], times: np.ndarray, where: str) -> None:
    """Check that a run's tasks, loads and momentum keep a planar robot in its plane.

    The joint axes are :func:`check_joint_axes` (checked before the start is solved).

    Args:
        robot: The robot (nothing is checked when it is not planar).
        tasks: The run's tasks (frames resolved).
        loads: Its loads.
        q0: The initial configuration (its base rotation tilts the plane).
        momentum: Initial momentum ``[P; L]`` about the world origin [kg·m/s, kg·m²/s].
        times: Times at which the loads are looked at [s].
        where: The scenario, for the messages.

    Raises:
        ScenarioError: Naming the joint, task axis, load time or momentum that leaves the
            plane.
    """
    plane = robot.plane
    if plane is None:
        return
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q0)
    normal = data.oMi[1].rotation @ plane.normal  # world axes
    shown = np.round(normal, 6).tolist()
    for i, task in enumerate(tasks):
        for row in task.rows:
            axis = np.eye(3)[row % 3]
            across = abs(float(axis @ normal)) if row < 3 else np.linalg.norm(
                np.cross(axis, normal))
            if across > PLANAR_RTOL:
                raise ScenarioError(
                    f"{where}: tasks[{i}] ('{task.frame}') tracks axis '{AXES[row]}', which "
                    f"leaves the plane normal to {shown} (world); track in-plane axes only "
                    f"(e.g. axes = [\"x\", \"y\"] for a plane normal to z); {_hint(robot)}")
    com = pin.centerOfMass(robot.model, data, q0)

    def out_of_plane(force: np.ndarray, moment_origin: np.ndarray) -> tuple[float, float]:
        moment = about_com(np.concatenate([force, moment_origin]), com)[3:]  # about the CoM
        return (abs(float(force @ normal)),
                float(np.linalg.norm(moment - (moment @ normal) * normal)))

    h0 = np.asarray(momentum, dtype=float)
    p_off, l_off = out_of_plane(h0[:3], h0[3:])
    if max(p_off, l_off) > PLANAR_RTOL * max(1.0, float(np.abs(h0).max())):
        raise ScenarioError(
            f"{where}: initial.momentum has components out of the plane normal to {shown} "
            f"(linear along it {p_off:.3g} kg·m/s, angular across it about the centre of mass "
            f"{l_off:.3g} kg·m²/s); {_hint(robot)}")
    if not len(loads):
        return
    for t in np.unique(np.concatenate([np.asarray(times, dtype=float),
                                       np.asarray(loads.breakpoints(), dtype=float)])):
        if not 0.0 <= t <= float(times[-1]):
            continue
        wrench = loads.wrench_origin(data, float(t))
        f_off, m_off = out_of_plane(wrench[:3], wrench[3:])
        if max(f_off, m_off) > PLANAR_RTOL * max(1.0, float(np.abs(wrench).max())):
            raise ScenarioError(
                f"{where}: the loads at t = {t:.4g} s leave the plane normal to {shown} "
                f"(force along it {f_off:.3g} N, moment across it about the centre of mass "
                f"{m_off:.3g} N·m; apply in-plane forces at the height of the centre of "
                f"mass); {_hint(robot)}")
