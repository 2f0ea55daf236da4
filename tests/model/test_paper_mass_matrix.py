"""Check the paper's planar dual-arm URDF against the paper's closed-form mass matrix.

The URDF ``models/paper_dual_arm/paper_dual_arm.urdf`` is loaded with a free-flyer root
joint and zero gravity. Pinocchio's CRBA mass matrix (10x10, free-flyer velocity
``[linear, angular]`` in the base's LOCAL frame, then the four joint rates) is restricted
to the paper's planar coordinates ``qp = [x0, y0, q0, q11, q12, q21, q22]`` (eq. A1) by
``M_planar = T^T M T`` with ``v = T(q0) q̇p``, and compared with the Appendix's closed
form (eqs. A2-A15), written out here independently with the numbers of Tables 1-3.

Self-contained on purpose: it does not import the ``spacerobot`` package.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

URDF_PATH = (
    Path(__file__).resolve().parents[2] / "models" / "paper_dual_arm" / "paper_dual_arm.urdf"
)

# Paper, Table 1 (satellite), Table 2 (links), Table 3 (mounting points). SI units.
M0 = 60.15  # [kg]
IZ0 = 2.199  # [kg·m²]
M_LINK = {(1, 1): 4.5, (1, 2): 1.5, (2, 1): 4.5, (2, 2): 1.5}  # [kg]
IZ_LINK = {(1, 1): 0.32, (1, 2): 0.049, (2, 1): 0.32, (2, 2): 0.049}  # [kg·m²]
L_LINK = {(1, 1): 0.619, (1, 2): 0.6, (2, 1): 0.619, (2, 2): 0.6}  # [m]
A_LINK = {(1, 1): 0.313, (1, 2): 0.287, (2, 1): 0.313, (2, 2): 0.287}  # [m]
XMP = {1: 0.421, 2: 0.421}  # [m]
YMP = {1: 0.3, 2: -0.3}  # [m]

JOINT_NAMES = ["arm1_joint1", "arm1_joint2", "arm2_joint1", "arm2_joint2"]
N_CONFIGS = 25
TOL_MASS_MATRIX = 1e-10
TOL_OUT_OF_PLANE = 1e-12


# --------------------------------------------------------------------------------------
# Paper, Appendix: closed-form Jacobians (A2-A11) and mass matrix (A15)
# --------------------------------------------------------------------------------------
def paper_mass_matrix(qp: np.ndarray) -> np.ndarray:
    """Mass matrix of eq. A15 at the planar coordinates ``qp`` (eq. A1).

    Args:
        qp: ``[x0, y0, q0, q11, q12, q21, q22]`` [m, m, rad, rad, rad, rad, rad].

    Returns:
        The 7x7 mass matrix [kg, kg·m, kg·m²].
    """
    _, _, q0, q11, q12, q21, q22 = qp
    s, c = np.sin, np.cos
    xmp1, ymp1, xmp2, ymp2 = XMP[1], YMP[1], XMP[2], YMP[2]
    a11, a12, a21, a22 = A_LINK[1, 1], A_LINK[1, 2], A_LINK[2, 1], A_LINK[2, 2]
    l11, l21 = L_LINK[1, 1], L_LINK[2, 1]

    # Arm 1, link 1 (A4-A5)
    d1 = -ymp1 * c(q0) - xmp1 * s(q0) - a11 * s(q0 + q11)
    d2 = -a11 * s(q0 + q11)
    d3 = -ymp1 * s(q0) + xmp1 * c(q0) + a11 * c(q0 + q11)
    d4 = a11 * c(q0 + q11)
    # Arm 1, link 2 (A6-A7)
    d5 = -ymp1 * c(q0) - l11 * s(q0 + q11) - xmp1 * s(q0) - a12 * s(q0 + q11 + q12)
    d6 = -l11 * s(q0 + q11) - a12 * s(q0 + q11 + q12)
    d7 = -a12 * s(q0 + q11 + q12)
    d8 = -ymp1 * s(q0) + a12 * c(q0 + q11 + q12) + l11 * c(q0 + q11) + xmp1 * c(q0)
    d9 = a12 * c(q0 + q11 + q12) + l11 * c(q0 + q11)
    d10 = a12 * c(q0 + q11 + q12)
    # Arm 2, link 1 (A8-A9)
    d11 = -ymp2 * c(q0) - xmp2 * s(q0) - a21 * s(q0 + q21)
    d12 = -a21 * s(q0 + q21)
    d13 = -ymp2 * s(q0) + xmp2 * c(q0) + a21 * c(q0 + q21)
    d14 = a21 * c(q0 + q21)
    # Arm 2, link 2 (A10-A11)
    d15 = -ymp2 * c(q0) - l21 * s(q0 + q21) - xmp2 * s(q0) - a22 * s(q0 + q21 + q22)
    d16 = -l21 * s(q0 + q21) - a22 * s(q0 + q21 + q22)
    d17 = -a22 * s(q0 + q21 + q22)
    d18 = -ymp2 * s(q0) + a22 * c(q0 + q21 + q22) + l21 * c(q0 + q21) + xmp2 * c(q0)
    d19 = a22 * c(q0 + q21 + q22) + l21 * c(q0 + q21)
    d20 = a22 * c(q0 + q21 + q22)

    jt0 = np.array([[1, 0, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0, 0]], dtype=float)  # A2
    jr0 = np.array([[0, 0, 1, 0, 0, 0, 0]], dtype=float)  # A3
    jt = {
        (1, 1): np.array([[1, 0, d1, d2, 0, 0, 0], [0, 1, d3, d4, 0, 0, 0]]),  # A4
        (1, 2): np.array([[1, 0, d5, d6, d7, 0, 0], [0, 1, d8, d9, d10, 0, 0]]),  # A6
        (2, 1): np.array([[1, 0, d11, 0, 0, d12, 0], [0, 1, d13, 0, 0, d14, 0]]),  # A8
        (2, 2): np.array([[1, 0, d15, 0, 0, d16, d17], [0, 1, d18, 0, 0, d19, d20]]),  # A10
    }
    jr = {
        (1, 1): np.array([[0, 0, 1, 1, 0, 0, 0]], dtype=float),  # A5
        (1, 2): np.array([[0, 0, 1, 1, 1, 0, 0]], dtype=float),  # A7
        (2, 1): np.array([[0, 0, 1, 0, 0, 1, 0]], dtype=float),  # A9
        (2, 2): np.array([[0, 0, 1, 0, 0, 1, 1]], dtype=float),  # A11
    }

    mass_matrix = M0 * jt0.T @ jt0 + IZ0 * jr0.T @ jr0  # A15, satellite terms
    for ij in jt:  # A15, sum over i, j = 1, 2
        mass_matrix += M_LINK[ij] * jt[ij].T @ jt[ij] + IZ_LINK[ij] * jr[ij].T @ jr[ij]
    return mass_matrix


# --------------------------------------------------------------------------------------
# Pinocchio side
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def model() -> pin.Model:
    """The paper robot with a free-flyer root joint and zero gravity."""
    m = pin.buildModelFromUrdf(str(URDF_PATH), pin.JointModelFreeFlyer())
    m.gravity.setZero()
    return m


def random_planar_configs() -> np.ndarray:
    """``N_CONFIGS`` seeded random planar configurations ``qp`` (eq. A1)."""
    rng = np.random.default_rng(20240607)
    xy = rng.uniform(-2.0, 2.0, size=(N_CONFIGS, 2))  # [m]
    angles = rng.uniform(-np.pi, np.pi, size=(N_CONFIGS, 5))  # [rad]
    return np.hstack([xy, angles])


def pinocchio_configuration(qp: np.ndarray) -> np.ndarray:
    """Pinocchio ``q = [x y z, qx qy qz qw, joints]`` for the planar coordinates ``qp``."""
    x0, y0, q0 = qp[:3]
    quat_xyzw = [0.0, 0.0, np.sin(q0 / 2.0), np.cos(q0 / 2.0)]  # yaw q0 about z
    return np.concatenate([[x0, y0, 0.0], quat_xyzw, qp[3:]])


def planar_velocity_map(q0: float) -> np.ndarray:
    """``T`` (10x7) with ``v = T q̇p``, ``v`` the Pinocchio free-flyer velocity.

    The free-flyer velocity is ``[linear, angular]`` of the base in its LOCAL frame, so
    the world rates (ẋ0, ẏ0) enter through ``R(q0)^T``; q̇0 is the local angular z rate
    (the base rotates about the world z axis only); joint rates map one to one.
    """
    c, s = np.cos(q0), np.sin(q0)
    t = np.zeros((10, 7))
    t[0:2, 0:2] = np.array([[c, -s], [s, c]]).T  # R(q0)^T restricted to x-y
    t[5, 2] = 1.0  # angular z <- q̇0
    t[6:10, 3:7] = np.eye(4)  # joints
    return t


def crba(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Full symmetric CRBA mass matrix (Pinocchio fills only the upper triangle)."""
    data = model.createData()
    mass = pin.crba(model, data, q)
    return np.triu(mass) + np.triu(mass, 1).T


# --------------------------------------------------------------------------------------
# Tests
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("qp", list(random_planar_configs()))
def test_planar_mass_matrix_matches_paper_appendix(model: pin.Model, qp: np.ndarray) -> None:
    """``T^T M_crba T`` equals the closed form of eq. A15 to 1e-10."""
    t = planar_velocity_map(qp[2])
    m_planar = t.T @ crba(model, pinocchio_configuration(qp)) @ t
    m_paper = paper_mass_matrix(qp)
    assert np.max(np.abs(m_planar - m_paper)) <= TOL_MASS_MATRIX


@pytest.mark.parametrize("qp", list(random_planar_configs()))
def test_no_out_of_plane_coupling(model: pin.Model, qp: np.ndarray) -> None:
    """Local z-linear and x/y-angular velocities do not couple with planar velocities."""
    mass = crba(model, pinocchio_configuration(qp))
    out_of_plane = [2, 3, 4]  # local linear z, angular x, angular y
    in_plane = [0, 1, 5, 6, 7, 8, 9]  # local linear x, y, angular z, joints
    assert np.max(np.abs(mass[np.ix_(out_of_plane, in_plane)])) <= TOL_OUT_OF_PLANE
    assert np.max(np.abs(mass[np.ix_(in_plane, out_of_plane)])) <= TOL_OUT_OF_PLANE
    # Equivalently, in planar coordinates: the out-of-plane rows of M T vanish.
    t = planar_velocity_map(qp[2])
    assert np.max(np.abs((mass @ t)[out_of_plane, :])) <= TOL_OUT_OF_PLANE


def test_total_mass_joint_order_and_inertias(model: pin.Model) -> None:
    """Total mass, joint order and physically valid link inertias."""
    assert pin.computeTotalMass(model) == pytest.approx(M0 + 2 * (4.5 + 1.5), abs=1e-12)
    assert list(model.names)[2:] == JOINT_NAMES
    assert model.nq == 7 + 4 and model.nv == 6 + 4
    for inertia in model.inertias[1:]:
        principal = np.linalg.eigvalsh(inertia.inertia)
        assert np.all(principal > 0.0)
        for k in range(3):
            assert principal[k] <= principal[(k + 1) % 3] + principal[(k + 2) % 3] + 1e-12
