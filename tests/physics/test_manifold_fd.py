"""Finite-difference checks on the configuration manifold (SE(3) × R^n).

Every quantity the planner builds from Pinocchio is compared here with an independent
route that uses only forward kinematics and ``pin.integrate``:

* the momentum map about the world origin ``A_O(q)`` against the momentum summed body by
  body from first principles (CoM velocities and angular velocities by central
  differences along ``q ⊕ ±ε v``);
* the task Jacobian rows of :meth:`spacerobot.Planner.matrices` against the central
  difference of frame positions and the rotation difference ``log3(R₊ R₋ᵀ) / 2ε``;
* the momentum bias ``dA_O/dt · v`` against the central difference of ``A_O(q ⊕ t v) v``;
* the truncated ``dexp⁻¹`` of the RKMK4 integrator against the exact inverse of
  ``pin.dIntegrate`` (its error must be fourth order in ``|σ|``);
* the external loads: the wrench about the origin by hand from frame placements, and the
  ``f_ext`` fed to RNEA (v = a = 0) against the principle of virtual work
  ``τ = −J_pointᵀ [F; M]`` — Pinocchio's documented convention is that
  ``rnea(q, 0, 0, fext) = g(q) − Σ Jᵢᵀ fextᵢ`` (``computeStaticTorque``), which the test
  also confirms behaviourally with ABA.

Tolerances. Central differences with ``ε = 1e-6`` have a truncation error ``O(ε²) ≈ 1e-12``
(relative) and a round-off error ≈ ``1e-16 · |x| / ε ≈ 1e-10`` relative; ``FD_RTOL = 1e-7``
leaves three orders of magnitude for round-off and still catches any modelling error (a
missing lever arm, a wrong frame or sign is an O(1) relative error). Each comparison is
also paired with a negative control showing that a plausible wrong answer (momentum about
the CoM instead of the origin, LOCAL instead of LOCAL_WORLD_ALIGNED rows, ...) fails it.

Offline, seeded (``np.random.default_rng``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import build_3d_robot

import spacerobot as sr
from spacerobot.integrate.lie import dexp_inv
from spacerobot.physics.momentum import (
    centroidal_map,
    momentum,
    momentum_bias,
    momentum_matrix,
)

EPS = 1e-6
FD_RTOL = 1e-7
N_SAMPLES = 6
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _robots():
    return {"paper": sr.load_robot("paper_dual_arm"), "3d": build_3d_robot()}


ROBOT_NAMES = ("paper", "3d")


@pytest.fixture(params=ROBOT_NAMES)
def robot(request) -> sr.Robot:
    """The paper's planar robot and the 3-D robot, fresh for each test."""
    return _robots()[request.param]


def random_q(robot: sr.Robot, rng: np.random.Generator) -> np.ndarray:
    """Random base pose (any orientation) and joint angles in [-π, π]."""
    quat = rng.normal(size=4)
    quat /= np.linalg.norm(quat)
    rot = pin.Quaternion(quat[3], quat[0], quat[1], quat[2]).toRotationMatrix()
    return robot.configuration(rng.uniform(-1.0, 1.0, 3), rot,
                               rng.uniform(-np.pi, np.pi, robot.nj))


def random_v(robot: sr.Robot, rng: np.random.Generator) -> np.ndarray:
    return rng.normal(size=robot.nv)


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


# --------------------------------------------------------------------------------------
# independent routes
# --------------------------------------------------------------------------------------
def body_states(model: pin.Model, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World CoM positions (nb, 3) and rotations (nb, 3, 3) of the bodies 1..njoints-1."""
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    coms = np.array([data.oMi[j].act(model.inertias[j].lever) for j in range(1, model.njoints)])
    rots = np.array([data.oMi[j].rotation.copy() for j in range(1, model.njoints)])
    return coms, rots


def fd_pair(model: pin.Model, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                     float]:
    """``q ⊕ ±s v`` and the step ``s = EPS / |v|`` (a step of EPS along the unit direction,
    so that truncation and round-off errors are relative to ``|v|``)."""
    step = EPS / np.linalg.norm(v)
    return pin.integrate(model, q, step * v), pin.integrate(model, q, -step * v), step


def momentum_first_principles(model: pin.Model, q: np.ndarray, v: np.ndarray,
                              with_scale: bool = False):
    """``[P; L_O]`` = Σ_i [m_i ċ_i; R_i I_i R_iᵀ ω_i + c_i × m_i ċ_i] by central differences.

    With ``with_scale``, also return the gross momentum ``Σ_i |p_i| + |l_i|`` of the bodies:
    the FD error of each body is relative to its own momentum, and the bodies' momenta may
    cancel in the sum (e.g. a satellite recoiling from its arms), so this is the scale the
    FD error of the sum is relative to.
    """
    c0, r0 = body_states(model, q)
    qp, qm, step = fd_pair(model, q, v)
    cp, rp = body_states(model, qp)
    cm, rm = body_states(model, qm)
    p_tot = np.zeros(3)
    l_tot = np.zeros(3)
    gross = 0.0
    for k, j in enumerate(range(1, model.njoints)):
        mass = model.inertias[j].mass
        inertia_local = model.inertias[j].inertia  # about the body CoM, joint axes
        vc = (cp[k] - cm[k]) / (2 * step)
        omega = pin.log3(rp[k] @ rm[k].T) / (2 * step)  # world axes
        p_i = mass * vc
        l_i = r0[k] @ inertia_local @ r0[k].T @ omega + np.cross(c0[k], p_i)
        p_tot += p_i
        l_tot += l_i
        gross += np.linalg.norm(p_i) + np.linalg.norm(l_i)
    h = np.concatenate([p_tot, l_tot])
    return (h, gross) if with_scale else h


def frame_pose(model: pin.Model, q: np.ndarray, fid: int) -> pin.SE3:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[fid].copy()


def cumulative_check_ratio(errors: list[float]) -> list[float]:
    return [errors[i] / errors[i + 1] for i in range(len(errors) - 1)]


# --------------------------------------------------------------------------------------
# momentum map
# --------------------------------------------------------------------------------------
def test_momentum_matrix_matches_first_principles(robot: sr.Robot) -> None:
    rng = np.random.default_rng(20240611)
    model, data = robot.model, robot.data
    worst = 0.0
    for _ in range(N_SAMPLES):
        q, v = random_q(robot, rng), random_v(robot, rng)
        expected, gross = momentum_first_principles(model, q, v, with_scale=True)
        a_o = momentum_matrix(model, data, q)
        got = a_o @ v
        err = np.linalg.norm(got - expected) / gross
        worst = max(worst, err)
        assert err < FD_RTOL, f"momentum map off by {err:.3g} (relative)"
        # the public helper is the same product
        np.testing.assert_allclose(momentum(model, data, q, v), got, rtol=1e-14, atol=1e-14)
        # negative control: the centroidal map (about the CoM) is not the momentum about
        # the origin away from the origin
        ag = pin.computeCentroidalMap(model, data, q)
        assert rel_err(ag @ v, expected) > 1e3 * FD_RTOL
    print(f"momentum map: worst relative FD error {worst:.3g}")


def test_momentum_matrix_side_effect_forward_kinematics(robot: sr.Robot) -> None:
    """The docstring promises ``data.oMi`` of ``q`` afterwards (LoadSet relies on it)."""
    rng = np.random.default_rng(7)
    q = random_q(robot, rng)
    model, data = robot.model, robot.data
    momentum_matrix(model, data, q)
    ref = model.createData()
    pin.forwardKinematics(model, ref, q)
    for j in range(model.njoints):
        np.testing.assert_allclose(data.oMi[j].homogeneous, ref.oMi[j].homogeneous, atol=1e-14)


def test_centroidal_map_leaves_the_joint_jacobians(robot: sr.Robot) -> None:
    """``centroidal_map`` fills ``data.J`` as ``computeJointJacobians`` does, bit for bit.

    The planner takes its frame Jacobians right after the momentum map (no second pass
    over the joints); a data that held another configuration's Jacobians before must not
    leave them behind.
    """
    rng = np.random.default_rng(11)
    model, data = robot.model, robot.data
    for _ in range(N_SAMPLES):
        pin.computeJointJacobians(model, data, random_q(robot, rng))  # stale Jacobians
        q = random_q(robot, rng)
        centroidal_map(model, data, q)
        ref = model.createData()
        pin.computeJointJacobians(model, ref, q)
        assert np.asarray(data.J).tobytes() == np.asarray(ref.J).tobytes()
        for fid in range(model.nframes):
            assert (pin.getFrameJacobian(model, data, fid, LWA).tobytes()
                    == pin.getFrameJacobian(model, ref, fid, LWA).tobytes()), \
                model.frames[fid].name


# --------------------------------------------------------------------------------------
# task Jacobian rows of the planner
# --------------------------------------------------------------------------------------
def _pose_tasks(robot: sr.Robot) -> list[sr.EndEffectorTask]:
    """Full-pose tasks on every tip, a point task at an offset, and a mixed-axes task."""
    tips = robot.default_end_effectors()
    hold = sr.Hold((0.0, 0.0, 0.0), rotation=np.eye(3))
    tasks = [sr.EndEffectorTask(tip, hold, axes=("pose",)) for tip in tips]
    tasks.append(sr.EndEffectorTask(tips[0], hold, axes=("pose",), offset=(0.03, -0.02, 0.05)))
    tasks.append(sr.EndEffectorTask(tips[-1], hold, axes=("x", "rz", "y")))
    return tasks


def test_planner_jacobian_rows_match_finite_differences(robot: sr.Robot) -> None:
    rng = np.random.default_rng(99)
    tasks = _pose_tasks(robot)
    planner = sr.Planner(robot, tasks, momentum="considered")
    model = robot.model
    tips = robot.default_end_effectors()
    offsets = [np.zeros(3)] * len(tips) + [np.array([0.03, -0.02, 0.05]), np.zeros(3)]
    frames = [model.getFrameId(name) for name in tips] + [model.getFrameId(tips[0]),
                                                         model.getFrameId(tips[-1])]
    worst_lin = worst_ang = 0.0
    for _ in range(N_SAMPLES):
        q, v = random_q(robot, rng), random_v(robot, rng)
        a_o, jac = planner.matrices(q)
        np.testing.assert_allclose(a_o, momentum_matrix(model, model.createData(), q),
                                   rtol=0, atol=1e-13)
        qp, qm, step = fd_pair(model, q, v)
        row = 0
        for task, fid, off in zip(tasks, frames, offsets):
            mp, mm = frame_pose(model, qp, fid), frame_pose(model, qm, fid)
            lin = (mp.act(off) - mm.act(off)) / (2 * step)
            ang = pin.log3(mp.rotation @ mm.rotation.T) / (2 * step)
            twist = np.concatenate([lin, ang])
            rows = list(task.rows)
            got = jac[row:row + len(rows)] @ v
            row += len(rows)
            expected = twist[rows]
            scale = np.linalg.norm(twist)
            err_lin = np.linalg.norm(got[[i for i, r in enumerate(rows) if r < 3]]
                                     - expected[[i for i, r in enumerate(rows) if r < 3]]) / scale
            err_ang = np.linalg.norm(got[[i for i, r in enumerate(rows) if r >= 3]]
                                     - expected[[i for i, r in enumerate(rows) if r >= 3]]) / scale
            worst_lin, worst_ang = max(worst_lin, err_lin), max(worst_ang, err_ang)
            where = f"{task.frame} {task.offset}"
            assert err_lin < FD_RTOL, f"{where}: linear rows off by {err_lin:.3g}"
            assert err_ang < FD_RTOL, f"{where}: angular rows off by {err_ang:.3g}"
        assert row == planner.m == jac.shape[0]
        # negative control: the LOCAL Jacobian's linear rows are not the world point velocity
        data = model.createData()
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        local = pin.getFrameJacobian(model, data, frames[0], pin.ReferenceFrame.LOCAL)
        mp, mm = frame_pose(model, qp, frames[0]), frame_pose(model, qm, frames[0])
        lin = (mp.translation - mm.translation) / (2 * step)
        assert rel_err(local[:3] @ v, lin) > 1e3 * FD_RTOL
    print(f"task Jacobian: worst relative FD error linear {worst_lin:.3g}, angular {worst_ang:.3g}")


def _square_tasks(robot: sr.Robot) -> list[sr.EndEffectorTask]:
    """As many task rows as joints: x, y of both tips (paper), pose + position (3-D)."""
    hold_r = sr.Hold((0.0, 0.0, 0.0), rotation=np.eye(3))
    if robot.nj == 4:
        return [sr.EndEffectorTask(tip, hold_r, axes=("x", "y"))
                for tip in robot.default_end_effectors()]
    return [sr.EndEffectorTask("arm6_ee", hold_r, axes=("pose",)),
            sr.EndEffectorTask("arm3_ee", hold_r, axes=("position",), offset=(0.02, 0.0, -0.01))]


@pytest.mark.parametrize("square", [True, False])
@pytest.mark.parametrize("checked", [False, True])
def test_planner_velocity_has_the_momentum_and_task_rates(robot: sr.Robot, square: bool,
                                                           checked: bool) -> None:
    """The planner's hot path ``Planner.velocity(q, h, ẋ)``: the returned ``v`` carries the
    momentum ``h`` about the origin (first principles) and moves the task points at ``ẋ``
    (central differences). Square systems are solved exactly; for a non-square (fewer
    rows) system the momentum rows must still hold exactly and the tasks too, since a
    redundant well-conditioned system is solvable."""
    rng = np.random.default_rng(8080 + 2 * square + checked)
    # momentum error relative to the bodies' gross momentum (see momentum_first_principles)
    tasks = _square_tasks(robot)
    if not square:  # drop one row: redundant, solved by (damped) least squares
        last = tasks[-1]
        tasks[-1] = sr.EndEffectorTask(last.frame, last.trajectory,
                                       axes=[("x", "y", "z", "rx", "ry", "rz")[r]
                                             for r in last.rows[:-1]],
                                       offset=last.offset)
    planner = sr.Planner(robot, tasks, momentum="considered")
    assert planner.square == square
    model = robot.model
    frames = [model.getFrameId(task.frame) for task in tasks]
    worst_h = worst_x = 0.0
    done = 0
    while done < N_SAMPLES:
        q = random_q(robot, rng)
        _, jac = planner.matrices(q)
        gsv = np.linalg.svd(jac[:, 6:], compute_uv=False)
        if gsv[-1] < 0.1 * gsv[0]:  # keep away from singular random configurations
            continue
        done += 1
        h = rng.normal(size=6)
        xdot = rng.normal(size=planner.m) * 0.3
        v = planner.velocity(q, h, xdot, t=0.0 if checked else None)
        h_fd, gross = momentum_first_principles(model, q, v, with_scale=True)
        err_h = np.linalg.norm(h_fd - h) / gross
        qp, qm, step = fd_pair(model, q, v)
        got = []
        for task, fid in zip(tasks, frames):
            mp, mm = frame_pose(model, qp, fid), frame_pose(model, qm, fid)
            off = np.asarray(task.offset)
            twist = np.concatenate([(mp.act(off) - mm.act(off)) / (2 * step),
                                    pin.log3(mp.rotation @ mm.rotation.T) / (2 * step)])
            got.append(twist[list(task.rows)])
        got = np.concatenate(got)
        # likewise, the task rates are sums of joint contributions |J_ij v_j| that may cancel
        gross_x = max(np.linalg.norm(np.abs(jac) @ np.abs(v)), np.linalg.norm(xdot))
        err_x = np.linalg.norm(got - xdot) / gross_x
        worst_h, worst_x = max(worst_h, err_h), max(worst_x, err_x)
        assert err_h < FD_RTOL, f"planned v carries the wrong momentum: {err_h:.3g}"
        assert err_x < FD_RTOL, f"planned v misses the task rates: {err_x:.3g}"
    print(f"Planner.velocity (square={square}, checked={checked}): worst relative error "
          f"momentum {worst_h:.3g}, task rates {worst_x:.3g}")


# --------------------------------------------------------------------------------------
# momentum bias dA_O/dt v
# --------------------------------------------------------------------------------------
def test_momentum_bias_matches_finite_differences(robot: sr.Robot) -> None:
    rng = np.random.default_rng(4242)
    model, data = robot.model, robot.data
    worst = 0.0
    for _ in range(N_SAMPLES):
        q, v = random_q(robot, rng), random_v(robot, rng)
        qp, qm, step = fd_pair(model, q, v)
        hp = momentum_matrix(model, data, qp) @ v
        hm = momentum_matrix(model, data, qm) @ v
        expected = (hp - hm) / (2 * step)
        got = momentum_bias(model, data, q, v)
        # A_O entries are O(10), so round-off in the difference is ~1e-15 * 10 / 1e-6
        err = np.linalg.norm(got - expected) / max(np.linalg.norm(expected), 1.0)
        worst = max(worst, err)
        assert err < FD_RTOL, f"momentum bias off by {err:.3g}"
        # physics: without loads and torques dh/dt = A_O a + bias = 0 for a = ABA(q, v, 0)
        acc = pin.aba(model, model.createData(), q, v, np.zeros(model.nv))
        h_rate = momentum_matrix(model, data, q) @ acc + got
        assert np.linalg.norm(h_rate) < 1e-9 * max(np.linalg.norm(got), 1.0)
        # negative control: the centroidal bias alone (about the CoM) is not it
        pin.computeCentroidalMapTimeVariation(model, data, q, v)
        assert np.linalg.norm(data.dAg @ v - expected) > 1e3 * FD_RTOL * np.linalg.norm(expected)
    print(f"momentum bias: worst relative FD error {worst:.3g}")


# --------------------------------------------------------------------------------------
# dexp^-1 of RKMK4
# --------------------------------------------------------------------------------------
def test_dexp_inv_is_fourth_order_against_dintegrate() -> None:
    robot = build_3d_robot()
    model = robot.model
    rng = np.random.default_rng(1234)
    sizes = [0.4, 0.2, 0.1, 0.05]
    for _ in range(4):
        q = random_q(robot, rng)
        direction = rng.normal(size=model.nv)
        direction /= np.linalg.norm(direction[:6])
        v = rng.normal(size=model.nv)
        errors = []
        for size in sizes:
            sigma = size * direction
            jac = pin.dIntegrate(model, q, sigma, pin.ArgumentPosition.ARG1)
            exact = np.linalg.solve(jac, v)
            approx = dexp_inv(sigma, v)
            # one-DOF joints are abelian: the joint part is v itself, exactly
            np.testing.assert_allclose(approx[6:], v[6:], rtol=0, atol=0)
            np.testing.assert_allclose(exact[6:], v[6:], rtol=0, atol=1e-13)
            err = float(np.linalg.norm(approx - exact))
            # leading error term: B4/4! ad_σ⁴ v = -ad_σ⁴ v / 720; |ad_σ| <= √2 |σ|·(1+...)
            assert err < size**4 * np.linalg.norm(v) * 0.05, (size, err)
            errors.append(err)
        ratios = cumulative_check_ratio(errors)
        assert all(14.0 < r < 18.0 for r in ratios), f"not fourth order: ratios {ratios}"
        # negative control: dropping the 1/12 term leaves a second-order error (ratio ≈ 4)
        lower = []
        for size in sizes:
            sigma = size * direction
            exact = np.linalg.solve(pin.dIntegrate(model, q, sigma, pin.ArgumentPosition.ARG1), v)
            first = v.copy()
            first[:6] += 0.5 * pin.Motion(sigma[:6]).cross(pin.Motion(v[:6])).vector
            lower.append(float(np.linalg.norm(first - exact)))
        assert all(3.0 < r < 5.0 for r in cumulative_check_ratio(lower))
    print(f"dexp_inv: errors {errors}, halving ratios {ratios}")


# --------------------------------------------------------------------------------------
# loads: wrench about the origin and f_ext (virtual work)
# --------------------------------------------------------------------------------------
def _load_definitions(robot: sr.Robot) -> list[dict]:
    """Loads on the satellite (CoM and an offset point) and on each tip; one time-varying."""
    tips = robot.default_end_effectors()
    return [
        dict(frame=robot.root_link, force=(1.0, 0.6, -0.4), moment=(0.0, 0.2, 0.1), point="com"),
        dict(frame=robot.root_link, force=(-0.3, 0.2, 0.5), moment=(0.05, 0.0, -0.02),
             point=(0.2, -0.3, 0.15)),
        dict(frame=tips[0], force=lambda t: (-0.15 * np.cos(t), 0.1, 0.05 * t),
             moment=lambda t: (0.01, -0.02 * t, 0.03), point=(0.0, 0.0, 0.0)),
        dict(frame=tips[-1], force=(0.1, -0.2, 0.3), moment=(0.0, 0.0, -0.3),
             point=(0.02, 0.01, -0.03)),
        dict(frame=tips[-1], force=(0.05, 0.07, -0.02), moment=(0.01, 0.0, 0.0), point="com"),
    ]


def _value(profile, t: float) -> np.ndarray:
    return np.asarray(profile(t) if callable(profile) else profile, dtype=float)


def _point_placement(model: pin.Model, spec: dict) -> tuple[int, pin.SE3]:
    """Parent joint and placement (in the joint frame) of a load's application point."""
    frame = model.frames[model.getFrameId(spec["frame"])]
    jid = frame.parentJoint
    if isinstance(spec["point"], str):
        return jid, pin.SE3(np.eye(3), model.inertias[jid].lever.copy())
    return jid, frame.placement * pin.SE3(np.eye(3), np.asarray(spec["point"], dtype=float))


def test_load_wrench_and_virtual_work(robot: sr.Robot) -> None:
    rng = np.random.default_rng(555)
    specs = _load_definitions(robot)
    loads = sr.LoadSet(robot, [sr.Load(**spec, name=f"load{k}") for k, spec in enumerate(specs)])
    # an independent model with a frame at every application point
    model2 = pin.Model(robot.model)
    point_frames = []
    for k, spec in enumerate(specs):
        jid, placement = _point_placement(model2, spec)
        parent = model2.getFrameId(spec["frame"])
        point_frames.append(model2.addFrame(
            pin.Frame(f"point{k}", jid, parent, placement, pin.FrameType.OP_FRAME)))
    data2 = model2.createData()
    model, data = robot.model, robot.data
    worst_w = worst_tau = 0.0
    for _ in range(N_SAMPLES):
        q = random_q(robot, rng)
        t = float(rng.uniform(0.0, 5.0))
        pin.forwardKinematics(model, data, q)
        w_origin, fext = loads.evaluate(data, t)
        fext = [pin.Force(f) for f in fext]  # copy (reused buffer)
        np.testing.assert_allclose(loads.wrench_origin(data, t), w_origin, rtol=0, atol=1e-15)

        pin.computeJointJacobians(model2, data2, q)
        pin.updateFramePlacements(model2, data2)
        w_hand = np.zeros(6)
        tau_hand = np.zeros(model.nv)
        for spec, fid in zip(specs, point_frames):
            force, moment = _value(spec["force"], t), _value(spec["moment"], t)
            p = data2.oMf[fid].translation
            w_hand += np.concatenate([force, moment + np.cross(p, force)])
            jac = pin.getFrameJacobian(model2, data2, fid, LWA)
            tau_hand -= jac.T @ np.concatenate([force, moment])
        err_w = np.linalg.norm(w_origin - w_hand) / np.linalg.norm(w_hand)
        assert err_w < 1e-13, f"wrench about the origin off by {err_w:.3g}"

        tau = pin.rnea(model, model.createData(), q, np.zeros(model.nv), np.zeros(model.nv),
                       pin.StdVec_Force(fext))
        err_tau = np.linalg.norm(tau - tau_hand) / np.linalg.norm(tau_hand)
        assert err_tau < 1e-13, f"RNEA(f_ext) != -J_point^T [F; M]: {err_tau:.3g}"
        worst_w, worst_tau = max(worst_w, err_w), max(worst_tau, err_tau)

        # Pinocchio's sign convention, behaviourally: from rest, ABA with f_ext gives
        # M a = +Σ J_pointᵀ [F; M] (the loads push), and the momentum rate is W_O
        acc = pin.aba(model, model.createData(), q, np.zeros(model.nv), np.zeros(model.nv),
                      pin.StdVec_Force(fext))
        mass_matrix = pin.crba(model, model.createData(), q)
        mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
        np.testing.assert_allclose(mass_matrix @ acc, -tau_hand, rtol=1e-10,
                                   atol=1e-10 * np.linalg.norm(tau_hand))
        h_rate = momentum_matrix(model, model.createData(), q) @ acc
        np.testing.assert_allclose(h_rate, w_hand, rtol=0, atol=1e-10 * np.linalg.norm(w_hand))
    print(f"loads: worst relative error wrench {worst_w:.3g}, virtual work {worst_tau:.3g}")


def test_load_on_frame_fixed_to_world_is_rejected() -> None:
    robot = build_3d_robot()
    with pytest.raises(sr.ScenarioError):
        sr.LoadSet(robot, [sr.Load("universe", force=(1.0, 0.0, 0.0))])
