"""Inverse dynamics along a plan (joint torques, base residual) and forward-dynamics replay.

* :func:`plan_torques` runs RNEA with the external loads along the plan. Its joint rows are
  the arm torques (the principle of virtual work is in ``f_ext``); its base rows are the
  wrench the satellite's thrusters would have to add for the plan to happen, ≈ 0 when the
  momentum is considered.
* :func:`replay` integrates ABA with the true loads (applied at the current points) and
  the planned torques, interpolated between samples with a cubic, from the plan's initial
  state, with RKMK4 on the manifold.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import ScenarioError
from .lie import rkmk4_step
from .loads import LoadSet
from .planner import _check_finite
from .robot import Robot


def plan_torques(
    robot: Robot, loads: LoadSet, t: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques and base residual along a plan.

    Args:
        robot: The robot.
        loads: External loads.
        t: Times (N,) [s].
        q: Configurations (N, nq).
        v: Velocities (N, nv).
        a: Accelerations (N, nv).

    Returns:
        ``(tau, base_residual)``: (N, nj) [N·m or N] and (N, 6), the base rows of RNEA
        (force [N] and moment [N·m] in the satellite's LOCAL frame).
    """
    model, data = robot.model, robot.data
    out = np.empty((len(t), model.nv))
    for k in range(len(t)):
        pin.forwardKinematics(model, data, q[k])
        fext = loads.f_ext(data, t[k])
        out[k] = pin.rnea(model, data, q[k], v[k], a[k], fext)
    return out[:, 6:].copy(), out[:, :6].copy()


def midpoint_values(y: np.ndarray) -> np.ndarray:
    """Cubic (4-point Lagrange) interpolation of samples ``y`` (N, ...) at the midpoints.

    Returns an (N-1, ...) array; fourth-order accurate for smooth data (linear if N < 4).
    """
    n = len(y)
    if n < 4:
        return 0.5 * (y[:-1] + y[1:])
    mid = np.empty((n - 1,) + y.shape[1:])
    mid[1:-1] = (-y[:-3] + 9.0 * y[1:-2] + 9.0 * y[2:-1] - y[3:]) / 16.0
    mid[0] = 0.3125 * y[0] + 0.9375 * y[1] - 0.3125 * y[2] + 0.0625 * y[3]
    mid[-1] = 0.0625 * y[-4] - 0.3125 * y[-3] + 0.9375 * y[-2] + 0.3125 * y[-1]
    return mid


@dataclass
class Replay:
    """A forward-dynamics simulation sampled on the plan's grid.

    Attributes:
        t: Times (N,) [s].
        q: Configurations (N, nq).
        v: Velocities (N, nv).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray


def replay(
    robot: Robot, loads: LoadSet, t: np.ndarray, q0: np.ndarray, v0: np.ndarray,
    tau: np.ndarray | None = None, progress: Callable[[int], None] | None = None,
) -> Replay:
    """Integrate the forward dynamics with the given joint torques and the external loads.

    Args:
        robot: The robot.
        loads: External loads (evaluated at the current configuration).
        t: Uniform time grid (N,) [s].
        q0: Initial configuration.
        v0: Initial velocity.
        tau: Joint torques on the grid (N, nj); zero when ``None``. The satellite is free
            floating (no base actuation).
        progress: Called with the number of samples done, every few steps.

    Raises:
        ScenarioError: If the grid is not uniform or ``tau`` has the wrong shape.
        NonFiniteError: If the simulation produces NaN or infinity.
    """
    model, data = robot.model, robot.data
    t = np.asarray(t, dtype=float)
    n = len(t)
    dt = float(t[1] - t[0]) if n > 1 else 0.0
    if t.ndim != 1 or (n > 1 and not (dt > 0 and np.allclose(np.diff(t), dt, rtol=1e-9, atol=0))):
        raise ScenarioError("replay: t must be a uniform, increasing 1-D time grid")
    tau_full = np.zeros((n, model.nv))
    if tau is not None:
        if np.shape(tau) != (n, robot.nj):
            raise ScenarioError(
                f"replay: tau must have shape ({n}, {robot.nj}) (samples, joints), "
                f"got {np.shape(tau)}"
            )
        tau_full[:, 6:] = tau
    tau_mid = midpoint_values(tau_full) if n > 1 else tau_full
    qs = np.empty((n, model.nq))
    vs = np.empty((n, model.nv))
    q, v = np.asarray(q0, dtype=float).copy(), np.asarray(v0, dtype=float).copy()
    k = 0

    def rhs(q_: np.ndarray, v_: np.ndarray, stage: int) -> tuple[np.ndarray, np.ndarray]:
        if stage == 0:
            time, torque = t[k], tau_full[k]
        elif stage == 3:
            time, torque = t[k + 1], tau_full[k + 1]
        else:
            time, torque = t[k] + 0.5 * dt, tau_mid[k]
        pin.forwardKinematics(model, data, q_)
        fext = loads.f_ext(data, time)
        return v_, pin.aba(model, data, q_, v_, torque, fext)

    for k in range(n):
        qs[k], vs[k] = q, v
        if k % 100 == 99 or k == n - 1:
            _check_finite(t, vs, k, "replay")
        if progress is not None and (k % 50 == 49 or k == n - 1):
            progress(k + 1)
        if k + 1 < n:
            q, v = rkmk4_step(model, q, v, dt, rhs)
    return Replay(t=np.asarray(t), q=qs, v=vs)
