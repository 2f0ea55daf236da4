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
def paper3() -> tuple[sr.Scenario, sr.Result]:
    scenario = sr.load_scenario("paper-3").with_options(dt=0.01)
    return scenario, sr.run(scenario)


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


def test_a_near_singular_passage_warns_with_time_task_and_torque(paper3) -> None:
    scenario, result = paper3
    diag = result.meta["diagnostics"]
    with warnings.catch_warnings():
        warnings.simplefilter("error", sr.SpaceRobotWarning)
        sr.run(scenario)  # the default threshold (1e3): no warning
    with pytest.warns(sr.SpaceRobotWarning) as caught:
        sr.run(replace(scenario, warn_condition=5.0))
    lines = [str(w.message) for w in caught if "singularity" in str(w.message)]
    assert len(lines) == 1
    assert (f"near a singularity: condition number {diag['condition_max']:.3g} at t = "
            f"{diag['condition_time']:.4g} s (closest: end-effector "
            f"'{diag['condition_task']}' of arm '{diag['condition_arm']}'") in lines[0]
    peak = max(diag["tau_peak"].values())
    assert f"peak |tau| {peak[0]:.3g} at t = {peak[1]:.4g} s" in lines[0]
    assert replace(scenario, warn_condition=5.0).to_dict()["planner"]["warn_condition"] == 5.0
    assert "warn_condition" not in scenario.to_dict()["planner"]
