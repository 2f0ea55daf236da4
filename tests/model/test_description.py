"""Robot descriptions: xacro expansion (arguments, macros, includes, $(find)), one-line errors
naming the file, and package:// resolution through --package-dir folders, ROS_PACKAGE_PATH
(package folders and folders of packages) and example-robot-data, in that order."""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin
import pytest

from spacerobot.errors import ModelError
from spacerobot.model.description import (
    expand_description,
    find_package,
    package_search_dirs,
    parse_xacro_args,
    resolve_package_uri,
)
from spacerobot.model.urdf import erd_share_dir, package_dirs_for, resolve_mesh

XMLNS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'

ROBOT = f"""<?xml version="1.0"?>
<robot name="sat" {XMLNS}>
  <xacro:arg name="arm_length" default="0.5"/>
  <xacro:property name="L" value="$(arg arm_length)"/>
  <xacro:include filename="package://mypkg/urdf/arm.xacro"/>
  <link name="satellite">
    <inertial><mass value="100"/>
      <inertia ixx="10" iyy="10" izz="10" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
  </link>
  <xacro:arm side="left" y="0.5"/>
  <xacro:arm side="right" y="-0.5"/>
</robot>
"""

ARM = f"""<?xml version="1.0"?>
<robot {XMLNS}>
  <xacro:macro name="arm" params="side y">
    <joint name="${{side}}_joint1" type="revolute">
      <parent link="satellite"/><child link="${{side}}_link1"/>
      <origin xyz="0 ${{y}} 0"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="10" velocity="1"/>
    </joint>
    <link name="${{side}}_link1">
      <inertial><origin xyz="${{L/2}} 0 0"/><mass value="2"/>
        <inertia ixx="0.01" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
      <visual><geometry><mesh filename="$(find mypkg)/meshes/link.stl"/></geometry></visual>
      <collision><geometry><mesh filename="package://mypkg/meshes/link.stl"/></geometry>
      </collision>
    </link>
    <joint name="${{side}}_tip_joint" type="fixed">
      <parent link="${{side}}_link1"/><child link="${{side}}_ee"/><origin xyz="${{L}} 0 0"/>
    </joint>
    <link name="${{side}}_ee"/>
  </xacro:macro>
</robot>
"""


def make_package(parent: Path, name: str = "mypkg", manifest_name: str | None = None) -> Path:
    """A ROS package folder parent/name with package.xml, urdf/arm.xacro, meshes/link.stl."""
    pkg = parent / name
    (pkg / "urdf").mkdir(parents=True)
    (pkg / "meshes").mkdir()
    (pkg / "package.xml").write_text(
        f'<?xml version="1.0"?>\n<package format="3"><name>{manifest_name or name}</name>'
        "<version>0.0.1</version></package>\n")
    (pkg / "urdf" / "arm.xacro").write_text(ARM)
    (pkg / "meshes" / "link.stl").write_text("solid x\nendsolid x\n")
    return pkg


@pytest.fixture
def robot_xacro(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    make_package(tmp_path / "ws")
    path = tmp_path / "robot" / "sat.urdf.xacro"
    path.parent.mkdir()
    path.write_text(ROBOT)
    return path


def build(xml: str) -> pin.Model:
    return pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())


def tip_length(model: pin.Model, side: str = "left") -> float:
    return float(model.frames[model.getFrameId(f"{side}_ee")].placement.translation[0])


# -- xacro expansion ---------------------------------------------------------------------------

def test_xacro_robot_expands_with_its_default_arg_and_builds(robot_xacro: Path) -> None:
    dirs = package_search_dirs([robot_xacro.parent.parent / "ws"], env={})
    xml, warnings = expand_description(robot_xacro, None, dirs)
    assert warnings == []
    assert "xacro:" not in xml and "$(" not in xml
    model = build(xml)
    assert model.njoints == 4  # universe, free flyer, two arm joints from one macro
    assert [model.names[j] for j in range(2, 4)] == ["left_joint1", "right_joint1"]
    assert tip_length(model) == pytest.approx(0.5)
    # $(find mypkg) became the package folder: the mesh path is absolute and exists
    mesh = str(robot_xacro.parent.parent / "ws" / "mypkg" / "meshes" / "link.stl")
    assert f'filename="{mesh}"' in xml
    # the package:// mesh stays a URI and resolves through the same folders
    assert resolve_mesh("package://mypkg/meshes/link.stl", robot_xacro.parent, dirs) == Path(mesh)


def test_xacro_arg_sets_the_link_length(robot_xacro: Path) -> None:
    dirs = package_search_dirs([robot_xacro.parent.parent / "ws"], env={})
    args = parse_xacro_args(["arm_length:=1.25"])
    model = build(expand_description(robot_xacro, args, dirs)[0])
    assert tip_length(model, "left") == pytest.approx(1.25)
    assert tip_length(model, "right") == pytest.approx(1.25)
    lever = model.inertias[model.getJointId("right_joint1")].lever
    assert lever[0] == pytest.approx(0.625)
    # the next expansion starts afresh: the argument does not stick in xacro's globals
    assert tip_length(build(expand_description(robot_xacro, None, dirs)[0])) == pytest.approx(0.5)


def test_find_resolves_through_ros_package_path(robot_xacro: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(robot_xacro.parent.parent / "ws"))
    xml, _ = expand_description(robot_xacro, None, package_search_dirs(None))
    assert build(xml).njoints == 4


def test_xacro_hooks_are_restored_after_the_call(robot_xacro: Path) -> None:
    import xacro
    from xacro import substitution_args

    before = (substitution_args._eval_find, substitution_args._eval_dict["find"],
              xacro.abs_filename_spec)
    dirs = package_search_dirs([robot_xacro.parent.parent / "ws"], env={})
    expand_description(robot_xacro, None, dirs)
    with pytest.raises(ModelError):
        expand_description(robot_xacro, None, [])
    after = (substitution_args._eval_find, substitution_args._eval_dict["find"],
             xacro.abs_filename_spec)
    assert after == before


def test_missing_required_arg_names_the_file_and_the_arg(tmp_path: Path) -> None:
    path = tmp_path / "r.xacro"
    # xacro:arg needs a default: an argument without one is used but not declared
    path.write_text(f'<robot name="r" {XMLNS}><link name="a_$(arg length)"/></robot>')
    with pytest.raises(ModelError) as info:
        expand_description(path, {}, [])
    message = str(info.value)
    assert "\n" not in message
    assert str(path) in message and "'length'" in message and "length:=VALUE" in message
    # given, it expands
    assert 'name="a_2"' in expand_description(path, {"length": "2"}, [])[0]


def test_bad_include_names_the_file_and_the_include(tmp_path: Path) -> None:
    path = tmp_path / "r.xacro"
    path.write_text(f'<robot name="r" {XMLNS}><xacro:include filename="parts/none.xacro"/>'
                    "</robot>")
    with pytest.raises(ModelError) as info:
        expand_description(path, None, [])
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: ") and "none.xacro" in message and "not found" in message


def test_package_include_and_find_of_unknown_package(tmp_path: Path) -> None:
    path = tmp_path / "r.xacro"
    path.write_text(f'<robot name="r" {XMLNS}><xacro:include filename="package://nopkg/a.xacro"/>'
                    "</robot>")
    with pytest.raises(ModelError, match=r"package://nopkg/a\.xacro' not found"):
        expand_description(path, None, [tmp_path])
    path.write_text(f'<robot name="r" {XMLNS}><link name="$(find nopkg)"/></robot>')
    with pytest.raises(ModelError) as info:
        expand_description(path, None, [tmp_path])
    message = str(info.value)
    assert str(path) in message and "package 'nopkg' not found" in message
    assert str(tmp_path) in message and "\n" not in message


@pytest.mark.parametrize("body, part", [
    ('<link name="${-0.5 * undefined_thing}"/>', "undefined_thing"),
    ("<xacro:no_such_macro/>", "no_such_macro"),
    ('<link name="x">', "malformed XML"),
])
def test_other_xacro_problems_are_one_line_errors(tmp_path: Path, body: str, part: str) -> None:
    path = tmp_path / "r.xacro"
    path.write_text(f'<robot name="r" {XMLNS}>{body}</robot>')
    with pytest.raises(ModelError) as info:
        expand_description(path, None, [])
    message = str(info.value)
    assert "\n" not in message and str(path) in message and part in message


def test_xacro_warnings_are_returned(tmp_path: Path) -> None:
    path = tmp_path / "r.xacro"
    path.write_text(f'<robot name="r" {XMLNS}><xacro:include filename="x*.xacro"/>'
                    '<link name="a"/></robot>')
    xml, warnings = expand_description(path, None, [])
    assert '<link name="a"/>' in xml
    assert len(warnings) == 1 and str(path) in warnings[0] and "matched no files" in warnings[0]


def test_xacro_not_installed_gives_an_install_hint(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    import sys

    monkeypatch.setitem(sys.modules, "xacro", None)  # import xacro raises ImportError
    path = tmp_path / "r.xacro"
    path.write_text(f'<robot name="r" {XMLNS}/>')
    with pytest.raises(ModelError, match=r"r\.xacro: .*pip install xacro"):
        expand_description(path, None, [])


def test_plain_urdf_is_returned_as_it_is_and_refuses_xacro_args(tmp_path: Path) -> None:
    path = tmp_path / "r.urdf"
    path.write_text('<robot name="r"><link name="$(arg x)"/></robot>')
    assert expand_description(path, None, []) == (path.read_text(), [])
    assert expand_description(path, {}, [])[0] == path.read_text()
    with pytest.raises(ModelError, match=r"xacro arguments given .* r\.urdf is not a \.xacro"):
        expand_description(path, {"x": "1"}, [])
    with pytest.raises(ModelError, match="not found"):
        expand_description(tmp_path / "missing.urdf.xacro", None, [])


def test_parse_xacro_args() -> None:
    assert parse_xacro_args(["a:=1", "b:=", "c:=x:=y", "a:=2"]) == {"a": "2", "b": "", "c": "x:=y"}
    for bad in ("a=1", ":=1", "a b:=1"):
        with pytest.raises(ModelError, match="expected the form name:=value") as info:
            parse_xacro_args([bad])
        assert bad in str(info.value)


# -- package folders ---------------------------------------------------------------------------

def test_package_uri_via_a_user_folder(tmp_path: Path) -> None:
    pkg = make_package(tmp_path / "ws")
    dirs = package_search_dirs([tmp_path / "ws"], env={})
    assert dirs[0] == (tmp_path / "ws").resolve()
    found = resolve_package_uri("package://mypkg/meshes/link.stl", dirs)
    assert found == (pkg / "meshes" / "link.stl").resolve()
    assert resolve_package_uri("package://mypkg/meshes/none.stl", dirs) is None
    assert resolve_package_uri("package://otherpkg/meshes/link.stl", dirs) is None


def test_package_uri_via_ros_package_path_parent_and_package_folders(tmp_path: Path) -> None:
    parent_pkg = make_package(tmp_path / "ws")  # ws holds packages
    own = make_package(tmp_path / "src", "own_folder", manifest_name="ownpkg")  # a package
    named = make_package(tmp_path / "other", "namedpkg")
    env = {"ROS_PACKAGE_PATH": f"{tmp_path / 'ws'}::{own}:{named}:{tmp_path / 'nonexistent'}"}
    dirs = package_search_dirs(None, env=env)
    assert dirs[:3] == [(tmp_path / "ws").resolve(), own.resolve(), named.resolve()]
    assert dirs[-1] == erd_share_dir()
    assert (resolve_package_uri("package://mypkg/meshes/link.stl", dirs)
            == (parent_pkg / "meshes" / "link.stl").resolve())
    # a package folder on the path: by its package.xml name, and by its folder name
    assert (resolve_package_uri("package://ownpkg/meshes/link.stl", dirs)
            == (own / "meshes" / "link.stl").resolve())
    assert (resolve_package_uri("package://namedpkg/meshes/link.stl", dirs)
            == (named / "meshes" / "link.stl").resolve())
    assert find_package("ownpkg", dirs) == own.resolve()
    assert find_package("nopkg", dirs) is None


def test_user_folders_come_before_ros_package_path(tmp_path: Path) -> None:
    user = make_package(tmp_path / "user")
    ros = make_package(tmp_path / "ros")
    (ros / "meshes" / "only_ros.stl").write_text("solid y\nendsolid y\n")
    env = {"ROS_PACKAGE_PATH": str(tmp_path / "ros")}
    dirs = package_search_dirs([tmp_path / "user"], env=env)
    assert dirs.index((tmp_path / "user").resolve()) < dirs.index((tmp_path / "ros").resolve())
    assert (resolve_package_uri("package://mypkg/meshes/link.stl", dirs)
            == (user / "meshes" / "link.stl").resolve())
    assert find_package("mypkg", dirs) == user.resolve()
    # a file only the later folder has is still found there
    assert (resolve_package_uri("package://mypkg/meshes/only_ros.stl", dirs)
            == (ros / "meshes" / "only_ros.stl").resolve())


def test_package_uri_via_example_robot_data() -> None:
    dirs = package_search_dirs([], env={})
    assert dirs == [erd_share_dir()]
    uri = "package://example-robot-data/robots/panda_description/urdf/panda.urdf"
    found = resolve_package_uri(uri, dirs)
    assert found is not None and found.is_file() and found.name == "panda.urdf"
    mesh = "package://example-robot-data/robots/panda_description/meshes/visual/link0.dae"
    assert resolve_mesh(mesh, Path("/nonexistent"), dirs) is not None


def test_missing_user_folder_is_an_error_and_urdf_package_dirs_for_agrees(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(ModelError, match=r"package folder .*nope: not found"):
        package_search_dirs([tmp_path / "nope"], env={})
    make_package(tmp_path / "ros")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    assert package_dirs_for([tmp_path]) == [tmp_path.resolve(), (tmp_path / "ros").resolve(),
                                            erd_share_dir()]


# -- through the loader and the command line ----------------------------------------------------
def test_load_robot_expands_xacro_with_its_args_and_package_dirs(
        robot_xacro: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import spacerobot as sr
    from spacerobot.cli import main

    ws = robot_xacro.parent.parent / "ws"
    robot = sr.load_robot(robot_xacro, [ws], xacro_args={"arm_length": "1.25"})
    assert [a.name for a in robot.arms] == ["left", "right"]
    assert tip_length(robot.model) == pytest.approx(1.25)
    assert not [w for w in robot.warnings if " mesh '" in w]  # $(find) and package:// found
    assert "left_ee" in (robot.urdf_xml or "")
    assert main(["info", str(robot_xacro), "--package-dir", str(ws),
                 "--xacro-arg", "arm_length:=0.75", "--joints", "0,0"]) == 0
    out = capsys.readouterr().out
    assert "left_ee" in out and "0.75" in out
    # without the package folder the include cannot be found: one error, exit 2
    assert main(["info", str(robot_xacro)]) == 2
    assert "mypkg" in capsys.readouterr().err


def test_an_undeclared_xacro_arg_is_said(robot_xacro: Path) -> None:
    dirs = package_search_dirs([robot_xacro.parent.parent / "ws"], env={})
    _, notes = expand_description(robot_xacro, {"arm_lenght": "0.9"}, dirs)
    assert len(notes) == 1 and "'arm_lenght' not declared" in notes[0]
    assert "declared: arm_length" in notes[0]
    assert expand_description(robot_xacro, {"arm_length": "0.9"}, dirs)[1] == []
