"""Inspect before you plan: ``info --joints``, ``template``, ``view URDF``, close frame names."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import cli_error

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.errors import FrameNotFound, closest_names
from spacerobot.model.robot import builtin_models
from spacerobot.model.template import scenario_template
from spacerobot.viz.viewer import visual_model

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

MODELS = builtin_models()


def _pin_frame_poses(urdf: Path, joints: np.ndarray, base: np.ndarray) -> dict[str, pin.SE3]:
    """World placements of every frame, by Pinocchio alone (free-flyer root added)."""
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    data = model.createData()
    q = pin.neutral(model)
    q[:3] = base[:3]
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(base[3:])).coeffs()
    for k, jid in enumerate(range(2, model.njoints)):
        joint = model.joints[jid]
        if joint.nq == 1:
            q[joint.idx_q] = joints[k]
        else:
            q[joint.idx_q:joint.idx_q + 2] = np.cos(joints[k]), np.sin(joints[k])
    pin.framesForwardKinematics(model, data, q)
    return {frame.name: data.oMf[i] for i, frame in enumerate(model.frames)}


def _joints_arg(values: np.ndarray) -> str:
    return "--joints=" + ",".join(repr(float(v)) for v in values)


# -- info --joints -----------------------------------------------------------------------------
@pytest.mark.parametrize("model", ["paper_dual_arm", "tri_arm"])
def test_end_effector_poses_agree_with_pinocchio(model: str) -> None:
    robot = sr.load_robot(model)
    rng = np.random.default_rng(7)
    joints = rng.uniform(-1.0, 1.0, robot.nj)
    base = np.array([0.3, -0.2, 0.1, 0.2, -0.4, 0.7])
    poses = robot.end_effector_poses(joints, base[:3], base[3:])
    expected = _pin_frame_poses(MODELS[model], joints, base)
    names = [n for arm in robot.arms for n in robot.end_effector_candidates(arm)]
    assert set(poses) == set(names) and set(robot.default_end_effectors()) <= set(poses)
    for name, (position, rpy) in poses.items():
        assert np.abs(position - expected[name].translation).max() < 1e-12
        assert np.abs(pin.rpy.rpyToMatrix(rpy) - expected[name].rotation).max() < 1e-12


def test_info_joints_prints_every_end_effector_pose(capsys: pytest.CaptureFixture[str]) -> None:
    robot = sr.load_robot("tri_arm")
    joints = np.linspace(-0.9, 0.8, robot.nj)
    base = np.array([0.5, 0.25, -0.125, 0.1, 0.2, -0.3])
    status = main(["info", str(MODELS["tri_arm"]), _joints_arg(joints),
                   "--base-pose", *(repr(float(v)) for v in base)])
    out = capsys.readouterr().out
    assert status == 0
    assert out.index("tree (links") < out.index("end-effector poses")  # after the report
    expected = _pin_frame_poses(MODELS["tri_arm"], joints, base)
    found = re.findall(r"^  (\w+): (\S+) \((default|candidate)\)  position \[(.*?)\] m  "
                       r"rpy \[(.*?)\] rad$", out, re.M)
    candidates = {n for arm in robot.arms for n in robot.end_effector_candidates(arm)}
    assert {name for _, name, _, _, _ in found} == candidates
    defaults = [name for _, name, kind, _, _ in found if kind == "default"]
    assert defaults == robot.default_end_effectors()
    for arm, name, _, position, rpy in found:
        assert robot.arm_of_frame(name) == arm
        xyz = np.array([float(v) for v in position.split(",")])
        angles = np.array([float(v) for v in rpy.split(",")])
        assert np.abs(xyz - expected[name].translation).max() < 1e-12
        assert np.abs(pin.rpy.rpyToMatrix(angles) - expected[name].rotation).max() < 1e-11


def test_info_joints_wrong_count_names_the_joints(capfd: pytest.CaptureFixture[str]) -> None:
    line = cli_error(capfd, ["info", "paper_dual_arm", "--joints", "0.1,0.2,0.3"])
    assert "expected 4 values" in line and "got 3" in line
    assert "arm1_joint1, arm1_joint2, arm2_joint1, arm2_joint2" in line
    line = cli_error(capfd, ["info", "paper_dual_arm", "--joints", "0.1,x,0.3,0"])
    assert "comma-separated numbers" in line
    with pytest.raises(sr.ModelError, match="expected 4 finite joint values"):
        sr.load_robot("paper_dual_arm").end_effector_poses([0.0, np.nan, 0.0, 0.0])


# -- template ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def mounted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two Pandas on a 100 kg box, the second turned by pi (as `spacerobot mount` does)."""
    out = tmp_path_factory.mktemp("mounted") / "duo.urdf"
    sr.mount(out, sr.BoxSatellite(100.0, [1.0, 1.0, 1.0]),
             [sr.ArmMount("panda", [0.5, 0.0, 0.0], [0.0, 0.0, 0.0]),
              sr.ArmMount("panda", [-0.5, 0.0, 0.0], [0.0, 0.0, 3.14159])])
    return out


def _run_template(urdf: Path | str, tmp_path: Path) -> tuple[dict, sr.Result, str]:
    toml = tmp_path / "scenario.toml"
    assert main(["template", str(urdf), "--out", str(toml)]) == 0
    text = toml.read_text(encoding="utf-8")
    assert main(["run", str(toml), "--out", str(tmp_path / "out")]) == 0
    return tomllib.loads(text), sr.Result.load(tmp_path / "out" / "result.npz"), text


@pytest.mark.parametrize("which", ["paper_dual_arm", "dual_panda", "tri_arm", "mounted"])
def test_template_runs_as_written(which: str, mounted: Path, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    urdf = mounted if which == "mounted" else MODELS[which]
    robot = sr.load_robot(urdf)
    data, result, text = _run_template(urdf, tmp_path)
    capsys.readouterr()
    # one hold task per default end-effector, at its forward-kinematics start position
    assert [t["frame"] for t in data["tasks"]] == robot.default_end_effectors()
    assert all(t["trajectory"]["type"] == "hold" for t in data["tasks"])
    planar = which == "paper_dual_arm"
    assert all(t["axes"] == (["x", "y"] if planar else ["x", "y", "z"]) for t in data["tasks"])
    if planar:
        assert "z not tracked" in text
    joints = np.array(data["initial"]["joints"])
    model = robot.model
    for k, jid in enumerate(range(2, model.njoints)):
        iq = model.joints[jid].idx_q
        assert model.lowerPositionLimit[iq] < joints[k] < model.upperPositionLimit[iq]
    start = robot.end_effector_poses(joints)
    for task in data["tasks"]:
        assert np.allclose(task["trajectory"]["position"], start[task["frame"]][0], atol=1e-11)
    # the robot path is relative to the scenario's folder when they share one
    if which == "mounted":  # (both under pytest's temporary folder)
        assert not Path(data["robot"]).is_absolute()
        assert (tmp_path / data["robot"]).resolve() == urdf.resolve()
    else:  # far from tmp_path (at most the root or /tmp in common): an absolute path
        assert data["robot"] == str(urdf.resolve())
    assert "# [[loads]]" in text and "# force = [" in text and "[N]" in text
    assert data["duration"] == 2.0 and data["dt"] == 0.01
    # the run holds every end-effector where it started
    assert np.allclose(robot.joints(result.q[0]), joints, atol=1e-12)
    assert np.abs(result.ee_error()).max() < 1e-8


def test_template_with_the_load_uncommented_runs(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    text = scenario_template("paper_dual_arm")
    lines = [line[2:] if re.match(r"# (\[\[loads\]\]|name|frame|point|force|moment|expressed)",
                                  line) else line for line in text.splitlines()]
    toml = tmp_path / "loaded.toml"
    toml.write_text("\n".join(lines), encoding="utf-8")
    assert len(tomllib.loads(toml.read_text())["loads"]) == 1
    assert main(["run", str(toml), "--out", str(tmp_path / "out")]) == 0
    result = sr.Result.load(tmp_path / "out")
    assert np.abs(result.q_simulated[-1, :2]).max() > 1e-3  # the push moved the satellite
    assert np.abs(result.ee_error()).max() < 1e-6  # and the hands still held


def test_template_refuses_to_overwrite(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    toml = tmp_path / "mine.toml"
    toml.write_text("# my own scenario\n", encoding="utf-8")
    line = cli_error(capfd, ["template", "paper_dual_arm", "--out", str(toml)])
    assert str(toml) in line and "--force" in line
    assert toml.read_text(encoding="utf-8") == "# my own scenario\n"
    assert main(["template", "paper_dual_arm", "--out", str(toml), "--force"]) == 0
    assert tomllib.loads(toml.read_text(encoding="utf-8"))["robot"] == "paper_dual_arm"
    assert [p.name for p in tmp_path.iterdir()] == ["mine.toml"]  # no temporary file left
    line = cli_error(capfd, ["template", "paper_dual_arm", "--out", str(tmp_path / "no" / "x")])
    assert "does not exist" in line


_LINK = """  <link name="{name}"><inertial><origin xyz="{com} 0 0"/><mass value="{mass}"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0" ixz="0" iyz="0"/></inertial></link>
"""
_JOINT = """  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
    <origin xyz="{x} {y} 0" rpy="{rpy}"/><axis xyz="{axis}"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
"""


def _branched_urdf(path: Path, arm1_dof: int = 3) -> Path:
    """A serial 3-DOF arm and an arm that forks into two fingers (no default end-effector).

    With ``arm1_dof = 2`` the serial arm loses its last joint: 2 DOF for a 3-D position.
    """
    parts = ['<robot name="forked">', _LINK.format(name="satellite", com=0, mass=80).replace(
        'ixx="0.02" iyy="0.03" izz="0.04"', 'ixx="6" iyy="7" izz="8"')]
    for name in ("arm1_link1", "arm1_link2", "arm1_link3", "arm2_link1", "arm2_finger_a",
                 "arm2_finger_b"):
        parts.append(_LINK.format(name=name, com=0.2, mass=2))
    parts.append('  <link name="arm1_ee"/>\n')
    joints = [("arm1_joint1", "satellite", "arm1_link1", 0.6, 0.3, "0 0 0", "0 0 1"),
              ("arm1_joint2", "arm1_link1", "arm1_link2", 0.4, 0, "0 0 0", "0 1 0"),
              ("arm1_joint3", "arm1_link2", "arm1_link3", 0.4, 0, "0 0 0", "0 1 0"),
              ("arm2_joint1", "satellite", "arm2_link1", 0.6, -0.3, "0 0 0", "0 0 1"),
              ("arm2_joint_a", "arm2_link1", "arm2_finger_a", 0.4, 0.05, "0.3 0 0", "0 1 0"),
              ("arm2_joint_b", "arm2_link1", "arm2_finger_b", 0.4, -0.05, "-0.3 0 0", "0 1 0")]
    if arm1_dof == 2:
        joints = [j for j in joints if j[0] != "arm1_joint3"]
        parts = [p for p in parts if "arm1_link3" not in p]
    for name, parent, child, x, y, rpy, axis in joints:
        parts.append(_JOINT.format(name=name, parent=parent, child=child, x=x, y=y, rpy=rpy,
                                   axis=axis))
    parts.append(f'  <joint name="arm1_ee_joint" type="fixed"><parent link="arm1_link{arm1_dof}"/>'
                 '<child link="arm1_ee"/><origin xyz="0.4 0 0"/></joint>\n</robot>\n')
    path.write_text("".join(parts), encoding="utf-8")
    return path


def test_template_of_a_branched_arm_uses_its_first_candidate(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    urdf = _branched_urdf(tmp_path / "forked.urdf")
    robot = sr.load_robot(urdf)
    assert robot.arms[1].tip_frame == ""  # the arm branches
    first = robot.end_effector_candidates(robot.arms[1])[0]
    data, result, text = _run_template(urdf, tmp_path)
    assert [t["frame"] for t in data["tasks"]] == ["arm1_ee", first]
    assert data["robot"] == "forked.urdf"
    comments = " ".join(line[2:] for line in text.splitlines() if line.startswith("# "))
    assert "arm 'arm2' branches (no default end-effector)" in comments
    assert "most tool-like of its end-effector candidates by name (the others: " \
           "arm2_finger_b)" in comments
    assert np.abs(result.ee_error()).max() < 1e-8


def test_template_of_a_branched_arm_prefers_a_hand_to_a_camera() -> None:
    from spacerobot.model.template import _tool_score

    names = ["narrow_stereo_optical_frame", "head_camera_link", "l_gripper_tool_frame"]
    assert max(names, key=_tool_score) == "l_gripper_tool_frame"
    assert max(["sensor_a", "plain_b"], key=_tool_score) == "plain_b"
    assert max(["plain_a", "plain_b"], key=_tool_score) == "plain_a"  # ties: the first


def test_template_leaves_out_an_axis_an_arm_cannot_hold(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """2 + 3 joints for two 3-D positions (6 rows): one axis is left out, with a note."""
    urdf = _branched_urdf(tmp_path / "short.urdf", arm1_dof=2)
    robot = sr.load_robot(urdf)
    assert robot.nj == 5
    data, result, text = _run_template(urdf, tmp_path)
    rows = sum(len(t["axes"]) for t in data["tasks"])
    assert rows == 5
    assert re.search(r"# [xyz] not tracked: with the other task rows it makes the task", text)
    assert np.abs(result.ee_error()).max() < 1e-8


def test_template_avoids_a_singular_start() -> None:
    """Zero joints stretch both planar arms (a singular start): another start is chosen."""
    text = scenario_template("paper_dual_arm")
    joints = tomllib.loads(text)["initial"]["joints"]
    assert np.abs(np.array(joints)[[1, 3]]).min() > 0.1  # both elbows bent
    assert "singular" in text


# -- view URDF ---------------------------------------------------------------------------------
def _decoded_commands(page: str) -> list[dict]:
    import umsgpack

    blobs = json.loads(re.search(r"var commands = (\[.*?\]);", page, re.S).group(1))
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def test_view_urdf_writes_a_page_of_the_pose(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    joints = np.array([0.5, -1.0, -0.5, 1.0])
    page_path = tmp_path / "robot.html"
    assert main(["view", str(MODELS["paper_dual_arm"]), _joints_arg(joints),
                 "--html", str(page_path)]) == 0
    assert str(page_path) in capsys.readouterr().out
    page = page_path.read_text(encoding="utf-8")
    cmds = _decoded_commands(page)
    objects = [c["path"] for c in cmds if c["type"] == "set_object"]
    assert any("/robot/" in p for p in objects)
    assert not any("/trail/" in p or "/desired/" in p for p in objects)  # a pose, no paths
    # a visual sits where Pinocchio puts it at these joints
    robot = sr.load_robot("paper_dual_arm")
    visuals = visual_model(robot)
    data, gdata = robot.model.createData(), pin.GeometryData(visuals)
    pin.forwardKinematics(robot.model, data, robot.configuration(joints=joints))
    pin.updateGeometryPlacements(robot.model, data, visuals, gdata)
    anim = next(c for c in cmds if c["type"] == "set_animation")
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    moved = 0
    for obj, pose in zip(visuals.geometryObjects, gdata.oMg):
        clip = next(v for k, v in clips.items() if k.endswith(f"/robot/{obj.name}"))
        track = next(t for t in clip["tracks"] if t["name"] == ".position")
        assert np.allclose(track["keys"][0]["value"], pose.translation, atol=1e-6)
        moved += obj.parentJoint > 1 and not np.allclose(pose.translation,
                                                         obj.placement.translation)
    assert moved > 0
    assert "joints 0.5, -1, -0.5, 1" in page  # the title says which pose


def test_view_urdf_rejects_bad_arguments(tmp_path: Path,
                                         capfd: pytest.CaptureFixture[str]) -> None:
    html = str(tmp_path / "x.html")
    line = cli_error(capfd, ["view", "paper_dual_arm", "--joints=1,2", "--html", html])
    assert "expected 4 values" in line and "arm2_joint2" in line
    line = cli_error(capfd, ["view", "paper_dual_arm", "tri_arm", "--html", html])
    assert "one URDF" in line
    line = cli_error(capfd, ["view", "paper_dual_arm", "--planned", "--html", html])
    assert "--planned" in line
    bare = _branched_urdf(tmp_path / "bare.urdf")  # no <visual>
    line = cli_error(capfd, ["view", str(bare), "--html", html])
    assert "no <visual>" in line and str(bare) in line
    assert not (tmp_path / "x.html").exists()


# -- unknown frames ----------------------------------------------------------------------------
def test_frame_not_found_lists_the_closest_names_first() -> None:
    robot = sr.load_robot("paper_dual_arm")
    frames = [n for n in robot.frame_names if n != "universe"]
    with pytest.raises(FrameNotFound) as info:
        robot.frame_id("arm1_eee", where="tasks[0].frame")
    message = str(info.value)
    assert message.startswith("tasks[0].frame: frame 'arm1_eee' is not in the model; "
                              "closest: arm1_ee, ")
    assert f"; {len(frames)} frames (spacerobot info URDF lists them)" in message
    assert "arm2_link1" not in message  # not the whole list
    assert info.value.frames == frames
    with pytest.raises(FrameNotFound, match="closest: satellite;"):
        robot.frame_id("sat")
    with pytest.raises(FrameNotFound, match="no close name"):
        robot.frame_id("qqqqqq")
    assert closest_names("ARM2_EE", frames)[0] == "arm2_ee"
    assert len(closest_names("arm", frames)) == 5


def test_info_joints_outside_the_limits_are_said(capfd: pytest.CaptureFixture[str]) -> None:
    from spacerobot.cli import main

    robot = sr.load_robot("paper_dual_arm")
    capfd.readouterr()
    assert main(["info", "paper_dual_arm", "--joints", "0,50,0,0"]) == 0
    out, err = capfd.readouterr()
    assert "end-effector poses" in out
    lines = [line for line in err.splitlines() if line.startswith("spacerobot: warning: ")]
    assert len(lines) == 1 and f"'{robot.joint_names[1]}' = 50 is outside" in lines[0]


def test_template_keeps_the_best_conditioned_axes(tmp_path: Path) -> None:
    """borinot's 2-DOF arm turns in the x-z plane: of x, y, z it holds x and z, not x and y."""
    import os

    import example_robot_data as erd

    loader = erd.ROBOTS["borinot"]
    sub = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    data, result, text = _run_template(Path(erd.getModelPath(sub), sub), tmp_path)
    assert [t["axes"] for t in data["tasks"]] == [["x", "z"]]
    assert "y not tracked" in text and np.abs(result.ee_error()).max() < 1e-8
