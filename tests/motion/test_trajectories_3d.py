"""3-D trajectories: the waypoint spline on R³ × SO(3), and user functions of time.

The spline is checked against its definition (through every waypoint, zero end
velocity/acceleration), its velocities and accelerations against central finite
differences of its own positions and rotations (``log(R(t+h) R(t−h)ᵀ) / 2h`` for ω), SO(3)
continuity on a dense grid, and a two-waypoint spline about one axis against the closed
form geodesic ``R0 exp(σ(t) θ u)`` with the quintic smoothstep ``σ``. Then both kinds
drive the 3-D robot of ``conftest.py`` through :func:`spacerobot.run` (coarse dt) and the
replay is checked by our own forward kinematics.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pinocchio as pin
import pytest
from conftest import Q3D_JOINTS, build_3d_robot, q3d_start

import spacerobot as sr
from spacerobot.inputs.scenario import load_scenario, scenario_from_dict

RNG = np.random.default_rng(20261213)


def _random_spline(n: int = 5) -> sr.Spline:
    times = np.cumsum(RNG.uniform(0.4, 1.0, n)) - 0.2
    positions = RNG.normal(size=(n, 3))
    rots = [pin.exp3(RNG.normal(size=3))]
    for _ in range(n - 1):  # turns of up to ~2 rad between waypoints
        step = RNG.normal(size=3)
        rots.append(rots[-1] @ pin.exp3(step / np.linalg.norm(step) * RNG.uniform(0.3, 2.0)))
    return sr.Spline(times, positions, rots)


def test_spline_passes_through_every_waypoint_and_rests_at_the_ends():
    spline = _random_spline()
    ref = spline.sample(spline.times)
    np.testing.assert_allclose(ref.position, spline.positions, rtol=0, atol=1e-12)
    for rot, want in zip(ref.rotation, spline.rotations):
        assert np.linalg.norm(pin.log3(want.T @ rot)) < 1e-12
    for k in (0, -1):  # zero velocity and acceleration at both ends, held outside
        for arr in (ref.velocity, ref.acceleration, ref.angular_velocity,
                    ref.angular_acceleration):
            assert np.abs(arr[k]).max() < 1e-9
    outside = spline.sample(np.array([0.0, spline.times[-1] + 1.0]))
    np.testing.assert_allclose(outside.position, spline.positions[[0, -1]], atol=1e-12)
    assert np.abs(outside.twist()).max() == 0.0
    # the path really moves between the waypoints (not a stepwise hold)
    mid = spline.sample(0.5 * (spline.times[1:] + spline.times[:-1]))
    assert np.linalg.norm(mid.velocity, axis=1).min() > 0.1


def test_spline_velocity_and_acceleration_match_finite_differences():
    spline = _random_spline()
    t = np.linspace(spline.times[0] + 1e-3, spline.times[-1] - 1e-3, 57)
    h = 1e-5
    ref, plus, minus = spline.sample(t), spline.sample(t + h), spline.sample(t - h)
    fd_v = (plus.position - minus.position) / (2 * h)
    fd_a = (plus.velocity - minus.velocity) / (2 * h)
    fd_w = np.array([pin.log3(p @ m.T) for p, m in zip(plus.rotation, minus.rotation)]) / (2 * h)
    fd_dw = (plus.angular_velocity - minus.angular_velocity) / (2 * h)
    for fd, exact in ((fd_v, ref.velocity), (fd_a, ref.acceleration),
                      (fd_w, ref.angular_velocity), (fd_dw, ref.angular_acceleration)):
        scale = np.abs(exact).max()
        assert scale > 0.5
        assert np.abs(fd - exact).max() < 1e-7 * scale
    # angular acceleration is also d/dt of ω by a second route: Ṙ = [ω]× R
    rdot = (plus.rotation - minus.rotation) / (2 * h)
    omega_hat = rdot @ np.transpose(ref.rotation, (0, 2, 1))
    np.testing.assert_allclose(omega_hat[:, 2, 1], ref.angular_velocity[:, 0], atol=1e-6)


def test_spline_rotation_is_continuous_on_so3():
    spline = _random_spline()
    t = np.linspace(0.0, spline.times[-1] + 0.3, 20001)
    ref = spline.sample(t)
    dt = t[1] - t[0]
    gram = np.einsum("nji,njk->nik", ref.rotation, ref.rotation)
    assert np.abs(gram - np.eye(3)).max() < 1e-12
    assert np.all(np.linalg.det(ref.rotation) > 0)
    steps = np.array([np.linalg.norm(pin.log3(a.T @ b))
                      for a, b in zip(ref.rotation[:-1], ref.rotation[1:])])
    speed = np.linalg.norm(ref.angular_velocity, axis=1)
    # each step turns by |ω| dt (no jumps at the waypoints or anywhere else)
    assert steps.max() < 1.01 * speed.max() * dt + 1e-12
    np.testing.assert_allclose(steps, 0.5 * (speed[:-1] + speed[1:]) * dt,
                               rtol=0, atol=1e-3 * speed.max() * dt)


def test_two_waypoint_spline_about_one_axis_is_the_geodesic():
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    angle, t0, t1 = 2.5, 0.4, 2.4
    r0 = pin.rpy.rpyToMatrix(np.array([0.2, -0.4, 1.1]))
    r1 = r0 @ pin.exp3(angle * axis)
    p0, p1 = np.array([0.1, 0.2, 0.3]), np.array([-0.4, 0.6, 0.0])
    spline = sr.Spline([t0, t1], [p0, p1], [r0, r1])
    t = np.linspace(0.0, 3.0, 301)
    ref = spline.sample(t)
    u = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    sigma = 10 * u**3 - 15 * u**4 + 6 * u**5
    sigma_d = (30 * u**2 - 60 * u**3 + 30 * u**4) / (t1 - t0)
    sigma_dd = (60 * u - 180 * u**2 + 120 * u**3) / (t1 - t0) ** 2
    for k in range(len(t)):
        want = r0 @ pin.exp3(sigma[k] * angle * axis)
        assert np.linalg.norm(pin.log3(want.T @ ref.rotation[k])) < 1e-12
    world_axis = r0 @ axis
    np.testing.assert_allclose(ref.angular_velocity, np.outer(sigma_d * angle, world_axis),
                               atol=1e-12)
    np.testing.assert_allclose(ref.angular_acceleration,
                               np.outer(sigma_dd * angle, world_axis), atol=1e-10)
    np.testing.assert_allclose(ref.position, p0 + np.outer(sigma, p1 - p0), atol=1e-12)


def test_spline_input_errors():
    with pytest.raises(sr.ScenarioError, match=r"waypoints\[2\]\.t = 1 s is not after"):
        sr.Spline([0.0, 1.0, 1.0], np.zeros((3, 3)))
    with pytest.raises(sr.ScenarioError, match="at least 2"):
        sr.Spline([0.0], np.zeros((1, 3)))
    with pytest.raises(sr.ScenarioError, match=r"expected 2 positions"):
        sr.Spline([0.0, 1.0], np.zeros((3, 3)))
    with pytest.raises(sr.ScenarioError, match=r"waypoints\[0\] to waypoints\[1\] turn by 3\.14"):
        sr.Spline([0.0, 1.0], np.zeros((2, 3)), [np.eye(3), pin.exp3(np.array([0, 0, np.pi]))])
    with pytest.raises(sr.ScenarioError, match=r"waypoints\[1\].position: non-finite"):
        sr.Spline([0.0, 1.0], [[0, 0, 0], [0, np.nan, 0]])


# -- Python functions -------------------------------------------------------------------------
def _circle(center: np.ndarray, radius: float, period: float):
    def circle(t: float):
        w = 2 * np.pi / period
        c, s = np.cos(w * t), np.sin(w * t)
        # a circle in the x-z plane through center at t = 0, with exact derivatives
        return (center + radius * np.array([c - 1.0, 0.0, s]),
                radius * w * np.array([-s, 0.0, c]),
                -radius * w * w * np.array([c, 0.0, s]))
    return circle


def test_function_trajectory_checks_what_it_returns():
    good = sr.FunctionTrajectory(_circle(np.zeros(3), 0.1, 2.0))
    ref = good.sample(np.array([0.0, 0.5]))
    np.testing.assert_allclose(ref.position[1], [-0.1, 0.0, 0.1], atol=1e-15)
    task = sr.EndEffectorTask("arm3_ee", sr.FunctionTrajectory(lambda t: (np.zeros(2),) * 3),
                              axes="position")
    with pytest.raises(sr.ScenarioError,
                       match=r"task 'arm3_ee': trajectory function '<lambda>' at t = 0\.25 s: "
                             r"position: expected 3 finite numbers, got \[0\.0, 0\.0\]"):
        task.trajectory.sample(np.array([0.25]))
    bad_time = sr.FunctionTrajectory(
        lambda t: (np.zeros(3), np.zeros(3), np.array([0.0, np.nan if t > 1 else 0.0, 0.0])),
        name="late")
    with pytest.raises(sr.ScenarioError, match=r"'late' at t = 1\.5 s: acceleration"):
        bad_time.sample(np.array([0.5, 1.5]))
    with pytest.raises(sr.ScenarioError, match=r"expected a tuple of 6 values"):
        sr.FunctionTrajectory(lambda t: (np.zeros(3),) * 3, orientation=True).sample([0.0])
    with pytest.raises(sr.ScenarioError, match=r"rotation: expected a 3×3 rotation matrix"):
        sr.FunctionTrajectory(lambda t: (np.zeros(3),) * 3 + (2 * np.eye(3),) + (np.zeros(3),) * 2,
                              orientation=True).sample([0.0])
    with pytest.raises(sr.ScenarioError, match=r"at t = 0 s: raised ZeroDivisionError"):
        sr.FunctionTrajectory(lambda t: 1 / t).sample([0.0])
    with pytest.raises(sr.ScenarioError, match="orientation axes are tracked"):
        sr.EndEffectorTask("arm6_ee", good, axes="pose")


def _robot_and_start():
    robot = build_3d_robot()
    q0 = q3d_start(robot)
    pin.framesForwardKinematics(robot.model, robot.data, q0)
    poses = {name: robot.data.oMf[robot.model.getFrameId(name)].copy()
             for name in ("arm3_ee", "arm6_ee")}
    return robot, q0, poses


def _replay_errors(robot, result, tasks):
    """Replayed position [m] and orientation [rad] errors by our own FK, per task."""
    data = robot.model.createData()
    out = {}
    refs = {task.frame: task.trajectory.sample(result.t) for task in tasks}
    pos_err = {name: 0.0 for name in refs}
    rot_err = {name: 0.0 for name in refs}
    for k, q in enumerate(result.arrays["q_simulated"]):
        pin.framesForwardKinematics(robot.model, data, q)
        for name, ref in refs.items():
            pose = data.oMf[robot.model.getFrameId(name)]
            pos_err[name] = max(pos_err[name],
                                float(np.linalg.norm(pose.translation - ref.position[k])))
            if ref.rotation is not None:
                rot_err[name] = max(rot_err[name], float(np.linalg.norm(
                    pin.log3(ref.rotation[k].T @ pose.rotation))))
    out["position"], out["rotation"] = pos_err, rot_err
    return out


def test_spline_pose_and_function_position_are_tracked_by_the_replay():
    """arm6 follows a 3-waypoint pose spline, arm3 a circle given as a Python function."""
    robot, q0, poses = _robot_and_start()
    m6, m3 = poses["arm6_ee"], poses["arm3_ee"]
    r6 = [m6.rotation, m6.rotation @ pin.exp3(np.array([0.3, -0.2, 0.25])),
          m6.rotation @ pin.exp3(np.array([0.1, 0.35, -0.2]))]
    spline = sr.Spline([0.0, 1.0, 2.0],
                       [m6.translation, m6.translation + [0.05, 0.06, -0.04],
                        m6.translation + [0.09, 0.02, 0.03]], r6)
    circle = sr.FunctionTrajectory(_circle(m3.translation, 0.04, 2.0))
    # the circle starts with a velocity: the initial state follows from it and h0 = 0
    tasks = [sr.EndEffectorTask("arm6_ee", spline, axes="pose"),
             sr.EndEffectorTask("arm3_ee", circle, axes="position")]
    scenario = sr.Scenario("spline+function", "(in code)", tasks, duration=2.0, dt=0.01,
                           initial=sr.InitialState(base_position=(0.1, -0.05, 0.02),
                                                   base_rpy=(0.05, -0.08, 0.12),
                                                   joints=Q3D_JOINTS.tolist()))
    result = sr.run(scenario, robot=robot, outputs="summary")  # (what is read: the same bits)
    err = _replay_errors(robot, result, tasks)
    print("spline/function replay errors:", err)
    assert err["position"]["arm6_ee"] < 1e-4 and err["position"]["arm3_ee"] < 1e-4
    assert err["rotation"]["arm6_ee"] < 1e-4
    assert np.abs(result.base_residual).max() < 1e-4
    # the result's own orientation error column agrees
    assert np.nanmax(result.arrays["ee_orientation_error"][:, 0]) < 1e-4


def test_toml_spline_and_function_round_trip(tmp_path):
    (tmp_path / "my_traj.py").write_text(textwrap.dedent("""
        import numpy as np

        def wave(t):
            p = np.array([1.2, -0.4 + 0.01 * np.sin(t), 0.0])
            v = np.array([0.0, 0.01 * np.cos(t), 0.0])
            a = np.array([0.0, -0.01 * np.sin(t), 0.0])
            return p, v, a
    """))
    path = tmp_path / "s.toml"
    path.write_text(textwrap.dedent("""
        robot = "paper_dual_arm"
        duration = 2.0
        dt = 0.01
        [[tasks]]
        frame = "arm1_ee"
        [tasks.trajectory]
        type = "spline"
        waypoints = [
          { t = 0.0, position = [1.3, 0.7, 0.0], rpy = [0.0, 0.0, 0.4] },
          { t = 1.0, position = [1.3, 0.5, 0.0], quaternion = [0.0, 0.0, 0.0, 1.0] },
          { t = 2.0, position = [1.2, 0.3, 0.0], rpy = [0.0, 0.0, -0.3] },
        ]
        [[tasks]]
        frame = "arm2_ee"
        [tasks.trajectory]
        type = "function"
        file = "my_traj.py"
        function = "wave"
    """))
    scenario = load_scenario(path)
    spline, func = scenario.tasks[0].trajectory, scenario.tasks[1].trajectory
    assert isinstance(spline, sr.Spline) and isinstance(func, sr.FunctionTrajectory)
    table = scenario.to_dict()
    assert table["tasks"][1]["trajectory"]["file"] == str(tmp_path / "my_traj.py")
    again = scenario_from_dict(table, source="round-trip")
    assert again.to_dict() == table
    t = np.linspace(0.0, 2.0, 41)
    for a, b in zip(scenario.tasks, again.tasks):
        ra, rb = a.trajectory.sample(t), b.trajectory.sample(t)
        np.testing.assert_allclose(ra.position, rb.position, rtol=0, atol=1e-14)
        np.testing.assert_allclose(ra.twist(), rb.twist(), rtol=0, atol=1e-12)
    # the quaternion waypoint is the identity rotation
    assert np.linalg.norm(pin.log3(spline.sample(np.array([1.0])).rotation[0])) < 1e-12
    result = sr.run(scenario, outputs="summary")
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-5


@pytest.mark.parametrize("trajectory, message", [
    ('type = "spline"\nwaypoints = [{ t = 0.0, position = [1.3, 0.7, 0.0] }]',
     r"tasks\[0\]\.trajectory\.waypoints: expected a list of at least 2"),
    ('type = "spline"\nwaypoints = [{ t = 0.0, position = [1.3, 0.7, 0.0], rpy = [0, 0, 0] },'
     ' { t = 1.0, position = [1.3, 0.5, 0.0] }]',
     r"tasks\[0\]\.trajectory\.waypoints\[1\]: give an orientation"),
    ('type = "spline"\nwaypoints = [{ t = 0.0, position = [1.3, 0.7, 0.0], tt = 1 },'
     ' { t = 1.0, position = [1.3, 0.5, 0.0] }]',
     r"waypoints\[0\]\.tt: unknown key; valid keys: position, quaternion, rpy, t"),
    ('type = "spline"\nwaypoints = [{ t = 0.0, position = [1.3, 0.7, 0.0], '
     'quaternion = [0, 0, 0, 2] }, { t = 1.0, position = [1.3, 0.5, 0.0], rpy = [0, 0, 0] }]',
     r"waypoints\[0\]\.quaternion: norm 2; expected a unit quaternion"),
    ('type = "function"\nfile = "nowhere.py"\nfunction = "f"',
     r"tasks\[0\]\.trajectory: file: '.*nowhere\.py' not found"),
    ('type = "function"\nfile = "traj.py"\nfunction = "nope"',
     r"traj\.py' has no function 'nope'; callables there: good"),
    ('type = "function"\nfile = "broken.py"\nfunction = "f"',
     r"cannot import file '.*broken\.py': NameError"),
    ('type = "function"\nmodule = "json"\nfunction = "nope"',
     r"module 'json' has no function 'nope'; callables there: .*dumps"),
    ('type = "function"\nfunction = "f"',
     r"tasks\[0\]\.trajectory: give either 'file'"),
])
def test_toml_trajectory_errors(tmp_path, trajectory, message):
    (tmp_path / "traj.py").write_text("def good(t):\n    return (0, 0, 0), (0, 0, 0), (0, 0, 0)\n")
    (tmp_path / "broken.py").write_text("x = undefined_name\n")
    path = tmp_path / "bad.toml"
    path.write_text(f'robot = "paper_dual_arm"\nduration = 1.0\n[[tasks]]\nframe = "arm1_ee"\n'
                    f'[tasks.trajectory]\n{trajectory}\n')
    with pytest.raises(sr.ScenarioError, match=message) as info:
        load_scenario(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_trajectories_copy_their_inputs():
    """Regression: a Line/Hold built from ``data.oMf[i].translation`` (a view into
    Pinocchio's data) used to follow later forward kinematics."""
    robot, q0, _ = _robot_and_start()
    pose = robot.data.oMf[robot.model.getFrameId("arm6_ee")]
    hold = sr.Hold(pose.translation, pose.rotation)
    line = sr.Line(pose.translation, pose.translation + 0.1, 1.0, 0.0, 1.0,
                   start_rotation=pose.rotation)
    spline = sr.Spline([0.0, 1.0], [pose.translation, pose.translation + 0.1],
                       [pose.rotation, pose.rotation])
    before = [hold.sample([0.0]), line.sample([0.0]), spline.sample([0.0])]
    pin.framesForwardKinematics(robot.model, robot.data, robot.configuration())
    for traj, ref in zip((hold, line, spline), before):
        after = traj.sample([0.0])
        assert np.array_equal(after.position, ref.position)
        assert np.array_equal(after.rotation, ref.rotation)
