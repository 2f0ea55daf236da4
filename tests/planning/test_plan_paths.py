"""The plan's cheaper code paths checked bit for bit against the plain computation."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

import spacerobot as sr
from spacerobot.integrate.stepping import ErrorScale
from spacerobot.runs.pipeline import prepare


def test_tangent_rows_are_the_error_scale_of_each_row() -> None:
    """The knots' halving test sizes all rows at once: ErrorScale's value of each row (no
    vector part), bit for bit, NaN rows NaN, infinite rows infinite."""
    rng = np.random.default_rng(3)
    rows = rng.normal(size=(40, 10)) * 10.0 ** rng.integers(-12, 3, size=(40, 1))
    rows[3, 4] = np.nan
    rows[7, 1] = np.inf
    rows[9] = 0.0
    rows[11, :3] = -0.0
    scale = ErrorScale(0.37, np.ones(6))
    expected = np.array([scale(row, ()) for row in rows.tolist()])
    got = scale.tangent_rows(rows)
    assert np.isnan(got[3]) and np.isinf(got[7]) and got[9] == 0.0
    assert got.tobytes() == expected.tobytes()


def test_finish_samples_are_the_kinematics_of_each_sample() -> None:
    """The plan's dense output reads each sample's joint placements once and moves the task
    points itself: the task frames' positions are updateFramePlacement's at every sample,
    bit for bit (paper-3, its first 0.3 s)."""
    scenario = replace(sr.load_scenario("paper-3"), duration=0.3)
    robot = sr.load_robot(scenario.robot)
    setup = prepare(scenario, robot=robot)
    plan = setup.planner.plan(setup.q0, scenario.initial.momentum, scenario.duration,
                              scenario.dt, tol=setup.plan_tol,
                              max_step=scenario.internal_max_step)
    model, data = robot.model, robot.model.createData()
    frames = np.empty_like(plan.ee_position)
    for k, q_k in enumerate(plan.q):
        pin.forwardKinematics(model, data, q_k)
        for i, fid in enumerate(setup.planner.frame_ids):
            frames[k, i] = pin.updateFramePlacement(model, data, fid).translation
    assert len(plan.t) == 301 and np.abs(frames).max() > 0.1
    assert frames.tobytes() == plan.ee_position.tobytes()


def test_the_rotation_and_translation_of_a_live_placement_follow_the_kinematics() -> None:
    """The finish step copies the rotation and translation views of the data's joint
    placements after each sample's kinematics: they are live (no stale copies)."""
    robot = sr.load_robot("paper_dual_arm")
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(2)
    q = [pin.integrate(model, pin.neutral(model), rng.normal(size=model.nv)) for _ in range(2)]
    pin.forwardKinematics(model, data, q[0])
    entry = data.oMi[model.njoints - 1]
    rotation, translation = entry.rotation, entry.translation
    before = rotation.copy(), translation.copy()
    pin.forwardKinematics(model, data, q[1])
    fresh = model.createData()
    pin.forwardKinematics(model, fresh, q[1])
    assert not np.array_equal(before[0], rotation) and not np.array_equal(before[1], translation)
    assert rotation.tobytes() == fresh.oMi[model.njoints - 1].rotation.tobytes()
    assert translation.tobytes() == fresh.oMi[model.njoints - 1].translation.tobytes()
