"""The planner's bookkeeping shortcuts checked against the plain computation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import q3d_start

import spacerobot as sr
from spacerobot.planning.planner import Planner

AXES = [("x", "y"), ("rx", "rz"), ("y", "rz"), ("z", "rx", "ry"), ("x", "y", "z", "rx", "ry", "rz")]


@pytest.mark.parametrize("axes", AXES, ids=["-".join(a) for a in AXES])
def test_sampled_references_are_the_task_rows_of_the_twists(robot3d: sr.Robot, axes) -> None:
    """Linear, angular and mixed rows, a moving and a static task: the rates are the task
    rows of ``[v; ω]`` and ``[a; α]``, the positions and rotations those of the samples."""
    state = robot3d.state(q3d_start(robot3d))
    p3, p6 = state.frame_position("arm3_ee"), state.frame_position("arm6_ee")
    line = sr.Line(p3, p3 + np.array([0.04, -0.03, 0.02]), 0.4, 0.6, 0.4,
                   start_rotation=[0.1, 0.2, 0.3], end_rotation=[0.3, -0.1, 0.2])
    hold = sr.Hold(p6, rotation=[0.2, 0.1, -0.1])
    tasks = [sr.EndEffectorTask("arm3_ee", line, axes=axes),
             sr.EndEffectorTask("arm6_ee", hold, axes=axes)]
    planner = Planner(robot3d, tasks)
    for times in (np.array([0.05, 0.3, 0.71, 1.2, 1.6]), np.array([0.5]), np.array([0.2, 0.9])):
        positions, rotations, xdot, xddot = planner.sample_references(times)
        for k, task in enumerate(tasks):
            ref = task.trajectory.sample(times)
            rows = list(task.rows)
            sl = planner.task_slices[k]
            pos = ref.position if len(ref.position) == len(times) \
                else np.repeat(ref.position, len(times), axis=0)
            rot = ref.rotation if len(ref.rotation) == len(times) \
                else np.repeat(ref.rotation, len(times), axis=0)
            assert np.array_equal(xdot[:, sl], np.broadcast_to(
                np.hstack([ref.velocity, ref.angular_velocity])[:, rows], xdot[:, sl].shape))
            assert np.array_equal(xddot[:, sl], np.broadcast_to(
                np.hstack([ref.acceleration, ref.angular_acceleration])[:, rows],
                xddot[:, sl].shape))
            assert np.array_equal(positions[k], pos)
            assert np.array_equal(rotations[k], rot)
    # the static task's repeated samples are shared between calls: read-only
    with pytest.raises(ValueError):
        planner.sample_references(np.array([0.5]))[0][1][0, 0] = 1.0


def test_pinocchio_hands_out_live_entries(robot3d: sr.Robot) -> None:
    """The batch looks up each Data's ``com`` and ``oMi`` containers (and the finish step
    the entries of ``oMi`` and the joint Jacobians ``J``) once: they must follow the
    kinematics computed afterwards."""
    model = robot3d.model
    data = model.createData()
    coms, placements, joint_jac = data.com, data.oMi, data.J
    com = coms[0]  # (a view of the CoM, held: the batch's and the finish step's)
    entry, entries = placements[model.njoints - 1], list(data.oMi)
    seen = []
    for base in ((0.1, -0.05, 0.02), (0.3, 0.2, -0.1)):
        pin.computeCentroidalMap(model, data, q3d_start(robot3d, base_position=base))
        fresh = data.oMi[model.njoints - 1].homogeneous
        assert np.array_equal(entry.homogeneous, fresh)
        assert np.array_equal(placements[2].homogeneous, data.oMi[2].homogeneous)
        for j, e in enumerate(entries):
            assert np.array_equal(e.homogeneous, data.oMi[j].homogeneous)
        assert np.array_equal(coms[0], data.com[0])
        assert np.array_equal(com, data.com[0])
        assert np.array_equal(joint_jac, np.array(data.J))
        seen.append((fresh, data.com[0].copy(), joint_jac.copy()))
    assert not np.array_equal(seen[0][0], seen[1][0])  # (the two states differ)
    assert not np.array_equal(seen[0][1], seen[1][1])
    assert not np.array_equal(seen[0][2], seen[1][2])


@pytest.mark.parametrize("axes", AXES, ids=["-".join(a) for a in AXES])
def test_task_jacobians_are_the_frame_jacobians(robot3d: sr.Robot, axes) -> None:
    """Planner.task_jacobians (the finish step's, from data.J of many configurations at
    once) gives the task rows of pin.getFrameJacobian (LOCAL_WORLD_ALIGNED), bit for bit:
    linear, angular, mixed and non-contiguous rows, two arms of other lengths."""
    model = robot3d.model
    data = model.createData()
    state = robot3d.state(q3d_start(robot3d))
    tasks = [sr.EndEffectorTask(f, sr.Hold(state.frame_position(f), rotation=[0.1, 0.2, 0.3]),
                                axes=axes) for f in ("arm3_ee", "arm6_ee")]
    planner = Planner(robot3d, tasks)
    rng = np.random.default_rng(5)
    n = 8
    joint_jac = np.empty((n, 6, model.nv))
    positions = np.empty((n, len(tasks), 3))
    expected = np.empty((n, planner.m, model.nv))
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for k in range(n):
        q = pin.integrate(model, q3d_start(robot3d), rng.normal(size=model.nv))
        pin.computeJointJacobians(model, data, q)
        joint_jac[k] = data.J
        for i, fid in enumerate(planner.frame_ids):
            positions[k, i] = pin.updateFramePlacement(model, data, fid).translation
            expected[k, planner.task_slices[i]] = pin.getFrameJacobian(
                model, data, fid, lwa)[list(tasks[i].rows)]
    got = planner.task_jacobians(joint_jac, positions)
    assert got.tobytes() == expected.tobytes()
    assert np.abs(expected).max() > 0.1
