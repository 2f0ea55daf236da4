"""The start respects the joint limits; compare keeps the momentum mode that succeeded.

Issue 12, items 5 and 6. The small robot here is a planar 2-link arm on a 50 kg satellite
(URDF written into ``tmp_path``): shoulder ``j1`` at (0.5, 0, 0) m, links of 1 m, all joints
about z, end-effector frame ``ee``. With ``j1`` limited to [-1, 2] rad, the start
(j1, j2) = (1.8, 0.6) rad is the only branch inside the limits (the other one, (2.4, -0.6),
has j1 above 2), and the unconstrained Levenberg-Marquardt from many seeds inside the
limits ends 2π-turns away from it (e.g. at (8.08, -18.25)) or on the other branch.
"""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import spacerobot as sr
from spacerobot import (
    CompareError,
    EndEffectorTask,
    Hold,
    InverseKinematicsError,
    JointLimitError,
    SingularityError,
)
from spacerobot.cli import main
from spacerobot.model.robot import builtin_models
from spacerobot.planning.ik import solve_ik, task_errors
from spacerobot.runs.pipeline import initial_configuration

#: The start of the tests [rad]: inside j1 ∈ [-1, 2], j2 ∈ [-2.5, 2.5].
START = np.array([1.8, 0.6])


def planar_urdf(tmp_path: Path, j1: tuple[float, float] = (-1.0, 2.0),
                j2: tuple[float, float] = (-2.5, 2.5), name: str = "planar2.urdf") -> Path:
    """A satellite with a planar 2-link arm; joint limits ``j1``, ``j2`` [rad]."""
    def link(link_name: str, mass: float) -> str:
        return (f'<link name="{link_name}"><inertial><origin xyz="0.5 0 0"/>'
                f'<mass value="{mass}"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.25" '
                'iyz="0" izz="0.25"/></inertial></link>')

    def joint(joint_name: str, parent: str, child: str, x: float,
              limits: tuple[float, float]) -> str:
        return (f'<joint name="{joint_name}" type="revolute"><parent link="{parent}"/>'
                f'<child link="{child}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
                f'<limit lower="{limits[0]}" upper="{limits[1]}" effort="100" velocity="10"/>'
                '</joint>')

    text = f"""<?xml version="1.0"?>
<robot name="planar2">
  <link name="satellite"><inertial><origin xyz="0 0 0"/><mass value="50"/>
    <inertia ixx="2" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/></inertial></link>
  {joint("j1", "satellite", "l1", 0.5, j1)}
  {link("l1", 3.0)}
  {joint("j2", "l1", "l2", 1.0, j2)}
  {link("l2", 2.0)}
  <joint name="ee_joint" type="fixed"><parent link="l2"/><child link="ee"/>
    <origin xyz="1 0 0"/></joint>
  <link name="ee"/>
</robot>
"""
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def ee_position(robot: sr.Robot, joints: np.ndarray) -> np.ndarray:
    return robot.state(robot.configuration(joints=joints)).frame_position("ee")


def hold_task(position: np.ndarray | list[float]) -> EndEffectorTask:
    return EndEffectorTask("ee", Hold(np.asarray(position, dtype=float)), axes=("x", "y"))


def scenario_file(tmp_path: Path, urdf: Path, initial: str, hold: np.ndarray,
                  planner: str = "") -> Path:
    """A 0.05 s hold of ``ee`` at ``hold`` [m] with the ``[initial]`` lines ``initial``."""
    text = f"""
name = "planar-start"
description = "planar arm holding its start"
robot = "{urdf}"
duration = 0.05
dt = 0.01
momentum = "considered"
{planner}

[initial]
{initial}

[[tasks]]
frame = "ee"
axes = ["x", "y"]
trajectory = {{ type = "hold", position = [{float(hold[0])!r}, {float(hold[1])!r}, 0.0] }}
"""
    path = tmp_path / "planar.toml"
    path.write_text(text, encoding="utf-8")
    return path


def inside(robot: sr.Robot, q: np.ndarray) -> bool:
    lo = robot.model.lowerPositionLimit[7:]
    hi = robot.model.upperPositionLimit[7:]
    return bool(np.all((q[7:] >= lo) & (q[7:] <= hi)))


def miss(robot: sr.Robot, task: EndEffectorTask, q: np.ndarray) -> float:
    return float(np.linalg.norm(task_errors(robot, [task], q)[0][list(task.rows)]))


# -- item 5: the start solve keeps inside the limits --------------------------------------------
@pytest.mark.parametrize("seed", [(0.0, -1.5), (-0.5, -0.5), (0.0, 0.5), (-1.0, -1.5)])
def test_solve_that_left_the_limits_now_starts_inside(tmp_path: Path,
                                                      seed: tuple[float, float]) -> None:
    """Seeds inside the limits that the unconstrained solve drove 2π-turns out of them."""
    robot = sr.load_robot(planar_urdf(tmp_path))
    task = hold_task(ee_position(robot, START))
    q_base = robot.configuration()
    old = solve_ik(robot, [task], q_base, seed=seed, limits=False)  # the former behaviour
    assert not inside(robot, old), robot.joints(old)
    q = solve_ik(robot, [task], q_base, seed=seed)
    assert inside(robot, q)
    np.testing.assert_allclose(q[7:], START, atol=1e-9)
    assert miss(robot, task, q) < 1e-10
    np.testing.assert_array_equal(q[:7], q_base[:7])  # the base is kept


@pytest.mark.parametrize("seed", [(1.5, -1.5), (2.0, -0.5)])
def test_seed_on_the_branch_outside_falls_back_to_mid_range(tmp_path: Path,
                                                            seed: tuple[float, float]) -> None:
    """The seed leads to (2.4, -0.6): j1 above its limit and no 2π turn brings it inside."""
    robot = sr.load_robot(planar_urdf(tmp_path))
    task = hold_task(ee_position(robot, START))
    old = solve_ik(robot, [task], robot.configuration(), seed=seed, limits=False)
    np.testing.assert_allclose(old[7:], [2.4, -0.6], atol=1e-9)
    q = solve_ik(robot, [task], robot.configuration(), seed=seed)
    np.testing.assert_allclose(q[7:], START, atol=1e-9)


def test_seed_outside_the_limits_is_wrapped(tmp_path: Path) -> None:
    robot = sr.load_robot(planar_urdf(tmp_path))
    task = hold_task(ee_position(robot, START))
    q = solve_ik(robot, [task], robot.configuration(), seed=[1.7 + 2 * np.pi, 0.5])
    np.testing.assert_allclose(q[7:], START, atol=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_seed_that_succeeds_keeps_its_branch(tmp_path: Path, sign: float) -> None:
    """Both elbows fit in the limits: the seed's elbow is the one found."""
    robot = sr.load_robot(planar_urdf(tmp_path, j1=(-np.pi, np.pi), j2=(-np.pi, np.pi)))
    task = hold_task(ee_position(robot, np.array([0.3, 0.8])))
    q = solve_ik(robot, [task], robot.configuration(), seed=[0.5, sign * 1.0])
    assert np.sign(q[8]) == sign
    assert abs(abs(q[8]) - 0.8) < 1e-9
    assert miss(robot, task, q) < 1e-10


def test_scenario_start_inside_the_limits(tmp_path: Path) -> None:
    """The run that failed at t = 0 on the plan's limit check now runs from inside."""
    urdf = planar_urdf(tmp_path)
    robot = sr.load_robot(urdf)
    path = scenario_file(tmp_path, urdf, "ik_seed = [0.0, -1.5]", ee_position(robot, START))
    scenario = sr.load_scenario(path)
    q0 = initial_configuration(robot, scenario)
    np.testing.assert_allclose(q0[7:], START, atol=1e-9)
    result = sr.run(path)
    np.testing.assert_allclose(result.q[0, 7:], START, atol=1e-9)
    assert inside(robot, result.q[-1])
    # with the limit check off, the solve is the unconstrained one (as before)
    relaxed = initial_configuration(robot, replace(scenario, check_joint_limits=False))
    assert not inside(robot, relaxed)


def test_unreachable_start_names_task_miss_and_hint(tmp_path: Path,
                                                    capfd: pytest.CaptureFixture[str]) -> None:
    """(4.5, 0) m is 4 m from the shoulder, the arm reaches 2 m: a miss of 2 m."""
    urdf = planar_urdf(tmp_path)
    path = scenario_file(tmp_path, urdf, "ik_seed = [0.0, 0.0]", np.array([4.5, 0.0]))
    with pytest.raises(InverseKinematicsError) as info:
        sr.run(path)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: unreachable start: end-effector 'ee'")
    assert re.search(r"closest miss 2(\.0*)? m ", text), text
    assert "no joint at a limit" in text
    assert text.endswith("set [initial] ik_seed or joints")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    err = capfd.readouterr().err.strip()
    assert err == f"spacerobot: error: {text}"
    assert not out.exists()


def test_unreachable_start_names_the_joints_at_their_limits(tmp_path: Path) -> None:
    """With j1 ≤ 1 and j2 ≤ 0.2 rad, (0.5, 1.9) m is out of reach: both joints end at their
    upper limits, the nearest point the arm reaches."""
    robot = sr.load_robot(planar_urdf(tmp_path, j1=(-1.0, 1.0), j2=(-0.2, 0.2)))
    task = hold_task([0.5, 1.9, 0.0])
    with pytest.raises(InverseKinematicsError) as info:
        solve_ik(robot, [task], robot.configuration())
    text = str(info.value)
    assert "joint 'j1' = 1 at its upper limit 1" in text
    assert "joint 'j2' = 0.2 at its upper limit 0.2" in text
    nearest = ee_position(robot, np.array([1.0, 0.2]))
    expected = np.linalg.norm(nearest[:2] - [0.5, 1.9])
    assert f"closest miss {expected:.3g} m" in text
    assert text.endswith("; set [initial] ik_seed or joints")
    # without the limits the same target is reached (j1 = 1.25 rad)
    q = solve_ik(robot, [task], robot.configuration(), limits=False)
    assert miss(robot, task, q) < 1e-10


def test_given_joints_outside_the_limits(tmp_path: Path,
                                         capfd: pytest.CaptureFixture[str]) -> None:
    urdf = planar_urdf(tmp_path)
    robot = sr.load_robot(urdf)
    turned = START[0] + 2 * np.pi  # the same pose as START
    path = scenario_file(tmp_path, urdf, f"joints = [{float(turned)!r}, {float(START[1])!r}]",
                         ee_position(robot, START))
    with pytest.raises(JointLimitError) as info:
        sr.run(path)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: initial.joints: joint 'j1' = 8.08319 outside [-1, 2]")
    assert "8.08319 - 1·2π = 1.8 is inside" in text
    assert "t = " not in text  # the start is named, not the plan
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 2
    assert "initial.joints: joint 'j1'" in capfd.readouterr().err
    # the check follows planner.check_joint_limits
    relaxed = scenario_file(tmp_path, urdf, f"joints = [{float(turned)!r}, {float(START[1])!r}]",
                            ee_position(robot, START), "planner = { check_joint_limits = false }")
    q0 = initial_configuration(robot, sr.load_scenario(relaxed))
    assert q0[7] == pytest.approx(turned)


# -- item 6: compare keeps the mode that succeeded -----------------------------------------------
def tight_paper_scenario(tmp_path: Path) -> Path:
    """paper-1 on the paper robot with arm1_joint1 in [-0.2, 1.2] rad, at dt = 0.01 s.

    The considered plan takes that joint to about -0.42 rad; the ignored one stays above
    -0.04 rad.
    """
    source = builtin_models()["paper_dual_arm"].read_text(encoding="utf-8")
    head, rest = source.split('<joint name="arm1_joint1"', 1)
    joint, tail = rest.split("</joint>", 1)
    joint = re.sub(r'lower="[^"]+"', 'lower="-0.2"', joint, count=1)
    joint = re.sub(r'upper="[^"]+"', 'upper="1.2"', joint, count=1)
    urdf = tmp_path / "tight.urdf"
    urdf.write_text(head + '<joint name="arm1_joint1"' + joint + "</joint>" + tail,
                    encoding="utf-8")
    text = (Path(sr.__file__).resolve().parent / "scenarios" / "paper-1.toml").read_text()
    for old, new in (('robot = "paper_dual_arm"', f'robot = "{urdf}"'),
                     ("dt = 0.001 ", "dt = 0.01 ")):
        assert old in text
        text = text.replace(old, new, 1)
    path = tmp_path / "tight.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_compare_keeps_the_mode_that_succeeded(tmp_path: Path,
                                               capfd: pytest.CaptureFixture[str]) -> None:
    path = tight_paper_scenario(tmp_path)
    with pytest.raises(CompareError) as info:
        sr.compare(path)
    exc = info.value
    assert exc.mode == "considered"
    assert set(exc.results) == {"ignored"}
    assert exc.results["ignored"].mode == "ignored"
    assert isinstance(exc.cause, JointLimitError)
    assert str(exc).startswith("momentum considered: ")
    assert "arm1_joint1" in str(exc) and "\n" not in str(exc)
    # the CLI writes the good mode, prints its summary and the failure, exit status 2
    out = tmp_path / "out"
    capfd.readouterr()
    assert main(["compare", str(path), "--out", str(out)]) == 2
    captured = capfd.readouterr()
    assert (out / "ignored" / "result.npz").is_file()
    assert not (out / "considered").exists()
    saved = sr.Result.load(out / "ignored" / "result.npz")
    np.testing.assert_allclose(saved.q, exc.results["ignored"].q)
    assert "ignored" in captured.out and "considered" not in captured.out
    assert f"wrote {out / 'ignored' / 'result.npz'}" in captured.out
    lines = captured.err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("spacerobot: error: momentum considered: ")
    assert "arm1_joint1" in lines[0]


def test_compare_names_both_failing_modes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                          capfd: pytest.CaptureFixture[str]) -> None:
    import spacerobot.runs.pipeline as pipeline

    def failing_run(scenario: object, mode: str | None = None, *args: object,
                    **kwargs: object) -> sr.Result:
        raise SingularityError(0.5 if mode == "ignored" else 0.75, 3e7, "arm1_ee", "arm1", 1e6)

    monkeypatch.setattr(pipeline, "run", failing_run)
    with pytest.raises(CompareError) as info:
        sr.compare("paper-1")
    exc = info.value
    assert exc.mode == "ignored and considered"
    assert exc.results == {}
    assert set(exc.failures) == {"ignored", "considered"}
    text = str(exc)
    assert text.startswith("momentum ignored: task singular at t = 0.5000 s")
    assert "; momentum considered: task singular at t = 0.7500 s" in text
    out = tmp_path / "out"
    assert main(["compare", "paper-1", "--out", str(out)]) == 2
    err = capfd.readouterr().err
    assert err.startswith("spacerobot: error: momentum ignored: ")
    assert "momentum considered: " in err
    assert not out.exists()


def test_compare_raises_a_scenario_error_as_it_is(tmp_path: Path) -> None:
    """The same error in both modes is about the scenario, not a mode."""
    urdf = planar_urdf(tmp_path)
    path = scenario_file(tmp_path, urdf, "ik_seed = [0.0, 0.0]", np.array([4.5, 0.0]))
    with pytest.raises(InverseKinematicsError) as info:
        sr.compare(path)
    assert not isinstance(info.value, CompareError)
    assert "momentum" not in str(info.value)
