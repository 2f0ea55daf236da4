"""Edge cases: partial rotation tasks, offsets, custom trajectories, bad initial states,
huge grids, two-sample plans, ambiguous arm names, massless links, compare outputs."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import Q3D_JOINTS, build_3d_robot

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.inputs.scenario import load_scenario
from spacerobot.motion.trajectories import Reference
from spacerobot.planning.planner import Planner, task_frame_id
from spacerobot.runs.pipeline import initial_configuration


def _partial_rotation_tasks(robot):
    state = robot.state(robot.configuration(joints=Q3D_JOINTS))
    p3, p6 = state.frame_position("arm3_ee"), state.frame_position("arm6_ee")
    r6 = state.frame_rotation("arm6_ee")
    turn = r6 @ pin.exp3(np.array([0.0, 0.0, 0.6]))
    return [
        sr.EndEffectorTask("arm3_ee", sr.Line(p3, p3 + [0.05, 0.05, -0.05], 1, 1, 1),
                           axes="position"),
        sr.EndEffectorTask("arm6_ee", sr.Line(p6, p6 + [0.0, -0.05, 0.05], 1, 1, 1,
                                              start_rotation=r6, end_rotation=turn),
                           axes=["x", "y", "z", "rz"]),
    ]


def test_partial_rotation_rows_track_the_angular_velocity_component():
    robot = build_3d_robot()
    tasks = _partial_rotation_tasks(robot)
    q0 = robot.configuration(joints=Q3D_JOINTS)
    # no false drift error. dt = 10 ms (fixed steps; was 1 ms, 10x the steps): the rows are
    # solved exactly at every sample, so the check below holds at any step (measured
    # 1.2e-16 at 1 ms, 1.6e-16 at 10 ms), and the drift that partial rotation rows used to
    # report falsely is that of the untracked rotation, not an integration error
    plan = Planner(robot, tasks).plan(q0, np.zeros(6), 3.0, 1e-2)
    fid = robot.frame_id("arm6_ee")
    ref = tasks[1].trajectory.sample(plan.t)
    data = robot.model.createData()
    wz = []
    for q, v in zip(plan.q, plan.v):
        pin.forwardKinematics(robot.model, data, q, v)
        wz.append(pin.getFrameVelocity(robot.model, data, fid, pin.LOCAL_WORLD_ALIGNED).angular[2])
    assert np.abs(np.array(wz) - ref.angular_velocity[:, 2]).max() < 1e-9
    assert not tasks[1].tracks_full_orientation


def test_ik_with_an_offset_task_on_a_fresh_robot():
    scenario = load_scenario("paper-1")
    line = scenario.tasks[0].trajectory
    tasks = [sr.EndEffectorTask("arm1_ee", line, offset=(0.02, 0.0, 0.0)), scenario.tasks[1]]
    robot = sr.load_robot("paper_dual_arm")
    state = robot.state(robot.configuration())  # made before the offset frame exists
    q0 = initial_configuration(robot, replace(scenario, tasks=tasks))
    fid = task_frame_id(robot, tasks[0])
    point = robot.state(q0).frame_position(robot.model.frames[fid].name)
    assert np.allclose(point[:2], line.start_position()[:2], atol=1e-10)
    assert state.frame_position(robot.model.frames[fid].name).shape == (3,)


def test_close_offsets_get_distinct_frames():
    robot = sr.load_robot("paper_dual_arm")
    hold = sr.Hold([1.2, -0.4, 0.0])
    a = task_frame_id(robot, sr.EndEffectorTask("arm2_ee", hold, offset=(0.1234561, 0, 0)))
    b = task_frame_id(robot, sr.EndEffectorTask("arm2_ee", hold, offset=(0.1234564, 0, 0)))
    assert a != b
    assert robot.model.frames[b].placement.translation[0] == pytest.approx(0.6 + 0.1234564)


class Circle(sr.Trajectory):
    """A user trajectory: arm 1 on a small circle around its start [m]."""

    def __init__(self, centre, radius, period):
        self.c, self.r, self.w = np.asarray(centre, float), radius, 2 * np.pi / period

    def sample(self, t):
        t = np.atleast_1d(t)
        ang = self.w * t
        cos, sin = np.cos(ang), np.sin(ang)
        zeros = np.zeros_like(t)
        pos = self.c + self.r * np.stack([cos, sin, zeros], 1)
        vel = self.r * self.w * np.stack([-sin, cos, zeros], 1)
        acc = -self.r * self.w**2 * np.stack([cos, sin, zeros], 1)
        z3 = np.zeros((t.size, 3))
        return Reference(pos, vel, acc, None, z3, z3.copy())


def test_user_trajectory_subclass_runs_and_is_recorded():
    scenario = load_scenario("paper-2")
    scenario.tasks[0] = sr.EndEffectorTask("arm1_ee", Circle([1.25, 0.7, 0.0], 0.05, 2.0))
    scenario.duration = 1.0
    result = sr.run(scenario, dt=1e-3)
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-5
    assert result.meta["scenario"]["tasks"][0]["trajectory"]["type"] == "<Circle (Python)>"


@pytest.mark.parametrize("kwargs, key", [
    ({"base_position": (0.0, 0.0)}, "initial.base_position"),
    ({"momentum": (0.0,) * 5}, "initial.momentum"),
    ({"momentum": (0.0, 0.0, 0.0, 0.0, 0.0, float("nan"))}, "initial.momentum"),
    ({"ik_seed": (0.0, float("inf"), 0.0, 0.0)}, "initial.ik_seed"),
])
def test_initial_state_is_checked_in_python(kwargs, key):
    with pytest.raises(sr.ScenarioError, match=key.replace(".", r"\.")):
        sr.InitialState(**kwargs)


def test_grid_too_large_is_a_clear_error(tmp_path, capfd):
    status = main(["run", "paper-1", "--dt", "1e-300", "--out", str(tmp_path / "o")])
    err = capfd.readouterr().err
    assert status == 2 and "at most" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_two_sample_redundant_plan_has_acceleration():
    robot = sr.load_robot("paper_dual_arm")
    scenario = load_scenario("paper-1")
    tasks = [scenario.tasks[0], replace(scenario.tasks[1], axes=("x",))]
    q0 = initial_configuration(robot, replace(scenario, tasks=tasks))
    line = sr.Line([1.3, 0.7, 0.0], [1.3, 0.2, 0.0], 0.0, 5.0, 0.0)  # constant speed
    tasks[0] = sr.EndEffectorTask("arm1_ee", line)
    plan = Planner(robot, tasks).plan(q0, np.zeros(6), 1e-3, 1e-3)
    assert len(plan.t) == 2 and np.abs(plan.a).max() > 0
    # the trapezoid rule on a gives the velocity change (second order in dt)
    dv = plan.v[1] - plan.v[0]
    assert np.abs(0.5e-3 * (plan.a[0] + plan.a[1]) - dv).max() < 1e-3 * np.abs(dv).max()


def _write(tmp_path: Path, text: str, name: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


_LINK = ('<link name="{n}"><inertial><origin xyz="{c} 0 0"/><mass value="{m}"/>'
         '<inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial></link>')
_JOINT = ('<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/>'
          '<origin xyz="{x} {y} 0"/><axis xyz="0 0 1"/>'
          '<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>')


def _two_arm_urdf(names, distal_mass=1.0):
    parts = ['<robot name="t">', _LINK.format(n="sat", c=0, m=50, i=2.0)]
    for arm, (j1, j2), y in zip(("a", "b"), names, (0.3, -0.3)):
        parts += [_JOINT.format(n=j1, p="sat", c=f"{arm}1", x=0.4, y=y),
                  _LINK.format(n=f"{arm}1", c=0.2, m=2, i=0.05),
                  _JOINT.format(n=j2, p=f"{arm}1", c=f"{arm}2", x=0.5, y=0),
                  _LINK.format(n=f"{arm}2", c=0.2, m=distal_mass, i=0.02 * distal_mass)]
    return "\n".join(parts + ["</robot>"])


def test_arm_names_are_unique(tmp_path):
    path = _write(tmp_path, _two_arm_urdf((("joint1", "joint2"), ("joint3", "joint4"))), "a.urdf")
    robot = sr.load_robot(path)
    # links a1, a2 share no prefix up to a separator ('a' is a fragment): the first link
    assert [arm.name for arm in robot.arms] == ["a1", "b1"]


def test_massless_distal_link_is_fixed_with_a_warning_or_refused_when_strict(tmp_path):
    urdf = _two_arm_urdf((("a_j1", "a_j2"), ("b_j1", "b_j2")), distal_mass=0.0)
    path = _write(tmp_path, urdf, "z.urdf")
    with pytest.raises(sr.ModelError, match="(?s)2 problems.*'a_j2'.*moves no inertia.*'b_j2'"):
        sr.load_robot(path, strict=True)
    with pytest.warns(sr.SpaceRobotWarning, match="'a_j2'.*moves no inertia.*fixed at 0"):
        robot = sr.load_robot(path)
    assert robot.joint_names == ("a_j1", "b_j1")


@pytest.mark.xdist_group("paper-3-compared")  # shares paper3_compared with the viz tests
def test_summary_reports_the_replayed_satellite_pose(paper3_compared):
    result = paper3_compared["ignored"]  # sr.run("paper-3", "ignored", dt=1e-2)
    summary = result.summary()
    assert np.allclose(summary["final_base_position"], result.q_simulated[-1, :3])
    assert np.allclose(summary["final_base_position_planned"], result.q[-1, :3])
    # with momentum ignored, plan and replay disagree on where the satellite ends
    assert np.linalg.norm(result.q_simulated[-1, :3] - result.q[-1, :3]) > 0.05


def test_compare_checks_both_outputs_before_running(tmp_path, capfd):
    out = tmp_path / "cmp"
    out.mkdir()
    (out / "considered").write_text("not a folder")
    status = main(["compare", "paper-1", "--dt", "0.01", "--out", str(out)])
    assert status == 2 and "considered" in capfd.readouterr().err
    assert not (out / "ignored").exists()


def test_robot_reused_between_scenarios_gives_the_same_results():
    """A Robot reused for another scenario (compare, batches) plans and replays as a fresh one.

    Regression: Pinocchio 4.1's computeCentroidalMomentum (once used for the replay's
    momentum) left the shared Data in a state that corrupted the next plan's accelerations
    (replay off by 3.7 mm on paper-1 after paper-2).
    """
    shared = sr.load_robot("paper_dual_arm")
    pin.computeCentroidalMomentum(shared.model, shared.data, pin.neutral(shared.model),
                                  np.ones(shared.nv))
    # the first run only leaves its state in the shared Data: its first second does that
    first = replace(load_scenario("paper-2").with_options(dt=0.05), duration=1.0)
    sr.run(first, robot=shared)
    second = load_scenario("paper-1").with_options(dt=0.05)
    reused = sr.run(second, robot=shared)
    fresh = sr.run(second)
    for key in ("a", "tau", "q_simulated", "ee_simulated", "base_residual"):
        np.testing.assert_allclose(reused.arrays[key], fresh.arrays[key], rtol=0, atol=1e-12)
