"""Runs advanced together (spacerobot.lockstep, run_many) against the same runs one by one.

The lock-step path is a second implementation of the integrator, the planner's right-hand
side and node checks, and the replay, vectorised across runs with per-run step sizes: each
run must come out as its single run (to 1e-9, measured ~1e-13), its failures with the
single run's error, and the other runs of its batch untouched.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.batch import result_metrics, run_chunk
from spacerobot.lie import dexp_inv
from spacerobot.lockstep import _CubicBank, dexp_inv_rows, plan_many
from spacerobot.pipeline import RunCache, prepare, run_many
from spacerobot.profiles import Pulse
from spacerobot.scenario import load_scenario, scenario_from_dict
from spacerobot.stepping import PiecewiseCubic
from spacerobot.study import study_from_dict


def _scaled(scenario: sr.Scenario, scale: float, **changes: object) -> sr.Scenario:
    loads = [replace(load, force=scale * np.asarray(load.force)) for load in scenario.loads]
    return replace(scenario, loads=loads, **changes)


def _assert_same(alone: object, together: object, atol: float = 1e-9) -> None:
    """Same exception (type and message), or every float array within ``atol``."""
    if isinstance(alone, BaseException) or isinstance(together, BaseException):
        assert type(together) is type(alone), (alone, together)
        if isinstance(alone, sr.SingularityError):
            # near a singularity the rates blow up and rounding decides which step trips
            # the limit: same task, arm and kind, at the time the message gives (0.1 ms)
            assert isinstance(together, sr.SingularityError)
            assert (together.task, together.arm, together.drift is None) == (
                alone.task, alone.arm, alone.drift is None)
            assert abs(together.time - alone.time) < 1e-4, (alone, together)
            return
        assert str(together) == str(alone)
        return
    assert isinstance(alone, sr.Result) and isinstance(together, sr.Result)
    assert alone.arrays.keys() == together.arrays.keys()
    for key, value in alone.arrays.items():
        other = together.arrays[key]
        if value.dtype.kind == "f":
            np.testing.assert_allclose(other, value, rtol=0, atol=atol, err_msg=key)
        else:
            assert np.array_equal(other, value), key


def _single(scenario: sr.Scenario, outputs: str = "all") -> object:
    try:
        return sr.run(scenario, outputs=outputs)
    except Exception as exc:  # the outcome to compare with
        return exc


def test_batched_runs_equal_single_runs_paper_2() -> None:
    """Loads 0…2×, both modes, a tumbling start, a pulse (own breakpoints): all at once."""
    base = load_scenario("paper-2").with_options(dt=0.002)
    scenarios = [_scaled(base, s, momentum=m) for s in (0.0, 1.0, 2.0)
                 for m in ("ignored", "considered")]
    tumbling = replace(base.initial, momentum=(0.02, -0.01, 0.0, 0.0, 0.0, 0.03))
    scenarios.append(replace(base, initial=tumbling))
    pulse = sr.Load("satellite", force=Pulse(np.array([0.5, -0.3, 0.0]), 1.0, 1.7),
                    point="com")
    scenarios.append(replace(base, loads=[*base.loads, pulse]))
    together = run_many(scenarios, outputs="all")
    assert len(together) == len(scenarios)
    for scenario, result in zip(scenarios, together):
        _assert_same(_single(scenario), result)


def test_batched_fixed_steps_equal_single_runs() -> None:
    """The one-step-per-sample reference scheme, advanced together (paper-3)."""
    base = replace(load_scenario("paper-3").with_options(dt=0.01), tolerance=None)
    scenarios = [_scaled(base, s, momentum=m) for s, m in ((0.5, "considered"),
                                                          (1.0, "ignored"), (1.5, "considered"))]
    for scenario, result in zip(scenarios, run_many(scenarios, outputs="all")):
        _assert_same(_single(scenario), result)


def test_batched_redundant_arms_with_posture_equal_single_runs() -> None:
    """Two 7-DOF arms, 6-D tasks (least squares, finite-difference accelerations)."""
    base = load_scenario("dual-panda")
    base = replace(base, redundancy=sr.Posture(gain=2.0))
    scenarios = [_scaled(base, s) for s in (0.0, 1.0, 3.0)]
    for scenario, result in zip(scenarios, run_many(scenarios, outputs="summary")):
        _assert_same(_single(scenario, "summary"), result)


def test_failing_runs_fail_alone_with_their_single_error() -> None:
    """In one batch: a singular task (collapsing steps), a condition limit, a function load
    that raises, an unknown jump (smallest steps), an unreachable start; the rest run."""
    base = replace(load_scenario("paper-3").with_options(dt=0.01), duration=10.0)

    def raises(t: float) -> np.ndarray:
        if t > 2.0:
            raise ValueError("sensor lost")
        return np.zeros(3)

    def jump(t: float) -> np.ndarray:
        return np.array([0.3, 0.1, 0.0]) if t < 1.234 else np.array([0.0, 0.1, 0.0])

    short = replace(base, duration=4.0)
    far = replace(short.initial, base_position=(5.0, 0.0, 0.0))
    scenarios = [
        base,  # drifts out of reach at ~9.4 s: SingularityError from collapsing steps
        replace(short, max_condition=50.0),
        replace(short, loads=[*short.loads, sr.Load("satellite", force=raises, point="com")]),
        replace(short, loads=[sr.Load("satellite", force=jump, point="com")]),
        replace(short, initial=far),  # the start is out of reach: IK fails in the set-up
        _scaled(short, 0.5),
        short,
    ]
    single = [_single(s, "summary") for s in scenarios]
    assert isinstance(single[0], sr.SingularityError)
    assert isinstance(single[2], sr.ScenarioError) and "sensor lost" in str(single[2])
    assert isinstance(single[3], sr.Result)
    assert isinstance(single[4], sr.InverseKinematicsError)
    assert isinstance(single[5], sr.Result) and isinstance(single[6], sr.Result)
    together = run_many(scenarios, outputs="summary")
    for alone, result in zip(single, together):
        _assert_same(alone, result)


def test_run_chunk_records_equal_single_runs() -> None:
    """The batch runner's unit of work advances its runs together; metrics as run() gives."""
    study = study_from_dict({
        "base": "paper-2", "set": {"dt": 0.005},
        "grid": {"momentum": ["ignored", "considered"],
                 "loads[end-effector 1].force": {"values": [0.0, 1.0, 2.0], "apply": "scale"}},
    }, source="<test>")
    records = run_chunk(study.runs)
    assert len(records) == len(study.runs)
    assert sum(r["status"] == "ok" for r in records) >= 4
    for spec, record in zip(study.runs, records):
        assert record["run"] == spec.index and record["hash"] == spec.hash
        alone = _single(spec.build(), "summary")
        if isinstance(alone, BaseException):
            assert (record["status"], record["error_type"]) == ("failed", type(alone).__name__)
            continue
        expected = result_metrics(alone)
        assert record["metrics"].keys() == expected.keys()
        for key, value in expected.items():
            bound = 1e-6 if "_mm" in key else 1e-9  # 1e-9 in SI units (mm: 1e-6)
            assert record["metrics"][key] == pytest.approx(value, rel=0, abs=bound), key


def test_run_many_groups_runs_by_robot_and_tasks() -> None:
    """Different scenarios (robots, tasks, steps) in one call: each gets its own result."""
    scenarios = [load_scenario("paper-1").with_options(dt=0.01),
                 load_scenario("paper-3").with_options(dt=0.01),
                 load_scenario("paper-1").with_options(dt=0.02),
                 _scaled(load_scenario("paper-1").with_options(dt=0.01), 2.0)]
    for scenario, result in zip(scenarios, run_many(scenarios, batch_size=2)):
        _assert_same(_single(scenario, "summary"), result)


def test_plan_many_refuses_planners_of_other_tasks() -> None:
    cache = RunCache()
    one = prepare("paper-1", cache=cache)
    table = load_scenario("paper-1").to_dict()
    table["tasks"][0]["trajectory"]["end"] = [1.3, 0.3, 0.0]
    two = prepare(scenario_from_dict(table), cache=cache)
    with pytest.raises(sr.ScenarioError, match="other trajectories"):
        plan_many([one.planner, two.planner], [one.q0, two.q0], [np.zeros(6)] * 2,
                  4.0, 0.01, tol=1e-8)
    with pytest.raises(sr.ScenarioError, match="batch_size"):
        run_many(["paper-1"], batch_size=0)


def test_cubic_bank_equals_each_cubic_at_breaks_and_left_limits() -> None:
    """Pieces closed on the left, as PiecewiseCubic.at: exactly at a break and an ulp before.

    The pieces do not join (random coefficients), so a wrong piece shows at once; the
    arithmetic differs (Horner vs a dot product), hence 1e-12 and not bit equality.
    """
    rng = np.random.default_rng(3)
    cubics = []
    for k in range(5):
        t = np.sort(np.concatenate([[0.0, 5.0], rng.uniform(0, 5, 20 + k)]))
        cubics.append(PiecewiseCubic(t[:-1], np.diff(t), rng.normal(size=(4, len(t) - 1, 4))))
    bank = _CubicBank(cubics)
    runs, times = [], []
    for i, c in enumerate(cubics):
        for s in c.starts:
            times += [s, np.nextafter(s, -1.0), np.nextafter(s, 9.0)]
            runs += [i, i, i]
        times += [5.0, 0.0, 2.5]
        runs += [i, i, i]
    runs_a, times_a = np.array(runs), np.array(times)
    got = bank(runs_a, times_a)
    expected = np.array([cubics[i].at(float(t)) for i, t in zip(runs, times)])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)


def test_dexp_inv_rows_equals_dexp_inv() -> None:
    rng = np.random.default_rng(4)
    sigma, v = rng.normal(size=(50, 10)), rng.normal(size=(50, 10))
    expected = np.array([dexp_inv(s, x) for s, x in zip(sigma, v)])
    np.testing.assert_allclose(dexp_inv_rows(sigma, v), expected, rtol=0, atol=1e-14)
