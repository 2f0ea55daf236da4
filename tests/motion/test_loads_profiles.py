"""Time-varying loads: profiles, CSV tables, body-frame loads, and a tumbling start.

* Every profile against its closed form (on a grid that straddles its edges).
* The CSV table against ``np.interp``, and each bad file gets its one-line error naming
  the file, the line and the column.
* A body-frame load (axes of its frame, turning with the body) against the equivalent
  world-frame load computed by hand from the body rotation: the wrench about the origin
  and Pinocchio's ``f_ext`` (through RNEA) at random configurations, and the wrench
  history of a whole plan.
* A tumbling start (nonzero h0) with a sine, a ramp, a CSV table and a body-frame load:
  the momentum history is ``h0 + ∫ W dt`` (cumulative Simpson of the result's wrench, and
  of a wrench recomputed by hand from the load definitions at the planned states); the
  replay tracks the pose.
* Step loads at a coarse dt: the plan passes its drift check; with true jumps the replay
  error is first order in dt, with a rise time it is small again.
"""

from __future__ import annotations

import textwrap
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from conftest import Q3D_JOINTS, build_3d_robot, cross3, cumulative_simpson, q3d_start

import spacerobot as sr
from spacerobot.inputs.scenario import load_scenario, scenario_from_dict
from spacerobot.motion.profiles import profile_from_table
from spacerobot.physics.momentum import momentum

RNG = np.random.default_rng(4242)
T = np.concatenate([np.linspace(-0.5, 3.0, 71), [0.5, 1.0, 1.5, 2.0, 2.5]])

# one process for the module: the tumbling run (module fixture) is made once
pytestmark = pytest.mark.xdist_group("tumbling")


def _smoothstep(u):
    u = np.clip(u, 0.0, 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5


@pytest.mark.parametrize("profile, closed_form", [
    (sr.Ramp([1, 2, 3], [-1, 0, 5], 0.5, 2.0),
     lambda t: np.array([1, 2, 3]) + np.clip((t - 0.5) / 1.5, 0, 1)[:, None]
     * np.array([-2, -2, 2])),
    (sr.Step([1, -2, 3], 1.0, before=[0.5, 0, 0]),
     lambda t: np.where((t >= 1.0)[:, None], [1, -2, 3], [0.5, 0, 0])),
    (sr.Pulse([4, 0, -1], 0.5, 2.0),
     lambda t: ((t >= 0.5) & (t < 2.0))[:, None] * np.array([4, 0, -1])),
    (sr.Pulse([4, 0, -1], 0.5, 2.0, t_rise=0.3),
     lambda t: (_smoothstep((t - 0.5) / 0.3) - _smoothstep((t - 2.0) / 0.3))[:, None]
     * np.array([4, 0, -1])),
    (sr.Step([2, 2, 2], 1.0, t_rise=0.5),
     lambda t: _smoothstep((t - 1.0) / 0.5)[:, None] * np.array([2, 2, 2])),
    (sr.Sine([1, 0.5, -2], 0.7, phase=0.3, offset=[0, 1, 0]),
     lambda t: np.array([0, 1, 0]) + np.sin(2 * np.pi * 0.7 * t + 0.3)[:, None]
     * np.array([1, 0.5, -2])),
])
def test_profiles_match_their_closed_forms(profile, closed_form):
    np.testing.assert_allclose(profile.values(T), closed_form(T), rtol=0, atol=1e-12)
    again = profile_from_table(profile.to_dict(), "round-trip")
    np.testing.assert_array_equal(again.values(T), profile.values(T))


def test_pulse_with_rise_time_keeps_its_impulse():
    sharp, smooth = sr.Pulse([1, 2, 3], 0.5, 2.0), sr.Pulse([1, 2, 3], 0.5, 2.0, t_rise=0.4)
    t = np.linspace(0.0, 3.0, 30001)
    for p in (sharp, smooth):
        y = p.values(t)
        impulse = 0.5 * ((y[1:] + y[:-1]) * np.diff(t)[:, None]).sum(axis=0)  # trapezoid
        np.testing.assert_allclose(impulse, 1.5 * np.array([1, 2, 3]), rtol=2e-4)


def _csv(tmp_path, text, name="table.csv"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip())
    return path


def test_csv_table_interpolates_linearly(tmp_path):
    path = _csv(tmp_path, """
        # thruster force [N]
        t,x,y,z
        0.0, 0.0, 1.0, -1.0
        0.5, 2.0, 1.0, 0.0

        2.0, 2.0, -3.0, 0.5
    """)
    table = sr.Table.from_csv(path)
    t = np.linspace(0.0, 2.0, 41)
    want = np.column_stack([np.interp(t, [0, 0.5, 2.0], col)
                            for col in ([0, 2, 2], [1, 1, -3], [-1, 0, 0.5])])
    np.testing.assert_allclose(table.values(t), want, rtol=0, atol=1e-15)
    with pytest.raises(sr.ScenarioError, match=r"table.csv' covers t = 0 \.\. 2 s; asked at "
                                               r"t = 2\.1 s"):
        table(2.1)


@pytest.mark.parametrize("text, message", [
    ("time,x,y,z\n0,1,2,3\n1,1,2,3\n", r"line 1: header time,x,y,z; expected t,x,y,z"),
    ("t,x,y,z\n0,1,2,3\n1,1,2,3\n0.5,1,2,3\n",
     r"line 4, column 't': time 0\.5 s is not after 1 s \(times must increase\)"),
    ("t,x,y,z\n0,1,2,3\n1,1,abc,3\n", r"line 3, column 'y': 'abc' is not a finite number"),
    ("t,x,y,z\n0,1,2,3\n1,1,2,nan\n", r"line 3, column 'z': 'nan' is not a finite number"),
    ("t,x,y,z\n0,1,2,3\n1,1,2\n", r"line 3: 3 cells; expected 4"),
    ("t,x,y,z\n0,1,2,3\n", r"needs at least 2 rows"),
    ("", r"empty; expected the header t,x,y,z"),
])
def test_csv_table_errors(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(sr.ScenarioError, match=message) as info:
        sr.Table.from_csv(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def _scenario_file(tmp_path, force: str, extra: str = "") -> str:
    path = tmp_path / "loads.toml"
    path.write_text(textwrap.dedent(f"""
        robot = "paper_dual_arm"
        duration = 1.0
        dt = 0.01
        [[tasks]]
        frame = "arm1_ee"
        trajectory = {{ type = "hold", position = [1.3, 0.7, 0.0] }}
        [[tasks]]
        frame = "arm2_ee"
        trajectory = {{ type = "hold", position = [1.2, -0.4, 0.0] }}
        [[loads]]
        frame = "satellite"
        force = {force}
        {extra}
    """))
    return str(path)


@pytest.mark.parametrize("force, extra, message", [
    ('{ type = "table", file = "missing.csv" }', "",
     r"loads\[0\]\.force\.file: load table '.*missing\.csv' not found"),
    ('{ type = "table", file = "short.csv" }', "",
     r"loads\[0\]\.force\.file: table '.*short\.csv' covers t = 0 \.\. 0\.5 s; "
     r"the scenario needs 0 \.\. 1 s"),
    ('{ type = "table", file = "bad.csv" }', "",
     r"bad\.csv: line 3, column 'x': '1\.0\.0' is not a finite number"),
    ('{ type = "wobble", value = [1, 2, 3] }', "",
     r"loads\[0\]\.force\.type: unknown profile type 'wobble'; valid: constant, ramp, step"),
    ('{ type = "ramp", start = [0, 0, 0], end = [1, 0, 0], t_start = 0.5 }', "",
     r"loads\[0\]\.force\.t_end: missing"),
    ('{ type = "sine", amplitude = [1, 0, 0], frequency = 1.0, period = 2 }', "",
     r"loads\[0\]\.force\.period: unknown key for a sine profile"),
    ('{ type = "pulse", value = [1, 0], t_start = 0.1, t_end = 0.2 }', "",
     r"loads\[0\]\.force\.value: expected 3 numbers"),
    ('{ type = "ramp", start = [0, 0, 0], end = [1, 0, 0], t_start = 0.5, t_end = 0.2 }', "",
     r"loads\[0\]\.force: ramp: t_end = 0\.2 s must be after t_start = 0\.5 s"),
    ("[1, 0, 0]", 'expressed_in = "local"',
     r"loads\[0\]\.expressed_in: unknown 'local'; valid: world, body"),
])
def test_load_profile_errors_in_scenario_files(tmp_path, force, extra, message):
    (tmp_path / "short.csv").write_text("t,x,y,z\n0,1,2,3\n0.5,1,2,3\n")
    (tmp_path / "bad.csv").write_text("t,x,y,z\n0,1,2,3\n1.0,1.0.0,2,3\n")
    path = _scenario_file(tmp_path, force, extra)
    with pytest.raises(sr.ScenarioError, match=message) as info:
        load_scenario(path)
    assert str(info.value).startswith(path) and "\n" not in str(info.value)


def test_load_profiles_round_trip_through_scenario_tables(tmp_path):
    (tmp_path / "thrust.csv").write_text("t,x,y,z\n0,0,0,0\n0.4,0.2,0,0\n1.0,0.1,-0.1,0.05\n")
    path = tmp_path / "loads.toml"
    path.write_text(textwrap.dedent("""
        robot = "paper_dual_arm"
        duration = 1.0
        dt = 0.01
        [[tasks]]
        frame = "arm1_ee"
        trajectory = { type = "hold", position = [1.3, 0.7, 0.0] }
        [[tasks]]
        frame = "arm2_ee"
        trajectory = { type = "hold", position = [1.2, -0.4, 0.0] }
        [[loads]]
        frame = "satellite"
        point = "com"
        force = { type = "table", file = "thrust.csv" }
        moment = { type = "sine", amplitude = [0, 0, 0.02], frequency = 0.5 }
        [[loads]]
        frame = "arm1_ee"
        expressed_in = "body"
        force = { type = "pulse", value = [0.1, 0, 0], t_start = 0.2, t_end = 0.6, t_rise = 0.05 }
        moment = { type = "constant", value = [0.0, 0.0, 0.01] }
        [[loads]]
        frame = "arm2_ee"
        force = { type = "ramp", start = [0, 0, 0], end = [0, 0.1, 0], t_start = 0.0, t_end = 1.0 }
        moment = { type = "step", value = [0, 0, -0.01], t_start = 0.5, t_rise = 0.05 }
    """))
    scenario = load_scenario(path)
    assert scenario.loads[1].expressed_in == "body"
    np.testing.assert_array_equal(scenario.loads[1].moment, [0.0, 0.0, 0.01])  # plain vector
    table = scenario.to_dict()
    assert table["loads"][0]["force"] == {"type": "table", "file": str(tmp_path / "thrust.csv")}
    again = scenario_from_dict(table, source="round-trip")
    assert again.to_dict() == table
    t = np.linspace(0.0, 1.0, 51)
    for a, b in zip(scenario.loads, again.loads):
        assert a.expressed_in == b.expressed_in
        for key in ("force", "moment"):
            np.testing.assert_array_equal([getattr(a, f"{key}_at")(x) for x in t],
                                          [getattr(b, f"{key}_at")(x) for x in t])
    result = sr.run(scenario)
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-5
    # its tolerance is met at the first try (before the knots inside the plan's steps the
    # torque splines missed it by 1.05x, and by 1.24x after refining max_step to 0.01 s)
    accuracy = result.meta["accuracy"]
    assert accuracy["status"] == "met" and accuracy.get("refined_from") is None
    assert accuracy["replay_error"] < 0.1 * accuracy["tolerance"]  # measured 8.3e-11 m


# -- body-frame loads ------------------------------------------------------------------------
BODY_SPECS = [  # frame, force, moment, point, expressed_in
    ("arm6_ee", sr.Sine([0.2, -0.1, 0.3], 0.8, phase=0.4), (0.01, -0.02, 0.015), (0.03, 0.0, 0.01),
     "body"),
    ("satellite", (0.1, 0.2, -0.15), sr.Ramp([0, 0, 0], [0.05, -0.02, 0.03], 0.2, 1.2), "com",
     "body"),
    ("arm3_link2", (-0.2, 0.05, 0.1), (0.0, 0.01, 0.0), (0.1, 0.02, 0.0), "world"),
]


def _loads(specs):
    return [sr.Load(frame, force=f, moment=m, point=p, expressed_in=e, name=f"load{k}")
            for k, (frame, f, m, p, e) in enumerate(specs)]


def _vec(profile, t):
    return np.asarray(profile(t) if callable(profile) else profile, dtype=float)


def wrench_by_hand(model: pin.Model, q: np.ndarray, t: float, specs,
                   data: pin.Data | None = None) -> tuple[np.ndarray, list]:
    """Σ [F; M + p × F] about the origin, with body-frame vectors rotated by the frame's
    current rotation; also the equivalent world-frame loads at this instant.

    ``data``: a Data of ``model`` to reuse (its placements are all recomputed here)."""
    data = model.createData() if data is None else data
    pin.framesForwardKinematics(model, data, q)
    w, world = np.zeros(6), []
    for frame, force, moment, point, expressed in specs:
        fid = model.getFrameId(frame)
        f, m = _vec(force, t), _vec(moment, t)
        if expressed == "body":
            rot = data.oMf[fid].rotation
            f, m = rot @ f, rot @ m
        if isinstance(point, str):
            jid = model.frames[fid].parentJoint
            p = data.oMi[jid].act(model.inertias[jid].lever)
        else:
            p = data.oMf[fid].act(np.asarray(point, dtype=float))
        w += np.concatenate([f, m + cross3(p, f)])
        world.append(sr.Load(frame, force=f, moment=m, point=point))
    return w, world


def test_body_frame_load_equals_the_world_load_rotated_by_hand():
    robot = build_3d_robot()
    model = robot.model
    body = sr.LoadSet(robot, _loads(BODY_SPECS))
    for _ in range(4):
        q = robot.configuration(RNG.normal(size=3), pin.exp3(RNG.normal(size=3)),
                                RNG.uniform(-2, 2, robot.nj))
        v, a = RNG.normal(size=robot.nv), RNG.normal(size=robot.nv)
        t = float(RNG.uniform(0, 2))
        w_hand, world = wrench_by_hand(model, q, t, BODY_SPECS)
        data = robot.data
        pin.forwardKinematics(model, data, q)
        np.testing.assert_allclose(body.wrench_origin(data, t), w_hand, rtol=0, atol=1e-13)
        tau_body = pin.rnea(model, data, q, v, a, body.f_ext(data, t)).copy()
        world_set = sr.LoadSet(robot, world)
        pin.forwardKinematics(model, data, q)
        tau_world = pin.rnea(model, data, q, v, a, world_set.f_ext(data, t))
        np.testing.assert_allclose(tau_body, tau_world, rtol=0, atol=1e-12)
        # the body-frame loads do turn: their unrotated sum is another force
        unrotated = sum(_vec(f, t) for _, f, _, _, _ in BODY_SPECS)
        assert np.linalg.norm(w_hand[:3] - unrotated) > 0.05


# -- tumbling start with time-varying loads --------------------------------------------------
DT = 0.01
DURATION = 2.0
H0 = np.array([0.3, -0.2, 0.1, 0.6, -0.4, 0.8])  # tumbling: ~0.1 rad/s of the satellite


def _tumbling_scenario(robot: sr.Robot, tmp_csv, extra_specs=()):
    q0 = q3d_start(robot)
    pin.framesForwardKinematics(robot.model, robot.data, q0)
    m6 = robot.data.oMf[robot.model.getFrameId("arm6_ee")].copy()
    m3 = robot.data.oMf[robot.model.getFrameId("arm3_ee")].copy()
    spline = sr.Spline([0.0, 1.0, 2.0],
                       [m6.translation, m6.translation + [0.04, 0.05, -0.03],
                        m6.translation + [0.07, 0.02, 0.02]],
                       [m6.rotation, m6.rotation @ pin.exp3(np.array([0.2, -0.1, 0.15])),
                        m6.rotation @ pin.exp3(np.array([0.1, 0.25, -0.1]))])
    tasks = [sr.EndEffectorTask("arm6_ee", spline, axes="pose"),
             sr.EndEffectorTask("arm3_ee", sr.Hold(m3.translation), axes="position")]
    table = sr.Table.from_csv(tmp_csv)
    specs = list(BODY_SPECS) + [("satellite", table, (0.0, 0.0, 0.0), (0.2, -0.3, 0.25),
                                 "world")] + list(extra_specs)
    scenario = sr.Scenario("tumbling", "(in code)", tasks, _loads(specs), duration=DURATION,
                           dt=DT, initial=sr.InitialState(
                               base_position=(0.1, -0.05, 0.02), base_rpy=(0.05, -0.08, 0.12),
                               momentum=H0.tolist(), joints=Q3D_JOINTS.tolist()))
    return scenario, tasks, specs


@pytest.fixture(scope="module")
def tumbling(tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "thrust.csv"
    # knots on even grid points (the Simpson panels' ends): the quadrature stays exact-order
    path.write_text("t,x,y,z\n0,0.1,0,0\n0.6,0.3,-0.2,0.1\n1.4,-0.1,0.2,0.3\n2.0,0,0,0.2\n")
    robot = build_3d_robot()
    scenario, tasks, specs = _tumbling_scenario(robot, path)
    return robot, tasks, specs, sr.run(scenario, robot=robot)


def test_tumbling_start_momentum_is_h0_plus_integral_of_the_wrench(tumbling):
    robot, _, specs, result = tumbling
    a = result.arrays
    t, model = a["t"], robot.model
    # the satellite really tumbles: its rotation changes by > 0.1 rad over the run
    r0 = pin.Quaternion(a["q"][0, 6], *a["q"][0, 3:6]).toRotationMatrix()
    r1 = pin.Quaternion(a["q"][-1, 6], *a["q"][-1, 3:6]).toRotationMatrix()
    assert np.linalg.norm(pin.log3(r0.T @ r1)) > 0.1
    np.testing.assert_allclose(a["momentum"][0], H0, atol=1e-15)
    # the wrench of the result, recomputed by hand (body loads rotated by the frame history)
    scratch = model.createData()  # one Data for the per-sample loops (fully recomputed)
    w_hand = np.array([wrench_by_hand(model, q, tk, specs, scratch)[0]
                       for q, tk in zip(a["q"], t)])
    np.testing.assert_allclose(a["wrench"], w_hand, rtol=0, atol=1e-12)
    # compared at the even samples: the ramp's and the table's kinks sit on even samples,
    # the ends of Simpson panels (the odd samples' last quadratic panel straddles a kink)
    h_expected = H0 + cumulative_simpson(w_hand, DT)
    even = slice(0, None, 2)
    scale = np.abs(h_expected).max()
    assert np.abs(h_expected[-1] - H0).max() > 0.2  # the loads matter
    err_state = np.abs(a["momentum"] - h_expected)[even].max() / scale
    h_motion = np.array([momentum(model, robot.data, q, v) for q, v in zip(a["q"], a["v"])])
    err_motion = np.abs(h_motion - h_expected)[even].max() / scale
    h_sim = np.array([momentum(model, robot.data, q, v)
                      for q, v in zip(a["q_simulated"], a["v_simulated"])])
    w_sim = np.array([wrench_by_hand(model, q, tk, specs, scratch)[0]
                      for q, tk in zip(a["q_simulated"], t)])
    err_sim = np.abs(h_sim - H0 - cumulative_simpson(w_sim, DT))[even].max() / scale
    print(f"tumbling: momentum rel. err state {err_state:.3g}, A_O v {err_motion:.3g}, "
          f"replay {err_sim:.3g}")
    assert err_state < 1e-7 and err_motion < 1e-7 and err_sim < 1e-7


def test_tumbling_start_replay_tracks(tumbling):
    robot, tasks, _, result = tumbling
    a = result.arrays
    data = robot.model.createData()
    refs = [task.trajectory.sample(a["t"]) for task in tasks]
    pos_err, rot_err = 0.0, 0.0
    for k, q in enumerate(a["q_simulated"]):
        pin.framesForwardKinematics(robot.model, data, q)
        for task, ref in zip(tasks, refs):
            pose = data.oMf[robot.model.getFrameId(task.frame)]
            pos_err = max(pos_err, float(np.linalg.norm(pose.translation - ref.position[k])))
            if ref.rotation is not None:
                rot_err = max(rot_err, float(np.linalg.norm(
                    pin.log3(ref.rotation[k].T @ pose.rotation))))
    residual = np.abs(a["base_residual"]).max()
    print(f"tumbling replay: position {pos_err:.3g} m, orientation {rot_err:.3g} rad, "
          f"base residual {residual:.3g}")
    assert pos_err < 1e-4 and rot_err < 1e-4 and residual < 1e-4


# -- step loads at a coarse dt ---------------------------------------------------------------
def _ramped_steps() -> list:
    return [("satellite", sr.Pulse([2.0, -1.0, 1.5], 0.505, 1.105, t_rise=0.05),
             (0.0, 0.0, 0.0), "com", "world"),
            ("arm6_ee", sr.Step([0.3, 0.2, -0.1], 0.713, t_rise=0.05), (0.0, 0.0, 0.0),
             (0.0, 0.0, 0.0), "body")]


def test_torque_splines_follow_a_fine_plan_between_the_nodes(tmp_path):
    """The planned torques between the nodes, against a plan of 1 ms steps (a second route).

    A ramped step on the hand (t_rise 0.05 s from t = 0.713 s): the torque's slope changes
    from −1.9 to −2.8 N·m/s within 5 ms, with the plan's nodes 1.8 ms apart. A spline
    through the nodes alone missed the fine plan's torques by 2.4e-6 N·m (and its replay
    the tolerance 2e-8 m by 2.75x, refinement or not); with every step's midpoint a knot
    1.6e-7 N·m; with the pieces that still miss halved, 5.8e-9 N·m (28 knots more; halving
    those again changes nothing). The fine plan's nodes, 1 ms apart, fall between the
    plan's (the same miss, 5.81e-9 N·m, as against 0.5 ms steps, for 60 % of the CPU).
    (These figures on the 2 s motion. Run here: its first 1.2 s, which hold every ramp of
    the loads and 45 ms after the last; the largest miss is on the hand's ramp either way:
    7.5e-9 N·m at t = 0.717 s, 20 knots from halving, for 60 % of the CPU of the 2 s.)
    """
    from spacerobot.runs.pipeline import prepare, torques

    path = tmp_path / "thrust.csv"
    path.write_text("t,x,y,z\n0,0,0,0\n2,0,0,0\n")
    robot = build_3d_robot()
    scenario, _, _ = _tumbling_scenario(robot, path, _ramped_steps())
    scenario.dt = 0.02
    scenario.duration = 1.2  # [s] the ramps end at 1.155 s
    splines, plans = [], []
    for max_step in (None, 1e-3):
        setup = prepare(scenario if max_step is None
                        else replace(scenario, max_step=max_step), robot=robot)
        plan = setup.planner.plan(setup.q0, scenario.initial.momentum, scenario.duration,
                                  scenario.dt, tol=setup.plan_tol,
                                  max_step=setup.scenario.internal_max_step, dense=False)
        plans.append(plan)
        splines.append(torques(robot, setup.loads, plan, setup.replay_tol)[2])
    fine = plans[1].nodes
    starts = fine.step  # (at a breakpoint, the value after it)
    fine_tau = splines[1].node_values[1][:len(fine.t)]  # (the nodes' torques come first)
    miss = np.abs(splines[0](fine.t_eval[starts]) - fine_tau[starts]).max()
    print(f"torque spline miss against the 1 ms plan: {miss:.3g} N·m "
          f"({plans[0].midpoints.halved} knots from halving)")
    assert plans[0].midpoints.halved > 0
    assert miss < 2e-8
@pytest.mark.parametrize("t_rise, fixed, limit",
                         [(0.0, True, None), (0.0, False, 1e-6), (0.05, False, 1e-6)])
def test_step_loads_at_coarse_dt(tmp_path, t_rise, fixed, limit):
    """A pulse on the satellite and a body-frame step on the 6-DOF hand, dt = 20 and 10 ms.

    The plan itself is fine either way (its drift check passes; the momentum of its motion
    is its integrated state). With fixed steps (``fixed_step = true``) and true jumps the
    replay misses by millimetres: a step straddles the edge (the torques jump with the
    hand's load, the momentum quadrature of that step is first order), so the error halves
    with dt (6.3 mm at 20 ms, 3.0 mm at 10 ms). The error-controlled integration puts a node
    at every edge (the profiles report their breakpoints): a few nanometres at any output
    dt, jumps or not.
    """
    path = tmp_path / "thrust.csv"
    path.write_text("t,x,y,z\n0,0,0,0\n2,0,0,0\n")
    errors = {}
    for dt in (0.02, 0.01):
        robot = build_3d_robot()
        steps = [("satellite", sr.Pulse([2.0, -1.0, 1.5], 0.505, 1.105, t_rise=t_rise),
                  (0.0, 0.0, 0.0), "com", "world"),
                 ("arm6_ee", sr.Step([0.3, 0.2, -0.1], 0.713, t_rise=t_rise), (0.0, 0.0, 0.0),
                  (0.0, 0.0, 0.0), "body")]
        scenario, _, _ = _tumbling_scenario(robot, path, steps)
        scenario.dt = dt
        if fixed:
            scenario.tolerance = None
        result = sr.run(scenario, robot=robot)  # no SingularityError from the drift check
        a = result.arrays
        h_motion = np.array([momentum(robot.model, robot.data, q, v)
                             for q, v in zip(a["q"], a["v"])])
        assert np.abs(h_motion - a["momentum"]).max() < 1e-9
        errors[dt] = np.linalg.norm(a["ee_simulated"] - a["ee_desired"], axis=2).max()
        if not fixed:  # met at the first try: the torque splines hold between the nodes
            accuracy = result.meta["accuracy"]
            assert accuracy["status"] == "met" and accuracy.get("refined_from") is None
    print(f"step loads, t_rise = {t_rise}, fixed steps {fixed}: replay error {errors} m")
    if limit is None:
        assert 1e-3 < errors[0.01] < 1e-2
        assert 1.6 < errors[0.02] / errors[0.01] < 2.4  # first order in dt
    else:
        assert max(errors.values()) < limit
