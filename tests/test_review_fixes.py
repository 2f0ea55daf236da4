"""Bad inputs found in a review pass: each gets its one-line error (or now runs)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import cli_error

import spacerobot as sr
from spacerobot.errors import ModelError, MountError, ScenarioError
from spacerobot.inputs.scenario import load_scenario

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


# -- viewer and batch --------------------------------------------------------------------------
def test_html_of_a_run_with_profile_and_body_loads(tmp_path: Path) -> None:
    """Profile forces are rebuilt from the result's scenario; body forces drawn turned."""
    from spacerobot.viz.viewer import _loads_of

    base = load_scenario("paper-3").with_options(dt=0.05)
    loads = list(base.loads)
    paper = np.asarray(loads[0].force)  # the satellite's force, now as a (flat) ramp
    loads[0] = sr.Load(loads[0].frame, force=sr.Ramp(paper, paper, 0.0, 2.0),
                       moment=loads[0].moment, point=loads[0].point, name="ramp")
    loads.append(sr.Load("satellite", force=[0.0, 0.001, 0.0], point="com", name="body",
                         expressed_in="body"))
    base.loads = loads
    result = sr.run(base)
    rebuilt = _loads_of(result, [])
    assert rebuilt[0].force_at(1.0).tolist() == pytest.approx(paper.tolist())
    assert rebuilt[-1].expressed_in == "body"
    path = sr.write_html(result, tmp_path / "a.html")
    assert path.stat().st_size > 10_000


def test_study_hash_follows_table_files_not_their_folder(tmp_path: Path) -> None:
    import shutil

    scenario = Path(sr.builtin_scenarios()["paper-2"]).read_text().replace(
        "force = [-0.15, 0.1, 0.0]", 'force = { type = "table", file = "f.csv" }')
    assert 'file = "f.csv"' in scenario
    study = 'base = "base.toml"\n[set]\ndt = 0.05\n[grid]\nmomentum = ["ignored", "considered"]\n'
    first = tmp_path / "one"
    first.mkdir()
    (first / "base.toml").write_text(scenario)
    (first / "f.csv").write_text("t,x,y,z\n0,-0.15,0.1,0\n5,-0.15,0.1,0\n")
    (first / "study.toml").write_text(study)
    hashes = [run.hash for run in sr.load_study(first / "study.toml").runs]
    moved = tmp_path / "two"
    shutil.copytree(first, moved)
    assert [run.hash for run in sr.load_study(moved / "study.toml").runs] == hashes
    (moved / "f.csv").write_text("t,x,y,z\n0,-5,3,0\n5,-5,3,0\n")
    changed = [run.hash for run in sr.load_study(moved / "study.toml").runs]
    assert not set(changed) & set(hashes)


def test_set_with_a_table_sets_its_keys_only(tmp_path: Path) -> None:
    (tmp_path / "base.toml").write_text(Path(sr.builtin_scenarios()["paper-3"]).read_text()
                                        .replace("base_rpy = [0.0, 0.0, 0.0]",
                                                 "base_rpy = [0.0, 0.0, 0.3]"))
    (tmp_path / "s.toml").write_text('base = "base.toml"\n[set]\n'
                                     'initial.ik_seed = [0.5, -1.0, -0.5, 1.0]\n'
                                     '[grid]\nmomentum = ["ignored", "considered"]\n')
    run = sr.load_study(tmp_path / "s.toml").runs[0]
    assert run.scenario["initial"]["base_rpy"] == [0.0, 0.0, 0.3]
    assert run.scenario["initial"]["ik_seed"] == [0.5, -1.0, -0.5, 1.0]
    (tmp_path / "g.toml").write_text('base = "paper-3"\n[grid]\nplanner.max_condition = [1e5]\n')
    with pytest.raises(sr.StudyError, match='quote its key path: "planner.max_condition"'):
        sr.load_study(tmp_path / "g.toml")


def test_reserved_labels_and_resume_with_save_results(tmp_path: Path) -> None:
    (tmp_path / "bad.toml").write_text(
        'base = "paper-2"\n[grid]\nmomentum = { values = ["ignored"], label = "status" }\n')
    with pytest.raises(sr.StudyError, match="label 'status' is a summary column"):
        sr.load_study(tmp_path / "bad.toml")
    (tmp_path / "ok.toml").write_text('base = "paper-2"\n[set]\ndt = 0.05\n'
                                      '[grid]\nmomentum = ["ignored", "considered"]\n')
    study = sr.load_study(tmp_path / "ok.toml")
    sr.run_study(study, tmp_path / "out", progress=False)
    with pytest.raises(sr.BatchError, match="2 recorded runs have no saved result"):
        sr.run_study(study, tmp_path / "out", resume=True, save_results=True, progress=False)


def test_sigterm_stops_the_batch_and_its_workers(tmp_path: Path) -> None:
    import os
    import signal
    import subprocess
    import sys
    import time

    psutil = pytest.importorskip("psutil")
    # 400 runs: far from done when the signal comes (dt = 10 ms and 1 s of the motion: the
    # first records, which the signal waits for, come sooner; what is checked here, the
    # signal stopping the runner and its workers, does not depend on the runs' length)
    (tmp_path / "long.toml").write_text(
        'base = "paper-3"\n[set]\ndt = 0.01\nduration = 1.0\n'
        '[grid]\n"initial.base_rpy[2]" = { linspace = [0.0, 0.1, 400] }\n')
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "spacerobot", "batch",
                             str(tmp_path / "long.toml"), "--out", str(out), "--workers", "2",
                             "--chunk-size", "2"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    records = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    while not (records.exists() and records.read_text().count("\n") >= 2):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.2)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert children  # the pool's workers
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "--resume" in err
    gone, alive = psutil.wait_procs(children, timeout=10)
    assert not alive
