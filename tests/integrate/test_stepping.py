"""Error-controlled internal steps with dense output, against the fixed-step scheme.

The fixed-step path (``[planner] fixed_step = true``: one RKMK4 step per output sample) is
the reference: at dt = 1 ms its replay error is ~1e-12 m on the paper's situations.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import simpson

import spacerobot as sr
from spacerobot.inputs.scenario import DEFAULT_TOLERANCE, load_scenario
from spacerobot.integrate.lie import _bracket, compose
from spacerobot.integrate.stepping import ErrorScale, PiecewiseCubic, integrate, segments
from spacerobot.runs import pipeline
from spacerobot.runs.pipeline import RunCache

SCENARIOS = ("paper-1", "paper-2", "paper-3")


@pytest.fixture(scope="module")
def robot() -> sr.Robot:
    return sr.load_robot("paper_dual_arm")


@pytest.mark.xdist_group("paper-1ms")  # with runs/test_paper_scenarios.py (shared runs)
@pytest.mark.parametrize("name", SCENARIOS)
def test_internal_steps_agree_with_fixed_steps(robot: sr.Robot, name: str,
                                               paper_runs_1ms) -> None:
    """Default (adaptive, dense output) vs fixed 2 ms steps: within the tolerance.

    The reference takes one RKMK4 step per output sample of its own 2 ms grid, compared
    with every second sample of the adaptive run's 1 ms grid (the same times). Its own
    error is ~5e-11 m at 2 ms (~3e-12 m at 1 ms, twice the CPU): still asserted below
    1e-10 m, 200x below the tolerance the comparison is about.
    """
    scenario = load_scenario(name)
    # the default run is sr.run(name, "considered", dt=1e-3): computed once for this test
    # and runs/test_paper_scenarios.py (tests/conftest.py)
    assert (scenario.momentum, scenario.dt) == ("considered", 1e-3)
    adaptive = paper_runs_1ms[name, "considered"]
    fixed = sr.run(replace(scenario, tolerance=None).with_options(dt=2e-3), robot=robot)
    same = slice(None, None, 2)  # the adaptive run's samples at the fixed run's times
    np.testing.assert_allclose(adaptive.t[same], fixed.t, rtol=0, atol=1e-12)
    tol = DEFAULT_TOLERANCE
    assert scenario.tolerance == tol
    for key in ("ee_simulated", "ee_planned"):
        diff = np.abs(adaptive.arrays[key][same] - fixed.arrays[key])[..., :2].max()
        assert diff < tol, f"{key}: {diff:.3g} m"
    # the fixed path is the accurate one here: the difference is the adaptive error
    assert np.abs(fixed.ee_simulated - fixed.ee_desired)[..., :2].max() < 1e-10
    # torques (splines through the nodes) and the momentum of the plan agree too
    tau_scale = np.abs(fixed.arrays["tau"]).max()
    assert np.abs(adaptive.arrays["tau"][same] - fixed.arrays["tau"]).max() < 1e-6 * tau_scale
    h_scale = max(np.abs(fixed.arrays["momentum"]).max(), 1.0)
    assert np.abs(adaptive.arrays["momentum"][same]
                  - fixed.arrays["momentum"]).max() < 1e-8 * h_scale


def test_internal_steps_do_not_follow_the_output_grid(robot: sr.Robot) -> None:
    """Far fewer steps than samples, and a finer output grid shows the same motion."""
    scenario = load_scenario("paper-3")
    planner = sr.Planner(robot, scenario.tasks, sr.LoadSet(robot, scenario.loads))
    q0 = pipeline.initial_configuration(robot, scenario)
    plans = {dt: planner.plan(q0, np.zeros(6), scenario.duration, dt, tol=1e-8, max_step=0.02)
             for dt in (1e-3, 5e-3)}
    fine, coarse = plans[1e-3], plans[5e-3]
    assert fine.nodes is not None and len(fine.nodes.t) < len(fine.t) / 5
    common = np.arange(0, len(fine.t), 5)
    for k_coarse, k_fine in enumerate(common):
        dq = pin.difference(robot.model, fine.q[k_fine], coarse.q[k_coarse])
        assert np.abs(dq).max() < 1e-8


@pytest.mark.parametrize("tol", [1e-5, 1e-7])
def test_tolerance_bounds_the_replay_error(robot: sr.Robot, tol: float) -> None:
    scenario = replace(load_scenario("paper-3"), tolerance=tol)
    result = sr.run(scenario, robot=robot, outputs="summary")  # (ee_simulated: the same bits)
    err = np.abs(result.ee_simulated - result.ee_desired)[..., :2].max()
    assert err < tol
    assert err > 1e-3 * tol  # the steps do adapt: a looser target is cheaper and coarser


def test_batched_runs_equal_single_runs() -> None:
    """Runs sharing a RunCache (one robot, one IK) give the single runs' results."""
    # the first 2.5 s of the 5 s motion: the cache shares the set-up (robot, start) only,
    # which does not depend on the length of the runs (half the CPU time); three runs (both
    # modes, three load scales) share it as six did (the runs advanced together, all
    # combinations: integrate/test_batched_runs.py)
    base = replace(load_scenario("paper-2").with_options(dt=0.01), duration=2.5)
    scenarios = []
    for scale, mode in ((0.0, "ignored"), (1.0, "considered"), (2.0, "ignored")):
        loads = [replace(load, force=scale * np.asarray(load.force)) for load in base.loads]
        scenarios.append(replace(base, loads=loads, momentum=mode))
    cache = RunCache()
    batched = [sr.run(s, cache=cache) for s in scenarios]
    assert len(cache._robots) == 1 and len(cache._starts) == 1
    for scenario, together in zip(scenarios, batched):
        alone = sr.run(scenario)
        for key in ("q", "v", "a", "tau", "q_simulated", "ee_simulated", "momentum",
                    "base_residual"):
            np.testing.assert_allclose(together.arrays[key], alone.arrays[key], rtol=0,
                                       atol=1e-9)


def test_piecewise_cubic_one_time_and_many() -> None:
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 2.0, 12))
    t[0] = 0.0
    y = rng.normal(size=(12, 3))
    spline = PiecewiseCubic.from_samples(t, y)
    times = np.linspace(0.0, t[-1], 101)
    many = spline(times)
    one = np.array([spline.at(float(x)) for x in times])
    np.testing.assert_allclose(one, many, rtol=0, atol=1e-12)
    np.testing.assert_allclose(spline(t), y, rtol=0, atol=1e-12)  # interpolates
    # the primitive anchored at both ends: derivative equals the cubic, ends exact
    start = rng.normal(size=(11, 3))
    grids = [np.linspace(a, b, 201) for a, b in zip(t[:-1], t[1:])]
    end = start + np.array([simpson(spline(g), x=g, axis=0) for g in grids])  # exact: cubic
    prim = spline.integral(start, end, t[:-1])
    np.testing.assert_allclose(prim, start, rtol=0, atol=1e-12)
    mid = 0.5 * (t[:-1] + t[1:])
    h = 1e-6
    deriv = (spline.integral(start, end, mid + h) - spline.integral(start, end, mid - h)) / (2 * h)
    np.testing.assert_allclose(deriv, spline(mid), rtol=0, atol=1e-5)


def test_segments_split_at_breakpoints_inside() -> None:
    assert segments(5.0, [0.0, 1.5, 3.5, 5.0, 7.0, 1.5]) == [(0.0, 1.5), (1.5, 3.5), (3.5, 5.0)]
    assert segments(2.0, []) == [(0.0, 2.0)]


def test_dense_configurations_match_a_fine_fixed_integration(robot: sr.Robot) -> None:
    """Quintic Hermite in the chart of each step vs a 0.5 ms fixed-step replay (free motion).

    (1 s: 20 steps of at most 0.05 s, each with its dense output checked at 5 samples; 2 s
    gave 40 steps for twice the CPU.)
    """
    rng = np.random.default_rng(7)
    q0 = robot.configuration(joints=[0.4, -0.9, -0.6, 1.1])
    v0 = 0.5 * rng.normal(size=robot.nv)
    loads = sr.LoadSet(robot, [])
    t = np.arange(201) * 5e-3  # 1 s
    dense = sr.replay(robot, loads, t, q0, v0, tol=1e-9, max_step=0.05)
    t_fine = np.arange(2001) * 5e-4
    ref = sr.replay(robot, loads, t_fine, q0, v0)
    for k in range(0, len(t), 7):
        dq = pin.difference(robot.model, ref.q[10 * k], dense.q[k])
        assert np.abs(dq).max() < 1e-8


def test_summary_outputs_give_the_same_summary(robot: sr.Robot, tmp_path) -> None:
    """outputs='summary' (what batches use) skips arrays, not accuracy: same summary."""
    from spacerobot.errors import ResultError
    from spacerobot.runs.batch import result_metrics

    scenario = load_scenario("paper-3").with_options(dt=0.01)
    full = sr.run(scenario, robot=robot)
    lean = sr.run(scenario, robot=robot, outputs="summary")
    assert "wrench" not in lean.arrays and "momentum" not in lean.arrays
    assert result_metrics(lean) == result_metrics(full)
    assert lean.summary() == full.summary()
    with pytest.raises(ResultError, match="summary-only"):
        lean.save(tmp_path / "lean")
    assert not (tmp_path / "lean").exists()
    with pytest.raises(sr.ScenarioError, match="valid: all, summary"):
        sr.run(scenario, robot=robot, outputs="some")


@pytest.mark.parametrize("name", ["paper_dual_arm", "dual_panda", "tri_arm"])
def test_vectorised_integrate_equals_pinocchio(name: str) -> None:
    """integrate_many (numpy exp6 and quaternion product) vs pin.integrate row by row."""
    from spacerobot.integrate.stepping import integrate_many

    model = sr.load_robot(name).model
    rng = np.random.default_rng(5)
    q = np.array([pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
                  for _ in range(300)])
    xi = rng.normal(size=(300, model.nv)) * np.repeat([1.0, 1e-3, 1e-7], 100)[:, None]
    expected = np.array([pin.integrate(model, a, b) for a, b in zip(q, xi)])
    np.testing.assert_allclose(integrate_many(model, q, xi), expected, rtol=0, atol=1e-13)


def test_collapsing_steps_report_the_singular_arm(robot: sr.Robot) -> None:
    """paper-3 held on for 10 s: the drifting satellite pulls arm 2 out of reach at ~9.4 s.

    The error-controlled plan shrinks its steps as the joint rates blow up, down to its
    floor, and goes on until the condition number passes its limit: a one-line
    SingularityError at that time (the fixed-step plan stops there too, by drift, at a
    sample of its own grid: at t = 9.404 s in 4 ms steps, 3.3 s CPU; at 9.4020 s in 2 ms
    steps, 7 s CPU, as in 1 ms steps, 21 s CPU).
    """
    scenario = replace(load_scenario("paper-3"), duration=10.0)
    with pytest.raises(sr.SingularityError) as info:
        sr.run(scenario, robot=robot)
    exc = info.value
    assert (exc.task, exc.arm) == ("arm2_ee", "arm2") and 9.3 < exc.time < 9.5
    assert "condition number" in str(exc) and "\n" not in str(exc)
    with pytest.raises(sr.SingularityError) as fixed:
        sr.run(replace(scenario, tolerance=None).with_options(dt=0.004), robot=robot)
    assert abs(fixed.value.time - exc.time) < 0.01


def test_a_jump_the_breakpoints_do_not_know_is_stepped_over(robot: sr.Robot) -> None:
    """A load given as a plain function jumps at t = 1.234 s (no breakpoint reported).

    The step size falls to its floor there and the integration steps over the jump
    instead of stopping; the run tracks (measured now: 2.7e-9 m on the 2.5 s run here,
    2.6e-9 m on all 5 s; an earlier note gave 1.4e-5 m, and with the edge reported as a
    breakpoint ~1e-8 m, with fixed 1 ms steps 2.9e-6 m).
    """
    # the first 2.5 s of paper-1 hold the jump and 1.3 s after it (the run's cost is in
    # the tiny steps at the jump and the motion's length, not in its output grid)
    scenario = replace(load_scenario("paper-1"), duration=2.5)

    def jump(t: float) -> np.ndarray:
        return np.array([1.0, 0.6, 0.0]) if t < 1.234 else np.array([0.2, 0.6, 0.0])

    scenario.loads = [sr.Load("satellite", force=jump, moment=[0.0, 0.0, 0.1], point="com")]
    result = sr.run(scenario, robot=robot)
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-4
    px = np.where(result.t < 1.234, result.t, 1.234 + 0.2 * (result.t - 1.234))
    assert np.abs(result.arrays["momentum"][:, 0] - px).max() < 1e-6


@pytest.mark.parametrize("tol", [1e-6, 1e-8, 1e-10])
def test_step_doubling_estimates_the_error_it_makes(robot: sr.Robot, tol: float) -> None:
    """ẏ = 5t⁴ on [0, 1]: RK4 is Simpson's rule, whose error Richardson gives exactly.

    The per-unit-step control then spends most of the tolerance, never more (measured
    0.47-0.61 of it). The embedded formula sees no error here at all (``k4 = k5``).
    """
    zero = np.zeros(robot.nv)

    def rhs(q: np.ndarray, y: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        return zero, np.array([5.0 * t ** 4])

    q0 = robot.configuration(joints=[0.4, -0.9, -0.6, 1.1])
    nodes = integrate(robot.model, q0, np.zeros(1), 1.0, rhs,
                      ErrorScale(reach=1.0, y_scale=np.ones(1)), tol, 1e-3, 1.0,
                      estimate="doubling")
    err = abs(nodes.y[-1, 0] - 1.0)
    assert 0.2 * tol < err <= tol
    assert nodes.evaluations == 1 + 11 * int(nodes.step.sum()) // 2 + 11 * nodes.rejected


@pytest.mark.parametrize("name", ["paper-2", "paper-3"])
def test_replay_error_is_a_fair_share_of_its_tolerance(robot: sr.Robot, name: str) -> None:
    """The replay's own error (vs a replay at 1/1000 of its tolerance) is below its share and
    not far below it: its steps follow the error they make (measured 0.27-0.37 of the
    share; the embedded estimate gave 2.5e-4-4e-3)."""
    setup = pipeline.prepare(load_scenario(name), robot=robot, outputs="summary")
    sc = setup.scenario
    plan = setup.planner.plan(setup.q0, sc.initial.momentum, sc.duration, sc.dt,
                              tol=setup.plan_tol, max_step=sc.internal_max_step, dense=False)
    _, _, torque = pipeline.torques(robot, setup.loads, plan, setup.replay_tol)
    share = setup.replay_tol
    assert share is not None

    def ee(tol: float) -> np.ndarray:
        sim = sr.replay(robot, setup.loads, plan.t, plan.q[0], plan.v[0], tol=tol,
                        max_step=sc.internal_max_step, breakpoints=setup.planner.breakpoints(),
                        torque=torque, reach=plan.reach)
        return pipeline._frame_states(robot, setup.planner.frame_ids, sim.q, None, False)[0]

    err = np.abs(ee(share) - ee(share / 1000)).max()
    assert 0.03 * share < err < share


def test_compose_is_two_steps_in_one_and_rounds_relative(robot: sr.Robot) -> None:
    rng = np.random.default_rng(11)
    q = robot.configuration(joints=[0.4, -0.9, -0.6, 1.1])
    a, b = rng.normal(size=(2, robot.nv))
    twice = pin.integrate(robot.model, pin.integrate(robot.model, q, a), b)
    once = pin.integrate(robot.model, q, compose(a, b))
    assert np.abs(pin.difference(robot.model, twice, once)).max() < 1e-12
    # tiny tangents: second-order BCH is exact to rounding, relative to their size
    a, b = 1e-9 * a, 1e-9 * b
    bch = a + b
    bch[:6] += 0.5 * np.array(_bracket(a[:6].tolist(), b[:6].tolist()))
    assert np.abs(compose(a, b) - bch).max() < 1e-14 * np.abs(a).max()


def test_unknown_error_estimate_is_refused(robot: sr.Robot) -> None:
    with pytest.raises(ValueError, match="embedded, doubling"):
        integrate(robot.model, robot.configuration(), np.zeros(1), 1.0,
                  lambda q, y, t: (np.zeros(robot.nv), np.zeros(1)),
                  ErrorScale(reach=1.0, y_scale=np.ones(1)), 1e-8, 1e-3, 1.0,
                  estimate="richardson")


def test_a_segment_one_ulp_before_the_end(robot: sr.Robot) -> None:
    """Line phases 1.4 + 2.8 + 0.8 s end at 4.999999999999999 in a 5 s run: the last
    step is one ulp long, its half-step node falls on its end (a zero-length step the
    dense output must skip; it gave NaN at the last sample)."""
    scenario = load_scenario("paper-2")
    line = scenario.tasks[0].trajectory
    short = sr.Line(line.start, line.end, t_accel=1.4, t_cruise=2.8, t_decel=0.8)
    assert short.breakpoints()[-1] == np.nextafter(5.0, 0.0) and scenario.duration == 5.0
    scenario.tasks[0] = replace(scenario.tasks[0], trajectory=short)
    alone = sr.run(scenario, robot=robot, outputs="summary")
    together = sr.run_many([scenario], outputs="summary")[0]
    assert isinstance(together, sr.Result)
    err = np.abs(alone.ee_simulated - alone.ee_desired)[..., :2].max()
    assert err < DEFAULT_TOLERANCE
    np.testing.assert_allclose(together.ee_simulated, alone.ee_simulated, rtol=0, atol=1e-9)


@pytest.mark.parametrize("n", [3, 4, 5, 9, 400])
def test_not_a_knot_spline_is_scipys(n: int) -> None:
    """Our not-a-knot spline (no scipy import in a run) has scipy's coefficients."""
    from scipy.interpolate import CubicSpline

    from spacerobot.integrate.stepping import not_a_knot

    rng = np.random.default_rng(n)
    x = np.cumsum(rng.uniform(1e-3, 2e-2, size=n))
    y = rng.normal(size=(n, 3))
    ours, theirs = not_a_knot(x, y), CubicSpline(x, y, axis=0, bc_type="not-a-knot").c
    scale = np.abs(theirs).max(axis=(1, 2))[:, None, None]
    assert np.abs(ours - theirs).max() <= 1e-13 * scale.max()
    assert (np.abs(ours - theirs) <= 1e-13 * scale).all()


def _nodes_at(t: np.ndarray, step: np.ndarray):
    """:class:`Nodes` with times and step flags only (what splines and knots read)."""
    from spacerobot.integrate.stepping import Nodes

    zero = np.zeros((len(t), 1))
    return Nodes(t=t, t_eval=t, q=zero, v=zero, y=zero, f=zero, sigma=zero, k_end=zero,
                 step=step, evaluations=0, rejected=0)


def test_knots_inside_the_steps() -> None:
    """Which steps get knots, where they go, and the spline through nodes and knots.

    Two segments ([0, 1] in 7 uneven steps, then [1, 1.5] in one step) and a fast turn
    (tanh over ~0.05 s): the spline through the nodes and the steps' midpoints is scipy's
    not-a-knot spline through both in each segment, and misses the function 16x less than
    the one through the nodes alone (measured 23x).
    """
    from scipy.interpolate import CubicSpline

    first = np.array([0.0, 0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 1.0])
    t = np.concatenate([first, [1.0, 1.5]])
    step = np.ones(len(t), dtype=bool)
    step[[7, 9]] = False  # the ends of the segments
    nodes = _nodes_at(t, step)

    def f(x: np.ndarray) -> np.ndarray:
        return np.stack([np.tanh(4.0 * (x - 0.5)), np.sin(3.0 * x)], axis=1)

    steps = nodes.midpoint_steps()
    np.testing.assert_array_equal(steps, np.arange(7))  # not the one-step segment
    np.testing.assert_array_equal(nodes.midpoint_steps(jumps=[3]), [0, 1, 2, 4, 5, 6])
    mid = 0.5 * (t[steps] + t[steps + 1])
    knots, node_pos, mid_pos = nodes.knots(steps, mid)
    np.testing.assert_array_equal(knots.t[node_pos], t)
    np.testing.assert_array_equal(knots.t[mid_pos], mid)
    assert np.all(np.diff(knots.t[:15]) > 0) and not knots.step[node_pos[7]]
    both = nodes.spline(f(t), [], (steps, mid, f(mid)))
    alone = nodes.spline(f(t), [])
    x = np.linspace(0.0, 0.999, 401)
    merged = np.sort(np.concatenate([first, mid]))
    np.testing.assert_allclose(both(x), CubicSpline(merged, f(merged), axis=0)(x),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(both(np.array([1.2])), alone(np.array([1.2])), rtol=0,
                               atol=1e-15)  # the one-step segment stays a straight line
    miss_both = np.abs(both(x) - f(x)).max()
    miss_alone = np.abs(alone(x) - f(x)).max()
    print(f"spline miss: nodes {miss_alone:.3g}, nodes and midpoints {miss_both:.3g}")
    assert miss_alone > 12.0 * miss_both
