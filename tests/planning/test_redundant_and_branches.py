"""Non-square (redundant) task systems and the elbow branch chosen by the IK seed."""

from __future__ import annotations

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.inputs.scenario import load_scenario


def _paper3(**changes) -> sr.Scenario:
    scenario = load_scenario("paper-3")
    for key, value in changes.items():
        setattr(scenario, key, value)
    return scenario


def test_redundant_tasks_plan_and_replay():
    """Arm 2 tracks only x: 3 task rows for 4 joints (minimum-norm joint rates)."""
    scenario = _paper3()
    line, hold = scenario.tasks[0].trajectory, scenario.tasks[1].trajectory
    scenario.tasks = [sr.EndEffectorTask("arm1_ee", line, axes=("x", "y")),
                      sr.EndEffectorTask("arm2_ee", hold, axes=("x",))]
    result = sr.run(scenario, "considered", dt=1e-3)
    err = np.abs(result.ee_simulated - result.ee_desired)
    assert err[:, 0, :2].max() < 1e-5  # arm 1, x and y [m]
    assert err[:, 1, 0].max() < 1e-5   # arm 2, x only
    assert err[:, 1, 1].max() > 1e-3   # arm 2 y is free: it moves
    # the momentum rows stay exact, so the base needs no thrust
    assert np.abs(result.base_residual).max() < 1e-4
    # accelerations (differentiated along the motion at the planner's nodes) are dv/dt,
    # checked with fourth-order central differences of the sampled v
    v = result.v
    fd = (v[:-4] - 8.0 * v[1:-3] + 8.0 * v[3:-1] - v[4:]) / (12 * 1e-3)
    assert np.abs(fd - result.a[2:-2]).max() < 1e-6 * np.abs(result.a).max() + 1e-9
    summary = result.summary()["ee_error_mm"]
    assert set(summary["arm2_ee"]) == {"x"}  # untracked axes are not reported


def test_redundant_joint_rates_are_minimum_norm():
    robot = sr.load_robot("paper_dual_arm")
    scenario = _paper3()
    tasks = [sr.EndEffectorTask("arm1_ee", scenario.tasks[0].trajectory, axes=("x", "y")),
             sr.EndEffectorTask("arm2_ee", scenario.tasks[1].trajectory, axes=("x",))]
    planner = sr.Planner(robot, tasks)
    rng = np.random.default_rng(3)
    q = robot.configuration(joints=[1.0, -1.3, -1.0, 1.7])
    h, xdot = rng.normal(size=6), rng.normal(size=3)
    v = planner.velocity(q, h, xdot, t=0.0)
    a_o, jac = planner.matrices(q)
    assert np.allclose(a_o @ v, h, atol=1e-10) and np.allclose(jac @ v, xdot, atol=1e-10)
    # any other solution differs by a null-space motion and has larger joint rates
    base = np.linalg.solve(a_o[:, :6], a_o[:, 6:])
    gjm = jac[:, 6:] - jac[:, :6] @ base
    null = np.linalg.svd(gjm)[2][-1]
    other = v[6:] + 0.1 * null
    assert np.linalg.norm(other) > np.linalg.norm(v[6:])
    assert abs(null @ v[6:]) < 1e-10


@pytest.mark.parametrize("seed, sign", [([0.5, -1.0, -0.5, 1.0], (-1, 1)),
                                        ([0.5, 1.0, -0.5, -1.0], (1, -1))])
def test_ik_seed_selects_the_elbow_branch(seed, sign):
    scenario = _paper3(initial=sr.InitialState(ik_seed=seed), duration=1.0)
    result = sr.run(scenario, dt=1e-3, outputs="summary")  # (q and ee_simulated: the same)
    joints = sr.load_robot("paper_dual_arm").joints(result.q[0])
    assert np.sign(joints[1]) == sign[0] and np.sign(joints[3]) == sign[1]
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-5


def test_replay_rejects_bad_grids_and_torques():
    robot = sr.load_robot("paper_dual_arm")
    loads = sr.LoadSet(robot, [])
    q0, v0 = robot.configuration(joints=[0.5, -1.0, -0.5, 1.0]), np.zeros(robot.nv)
    with pytest.raises(sr.ScenarioError, match="uniform"):
        sr.replay(robot, loads, np.array([0.0, 0.1, 0.3]), q0, v0)
    with pytest.raises(sr.ScenarioError, match=r"shape \(3, 4\)"):
        sr.replay(robot, loads, np.array([0.0, 0.1, 0.2]), q0, v0, np.zeros((3, 3)))
