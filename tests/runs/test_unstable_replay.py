"""A replay that is unstable in open loop: its exponential growth is found, said, and bounds
the refinements (``pipeline.replay_growth``, ``pipeline.refined_step``)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
import tomllib
from hypothesis import given, settings
from hypothesis import strategies as st

import spacerobot as sr
from spacerobot.inputs.scenario import SCENARIO_DIR, scenario_from_dict
from spacerobot.runs import pipeline
from spacerobot.runs.pipeline import GROWTH_REFINE, refined_step, replay_growth

T = np.linspace(0.0, 8.0, 801)
TOL = 2e-8


def test_an_exponential_growth_is_found_with_its_rate() -> None:
    growth = replay_growth(T, 1e-10 * np.exp(3.0 * T), TOL)
    assert growth is not None
    assert growth["rate"] == pytest.approx(3.0, rel=1e-12)
    assert growth["tenfold"] == pytest.approx(math.log(10.0) / 3.0, rel=1e-12)
    # the largest errors of windows 5 and 8 (array_split: 101 samples in the first one)
    assert growth["from"] == pytest.approx([5.0, 1e-10 * math.exp(15.0)], rel=1e-12)
    assert growth["to"] == pytest.approx([8.0, 1e-10 * math.exp(24.0)], rel=1e-12)


@settings(max_examples=60, deadline=None)
@given(p=st.floats(0.5, 4.0), onset=st.floats(0.0, 7.9), floor=st.sampled_from([0.0, 1e-13]))
def test_a_polynomial_growth_is_not_exponential_whatever_its_onset(p: float, onset: float,
                                                                   floor: float) -> None:
    """(t - t0)^p, p <= 4, from any onset t0, scaled to miss the tolerance 1000-fold."""
    shape = np.maximum(T - onset, 0.0) ** p
    error = floor + 1000.0 * TOL * shape / shape.max()
    assert replay_growth(T, error, TOL) is None


@pytest.mark.parametrize("error", [
    np.where(T > 5.5, 1e-6, 1e-12),                  # a jump, then flat
    1e-6 * np.exp(-T),                               # decaying
    np.exp(3.0 * T) * 1e-19,                         # exponential, but from below the floor
    1e-10 * np.exp(3.0 * np.minimum(T, 6.5)),        # grows, then stops growing
    np.where(T > 7.0, np.nan, 1e-10 * np.exp(3.0 * T)),  # not finite
], ids=["jump", "decay", "below-floor", "fades", "nan"])
def test_what_is_not_an_exponential_growth(error: np.ndarray) -> None:
    assert replay_growth(T, error, TOL) is None


def _missed(max_step: float, exceeded_by: float, growth: bool, first: float | None = None):
    acc = {"status": "exceeded", "exceeded_by": exceeded_by, "max_step": max_step}
    if first is not None:
        acc.update(refined_from=first, last_exceeded_by=2.0 * exceeded_by)
    if growth:
        acc["replay_growth"] = {"rate": 3.0}
    scenario = SimpleNamespace(max_step=None, tolerance=TOL, duration=5.0, max_steps=100_000)
    return scenario, SimpleNamespace(meta={"accuracy": acc, "diagnostics": {}})


def test_an_unstable_replay_refines_to_a_sixteenth_of_the_first_step_and_no_further() -> None:
    # a miss of 1e4x: the step is divided by 8 either way ...
    assert refined_step(*_missed(0.02, 1e4, growth=True)) == pytest.approx(0.0025)
    assert refined_step(*_missed(0.02, 1e4, growth=False)) == pytest.approx(0.0025)
    # ... but an unstable replay's next one stops at 1/16 of the first, then refines no more
    assert refined_step(*_missed(0.0025, 1e4, False, first=0.02)) == pytest.approx(3.125e-4)
    assert refined_step(*_missed(0.0025, 1e4, True, first=0.02)) == pytest.approx(
        0.02 / GROWTH_REFINE)
    assert refined_step(*_missed(0.02 / GROWTH_REFINE, 1e4, True, first=0.02)) is None


def _pushed(**tables: dict) -> sr.Scenario:
    """paper-3 with arm 2 pushed toward the satellite (an inverted pendulum in open loop);
    the satellite's load cancels that force, so that arm 1 stays clear of its singularity."""
    path = SCENARIO_DIR / "paper-3.toml"
    data = tomllib.loads(path.read_text())
    data["dt"] = 0.01
    data["loads"][2]["force"] = [-4.0, 1.3, 0.0]
    data["loads"][0]["force"] = [4.0, -1.3, 0.0]
    data["planner"] = {"max_step": 0.01}  # fixed: one run, no refinement
    return scenario_from_dict({**data, **tables}, path)


@pytest.fixture(scope="module")
def pushed() -> sr.Scenario:
    return _pushed()


def test_an_unstable_open_loop_replay_is_named_with_its_remedy(pushed) -> None:
    with pytest.warns(sr.SpaceRobotWarning) as record:
        result = sr.run(pushed)
    acc = result.meta["accuracy"]
    assert acc["status"] == "exceeded" and acc["plan_deviation"] <= TOL
    growth = acc["replay_growth"]
    # its figures are the replay's own: the errors at the times it names
    a = result.arrays
    error = np.abs(a["ee_simulated"] - a["ee_desired"])[:, a["task_axes"][:, :3]].max(axis=1)
    for when, value in (growth["from"], growth["to"]):
        assert value == error[np.searchsorted(a["t"], when)]
    assert growth["to"][1] == acc["replay_error"]
    assert 0.5 < growth["tenfold"] < 1.0  # (measured 0.75 s)
    lines = [str(w.message) for w in record if "accuracy exceeded" in str(w.message)]
    assert len(lines) == 1 and "\n" not in lines[0]
    assert f"the replay's error grows tenfold every {growth['tenfold']:.3g} s" in lines[0]
    assert lines[0].endswith("the open-loop replay is unstable under these loads and smaller "
                             "steps only shrink what it amplifies; give the replay feedback "
                             "([replay.controller], e.g. computed-torque) or set the "
                             "tolerance larger")
    summary = sr.runs.results.format_summary({"considered": result})
    assert "the open-loop replay is unstable (its error grows tenfold every" in summary


def test_the_remedy_named_holds_the_motion() -> None:
    """The feedback the warning names tracks the unstable motion to the tolerance."""
    controller = {"type": "computed-torque", "kp": 25.0, "kd": 10.0, "rate_hz": 100.0}
    result = sr.run(_pushed(replay={"controller": controller}))
    acc = result.meta["accuracy"]
    assert acc["replay_checked"] is False and "replay_growth" not in acc
    assert acc["replay_error"] <= TOL


def test_stable_misses_are_not_called_unstable() -> None:
    """dual-panda's hands on 1 s of its motion at a fixed step that misses (by 1.74x,
    measured; a step of 0.01 s meets it): no growth, the usual advice."""
    data = tomllib.loads((SCENARIO_DIR / "dual-panda.toml").read_text())
    data.update(duration=1.0, dt=0.05, planner={"max_step": 0.02})
    for task in data["tasks"]:
        task["trajectory"].update({k: v / 4.0 for k, v in task["trajectory"].items()
                                   if k.startswith("t_")})
    scenario = scenario_from_dict(data, SCENARIO_DIR / "dual-panda.toml")
    with pytest.warns(sr.SpaceRobotWarning, match="set \\[planner\\] max_step smaller"):
        result = sr.run(scenario)
    assert result.meta["accuracy"]["status"] == "exceeded"
    assert "replay_growth" not in result.meta["accuracy"]
    assert pipeline.accuracy_message(scenario, result).endswith(
        "set [planner] max_step smaller or the tolerance larger")
