"""Trouble is reported: the largest condition number with its time and task, steps, peak
torques with their times (``meta["diagnostics"]``, the summary, a warning), checked
against the result's own arrays and an independent SVD of the generalized Jacobian."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

import spacerobot as sr
from spacerobot.runs.metrics import result_metrics
from spacerobot.runs.results import format_summary

pytestmark = pytest.mark.xdist_group("diagnostics")  # one worker: the module's runs once

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _condition(robot: sr.Robot, q: np.ndarray, frames: list[str], rows: list[list[int]]) -> float:
    """cond(J_m − J_b A_b⁻¹ A_m) from Pinocchio's maps, numpy's solve and SVD."""
    model, data = robot.model, robot.model.createData()
    ag = pin.computeCentroidalMap(model, data, q).copy()
    pin.computeJointJacobians(model, data, q)
    jac = np.vstack([pin.getFrameJacobian(model, data, model.getFrameId(f), LWA)[r]
                     for f, r in zip(frames, rows)])
    gjm = jac[:, 6:] - jac[:, :6] @ np.linalg.solve(ag[:, :6], ag[:, 6:])
    s = np.linalg.svd(gjm, compute_uv=False)
    return float(s[0] / s[-1])


@pytest.fixture(scope="module")
def paper3_warned() -> tuple[sr.Scenario, sr.Result, list[warnings.WarningMessage]]:
    """paper-3 at dt = 10 ms, with the warnings of its run (read only)."""
    scenario = sr.load_scenario("paper-3").with_options(dt=0.01)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = sr.run(scenario)
    return scenario, result, caught


@pytest.fixture(scope="module")
def paper3(paper3_warned) -> tuple[sr.Scenario, sr.Result]:
    return paper3_warned[:2]


def test_the_figures_match_the_arrays_and_an_independent_svd(paper3) -> None:
    scenario, result = paper3
    diag = result.meta["diagnostics"]
    a = result.arrays
    tau = np.abs(a["tau"])
    for j, name in enumerate(a["joint_names"]):
        assert diag["tau_peak"][str(name)] == [tau[:, j].max(), a["t"][tau[:, j].argmax()]]
    robot = sr.load_robot(scenario.robot)
    frames = [t.frame for t in scenario.tasks]
    rows = [list(t.rows) for t in scenario.tasks]
    along = np.array([_condition(robot, q, frames, rows) for q in a["q"]])
    # at the plan's nodes (the samples lie between them): the largest within 1 %, at the
    # same place, and never above what the samples see by more than that
    assert diag["condition_max"] == pytest.approx(along.max(), rel=1e-2)
    assert abs(diag["condition_time"] - a["t"][along.argmax()]) <= 0.05
    assert diag["condition_task"] in frames and diag["condition_arm"] in ("arm1", "arm2")
    assert diag["plan_steps"] > 0 and diag["replay_steps"] > 0
    assert result_metrics(result)["condition_max"] == diag["condition_max"]
    text = format_summary({"considered": result})
    assert f"largest condition number{'':14s}{diag['condition_max']:>16.4g}" in text
    assert "peak |tau| arm1_joint1 [N·m] at t [s]" in text


def test_a_near_singular_passage_warns_with_time_task_and_torque(paper3_warned) -> None:
    scenario, result, caught = paper3_warned
    diag = result.meta["diagnostics"]
    # the default threshold (1e3): no warning (the module's run, its warnings recorded)
    assert not [w for w in caught if issubclass(w.category, sr.SpaceRobotWarning)], caught
    with pytest.warns(sr.SpaceRobotWarning) as caught:  # (summary: the same diagnostics)
        sr.run(replace(scenario, warn_condition=5.0), outputs="summary")
    lines = [str(w.message) for w in caught if "singularity" in str(w.message)]
    assert len(lines) == 1
    assert (f"near a singularity: condition number {diag['condition_max']:.3g} at t = "
            f"{diag['condition_time']:.4g} s (closest: end-effector "
            f"'{diag['condition_task']}' of arm '{diag['condition_arm']}'") in lines[0]
    peak = max(diag["tau_peak"].values())
    assert f"peak |tau| {peak[0]:.3g} at t = {peak[1]:.4g} s" in lines[0]
    assert replace(scenario, warn_condition=5.0).to_dict()["planner"]["warn_condition"] == 5.0
    assert "warn_condition" not in scenario.to_dict()["planner"]


def test_the_condition_array_matches_an_independent_svd_at_every_sample(paper3) -> None:
    scenario, result = paper3
    a = result.arrays
    robot = sr.load_robot(scenario.robot)
    frames = [t.frame for t in scenario.tasks]
    rows = [list(t.rows) for t in scenario.tasks]
    along = np.array([_condition(robot, q, frames, rows) for q in a["q"]])
    assert a["condition"].shape == a["t"].shape
    np.testing.assert_allclose(a["condition"], along, rtol=1e-9, atol=0)


def _heavy_paper_robot(tmp_path) -> str:
    """The paper's robot on a satellite 1e6 times heavier: the shoulders stay where they are."""
    from spacerobot.model.loading import builtin_models

    text = builtin_models()["paper_dual_arm"].read_text()
    heavy = text.replace('<mass value="60.15"/>', '<mass value="6.015e7"/>', 1).replace(
        'ixx="2.199" ixy="0" ixz="0" iyy="2.199" iyz="0" izz="2.199"',
        'ixx="2.199e6" ixy="0" ixz="0" iyy="2.199e6" iyz="0" izz="2.199e6"', 1)
    assert heavy.count("e7") == 1 and heavy.count("2.199e6") == 3
    path = tmp_path / "heavy.urdf"
    path.write_text(heavy)
    return str(path)


@pytest.fixture(scope="module")
def near_singular(tmp_path_factory) -> tuple[sr.Scenario, sr.Result, list]:
    """Arm 1's hand on a line that passes 1e-5 m outside the circle of radius |l1 − l2|
    about its shoulder, where the elbow is folded flat (a singularity), at t = 2.5 s."""
    from spacerobot.runs.pipeline import prepare

    base = sr.load_scenario("paper-1").with_options(dt=0.01)
    base = replace(base, robot=_heavy_paper_robot(tmp_path_factory.mktemp("heavy")),
                   check_joint_limits=False, tolerance=1e-6, max_step=0.05)
    setup = prepare(base)
    model = setup.robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, setup.q0)

    def at(name: str) -> np.ndarray:
        return data.oMf[model.getFrameId(name)].translation[:2].copy()

    shoulder, elbow, p0 = at("arm1_joint1"), at("arm1_joint2"), at("arm1_ee")
    r_in = abs(np.linalg.norm(elbow - shoulder) - np.linalg.norm(p0 - elbow))
    to_shoulder = shoulder - p0
    u = to_shoulder / np.linalg.norm(to_shoulder)
    turn = np.arcsin((r_in + 1e-5) / np.linalg.norm(to_shoulder))
    d = np.array([np.cos(turn) * u[0] - np.sin(turn) * u[1],
                  np.sin(turn) * u[0] + np.cos(turn) * u[1]])
    p1 = p0 + 2.0 * (to_shoulder @ d) * d  # closest to the shoulder half way, at t = 2.5 s
    line = sr.Line([*p0, 0.0], [*p1, 0.0], 1.5, 2.0, 1.5)
    scenario = replace(base, tasks=[replace(base.tasks[0], trajectory=line), base.tasks[1]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = sr.run(scenario)
    return scenario, result, [str(w.message) for w in caught]


def test_a_near_singular_passage_is_reported(near_singular) -> None:
    scenario, result, lines = near_singular
    diag = result.meta["diagnostics"]
    a = result.arrays
    assert diag["condition_max"] > 1e3 and abs(diag["condition_time"] - 2.5) < 0.01
    assert diag["condition_task"] == "arm1_ee" and diag["condition_arm"] == "arm1"
    near = [line for line in lines if "near a singularity" in line]
    assert len(near) == 1 and f"condition number {diag['condition_max']:.3g} at t = " in near[0]
    # the torques peak at the passage, far above their level elsewhere: a spike line
    tau = np.abs(a["tau"])
    j = int(tau.max(axis=0).argmax())
    name = str(a["joint_names"][j])
    assert abs(a["t"][tau[:, j].argmax()] - 2.5) <= 0.01
    rms = np.sqrt(np.mean(a["tau"][:, j] ** 2))
    assert diag["tau_spikes"][name] == pytest.approx(
        [tau[:, j].max(), a["t"][tau[:, j].argmax()], tau[:, j].max() / rms], rel=1e-12)
    assert tau[:, j].max() / rms >= 10.0  # SPIKE_FACTOR
    spikes = [line for line in lines if "torque spike" in line]
    assert len(spikes) == 1
    assert f"peak |tau| {tau[:, j].max():.3g} at t = {a['t'][tau[:, j].argmax()]:.4g} s " \
           f"({name})" in spikes[0]
    # the condition numbers along the plan: an independent SVD at every sample
    robot = sr.load_robot(scenario.robot)
    along = np.array([_condition(robot, q, ["arm1_ee", "arm2_ee"], [[0, 1], [0, 1]])
                      for q in a["q"]])
    np.testing.assert_allclose(a["condition"], along, rtol=1e-9, atol=0)
    assert a["condition"].max() > 1e3
    # the open-loop replay near the singularity misses the tolerance: said, not hidden
    acc = result.meta["accuracy"]
    assert acc["status"] == "exceeded" and any("accuracy exceeded" in line for line in lines)


def test_smooth_runs_have_no_spikes_or_jumps(paper3) -> None:
    _, result = paper3
    diag = result.meta["diagnostics"]
    assert diag["tau_spikes"] == {} and diag["tau_jumps"] == []


def test_summary_values_as_wide_as_their_column_stay_apart(paper3) -> None:
    import copy

    _, result = paper3
    wide = sr.Result(arrays=result.arrays, meta=copy.deepcopy(result.meta))
    name = str(result.arrays["joint_names"][0])
    wide.meta["diagnostics"]["tau_peak"][name] = [5.508e-05, 0.494]  # "5.508e-05 @ 0.494"
    text = format_summary({"ignored": wide, "considered": wide})
    line = next(x for x in text.splitlines() if x.startswith(f"peak |tau| {name} "))
    assert line.endswith(" 5.508e-05 @ 0.494 5.508e-05 @ 0.494")
