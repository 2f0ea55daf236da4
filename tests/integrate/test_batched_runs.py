"""Runs advanced together (stepping.integrate_runs, run_many) against the same runs one by one.

A single run is a batch of one of the same integrator, planner right-hand side and replay,
vectorised across runs with per-run step sizes: each run must come out as its single run
(the kernels give a row the bits it gets alone; asserted to 1e-9), its failures with the
single run's error, and the other runs of its batch untouched.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.inputs.scenario import load_scenario, scenario_from_dict
from spacerobot.integrate.lie import dexp_inv, dexp_inv_rows
from spacerobot.integrate.stepping import CubicBank, PiecewiseCubic
from spacerobot.motion.profiles import Pulse
from spacerobot.motion.trajectories import Reference
from spacerobot.planning.planner import plan_many
from spacerobot.runs.batch import result_metrics, run_chunk
from spacerobot.runs.pipeline import RunCache, prepare, run_many
from spacerobot.runs.study import study_from_dict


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
    """Loads 0…2×, both modes, a tumbling start, a pulse (own breakpoints): all at once.

    (The first 2.5 s of paper-2, which hold the pulse: equal bits do not need the rest.)
    """
    base = replace(load_scenario("paper-2").with_options(dt=0.002), duration=2.5)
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
    base = replace(load_scenario("paper-3").with_options(dt=0.01), tolerance=None, duration=2.5)
    scenarios = [_scaled(base, s, momentum=m) for s, m in ((0.5, "considered"),
                                                          (1.0, "ignored"), (1.5, "considered"))]
    for scenario, result in zip(scenarios, run_many(scenarios, outputs="all")):
        _assert_same(_single(scenario), result)


def test_batched_redundant_arms_with_posture_equal_single_runs() -> None:
    """Two 7-DOF arms, 6-D tasks (least squares, finite-difference accelerations); the first
    1.5 s of dual-panda (its breakpoint at 1 s inside: two segments)."""
    base = load_scenario("dual-panda")
    base = replace(base, redundancy=sr.Posture(gain=2.0), duration=1.5)
    scenarios = [_scaled(base, s) for s in (0.0, 1.0, 3.0)]
    for scenario, result in zip(scenarios, run_many(scenarios, outputs="summary")):
        _assert_same(_single(scenario, "summary"), result)


def test_failing_runs_fail_alone_with_their_single_error() -> None:
    """In one batch: a singular task (collapsing steps), a condition limit, a function load
    that raises, an unknown jump (smallest steps), an unreachable start; the rest run.

    The singular run has its own trajectory (a line ending out of reach), hence its own
    group, as the 10 s drift out of reach it replaces had (its own duration): 3 s CPU, not 11.
    (Its line ends far enough out that arm 1 is at full stretch at ~1.5 s, within the 2.5 s
    of the others: its collapsing steps cost 1.7 s CPU alone, 2.4 s at ~3 s in a 4 s run.)
    """
    base = replace(load_scenario("paper-3").with_options(dt=0.01), duration=2.5)
    line = base.tasks[0].trajectory
    out_of_reach = sr.Line(line.start, np.array([1.9, 2.2, 0.0]), line.t_accel, line.t_cruise,
                           line.t_decel, line.t_start)

    def raises(t: float) -> np.ndarray:
        if t > 2.0:
            raise ValueError("sensor lost")
        return np.zeros(3)

    def jump(t: float) -> np.ndarray:
        return np.array([0.3, 0.1, 0.0]) if t < 1.234 else np.array([0.0, 0.1, 0.0])

    short = replace(base, duration=2.5)
    far = replace(short.initial, base_position=(5.0, 0.0, 0.0))
    scenarios = [
        # arm 1 at full stretch at ~1.5 s: SingularityError from collapsing steps
        replace(base, tasks=[replace(base.tasks[0], trajectory=out_of_reach), *base.tasks[1:]]),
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
        "base": "paper-2", "set": {"dt": 0.005, "duration": 2.5},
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
    def first(name: str, dt: float) -> sr.Scenario:  # the first 2.5 s
        return replace(load_scenario(name).with_options(dt=dt), duration=2.5)

    scenarios = [first("paper-1", 0.01), first("paper-3", 0.01), first("paper-1", 0.02),
                 _scaled(first("paper-1", 0.01), 2.0)]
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


def _random_cubics(seed: int, count: int, breaks: int, width: int) -> list[PiecewiseCubic]:
    """``count`` cubics on [0, 5] s with random breaks (``breaks + k`` inside for the k-th)
    and random coefficients of ``width`` columns: pieces that do not join."""
    rng = np.random.default_rng(seed)
    cubics = []
    for k in range(count):
        t = np.sort(np.concatenate([[0.0, 5.0], rng.uniform(0, 5, breaks + k)]))
        cubics.append(PiecewiseCubic(t[:-1], np.diff(t), rng.normal(size=(4, len(t) - 1,
                                                                          width))))
    return cubics


def test_cubic_bank_equals_each_cubic_at_breaks_and_left_limits() -> None:
    """Pieces closed on the left, as PiecewiseCubic.at: exactly at a break and an ulp before.

    The pieces do not join (random coefficients), so a wrong piece shows at once; the
    arithmetic differs (Horner vs a dot product), hence 1e-12 and not bit equality.
    """
    cubics = _random_cubics(3, 5, 20, 4)
    bank = CubicBank(cubics)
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


def test_cubic_bank_rows_give_the_bits_of_the_bank() -> None:
    """CubicBank.rows (Python floats, for a zero-order hold's stage times) takes the same
    pieces and the same Horner operations as the bank's numpy evaluation: equal bits, at
    breaks, an ulp either side, before the start and after the end."""
    cubics = _random_cubics(5, 3, 10, 3)
    bank = CubicBank(cubics)
    runs, times = [], []
    for i, c in enumerate(cubics):
        for s in c.starts.tolist():
            times += [s, float(np.nextafter(s, -1.0)), float(np.nextafter(s, 9.0))]
            runs += [i, i, i]
        times += [5.0, 6.0, -1.0, 2.5]
        runs += [i, i, i, i]
    got = np.array(bank.rows(runs, times))
    assert got.shape == (len(runs), 3)
    for few in (len(runs), 0):  # the bank's bisection path and its vectorised one
        np.testing.assert_array_equal(got, bank(np.array(runs), np.array(times), few=few))

def test_dexp_inv_rows_equals_dexp_inv() -> None:
    """Many rows (numpy) to rounding; a few rows (Python floats: one run, a small batch)
    bit for bit, so that a run's steps do not depend on its batch."""
    rng = np.random.default_rng(4)
    sigma, v = rng.normal(size=(50, 10)), rng.normal(size=(50, 10))
    expected = np.array([dexp_inv(s, x) for s, x in zip(sigma, v)])
    np.testing.assert_allclose(dexp_inv_rows(sigma, v), expected, rtol=0, atol=1e-14)
    for rows in (1, 3, 16):
        got = dexp_inv_rows(sigma[:rows], v[:rows])
        assert got.shape == (rows, 10)
        assert got.tobytes() == expected[:rows].tobytes()


def test_least_squares_and_unknown_jumps_equal_single_runs() -> None:
    """Where rounding used to be amplified: finite-difference accelerations of least-squares
    plans (1e-5 s differences of velocities: the planner's own solve per row) and the
    smallest steps over a jump the breakpoints do not know (steps on one ladder)."""
    # (the output step does not matter here; the first 2 s of tri-arm, 3 s of paper-3)
    tri = replace(load_scenario("tri-arm").with_options(dt=0.01), duration=2.0)
    p3 = replace(load_scenario("paper-3").with_options(dt=0.01), duration=3.0)

    def jump(t: float) -> np.ndarray:
        return np.array([0.3, 0.1, 0.0]) if t < 2.345 else np.array([0.0, -0.2, 0.0])

    # (max_step given: the tri-arm run misses its tolerance and would be re-run three times
    # with smaller steps, 20 s; equal bits need no refinement)
    scenarios = [replace(_scaled(tri, 3.0), max_step=0.02),
                 replace(p3, loads=[*p3.loads, sr.Load("satellite", force=jump, point="com")])]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", sr.SpaceRobotWarning)  # the miss and the jump
        for scenario in scenarios:
            _assert_same(_single(scenario), run_many([scenario], outputs="all")[0])


def _bitwise(one: sr.Result, other: sr.Result) -> None:
    for key, value in one.arrays.items():
        nan = value.dtype.kind == "f"  # names and flags are compared as they are
        assert np.array_equal(value, other.arrays[key], equal_nan=nan), key


def test_a_failing_run_does_not_change_the_others_bits() -> None:
    """The grouping of runs does not matter, also when one of them fails mid-step."""
    def dies(t: float) -> np.ndarray:
        if t > 1.0:
            raise ValueError("sensor lost")
        return np.zeros(3)

    for name, dt in (("paper-1", 0.01), ("dual-panda", 0.02)):
        base = replace(load_scenario(name).with_options(dt=dt), duration=2.0)  # dies at 1 s
        other = _scaled(base, 2.0)
        bad = replace(base, loads=[*base.loads, sr.Load("satellite", force=dies, point="com")])
        clean = run_many([base, other])
        mixed = run_many([other, bad, base])
        assert isinstance(mixed[1], sr.ScenarioError) and "sensor lost" in str(mixed[1])
        _bitwise(clean[0], mixed[2])
        _bitwise(clean[1], mixed[0])


def test_runs_are_grouped_by_trajectory_class_and_posture_table() -> None:
    """A Line subclass with its own sample() is not the plain Line of the same table; a
    posture with rest joints (a list in its table) groups like any other option."""
    from spacerobot.motion.trajectories import Line

    class Wobble(Line):  # the same table as its Line, and state the table does not hold
        amp = 0.01

        def sample(self, t: np.ndarray) -> Reference:
            r = super().sample(t)
            t = np.atleast_1d(np.asarray(t, dtype=float))
            w, a = np.pi / 5, self.amp
            pos, vel, acc = r.position.copy(), r.velocity.copy(), r.acceleration.copy()
            pos[:, 1] += a * np.sin(w * t) ** 2
            vel[:, 1] += a * w * np.sin(2 * w * t)
            acc[:, 1] += 2 * a * w * w * np.cos(2 * w * t)
            return Reference(pos, vel, acc, r.rotation, r.angular_velocity,
                             r.angular_acceleration)

    base = replace(load_scenario("paper-1").with_options(dt=0.01), duration=2.5)  # (wobble peak)
    line = base.tasks[0].trajectory
    moved = []
    for amp in (0.01, 0.03):
        wobble = Wobble(line.start, line.end, line.t_accel, line.t_cruise, line.t_decel,
                        line.t_start)
        wobble.amp = amp
        moved.append(replace(base, tasks=[replace(base.tasks[0], trajectory=wobble),
                                          *base.tasks[1:]]))
    runs = [base, *moved]
    for scenario, result in zip(runs, run_many(runs)):
        _assert_same(_single(scenario, "summary"), result)
    # (1.5 s: the posture's table groups the same on any length; a breakpoint at 1 s inside)
    panda = replace(load_scenario("dual-panda").with_options(dt=0.02), duration=1.5)
    rest = replace(panda, redundancy=sr.Posture(gain=1.0, joints=[0.1] * 14))
    for scenario, result in zip((rest, _scaled(rest, 2.0)),
                                run_many([rest, _scaled(rest, 2.0)])):
        _assert_same(_single(scenario, "summary"), result)


def test_fixed_steps_report_the_first_failure_in_time() -> None:
    """A user trajectory that fails at 3 s and a condition limit broken at t = 0: both the
    single run and the batch report the singularity at t = 0 (the single run used to
    sample every stage time first and report the later failure)."""
    base = replace(load_scenario("paper-1").with_options(dt=0.01), tolerance=None)
    line = base.tasks[0].trajectory

    def late(t: float) -> tuple:
        if t > 3.0:
            raise ValueError("no data after 3 s")
        ref = line.sample(np.array([t]))
        return ref.position[0], ref.twist()[0][:3], ref.twist_rate()[0][:3]

    class Late(sr.Line):  # a trajectory of its own that raises a plain ValueError
        def sample(self, t: np.ndarray) -> Reference:
            if np.max(t) > 3.0:
                raise ValueError("no data after 3 s")
            return super().sample(t)

    own = Late(line.start, line.end, line.t_accel, line.t_cruise, line.t_decel, line.t_start)
    for trajectory in (sr.FunctionTrajectory(late), own):
        task = replace(base.tasks[0], trajectory=trajectory)
        scenario = replace(base, tasks=[task, *base.tasks[1:]], max_condition=1.5)
        alone = _single(scenario)
        assert isinstance(alone, sr.SingularityError) and alone.time == 0.0
        _assert_same(alone, run_many([scenario])[0])
