"""Error-controlled RKMK4 on the configuration manifold, with dense output on any grid.

The planner and the replay integrate ``q̇ = v(q, y, t)`` (on SE(3) × R^n) together with a
vector state ``ẏ = f(q, y, t)`` (the momentum, or the velocity). The internal steps are
chosen by the error of each step, not by the output grid:

* **Error estimate.** Classical RK4 has an embedded third-order formula that uses the
  first stage of the next step (FSAL): ``ŷ = y + h (k1/6 + k2/3 + k3/3 + k5/6)``, so
  ``e = h/6 (k4 − k5)`` costs no extra evaluation. ``k4`` and ``k5`` are both tangent
  rates in the chart at the step's start (``k5 = dexp⁻¹(σ) v(q_{n+1})``). It estimates
  the error of the third-order solution, not of the fourth-order one that is kept: on
  the replay it overestimated the error by 100–4000× (paper-1..3). The replay uses
  **step doubling** instead (``estimate="doubling"``): two half steps are kept (two
  nodes) and one whole step from the same start gives Richardson's estimate of their
  error, ``e = (Δ_½ − Δ_1)/15``, from the increments (for ``q`` the two half steps'
  tangents composed, :func:`spacerobot.integrate.lie.compose`), so that it is rounded relative to
  the step. That is 11 evaluations for two nodes instead of 8, and about half the
  evaluations for the same tolerance, because the estimate is now of the error actually
  made. ``max_step`` bounds the half steps.
  Where breakpoints force every step short (a controller's zero-order hold: one segment
  per tick), a doubled step costs 11 evaluations per segment; ``estimate="dp54"`` takes one
  Dormand-Prince 5(4) step there instead (6 evaluations, the fifth-order solution kept,
  the embedded fourth-order one giving an upper bound of its error; :data:`DP54_A`).
* **Error per unit step.** A step is accepted when ``‖e‖ ≤ tol · h / T``, so the errors of
  all steps add up to about ``tol`` over the duration ``T``; ``‖e‖`` is measured by the
  caller in metres at the end-effectors (see :class:`ErrorScale`: a rate error counts for
  the time left in the run).
* **Step ladder.** Step sizes are rounded down to ``dt · 2^(k/16)`` (:func:`ladder`): the
  same run computed twice with different rounding (another LAPACK) takes the same steps.
* **Breakpoints.** Times where a load or a reference changes phase (a step, a pulse, the
  end of an acceleration phase) end a segment: a node is placed there, the step ending
  there evaluates its last stage just before it (left limit) and the next one starts
  with the value just after it. No step jumps over a short pulse.
* **Dense output.** Between nodes, ``q`` is a cubic Hermite curve in the chart at the
  step's start (matching ``q`` and ``v`` at both ends) and vector quantities are cubic
  Hermite curves (value and rate at both ends) or cubic splines through the nodes of
  their segment: fourth order, like the steps.

``tol=None`` gives the fixed-step scheme (one step per output sample).

**Many runs at once.** :func:`integrate_runs` advances any number of runs of one model
together — a single run is a batch of one. Each run keeps its own steps, rejections,
segments and errors, but one loop iteration attempts one step of every run still going,
and the stages on the manifold, ``dexp⁻¹`` and the error estimates are numpy operations
on the stacked runs; the caller's right-hand side gets all rows at once. The step size
control is a loop over the rows in Python floats (numpy calls on a few values cost more
than the arithmetic). The kernels
(:mod:`spacerobot.integrate.rowwise`) give each row the bits it gets alone, so a run's result does
not depend on the runs it is grouped with. A run that fails is recorded with its error
and the others go on.
"""

from __future__ import annotations

import bisect
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import NonFiniteError, StepSizeError, WorkLimitError
from .lie import bracket_rows, dexp_inv_rows
from .limits import PACE_AFTER
from .rowwise import compose_rows, cross, integrate_rows

#: Right-hand side: (q, y, t) -> (velocity, dy/dt).
Rhs = Callable[[np.ndarray, np.ndarray, float], tuple[np.ndarray, np.ndarray]]

_SAFETY = 0.9
#: Error estimates of :func:`integrate`: the embedded formula, step doubling, or the
#: Dormand-Prince 5(4) pair (a step of its own, see :data:`DP54_A`).
ESTIMATES = ("embedded", "doubling", "dp54")
#: Dormand-Prince 5(4) (``estimate="dp54"``): stage coefficients (row i: stage i + 2 from
#: stages 1..i + 1), times, and the weights of the fifth-order solution minus those of the
#: embedded fourth-order one. The fifth-order solution is kept (its seventh stage is the
#: rate at the new state: no extra evaluation for the node); the difference estimates the
#: fourth-order error, so the estimate is an upper bound of the kept solution's error.
#: RKMK of order p needs the ``dexp⁻¹`` series to the |σ|^(p−2) term: for order 5 the |σ|³
#: term, which is zero (B₃ = 0), so :func:`~spacerobot.integrate.lie.dexp_inv_rows` (to
#: |σ|²) is exact enough (measured: halved steps divide the error by 26-30, going to 32).
DP54_A = (
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
)
DP54_C = (1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
DP54_E = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)
#: The rows of :data:`DP54_A` and :data:`DP54_E` as columns (stages, 1, 1) for broadcasting.
_DP54_W = tuple(np.array(row)[:, None, None] for row in (*DP54_A, DP54_E))
#: Per stage rate j (0..6), its weights in the sums that take it, (7 − j, 1, 1): the
#: tangents of the stages j + 2.. (rows j.. of :data:`DP54_A`) and the error estimate
#: (:data:`DP54_E`). A step adds each rate into all its sums as soon as it is known.
_DP54_COLUMNS = tuple(np.array([w[j] for w in (*DP54_A, DP54_E)[j:]])[:, None, None]
                      for j in range(7))
#: Step sizes live on the ladder dt·2^(k/_RUNGS): rounding differences in an error
#: estimate (another BLAS, runs advanced together) then almost never change a step.
_RUNGS = 16
_MAX_FORCED = 50  # smallest steps in a row taken over unknown jumps before giving up
_GROW, _SHRINK = 4.0, 0.2


def over_pace(steps: int, t: float, duration: float, max_steps: int) -> bool:
    """Whether ``steps`` taken to reach ``t`` [s] project past ``max_steps`` for the duration.

    At the pace so far (``t / steps`` per step) the whole run would take
    ``steps · duration / t`` steps: a step collapse (a load too large, a fast load, a
    singularity ahead) shows after :data:`PACE_AFTER` steps instead of after ``max_steps``.
    """
    return steps >= PACE_AFTER and steps * duration > max_steps * max(t, 0.0)


def _limit_error(what: str, kind: str, t: float, steps: int, step: float, duration: float,
                 max_steps: int | None) -> WorkLimitError:
    """The :class:`WorkLimitError` of a run stopped at ``t`` [s] (no cause yet)."""
    need = steps * duration / t if t > 0 else math.inf
    if kind == "timeout":
        detail = f"its wall-time limit (timeout) ran out after {steps} steps"
    elif kind == "max_steps":
        detail = f"{steps} internal and rejected steps reached max_steps = {max_steps}"
    else:
        detail = (f"after {steps} steps it would need about {need:.3g} for the "
                  f"{duration:g} s (max_steps = {max_steps})")
    return WorkLimitError(f"{what} stopped at t = {t:.6g} s: {detail}, step {step:.3g} s",
                          kind, t, steps, step, need, max_steps)


@dataclass
class ErrorScale:
    """Turns a step's error in ``(q, y)`` into an end-effector distance [m].

    Attributes:
        reach: Largest distance from the root to a tracked point [m]: angles [rad] are
            multiplied by it.
        y_scale: Per component of ``y``: metres per unit of error (e.g. the remaining
            duration [s] for a velocity error [m/s]), shape (ny,).
        duration: If given [s], ``y_scale`` is the factor at ``t = 0`` and shrinks with the
            time left, ``(duration − t) / duration``: a rate error made at ``t`` can only
            act for the rest of the run.
    """

    reach: float
    y_scale: np.ndarray
    duration: float | None = None

    def __post_init__(self) -> None:
        self._y = [float(s) for s in np.ravel(self.y_scale)]

    def __call__(self, e_q: Sequence[float], e_y: Sequence[float], t: float = 0.0) -> float:
        """Size [m] of an error ``e_q`` (tangent, nv) and ``e_y`` (ny) made before ``t`` [s].

        NaN if any component is NaN. Python floats (the integrator calls it once per row
        and step, where numpy calls would cost more than the arithmetic).
        """
        a = [abs(x) for x in e_q]
        err = max(a[0], a[1], a[2])
        total = sum(a)
        if len(a) > 3:
            err = max(err, self.reach * max(a[3:]))
        if len(e_y):
            rate = [abs(x * s) for x, s in zip(e_y, self._y)]
            total += sum(rate)
            worst = max(rate)
            if self.duration is not None:
                worst = worst * (max(0.0, self.duration - t) / self.duration)
            err = max(err, worst)
        return err if total == total else math.nan  # NaN wins (Python's max may drop it)

    def tangent_rows(self, errors: np.ndarray) -> np.ndarray:
        """Sizes [m] of tangent errors ``errors`` (K, nv) without ``e_y``, row-wise.

        ``self(row, ())`` of each row, bit for bit, without a Python call per row: the
        largest linear component, or ``reach`` times the largest other one; NaN rows NaN.
        """
        size = np.abs(errors)
        out = size[:, :3].max(axis=1)
        if size.shape[1] > 3:
            out = np.maximum(out, self.reach * size[:, 3:].max(axis=1))
        out[np.isnan(size).any(axis=1)] = math.nan
        return out


@dataclass
class Nodes:
    """Accepted nodes of an integration.

    Attributes:
        t: Node times (M,) [s]; a breakpoint appears twice (end of one segment, start of
            the next).
        t_eval: Times the node was evaluated at (M,) [s]: ``t``, except at the end of a
            segment, evaluated just before its breakpoint (the left limit).
        q: Configurations (M, nq).
        v: Velocities (M, nv).
        y: Vector states (M, ny).
        f: Rates ``dy/dt`` (M, ny).
        sigma: Tangent step from node i to node i+1 in the chart at node i (M, nv); zero
            for the last node of a segment.
        k_end: ``dexp⁻¹(σ_i) v_{i+1}``, the rate at the step's end in that chart (M, nv).
        step: True where a step starts at the node (False at the end of a segment).
        evaluations: Right-hand-side evaluations spent, accepted or not.
        rejected: Rejected steps.
    """

    t: np.ndarray
    t_eval: np.ndarray
    q: np.ndarray
    v: np.ndarray
    y: np.ndarray
    f: np.ndarray
    sigma: np.ndarray
    k_end: np.ndarray
    step: np.ndarray
    evaluations: int
    rejected: int

    def locate(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Step index, elapsed time [s] and step length [s] of each time.

        Steps of zero length are skipped: a step of one ulp (a segment that ends one ulp
        before the duration, e.g. a line of phases 1.4 + 2.8 + 0.8 s in a 5 s run) has
        its half-step node on one of its ends.
        """
        starts = np.flatnonzero(self.step)
        starts = starts[self.t[starts + 1] > self.t[starts]]
        t0 = self.t[starts]
        pos = np.searchsorted(t0, times, side="right") - 1
        pos = np.clip(pos, 0, len(starts) - 1)
        idx = starts[pos]
        return idx, times - self.t[idx], self.t[idx + 1] - self.t[idx]

    def configurations(self, model: pin.Model, times: np.ndarray,
                       acc: np.ndarray | None = None) -> np.ndarray:
        """Dense configurations at ``times``: Hermite curves in the chart of each step.

        Cubic (``q`` and ``v`` at both ends); quintic when the accelerations at the nodes
        ``acc`` (M, nv) are given (then also ``dv/dt`` matches at both ends).
        """
        idx, s, h = self.locate(times)
        u = (s / h)[:, None]
        hh = h[:, None]
        sigma, k1, k0 = self.sigma[idx], self.k_end[idx], self.v[idx]
        if acc is None:
            xi = (u * (1 - u) ** 2 * hh * k0 + u * u * (3 - 2 * u) * sigma
                  + u * u * (u - 1) * hh * k1)
        else:
            a0 = acc[idx]
            starts = np.flatnonzero(self.step)  # the end curvature, once per step
            end_rate = np.zeros_like(self.v)
            end_rate[starts] = _dexp_inv_rate(self.sigma[starts], self.k_end[starts],
                                              self.v[starts + 1], acc[starts + 1])
            a1 = end_rate[idx]
            u2, u3 = u * u, u * u * u
            w = 1 - u
            # quintic Hermite basis on [0, 1] (value, slope, curvature at both ends)
            b10 = u * w ** 3 * (1 + 3 * u)
            b20 = 0.5 * u2 * w ** 3
            b01 = u3 * (10 - 15 * u + 6 * u2)
            b11 = u3 * w * (3 * u - 4)
            b21 = 0.5 * u3 * w * w
            xi = (b10 * hh * k0 + b20 * hh * hh * a0 + b01 * sigma + b11 * hh * k1
                  + b21 * hh * hh * a1)
        return integrate_many(model, self.q[idx], xi)

    def hermite(self, values: np.ndarray, rates: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Cubic Hermite interpolation of node ``values`` with their time ``rates``."""
        idx, s, h = self.locate(times)
        u = (s / h)[:, None]
        hh = h[:, None]
        y0, y1, d0, d1 = values[idx], values[idx + 1], rates[idx], rates[idx + 1]
        return ((1 + 2 * u) * (1 - u) ** 2 * y0 + u * (1 - u) ** 2 * hh * d0
                + u * u * (3 - 2 * u) * y1 + u * u * (u - 1) * hh * d1)

    def spline(self, values: np.ndarray, jumps: Sequence[int] | None = None,
               extra: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
               ) -> PiecewiseCubic:
        """Cubic splines (not-a-knot) of node ``values`` (M, d), one per segment.

        The steps ``jumps`` (default: :meth:`jumps` of ``values``) are straight lines, the
        splines end on either side of them. ``extra = (steps, times, values)``: also
        through these values (K, d) at these times (K,) [s] inside the steps ``steps``
        (K,) (node index of their start; in time order, none in a jump's step).
        """
        jumps = self.jumps(values) if jumps is None else list(jumps)
        if extra is None or not len(extra[0]):
            return PiecewiseCubic.through(self, values, jumps)
        steps, times, extra_values = extra
        knots, node_pos, extra_pos = self.knots(steps, times)
        merged = np.empty((len(knots.t), values.shape[1]))
        merged[node_pos] = values
        merged[extra_pos] = extra_values
        return PiecewiseCubic.through(knots, merged, [int(node_pos[i]) for i in jumps])

    def midpoint_steps(self, jumps: Sequence[int] = ()) -> np.ndarray:
        """Node index of the start of each step that may get knots inside it (increasing).

        Every step longer than a few ulps in a segment of two steps or more (a segment of
        one step is a straight line: e.g. the smallest step taken over an unannounced
        jump), but the ``jumps``.
        """
        m = len(self.t)
        if m < 3:
            return np.zeros(0, dtype=int)
        step = self.step[:-1].copy()
        step[np.asarray(jumps, dtype=int)] = False
        before = np.concatenate([[False], self.step[:-2]])
        after = self.step[1:]  # the step's end starts another step of the segment
        mid = 0.5 * (self.t[:-1] + self.t[1:])  # strictly inside (not a step of an ulp)
        return np.flatnonzero(step & (before | after) & (mid > self.t[:-1]) & (mid < self.t[1:]))

    def knots(self, steps: np.ndarray, times: np.ndarray) -> tuple[Knots, np.ndarray, np.ndarray]:
        """The nodes and more knots at ``times`` [s] inside ``steps`` (in time order).

        Returns the knots and the positions (among them) of the nodes (M,) and of the
        others (K,).
        """
        steps = np.asarray(steps, dtype=int)
        m = len(self.t)
        node_pos = np.arange(m) + np.searchsorted(steps, np.arange(m))
        extra_pos = steps + np.arange(len(steps)) + 1
        t = np.empty(m + len(steps))
        t[node_pos] = self.t
        t[extra_pos] = times
        step = np.ones(len(t), dtype=bool)
        step[node_pos] = self.step
        return Knots(t, step), node_pos, extra_pos

    def jumps(self, values: np.ndarray) -> list[int]:
        """The steps (node index of their start) across which node ``values`` (M, d) jump.

        A right-hand side that jumps where no breakpoint says so (a load given as a plain
        function of time) makes the step control shrink the steps around the jump until
        one tiny step holds it. A spline through such nodes rings (measured: 0.18 N·m of
        overshoot for a 0.13 N·m torque jump); the step is found as the one whose slope
        is :data:`JUMP_RATIO` times both neighbours' (a smooth function's slopes change
        by about its curvature times the step) and the column's range over the duration
        (a smooth column's neighbouring slope can be ~0 at a turning point), and whose
        change is at least :data:`JUMP_SIZE` of the column's range (and of a millionth of
        its largest magnitude: a constant with rounding noise does not jump).
        """
        m = len(self.t)
        if m < 4:
            return []
        h = np.diff(self.t)
        dy = np.abs(np.diff(values, axis=0))
        size = JUMP_SIZE * np.maximum(values.max(axis=0) - values.min(axis=0),
                                      JUMP_SIZE * np.abs(values).max(axis=0))
        step = self.step
        candidates = np.flatnonzero((dy > size).any(axis=1) & step[:-1] & (h > 0))
        if not len(candidates):
            return []
        slope = dy / np.where(h > 0, h, np.inf)[:, None]
        # the slope of a column's whole range over the whole time: a neighbour's slope is
        # measured against at least that (next to a turning point, or with one neighbour
        # at a segment's end, a smooth column's neighbouring slope can be ~0)
        span = float(self.t[-1] - self.t[0])
        floor = (values.max(axis=0) - values.min(axis=0)) / span if span > 0 \
            else np.zeros(values.shape[1])
        # the neighbouring steps of every candidate at once (a step without a neighbour in
        # its segment counts as the floor; a segment of one step has no jump)
        has_left = (candidates > 0) & step[candidates - 1]
        has_right = (candidates + 1 < m - 1) & step[np.minimum(candidates + 1, m - 1)]
        left = np.where(has_left[:, None], slope[candidates - 1], floor)
        right = np.where(has_right[:, None], slope[np.minimum(candidates + 1, m - 2)], floor)
        near = np.maximum(floor, np.maximum(left, right))
        hit = ((dy[candidates] > size) & (slope[candidates] > JUMP_RATIO * near)).any(axis=1)
        return candidates[hit & (has_left | has_right)].tolist()


@dataclass
class Knots:
    """Knots of piecewise cubics: times (K,) [s] and whether a piece starts at each (K,).

    The nodes' ``t`` and ``step`` (a breakpoint twice), with more knots between them
    (:meth:`Nodes.knots`); what :meth:`PiecewiseCubic.through` needs of :class:`Nodes`.
    """

    t: np.ndarray
    step: np.ndarray


#: A step whose slope is this many times both neighbouring steps' holds a jump
#: (:meth:`Nodes.jumps`).
JUMP_RATIO = 1e3
#: ... if its change is at least this share of the values' range.
JUMP_SIZE = 1e-6


def not_a_knot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Coefficients (4, n-1, d) of the not-a-knot cubic spline through ``y`` (n, d) at ``x``.

    The spline of ``scipy.interpolate.CubicSpline(x, y, bc_type="not-a-knot")`` (the same
    ``c``, to rounding), without importing scipy: the slopes at the knots solve the
    tridiagonal continuity equations, whose first and last rows (the third derivative
    continuous across the second and the second-to-last knot) are first folded into their
    neighbours, so that the rest is diagonally dominant and solved without pivoting.
    Three points give the parabola through them. ``n ≥ 3``.
    """
    dx = np.diff(x)
    slope = np.diff(y, axis=0) / dx[:, None]
    n = len(x)
    if n == 3:  # the parabola (scipy's special case)
        a = np.array([[1.0, 1.0, 0.0], [dx[1], 2.0 * (dx[0] + dx[1]), dx[0]],
                      [0.0, 1.0, 1.0]])
        b = np.stack([2.0 * slope[0], 3.0 * (dx[0] * slope[1] + dx[1] * slope[0]),
                      2.0 * slope[1]])
        s = np.linalg.solve(a, b)
    else:
        # rows i = 0..n-1: lower[i] s[i-1] + diag[i] s[i] + upper[i] s[i+1] = rhs[i]
        diag = np.empty(n)
        lower = np.zeros(n)
        upper = np.zeros(n)
        rhs = np.empty((n,) + y.shape[1:])
        diag[1:-1] = 2.0 * (dx[:-1] + dx[1:])
        upper[1:-1] = dx[:-1]
        lower[1:-1] = dx[1:]
        rhs[1:-1] = 3.0 * (dx[1:, None] * slope[:-1] + dx[:-1, None] * slope[1:])
        d0, d1 = x[2] - x[0], x[-1] - x[-3]
        diag[0], upper[0] = dx[1], d0
        rhs[0] = ((dx[0] + 2.0 * d0) * dx[1] * slope[0] + dx[0] ** 2 * slope[1]) / d0
        diag[-1], lower[-1] = dx[-2], d1
        rhs[-1] = (dx[-1] ** 2 * slope[-2] + (2.0 * d1 + dx[-1]) * dx[-2] * slope[-1]) / d1
        # fold row 0 into row 1 (both have s0 with coefficients diag[0], lower[1]) and row
        # n-1 into row n-2: rows 1..n-2 then hold s1..s_{n-2} only
        f0 = lower[1] / diag[0]
        diag[1] -= f0 * upper[0]
        rhs[1] = rhs[1] - f0 * rhs[0]
        f1 = upper[-2] / diag[-1]
        diag[-2] -= f1 * lower[-1]
        rhs[-2] = rhs[-2] - f1 * rhs[-1]
        # Thomas on rows 1..n-2 (lower[1] and upper[n-2] no longer used), in Python floats
        # per column: numpy calls on rows of a few values cost more than the arithmetic
        # (the same operations, so the same bits)
        dg, lo, up = diag.tolist(), lower.tolist(), upper.tolist()
        columns = rhs.reshape(n, -1).T.tolist()
        cp = [0.0] * n
        cp[1] = up[1] / dg[1] if n > 3 else 0.0
        ms = [0.0] * n
        for i in range(2, n - 1):
            ms[i] = dg[i] - lo[i] * cp[i - 1]
            cp[i] = up[i] / ms[i]
        solved = []
        for col in columns:
            dp = [0.0] * n
            dp[1] = col[1] / dg[1]
            for i in range(2, n - 1):
                dp[i] = (col[i] - lo[i] * dp[i - 1]) / ms[i]
            sol = [0.0] * n
            sol[n - 2] = dp[n - 2]
            for i in range(n - 3, 0, -1):
                sol[i] = dp[i] - cp[i] * sol[i + 1]
            solved.append(sol)
        s = np.array(solved).T.reshape(rhs.shape)
        s[0] = (rhs[0] - upper[0] * s[1]) / diag[0]
        s[-1] = (rhs[-1] - lower[-1] * s[-2]) / diag[-1]
    t = (s[:-1] + s[1:] - 2.0 * slope) / dx[:, None]
    c = np.empty((4, n - 1) + y.shape[1:])
    c[0] = t / dx[:, None]
    c[1] = (slope - s[:-1]) / dx[:, None] - t
    c[2] = s[:-1]
    c[3] = y[:-1]
    return c


class PiecewiseCubic:
    """A piecewise cubic in time, evaluated fast at one time or vectorised at many.

    Pieces are closed on the left: at a segment break the later segment's piece is used,
    just before it the earlier one's.
    """

    def __init__(self, starts: np.ndarray, lengths: np.ndarray, coef: np.ndarray) -> None:
        self.starts = starts  # (P,) start time of each piece [s]
        self.lengths = lengths  # (P,) length of each piece [s]
        self.coef = coef  # (4, P, d) cubic coefficients, highest power first
        self._starts = starts.tolist()
        #: Jumps between splines (:meth:`Nodes.jumps`): ``(t_before, t_after, change)``.
        self.jumps: list[tuple[float, float, np.ndarray]] = []
        #: The knots it was made through, when kept (the plan's torques): times (K,) [s],
        #: values (K, d) and the joint rates there (K, nj), for the executability check.
        self.node_values: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    @classmethod
    def through(cls, nodes: Nodes | Knots, values: np.ndarray, jumps: Sequence[int] = ()
                ) -> PiecewiseCubic:
        """Cubic splines through ``values`` at the nodes (or knots), one per segment.

        The steps that start at the nodes ``jumps`` are straight lines between splines.
        """
        starts, lengths, coefs = [], [], []
        ends = sorted({int(i) for i in np.flatnonzero(~nodes.step)}
                      | {j for i in jumps for j in (int(i), int(i) + 1)})
        first = 0
        for last in ends:
            if last > first:
                t = nodes.t[first: last + 1]
                y = values[first: last + 1]
                if len(t) == 2:  # one step: a straight line
                    c = np.zeros((4, 1, values.shape[1]))
                    c[2, 0] = (y[1] - y[0]) / (t[1] - t[0])
                    c[3, 0] = y[0]
                else:
                    c = not_a_knot(t, y)
                starts.append(t[:-1])
                lengths.append(np.diff(t))
                coefs.append(c)
            first = last + 1 if not nodes.step[last] else last
        return cls(np.concatenate(starts), np.concatenate(lengths), np.concatenate(coefs, axis=1))

    @classmethod
    def from_samples(cls, t: np.ndarray, values: np.ndarray) -> PiecewiseCubic:
        """One cubic spline (not-a-knot) through samples ``values`` (N, d) at times ``t``."""
        if len(t) < 3:
            nodes_t = np.asarray(t, dtype=float)
            c = np.zeros((4, len(t) - 1, values.shape[1]))
            c[2] = np.diff(values, axis=0) / np.diff(nodes_t)[:, None]
            c[3] = values[:-1]
        else:
            c = not_a_knot(np.asarray(t, dtype=float), np.asarray(values, dtype=float))
        return cls(np.asarray(t[:-1], dtype=float), np.diff(t), c)

    def at(self, t: float) -> np.ndarray:
        """Value at one time ``t`` [s]."""
        i = max(bisect.bisect_right(self._starts, t) - 1, 0)
        d = t - self._starts[i]
        return np.array((d * d * d, d * d, d, 1.0)) @ self.coef[:, i]

    def integral(self, start_values: np.ndarray, end_values: np.ndarray,
                 times: np.ndarray) -> np.ndarray:
        """Piece-wise antiderivative that takes the given values at both ends of each piece.

        ``y(t) = y_s + ∫_s^t c + (t − s)/L · (y_e − y_s − ∫_s^e c)`` on a piece ``[s, e]``
        of length ``L``, with ``start_values``/``end_values`` (P, d): continuous, and its
        derivative is this cubic up to the (small) mismatch of the ends divided by ``L``
        (e.g. velocities consistent with accelerations).
        """
        i = np.maximum(np.searchsorted(self.starts, times, side="right") - 1, 0)
        c = self.coef[:, i]

        def primitive(d: np.ndarray) -> np.ndarray:
            return (((c[0] * d / 4 + c[1] / 3) * d + c[2] / 2) * d + c[3]) * d

        d = (times - self.starts[i])[:, None]
        length = self.lengths[i][:, None]
        y0 = start_values[i]
        return y0 + primitive(d) + (d / length) * (end_values[i] - y0 - primitive(length))

    def __call__(self, times: np.ndarray) -> np.ndarray:
        """Values at many times (N,) -> (N, d)."""
        i = np.maximum(np.searchsorted(self.starts, times, side="right") - 1, 0)
        d = (times - self.starts[i])[:, None]
        c = self.coef[:, i]
        return ((c[0] * d + c[1]) * d + c[2]) * d + c[3]


_FLAT: dict[int, tuple[pin.Model, bool]] = {}


def _flat_joints(model: pin.Model) -> bool:
    """Whether the joints after the free-flyer root all have nq = nv = 1."""
    known = _FLAT.get(id(model))
    if known is None or known[0] is not model:
        flat = (model.joints[1].shortname() == "JointModelFreeFlyer"
                and all(j.nq == 1 and j.nv == 1 for j in list(model.joints)[2:]))
        known = _FLAT[id(model)] = (model, flat)
    return known[1]


def integrate_many(model: pin.Model, q: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """``pin.integrate(model, q[k], xi[k])`` for every row, vectorised when it can be.

    A free-flyer root followed by one-degree-of-freedom joints (revolute, prismatic) is
    done with numpy: ``M · exp6(ξ)`` for the root (position, quaternion ``[x, y, z, w]``),
    a sum for the joints. Other models call Pinocchio row by row.
    """
    if len(q) == 0 or not _flat_joints(model):
        return np.array([pin.integrate(model, qk, xk) for qk, xk in zip(q, xi)]).reshape(
            len(q), model.nq)
    v, w = xi[:, :3], xi[:, 3:6]
    theta2 = np.einsum("ij,ij->i", w, w)
    theta = np.sqrt(theta2)
    small = theta < 1e-4
    th = np.where(small, 1.0, theta)
    # V(ω) v = v + a ω×v + b ω×(ω×v), series near zero
    a = np.where(small, 0.5 - theta2 / 24.0, (1.0 - np.cos(th)) / (th * th))
    b = np.where(small, 1.0 / 6.0 - theta2 / 120.0, (th - np.sin(th)) / (th * th * th))
    wv = cross(w, v)
    trans_local = v + a[:, None] * wv + b[:, None] * cross(w, wv)
    quat = q[:, 3:7]
    x, y, z, s = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    # rotate by the quaternion: t = 2 u×p, p' = p + s t + u×t
    u = quat[:, :3]
    tt = 2.0 * cross(u, trans_local)
    out = np.empty_like(q)
    out[:, :3] = q[:, :3] + trans_local + s[:, None] * tt + cross(u, tt)
    half = np.where(small, 0.5 - theta2 / 48.0, np.sin(0.5 * th) / th)
    dx, dy, dz = (half[:, None] * w).T
    dw = np.cos(0.5 * theta)
    out[:, 3] = s * dx + x * dw + y * dz - z * dy
    out[:, 4] = s * dy - x * dz + y * dw + z * dx
    out[:, 5] = s * dz + x * dy - y * dx + z * dw
    out[:, 6] = s * dw - x * dx - y * dy - z * dz
    out[:, 3:7] /= np.linalg.norm(out[:, 3:7], axis=1)[:, None]
    out[:, 7:] = q[:, 7:] + xi[:, 6:]
    for k in np.flatnonzero(theta > 3.0):  # turns near π: Pinocchio's quaternion sign
        out[k] = pin.integrate(model, q[k], xi[k])
    return out


def _dexp_inv_rate(sigma: np.ndarray, sigma_dot: np.ndarray, v: np.ndarray,
                   a: np.ndarray) -> np.ndarray:
    """``d/dt dexp⁻¹(σ) v`` for ``σ̇``, ``v̇ = a`` (row-wise, series of :func:`dexp_inv`)."""
    sv = bracket_rows(sigma, v)
    rate = bracket_rows(sigma_dot, v) + bracket_rows(sigma, a)  # d/dt [σ, v] (used twice)
    return a + 0.5 * rate + (bracket_rows(sigma_dot, sv) + bracket_rows(sigma, rate)) / 12.0


def ladder(h: float, dt: float) -> float:
    """The largest step ``dt · 2^(k/16)`` (k integer) not above ``h`` [s].

    The error control picks its steps on this ladder, so that two computations of the same
    run that differ only by rounding (a batch advanced together, another LAPACK) take the
    same steps and give the same results to rounding, not to the tolerance.
    """
    return dt * 2.0 ** (math.floor(math.log2(h / dt) * _RUNGS) / _RUNGS)


def segments(duration: float, breakpoints: Sequence[float]) -> list[tuple[float, float]]:
    """Split ``[0, duration]`` at the breakpoints strictly inside it."""
    inner = sorted({float(b) for b in breakpoints if 0.0 < b < duration})
    edges = [0.0, *inner, float(duration)]
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]


#: Batched right-hand side: (runs, q, y, t, stage) -> (v, dy/dt), rows in the order of
#: ``runs``; ``stage`` is "mid" or "end" for the stages of a step (all running runs, in
#: order), None for the start of a segment (any subset).
BatchRhs = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, "str | None"],
                    tuple[np.ndarray, np.ndarray]]
#: Called on accepted nodes: (runs, rows, t_eval, q, y, v, f, start, stage); ``rows`` are
#: the positions of ``runs`` among the runs of the last stage evaluation.
BatchNodeHook = Callable[..., None]


class CubicBank:
    """Many :class:`PiecewiseCubic` (one per run) evaluated at one time per row at once.

    Same pieces as each cubic's :meth:`PiecewiseCubic.at` (closed on the left, the first
    piece before the start).
    """

    def __init__(self, cubics: Sequence[PiecewiseCubic]) -> None:
        self.first = np.cumsum([0] + [len(c.starts) for c in cubics])
        self.starts = np.concatenate([c.starts for c in cubics])
        self.coef = np.concatenate([c.coef for c in cubics], axis=1)  # (4, P, d)
        span = max(float(c.starts[-1] + c.lengths[-1]) for c in cubics)
        self.span = 2.0 * max(span, 1.0)
        self.keys = np.concatenate([i * self.span + c.starts for i, c in enumerate(cubics)])
        self._first = self.first.tolist()
        self._starts = [c.starts.tolist() for c in cubics]
        self._flat_starts = self.starts.tolist()
        self._pieces_lists: list[list[tuple[float, ...]]] | None = None  # (see rows())

    def rows(self, runs: Sequence[int], t: Sequence[float]) -> list[list[float]]:
        """:meth:`__call__` in Python floats: the values of the cubics of ``runs`` at ``t`` [s].

        The same pieces and operations, so the same bits, without numpy calls on a few
        values (a zero-order hold's stage times, :func:`integrate_runs` with ``"dp54"``).
        """
        pieces = self._pieces_lists
        if pieces is None:  # per piece, per component: its four coefficients
            pieces = self._pieces_lists = [
                [tuple(col) for col in piece] for piece in self.coef.transpose(1, 2, 0).tolist()]
        first, starts, flat = self._first, self._starts, self._flat_starts
        out = []
        for r, tk in zip(runs, t):
            i = first[r] + max(bisect.bisect_right(starts[r], tk) - 1, 0)
            d = tk - flat[i]
            out.append([((c0 * d + c1) * d + c2) * d + c3 for c0, c1, c2, c3 in pieces[i]])
        return out

    def __call__(self, runs: np.ndarray, t: np.ndarray, few: int = 4) -> np.ndarray:
        """Values (K, d) of the cubics of ``runs`` (K,) at the times ``t`` (K,) [s].

        Up to ``few`` rows, the piece of each is found by bisection, else vectorised (the
        same pieces).
        """
        if len(runs) <= few:  # a few rows: the piece of each by bisection (as the cubic's at())
            first, starts = self._first, self._starts
            idx = np.array([first[r] + max(bisect.bisect_right(starts[r], tk) - 1, 0)
                            for r, tk in zip(runs.tolist(), t.tolist())], dtype=int)
        else:
            idx = self._pieces(runs, t)
        d = (t - self.starts[idx])[:, None]
        c = self.coef[:, idx]
        return ((c[0] * d + c[1]) * d + c[2]) * d + c[3]

    def _pieces(self, runs: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The piece of each row, vectorised."""
        lo, hi = self.first[runs], self.first[runs + 1] - 1
        idx = np.searchsorted(self.keys, runs * self.span + t, side="right") - 1
        idx = np.clip(idx, lo, hi)
        # the key rounds at the ulp of run·span: settle the piece with exact comparisons
        idx = np.where((t < self.starts[idx]) & (idx > lo), idx - 1, idx)
        nxt = np.minimum(idx + 1, hi)
        return np.where((nxt > idx) & (t >= self.starts[nxt]), nxt, idx)


class _NodeStore:
    """Nodes of many runs, one list per field and run (rows of the batch's fresh arrays)."""

    _FIELDS = ("t", "t_eval", "q", "v", "y", "f", "sigma", "k_end", "step")

    def __init__(self, n_runs: int, nv: int) -> None:
        self.lists = {name: [[] for _ in range(n_runs)] for name in self._FIELDS}
        self._zero = np.zeros(nv)

    def count(self, run: int) -> int:
        """Nodes of one run so far."""
        return len(self.lists["t"][run])

    def push(self, runs: np.ndarray, t: np.ndarray, t_eval: np.ndarray, q: np.ndarray,
             y: np.ndarray, v: np.ndarray, f: np.ndarray) -> None:
        """Append one node to each of ``runs`` (a step starts there until told otherwise).

        The rows are kept as views: the arrays must not change afterwards.
        """
        L, zero = self.lists, self._zero
        for j, (i, tj, tej) in enumerate(zip(runs.tolist(), t.tolist(), t_eval.tolist())):
            L["t"][i].append(tj)
            L["t_eval"][i].append(tej)
            L["q"][i].append(q[j])
            L["y"][i].append(y[j])
            L["v"][i].append(v[j])
            L["f"][i].append(f[j])
            L["sigma"][i].append(zero)
            L["k_end"][i].append(zero)
            L["step"][i].append(True)

    def set_last(self, name: str, runs: np.ndarray, value: np.ndarray | bool) -> None:
        """Set a field of the last node of each of ``runs`` (rows of ``value``, or one value)."""
        lists = self.lists[name]
        if isinstance(value, bool):
            for i in runs.tolist():
                lists[i][-1] = value
        else:
            for j, i in enumerate(runs.tolist()):
                lists[i][-1] = value[j]

    def set_steps(self, runs: np.ndarray, sigma: np.ndarray, k_end: np.ndarray) -> None:
        """Set ``sigma`` and ``k_end`` of the last node of each of ``runs`` (rows of both)."""
        sigmas, ends = self.lists["sigma"], self.lists["k_end"]
        for j, i in enumerate(runs.tolist()):
            sigmas[i][-1] = sigma[j]
            ends[i][-1] = k_end[j]

    def last(self, name: str, runs: np.ndarray) -> np.ndarray:
        """A field of the last node of each of ``runs``."""
        lists = self.lists[name]
        return np.array([lists[i][-1] for i in runs.tolist()])

    def nodes(self, run: int, nq: int, nv: int, ny: int, evaluations: int,
              rejected: int) -> Nodes:
        """The nodes of one run."""
        L = self.lists
        width = {"q": nq, "v": nv, "y": ny, "f": ny, "sigma": nv, "k_end": nv}
        out = {name: np.array(L[name][run], dtype=bool if name == "step" else float)
               for name in self._FIELDS}
        for name, w in width.items():
            out[name] = out[name].reshape(len(L["t"][run]), w)
        return Nodes(**out, evaluations=evaluations, rejected=rejected)


def integrate_runs(
    model: pin.Model,
    q0: np.ndarray,
    y0: np.ndarray,
    duration: float,
    rhs: BatchRhs,
    errors: Sequence[ErrorScale],
    tol: float | None,
    dt: float,
    max_step: float,
    breakpoints: Sequence[Sequence[float]],
    failed: dict[int, BaseException],
    on_nodes: BatchNodeHook | None = None,
    what: str = "integration",
    prefetch: Callable[..., None] | None = None,
    estimate: str = "embedded",
    progress: Callable[[int], None] | None = None,
    max_steps: int | None = None,
    deadline: float | None = None,
) -> list[Nodes | None]:
    """Integrate many runs of one model at once, in lock-step (a single run: a batch of one).

    Args:
        model: Pinocchio model (shared by the runs).
        q0: Initial configurations (N, nq).
        y0: Initial vector states (N, ny).
        duration: End time [s] (all runs).
        rhs: Batched right-hand side (see :data:`BatchRhs`); it records a run's exception in
            ``failed`` instead of raising.
        errors: Per run, the size [m] of a step's error (:class:`ErrorScale`).
        tol: Target error over the duration [m]; ``None`` for fixed steps of ``dt``.
        dt: Output step [s].
        max_step: Largest internal step [s] (with step doubling: largest half step).
        breakpoints: Per run, the times where its right-hand side may jump [s].
        failed: Run index -> the exception that stopped it (filled by the callbacks and by
            the integrator itself: :class:`NonFiniteError`, :class:`StepSizeError`).
        on_nodes: Called on accepted nodes (see :data:`BatchNodeHook`).
        what: Name for error messages.
        prefetch: Called before each step with the running runs and their stage times
            (mid, end); with ``"dp54"``, with the runs and the tuple of the six stage-time
            arrays (N,) that the step then hands to ``rhs`` (the same objects).
        estimate: ``"embedded"`` or ``"doubling"`` (step doubling; without ``on_nodes``
            and ``prefetch``), see the module's description.
        progress: Called every few steps (and at the end) with the number of output
            samples (of step ``dt``) the slowest run has covered.
        max_steps: Largest number of internal and rejected steps of a run (a doubled
            step counts two); ``None``: no limit. Once :data:`PACE_AFTER` steps are
            taken, a run whose steps so far would need more than that for the duration
            also stops (:func:`over_pace`). Not checked with fixed steps (their number is
            known beforehand).
        deadline: ``time.monotonic()`` [s] at which the runs still going stop.

    Returns:
        Per run its :class:`Nodes`, or ``None`` if it failed (a crossed limit:
        :class:`WorkLimitError` in ``failed``).
    """
    n_runs, nv = len(q0), model.nv
    fixed = tol is None
    if estimate not in ESTIMATES:
        raise ValueError(f"estimate must be one of {', '.join(ESTIMATES)}, got {estimate!r}")
    doubling = estimate == "doubling" and not fixed
    dp54 = estimate == "dp54" and not fixed
    if doubling and (on_nodes is not None or prefetch is not None):
        raise ValueError("integrate_runs: step doubling takes no on_nodes or prefetch")
    if dp54 and on_nodes is not None:
        raise ValueError("integrate_runs: estimate 'dp54' takes no on_nodes")
    h_cap = 2.0 * max_step if doubling else max_step  # a doubled step is two internal steps
    parts = [[(0.0, float(duration))] if fixed else segments(duration, bp) for bp in breakpoints]
    store = _NodeStore(n_runs, nv)
    evaluations = np.zeros(n_runs, dtype=int)
    rejected = np.zeros(n_runs, dtype=int)

    def count(ids: np.ndarray, k: int) -> None:
        """``k`` more evaluations for the runs ``ids`` (all runs: no fancy indexing)."""
        if len(ids) == n_runs:  # (runs is then arange(n_runs))
            np.add(evaluations, k, out=evaluations)
        else:
            evaluations[ids] += k
    unit = 2 if doubling else 1  # internal steps per attempt (max_steps)
    limited = max_steps is not None and not fixed
    h_min = 1e-6 * dt
    # state of the running runs (rows), run ids in `runs`
    runs = np.arange(n_runs)
    all_rows = np.arange(n_runs)  # the rows 0..K-1 of the running runs
    q = np.array(q0, dtype=float)
    y = np.array(y0, dtype=float)
    seg = np.zeros(n_runs, dtype=int)
    a_seg = np.array([p[0][0] for p in parts])
    b_seg = np.array([p[0][1] for p in parts])
    t = a_seg.copy()
    # per running row, Python values (the step control's loop reads and writes them)
    h = [dt if fixed else min(h_cap, 4.0 * dt)] * n_runs  # the next step [s]
    forced = [0] * n_runs  # smallest steps in a row
    forced_next = [False] * n_runs  # the next step is the smallest, taken whatever its error
    scales = list(errors)  # of the running rows
    for scale in scales:
        if len(scale._y) != y0.shape[1]:
            raise ValueError(f"ErrorScale.y_scale has {len(scale._y)} entries for a state "
                             f"of {y0.shape[1]}")
    shown = 0  # iterations at the last progress report
    iterations = 0  # attempts of each running run (its pace is checked every 16)
    k_fixed = 0
    n_fixed = int(round(duration / dt)) if fixed else 0

    def push(rows: np.ndarray, t_: np.ndarray, te: np.ndarray, q_: np.ndarray,
             y_: np.ndarray, v_: np.ndarray, f_: np.ndarray, start: bool,
             stage: str | None, stage_rows: np.ndarray) -> None:
        ids = runs if rows is all_rows else runs[rows]
        # one sum says all is finite (or it overflowed: then the check); a few values in
        # Python floats
        total = (sum(v_.ravel().tolist()) + sum(f_.ravel().tolist()) if v_.size <= 64
                 else np.add.reduce(v_, None) + np.add.reduce(f_, None))
        if not math.isfinite(total):
            bad = ~(np.isfinite(v_).all(axis=1) & np.isfinite(f_).all(axis=1))
            for j in np.flatnonzero(bad):
                failed.setdefault(int(ids[j]), NonFiniteError(
                    f"non-finite state in the {what} at t = {te[j]:.4f} s "
                    f"(node {store.count(int(ids[j]))})"))
        store.push(ids, t_, te, q_, y_, v_, f_)
        if on_nodes is not None:
            on_nodes(ids, stage_rows, te, q_, y_, v_, f_, start, stage)

    def start_segments(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if len(rows) == len(runs):  # every row, in order: the arrays themselves
            ids, q_, y_, a_ = runs, q, y, a_seg.copy()
        else:
            ids, q_, y_, a_ = runs[rows], q[rows], y[rows], a_seg[rows]
        v_, f_ = rhs(ids, q_, y_, a_, None)
        count(ids, 1)
        push(rows, a_, a_, q_, y_, v_, f_, True, None, rows)
        return v_, f_

    v1, f1 = start_segments(np.arange(n_runs))

    def keep_rows(keep: np.ndarray) -> None:
        """Drop the rows of the runs that finished or failed from the running state."""
        nonlocal runs, q, y, v1, f1, t, h, seg, a_seg, b_seg, forced, forced_next, scales
        runs, q, y, v1, f1, t = (x[keep] for x in (runs, q, y, v1, f1, t))
        seg, a_seg, b_seg = seg[keep], a_seg[keep], b_seg[keep]
        kept = np.flatnonzero(keep).tolist()
        h, forced, forced_next = ([x[k] for k in kept] for x in (h, forced, forced_next))
        scales = [scales[k] for k in kept]

    def rk4(ids: np.ndarray, q_: np.ndarray, y_: np.ndarray, v_: np.ndarray, f_: np.ndarray,
            h_: np.ndarray, t_mid_: np.ndarray, t_end_: np.ndarray) -> tuple:
        """One RKMK4 step of the rows: (σ, Δy, k4, f4)."""
        half, sixth = 0.5 * h_, h_ / 6.0  # (0.5 * h * v is (0.5 * h) * v: the same bits)
        s2 = half * v_
        v2, f2 = rhs(ids, integrate_rows(model, q_, s2), y_ + half * f_, t_mid_, "mid")
        k2 = dexp_inv_rows(s2, v2)
        s3 = half * k2
        v3, f3 = rhs(ids, integrate_rows(model, q_, s3), y_ + half * f2, t_mid_, "mid")
        k3 = dexp_inv_rows(s3, v3)
        s4 = h_ * k3
        v4, f4 = rhs(ids, integrate_rows(model, q_, s4), y_ + h_ * f3, t_end_, "end")
        k4 = dexp_inv_rows(s4, v4)
        sigma_ = sixth * (v_ + 2.0 * k2 + 2.0 * k3 + k4)
        dy = sixth * (f_ + 2.0 * f2 + 2.0 * f3 + f4)
        return sigma_, dy, k4, f4

    def dormand_prince(ids: np.ndarray, q_: np.ndarray, y_: np.ndarray, v_: np.ndarray,
                       f_: np.ndarray, h_: np.ndarray, t_: np.ndarray, t_end_: np.ndarray
                       ) -> tuple:
        """One Dormand-Prince 5(4) RKMK step of the rows (:data:`DP54_A`).

        Returns ``(σ, Δy, q_new, v_new, f_new, k_new, e_q, e_y)``: the fifth-order step,
        the state it reaches with its rates there (the seventh stage, at ``t_end_``) and
        ``dexp⁻¹(σ) v_new``, and the estimate of the embedded fourth-order error.
        """
        hc_ = h_[:, None]
        t_l, h_l = t_.tolist(), h_.tolist()  # (Python floats: the same IEEE operations)
        times = tuple(t_end_ if c == 1.0 else np.array([a + c * b for a, b in zip(t_l, h_l)])
                      for c in DP54_C)
        if prefetch is not None:
            prefetch(ids, times)
        # sums[i]: Σ_j w_ij [k_j | f_j] of stage i + 2 (i < 6) and of the error (i = 6), each
        # rate added as soon as it is known, so in stage order element by element: the
        # additions of np.add.reduce over the stages (each row gets the bits it gets alone)
        sums = _DP54_COLUMNS[0] * np.concatenate((v_, f_), axis=1)
        q_s = v_s = f_s = k_s = s_ = d_ = None
        for i, (c, t_s) in enumerate(zip(DP54_C, times)):
            sd = sums[i] * hc_
            s_, d_ = sd[:, :nv], sd[:, nv:]
            q_s = integrate_rows(model, q_, s_)
            v_s, f_s = rhs(ids, q_s, y_ + d_, t_s, "end" if c == 1.0 else "mid")
            rate = dexp_inv_rows(s_, v_s, f_s)  # [k | f] of the stage
            k_s = rate[:, :nv]
            sums[i + 1:] += _DP54_COLUMNS[i + 1] * rate
        err = sums[6] * hc_
        return s_, d_, q_s, v_s, f_s, k_s, err[:, :nv], err[:, nv:]

    while True:
        if progress is not None and len(runs):
            shown += 1
            if shown % 10 == 0:
                progress(int(float(t.min()) / dt + 1e-9) + 1)
        # drop the runs that failed
        if failed:
            keep = np.array([int(r) not in failed for r in runs], dtype=bool)
            if not keep.all():
                keep_rows(keep)
        if len(runs) == 0:
            break
        if deadline is not None and time.monotonic() > deadline:
            for j, i in enumerate(runs.tolist()):
                failed.setdefault(i, _limit_error(what, "timeout", float(t[j]),
                                                  unit * iterations, float(h[j]), duration,
                                                  max_steps))
            continue
        # every running run attempts one step per iteration, and all start together:
        # each has taken `unit * iterations` internal and rejected steps
        iterations += 1
        if limited:
            steps = unit * iterations
            if steps > max_steps or (iterations % 16 == 0 and steps >= PACE_AFTER):
                stopped = False
                for j, (i, t_j) in enumerate(zip(runs.tolist(), t.tolist())):
                    if steps > max_steps or over_pace(steps, t_j, duration, max_steps):
                        kind = "max_steps" if steps > max_steps else "pace"
                        failed.setdefault(i, _limit_error(what, kind, t_j, steps, float(h[j]),
                                                          duration, max_steps))
                        stopped = True
                if stopped:  # (the others attempt this step in the next iteration)
                    iterations -= 1
                    continue
        if fixed:
            t_next = np.full(len(runs), duration if k_fixed + 1 == n_fixed else (k_fixed + 1) * dt)
            hh = t_next - t
            t_end = t_next
            t_mid = np.full(len(runs), (k_fixed + 0.5) * dt)
        else:  # row by row in Python floats (the same operations as numpy's, fewer calls)
            rows_h, rows_next, rows_end, rows_mid = [], [], [], []
            for h_j, t_j, a_j, b_j in zip(h, t.tolist(), a_seg.tolist(), b_seg.tolist()):
                h_j = min(h_j, h_cap)
                if t_j + h_j >= b_j - 1e-9 * h_j:  # the segment's end is within reach
                    h_j = b_j - t_j
                elif t_j + 2.0 * h_j > b_j:  # two halves instead of a step and a sliver
                    h_j = 0.5 * (b_j - t_j)
                t_n = b_j if t_j + h_j >= b_j else t_j + h_j
                rows_h.append(h_j)
                rows_next.append(t_n)
                rows_end.append(math.nextafter(b_j, a_j) if t_n == b_j else t_n)
                rows_mid.append(t_j + 0.5 * h_j)
            hh, t_next, t_end, t_mid = np.array((rows_h, rows_next, rows_end, rows_mid))
        if prefetch is not None and not dp54:
            prefetch(runs, t_mid, t_end)
        ids = runs
        hc = hh[:, None]
        if doubling:  # two half steps kept, the whole step compared
            half = 0.5 * hc
            sig_a, dy_a = rk4(ids, q, y, v1, f1, half, t + 0.25 * hh, t_mid)[:2]
            q_a, y_a = integrate_rows(model, q, sig_a), y + dy_a
            v_a, f_a = rhs(ids, q_a, y_a, t_mid, "end")
            sig_w, dy_w = rk4(ids, q, y, v1, f1, hc, t_mid, t_end)[:2]  # compared only
            sigma, dy_b = rk4(ids, q_a, y_a, v_a, f_a, half, t + 0.75 * hh, t_end)[:2]
            q_new, y_new = integrate_rows(model, q_a, sigma), y_a + dy_b
            v5, f5 = rhs(ids, q_new, y_new, t_end, "end")
            count(ids, 11)
            k5 = dexp_inv_rows(sigma, v5)
            k_a = dexp_inv_rows(sig_a, v_a)
        elif dp54:  # the seventh stage is the new state's (FSAL)
            sigma, dy, q_new, v5, f5, k5, e_q, e_y = dormand_prince(ids, q, y, v1, f1, hh, t,
                                                                    t_end)
            y_new = y + dy
            count(ids, 6)
        else:
            sigma, dy, k4, f4 = rk4(ids, q, y, v1, f1, hc, t_mid, t_end)
            q_new, y_new = integrate_rows(model, q, sigma), y + dy
            v5, f5 = rhs(ids, q_new, y_new, t_end, "end")
            count(ids, 4)
            k5 = dexp_inv_rows(sigma, v5)
        if len(all_rows) != len(runs):
            all_rows = np.arange(len(runs))
        if fixed:
            was_l = [False] * len(runs)
            h_next = h
        else:
            if doubling:
                e_q = (compose_rows(sig_a, sigma) - sig_w) / 15.0
                e_y = ((dy_a + dy_b) - dy_w) / 15.0
            elif dp54:
                pass  # (from the step)
            else:
                e_q = (hc / 6.0) * (k4 - k5)
                e_y = (hc / 6.0) * (f4 - f5)
            # the step size control, row by row in Python floats (a few numpy calls per row
            # cost more than the arithmetic; for 64 rows it is ~5 % of an iteration)
            errs = [scale(eq, ey, tn) for scale, eq, ey, tn in
                    zip(scales, e_q.tolist(), e_y.tolist(), t_next.tolist())]
            hh_l, forced_l, fn_l = hh.tolist(), forced, forced_next  # (the lists, updated)
            accept_l, was_l, h_next_l, low = [], [], [], []
            for j, err in enumerate(errs):
                h_j = hh_l[j]
                allowed = tol * h_j / duration  # error per unit step
                finite = math.isfinite(err)
                ratio = _GROW if err == 0 else _SAFETY * (allowed / err) ** 0.25
                if err <= allowed or (fn_l[j] and finite):
                    accept_l.append(True)
                    was_l.append(fn_l[j])
                    if not fn_l[j]:
                        forced_l[j] = 0
                    fn_l[j] = False
                    h_next_l.append(ladder(h_j * min(_GROW, ratio), dt))
                    continue
                accept_l.append(False)
                was_l.append(False)
                rejected[runs[j]] += 1
                h_j = ladder(h_j * (max(_SHRINK, ratio) if finite else _SHRINK), dt)
                if h_j < h_min:
                    if not finite:
                        failed.setdefault(int(runs[j]), NonFiniteError(
                            f"non-finite state in the {what} after t = {t[j]:.4f} s"))
                    else:
                        # a jump the breakpoints do not know (e.g. a load given as a plain
                        # function): step over it with the smallest step, whose error is
                        # that step times the jump. Many such steps in a row: the rates
                        # grow without bound (a singularity), not a jump.
                        forced_l[j] += 1
                        if forced_l[j] > _MAX_FORCED:
                            failed.setdefault(int(runs[j]), StepSizeError(
                                f"{what}: step size {h_min:.3g} s too small at t = "
                                f"{t[j]:.4f} s (error {err:.3g} m vs. tolerance "
                                f"{allowed:.3g} m)", float(t[j]), h_min))
                        else:
                            h_j = h_min
                            fn_l[j] = True
                            low.append(j)
                h_next_l.append(h_j)
                hh_l[j] = h_j
            h_next = h_next_l
            if low:  # the smallest step becomes a segment of its own
                low_rows = np.array(low)
                store.set_last("step", runs[low_rows], False)
                push(low_rows, t[low_rows], store.last("t_eval", runs[low_rows]), q[low_rows],
                     y[low_rows], v1[low_rows], f1[low_rows], True, None, low_rows)
        every = fixed or all(accept_l)
        acc = all_rows if every else np.flatnonzero(accept_l)
        if every:  # every row: the same without fancy indexing
            if doubling:
                store.set_steps(runs, sig_a, k_a)
                push(all_rows, t_mid, t_mid, q_a, y_a, v_a, f_a, False, "end", all_rows)
            store.set_steps(runs, sigma, k5)
            # (rebound, never changed in place: the nodes keep views of these rows)
            q, y, v1, f1, t = q_new, y_new, v5, f5, t_next
            push(all_rows, t_next, t_end, q_new, y_new, v5, f5, False, "end", all_rows)
            wf = np.flatnonzero(was_l) if any(was_l) else ()
            if len(wf):  # the other end of the smallest step's own segment
                store.set_last("step", runs[wf], False)
                push(wf, t[wf], t_end[wf], q[wf], y[wf], v5[wf], f5[wf], True, "end", wf)
        elif len(acc):
            ids_acc = runs[acc]
            if doubling:  # the node between the half steps
                store.set_steps(ids_acc, sig_a[acc], k_a[acc])
                push(acc, t_mid[acc], t_mid[acc], q_a[acc], y_a[acc], v_a[acc], f_a[acc],
                     False, "end", all_rows[acc])
            store.set_steps(ids_acc, sigma[acc], k5[acc])
            q, y, v1, f1, t = q.copy(), y.copy(), v1.copy(), f1.copy(), t.copy()
            q[acc], y[acc], v1[acc], f1[acc] = q_new[acc], y_new[acc], v5[acc], f5[acc]
            t[acc] = t_next[acc]
            push(acc, t[acc], t_end[acc], q[acc], y[acc], v5[acc], f5[acc], False, "end",
                 all_rows[acc])
            wf = acc[np.array(was_l, dtype=bool)[acc]]
            if len(wf):  # the other end of the smallest step's own segment
                store.set_last("step", runs[wf], False)
                push(wf, t[wf], t_end[wf], q[wf], y[wf], v5[wf], f5[wf], True, "end", wf)
        if fixed:
            k_fixed += 1
            ended = all_rows if k_fixed == n_fixed else ()
        else:
            h = h_next
            # the rows at their segment's end (Python floats: fewer calls than numpy's)
            ended = [j for j, (t_j, b_j) in enumerate(zip(t.tolist(), b_seg.tolist()))
                     if t_j >= b_j]
            if len(ended):
                ended = all_rows if len(ended) == len(runs) else np.array(ended)
        if len(ended):
            all_ended = ended is all_rows  # (then without fancy indexing: a zero-order
            # hold ends a segment at every step)
            ended_runs = runs if all_ended else runs[ended]
            store.set_last("step", ended_runs, False)
            if all_ended:
                seg += 1
            else:
                seg[ended] += 1
            nxt = [(r, parts[i][k]) for r, i, k in zip(
                ended.tolist(), ended_runs.tolist(), (seg if all_ended else seg[ended]).tolist())
                if k < len(parts[i])]
            more = ended if len(nxt) == len(ended) else np.array([r for r, _ in nxt], dtype=int)
            if len(more):
                if more is all_rows:  # (fresh arrays: nothing else holds them)
                    a_seg = np.array([a for _, (a, _) in nxt], dtype=float)
                    b_seg = np.array([b for _, (_, b) in nxt], dtype=float)
                else:
                    a_seg[more] = [a for _, (a, _) in nxt]
                    b_seg[more] = [b for _, (_, b) in nxt]
                if len(more) == len(runs):  # every row starts its next segment
                    t = a_seg.copy()
                    v1, f1 = start_segments(more)
                else:
                    t, v1, f1 = t.copy(), v1.copy(), f1.copy()
                    t[more] = a_seg[more]
                    v1[more], f1[more] = start_segments(more)
            finished = np.setdiff1d(ended, more) if len(more) < len(ended) else ()
            if len(finished):
                keep = np.ones(len(runs), dtype=bool)
                keep[finished] = False
                keep_rows(keep)
    if progress is not None:
        progress(int(round(duration / dt)) + 1)
    return [None if i in failed else store.nodes(i, model.nq, nv, y0.shape[1],
                                                 int(evaluations[i]), int(rejected[i]))
            for i in range(n_runs)]


def integrate(
    model: pin.Model, q0: np.ndarray, y0: np.ndarray, duration: float, rhs: Rhs,
    error: ErrorScale, tol: float | None, dt: float, max_step: float,
    breakpoints: Sequence[float] = (), what: str = "integration", estimate: str = "embedded",
) -> Nodes:
    """One run from ``(q0, y0)`` over ``[0, duration]``: :func:`integrate_runs` of one.

    ``rhs(q, y, t) -> (v, dy/dt)`` of one state; the other arguments as there.

    Raises:
        StepSizeError: If the step size falls below a millionth of ``dt``.
        NonFiniteError: If the state becomes NaN or infinite.
    """
    failed: dict[int, BaseException] = {}

    def batch(runs: np.ndarray, q: np.ndarray, y: np.ndarray, t: np.ndarray,
              stage: str | None) -> tuple[np.ndarray, np.ndarray]:
        try:
            v, f = rhs(q[0], y[0], float(t[0]))
        except Exception as exc:
            failed.setdefault(0, exc)
            return np.full((1, model.nv), np.nan), np.full((1, len(y[0])), np.nan)
        return np.asarray(v, dtype=float)[None], np.asarray(f, dtype=float)[None]

    nodes = integrate_runs(model, np.asarray(q0, dtype=float)[None],
                           np.asarray(y0, dtype=float)[None], duration, batch, [error], tol,
                           dt, max_step, [breakpoints], failed, what=what, estimate=estimate)
    if failed:
        raise failed[0]
    return nodes[0]

