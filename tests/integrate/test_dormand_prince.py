"""The Dormand-Prince 5(4) steps of replays with a zero-order hold (``estimate="dp54"``).

RKMK with the Dormand-Prince coefficients is fifth order on the manifold (halving the step
divides the error by ≈ 32; ``dexp⁻¹`` to |σ|² is enough), its embedded estimate bounds the
error of the kept solution, and a step costs six evaluations (the seventh stage is the next
step's first).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import spacerobot as sr
from spacerobot.integrate.stepping import ErrorScale, integrate


@pytest.fixture(scope="module")
def robot() -> sr.Robot:
    return sr.load_robot("paper_dual_arm")


def _free_motion_end(robot: sr.Robot, q0: np.ndarray, v0: np.ndarray, step: float) -> np.ndarray:
    """The end of 1 s of torque-free motion in steps of ``step`` [s] (a huge tolerance)."""
    model, data = robot.model, robot.model.createData()
    zero = np.zeros(robot.nv)

    def rhs(q: np.ndarray, v: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        return v, pin.aba(model, data, q, v, zero)

    nodes = integrate(model, q0, v0, 1.0, rhs, ErrorScale(reach=1.0, y_scale=np.ones(robot.nv)),
                      1e3, step, step, estimate="dp54")
    assert int(nodes.step.sum()) == round(1.0 / step)  # (every step max_step long)
    return nodes.q[-1]


def test_dormand_prince_converges_with_order_5_on_the_manifold(robot: sr.Robot) -> None:
    rng = np.random.default_rng(5)
    q0 = robot.configuration(joints=[0.5, -1.0, -0.5, 1.0])
    v0 = rng.normal(size=robot.nv)
    ref = _free_motion_end(robot, q0, v0, 0.1 / 64)
    errs = [np.linalg.norm(pin.difference(robot.model, ref, _free_motion_end(robot, q0, v0, h)))
            for h in (0.025, 0.0125, 0.00625)]
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    # measured 26.2 and 29.7 (going to 2⁵ = 32; a fourth-order step gives 16)
    assert all(24.0 < r < 40.0 for r in ratios), (errs, ratios)


@pytest.mark.parametrize("tol", [1e-6, 1e-8, 1e-10])
def test_dormand_prince_estimate_bounds_its_error(robot: sr.Robot, tol: float) -> None:
    """ẏ = 6t⁵ on [0, 1] (fifth-order quadrature misses t⁵): the error stays below the
    tolerance, and each step costs six evaluations."""
    zero = np.zeros(robot.nv)

    def rhs(q: np.ndarray, y: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        return zero, np.array([6.0 * t ** 5])

    q0 = robot.configuration(joints=[0.4, -0.9, -0.6, 1.1])
    nodes = integrate(robot.model, q0, np.zeros(1), 1.0, rhs,
                      ErrorScale(reach=1.0, y_scale=np.ones(1)), tol, 1e-3, 1.0, estimate="dp54")
    assert abs(nodes.y[-1, 0] - 1.0) <= tol
    assert nodes.evaluations == 1 + 6 * (int(nodes.step.sum()) + nodes.rejected)
    assert int(nodes.step.sum()) > 1


def test_stage_sums_are_the_reduction_over_the_stages_bit_for_bit() -> None:
    """The step's sums, each stage's rate added as it comes (``_DP54_COLUMNS``), add in the
    order np.add.reduce over the stages does, so that a row's bits do not depend on how
    many rows are stepped with it."""
    from spacerobot.integrate.stepping import _DP54_COLUMNS, _DP54_W

    rng = np.random.default_rng(7)
    for rows in (1, 3):
        rates = rng.normal(size=(7, rows, 20)) * 10.0 ** rng.integers(-8, 3, size=(7, rows, 20))
        sums = _DP54_COLUMNS[0] * rates[0]
        for j, w in enumerate(_DP54_W, start=1):
            expected = np.add.reduce(w * rates[:len(w)], axis=0)
            assert sums[j - 1].tobytes() == expected.tobytes(), len(w)
            if j < 7:
                sums[j:] += _DP54_COLUMNS[j] * rates[j]
