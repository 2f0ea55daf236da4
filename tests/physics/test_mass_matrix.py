"""The controllers' mass matrix: CRBA's upper triangle mirrored, checked by a second route."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import spacerobot as sr
from spacerobot.physics.control import mass_matrix


def test_mass_matrix_is_crba_mirrored_and_gives_rnea_inertial_torques() -> None:
    robot = sr.load_robot("paper_dual_arm")
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(7)
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    m = mass_matrix(model, data, q)
    upper = np.triu(pin.crba(model, model.createData(), q))
    np.testing.assert_array_equal(np.triu(m), upper)  # (the upper triangle as CRBA's)
    np.testing.assert_array_equal(m, m.T)
    # second route: M a is RNEA at zero velocity minus RNEA at zero acceleration
    a, zero = rng.normal(size=model.nv), np.zeros(model.nv)
    inertial = pin.rnea(model, data, q, zero, a) - pin.rnea(model, data, q, zero, zero)
    np.testing.assert_allclose(m @ a, inertial, rtol=0, atol=1e-12 * np.abs(m).max()
                               * np.abs(a).max() * model.nv)
