"""Shared test fixtures: a 3-D dual-arm free-floating robot built in code.

:func:`build_3d_robot` assembles, with Pinocchio's model-building API (no URDF), a
satellite of 50 kg with a full (non-diagonal) inertia tensor and its CoM at the root frame,
carrying

* ``arm3`` — a 3-DOF arm (yaw, pitch, pitch) mounted at ``(0.45, 0.32, 0.12)`` m with
  roll-pitch-yaw ``(0.3, -0.2, 0.4)`` rad, end-effector frame ``arm3_ee``;
* ``arm6`` — a 6-DOF arm (yaw, pitch, pitch, then a roll-pitch-roll wrist) mounted at
  ``(-0.40, -0.28, 0.22)`` m with roll-pitch-yaw ``(-0.5, 0.25, -0.7)`` rad, end-effector
  frame ``arm6_ee``.

Every link has its CoM off the joint axis and a full inertia tensor; joint placements have
small lateral offsets, so that nothing is planar or symmetric by accident. The model is
wrapped as :class:`spacerobot.Robot` (free-flyer at joint 1, gravity set to zero).

:data:`Q3D_JOINTS` is a start configuration away from singularities (elbows bent, wrist
pitch away from 0, tips off the shoulder axes); :func:`task_singular_values` gives the
singular values of the fixed-base task Jacobians there (condition numbers ≈ 3.3 for the
3-DOF position task and ≈ 9.6 for the 6-DOF pose task; asserted in
``physics/test_conservation_and_3d.py``); :func:`cumulative_simpson` integrates
samples for the momentum balance checks.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import spacerobot as sr

#: Joint angles of the start configuration [rad], model order (arm3 then arm6).
Q3D_JOINTS = np.array([0.4, -0.6, 1.3,          # arm3: yaw, pitch, elbow
                       -0.3, -0.5, 1.2, 0.4, 0.9, -0.3])  # arm6: yaw, pitch, elbow, wrist

SATELLITE_MASS = 50.0
SATELLITE_INERTIA = np.array([[4.2, 0.35, -0.25],
                              [0.35, 3.6, 0.18],
                              [-0.25, 0.18, 5.1]])


def _spd_inertia(principal: tuple[float, float, float], rpy: tuple[float, float, float]
                 ) -> np.ndarray:
    """A valid (triangle-inequality) rotational inertia with rotated principal axes."""
    a, b, c = principal
    assert a + b > c and b + c > a and a + c > b
    rot = pin.rpy.rpyToMatrix(np.array(rpy))
    return rot @ np.diag(principal) @ rot.T


def _add_link(model: pin.Model, parent: int, joint_model, name: str, placement: pin.SE3,
              mass: float, lever: tuple[float, float, float],
              principal: tuple[float, float, float], rpy: tuple[float, float, float],
              parent_frame: int) -> tuple[int, int]:
    jid = model.addJoint(parent, joint_model, placement, name)
    jframe = model.addJointFrame(jid, parent_frame)
    model.appendBodyToJoint(jid, pin.Inertia(mass, np.array(lever), _spd_inertia(principal, rpy)),
                            pin.SE3.Identity())
    bframe = model.addBodyFrame(name.replace("_j", "_link"), jid, pin.SE3.Identity(), jframe)
    return jid, bframe


def build_3d_robot() -> sr.Robot:
    """Build the 3-D dual-arm robot described in the module docstring (fresh each call)."""
    model = pin.Model()
    model.name = "dual_arm_3d"
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    root_frame = model.addJointFrame(root, 0)
    model.appendBodyToJoint(root, pin.Inertia(SATELLITE_MASS, np.zeros(3), SATELLITE_INERTIA),
                            pin.SE3.Identity())
    sat_frame = model.addBodyFrame("satellite", root, pin.SE3.Identity(), root_frame)

    # -- arm3: yaw - pitch - pitch ------------------------------------------------------
    mount3 = pin.SE3(pin.rpy.rpyToMatrix(np.array([0.3, -0.2, 0.4])),
                     np.array([0.45, 0.32, 0.12]))
    j, f = _add_link(model, root, pin.JointModelRZ(), "arm3_j1", mount3,
                     2.0, (0.01, -0.015, 0.06), (0.012, 0.010, 0.006), (0.2, 0.1, -0.3), sat_frame)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm3_j2",
                     pin.SE3(np.eye(3), np.array([0.0, 0.02, 0.12])),
                     3.2, (0.24, 0.015, -0.01), (0.004, 0.065, 0.063), (0.1, -0.05, 0.15), f)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm3_j3",
                     pin.SE3(np.eye(3), np.array([0.5, -0.015, 0.0])),
                     1.8, (0.21, -0.01, 0.02), (0.002, 0.031, 0.030), (-0.1, 0.2, 0.05), f)
    model.addBodyFrame("arm3_ee", j, pin.SE3(np.eye(3), np.array([0.45, 0.0, 0.01])), f)

    # -- arm6: yaw - pitch - pitch - roll - pitch - roll -----------------------------------
    mount6 = pin.SE3(pin.rpy.rpyToMatrix(np.array([-0.5, 0.25, -0.7])),
                     np.array([-0.40, -0.28, 0.22]))
    j, f = _add_link(model, root, pin.JointModelRZ(), "arm6_j1", mount6,
                     2.5, (-0.01, 0.012, 0.07), (0.015, 0.013, 0.008), (-0.2, 0.3, 0.1), sat_frame)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm6_j2",
                     pin.SE3(np.eye(3), np.array([0.0, -0.025, 0.14])),
                     3.5, (0.22, -0.02, 0.012), (0.005, 0.060, 0.058), (0.05, 0.1, -0.1), f)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm6_j3",
                     pin.SE3(np.eye(3), np.array([0.45, 0.02, 0.0])),
                     2.2, (0.19, 0.012, -0.015), (0.003, 0.035, 0.034), (0.15, -0.1, 0.2), f)
    j, f = _add_link(model, j, pin.JointModelRX(), "arm6_j4",
                     pin.SE3(np.eye(3), np.array([0.40, 0.0, 0.015])),
                     0.9, (0.04, 0.008, -0.006), (0.0015, 0.0022, 0.0020), (0.3, 0.0, -0.2), f)
    j, f = _add_link(model, j, pin.JointModelRY(), "arm6_j5",
                     pin.SE3(np.eye(3), np.array([0.09, 0.0, 0.0])),
                     0.6, (0.035, -0.006, 0.005), (0.0009, 0.0011, 0.0010), (-0.2, 0.1, 0.3), f)
    j, f = _add_link(model, j, pin.JointModelRX(), "arm6_j6",
                     pin.SE3(np.eye(3), np.array([0.08, 0.0, 0.0])),
                     0.4, (0.03, 0.005, 0.007), (0.0006, 0.0007, 0.0005), (0.1, 0.2, 0.1), f)
    model.addBodyFrame("arm6_ee", j, pin.SE3(pin.rpy.rpyToMatrix(np.array([0.1, -0.2, 0.3])),
                                             np.array([0.10, 0.01, -0.005])), f)
    return sr.Robot(model)


def q3d_start(robot: sr.Robot, base_position=(0.1, -0.05, 0.02),
              base_rpy=(0.05, -0.08, 0.12)) -> np.ndarray:
    """The start configuration: :data:`Q3D_JOINTS` with a tilted, offset satellite."""
    return robot.configuration(base_position, pin.rpy.rpyToMatrix(np.array(base_rpy)),
                               Q3D_JOINTS)


def task_singular_values(robot: sr.Robot, q: np.ndarray) -> dict[str, np.ndarray]:
    """Singular values of the fixed-base task Jacobians at ``q``.

    ``arm3_ee`` position rows w.r.t. the arm3 joints, ``arm6_ee`` pose rows w.r.t. the arm6
    joints (LOCAL_WORLD_ALIGNED).
    """
    model, data = robot.model, robot.data
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    out = {}
    for arm, rows in (("arm3", slice(0, 3)), ("arm6", slice(0, 6))):
        info = next(a for a in robot.arms if a.name == arm)
        jac = pin.getFrameJacobian(model, data, model.getFrameId(f"{arm}_ee"), lwa)
        out[arm] = np.linalg.svd(jac[rows][:, list(info.v_indices)], compute_uv=False)
    return out


def cumulative_simpson(y: np.ndarray, dt: float) -> np.ndarray:
    """∫_0^{t_k} y dt at every sample: Simpson at even k, plus a quadratic last panel at odd k."""
    out = np.zeros_like(y)
    for k in range(1, len(y)):
        if k % 2 == 0:
            out[k] = out[k - 2] + dt / 3.0 * (y[k - 2] + 4.0 * y[k - 1] + y[k])
        elif k == 1:
            out[k] = dt / 12.0 * (5.0 * y[0] + 8.0 * y[1] - y[2])
        else:
            out[k] = out[k - 1] + dt / 12.0 * (-y[k - 2] + 8.0 * y[k - 1] + 5.0 * y[k])
    return out


@pytest.fixture(scope="session")
def paper3_compared() -> dict[str, sr.Result]:
    """``sr.compare("paper-3", dt=0.01)``, computed once per test process.

    Read by the viewer, plot and edge-case tests (which only read it: do not modify the
    results or their arrays).
    """
    return sr.compare("paper-3", dt=0.01)


@pytest.fixture
def robot3d() -> sr.Robot:
    """A fresh 3-D dual-arm robot (see :func:`build_3d_robot`)."""
    return build_3d_robot()


def cli_error(capfd: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """Run the CLI, expect exit 2 and exactly one ``spacerobot: error: ...`` line; return it."""
    from spacerobot.cli import main

    capfd.readouterr()
    status = main(argv)
    err = capfd.readouterr().err
    assert status == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("spacerobot: error: "), err
    return lines[0]
