"""Issue 16: ``[replay] robot``, a plant from another URDF of the same joint structure."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import numpy as np
import pytest
import tomllib

import spacerobot as sr
from spacerobot.errors import ScenarioError
from spacerobot.inputs.scenario import SCENARIO_DIR, load_scenario, scenario_from_dict
from spacerobot.model.loading import builtin_models
from spacerobot.physics.plant import ReplaySpec
from spacerobot.runs.study import study_from_dict

PAPER3 = tomllib.loads((SCENARIO_DIR / "paper-3.toml").read_text())
URDF = builtin_models()["paper_dual_arm"].read_text()
#: The start of arm1_link1 in the shipped URDF, to its mass (4.5 kg).
LINK1 = """<link name="arm1_link1">
    <inertial>
      <origin xyz="0.313 0 0" rpy="0 0 0"/>
      <mass value="{mass}"/>"""


def _with_link1_mass(mass: str) -> str:
    assert URDF.count(LINK1.format(mass="4.5")) == 1
    return URDF.replace(LINK1.format(mass="4.5"), LINK1.format(mass=mass))


def _paper3(**tables) -> dict:
    data = copy.deepcopy(PAPER3)
    data.update(copy.deepcopy(tables))
    return data


def _urdf(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def _scenario_file(folder: Path, replay: dict, name: str = "s.toml") -> Path:
    """paper-3 as a TOML file in ``folder`` with a ``[replay]`` table (strings only)."""
    lines = [f"{key} = {value!r}".replace("'", '"') for key, value in replay.items()]
    text = (SCENARIO_DIR / "paper-3.toml").read_text().replace(
        'dt = 0.001', 'dt = 0.002') + "\n[replay]\n" + "\n".join(lines) + "\n"
    path = folder / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def plain() -> sr.Result:
    """paper-3 at dt = 2 ms on its own robot (read only: shared by the tests below)."""
    return sr.run(scenario_from_dict(_paper3(dt=0.002)), outputs="summary")


def test_a_heavier_link_in_a_urdf_equals_its_mass_scale(tmp_path, plain):
    """Two routes to one plant: arm1_link1 10 % heavier in a copy of the URDF (relative to
    the scenario file), and [replay.perturb] mass_scale = 1.1 on that link."""
    heavy = _with_link1_mass(repr(4.5 * 1.1))
    _urdf(tmp_path, "heavy.urdf", heavy)
    from test_plant_control import _planned_once  # (one plan: both differ in [replay] only)

    by_file, by_scale = _planned_once([
        load_scenario(_scenario_file(tmp_path, {"robot": "heavy.urdf"})),
        _paper3(dt=0.002, replay={"perturb": {"links": [{"link": "arm1_link1",
                                                         "mass_scale": 1.1}]}})],
        outputs="summary")
    q_file, q_scale = by_file.arrays["q_simulated"], by_scale.arrays["q_simulated"]
    assert np.abs(q_file - plain.arrays["q_simulated"]).max() > 1e-6  # (the plant differs)
    np.testing.assert_allclose(q_file, q_scale, rtol=1e-12, atol=1e-12 * np.abs(q_scale).max())
    np.testing.assert_allclose(by_file.arrays["ee_simulated"], by_scale.arrays["ee_simulated"],
                               rtol=1e-12, atol=1e-12)
    # the plan is the plan's robot's: the same torques either way
    assert np.array_equal(by_file.arrays["tau"], by_scale.arrays["tau"])
    assert by_file.meta["scenario"]["replay"]["robot"] == str(tmp_path / "heavy.urdf")
    assert by_file.meta["robot"] == str(builtin_models()["paper_dual_arm"].resolve())


def test_longer_links_change_where_the_replay_goes(tmp_path):
    """The plant's kinematics are its own: a longer upper arm 1 moves its end-effector."""
    longer = URDF.replace('<origin xyz="0.619 0 0" rpy="0 0 0"/>',
                          '<origin xyz="0.629 0 0" rpy="0 0 0"/>', 1)
    assert longer != URDF
    path = _urdf(tmp_path, "longer.urdf", longer)
    result = sr.run(scenario_from_dict(_paper3(dt=0.002, replay={"robot": str(path)})),
                    outputs="summary")
    start = result.arrays["ee_simulated"][0] - result.arrays["ee_desired"][0]
    assert np.linalg.norm(start[0]) == pytest.approx(0.01, rel=1e-9)  # arm 1: 1 cm off
    assert np.linalg.norm(start[1]) < 1e-9  # arm 2 unchanged


def test_a_builtin_name_works_and_gives_todays_bits(plain):
    same = sr.run(scenario_from_dict(_paper3(dt=0.002, replay={"robot": "paper_dual_arm"})),
                  outputs="summary")
    assert np.array_equal(same.arrays["q_simulated"], plain.arrays["q_simulated"])
    # and in Python, where the other [replay] options are given
    scenario = sr.load_scenario("paper-3").with_options(dt=0.002)
    scenario.replay = ReplaySpec(robot="paper_dual_arm")
    assert np.array_equal(sr.run(scenario, outputs="summary").arrays["q_simulated"],
                          plain.arrays["q_simulated"])


@pytest.mark.parametrize("old, new, message", [
    ('<joint name="arm1_joint2" type="revolute">', '<joint name="arm1_elbow" type="revolute">',
     "joint 1: expected 'arm1_joint2' (revolute), found 'arm1_elbow' (revolute)"),
    ('<joint name="arm2_joint1" type="revolute">', '<joint name="arm2_joint1" type="prismatic">',
     "joint 2: expected 'arm2_joint1' (revolute), found 'arm2_joint1' (prismatic)"),
    ('<joint name="arm2_joint2" type="revolute">', '<joint name="arm2_joint2" type="fixed">',
     "joint 3: expected 'arm2_joint2' (revolute), found none (the file has 3 joints, the "
     "plan's robot 4)"),
    ('<link name="satellite">', '<link name="bus">',
     "root link (satellite) expected 'satellite', found 'bus'"),
])
def test_a_different_joint_structure_is_one_line_naming_the_joint(tmp_path, old, new, message):
    assert URDF.count(old) == 1
    text = URDF.replace(old, new)
    if "bus" in new:
        text = text.replace('<parent link="satellite"/>', '<parent link="bus"/>')
    path = _urdf(tmp_path, "other.urdf", text)
    with pytest.raises(ScenarioError) as info:  # (a table's source is the scenario's name)
        sr.run(scenario_from_dict(_paper3(dt=0.002, replay={"robot": str(path)})))
    assert str(info.value) == f"paper-3: replay.robot: {path}: {message}"


def test_a_missing_task_frame_is_named(tmp_path):
    path = _urdf(tmp_path, "other.urdf", URDF.replace('"arm1_ee"', '"arm1_tip"'))
    with pytest.raises(ScenarioError, match=re.escape(
            f"paper-3: replay.robot: {path}: no frame 'arm1_ee' (of tasks[0]); frames: ")):
        sr.run(scenario_from_dict(_paper3(dt=0.002, replay={"robot": str(path)})))


def test_a_missing_file_names_the_key():
    with pytest.raises(ScenarioError, match=r"^paper-3: replay.robot: nope.urdf: URDF file "
                                            r"not found$"):
        sr.run(scenario_from_dict(_paper3(replay={"robot": "nope.urdf"})))
    with pytest.raises(ScenarioError, match=r"^paper-3: replay.robot: .*nope: URDF file "
                                            r"not found; built-in models: dual_panda, "):
        sr.run(scenario_from_dict(_paper3(replay={"robot": "nope"})))
    with pytest.raises(ScenarioError, match=r"f.toml: replay.robot: empty"):
        scenario_from_dict(_paper3(replay={"robot": " "}), source="f.toml")


def test_the_cli_says_a_structure_mismatch_in_one_line(tmp_path, capfd):
    from conftest import cli_error

    _urdf(tmp_path, "other.urdf", URDF.replace('name="arm1_joint2"', 'name="arm1_elbow"'))
    path = _scenario_file(tmp_path, {"robot": "other.urdf"})
    line = cli_error(capfd, ["run", str(path), "--out", str(tmp_path / "out")])
    assert line == (f"spacerobot: error: {path}: replay.robot: {tmp_path / 'other.urdf'}: joint "
                    "1: expected 'arm1_joint2' (revolute), found 'arm1_elbow' (revolute)")
    assert not (tmp_path / "out").exists()


def test_a_study_sweeps_replay_robot_and_checks_each_run(tmp_path):
    _urdf(tmp_path, "heavy.urdf", _with_link1_mass("5.0"))
    _urdf(tmp_path, "other.urdf", URDF.replace('name="arm1_joint2"', 'name="arm1_elbow"'))
    base = scenario_from_dict(_paper3(dt=0.01, planner={"max_step": 0.02}, replay={}))
    study = study_from_dict({"base": base, "grid": {
        "replay.robot": ["paper_dual_arm", "heavy.urdf"]}}, source="st.toml",
        base_dir=tmp_path)
    runs = [spec.build() for spec in study.runs]
    assert [str(r.replay.robot) for r in runs] == ["paper_dual_arm",
                                                    str(tmp_path / "heavy.urdf")]
    # the file enters the run's hash by its content
    (tmp_path / "heavy.urdf").write_text(_with_link1_mass("5.5"))
    again = study_from_dict({"base": base, "grid": {
        "replay.robot": ["paper_dual_arm", "heavy.urdf"]}}, source="st.toml",
        base_dir=tmp_path)
    assert again.runs[0].hash == study.runs[0].hash != study.runs[1].hash != again.runs[1].hash
    with pytest.raises(sr.SpaceRobotError, match=r"st.toml: run 1 \(replay.robot='other.urdf'\): "
                                                 r"replay.robot: .*other.urdf: joint 1: "
                                                 "expected 'arm1_joint2'"):
        study_from_dict({"base": base, "grid": {"replay.robot": ["paper_dual_arm",
                                                                 "other.urdf"]}},
                        source="st.toml", base_dir=tmp_path)
