"""The RKMK4 integrator is fourth order on the manifold (plan and replay alike).

Halving the step divides the error by ≈ 16. A Runge-Kutta step that adds the stage
velocities on the group without the dexp⁻¹ correction is only second order (ratio 4):
the free-flyer's rotation and translation do not commute.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import spacerobot as sr
from spacerobot.inputs.scenario import load_scenario
from spacerobot.physics.dynamics import replay
from spacerobot.planning.planner import Planner
from spacerobot.runs.pipeline import initial_configuration


def _free_replay_end(robot, q0, v0, dt, duration=1.0):
    t = np.arange(int(round(duration / dt)) + 1) * dt
    return replay(robot, sr.LoadSet(robot, []), t, q0, v0).q[-1]


def test_replay_converges_with_order_4():
    robot = sr.load_robot("paper_dual_arm")
    rng = np.random.default_rng(11)
    q0 = robot.configuration(joints=[0.5, -1.0, -0.5, 1.0])
    v0 = rng.normal(size=robot.nv)
    ref = _free_replay_end(robot, q0, v0, 0.04 / 16)
    errs = [np.linalg.norm(pin.difference(robot.model, ref, _free_replay_end(robot, q0, v0, dt)))
            for dt in (0.04, 0.02, 0.01)]
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert all(13.0 < r < 19.0 for r in ratios), (errs, ratios)


def test_plan_converges_with_order_4():
    robot = sr.load_robot("paper_dual_arm")
    scenario = load_scenario("paper-3")
    planner = Planner(robot, scenario.tasks, sr.LoadSet(robot, scenario.loads))
    q0 = initial_configuration(robot, scenario)

    def end(dt):
        plan = planner.plan(q0, np.zeros(6), 5.0, dt)
        return plan.q[-1], plan.momentum[-1]

    q_ref, h_ref = end(0.1 / 16)
    errs = []
    for dt in (0.1, 0.05, 0.025):
        q, h = end(dt)
        dq = np.linalg.norm(pin.difference(robot.model, q_ref, q))
        errs.append(dq + np.linalg.norm(h - h_ref))
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert all(13.0 < r < 19.0 for r in ratios), (errs, ratios)
