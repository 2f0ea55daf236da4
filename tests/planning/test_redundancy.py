"""Redundant task systems: the null-space posture objective (spacerobot.planning.redundancy).

The 3-D robot of ``conftest.py`` tracks the positions of both end-effectors: 6 task rows
for 9 joints (the 6-DOF arm is redundant by 3). Checked:

* at random states, the difference between the velocity with the objective and the
  minimum-norm one is a pure null-space motion: ``A_O dv = 0`` and ``J dv = 0`` (the
  momentum rows and the tracked rows are not disturbed), and it is not zero;
* along a plan, the objective brings the joints much closer to the rest posture than the
  minimum-norm rates, while the replay still tracks the tasks, the base needs no thrust,
  and the momentum is ``h0 + ∫ W_O dt``;
* the configuration errors (no redundancy, wrong posture size, bad gain) and the TOML keys.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import Q3D_JOINTS, build_3d_robot, cumulative_simpson, q3d_start

import spacerobot as sr
from spacerobot.inputs.scenario import scenario_from_dict
from spacerobot.physics.momentum import momentum

DT = 0.01
BASE = dict(base_position=(0.1, -0.05, 0.02), base_rpy=(0.05, -0.08, 0.12))
#: Rest posture: the start joints with the 6-DOF arm's joints moved away.
REST = Q3D_JOINTS + np.array([0.0, 0.0, 0.0, 0.2, -0.2, 0.2, 0.3, -0.3, 0.2])

# one process for the module: the two plans (module fixture) are made once
pytestmark = pytest.mark.xdist_group("redundancy-plans")


def _tasks(robot: sr.Robot) -> list[sr.EndEffectorTask]:
    q0 = q3d_start(robot)
    pin.framesForwardKinematics(robot.model, robot.data, q0)
    p3 = robot.data.oMf[robot.model.getFrameId("arm3_ee")].translation.copy()
    p6 = robot.data.oMf[robot.model.getFrameId("arm6_ee")].translation.copy()
    line6 = sr.Line(p6, p6 + np.array([0.1, 0.12, -0.08]), 0.8, 0.6, 0.8)
    line3 = sr.Line(p3, p3 + np.array([-0.05, 0.04, 0.06]), 0.7, 0.5, 0.7, t_start=0.3)
    return [sr.EndEffectorTask("arm6_ee", line6, axes="position"),
            sr.EndEffectorTask("arm3_ee", line3, axes="position")]


def _scenario(robot: sr.Robot, posture: sr.Posture | None) -> sr.Scenario:
    loads = [sr.Load("satellite", force=sr.Sine([0.2, -0.1, 0.15], 0.4), point="com"),
             sr.Load("arm6_ee", force=[0.05, 0.02, -0.04], expressed_in="body")]
    return sr.Scenario("redundant", "(in code)", _tasks(robot), loads, duration=3.0, dt=DT,
                       initial=sr.InitialState(**BASE, momentum=[0.02, 0.0, -0.01, 0.0, 0.03,
                                                                 0.01],
                                               joints=Q3D_JOINTS.tolist()),
                       redundancy=posture)


def test_null_space_motion_leaves_task_and_momentum_rows_alone():
    robot = build_3d_robot()
    tasks = _tasks(robot)
    plain = sr.Planner(robot, tasks)
    posture = sr.Planner(robot, tasks, redundancy=sr.Posture(3.0, REST))
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(5):
        q = robot.configuration(rng.normal(size=3), pin.exp3(rng.normal(size=3)),
                                Q3D_JOINTS + rng.normal(0, 0.2, robot.nj))
        posture.set_posture(q)  # θ_rest = REST (given), q only for the wrap mask
        h, xdot = rng.normal(size=6), rng.normal(size=6)
        v0 = plain.velocity(q, h, xdot, t=0.0)
        v1 = posture.velocity(q, h, xdot, t=0.0)
        a_o, jac = plain.matrices(q)
        dv = v1 - v0
        assert np.linalg.norm(dv[6:]) > 1e-2  # the objective does move the joints
        for m in (a_o, jac):
            worst = max(worst, np.abs(m @ dv).max() / np.linalg.norm(dv))
        np.testing.assert_allclose(a_o @ v1, h, atol=1e-10)
        np.testing.assert_allclose(jac @ v1, xdot, atol=1e-10)
        # the joint part of dv is the null-space projection of k (θ_rest − θ)
        gjm = jac[:, 6:] - jac[:, :6] @ np.linalg.solve(a_o[:, :6], a_o[:, 6:])
        null = np.eye(robot.nj) - np.linalg.pinv(gjm) @ gjm
        np.testing.assert_allclose(dv[6:], null @ (3.0 * (REST - robot.joints(q))), atol=1e-10)
    print(f"null-space motion: max |A dv|, |J dv| / |dv| = {worst:.3g}")
    assert worst < 1e-12


@pytest.fixture(scope="module")
def plans() -> dict:
    out = {}
    for key, posture in (("min_norm", None), ("posture", sr.Posture(2.0, REST.tolist()))):
        robot = build_3d_robot()
        out[key] = (robot, sr.run(_scenario(robot, posture), robot=robot))
    return out


def test_posture_objective_keeps_the_joints_near_the_rest_posture(plans):
    dev = {}
    for key, (robot, result) in plans.items():
        joints = np.array([robot.joints(q) for q in result.q])
        dev[key] = np.linalg.norm(joints - REST, axis=1)
    print(f"|θ − θ_rest| at the end: minimum norm {dev['min_norm'][-1]:.3f} rad, "
          f"posture {dev['posture'][-1]:.3f} rad (start {dev['posture'][0]:.3f})")
    assert dev["min_norm"][0] == dev["posture"][0] > 0.5
    assert dev["posture"][-1] < 0.5 * dev["min_norm"][-1]
    assert dev["posture"][-1] < 0.5 * dev["posture"][0]


@pytest.mark.parametrize("key", ["min_norm", "posture"])
def test_redundant_plans_track_and_keep_the_momentum_equations(plans, key):
    robot, result = plans[key]
    a = result.arrays
    err = np.linalg.norm(a["ee_simulated"] - a["ee_desired"], axis=2).max()
    residual = np.abs(a["base_residual"]).max()
    # momentum: the plan's state and A_O(q) v both equal h0 + ∫ W_O (Simpson of the wrench)
    h_int = a["momentum"][0] + cumulative_simpson(a["wrench"], DT)
    h_motion = np.array([momentum(robot.model, robot.data, q, v)
                         for q, v in zip(a["q"], a["v"])])
    scale = np.abs(h_int).max()
    print(f"{key}: replay error {err:.3g} m, base residual {residual:.3g}, momentum "
          f"{np.abs(a['momentum'] - h_int).max() / scale:.3g}, "
          f"{np.abs(h_motion - h_int).max() / scale:.3g}")
    np.testing.assert_allclose(a["momentum"][0], [0.02, 0.0, -0.01, 0.0, 0.03, 0.01], atol=1e-15)
    assert err < 1e-4
    # non-square systems: a is differentiated along the motion at the plan's nodes (was
    # second-order differences of sampled v: 2.5e-4 at dt = 10 ms); now ~1e-7
    assert residual < 1e-6
    assert np.abs(a["momentum"] - h_int).max() < 1e-7 * scale
    assert np.abs(h_motion - h_int).max() < 1e-7 * scale


def test_posture_configuration_errors():
    robot = build_3d_robot()
    tasks = _tasks(robot)
    with pytest.raises(sr.ScenarioError, match="gain: must be a finite number > 0"):
        sr.Posture(0.0)
    full = [sr.EndEffectorTask("arm6_ee", sr.Hold([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
                               axes="pose"),
            sr.EndEffectorTask("arm3_ee", tasks[1].trajectory, axes="position")]
    with pytest.raises(sr.ScenarioError, match="9 rows for 9 joints; a null-space objective"):
        sr.Planner(robot, full, redundancy=sr.Posture(1.0))
    planner = sr.Planner(robot, tasks, redundancy=sr.Posture(1.0, [0.0] * 4))
    with pytest.raises(sr.ScenarioError, match=r"posture\.joints: expected 9 numbers .*arm3_j1"):
        planner.plan(q3d_start(robot), np.zeros(6), 0.1, DT)


def test_posture_in_scenario_tables(plans):
    _, result = plans["posture"]
    table = result.meta["scenario"]
    assert table["planner"]["posture"] == {"gain": 2.0, "joints": REST.tolist()}
    table = dict(table, loads=[])  # the sine load is a profile table too; covered elsewhere
    again = scenario_from_dict(table, source="round-trip")
    assert again.redundancy == sr.Posture(2.0, REST.tolist())
    for bad, message in (({"gain": -1.0}, r"planner\.posture\.gain: must be > 0"),
                         ({"gain": 1.0, "rest": [0]}, r"planner\.posture\.rest: unknown key")):
        broken = dict(table, planner={"posture": bad})
        with pytest.raises(sr.ScenarioError, match=message):
            scenario_from_dict(broken, source="bad.toml")
