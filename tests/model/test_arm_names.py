"""Arm names of example-robot-data that read another robot's file are refused, not mounted."""

from __future__ import annotations

from pathlib import Path

import pytest

import spacerobot as sr
from spacerobot.model import mount as mount_module
from spacerobot.model.mount import ArmMount, BoxSatellite, mount


def _box() -> BoxSatellite:
    return BoxSatellite(100.0, [1.0, 1.0, 1.0])


def test_a_name_sharing_another_names_file_is_found_misnamed(monkeypatch, tmp_path) -> None:
    """Only a name that shares its file AND is not in the file's name is misnamed."""
    folder = tmp_path / "urdf"
    folder.mkdir()
    ur5, ur3, own = folder / "ur5_robot.urdf", folder / "ur3_robot.urdf", folder / "kinova.urdf"
    loaders = {"ur3": ur5, "ur5": ur5, "ur5_b": ur5, "ur3_real": ur3, "kinova": own}
    monkeypatch.setattr(mount_module, "_erd_loaders", lambda: loaders)
    mount_module._erd_misnamed.cache_clear()
    try:
        misnamed = mount_module._erd_misnamed()
        # 'ur5_b' shares the file too, but 'ur5b' does not occur in 'ur5robot' either
        assert misnamed == {"ur3": (ur5, ["ur5", "ur5_b"]), "ur5_b": (ur5, ["ur3", "ur5"])}
        assert set(mount_module._erd_urdfs()) == {"ur5", "ur3_real", "kinova"}
    finally:
        mount_module._erd_misnamed.cache_clear()


def test_ur3_of_example_robot_data_is_refused_with_the_files_to_use(tmp_path: Path) -> None:
    """example-robot-data's ROBOTS['ur3'] is its UR5 loader: mounting it would be a UR5."""
    loaders = mount_module._erd_loaders()
    if "ur3" not in loaders or loaders["ur3"] != loaders.get("ur5"):
        pytest.skip("this example-robot-data's 'ur3' reads its own file")
    # available_arms() is drawn from _erd_urdfs() (reading every arm costs seconds)
    assert "ur3" not in mount_module._erd_urdfs() and "ur5" in mount_module._erd_urdfs()
    out = tmp_path / "pair.urdf"
    with pytest.raises(sr.MountError) as info:
        mount(out, _box(), [ArmMount("ur3")])
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith("arm 'ur3': example-robot-data's loader of that name reads "
                           "ur5_robot.urdf, the file of 'ur5', so it would not be a ur3")
    assert "ur3_robot.urdf" in text
    assert not out.exists()
    # the file the message names is there and mounts
    folder = Path(text.split("; ")[-1].split(" has ")[0])
    report = mount(out, _box(), [ArmMount(folder / "ur3_robot.urdf")])
    assert [arm.dof for arm in report.arms] == [6] and out.is_file()


def test_cli_mount_of_a_misnamed_arm_exits_2_with_one_line(tmp_path, capsys) -> None:
    if "ur3" not in mount_module._erd_misnamed():
        pytest.skip("this example-robot-data's 'ur3' reads its own file")
    from spacerobot.cli import main
    out = tmp_path / "x.urdf"
    code = main(["mount", "--out", str(out), "--box", "100", "1", "1", "1",
                 "--arm", "ur3", "0", "0", "0", "0", "0", "0"])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("spacerobot: error: arm 'ur3': example-robot-data's loader")
    assert len(err.splitlines()) == 1 and not out.exists()
