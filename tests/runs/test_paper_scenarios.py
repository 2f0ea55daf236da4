"""The paper's three situations (Section 4): tracking, torques, momentum, consistency.

Each built-in scenario runs at dt = 1 ms in both momentum modes (once per test session).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import cross3

import spacerobot as sr
from spacerobot.inputs.scenario import load_scenario
from spacerobot.planning.planner import Planner

SCENARIOS = ("paper-1", "paper-2", "paper-3")
MODES = ("considered", "ignored")

# one process for this module and the tests that share its runs (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("paper-1ms")


@pytest.fixture(scope="module")
def results(paper_runs_1ms):
    """``results[name, mode]``: ``sr.run(name, mode, dt=1e-3)``, one robot per scenario.

    Shared with ``integrate/test_stepping.py`` (its adaptive runs are the considered ones).
    """
    return paper_runs_1ms


@pytest.mark.parametrize("name", SCENARIOS)
def test_considered_replay_tracks_to_0_01_mm(results, name):
    res = results[name, "considered"]
    assert res.t[-1] == pytest.approx(5.0) and res.t[1] - res.t[0] == pytest.approx(1e-3)
    err = np.abs(res.ee_simulated - res.ee_desired)[..., :2]  # x, y of both arms
    assert err.max() < 1e-5, f"max replay error {err.max() * 1e3:.3g} mm"


@pytest.mark.parametrize("name", SCENARIOS)
def test_ignored_momentum_misses_by_more_than_10_mm(results, name):
    res = results[name, "ignored"]
    err = np.abs(res.ee_simulated - res.ee_desired)[..., :2].max(axis=(0, 2))
    assert err.max() > 10e-3, f"errors per arm {err * 1e3} mm"


@pytest.mark.parametrize("name", SCENARIOS)
@pytest.mark.parametrize("mode", MODES)
def test_plan_itself_follows_the_reference(results, name, mode):
    res = results[name, mode]
    assert np.abs(res.ee_planned - res.ee_desired)[..., :2].max() < 1e-8


def test_situation_1_end_torques(results):
    # Case 1 (ignored): no momentum, the end state is at rest and loads act on the
    # satellite only -> zero joint torques at the end. Case 2: nonzero.
    ignored = results["paper-1", "ignored"].tau[-1]
    considered = results["paper-1", "considered"].tau[-1]
    assert np.abs(ignored).max() < 1e-9
    assert np.abs(considered).max() > 1e-3


@pytest.mark.parametrize("name", ("paper-2", "paper-3"))
def test_situations_2_3_end_torques_nonzero_in_both_cases(results, name):
    for mode in MODES:
        assert np.abs(results[name, mode].tau[-1]).max() > 1e-2


def _wrench_about_origin(robot, scenario, q, t):
    """Independent evaluation of the loads' wrench about the world origin."""
    model, data = robot.model, robot.data
    pin.framesForwardKinematics(model, data, q)
    total = np.zeros(6)
    for load in scenario.loads:
        frame = model.frames[model.getFrameId(load.frame)]
        if isinstance(load.point, str):
            p = data.oMi[frame.parentJoint].act(model.inertias[frame.parentJoint].lever)
        else:
            p = data.oMf[model.getFrameId(load.frame)].act(np.asarray(load.point))
        f, m = load.force_at(t), load.moment_at(t)
        total += np.concatenate([f, m + cross3(p, f)])
    return total


@pytest.mark.parametrize("name", SCENARIOS)
def test_momentum_history_equals_h0_plus_integral_of_wrench(results, name):
    res = results[name, "considered"]
    scenario = load_scenario(name)
    robot = sr.load_robot("paper_dual_arm")
    model, data = robot.model, robot.data
    h_plan = np.array([pin.computeCentroidalMap(model, data, q) @ v for q, v in zip(res.q, res.v)])
    # centroidal momentum -> about the world origin: L_O = L_G + c x P
    coms = np.array([pin.centerOfMass(model, data, q) for q in res.q])
    h_plan[:, 3:] += np.cross(coms, h_plan[:, :3])
    w = np.array([_wrench_about_origin(robot, scenario, q, t) for q, t in zip(res.q, res.t)])
    dt = res.t[1] - res.t[0]
    # cumulative Simpson on pairs of steps, trapezoid-corrected odd samples
    integral = np.zeros_like(w)
    integral[1:] = np.cumsum(0.5 * dt * (w[1:] + w[:-1]), axis=0)
    simpson = np.zeros_like(w)
    simpson[2::2] = np.cumsum(dt / 3 * (w[0:-2:2] + 4 * w[1:-1:2] + w[2::2]), axis=0)
    integral[2::2] = simpson[2::2]
    expected = np.asarray(scenario.initial.momentum) + integral
    scale = np.abs(expected).max()
    assert scale > 1.0  # the loads do change the momentum
    assert np.abs(h_plan - expected).max() < 1e-8 * scale
    assert np.allclose(res.momentum, h_plan, rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("name", SCENARIOS)
def test_base_residual_vanishes_when_momentum_considered(results, name):
    assert np.abs(results[name, "considered"].base_residual).max() < 1e-4
    # ...and is the missing external wrench when it is ignored
    assert np.abs(results[name, "ignored"].base_residual).max() > 0.05


@pytest.mark.parametrize("name", SCENARIOS)
def test_acceleration_is_time_derivative_of_velocity(results, name):
    res = results[name, "considered"]
    dt = res.t[1] - res.t[0]
    fd = (res.v[2:] - res.v[:-2]) / (2 * dt)
    scale = np.abs(res.a).max()
    assert np.abs(fd - res.a[1:-1]).max() < 1e-4 * scale


def test_velocity_profile_of_the_line():
    line = sr.Line([1.3, 0.7, 0.0], [1.3, 0.2, 0.0], 1.5, 2.0, 1.5)
    t = np.linspace(0.0, 5.0, 50001)
    ref = line.sample(t)
    speed = np.linalg.norm(ref.velocity, axis=1)
    # exactly 0.5 m, cruise speed 0.5 / 3.5 m/s, smoothstep ramps
    assert np.allclose(ref.position[-1], [1.3, 0.2, 0.0], atol=1e-15)
    path_length = float(np.sum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t)))  # trapezoid
    assert path_length == pytest.approx(0.5, abs=1e-9)
    assert speed[np.searchsorted(t, 2.5)] == pytest.approx(0.5 / 3.5, abs=1e-15)
    u = t[t < 1.5] / 1.5
    assert np.allclose(speed[t < 1.5], 0.5 / 3.5 * (10 * u**3 - 15 * u**4 + 6 * u**5), atol=1e-14)
    # velocity and acceleration are the derivatives of position and velocity
    dt = t[1] - t[0]
    assert np.abs(np.gradient(ref.position, dt, axis=0) - ref.velocity)[1:-1].max() < 1e-9
    assert np.abs(np.gradient(ref.velocity, dt, axis=0) - ref.acceleration)[1:-1].max() < 1e-7
    # zero acceleration at the phase boundaries (and jerk: acceleration flat there)
    for tb in (0.0, 1.5, 3.5, 5.0):
        assert np.abs(line.sample(np.array([tb])).acceleration).max() < 1e-12


def test_stacked_solve_reproduces_paper_eqs_32_33():
    """Joint rates from the paper's block elimination (eqs. 29-39) equal the planner's."""
    robot = sr.load_robot("paper_dual_arm")
    scenario = load_scenario("paper-3")
    planner = Planner(robot, scenario.tasks, sr.LoadSet(robot, scenario.loads))
    model, data = robot.model, robot.data
    rng = np.random.default_rng(7)
    rows = [0, 1]  # planar tasks: x, y
    for _ in range(10):
        joints = rng.uniform(-2.0, 2.0, 4)
        yaw = rng.uniform(-np.pi, np.pi)
        q = robot.configuration(rng.uniform(-1, 1, 3) * [1, 1, 0], pin.rpy.rpyToMatrix(0, 0, yaw),
                                joints)
        h = rng.normal(size=6)
        xdot = rng.normal(size=4)
        a_o, jac = planner.matrices(q)
        v = planner.solve(a_o, jac, h, xdot)
        # paper quantities, base velocity in world axes: [v_s; w_s] = blockdiag(R, R) v_b
        rot = data.oMi[1].rotation
        to_local = np.zeros((6, 6))
        to_local[:3, :3] = rot.T
        to_local[3:, 3:] = rot.T
        h2 = a_o[:, :6] @ to_local
        h31, h32 = a_o[:, 6:8], a_o[:, 8:10]
        r_s = data.oMi[1].translation
        js, jm = [], []
        for name, cols in (("arm1_ee", slice(6, 8)), ("arm2_ee", slice(8, 10))):
            r_ee = data.oMf[model.getFrameId(name)].translation
            j_s = np.eye(6)
            d = r_ee - r_s
            j_s[:3, 3:] = np.array([[0, d[2], -d[1]], [-d[2], 0, d[0]], [d[1], -d[0], 0]])  # r~^T
            js.append(j_s[rows])
            jm.append(pin.getFrameJacobian(model, data, model.getFrameId(name),
                                           pin.LOCAL_WORLD_ALIGNED)[rows, cols])
        h2inv = np.linalg.inv(h2)
        z1 = -js[1] @ h2inv @ h31
        z2 = jm[1] - js[1] @ h2inv @ h32
        z3 = np.linalg.inv(js[0] @ h2inv @ h32)
        z4 = jm[0] - js[0] @ h2inv @ h31
        z5 = js[0] @ h2inv @ h
        z6 = js[1] @ h2inv @ h
        x1, x2 = xdot[:2], xdot[2:]
        th1 = np.linalg.solve(z1 + z2 @ z3 @ z4, x2 + z2 @ z3 @ x1 - z6 - z2 @ z3 @ z5)
        th2 = z3 @ (z5 + z4 @ th1 - x1)
        base_world = h2inv @ (h - h31 @ th1 - h32 @ th2)  # eq. 29
        assert np.allclose(v[6:8], th1, atol=1e-9)
        assert np.allclose(v[8:10], th2, atol=1e-9)
        assert np.allclose(to_local @ base_world, v[:6], atol=1e-9)


def test_builtin_scenarios_carry_the_papers_loads():
    f_s, h_s = [1.0, 0.6, 0.0], [0.0, 0.0, 0.1]
    f_e1, h_e1 = [-0.15, 0.1, 0.0], [0.0, 0.0, 0.0]
    f_e2, h_e2 = [0.1, -0.2, 0.0], [0.0, 0.0, -0.3]
    expected = {
        "paper-1": [("satellite", f_s, h_s)],
        "paper-2": [("arm1_ee", f_e1, h_e1), ("arm2_ee", f_e2, h_e2)],
        "paper-3": [("satellite", f_s, h_s), ("arm1_ee", f_e1, h_e1), ("arm2_ee", f_e2, h_e2)],
    }
    for name, loads in expected.items():
        scenario = load_scenario(name)
        got = [(ld.frame, list(ld.force), list(ld.moment)) for ld in scenario.loads]
        assert got == loads
        assert scenario.duration == 5.0 and scenario.dt == 1e-3
        assert [t.frame for t in scenario.tasks] == ["arm1_ee", "arm2_ee"]


@pytest.mark.parametrize("phases", [(1.5, 2.0, 1.5), (0.0, 5.0, 0.0), (0.0, 2.0, 1.0),
                                    (1.0, 0.0, 1.0), (1.0, 2.0, 0.0), (0.0, 0.0, 1.0)])
def test_speed_profile_same_one_time_or_many(phases):
    """The integrators sample references a few times at once (scalar path): same values."""
    from spacerobot.motion.trajectories import smoothstep_profile

    t = np.concatenate([np.linspace(-1.0, 6.0, 701), [0.0, phases[0], sum(phases[:2]),
                                                       sum(phases)]])
    many = np.array(smoothstep_profile(t, *phases))
    one = np.array([np.array(smoothstep_profile(t[i:i + 1], *phases))[:, 0]
                    for i in range(len(t))]).T
    # the same formulas, evaluated in another order: equal to rounding
    np.testing.assert_allclose(one, many, rtol=1e-13, atol=1e-13)
