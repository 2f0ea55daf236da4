"""`spacerobot mount`: arms from example-robot-data (or URDF files) on a satellite, one URDF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from conftest import cli_error

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.model.mount import ArmMount, BoxSatellite, available_arms, mount
from spacerobot.model.urdf import resolve_mesh

DATA = Path(__file__).resolve().parents[1] / "data"
MODELS = Path(__file__).resolve().parents[2] / "models"


def _yourdfpy(path: Path) -> yourdfpy.URDF:
    return yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False,
                              filename_handler=yourdfpy.filename_handler_null)


def _placement_in_satellite(robot: sr.Robot, frame: str) -> pin.SE3:
    state = robot.state(robot.configuration())  # satellite at the origin, identity
    return state.frame_pose(frame)


def test_available_arms_are_discovered_from_example_robot_data() -> None:
    arms = available_arms()
    assert {"panda", "ur5", "z1", "kinova", "so100"} <= set(arms)
    assert all(path.is_file() and path.suffix == ".urdf" for path in arms.values())
    # robots that are not one serial chain (legged, humanoid, two-armed) are left out
    assert not {"baxter", "talos", "solo12", "tiago"} & set(arms)


def test_mount_two_arms_at_odd_poses(tmp_path: Path) -> None:
    poses = {"left_": ([0.41, 0.22, 0.13], [0.3, 1.1, -0.4]),
             "right_": ([0.38, -0.25, -0.11], [-0.7, 0.9, 2.1])}
    out = tmp_path / "pair.urdf"
    report = mount(out, BoxSatellite(120.0, [0.8, 0.6, 0.5], inertia=[4.0, 5.0, 6.0, 0.1, 0, 0]),
                   [ArmMount("panda", *poses["left_"], prefix="left_", tip="panda_hand_tcp"),
                    ArmMount("ur5", *poses["right_"], prefix="right_")])
    assert report.path == out and out.is_file()
    assert [a.dof for a in report.arms] == [7, 6]
    robot = sr.load_robot(out)
    assert [arm.name for arm in robot.arms] == ["left", "right"]
    assert [arm.dof for arm in robot.arms] == [7, 6]
    assert all(j.startswith("left_") for j in robot.arms[0].joints)
    assert all(j.startswith("right_") for j in robot.arms[1].joints)
    assert [arm.tip_frame for arm in robot.arms] == ["left_ee", "right_ee"]
    # the gripper fingers were made fixed: only the 7 + 6 arm joints move
    assert robot.nj == 13 and "left_panda_finger_joint1" not in robot.joint_names
    assert report.arms[0].fixed == ["panda_finger_joint1", "panda_finger_joint2"]
    # the mounting pose is honoured: each arm's root link sits at the requested placement
    for prefix, base in (("left_", "left_panda_link0"), ("right_", "right_world")):
        xyz, rpy = poses[prefix]
        wanted = pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy)), np.array(xyz))
        got = _placement_in_satellite(robot, base)
        assert np.allclose(got.homogeneous, wanted.homogeneous, atol=1e-12)
    # the ee frame sits at the tip link (panda TCP) / at the flange (ur5 default tip)
    assert np.allclose(_placement_in_satellite(robot, "left_ee").homogeneous,
                       _placement_in_satellite(robot, "left_panda_hand_tcp").homogeneous)
    assert report.arms[1].tip_link == "right_wrist_3_link"
    # yourdfpy re-loads and validates it; the satellite inertia is the one asked for
    again = _yourdfpy(out)
    assert again.validate(), again.errors
    sat = again.link_map["satellite"].inertial
    assert sat.mass == 120.0
    assert np.allclose(sat.inertia, [[4, 0.1, 0], [0.1, 5, 0], [0, 0, 6]])
    assert len([j for j in again.robot.joints if j.type != "fixed"]) == 13


def test_mount_onto_a_satellite_urdf_with_relative_meshes(tmp_path: Path) -> None:
    """Relative mesh paths of the inputs are rewritten to stay valid from the output."""
    src = tmp_path / "parts"
    (src / "meshes").mkdir(parents=True)
    (src / "meshes" / "no_such_link.stl").write_text("solid x\nendsolid x\n")
    (src / "sat.urdf").write_text((DATA / "missing_mesh.urdf").read_text())
    out = tmp_path / "build" / "deep" / "combined.urdf"
    arm = ArmMount("z1", [0, 0.3, 0.1], [-1.5708, 0, 0])
    with pytest.raises(sr.MountError, match="two links are named 'arm1_ee'"):
        mount(out, src / "sat.urdf", [arm])  # the satellite URDF already has an arm1_
    report = mount(out, src / "sat.urdf", [ArmMount(arm.arm, arm.xyz, arm.rpy, prefix="z1_")])
    robot = sr.load_robot(out)
    assert robot.nj == 1 + 6 and len(robot.arms) == 2
    assert report.arms[0].fixed == ["jointGripper"]
    urdf = _yourdfpy(out)
    names = [v.geometry.mesh.filename for link in urdf.robot.links for v in link.visuals
             if v.geometry.mesh is not None]
    relative = [n for n in names if "no_such_link" in n]
    assert relative == ["../../parts/meshes/no_such_link.stl"]
    found = resolve_mesh(relative[0], out.parent, [])
    assert found is not None and found.resolve() == (src / "meshes" / "no_such_link.stl")
    assert all(n.startswith("package://example-robot-data/") for n in names if n not in relative)


def test_custom_fix_and_prefix_defaults(tmp_path: Path) -> None:
    out = tmp_path / "z.urdf"
    report = mount(out, BoxSatellite(80.0, [0.5, 0.5, 0.5]),
                   [ArmMount("z1", [0.25, 0, 0], [0, 1.5708, 0], fix=["jointGripper", "joint6"]),
                    ArmMount("kinova", [-0.25, 0, 0], [0, -1.5708, 0])])
    assert [a.prefix for a in report.arms] == ["arm1_", "arm2_"]
    robot = sr.load_robot(out)
    assert [arm.dof for arm in robot.arms] == [5, 6]
    # kinova's continuous joints stay continuous (two configuration coordinates each)
    assert robot.nq == 7 + 5 + 6 + 3


BAD_MOUNTS = {
    "unknown-arm": (lambda: [ArmMount("pandaa")], sr.UnknownArm,
                    ("'pandaa'", "available arms", "panda", "ur5", "z1")),
    "short-pose": (lambda: [ArmMount("panda", [0.1, 0.2])], sr.MountError,
                   ("arm 1 (panda)", "xyz", "expected 3 finite numbers")),
    "nan-pose": (lambda: [ArmMount("panda", [0, 0, 0], [0, float("nan"), 0])], sr.MountError,
                 ("arm 1 (panda)", "rpy", "finite")),
    "duplicate-prefix": (lambda: [ArmMount("panda", prefix="a_"), ArmMount("ur5", prefix="a_")],
                         sr.MountError, ("arm 2 (ur5)", "prefix 'a_' is already used by arm 1")),
    "missing-arm-file": (lambda: [ArmMount("/nonexistent/arm.urdf")], sr.MountError,
                         ("not found", "/nonexistent/arm.urdf")),
    "branching-arm": (lambda: [ArmMount("baxter")], sr.MountError,
                      ("baxter", "branch", "one serial chain", "fix=")),
    "bad-tip": (lambda: [ArmMount("panda", tip="hand")], sr.MountError,
                ("tip link 'hand'", "panda_hand_tcp")),
    "bad-fix": (lambda: [ArmMount("panda", fix=["finger"])], sr.MountError,
                ("fix: no joint named finger", "panda_joint1")),
    # a quirk (e.g. a planar-only inertia) mounts with a warning; a negative mass cannot
    "bad-inertia-arm": (lambda: [ArmMount(str(DATA / "negative_mass.urdf"))], sr.ModelError,
                        ("negative_mass.urdf", "arm1_link1", "negative mass")),
}


@pytest.mark.parametrize("case", sorted(BAD_MOUNTS))
def test_bad_mount_inputs(case: str, tmp_path: Path) -> None:
    arms, error, parts = BAD_MOUNTS[case]
    out = tmp_path / "x.urdf"
    with pytest.raises(error) as info:
        mount(out, BoxSatellite(100.0, [1, 1, 1]), arms())
    message = str(info.value)
    assert "\n" not in message
    for part in parts:
        assert part in message, f"{part!r} not in {message!r}"
    assert list(tmp_path.iterdir()) == []  # nothing written, no temporary left


def test_bad_box_and_satellite(tmp_path: Path) -> None:
    arm = [ArmMount("panda")]
    with pytest.raises(sr.MountError, match="mass must be a finite number > 0"):
        mount(tmp_path / "x.urdf", BoxSatellite(0.0, [1, 1, 1]), arm)
    with pytest.raises(sr.MountError, match=r"size must be 3 finite numbers > 0"):
        mount(tmp_path / "x.urdf", BoxSatellite(10.0, [1, -1, 1]), arm)
    with pytest.raises(sr.MountError, match="inertia must be 3 numbers"):
        mount(tmp_path / "x.urdf", BoxSatellite(10.0, [1, 1, 1], inertia=[1, 2]), arm)
    with pytest.raises(sr.MountError, match="satellite box: inertia: .*triangle inequality"):
        mount(tmp_path / "x.urdf", BoxSatellite(10.0, [1, 1, 1], inertia=[1, 1, 5]), arm)
    with pytest.raises(sr.MountError, match="satellite URDF file not found"):
        mount(tmp_path / "x.urdf", tmp_path / "none.urdf", arm)
    assert list(tmp_path.iterdir()) == []




def test_cli_mount(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "robot.urdf"
    argv = ["mount", "--out", str(out), "--box", "150", "1", "1", "1",
            "--arm", "panda", "0.5", "0.2", "0", "0", "1.5708", "0", "prefix=p_",
            "tip=panda_hand_tcp", "--arm", "so100", "0.5", "-0.2", "0", "0", "1.5708", "0"]
    assert main(argv) == 0
    printed = capfd.readouterr().out
    assert "p_: example-robot-data 'panda', 7 DOF" in printed
    assert "arm2_: example-robot-data 'so100', 5 DOF" in printed
    robot = sr.load_robot(out)
    # Pinocchio (urdfdom) orders sibling joints by name: arms come in prefix order
    assert [a.tip_frame for a in robot.arms] == ["arm2_ee", "p_ee"]
    # bad inputs: one line, exit 2, nothing written
    box = ["--box", "150", "1", "1", "1"]
    cases = {
        "arm 'pandax' is neither": ["--arm", "pandax", "0", "0", "0", "0", "0", "0"],
        "expected 6 numbers X Y Z ROLL PITCH YAW": ["--arm", "panda", "0", "0", "0", "0", "0"],
        "must be numbers": ["--arm", "panda", "0", "0", "0", "0", "0", "x"],
        "unknown option 'tool'": ["--arm", "panda", "0", "0", "0", "0", "0", "0", "tool=a"],
        "prefix 'a_' is already used": ["--arm", "panda", "0", "0", "0", "0", "0", "0",
                                        "prefix=a_", "--arm", "ur5", "0", "0", "0", "0", "0",
                                        "0", "prefix=a_"],
        "arm URDF file not found": ["--arm", str(tmp_path / "no.urdf"), "0", "0", "0", "0",
                                    "0", "0"],
    }
    bad_out = tmp_path / "bad" / "r.urdf"
    for part, arm_args in cases.items():
        line = cli_error(capfd, ["mount", "--out", str(bad_out), *box, *arm_args])
        assert part in line, line
    assert "--satellite URDF" in cli_error(capfd, ["mount", "--out", str(bad_out), "--arm",
                                                    "panda", "0", "0", "0", "0", "0", "0"])
    assert "--out FILE is required" in cli_error(capfd, ["mount", *box])
    assert not bad_out.parent.exists() or list(bad_out.parent.iterdir()) == []
    assert main(["mount", "--list-arms"]) == 0
    listing = capfd.readouterr().out
    assert "panda" in listing and "7 DOF" in listing


def test_readme_mount_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import re

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    blocks = [b for b in re.findall(r"```python\n(.*?)```", readme, re.S) if "sr.mount(" in b]
    assert len(blocks) == 1
    monkeypatch.chdir(tmp_path)
    exec(compile(blocks[0], "README.md", "exec"), {"sr": sr})
    robot = sr.load_robot(tmp_path / "out" / "duo.urdf")
    assert [arm.dof for arm in robot.arms] == [7, 6]
    assert {arm.tip_frame for arm in robot.arms} == {"arm1_ee", "ur_ee"}
