"""The closed-loop replay's lean paths give the bits of the general ones.

A Dormand-Prince step accumulates its stage sums rate by rate (the additions of the
reduction over the stages), ``dexp_inv_rows`` with extra columns is ``[dexp⁻¹ | more]``,
and a zero-order hold's feed-forward torques looked up per tick interval are those a torque
function gives at the same stage times.
"""

from __future__ import annotations

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.integrate.lie import dexp_inv_rows
from spacerobot.integrate.stepping import _DP54_COLUMNS, _DP54_W, PiecewiseCubic
from spacerobot.physics.control import JointPD
from spacerobot.physics.dynamics import Replay, replay


def test_accumulated_stage_sums_equal_the_reduction_bit_for_bit() -> None:
    rng = np.random.default_rng(11)
    for rows in (1, 3):
        rates = rng.normal(size=(7, rows, 20)) * 10.0 ** rng.integers(-8, 3, size=(7, rows, 20))
        rates[2, 0, :3] = -0.0  # (the sign of a zero is kept too)
        sums = _DP54_COLUMNS[0] * rates[0]
        for j in range(1, 7):
            w = _DP54_W[j - 1]  # (the reduction over the stages so far, as steps made it)
            assert sums[j - 1].tobytes() == np.add.reduce(w * rates[:len(w)], axis=0).tobytes(), j
            sums[j:] += _DP54_COLUMNS[j] * rates[j]
        assert sums[6].tobytes() == np.add.reduce(_DP54_W[6] * rates, axis=0).tobytes()


@pytest.mark.parametrize("rows", [1, 3, 20])
def test_dexp_inv_rows_with_more_columns_appends_them(rows: int) -> None:
    rng = np.random.default_rng(rows)
    sigma, v, more = rng.normal(size=(rows, 10)), rng.normal(size=(rows, 10)), rng.normal(
        size=(rows, 4))
    got = dexp_inv_rows(sigma, v, more)
    assert got.shape == (rows, 14)
    assert got[:, :10].tobytes() == dexp_inv_rows(sigma, v).tobytes()
    assert got[:, 10:].tobytes() == more.tobytes()
    assert dexp_inv_rows(sigma[:0], v[:0], more[:0]).shape == (0, 14)


def _held_replay(torque: PiecewiseCubic | object) -> tuple[Replay, JointPD]:
    robot = sr.load_robot("paper_dual_arm")
    t = np.linspace(0.0, 0.3, 31)
    q0 = robot.configuration(joints=[0.5, -1.0, -0.5, 1.0])
    joints = np.tile(robot.joints(q0), (len(t), 1)) + 0.01 * np.sin(t)[:, None]
    rates = np.tile(0.01 * np.cos(t)[:, None], (1, robot.nj))
    ctrl = JointPD(robot, t, joints, rates, np.full(robot.nj, 10.0), np.full(robot.nj, 2.0),
                   100.0, None)
    v0 = np.zeros(robot.nv)
    v0[5] = 0.01  # (a start off the plan: the feedback is not zero)
    loads = sr.LoadSet(robot, [])
    out = replay(robot, loads, t, q0, v0, tol=1e-8, torque=torque, controller=ctrl)
    return out, ctrl


def test_held_feed_forward_lookup_equals_the_torque_function_bit_for_bit() -> None:
    t = np.linspace(0.0, 0.3, 31)
    tau = 0.05 * np.stack([np.sin(3 * t), np.cos(2 * t), t, -t * t], axis=1)
    spline = PiecewiseCubic.from_samples(t, tau)
    banked, ctrl_b = _held_replay(spline)  # (a cubic: looked up per tick interval)
    plain, ctrl_p = _held_replay(lambda time: spline.at(time))  # (a function: per stage)
    assert banked.evaluations == plain.evaluations > 0
    assert np.abs(np.array(ctrl_b.held)).max() > 1e-4  # (the feedback acts)
    for a, b in ((banked.q, plain.q), (banked.v, plain.v),
                 (np.array(ctrl_b.held), np.array(ctrl_p.held))):
        assert a.tobytes() == b.tobytes()
