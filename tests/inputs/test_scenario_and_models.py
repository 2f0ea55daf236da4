"""Scenario files round-trip, default end-effectors, and the models folder is complete."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yourdfpy

import spacerobot as sr
from spacerobot.inputs.scenario import builtin_scenarios, load_scenario, scenario_from_dict
from spacerobot.model.robot import builtin_models

MODELS = Path(__file__).resolve().parents[2] / "models"


@pytest.mark.parametrize("name", sorted(builtin_scenarios()))
def test_scenario_round_trips_through_its_table(name):
    scenario = load_scenario(name)
    table = scenario.to_dict()
    again = scenario_from_dict(table, source="round-trip").to_dict()
    assert again == table
    # the references are the same functions of time
    t = np.linspace(0, scenario.duration, 101)
    for a, b in zip(scenario.tasks, scenario_from_dict(table).tasks):
        assert np.array_equal(a.trajectory.sample(t).position, b.trajectory.sample(t).position)


def test_tasks_without_frame_take_the_arm_tips(tmp_path):
    text = builtin_scenarios()["paper-1"].read_text()
    text = text.replace('frame = "arm1_ee"\n', "").replace('frame = "arm2_ee"\n', "")
    urdf = MODELS / "paper_dual_arm" / "paper_dual_arm.urdf"
    text = text.replace('robot = "paper_dual_arm"', f'robot = "{urdf}"')
    path = tmp_path / "tips.toml"
    path.write_text(text)
    result = sr.run(path, dt=0.01)
    assert list(result.ee_names) == ["arm1_ee", "arm2_ee"]
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-4


def test_python_scenario_goes_into_the_metadata():
    line = sr.Line([1.3, 0.7, 0], [1.3, 0.2, 0], 1.5, 2.0, 1.5)
    tasks = [sr.EndEffectorTask("arm1_ee", line),
             sr.EndEffectorTask("arm2_ee", sr.Hold([1.2, -0.4, 0]))]
    push = sr.Load("satellite", force=lambda t: [0.2 * t, 0.0, 0.0], point="com", name="ramp")
    scenario = sr.Scenario("py", "paper_dual_arm", tasks, [push], duration=1.0, dt=0.01,
                           initial=sr.InitialState(ik_seed=[0.5, -1.0, -0.5, 1.0]))
    result = sr.run(scenario)
    meta = result.meta["scenario"]
    assert meta["loads"][0]["force"].startswith("<callable")
    assert meta["tasks"][0]["trajectory"]["type"] == "line"
    # the time-varying load is integrated into the momentum: P_x(t) = 0.1 t^2
    assert result.momentum[-1, 0] == pytest.approx(0.1 * 1.0**2, rel=1e-9)


@pytest.mark.parametrize("folder", sorted(p for p in MODELS.iterdir() if p.is_dir()))
def test_model_folder_is_complete_and_loads(folder):
    assert (folder / "README.md").is_file(), f"{folder.name}: README.md missing"
    urdfs = sorted(folder.glob("*.urdf"))
    assert urdfs, f"{folder.name}: no URDF"
    robot = sr.load_robot(urdfs[0])
    assert builtin_models()[folder.name] == urdfs[0]
    # total mass equals the sum over the URDF's inertials (read independently)
    urdf = yourdfpy.URDF.load(str(urdfs[0]), load_meshes=False, build_scene_graph=False)
    masses = sum(link.inertial.mass for link in urdf.robot.links if link.inertial is not None)
    assert robot.mass == pytest.approx(masses, rel=1e-12)
    assert robot.arms and all(arm.tip_frame for arm in robot.arms)


def test_robot_state_answers_from_one_update():
    robot = sr.load_robot("paper_dual_arm")
    q = robot.configuration([0.1, 0.2, 0.0], joints=[0.0, 0.0, 0.0, 0.0])
    state = robot.state(q, np.ones(robot.nv))
    # straight arms along x: tip at mount + 0.619 + 0.6
    assert np.allclose(state.frame_position("arm1_ee"), [0.1 + 0.421 + 1.219, 0.2 + 0.3, 0.0])
    assert np.allclose(state.frame_rotation("arm2_ee"), np.eye(3))
    assert not state.q.flags.writeable and not state.v.flags.writeable
    assert np.allclose(state.joints(), 0.0)
    assert state.momentum().shape == (6,)
    masses = [60.15, 4.5, 1.5, 4.5, 1.5]
    xs = [0.1, 0.1 + 0.421 + 0.313, 0.1 + 0.421 + 0.619 + 0.287] * 1
    expected_x = (masses[0] * xs[0] + 2 * (4.5 * xs[1] + 1.5 * xs[2])) / sum(masses)
    assert state.com()[0] == pytest.approx(expected_x, rel=1e-12)
    with pytest.raises(sr.FrameNotFound):
        state.frame_position("nope")
    with pytest.raises(ValueError):
        robot.state(q[:5])


def test_offset_task_tracks_a_point_off_the_frame():
    scenario = load_scenario("paper-2")
    line = sr.Line([1.35, 0.7, 0.0], [1.35, 0.2, 0.0], 1.5, 2.0, 1.5)
    scenario.tasks[0] = sr.EndEffectorTask("arm1_ee", line, offset=[0.05, 0.0, 0.0])
    scenario.duration = 1.0
    result = sr.run(scenario, dt=1e-3)
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-5
    # the frame itself is 5 cm behind the tracked point, along the last link
    robot = sr.load_robot("paper_dual_arm")
    tip = robot.state(result.q_simulated[-1]).frame_position("arm1_ee")
    assert np.linalg.norm(tip - result.ee_simulated[-1, 0]) == pytest.approx(0.05, abs=1e-9)
