"""Conservation laws of the replay, and a full 3-D plan through the paper's code path.

1. Load-free, torque-free replay (:func:`spacerobot.physics.dynamics.replay`, RKMK4 on ABA) of the
   paper's robot and of the 3-D robot of ``conftest.py`` from a random configuration with
   a random nonzero velocity, ``dt = 1 ms`` over 5 s: the momentum about the origin and the
   kinetic energy ``½ vᵀ M v`` (CRBA, symmetrised) stay at their initial values to a
   relative 1e-8 at every sample. (RK4 with ``ω·dt ≈ 1e-3`` has a local error ~1e-15, so
   any drift above 1e-8 is a modelling error: gravity left on, a wrong manifold update, a
   wrong ``dexp⁻¹`` sign...)

2. The 3-D robot through :func:`spacerobot.run` (planner, RNEA torques, ABA replay), the
   model built in code and passed as ``robot=``: the 6-DOF arm tracks a full pose (a line
   with a rotation about a fixed axis), the 3-DOF arm a position line; constant and
   time-varying loads on the satellite (at its CoM and at an offset point) and on both
   end-effectors; nonzero initial momentum. Checked independently of the library:
   end-effector position and orientation of the *replay* by our own forward kinematics
   against the reference; the momentum of the plan (both the integrated state and
   ``A_O(q) v`` of the planned motion) against ``h0 + ∫ W_O dt`` with ``W_O`` recomputed
   from the load definitions at the planned configurations and integrated by cumulative
   Simpson; and that ignoring the momentum makes the replay miss by more than 1 mm.

Offline, seeded (``np.random.default_rng``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from conftest import (
    Q3D_JOINTS,
    build_3d_robot,
    cross3,
    cumulative_simpson,
    q3d_start,
    task_singular_values,
)

import spacerobot as sr
from spacerobot.physics.dynamics import replay
from spacerobot.physics.momentum import momentum

DT = 1e-3
T_CONSERVATION = 5.0
CONSERVATION_RTOL = 1e-8

T_PLAN = 3.0
TRACK_TOL = 1e-4        # [m]
ORIENT_TOL = 1e-4       # [rad]
RESIDUAL_TOL = 1e-4     # [N, N·m]
MOMENTUM_RTOL = 1e-8
IGNORED_MIN_ERR = 1e-3  # [m]
CONSIDERED_MAX_STEP = 0.005  # [s] where the default step's refinement ends (runs_3d)

# one process for the module: the 3-D runs (module fixture) are made once
pytestmark = pytest.mark.xdist_group("runs-3d")


def symmetric_crba(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    mass = pin.crba(model, data, q)
    return np.triu(mass) + np.triu(mass, 1).T


# --------------------------------------------------------------------------------------
# 1. conservation in a load-free, torque-free replay
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["paper", "3d"])
def test_free_replay_conserves_momentum_and_energy(which: str) -> None:
    robot = sr.load_robot("paper_dual_arm") if which == "paper" else build_3d_robot()
    model, data = robot.model, robot.data
    rng = np.random.default_rng(31337 if which == "paper" else 27182)
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    rot = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
    q0 = robot.configuration(rng.uniform(-0.5, 0.5, 3), rot, rng.uniform(-2.0, 2.0, robot.nj))
    v0 = np.concatenate([rng.normal(0.0, 0.1, 3), rng.normal(0.0, 0.2, 3),
                         rng.normal(0.0, 0.5, robot.nj)])
    t = np.arange(int(round(T_CONSERVATION / DT)) + 1) * DT
    sim = replay(robot, sr.LoadSet(robot, []), t, q0, v0, tau=None)

    h = np.array([momentum(model, data, q, v) for q, v in zip(sim.q, sim.v)])
    energy = np.array([0.5 * v @ symmetric_crba(model, data, q) @ v
                       for q, v in zip(sim.q, sim.v)])
    assert np.linalg.norm(h[0, :3]) > 0.1 and np.linalg.norm(h[0, 3:]) > 0.1 and energy[0] > 0.1
    # the motion is not trivial: the joints and the satellite really move
    assert np.ptp(sim.q[:, 7:], axis=0).max() > 0.5
    assert np.linalg.norm(sim.q[-1, :3] - sim.q[0, :3]) > 0.05
    err_p = np.linalg.norm(h[:, :3] - h[0, :3], axis=1).max() / np.linalg.norm(h[0, :3])
    err_l = np.linalg.norm(h[:, 3:] - h[0, 3:], axis=1).max() / np.linalg.norm(h[0, 3:])
    err_e = np.abs(energy - energy[0]).max() / energy[0]
    print(f"{which}: max relative drift P {err_p:.3g}, L {err_l:.3g}, energy {err_e:.3g}")
    assert err_p < CONSERVATION_RTOL
    assert err_l < CONSERVATION_RTOL
    assert err_e < CONSERVATION_RTOL


# --------------------------------------------------------------------------------------
# 2. 3-D plan, torques and replay
# --------------------------------------------------------------------------------------
H0 = np.array([0.04, -0.03, 0.02, 0.03, 0.02, -0.025])
BASE_POSITION = (0.1, -0.05, 0.02)
BASE_RPY = (0.05, -0.08, 0.12)


def _f_sat_offset(t: float) -> np.ndarray:
    return np.array([0.1 * np.sin(t), 0.05, -0.1 * np.cos(2.0 * t)])


def _f_ee3(t: float) -> np.ndarray:
    return np.array([0.05, -0.1 * t / T_PLAN, 0.08])


def _m_ee6(t: float) -> np.ndarray:
    return np.array([0.02, 0.01 * np.cos(t), -0.03])


#: The load definitions, used both to build the scenario and, independently, to recompute
#: the wrench about the origin: (frame, force, moment, point in frame axes or "com").
LOAD_SPECS = [
    ("satellite", (0.3, -0.2, 0.15), (0.05, -0.04, 0.06), "com"),
    ("satellite", _f_sat_offset, (0.0, 0.0, 0.0), (0.2, -0.3, 0.25)),
    ("arm6_ee", (-0.1, 0.15, 0.05), _m_ee6, (0.0, 0.0, 0.0)),
    ("arm3_ee", _f_ee3, (0.0, 0.02, 0.01), (0.02, 0.0, 0.0)),
]


def _scenario(robot: sr.Robot) -> tuple[sr.Scenario, dict]:
    q0 = q3d_start(robot, BASE_POSITION, BASE_RPY)
    pin.framesForwardKinematics(robot.model, robot.data, q0)
    m3 = robot.data.oMf[robot.model.getFrameId("arm3_ee")].copy()
    m6 = robot.data.oMf[robot.model.getFrameId("arm6_ee")].copy()
    r6_end = m6.rotation @ pin.exp3(np.array([0.25, -0.2, 0.3]))
    line6 = sr.Line(m6.translation, m6.translation + np.array([0.08, 0.10, -0.06]),
                    1.0, 1.0, 1.0, start_rotation=m6.rotation, end_rotation=r6_end)
    line3 = sr.Line(m3.translation, m3.translation + np.array([-0.07, 0.05, 0.09]),
                    0.8, 0.9, 0.8, t_start=0.2)
    tasks = [sr.EndEffectorTask("arm6_ee", line6, axes=("pose",)),
             sr.EndEffectorTask("arm3_ee", line3, axes=("position",))]
    loads = [sr.Load(frame, force=f, moment=m, point=p, name=f"load{k}")
             for k, (frame, f, m, p) in enumerate(LOAD_SPECS)]
    scenario = sr.Scenario(
        name="3d-dual-arm", robot="(built in code)", tasks=tasks, loads=loads,
        duration=T_PLAN, dt=DT, momentum="considered",
        initial=sr.InitialState(base_position=BASE_POSITION, base_rpy=BASE_RPY,
                                momentum=H0.tolist(), joints=Q3D_JOINTS.tolist()),
    )
    refs = {"arm6_ee": line6, "arm3_ee": line3}
    return scenario, refs


def _value(profile, t: float) -> np.ndarray:
    return np.asarray(profile(t) if callable(profile) else profile, dtype=float)


def wrench_from_definitions(model: pin.Model, q: np.ndarray, t: float,
                            data: pin.Data | None = None) -> np.ndarray:
    """``Σ [F; M + p × F]`` at ``q``, from :data:`LOAD_SPECS` and the frame placements.

    ``data``: a Data of ``model`` to reuse (its placements are all recomputed here).
    """
    data = model.createData() if data is None else data
    pin.framesForwardKinematics(model, data, q)
    w = np.zeros(6)
    for frame, force, moment, point in LOAD_SPECS:
        fid = model.getFrameId(frame)
        if isinstance(point, str):
            jid = model.frames[fid].parentJoint
            p = data.oMi[jid].act(model.inertias[jid].lever)
        else:
            p = data.oMf[fid].act(np.asarray(point, dtype=float))
        f, m = _value(force, t), _value(moment, t)
        w += np.concatenate([f, m + cross3(p, f)])
    return w


def _own_fk(model: pin.Model, qs: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    data = model.createData()
    fid = model.getFrameId(name)
    pos, rot = np.empty((len(qs), 3)), np.empty((len(qs), 3, 3))
    for k, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, q)
        pos[k], rot[k] = data.oMf[fid].translation, data.oMf[fid].rotation
    return pos, rot


@pytest.fixture(scope="module")
def runs_3d() -> dict:
    """The 3-D scenario run with the momentum considered and ignored (same robot build).

    Considered, the default largest step (0.02 s) misses the tolerance and the run is
    refined twice (it still missed by 1.3x at 0.01 s), to 0.005 s: that last run is made
    here at once (:data:`CONSIDERED_MAX_STEP`; the same bits as the refined run's, measured;
    45 % of the CPU). The refinement itself: ``runs/test_accuracy.py``.
    """
    out = {}
    for mode in ("considered", "ignored"):
        robot = build_3d_robot()
        scenario, refs = _scenario(robot)
        if mode == "considered":
            scenario = replace(scenario, max_step=CONSIDERED_MAX_STEP)
        out[mode] = (robot, refs, sr.run(scenario, mode, robot=robot))
    return out


def test_3d_start_is_well_conditioned(robot3d: sr.Robot) -> None:
    sv = task_singular_values(robot3d, q3d_start(robot3d, BASE_POSITION, BASE_RPY))
    for arm, s in sv.items():
        assert s[-1] > 0.15 and s[0] / s[-1] < 20.0, (arm, s)


def test_3d_plan_considered_tracks_pose_and_momentum(runs_3d: dict) -> None:
    robot, refs, result = runs_3d["considered"]
    a = result.arrays
    model = robot.model
    t = a["t"]
    assert len(t) == int(round(T_PLAN / DT)) + 1
    assert np.allclose(np.diff(t), DT)

    # the tolerance we print is kept (with the default steps refined as far as needed)
    accuracy = result.meta["accuracy"]
    assert accuracy["status"] == "met", accuracy
    assert accuracy["replay_error"] <= accuracy["tolerance"]

    # dynamic consistency: no thruster wrench needed
    residual = np.abs(a["base_residual"]).max()
    assert residual < RESIDUAL_TOL

    # the planned acceleration is the time derivative of the planned velocity:
    # v_k = v_0 + ∫ a dt (cumulative Simpson; its error is O(dt⁴ |a''''|) on smooth panels
    # and O(dt³ · jump of a'') on the few panels where a reference switches phase, ~1e-9
    # relative here; a relative error δ in a shows up as ≈ 7 δ)
    acc_err = (np.abs(a["v"] - a["v"][0] - cumulative_simpson(a["a"], DT)).max()
               / np.abs(a["v"]).max())
    assert acc_err < 1e-7, f"a is not dv/dt: {acc_err:.3g}"

    # replayed end-effector poses, by our own forward kinematics on q_simulated
    track = {}
    fk = {name: _own_fk(model, a["q_simulated"], name) for name in refs}  # once per frame
    for name, line in refs.items():
        ref = line.sample(t)
        pos, rot = fk[name]
        err = np.linalg.norm(pos - ref.position, axis=1)
        track[name] = err.max()
        # the references really move (not a trivially satisfied hold)
        assert np.linalg.norm(ref.position[-1] - ref.position[0]) > 0.1
        assert err.max() < TRACK_TOL, f"{name}: replay misses by {err.max():.3g} m"
        if name == "arm6_ee":
            orient = np.array([np.linalg.norm(pin.log3(rd.T @ r))
                               for rd, r in zip(ref.rotation, rot)])
            turned = np.linalg.norm(pin.log3(ref.rotation[0].T @ ref.rotation[-1]))
            assert turned > 0.4
            assert orient.max() < ORIENT_TOL, f"orientation off by {orient.max():.3g} rad"
            track["arm6_ee orientation"] = orient.max()
    # the result file's own columns agree with our FK
    for i, name in enumerate(a["ee_names"]):
        if str(name) not in fk:
            fk[str(name)] = _own_fk(model, a["q_simulated"], str(name))
        pos, _ = fk[str(name)]
        np.testing.assert_allclose(a["ee_simulated"][:, i], pos, rtol=0, atol=1e-12)

    # momentum: h0 + ∫ W_O dt with W_O from the load definitions at the planned states
    scratch = model.createData()  # one Data for the per-sample loops (fully recomputed)
    w = np.array([wrench_from_definitions(model, q, tk, scratch) for q, tk in zip(a["q"], t)])
    np.testing.assert_allclose(a["wrench"], w, rtol=0, atol=1e-12)
    h_expected = H0 + cumulative_simpson(w, DT)
    scale = np.linalg.norm(h_expected, axis=1).max()
    assert np.linalg.norm(h_expected[-1] - H0) > 0.5  # the loads change the momentum a lot
    err_state = np.linalg.norm(a["momentum"] - h_expected, axis=1).max() / scale
    h_motion = np.array([momentum(model, robot.data, q, v) for q, v in zip(a["q"], a["v"])])
    err_motion = np.linalg.norm(h_motion - h_expected, axis=1).max() / scale
    # and the replayed motion carries the momentum of its own loads
    w_sim = np.array([wrench_from_definitions(model, q, tk, scratch)
                      for q, tk in zip(a["q_simulated"], t)])
    h_sim = np.array([momentum(model, robot.data, q, v)
                      for q, v in zip(a["q_simulated"], a["v_simulated"])])
    err_sim = np.linalg.norm(h_sim - H0 - cumulative_simpson(w_sim, DT), axis=1).max() / scale
    print(f"3-D considered: base residual {residual:.3g}, v - v0 - ∫a {acc_err:.3g}, "
          f"tracking {track}, momentum rel. err "
          f"state {err_state:.3g}, A_O v {err_motion:.3g}, replay {err_sim:.3g}")
    assert err_state < MOMENTUM_RTOL
    assert err_motion < MOMENTUM_RTOL
    assert err_sim < MOMENTUM_RTOL


def test_3d_plan_ignoring_momentum_misses(runs_3d: dict) -> None:
    robot, refs, result = runs_3d["ignored"]
    a = result.arrays
    t = a["t"]
    # the ignored plan keeps h0 although the loads act
    np.testing.assert_allclose(a["momentum"], np.broadcast_to(H0, a["momentum"].shape),
                               rtol=0, atol=1e-15)
    errs = {}
    for name, line in refs.items():
        pos, _ = _own_fk(robot.model, a["q_simulated"], name)
        errs[name] = np.linalg.norm(pos - line.sample(t).position, axis=1).max()
    _, _, good = runs_3d["considered"]
    good_err = np.linalg.norm(good.arrays["ee_simulated"] - good.arrays["ee_desired"], axis=2).max()
    print(f"3-D ignored: replay error {errs} m (considered: {good_err:.3g} m), "
          f"base residual {np.abs(a['base_residual']).max():.3g}")
    assert max(errs.values()) > IGNORED_MIN_ERR
    assert max(errs.values()) > 1e3 * good_err
    # the plan itself is kinematically fine; the misses come from the missing momentum
    assert np.abs(a["base_residual"]).max() > 1e-2
