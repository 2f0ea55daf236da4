"""The tolerance is a promise: a run keeps it, or says that it does not.

A 7-DOF Panda on a box satellite with a pose task (6 rows for 7 joints: least squares)
missed the 2e-8 m tolerance by 15x with the default largest step: the torques between the
plan's nodes are splines, and their error reaches the replay. Such a run is re-run with
smaller steps; a run that still misses (or whose ``max_step`` the user fixed) says so in
``meta["accuracy"]``, the summary and a warning, or stops with ``strict_accuracy``.
The figures are checked here against the result's own arrays (an independent measure).
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import cli_error

import spacerobot as sr
from spacerobot.inputs.scenario import scenario_from_dict
from spacerobot.model.mount import ArmMount, BoxSatellite, mount
from spacerobot.planning.planner import AUTO_DAMPING, Planner
from spacerobot.runs.pipeline import run_many

SEED = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 1.6, 0.5])


@pytest.fixture(scope="module")
def panda(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("panda")
    mount(folder / "panda.urdf", BoxSatellite(200.0, [1.0, 1.0, 1.0]),
          [ArmMount("panda", [0.5, 0.0, 0.0], [0.0, 1.5708, 0.0], prefix="a_",
                    tip="panda_hand_tcp")])
    return folder / "panda.urdf"


def _pose_line(urdf: Path, seed: np.ndarray, duration: float = 4.0, dt: float = 0.01,
               **planner: object) -> sr.Scenario:
    """The hand on a 3-D line while turning (a pose task), pushed at the hand."""
    robot = sr.load_robot(urdf)
    pose = robot.state(robot.configuration(joints=seed)).frame_pose("a_ee")
    rpy = pin.rpy.matrixToRpy(pose.rotation)
    start = pose.translation
    table = {
        "name": "panda-pose", "robot": str(urdf), "duration": duration, "dt": dt,
        "initial": {"ik_seed": seed.tolist()},
        "tasks": [{"frame": "a_ee", "axes": "pose", "trajectory": {
            "type": "line", "start": start.tolist(),
            "end": (start + [0.09, 0.15, 0.12]).tolist(), "t_accel": duration / 4,
            "t_cruise": duration / 2, "t_decel": duration / 4, "start_rpy": rpy.tolist(),
            "end_rpy": (rpy + [0.17, -0.1, -0.19]).tolist()}}],
        "loads": [{"name": "push", "frame": "a_ee", "force": [0.5, 0.0, 0.2]}],
        "planner": dict(planner),
    }
    return scenario_from_dict(table, "panda-pose.toml")


def _toml(table: dict) -> str:
    """A scenario table as TOML (tables, arrays of tables, inline values as JSON)."""
    import json

    def value(v: object) -> str:
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"
        return json.dumps(v)

    lines = [f"{k} = {value(v)}" for k, v in table.items()
             if not isinstance(v, (dict, list)) or (isinstance(v, list) and not v)]
    for key, v in table.items():
        if isinstance(v, dict):
            lines += [f"[{key}]"] + [f"{k} = {value(x)}" for k, x in v.items()]
        elif isinstance(v, list) and v:
            for item in v:
                lines += [f"[[{key}]]"] + [f"{k} = {value(x)}" for k, x in item.items()]
    return "\n".join(lines) + "\n"


def _reach(result: sr.Result, urdf: Path) -> float:
    """Satellite root to the hand at the start [m] (how the plan weighs angles)."""
    robot = sr.load_robot(urdf)
    state = robot.state(result.arrays["q"][0])
    return float(np.linalg.norm(state.frame_pose("a_ee").translation
                                - result.arrays["q"][0, :3]))


def _achieved(result: sr.Result, reach: float) -> tuple[float, float]:
    """Largest planned and replayed end-effector errors from the arrays [m]."""
    a = result.arrays
    tracked = a["task_axes"][:, :3]
    planned = np.abs(a["ee_planned"] - a["ee_desired"])[:, tracked].max()
    replayed = np.abs(a["ee_simulated"] - a["ee_desired"])[:, tracked].max()
    angle = np.nanmax(a["ee_orientation_error"])
    return float(planned), float(max(replayed, angle * reach))


def test_a_redundant_pose_task_keeps_its_tolerance(panda: Path) -> None:
    # (1 s of the motion: the default step misses as on the 4 s one, by ~1.6x, and is
    # refined; a quarter of the CPU)
    scenario = _pose_line(panda, SEED, duration=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", sr.SpaceRobotWarning)  # no accuracy warning
        result = sr.run(scenario)
    acc = result.meta["accuracy"]
    planned, replayed = _achieved(result, _reach(result, panda))
    assert acc["status"] == "met" and acc["tolerance"] == 2e-8
    assert planned <= 2e-8 and replayed <= 2e-8
    assert acc["replay_error"] == pytest.approx(replayed, rel=1e-12)
    assert acc["plan_deviation"] <= 2e-8
    # the default step missed it: the run was re-run with smaller ones, and says so
    assert acc["refined_from"] == 0.02 and acc["max_step"] < 0.02
    assert "re-run with max_step" in sr.runs.results.format_summary({"considered": result})


def test_twenty_random_starts_keep_the_tolerance(panda: Path) -> None:
    """Every start meets the tolerance at max_step 0.01 s, where the refinement of the
    default 0.02 s goes first (see the test above): these starts miss at 0.02 s (by
    1.5-1.7x) and their refined runs are these runs, bit for bit (measured), which are made
    here at once (half the CPU: no first pass at 0.02 s to throw away)."""
    rng = np.random.default_rng(7)
    seeds = [SEED + rng.normal(0.0, 0.15, 7) for _ in range(20)]
    scenarios = [_pose_line(panda, s, duration=1.0, dt=0.05, max_step=0.01) for s in seeds]
    results = run_many(scenarios, outputs="all")
    for seed, result in zip(seeds, results):
        assert isinstance(result, sr.Result), (seed, result)
        planned, replayed = _achieved(result, _reach(result, panda))
        acc = result.meta["accuracy"]
        assert acc["status"] == "met", (seed, acc)
        assert acc["plan_deviation"] <= 2e-8 and planned <= 2e-8, (seed, acc)
        assert replayed <= 2e-8, (seed, replayed)


@pytest.mark.parametrize("name", ["dual-panda", "tri-arm"])
def test_the_shipped_redundant_scenarios_keep_the_tolerance(name: str) -> None:
    scenario = sr.load_scenario(name).with_options(dt=0.01)
    result = sr.run(scenario)
    a = result.arrays
    tracked = a["task_axes"][:, :3]
    assert np.abs(a["ee_planned"] - a["ee_desired"])[:, tracked].max() <= 2e-8
    assert np.abs(a["ee_simulated"] - a["ee_desired"])[:, tracked].max() <= 2e-8
    assert result.meta["accuracy"]["status"] == "met"
    assert result.meta["accuracy"]["plan_deviation"] <= 2e-8


def test_a_fixed_max_step_that_misses_warns_flags_or_stops(panda: Path, tmp_path: Path,
                                                         capfd) -> None:
    # the user's step: kept. (1 s of the motion: it misses at 0.02 s as the 4 s one does, by
    # ~1.6x, in a quarter of the CPU; it runs three times here: alone, strict, in the CLI)
    scenario = _pose_line(panda, SEED, duration=1.0, dt=0.05, max_step=0.02)
    with pytest.warns(sr.SpaceRobotWarning, match=r"accuracy exceeded by [0-9.]+x: plan "
                      r"deviation .* replay error .* vs\. tolerance 2e-08 m"):
        result = sr.run(scenario)
    acc = result.meta["accuracy"]
    _, replayed = _achieved(result, _reach(result, panda))
    assert acc["status"] == "exceeded" and acc["max_step"] == 0.02
    assert "refined_from" not in acc
    assert replayed > 2e-8
    assert acc["exceeded_by"] == pytest.approx(replayed / 2e-8, rel=1e-12)
    summary = sr.runs.results.format_summary({"considered": result})
    assert "warning: momentum considered: the tolerance is exceeded by" in summary
    # in a batch: the figures are columns, the run is not an error
    from spacerobot.runs.metrics import result_metrics

    assert result_metrics(result)["accuracy_ratio"] == pytest.approx(acc["exceeded_by"])
    # strict: an error, one line, exit 2, no result written
    strict = replace(scenario, strict_accuracy=True)
    with pytest.raises(sr.AccuracyError, match="strict_accuracy = true"):
        sr.run(strict)
    assert strict.to_dict()["planner"]["strict_accuracy"] is True
    path = tmp_path / "strict.toml"
    path.write_text(_toml(strict.to_dict()), encoding="utf-8")
    message = cli_error(capfd, ["run", str(path), "--out", str(tmp_path / "out")])
    assert "accuracy exceeded" in message and "\n" not in message.strip()
    assert not (tmp_path / "out").exists()


def test_damping_is_a_setting() -> None:
    base = sr.load_scenario("paper-1").to_dict()
    for value in ("auto", 0.0, 0.002):
        table = {**base, "planner": {**base["planner"], "damping": value}}
        assert scenario_from_dict(table, "d.toml").damping == value
    for value, expected in ((-1.0, "planner.damping"), ("high", "planner.damping"),
                            (True, "planner.damping")):
        table = {**base, "planner": {**base["planner"], "damping": value}}
        with pytest.raises(sr.ScenarioError, match=expected):
            scenario_from_dict(table, "d.toml")
    # the default scenario table is unchanged (run hashes stay): no damping key
    assert "damping" not in base["planner"] and "strict_accuracy" not in base["planner"]


def test_auto_damping_stays_within_the_share() -> None:
    """λ² from the schedule, reduced until the damped rows miss by at most the share."""
    robot = sr.load_robot("paper_dual_arm")
    task = sr.EndEffectorTask(frame="arm1_ee", axes=["x"], trajectory=sr.Hold([1.3, 0.7, 0]))
    auto = Planner(robot, [task])
    fixed = Planner(robot, [task], damping=AUTO_DAMPING)
    s = np.array([1.0, 4e-3])
    c = np.array([0.3, 2e-3])  # [m/s] along the left singular vectors
    schedule = AUTO_DAMPING**2 * (1.0 - (4e-3 / 1e-2) ** 2)
    assert fixed._damping2(s, c) == schedule
    auto._rate_share = 1e-2  # a loose share: the schedule is within it
    assert auto._damping2(s, c) == schedule
    auto._rate_share = 1e-8
    lam2 = auto._damping2(s, c)

    def miss(x: float) -> float:
        return float(np.linalg.norm(x / (s * s + x) * c))

    assert 0.0 < lam2 < schedule
    assert miss(lam2) <= 1e-8 < miss(lam2 * 1.001)
    assert auto._damping2(np.array([1.0, 0.5]), c) == 0.0  # no damping above the threshold
