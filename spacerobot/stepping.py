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
  tangents composed, :func:`spacerobot.lie.compose`), so that it is rounded relative to
  the step. That is 11 evaluations for two nodes instead of 8, and about half the
  evaluations for the same tolerance, because the estimate is now of the error actually
  made. ``max_step`` bounds the half steps.
* **Error per unit step.** A step is accepted when ``‖e‖ ≤ tol · h / T``, so the errors of
  all steps add up to about ``tol`` over the duration ``T``; ``‖e‖`` is measured by the
  caller in metres at the end-effectors (see :class:`ErrorScale`: a rate error counts for
  the time left in the run).
* **Step ladder.** Step sizes are rounded down to ``dt · 2^(k/16)`` (:func:`ladder`): the
  same run computed twice with different rounding (runs advanced together by
  :mod:`spacerobot.lockstep`, another LAPACK) takes the same steps.
* **Breakpoints.** Times where a load or a reference changes phase (a step, a pulse, the
  end of an acceleration phase) end a segment: a node is placed there, the step ending
  there evaluates its last stage just before it (left limit) and the next one starts
  with the value just after it. No step jumps over a short pulse.
* **Dense output.** Between nodes, ``q`` is a cubic Hermite curve in the chart at the
  step's start (matching ``q`` and ``v`` at both ends) and vector quantities are cubic
  Hermite curves (value and rate at both ends) or cubic splines through the nodes of
  their segment: fourth order, like the steps.

``tol=None`` gives the fixed-step scheme (one step per output sample).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .errors import NonFiniteError, StepSizeError
from .lie import bracket_rows, compose, dexp_inv

#: Right-hand side: (q, y, t) -> (velocity, dy/dt).
Rhs = Callable[[np.ndarray, np.ndarray, float], tuple[np.ndarray, np.ndarray]]
#: Called on every accepted node: (t, q, y, v, f, segment_start).
NodeHook = Callable[[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool], None]

_SAFETY = 0.9
#: Error estimates of :func:`integrate`: the embedded formula, or step doubling.
ESTIMATES = ("embedded", "doubling")
#: Step sizes live on the ladder dt·2^(k/_RUNGS): rounding differences in an error
#: estimate (another BLAS, runs advanced together) then almost never change a step.
_RUNGS = 16
_MAX_FORCED = 50  # smallest steps in a row taken over unknown jumps before giving up
_GROW, _SHRINK = 4.0, 0.2


@dataclass
class ErrorScale:
    """Turns a step's error in ``(q, y)`` into an end-effector distance [m].

    Attributes:
        reach: Largest distance from the root to a tracked point [m]: angles [rad] are
            multiplied by it.
        y_scale: Per component of ``y``: metres per unit of error (e.g. the remaining
            duration [s] for a velocity error [m/s]), shape (ny,).
    """

    reach: float
    y_scale: np.ndarray
    duration: float | None = None

    def __call__(self, e_q: np.ndarray, e_y: np.ndarray, t: float = 0.0) -> float:
        """Size [m] of an error ``e_q`` (tangent, nv) and ``e_y`` (ny) made before ``t`` [s].

        With a ``duration``, ``y_scale`` is the factor at ``t = 0`` and shrinks with the
        time left, ``(duration − t) / duration``: a rate error made at ``t`` can only act
        for the rest of the run.
        """
        lin = max(abs(e_q[0]), abs(e_q[1]), abs(e_q[2]))
        rot = float(np.abs(e_q[3:]).max()) if len(e_q) > 3 else 0.0
        ey = float(np.abs(e_y * self.y_scale).max()) if len(e_y) else 0.0
        if self.duration is not None:
            ey *= max(0.0, self.duration - t) / self.duration
        rot *= self.reach
        if lin != lin or rot != rot or ey != ey:  # NaN wins (as np.maximum in lockstep)
            return math.nan
        return max(lin, rot, ey)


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

    def spline(self, values: np.ndarray) -> PiecewiseCubic:
        """Cubic splines (not-a-knot) of node ``values`` (M, d), one per segment."""
        return PiecewiseCubic.through(self, values)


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

    @classmethod
    def through(cls, nodes: Nodes, values: np.ndarray) -> PiecewiseCubic:
        """Cubic splines through ``values`` at the nodes, one per segment."""
        starts, lengths, coefs = [], [], []
        first = 0
        for last in np.flatnonzero(~nodes.step):
            t = nodes.t[first: last + 1]
            y = values[first: last + 1]
            if len(t) == 2:  # one step: a straight line
                c = np.zeros((4, 1, values.shape[1]))
                c[2, 0] = (y[1] - y[0]) / (t[1] - t[0])
                c[3, 0] = y[0]
            else:
                from scipy.interpolate import CubicSpline

                c = CubicSpline(t, y, axis=0, bc_type="not-a-knot").c
            starts.append(t[:-1])
            lengths.append(np.diff(t))
            coefs.append(c)
            first = last + 1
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
            from scipy.interpolate import CubicSpline

            c = CubicSpline(t, values, axis=0, bc_type="not-a-knot").c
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


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays (``np.cross`` without its overhead)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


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
    return (a + 0.5 * (bracket_rows(sigma_dot, v) + bracket_rows(sigma, a))
            + (bracket_rows(sigma_dot, sv)
               + bracket_rows(sigma, bracket_rows(sigma_dot, v) + bracket_rows(sigma, a)))
            / 12.0)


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


def integrate(
    model: pin.Model,
    q0: np.ndarray,
    y0: np.ndarray,
    duration: float,
    rhs: Rhs,
    error: Callable[[np.ndarray, np.ndarray, float], float],
    tol: float | None,
    dt: float,
    max_step: float,
    breakpoints: Sequence[float] = (),
    on_node: NodeHook | None = None,
    what: str = "integration",
    progress: Callable[[int], None] | None = None,
    prefetch: Callable[[Sequence[float]], None] | None = None,
    estimate: str = "embedded",
) -> Nodes:
    """Integrate from ``(q0, y0)`` over ``[0, duration]`` with RKMK4.

    Args:
        model: Pinocchio model.
        q0: Initial configuration.
        y0: Initial vector state.
        duration: End time [s].
        rhs: ``rhs(q, y, t) -> (v, dy/dt)``.
        error: Size [m] of a step's error ``(e_q, e_y)`` made before time ``t`` [s].
        tol: Target error over the whole duration [m]; ``None`` for fixed steps of ``dt``.
        dt: Output step [s]: the fixed step, and the first trial step otherwise.
        max_step: Largest internal step [s] (with step doubling: largest half step).
        breakpoints: Times where the right-hand side may change abruptly [s].
        on_node: Called on every accepted node (after its evaluation).
        what: Name for error messages.
        progress: Called every few nodes (and at the end) with the number of output
            samples (of step ``dt``) covered so far.
        prefetch: Called before each step with the times of its stages (midpoint, end;
            with step doubling quarter, midpoint, three quarters, end), so that
            time-dependent inputs can be evaluated for all at once.
        estimate: ``"embedded"`` (the embedded third-order formula) or ``"doubling"``
            (step doubling, see the module's description).

    Raises:
        StepSizeError: If the step size falls below a millionth of ``dt``.
        NonFiniteError: If the state becomes NaN or infinite.
    """
    ts: list[float] = []
    te: list[float] = []
    qs: list[np.ndarray] = []
    vs: list[np.ndarray] = []
    ys: list[np.ndarray] = []
    fs: list[np.ndarray] = []
    sig: list[np.ndarray] = []
    kend: list[np.ndarray] = []
    step: list[bool] = []
    nv = model.nv
    zero = np.zeros(nv)
    evaluations = rejected = 0
    q = np.asarray(q0, dtype=float).copy()
    y = np.asarray(y0, dtype=float).copy()
    fixed = tol is None
    parts = [(0.0, float(duration))] if fixed else segments(duration, breakpoints)
    if estimate not in ESTIMATES:
        raise ValueError(f"estimate must be one of {', '.join(ESTIMATES)}, got {estimate!r}")
    doubling = estimate == "doubling" and not fixed
    h_cap = 2.0 * max_step if doubling else max_step  # a doubled step is two internal steps
    h = dt if fixed else min(h_cap, 4.0 * dt)
    h_min = 1e-6 * dt
    forced, forced_next, was_forced = 0, False, False
    shown = 0  # nodes at the last progress report

    def rk4(q_: np.ndarray, y_: np.ndarray, v_: np.ndarray, f_: np.ndarray, h_: float,
            t_mid_: float, t_end_: float) -> tuple:
        s2 = 0.5 * h_ * v_
        v2, f2 = rhs(pin.integrate(model, q_, s2), y_ + 0.5 * h_ * f_, t_mid_)
        k2 = dexp_inv(s2, v2)
        s3 = 0.5 * h_ * k2
        v3, f3 = rhs(pin.integrate(model, q_, s3), y_ + 0.5 * h_ * f2, t_mid_)
        k3 = dexp_inv(s3, v3)
        s4 = h_ * k3
        v4, f4 = rhs(pin.integrate(model, q_, s4), y_ + h_ * f3, t_end_)
        k4 = dexp_inv(s4, v4)
        sigma_ = (h_ / 6.0) * (v_ + 2.0 * k2 + 2.0 * k3 + k4)
        dy = (h_ / 6.0) * (f_ + 2.0 * f2 + 2.0 * f3 + f4)
        return sigma_, dy, k4, f4

    def push(t: float, t_eval: float, q_: np.ndarray, y_: np.ndarray, v: np.ndarray,
             f: np.ndarray, start: bool) -> None:
        if not (np.isfinite(v).all() and np.isfinite(f).all()):
            raise NonFiniteError(
                f"non-finite state in the {what} at t = {t_eval:.4f} s (node {len(ts)})")
        ts.append(t)
        te.append(t_eval)
        qs.append(q_)
        ys.append(y_)
        vs.append(v)
        fs.append(f)
        sig.append(zero)
        kend.append(zero)
        step.append(True)
        if on_node is not None:
            on_node(t_eval, q_, y_, v, f, start)

    for a, b in parts:
        v1, f1 = rhs(q, y, a)
        evaluations += 1
        push(a, a, q, y, v1, f1, True)
        t = a
        n_fixed = int(round((b - a) / dt)) if fixed else 0
        k = 0
        while True:
            if fixed:
                if k == n_fixed:
                    break
                t_next = b if k + 1 == n_fixed else (k + 1) * dt  # a = 0: one segment
                h = t_next - t
            else:
                if t >= b:
                    break
                h = min(h, h_cap)
                if t + h >= b - 1e-9 * h:
                    h = b - t
                elif t + 2 * h > b:
                    h = 0.5 * (b - t)  # two even steps rather than a sliver
                t_next = b if t + h >= b else t + h
            last = t_next == b
            t_end = math.nextafter(b, a) if last and not fixed else t_next
            t_mid = (k + 0.5) * dt if fixed else t + 0.5 * h
            if prefetch is not None and not fixed:
                prefetch((t + 0.25 * h, t_mid, t + 0.75 * h, t_end) if doubling
                         else (t_mid, t_end))
            if doubling:
                # two half steps, propagated, and the whole step for the error estimate
                sig_a, dy_a = rk4(q, y, v1, f1, 0.5 * h, t + 0.25 * h, t_mid)[:2]
                q_a, y_a = pin.integrate(model, q, sig_a), y + dy_a
                v_a, f_a = rhs(q_a, y_a, t_mid)
                sig_w, dy_w = rk4(q, y, v1, f1, h, t_mid, t_end)[:2]  # compared only
                sigma, dy_b = rk4(q_a, y_a, v_a, f_a, 0.5 * h, t + 0.75 * h, t_end)[:2]
                q_new, y_new = pin.integrate(model, q_a, sigma), y_a + dy_b
                v5, f5 = rhs(q_new, y_new, t_end)
                evaluations += 11
                k5 = dexp_inv(sigma, v5)
                k_a = dexp_inv(sig_a, v_a)
                # Richardson, (2⁴ − 1); from the increments, rounded relative to them
                # (the states' own rounding would stop steps below ~1e-8 s)
                e_q = (compose(sig_a, sigma) - sig_w) / 15.0
                e_y = ((dy_a + dy_b) - dy_w) / 15.0
            else:
                sigma, dy, k4, f4 = rk4(q, y, v1, f1, h, t_mid, t_end)
                q_new, y_new = pin.integrate(model, q, sigma), y + dy
                v5, f5 = rhs(q_new, y_new, t_end)
                evaluations += 4
                k5 = dexp_inv(sigma, v5)
                e_q = (h / 6.0) * (k4 - k5)
                e_y = (h / 6.0) * (f4 - f5)
            if tol is not None:
                err = error(e_q, e_y, t_next)
                allowed = tol * h / duration  # error per unit step
                if not err <= allowed and not (forced_next and math.isfinite(err)):
                    rejected += 1
                    shrink = _SHRINK if not math.isfinite(err) else max(
                        _SHRINK, _SAFETY * (allowed / err) ** 0.25)
                    h = ladder(h * shrink, dt)
                    if h < h_min:
                        if not math.isfinite(err):
                            raise NonFiniteError(
                                f"non-finite state in the {what} after t = {t:.4f} s")
                        # a jump the breakpoints do not know (e.g. a load given as a plain
                        # function): step over it with the smallest step, whose error is
                        # that step times the jump. Many such steps in a row: the rates
                        # grow without bound (a singularity), not a jump.
                        forced += 1
                        if forced > _MAX_FORCED:
                            raise StepSizeError(
                                f"{what}: step size {h_min:.3g} s too small at t = {t:.4f} s "
                                f"(error {err:.3g} m vs. tolerance {allowed:.3g} m)", t, h_min)
                        h, forced_next = h_min, True
                        # the smallest step becomes a segment of its own, so that the
                        # splines of the dense output do not run across the jump
                        step[-1] = False
                        push(t, te[-1], q, y, v1, f1, True)
                    continue
                was_forced = forced_next
                if forced_next:
                    forced_next = False
                else:
                    forced = 0
                ratio = _GROW if err == 0 else _SAFETY * (allowed / err) ** 0.25
                h_next = ladder(h * min(_GROW, ratio), dt)
            if doubling:  # the node between the half steps
                sig[-1] = sig_a
                kend[-1] = k_a
                push(t_mid, t_mid, q_a, y_a, v_a, f_a, False)
            sig[-1] = sigma
            kend[-1] = k5
            q, y, v1, f1 = q_new, y_new, v5, f5
            t = t_next
            k += 1
            push(t, t_end, q, y, v5, f5, False)
            if was_forced:  # the other end of the smallest step's own segment
                step[-1] = False
                push(t, t_end, q, y, v5, f5, True)
            if progress is not None and len(ts) >= shown + 20:
                shown = len(ts)
                progress(int(t / dt + 1e-9) + 1)
            if not fixed:
                h = h_next
        step[-1] = False
    if progress is not None:
        progress(int(round(duration / dt)) + 1)
    return Nodes(
        t=np.array(ts), t_eval=np.array(te), q=np.array(qs), v=np.array(vs), y=np.array(ys),
        f=np.array(fs),
        sigma=np.array(sig), k_end=np.array(kend), step=np.array(step),
        evaluations=evaluations, rejected=rejected,
    )
