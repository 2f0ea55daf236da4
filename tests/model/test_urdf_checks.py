"""Real-URDF loading: every kind of bad inertial or URDF problem gets its own clear message,
missing meshes are warnings that leave the dynamics alone, package:// paths resolve, fixed
joints fold as Pinocchio does, and `spacerobot info` shows the tree and the warnings."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import cli_error

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.model.urdf import erd_share_dir, resolve_mesh

DATA = Path(__file__).resolve().parents[1] / "data"




# file -> parts the message must contain (besides the file name): errors in both modes
BAD = {
    "negative_mass.urdf": ("link 'arm1_link1'", "line 17", "negative mass -2 kg"),
    "not_a_number.urdf": ("link 'arm1_link1'", "<mass value> = 'two' is not a number"),
    "nan_inertia.urdf": ("link 'arm1_link1'", "<inertia ixx> = 'nan' is not finite"),
    "incomplete_inertia.urdf": ("link 'arm1_link1'", "<inertia iyy> missing"),
}
# quirks other tools accept: loaded with a warning, refused with strict=True
QUIRKS = {
    "not_positive_definite.urdf": ("link 'arm1_link1'", "line 17",
                                   "not positive semi-definite", "-0.4"),
    "triangle_inequality.urdf": ("link 'arm1_link1'", "triangle inequality", "0.01, 0.02, 0.1"),
    "planar_inertia.urdf": ("link 'arm1_link1'", "planar-only inertia", "only izz",
                            "give ixx and iyy"),
    "inertia_without_mass.urdf": ("link 'arm1_link1'", "zero mass with a nonzero inertia"),
    "massless_arm.urdf": ("joint 'arm1_joint1'", "moves no inertia"),
    "limit_without_upper.urdf": ("joint 'arm1_joint1'", "line 10", "<limit> without 'upper'"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_urdf_has_its_own_message(name: str, capfd: pytest.CaptureFixture[str]) -> None:
    path = DATA / name
    for strict in (False, True):
        with pytest.raises(sr.ModelError) as info:
            sr.load_robot(path, strict=strict)
        message = str(info.value)
        assert "\n" not in message
        for part in (path.name, *BAD[name]):
            assert part in message, f"{part!r} not in {message!r}"
    line = cli_error(capfd, ["info", str(path)])
    for part in BAD[name]:
        assert part in line


@pytest.mark.parametrize("name", sorted(QUIRKS))
def test_strict_refuses_each_quirk_with_its_own_message(
        name: str, capfd: pytest.CaptureFixture[str]) -> None:
    path = DATA / name
    with pytest.raises(sr.ModelError) as info:
        sr.load_robot(path, strict=True)
    message = str(info.value)
    assert "\n" not in message and "fix:" in message
    for part in (path.name, *QUIRKS[name]):
        assert part in message, f"{part!r} not in {message!r}"
    line = cli_error(capfd, ["info", str(path), "--strict"])
    for part in QUIRKS[name]:
        assert part in line


def test_missing_mesh_is_a_warning_and_the_dynamics_do_not_change(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    robot = sr.load_robot(DATA / "missing_mesh.urdf")
    meshes = [w for w in robot.warnings if " mesh '" in w]
    assert len(meshes) == 2
    assert any("'meshes/no_such_link.stl' not found" in w and "arm1_link1" in w for w in meshes)
    assert any("package://no_such_package/meshes/link.stl" in w and "package folders" in w
               for w in meshes)
    assert any("point mass" in w and "arm1_tool" in w for w in robot.facts)  # not assumed
    # the same robot without any geometry has the same dynamics
    text = (DATA / "missing_mesh.urdf").read_text()
    bare = text.replace('<visual>\n      <geometry><mesh filename="meshes/no_such_link.stl"/>'
                        '</geometry>\n    </visual>', "")
    bare = bare.replace('<collision>\n      <geometry><mesh filename="package://no_such_package/'
                        'meshes/link.stl"/></geometry>\n    </collision>', "")
    assert "<mesh" not in bare
    (tmp_path / "bare.urdf").write_text(bare)
    clean = sr.load_robot(tmp_path / "bare.urdf")
    assert not [w for w in clean.warnings if " mesh '" in w]
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
        q = pin.normalize(robot.model, q)
        v, tau = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        a1 = pin.aba(robot.model, robot.data, q, v, tau)
        a2 = pin.aba(clean.model, clean.data, q, v, tau)
        assert np.isfinite(a1).all() and np.allclose(a1, a2, rtol=0, atol=1e-12)
    # `info` lists the warnings (and exits 0)
    assert main(["info", str(DATA / "missing_mesh.urdf")]) == 0
    out = capsys.readouterr().out
    assert "warnings: 2" in out and "no_such_link.stl" in out and "note:" in out


def test_package_dirs_resolve_package_meshes(tmp_path: Path) -> None:
    share = tmp_path / "share"
    (share / "no_such_package" / "meshes").mkdir(parents=True)
    (share / "no_such_package" / "meshes" / "link.stl").write_text("solid x\nendsolid x\n")
    robot = sr.load_robot(DATA / "missing_mesh.urdf", package_dirs=[share])
    meshes = [w for w in robot.warnings if " mesh '" in w]
    assert len(meshes) == 1 and "no_such_link.stl" in meshes[0]  # only the relative one left
    assert share.resolve() in robot.package_dirs
    # relative paths start at the URDF's folder
    copy = tmp_path / "robot"
    (copy / "meshes").mkdir(parents=True)
    shutil.copy(DATA / "missing_mesh.urdf", copy / "r.urdf")
    (copy / "meshes" / "no_such_link.stl").write_text("solid x\nendsolid x\n")
    robot = sr.load_robot(copy / "r.urdf", package_dirs=[share])
    assert not [w for w in robot.warnings if " mesh '" in w]
    # CLI: --package-dir
    assert main(["info", str(copy / "r.urdf"), "--package-dir", str(share)]) == 0


def test_example_robot_data_meshes_are_found_without_configuration() -> None:
    share = erd_share_dir()
    assert share is not None and (share / "example-robot-data").is_dir()
    name = "package://example-robot-data/robots/panda_description/meshes/visual/link0.dae"
    found = resolve_mesh(name, Path("/nonexistent"), [share])
    assert found is not None and found.is_file()
    assert not [w for w in sr.load_robot("dual_panda").warnings if " mesh '" in w]


def test_fixed_joints_fold_into_the_parent_body() -> None:
    """The point-mass tool on a fixed joint is part of link 1's body (mass and CoM)."""
    robot = sr.load_robot(DATA / "missing_mesh.urdf")
    assert robot.nj == 1 and robot.model.njoints == 3
    body = robot.model.inertias[2]
    assert body.mass == pytest.approx(2.5, rel=1e-12)
    # CoM of link (2 kg at x = 0.3) and tool (0.5 kg at x = 0.6) in the joint frame
    assert np.allclose(body.lever, [(2.0 * 0.3 + 0.5 * 0.6) / 2.5, 0.0, 0.0], atol=1e-12)
    # the tool's point mass adds m d² about the joint axis: 0.1 + 2·0.3² + 0.5·0.6²
    mass_matrix = pin.crba(robot.model, robot.data, pin.neutral(robot.model))
    assert mass_matrix[6, 6] == pytest.approx(0.1 + 2.0 * 0.09 + 0.5 * 0.36, rel=1e-12)
    assert robot.arms[0].tip_frame == "arm1_ee"


def test_info_shows_tree_arms_candidates_mass_com(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", "dual_panda"]) == 0
    out = capsys.readouterr().out
    for part in ("total mass: 284.904 kg", "arms: 2", "end-effector candidates",
                 "arm1: arm1_panda_leftfinger, arm1_panda_rightfinger, arm1_ee",
                 "centre of mass", "satellite (root, free-flyer)",
                 "arm1_mount [fixed] -> arm1_panda_link0",
                 "arm2_panda_joint7 [RZ] -> arm2_panda_link7",
                 "arm2_ee_joint [fixed] -> arm2_ee", "warnings: 0"):
        assert part in out, part
