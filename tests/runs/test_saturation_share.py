"""Issue 16: the batch metric ``saturation_share`` (a replay's samples with a torque at its
limit), counted a second way from the commanded torques."""

from __future__ import annotations

import copy
import warnings

import numpy as np
import pytest
import tomllib

import spacerobot as sr
from spacerobot.inputs.scenario import SCENARIO_DIR, scenario_from_dict
from spacerobot.runs.metrics import metric_of, result_metrics

PAPER3 = tomllib.loads((SCENARIO_DIR / "paper-3.toml").read_text())
PD = {"type": "joint-pd", "kp": 200.0, "kd": 20.0, "rate_hz": 100.0}


def _table(limits: dict | None, **controller) -> dict:
    data = copy.deepcopy(PAPER3)
    data.update(dt=0.002, planner={"max_step": 0.02},
                replay={"loads": [{"name": "satellite", "scale": 1.2}],
                        "controller": {**PD, **controller}})
    if limits is not None:
        data["limits"] = limits
    return data


def _run(limits: dict | None, **controller) -> sr.Result:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sr.SpaceRobotWarning)  # (not executable)
        return sr.run(scenario_from_dict(_table(limits, **controller)), outputs="summary")


@pytest.fixture(scope="module")
def unsaturated() -> dict[str, sr.Result]:
    """The replays without limits (``"free"``), with limits not saturated (``"0.01"``) and
    saturated at the URDF's 100 N·m (``"urdf"``): one plan, as ``sr.run`` makes it (the
    limits and [replay] act after the plan; ``test_plant_control._planned_once``). Read
    only: shared by the two tests below."""
    from test_plant_control import _planned_once

    tables = [_table(None), _table({"effort": 0.01}), _table(None, saturate=True)]
    return dict(zip(("free", "0.01", "urdf"), _planned_once(tables, outputs="summary")))


@pytest.fixture(scope="module")
def free(unsaturated) -> sr.Result:
    """The replay without limits (read only)."""
    return unsaturated["free"]


def test_the_share_equals_a_count_of_the_clipped_commands(free):
    peaks = np.abs(free.arrays["tau_applied"]).max(axis=0)
    effort = [float(0.9 * peaks[0]), 100.0, 100.0, float(0.99 * peaks[3])]
    held = _run({"effort": effort}, saturate=True)
    share = result_metrics(held)["saturation_share"]
    # independently: the commanded torque (planned + feedback) at or beyond the limit
    commanded = held.arrays["tau"] + held.arrays["tau_feedback"]
    clipped = np.any(np.abs(commanded) >= np.array(effort), axis=1)
    assert share == np.count_nonzero(clipped) / len(clipped)
    assert 0.05 < share < 0.95
    reached = np.abs(held.arrays["tau_applied"]).max(axis=0)
    assert reached[0] == effort[0] and reached[3] == effort[3]  # held at the limits
    assert reached[1] < effort[1] and reached[2] < effort[2]
    assert held.meta["saturation"] == {"effort": effort}
    assert metric_of("saturation_share").axis_label("saturation_share") == \
        "share of the replay's samples with a joint torque at its limit"


def test_no_share_without_saturation_and_zero_below_the_limits(unsaturated):
    assert "saturation_share" not in result_metrics(unsaturated["0.01"])  # not saturating
    assert "saturation" not in unsaturated["free"].meta
    assert result_metrics(unsaturated["urdf"])["saturation_share"] == 0.0  # 100 N·m


def test_the_shipped_uncertain_study_has_the_documented_shape():
    from pathlib import Path

    from spacerobot.runs.study import load_study

    study = load_study(Path(__file__).resolve().parents[2] / "scripts" /
                       "paper-3-uncertain-study.toml")
    assert len(study.runs) == 64
    assert study.labels == ["momentum", "feedback", "satellite_load", "ee1_load", "ee2_load",
                            "mass", "inertia"]
    for run in study.runs:
        loads = [err["scale"] for err in run.scenario["replay"]["loads"]]
        assert all(0.8 <= s <= 1.2 for s in loads) and len(loads) == 3
        assert 0.95 <= run.scenario["replay"]["perturb"]["mass_scale"] <= 1.05
    # the same draws for every momentum mode and feedback (paired comparisons)
    draws = {}
    for run in study.runs:
        key = (run.values["momentum"], run.values["feedback"])
        draws.setdefault(key, []).append(run.values["satellite_load"])
    assert len(draws) == 4 and len({tuple(v) for v in draws.values()}) == 1
