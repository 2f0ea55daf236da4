"""Bad inputs found in a review pass: each gets its one-line error (or now runs)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import cli_error

import spacerobot as sr
from spacerobot.errors import ModelError, MountError, ScenarioError
from spacerobot.scenario import load_scenario

ARM = """<?xml version="1.0"?>
<robot name="r">
  <link name="sat"><inertial><mass value="100"/><inertia ixx="10" iyy="10" izz="10"
    ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="sat"/><child link="l1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="l1"><inertial><mass value="MASS"/><inertia ixx="0.1" iyy="0.1" izz="0.1"
    ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="1 0 0"/><axis xyz="AXIS"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1"
    ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="tool" type="fixed"><parent link="l2"/><child link="tool_ee"/>
    <origin xyz="0.3 0 0"/></joint>
  <link name="tool_ee"/>
</robot>
"""


def _urdf(tmp_path: Path, mass: str = "1", axis: str = "0 0 1") -> Path:
    path = tmp_path / "arm.urdf"
    path.write_text(ARM.replace("MASS", mass).replace("AXIS", axis))
    return path


@pytest.mark.parametrize("mass", ["1_0", "0x10", "١"])
def test_numbers_python_reads_but_urdf_parsers_do_not(tmp_path: Path, mass: str) -> None:
    """float('1_0') == 10, but urdfdom rejects it and silently drops the link's mass."""
    with pytest.raises(ModelError, match=r"link 'l1' \(line \d+\): <mass value> = .* is not a "
                                         "number"):
        sr.load_robot(_urdf(tmp_path, mass=mass))


def test_zero_joint_axis_is_named(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = _urdf(tmp_path, axis="0 0 0")
    line = cli_error(capfd, ["info", str(path)])
    assert "joint 'j2'" in line and "<axis xyz> = '0 0 0' is zero" in line


def test_missing_package_folder(capfd: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    line = cli_error(capfd, ["info", "paper_dual_arm", "--package-dir", str(tmp_path / "no")])
    assert "package folder" in line and "not found" in line


def test_mount_names_and_outputs(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    arm = _urdf(tmp_path)
    # '---' in a name must not break the XML comment of the combined file
    out = tmp_path / "a---b.urdf"
    assert sr.cli.main(["mount", "--out", str(out), "--box", "100", "1", "1", "1",
                        "--arm", str(arm), "0.5", "0", "0", "0", "0", "0"]) == 0
    robot = sr.load_robot(out)
    # the loader's default tip is the <prefix>ee that mount wrote, not the arm's own *_ee
    assert robot.arms[0].tip_frame == "arm1_ee"
    # an output under a file: one line, nothing written
    (tmp_path / "afile").write_text("")
    line = cli_error(capfd, ["mount", "--out", str(tmp_path / "afile" / "x.urdf"), "--box",
                             "100", "1", "1", "1", "--arm", str(arm), "0", "0", "0", "0", "0",
                             "0"])
    assert "is a file, not a folder" in line
    (tmp_path / "dir.urdf").mkdir()
    with pytest.raises(MountError, match="is a folder"):
        sr.mount(tmp_path / "dir.urdf", sr.BoxSatellite(100.0, [1, 1, 1]),
                 [sr.ArmMount(str(arm))])


def test_profile_type_must_be_a_string(tmp_path: Path) -> None:
    text = (Path(sr.builtin_scenarios()["paper-1"]).read_text()
            .replace('force = [1.0, 0.6, 0.0]', 'force = { type = ["ramp"] }'))
    assert 'type = ["ramp"]' in text
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=r"loads\[0\]\.force\.type: unknown profile type "
                                            r"\['ramp'\]; valid: constant, ramp"):
        load_scenario(path)


def test_function_trajectory_errors_stay_one_line(tmp_path: Path) -> None:
    def ragged(t):
        return ([1.3, 0.7, 0], [0, 0, 0], [0, 0, 0], [[1, 0, 0], [0, 1]], [0, 0, 0], [0, 0, 0])

    def raising(t):
        raise ValueError("first line\nsecond line")

    for fn, expected in ((ragged, "rotation: expected a 3×3 rotation matrix, got "
                                  "[[1, 0, 0], [0, 1]]"),
                         (raising, "raised ValueError: first line")):
        traj = sr.FunctionTrajectory(fn, orientation=True)
        with pytest.raises(ScenarioError) as info:
            traj.sample(np.zeros(1))
        assert expected in str(info.value) and "\n" not in str(info.value)


def test_table_covering_exactly_the_duration(tmp_path: Path) -> None:
    """k·dt can end an ulp past the duration (0.1 · 3): the grid ends exactly on it."""
    base = load_scenario("paper-1")
    table = sr.Table([0.0, 0.3], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    load = sr.Load("satellite", force=table, point="com")
    scenario = base.with_options(dt=0.1)
    scenario.duration = 0.3
    scenario.loads = [load]
    result = sr.run(scenario)
    assert result.arrays["t"][-1] == 0.3
