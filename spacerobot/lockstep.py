"""Many runs of one robot advanced together: the batch path of plan and replay.

A study sweeps loads, modes or initial momenta of one robot doing one set of tasks. Each
run is integrated as :func:`spacerobot.stepping.integrate` would do it — its own adaptive
steps, rejections, segments at its own breakpoints, its own errors — but all runs move in
lock-step: one loop iteration attempts one step of every run still going, and every
arithmetic of the integrator (stages on the manifold, ``dexp⁻¹``, error estimates, step
size control, node bookkeeping) is one numpy operation on the stacked runs. What stays
per run are the Pinocchio calls (each run has its own ``pin.Data``); the references are
sampled once per iteration for all runs, the square systems are solved in one batched
LAPACK call, the torque splines and the constant loads of a sweep evaluated for all rows
at once. Least-squares systems go row by row through :meth:`Planner.solve`: their
finite-difference accelerations would turn another LAPACK's last bits into 1e-9.

A run's result is the one a single run gives (to rounding, ~1e-13: both take the same
steps, on the ladder of :func:`spacerobot.stepping.ladder`), whatever runs it is grouped
with (bitwise); a run that fails is recorded with the error a single run raises and the
others go on.

:func:`plan_many` and :func:`replay_many` are the batch counterparts of
:meth:`spacerobot.planner.Planner.plan` and :func:`spacerobot.dynamics.replay`;
:func:`spacerobot.pipeline.run_many` uses them for whole runs.
"""

from __future__ import annotations

import bisect
import json
import math
from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

from .dynamics import Replay, replay_error, replay_inputs, replay_output
from .errors import NonFiniteError, SingularityError, StepSizeError
from .lie import compose, dexp_inv_rows
from .loads import LoadSet
from .planner import _LWA, Plan, Planner, _eliminate_base
from .robot import Robot
from .stepping import (
    _GROW,
    _MAX_FORCED,
    _SAFETY,
    _SHRINK,
    ESTIMATES,
    Nodes,
    PiecewiseCubic,
    cross,
    ladder,
    segments,
)
from .trajectories import Trajectory

#: Batched right-hand side: (runs, q, y, t, stage) -> (v, dy/dt), rows in the order of
#: ``runs``; ``stage`` is "mid" or "end" for the stages of a step (all running runs, in
#: order), None for the start of a segment (any subset).
BatchRhs = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, "str | None"],
                    tuple[np.ndarray, np.ndarray]]
#: Called on accepted nodes: (runs, rows, t_eval, q, y, v, f, start, stage); ``rows`` are
#: the positions of ``runs`` among the runs of the last stage evaluation.
BatchNodeHook = Callable[..., None]


try:  # what numpy.linalg.solve calls, without its checks and conversions
    from numpy.linalg import _umath_linalg
    from numpy.linalg._linalg import (
        _raise_linalgerror_singular,
        _raise_linalgerror_svd_nonconvergence,
    )
except ImportError:  # pragma: no cover - another numpy layout: the public call
    _umath_linalg = None


def _gesv(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.linalg.solve(a, b)`` of float64 stacks (K, n, n) x (K, n, r): the same bits.

    The gufunc numpy.linalg.solve ends in, called directly (the conversions and checks
    around it cost more than the solve for a few small matrices). Raises LinAlgError on a
    singular matrix, as numpy.linalg.solve does.
    """
    if _umath_linalg is None:  # pragma: no cover
        return np.linalg.solve(a, b)
    with np.errstate(call=_raise_linalgerror_singular, invalid="call", over="ignore",
                     divide="ignore", under="ignore"):
        return _umath_linalg.solve(a, b, signature="dd->d")


def _singular_values(a: np.ndarray) -> np.ndarray:
    """``np.linalg.svd(a, compute_uv=False)`` of a float64 stack: the same bits (its gufunc)."""
    if _umath_linalg is None:  # pragma: no cover
        return np.linalg.svd(a, compute_uv=False)
    with np.errstate(call=_raise_linalgerror_svd_nonconvergence, invalid="call",
                     over="ignore", divide="ignore", under="ignore"):
        return _umath_linalg.svd(a, signature="d->d")


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`spacerobot.stepping.cross` (the same operations) of arrays of one shape."""
    if a.shape != b.shape:
        return cross(a, b)
    if a.size <= 24:  # a few vectors: Python floats, the same IEEE operations, no overhead
        rows = [(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)
                for (a0, a1, a2), (b0, b1, b2) in zip(a.reshape(-1, 3).tolist(),
                                                      b.reshape(-1, 3).tolist())]
        return np.array(rows, dtype=float).reshape(a.shape)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(a.shape)
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def _integrate_rows(model: pin.Model, q: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """``pin.integrate`` row by row (for the few rows of a batch, cheaper than numpy)."""
    out = np.empty_like(q)
    for k in range(len(q)):
        out[k] = pin.integrate(model, q[k], xi[k])
    return out


def _compose_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`spacerobot.lie.compose` row by row."""
    out = np.empty_like(a)
    for k in range(len(a)):
        out[k] = compose(a[k], b[k])
    return out


class _CubicBank:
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

    def __call__(self, runs: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Values (K, d) of the cubics of ``runs`` (K,) at the times ``t`` (K,) [s]."""
        if len(runs) <= 4:  # a few rows: the piece of each by bisection (as the cubic's at())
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
    """Nodes of many runs in preallocated arrays (run, node, ...), grown by doubling."""

    _FIELDS = ("t", "t_eval", "q", "v", "y", "f", "sigma", "k_end", "step")

    def __init__(self, n_runs: int, nq: int, nv: int, ny: int, capacity: int) -> None:
        self.count = np.zeros(n_runs, dtype=int)
        shapes = {"t": (), "t_eval": (), "q": (nq,), "v": (nv,), "y": (ny,), "f": (ny,),
                  "sigma": (nv,), "k_end": (nv,), "step": ()}
        self.arrays = {
            name: np.zeros((n_runs, capacity) + shape, dtype=bool if name == "step" else float)
            for name, shape in shapes.items()}

    def _reserve(self, extra: int) -> None:
        capacity = self.arrays["t"].shape[1]
        if int(self.count.max()) + extra <= capacity:
            return
        for name, arr in self.arrays.items():
            grown = np.zeros((arr.shape[0], 2 * capacity + extra) + arr.shape[2:], arr.dtype)
            grown[:, :capacity] = arr
            self.arrays[name] = grown

    def push(self, runs: np.ndarray, t: np.ndarray, t_eval: np.ndarray, q: np.ndarray,
             y: np.ndarray, v: np.ndarray, f: np.ndarray) -> None:
        """Append one node to each of ``runs`` (a step starts there until told otherwise)."""
        self._reserve(1)
        k = self.count[runs]
        a = self.arrays
        a["t"][runs, k] = t
        a["t_eval"][runs, k] = t_eval
        a["q"][runs, k] = q
        a["y"][runs, k] = y
        a["v"][runs, k] = v
        a["f"][runs, k] = f
        a["sigma"][runs, k] = 0.0
        a["k_end"][runs, k] = 0.0
        a["step"][runs, k] = True
        self.count[runs] = k + 1

    def set_last(self, name: str, runs: np.ndarray, value: np.ndarray | bool) -> None:
        """Set a field of the last node of each of ``runs``."""
        self.arrays[name][runs, self.count[runs] - 1] = value

    def last(self, name: str, runs: np.ndarray) -> np.ndarray:
        """A field of the last node of each of ``runs``."""
        return self.arrays[name][runs, self.count[runs] - 1]

    def nodes(self, run: int, evaluations: int, rejected: int) -> Nodes:
        """The nodes of one run."""
        n = int(self.count[run])
        return Nodes(**{name: arr[run, :n].copy() for name, arr in self.arrays.items()},
                     evaluations=evaluations, rejected=rejected)


def integrate_runs(
    model: pin.Model,
    q0: np.ndarray,
    y0: np.ndarray,
    duration: float,
    rhs: BatchRhs,
    reach: np.ndarray,
    y_scale: np.ndarray,
    tol: float | None,
    dt: float,
    max_step: float,
    breakpoints: Sequence[Sequence[float]],
    failed: dict[int, BaseException],
    on_nodes: BatchNodeHook | None = None,
    what: str = "integration",
    prefetch: Callable[[np.ndarray, np.ndarray, np.ndarray], None] | None = None,
    estimate: str = "embedded",
) -> list[Nodes | None]:
    """:func:`spacerobot.stepping.integrate` for many runs at once, in lock-step.

    Args:
        model: Pinocchio model (shared by the runs).
        q0: Initial configurations (N, nq).
        y0: Initial vector states (N, ny).
        duration: End time [s] (all runs).
        rhs: Batched right-hand side (see :data:`BatchRhs`); it records a run's exception in
            ``failed`` instead of raising.
        reach: Per run, the distance [m] that turns angle errors into end-effector errors.
        y_scale: Per run, metres per unit of error of ``y`` (N, ny) at t = 0; it shrinks
            with the time left (see :class:`~spacerobot.stepping.ErrorScale`).
        tol: Target error over the duration [m]; ``None`` for fixed steps of ``dt``.
        dt: Output step [s].
        max_step: Largest internal step [s] (with step doubling: largest half step).
        breakpoints: Per run, the times where its right-hand side may jump [s].
        failed: Run index -> the exception that stopped it (filled by the callbacks and by
            the integrator itself: :class:`NonFiniteError`, :class:`StepSizeError`).
        on_nodes: Called on accepted nodes (see :data:`BatchNodeHook`).
        what: Name for error messages.
        prefetch: Called before each step with the running runs and their stage times
            (mid, end).
        estimate: ``"embedded"`` or ``"doubling"`` (step doubling; without ``on_nodes``
            and ``prefetch``), as in :func:`~spacerobot.stepping.integrate`.

    Returns:
        Per run its :class:`Nodes`, or ``None`` if it failed.
    """
    n_runs, nv = len(q0), model.nv
    fixed = tol is None
    if estimate not in ESTIMATES:
        raise ValueError(f"estimate must be one of {', '.join(ESTIMATES)}, got {estimate!r}")
    doubling = estimate == "doubling" and not fixed
    if doubling and (on_nodes is not None or prefetch is not None):
        raise ValueError("integrate_runs: step doubling takes no on_nodes or prefetch")
    h_cap = 2.0 * max_step if doubling else max_step  # a doubled step is two internal steps
    parts = [[(0.0, float(duration))] if fixed else segments(duration, bp) for bp in breakpoints]
    guess = int(2 * duration / (dt if fixed else min(max_step, 4.0 * dt))) + 8
    store = _NodeStore(n_runs, model.nq, nv, y0.shape[1], min(guess, 256))
    evaluations = np.zeros(n_runs, dtype=int)
    rejected = np.zeros(n_runs, dtype=int)
    h_min = 1e-6 * dt
    # state of the running runs (rows), run ids in `runs`
    runs = np.arange(n_runs)
    q = np.array(q0, dtype=float)
    y = np.array(y0, dtype=float)
    seg = np.zeros(n_runs, dtype=int)
    a_seg = np.array([p[0][0] for p in parts])
    b_seg = np.array([p[0][1] for p in parts])
    t = a_seg.copy()
    h = np.full(n_runs, dt if fixed else min(h_cap, 4.0 * dt))
    forced = np.zeros(n_runs, dtype=int)
    forced_next = np.zeros(n_runs, dtype=bool)
    reach = np.asarray(reach, dtype=float)
    y_scale = np.asarray(y_scale, dtype=float)
    k_fixed = 0
    n_fixed = int(round(duration / dt)) if fixed else 0

    def push(rows: np.ndarray, t_: np.ndarray, te: np.ndarray, q_: np.ndarray,
             y_: np.ndarray, v_: np.ndarray, f_: np.ndarray, start: bool,
             stage: str | None, stage_rows: np.ndarray) -> None:
        ids = runs[rows]
        if not math.isfinite(v_.sum() + f_.sum()):  # (a sum of finite entries may overflow)
            bad = ~(np.isfinite(v_).all(axis=1) & np.isfinite(f_).all(axis=1))
            for j in np.flatnonzero(bad):
                failed.setdefault(int(ids[j]), NonFiniteError(
                    f"non-finite state in the {what} at t = {te[j]:.4f} s "
                    f"(node {int(store.count[ids[j]])})"))
        store.push(ids, t_, te, q_, y_, v_, f_)
        if on_nodes is not None:
            on_nodes(ids, stage_rows, te, q_, y_, v_, f_, start, stage)

    def start_segments(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        v_, f_ = rhs(runs[rows], q[rows], y[rows], a_seg[rows], None)
        evaluations[runs[rows]] += 1
        push(rows, a_seg[rows], a_seg[rows], q[rows], y[rows], v_, f_, True, None, rows)
        return v_, f_

    v1, f1 = start_segments(np.arange(n_runs))

    def keep_rows(keep: np.ndarray) -> None:
        """Drop the rows of the runs that finished or failed from the running state."""
        nonlocal runs, q, y, v1, f1, t, h, seg, a_seg, b_seg, forced, forced_next
        nonlocal reach, y_scale
        runs, q, y, v1, f1, t, h = (x[keep] for x in (runs, q, y, v1, f1, t, h))
        seg, a_seg, b_seg = seg[keep], a_seg[keep], b_seg[keep]
        forced, forced_next = forced[keep], forced_next[keep]
        reach, y_scale = reach[keep], y_scale[keep]

    def rk4(ids: np.ndarray, q_: np.ndarray, y_: np.ndarray, v_: np.ndarray, f_: np.ndarray,
            h_: np.ndarray, t_mid_: np.ndarray, t_end_: np.ndarray) -> tuple:
        """One RKMK4 step of the rows: (σ, Δy, k4, f4)."""
        s2 = 0.5 * h_ * v_
        v2, f2 = rhs(ids, _integrate_rows(model, q_, s2), y_ + 0.5 * h_ * f_, t_mid_, "mid")
        k2 = dexp_inv_rows(s2, v2)
        s3 = 0.5 * h_ * k2
        v3, f3 = rhs(ids, _integrate_rows(model, q_, s3), y_ + 0.5 * h_ * f2, t_mid_, "mid")
        k3 = dexp_inv_rows(s3, v3)
        s4 = h_ * k3
        v4, f4 = rhs(ids, _integrate_rows(model, q_, s4), y_ + h_ * f3, t_end_, "end")
        k4 = dexp_inv_rows(s4, v4)
        sigma_ = (h_ / 6.0) * (v_ + 2.0 * k2 + 2.0 * k3 + k4)
        dy = (h_ / 6.0) * (f_ + 2.0 * f2 + 2.0 * f3 + f4)
        return sigma_, dy, k4, f4

    while True:
        # drop the runs that failed
        if failed:
            keep = np.array([int(r) not in failed for r in runs], dtype=bool)
            if not keep.all():
                keep_rows(keep)
        if len(runs) == 0:
            break
        hh = h.copy()
        if fixed:
            t_next = np.full(len(runs), duration if k_fixed + 1 == n_fixed else (k_fixed + 1) * dt)
            hh = t_next - t
            t_end = t_next
            t_mid = np.full(len(runs), (k_fixed + 0.5) * dt)
        else:
            hh = np.minimum(hh, h_cap)
            full = t + hh >= b_seg - 1e-9 * hh
            halve = ~full & (t + 2 * hh > b_seg)
            hh = np.where(full, b_seg - t, np.where(halve, 0.5 * (b_seg - t), hh))
            t_next = np.where(t + hh >= b_seg, b_seg, t + hh)
            last = t_next == b_seg
            t_end = np.where(last, np.nextafter(b_seg, a_seg), t_next)
            t_mid = t + 0.5 * hh
        if prefetch is not None:
            prefetch(runs, t_mid, t_end)
        ids = runs
        hc = hh[:, None]
        if doubling:  # as stepping.integrate: two half steps kept, the whole step compared
            half = 0.5 * hc
            sig_a, dy_a = rk4(ids, q, y, v1, f1, half, t + 0.25 * hh, t_mid)[:2]
            q_a, y_a = _integrate_rows(model, q, sig_a), y + dy_a
            v_a, f_a = rhs(ids, q_a, y_a, t_mid, "end")
            sig_w, dy_w = rk4(ids, q, y, v1, f1, hc, t_mid, t_end)[:2]  # compared only
            sigma, dy_b = rk4(ids, q_a, y_a, v_a, f_a, half, t + 0.75 * hh, t_end)[:2]
            q_new, y_new = _integrate_rows(model, q_a, sigma), y_a + dy_b
            v5, f5 = rhs(ids, q_new, y_new, t_end, "end")
            evaluations[ids] += 11
            k5 = dexp_inv_rows(sigma, v5)
            k_a = dexp_inv_rows(sig_a, v_a)
        else:
            sigma, dy, k4, f4 = rk4(ids, q, y, v1, f1, hc, t_mid, t_end)
            q_new, y_new = _integrate_rows(model, q, sigma), y + dy
            v5, f5 = rhs(ids, q_new, y_new, t_end, "end")
            evaluations[ids] += 4
            k5 = dexp_inv_rows(sigma, v5)
        all_rows = np.arange(len(runs))
        if fixed:
            accept = np.ones(len(runs), dtype=bool)
            was_forced = np.zeros(len(runs), dtype=bool)
            h_next = h
        else:
            if doubling:
                e_q = (_compose_rows(sig_a, sigma) - sig_w) / 15.0
                e_y = ((dy_a + dy_b) - dy_w) / 15.0
            else:
                e_q = (hc / 6.0) * (k4 - k5)
                e_y = (hc / 6.0) * (f4 - f5)
            err = np.abs(e_q[:, :3]).max(axis=1)
            if nv > 3:
                err = np.maximum(err, reach * np.abs(e_q[:, 3:]).max(axis=1))
            if e_y.shape[1]:  # a rate error acts for the rest of the run (ErrorScale)
                left = np.maximum(0.0, duration - t_next) / duration
                err = np.maximum(err, np.abs(e_y * y_scale).max(axis=1) * left)
            allowed = tol * hh / duration
            finite = np.isfinite(err)
            accept = (err <= allowed) | (forced_next & finite)
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(err == 0, _GROW, _SAFETY * (allowed / err) ** 0.25)
            rej = np.flatnonzero(~accept)
            if len(rej):
                rejected[runs[rej]] += 1
                shrink = np.where(finite[rej], np.maximum(_SHRINK, ratio[rej]), _SHRINK)
                hh[rej] = [ladder(x, dt) for x in (hh[rej] * shrink).tolist()]
                low = rej[hh[rej] < h_min]
                if len(low):
                    for r in low[~finite[low]]:
                        failed.setdefault(int(runs[r]), NonFiniteError(
                            f"non-finite state in the {what} after t = {t[r]:.4f} s"))
                    low = low[finite[low]]
                    forced[low] += 1
                    for r in low[forced[low] > _MAX_FORCED]:
                        failed.setdefault(int(runs[r]), StepSizeError(
                            f"{what}: step size {h_min:.3g} s too small at t = {t[r]:.4f} s "
                            f"(error {err[r]:.3g} m vs. tolerance {allowed[r]:.3g} m)",
                            float(t[r]), h_min))
                    low = low[forced[low] <= _MAX_FORCED]
                    if len(low):
                        hh[low] = h_min
                        forced_next[low] = True
                        # the smallest step becomes a segment of its own
                        store.set_last("step", runs[low], False)
                        push(low, t[low], store.last("t_eval", runs[low]), q[low], y[low],
                             v1[low], f1[low], True, None, low)
            was_forced = accept & forced_next
            forced[accept & ~forced_next] = 0
            forced_next = forced_next & ~accept
            grown = (hh[accept] * np.minimum(_GROW, ratio[accept])).tolist()
            h_next = hh.copy()
            h_next[accept] = [ladder(x, dt) for x in grown]
        acc = np.flatnonzero(accept)
        if len(acc) == len(runs):  # every row: the same without fancy indexing
            if doubling:
                store.set_last("sigma", runs, sig_a)
                store.set_last("k_end", runs, k_a)
                push(all_rows, t_mid, t_mid, q_a, y_a, v_a, f_a, False, "end", all_rows)
            store.set_last("sigma", runs, sigma)
            store.set_last("k_end", runs, k5)
            np.copyto(q, q_new)
            np.copyto(y, y_new)
            np.copyto(v1, v5)
            np.copyto(f1, f5)
            np.copyto(t, t_next)
            push(all_rows, t.copy(), t_end, q.copy(), y.copy(), v5, f5, False, "end",
                 all_rows)
            wf = np.flatnonzero(was_forced)
            if len(wf):  # the other end of the smallest step's own segment
                store.set_last("step", runs[wf], False)
                push(wf, t[wf], t_end[wf], q[wf], y[wf], v5[wf], f5[wf], True, "end", wf)
        elif len(acc):
            ids_acc = runs[acc]
            if doubling:  # the node between the half steps
                store.set_last("sigma", ids_acc, sig_a[acc])
                store.set_last("k_end", ids_acc, k_a[acc])
                push(acc, t_mid[acc], t_mid[acc], q_a[acc], y_a[acc], v_a[acc], f_a[acc],
                     False, "end", all_rows[acc])
            store.set_last("sigma", ids_acc, sigma[acc])
            store.set_last("k_end", ids_acc, k5[acc])
            q[acc], y[acc], v1[acc], f1[acc] = q_new[acc], y_new[acc], v5[acc], f5[acc]
            t[acc] = t_next[acc]
            push(acc, t[acc], t_end[acc], q[acc], y[acc], v5[acc], f5[acc], False, "end",
                 all_rows[acc])
            wf = acc[was_forced[acc]]
            if len(wf):  # the other end of the smallest step's own segment
                store.set_last("step", runs[wf], False)
                push(wf, t[wf], t_end[wf], q[wf], y[wf], v5[wf], f5[wf], True, "end", wf)
        if fixed:
            k_fixed += 1
            done = np.full(len(runs), k_fixed == n_fixed)
        else:
            h = h_next
            done = t >= b_seg
        ended = np.flatnonzero(done)
        if len(ended):
            store.set_last("step", runs[ended], False)
            seg[ended] += 1
            more = ended[np.array([seg[r] < len(parts[runs[r]]) for r in ended], dtype=bool)]
            if len(more):
                a_seg[more] = [parts[runs[r]][seg[r]][0] for r in more]
                b_seg[more] = [parts[runs[r]][seg[r]][1] for r in more]
                t[more] = a_seg[more]
                v1[more], f1[more] = start_segments(more)
            finished = np.setdiff1d(ended, more)
            if len(finished):
                keep = np.ones(len(runs), dtype=bool)
                keep[finished] = False
                keep_rows(keep)
    return [None if i in failed else store.nodes(i, int(evaluations[i]), int(rejected[i]))
            for i in range(n_runs)]


def _solve_rows(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``a[k] x[k] = b[k]`` for every row (K, n, n) x (K, n[, r]).

    Returns ``x`` and the rows that could not be solved (not finite, or singular), whose
    ``x`` is NaN. The other rows get the bits a batch without the bad ones gives (numpy
    solves each matrix on its own), so a failing run does not disturb the others.
    """
    vec = b.ndim == a.ndim - 1
    bb = b[..., None] if vec else b
    if a.dtype == np.float64 and bb.dtype == np.float64 and math.isfinite(
            a.sum() + bb.sum()):  # every entry finite (the sums of finite entries may
        try:  # overflow: then the checks below)
            x = _gesv(a, bb)
        except np.linalg.LinAlgError:  # one is singular: the rows one by one below
            pass
        else:
            return (x[..., 0] if vec else x), np.zeros(len(a), dtype=bool)
    bad = ~(np.isfinite(a).all(axis=(1, 2)) & np.isfinite(bb).all(axis=(1, 2)))
    if bad.any():
        a = np.where(bad[:, None, None], np.eye(a.shape[1]), a)
        bb = np.where(bad[:, None, None], 0.0, bb)
    try:
        x = np.linalg.solve(a, bb)
    except np.linalg.LinAlgError:  # one is singular: find it, matrix by matrix
        x = np.full(bb.shape, np.nan)
        for k in range(len(a)):
            try:
                x[k] = np.linalg.solve(a[k], bb[k])
            except np.linalg.LinAlgError:
                bad[k] = True
    x[bad] = np.nan
    return (x[..., 0] if vec else x), bad


class _LoadBank:
    """Constant loads in world axes of many runs with one layout (joints and points).

    The wrench about the origin of all rows at once, ``Σ [F; M + p × F]``, from the
    current points ``p`` of the loads (what :meth:`LoadSet.wrench_origin` sums per run).
    """

    def __init__(self, joint_ids: list[int], points: list[np.ndarray], forces: np.ndarray,
                 moments: np.ndarray) -> None:
        self.joint_ids = joint_ids
        self.points = points  # per load, the point in its joint's frame [m]
        self.forces = forces  # (N, L, 3) [N]
        self.moments = moments  # (N, L, 3) [N·m]
        self.force_sum = forces.sum(axis=1)  # (N, 3), per row as in wrench()

    @classmethod
    def of(cls, loadsets: Sequence[LoadSet]) -> _LoadBank | None:
        """The bank of these load sets, or None if one is not constant or laid out otherwise."""
        first = loadsets[0]
        if not len(first):
            return None
        for ls in loadsets:
            if not ls.constant or any(ls.body_axes(k) is not None for k in range(len(ls))):
                return None
            if ls.joint_ids != first.joint_ids or any(
                    not np.array_equal(a, b) for a, b in zip(ls.points_joint, first.points_joint)):
                return None
        fm = [ls._forces_moments(0.0) for ls in loadsets]
        return cls(list(first.joint_ids), [np.array(p) for p in first.points_joint],
                   np.array([f for f, _ in fm]), np.array([m for _, m in fm]))

    def wrench(self, runs: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Wrench about the origin (K, 6) of the rows of ``runs`` with load points (K, L, 3)."""
        forces = self.forces[runs]
        out = np.empty((len(runs), 6))
        out[:, :3] = self.force_sum[runs]
        out[:, 3:] = (self.moments[runs] + _cross(points, forces)).sum(axis=1)
        return out


class _PlanBatch:
    """The planner's right-hand side and node checks for many runs of one robot and tasks."""

    def __init__(self, planners: Sequence[Planner], dt: float, tol: float | None,
                 failed: dict[int, BaseException]) -> None:
        first = planners[0]
        self.planners = list(planners)
        self.first = first
        self.model = first.robot.model
        self.datas = [self.model.createData() for _ in planners]
        self.dag_datas = [self.model.createData() for _ in planners]
        self.consider = [p.mode == "considered" for p in planners]
        self.failed = failed
        self.dt, self.tol = dt, tol
        nv, m = self.model.nv, first.m
        self.last_system = np.zeros((len(planners), 6 + m, nv))
        self.accelerations: list[list[np.ndarray]] = [[] for _ in planners]
        self.refs: dict[str, tuple] = {}
        self.consider_rows = np.array(self.consider, dtype=bool)
        self.max_drift = np.array([p.max_drift for p in planners])
        self.position_only = not any(first._full_orientation)
        self.load_bank = _LoadBank.of([p.loads for p in planners])
        self._jac_rows = list(zip(first.frame_ids, first._row_index, first._stacked_slices))

    # -- references ---------------------------------------------------------------------------
    def prefetch(self, runs: np.ndarray, t_mid: np.ndarray, t_end: np.ndarray) -> None:
        k = len(t_mid)
        pos, rot, xdot, xddot = self.sample(np.concatenate([runs, runs]),
                                            np.concatenate([t_mid, t_end]))
        for name, sl in (("mid", slice(0, k)), ("end", slice(k, 2 * k))):
            self.refs[name] = ([p[sl] for p in pos], [None if r is None else r[sl] for r in rot],
                               xdot[sl], xddot[sl])

    def sample(self, runs: np.ndarray, times: np.ndarray) -> tuple:
        """References at ``times`` (one per row of ``runs``).

        A time a (user) trajectory fails at fails that run only (its rows are NaN).
        """
        try:
            return self.first.sample_references(times)
        except Exception:
            pass
        out = None
        for j, (i, tk) in enumerate(zip(runs.tolist(), times.tolist())):
            try:
                row = self.first.sample_references(np.array([tk]))
            except Exception as exc:
                self.failed.setdefault(i, exc)
                continue
            if out is None:
                out = ([np.full((len(times), 3), np.nan) for _ in row[0]],
                       [None if r is None else np.full((len(times), 3, 3), np.nan)
                        for r in row[1]],
                       np.full((len(times), self.first.m), np.nan),
                       np.full((len(times), self.first.m), np.nan))
            for dst, src in zip(out[0], row[0]):
                dst[j] = src[0]
            for dst_r, src_r in zip(out[1], row[1]):
                if dst_r is not None:
                    dst_r[j] = src_r[0]
            out[2][j], out[3][j] = row[2][0], row[3][0]
        if out is None:  # every row failed
            n, m = len(times), self.first.m
            return ([np.full((n, 3), np.nan) for _ in self.first.tasks],
                    [None for _ in self.first.tasks], np.full((n, m), np.nan),
                    np.full((n, m), np.nan))
        return out

    def references(self, runs: np.ndarray, t: np.ndarray, stage: str | None) -> tuple:
        return self.refs[stage] if stage is not None else self.sample(runs, t)

    # -- the stacked systems --------------------------------------------------------------------
    def system(self, runs: np.ndarray, q: np.ndarray, t: np.ndarray,
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``[A_g; J]`` (K, 6+m, nv), the CoM (K, 3) and the wrench ``W_O`` (K, 6) per row.

        Leaves each run's ``pin.Data`` with the kinematics of its row.
        """
        first, model = self.first, self.model
        k_rows = len(runs)
        stacked = np.empty((k_rows, 6 + first.m, model.nv))
        com = np.empty((k_rows, 3))
        wrench = np.zeros((k_rows, 6))
        jac_rows = self._jac_rows
        bank = self.load_bank
        points = np.zeros((k_rows, len(bank.joint_ids) if bank else 0, 3))
        centroidal, jacobians, frame_jacobian = (
            pin.computeCentroidalMap, pin.computeJointJacobians, pin.getFrameJacobian)
        ids, ts, q_rows = runs.tolist(), t.tolist(), list(q)
        for j in range(k_rows):
            i = ids[j]
            data = self.datas[i]
            try:
                stacked[j, :6] = centroidal(model, data, q_rows[j])
                jacobians(model, data)
                for fid, rows, sl in jac_rows:
                    stacked[j, sl] = frame_jacobian(model, data, fid, _LWA)[rows]
                com[j] = data.com[0]
                if not self.consider[i]:
                    continue
                if bank is None:
                    wrench[j] = self.planners[i].loads.wrench_origin(data, ts[j])
                else:  # the points now; the forces of all rows at once below
                    oMi = data.oMi
                    for n, (jid, p) in enumerate(zip(bank.joint_ids, bank.points)):
                        points[j, n] = oMi[jid].act(p)
            except Exception as exc:  # recorded for this run only
                self.failed.setdefault(i, exc)
                stacked[j] = np.nan
        if bank is not None:
            consider = self.consider_rows[runs]
            if consider.all():
                wrench[:] = bank.wrench(runs, points)
            elif consider.any():
                wrench[consider] = bank.wrench(runs[consider], points[consider])
        return stacked, com, wrench

    def solve(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
              stacked: np.ndarray, com: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """Planned velocities of the rows (:meth:`Planner.velocity`, batched)."""
        first = self.first
        h_g = h.copy()  # the centroidal map's rows need [P; L_G]
        h_g[:, 3:] -= _cross(com, h[:, :3])
        if first.square:
            v, bad = _solve_rows(stacked, np.concatenate([h_g, xdot], axis=1))
            if bad.any():  # the planner's own solve reports the singular ones
                rows = np.flatnonzero(bad)
                v[rows] = self._per_row(runs[rows], q[rows], h[rows], t[rows], stacked[rows],
                                        h_g[rows], xdot[rows])
            return v
        # least squares: row by row through the planner's own solve. Its accelerations are
        # differences of velocities over 1e-5 s, which turn the last bits of another
        # LAPACK's SVD into 1e-9 (see tests/test_lockstep.py): the same calls, the same bits
        return self._per_row(runs, q, h, t, stacked, h_g, xdot)

    def _per_row(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
                 stacked: np.ndarray, h_g: np.ndarray, xdot: np.ndarray) -> np.ndarray:
        """Row by row through :meth:`Planner.solve`, which reports the singular ones."""
        v = np.full((len(runs), self.model.nv), np.nan)
        for j, i in enumerate(runs.tolist()):
            if i in self.failed or not np.isfinite(stacked[j]).all():
                continue
            p = self.planners[i]
            try:
                if p.square:
                    v[j] = p.solve(stacked[j, :6], stacked[j, 6:], h_g[j], xdot[j],
                                   float(t[j]))
                else:
                    v[j] = p.solve(stacked[j, :6], stacked[j, 6:], h_g[j], xdot[j], None,
                                   p._secondary(q[j]))
            except Exception as exc:
                self.failed.setdefault(i, exc)
        return v

    def velocity(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
                 xdot: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Velocities, stacked systems and wrenches of the rows."""
        stacked, com, wrench = self.system(runs, q, t)
        return self.solve(runs, q, h, t, stacked, com, xdot), stacked, wrench

    def rhs(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray, t: np.ndarray,
            stage: str | None) -> tuple[np.ndarray, np.ndarray]:
        xdot = self.references(runs, t, stage)[2]
        v, stacked, wrench = self.velocity(runs, q, h, t, xdot)
        self.last_system[runs] = stacked
        return v, wrench

    # -- checks and accelerations at the nodes ----------------------------------------------
    def on_nodes(self, runs: np.ndarray, rows: np.ndarray, te: np.ndarray, q: np.ndarray,
                 h: np.ndarray, v: np.ndarray, w: np.ndarray, start: bool,
                 stage: str | None) -> None:
        keep = np.array([int(i) not in self.failed for i in runs], dtype=bool) \
            if self.failed else None
        if keep is not None and not keep.any():
            return
        if keep is not None and not keep.all():
            runs, rows, te, q, h, v, w = (x[keep] for x in (runs, rows, te, q, h, v, w))
        first = self.first
        if stage is None:
            positions, rotations, _, xddot = self.sample(runs, te)
        else:
            positions, rotations, _, xddot = self.refs[stage]
            positions = [p[rows] for p in positions]
            rotations = [None if r is None else r[rows] for r in rotations]
            xddot = xddot[rows]
        if start:  # the last evaluation may have been a rejected trial: this node's system
            xdot = (self.sample(runs, te) if stage is None else self.refs[stage])[2]
            stacked = self.velocity(runs, q, h, te, xdot if stage is None else xdot[rows])[1]
        else:
            stacked = self.last_system[runs]
        ok = self._check_conditioning(runs, stacked, te)
        suspects = self._drifting(runs, positions) if self.position_only else ok
        for j in np.flatnonzero(ok & suspects):  # the planner's own check and message
            i = int(runs[j])
            p = self.planners[i]
            drift, name = p._drift([pp[j] for pp in positions],
                                   [None if r is None else r[j] for r in rotations],
                                   self.datas[i])
            if not drift <= p.max_drift:
                self.failed.setdefault(i, SingularityError(
                    float(te[j]), p._largest_condition, name, p.robot.arm_of_frame(name),
                    p.max_drift, drift=drift, dt=self.dt if self.tol is None else None))
                ok[j] = False
        if first.square:
            acc = self._accelerations(runs, q, v, w, xddot, stacked, ok)
        else:
            acc = self._fd_accelerations(runs, q, h, v, w, te, start)
        for row, run in enumerate(runs.tolist()):
            self.accelerations[run].append(acc[row])

    def _drifting(self, runs: np.ndarray, positions: list[np.ndarray]) -> np.ndarray:
        """Rows whose tracked positions are off their references by more than the limit.

        Position-only tasks (:meth:`Planner._drift` checks the others row by row); each
        run's ``pin.Data`` holds the kinematics of its row.
        """
        first, model = self.first, self.model
        frames = np.empty((len(runs), len(first.frame_ids), 3))
        update = pin.updateFramePlacement
        ids = runs.tolist()
        for j in range(len(ids)):
            data = self.datas[ids[j]]
            for k, fid in enumerate(first.frame_ids):
                frames[j, k] = update(model, data, fid).translation
        drift = np.full(len(runs), -1.0)
        for k, lin in enumerate(first._linear_rows):
            if lin.size:
                err = np.abs(positions[k][:, lin] - frames[:, k, lin]).max(axis=1)
                drift = np.maximum(drift, err)  # NaN propagates
        return ~(drift <= self.max_drift[runs])

    def _check_conditioning(self, runs: np.ndarray, stacked: np.ndarray,
                            te: np.ndarray) -> np.ndarray:
        """:meth:`Planner._check_conditioning` of every row; False where it failed."""
        ok = np.ones(len(runs), dtype=bool)
        base_m, bad = _solve_rows(stacked[:, :6, :6], stacked[:, :6, 6:])
        gjm = stacked[:, 6:, 6:] - stacked[:, 6:, :6] @ base_m
        if not math.isfinite(gjm.sum()):
            bad |= ~np.isfinite(gjm).all(axis=(1, 2))
        if bad.any():
            gjm[bad] = np.eye(gjm.shape[1], gjm.shape[2])
        sv = _singular_values(gjm) if gjm.dtype == np.float64 else np.linalg.svd(
            gjm, compute_uv=False)
        for j, i in enumerate(runs.tolist()):
            p = self.planners[i]
            if bad[j] or not (sv[j, -1] * p.max_condition >= sv[j, 0]):
                try:  # the single-run check reports it
                    p._check_conditioning(stacked[j], float(te[j]))
                except Exception as exc:
                    self.failed.setdefault(i, exc)
                    ok[j] = False
            elif sv[j, -1] > 0:
                p._largest_condition = max(p._largest_condition, float(sv[j, 0] / sv[j, -1]))
        return ok

    def _accelerations(self, runs: np.ndarray, q: np.ndarray, v: np.ndarray, w: np.ndarray,
                       xddot: np.ndarray, stacked: np.ndarray, ok: np.ndarray) -> np.ndarray:
        """:meth:`Planner._acceleration` of every row (square systems)."""
        first, model = self.first, self.model
        rhs = np.zeros((len(runs), 6 + first.m))
        acc_rows = list(zip(first.frame_ids, first._row_index, first._stacked_slices))
        dag_v = np.zeros((len(runs), 6))
        com = np.zeros((len(runs), 3))
        fk, classical = pin.forwardKinematics, pin.getFrameClassicalAcceleration
        time_variation, zero = pin.computeCentroidalMapTimeVariation, first._zero_nv
        ids = runs.tolist()
        for j in range(len(ids)):
            if not ok[j]:
                continue
            i = ids[j]
            data, dag = self.datas[i], self.dag_datas[i]
            qj, vj = q[j], v[j]
            fk(model, data, qj, vj, zero)
            for fid, rows, sl in acc_rows:
                rhs[j, sl] = classical(model, data, fid, _LWA).vector[rows]
            time_variation(model, dag, qj, vj)
            dag_v[j] = dag.dAg @ vj
            com[j] = dag.com[0]
        # dh_G/dt = [F; M_O - c x F] minus the dA_g/dt v part (Planner._acceleration)
        rhs[:, :3] = w[:, :3] - dag_v[:, :3]
        rhs[:, 3:6] = (w[:, 3:] - _cross(com, w[:, :3])) - dag_v[:, 3:]
        rhs[:, 6:] = xddot - rhs[:, 6:]
        if not ok.all():
            stacked = np.where(ok[:, None, None], stacked, np.eye(stacked.shape[1]))
        acc, bad = _solve_rows(stacked, rhs)
        for run in runs[bad & ok].tolist():
            self.failed.setdefault(run, NonFiniteError(
                "singular stacked system while differentiating the plan"))
        return acc

    def _fd_accelerations(self, runs: np.ndarray, q: np.ndarray, h: np.ndarray,
                          v: np.ndarray, w: np.ndarray, te: np.ndarray,
                          start: bool) -> np.ndarray:
        """:meth:`Planner._fd_acceleration` of every row (least-squares systems)."""
        eps = 1e-5 * np.maximum(1.0, np.abs(te))
        sign = 1.0 if start else -1.0
        rates = []
        for factor in (1.0, 2.0):
            step = (factor * sign * eps)[:, None]
            q_s = _integrate_rows(self.model, q, step * v)
            t_s = te + step[:, 0]
            xdot = self.sample(runs, t_s)[2]
            rates.append(self.velocity(runs, q_s, h + step * w, t_s, xdot)[0])
        return sign * (-3.0 * v + 4.0 * rates[0] - rates[1]) / (2.0 * eps[:, None])


def plan_many(planners: Sequence[Planner], q0: Sequence[np.ndarray],
              h0: Sequence[Sequence[float]], duration: float, dt: float,
              tol: float | None = None, max_step: float | None = None,
              dense: bool = True) -> list[Plan | BaseException]:
    """:meth:`Planner.plan` of many planners at once (one robot, the same tasks).

    The planners may differ in their loads, momentum mode, and limits; ``q0`` and ``h0``
    per planner. Returns per planner its :class:`Plan`, or the exception its single plan
    would raise.

    Raises:
        ScenarioError: If the planners do not share one robot and one set of tasks, or on
            bad options (as :meth:`Planner.plan`).
    """
    if not planners:
        return []
    check_batchable(planners)
    failed: dict[int, BaseException] = {}
    grids = {}
    for i, (p, q) in enumerate(zip(planners, q0)):
        try:
            grids[i] = p.start(np.asarray(q, dtype=float), duration, dt, tol, max_step)
        except Exception as exc:
            failed[i] = exc
    batch = _PlanBatch(planners, dt, tol, failed)
    model = batch.model
    reach = np.array([p._error.reach if i in grids else 1.0 for i, p in enumerate(planners)])
    y_scale = np.array([p._error.y_scale if i in grids else np.ones(6)
                        for i, p in enumerate(planners)])
    nodes = integrate_runs(
        model, np.array([np.asarray(q, dtype=float) for q in q0]),
        np.array([np.asarray(h, dtype=float) for h in h0]), duration, batch.rhs, reach,
        y_scale, tol, dt, max_step if max_step is not None else duration,
        [p.breakpoints() for p in planners], failed, batch.on_nodes, what="plan",
        prefetch=batch.prefetch)
    out: list[Plan | BaseException] = []
    for i, (p, node) in enumerate(zip(planners, nodes)):
        error = failed.get(i)
        if isinstance(error, StepSizeError):  # v grows without bound: a singular task ahead
            system = batch.last_system[i]
            try:
                gjm = _eliminate_base(system[:6], system[6:], None, error.time)[2]
                error = p.step_size_error(error, gjm)
            except Exception as other:
                error = other
        if error is not None or node is None:
            out.append(error if error is not None else NonFiniteError("plan failed"))
            continue
        try:
            out.append(p.finish(node, np.array(batch.accelerations[i]), grids[i], dense))
        except Exception as exc:
            out.append(exc)
    return out


def trajectory_key(trajectory: Trajectory) -> str:
    """What makes two trajectories the same for a batch: a registered type's class and table.

    Any other trajectory (a subclass may sample otherwise, or hold state its table does
    not record) and one without a table (a Python function) is only its very self.
    """
    from .tables import TRAJECTORIES

    kind = type(trajectory)
    if TRAJECTORIES.of_class(kind) is None:  # its table may not say all
        return f"{kind.__module__}.{kind.__qualname__} object {id(trajectory)}"
    try:
        table = trajectory.to_dict()
    except NotImplementedError:
        return f"{kind.__qualname__} object {id(trajectory)}"
    return kind.__qualname__ + " " + json.dumps(table, sort_keys=True, allow_nan=True)


def check_batchable(planners: Sequence[Planner]) -> None:
    """Raise :class:`ScenarioError` unless the planners share a robot and their tasks."""
    from .errors import ScenarioError

    first = planners[0]
    keys = [trajectory_key(t.trajectory) for t in first.tasks]
    for k, p in enumerate(planners[1:], start=1):
        if p.robot.model is not first.robot.model:
            raise ScenarioError(f"plan_many: planner {k} has another robot than planner 0")
        if p.frame_ids != first.frame_ids or any(
                not np.array_equal(a, b) for a, b in zip(p.rows, first.rows)):
            raise ScenarioError(f"plan_many: planner {k} tracks other frames or axes than "
                                "planner 0")
        if [trajectory_key(t.trajectory) for t in p.tasks] != keys:
            raise ScenarioError(f"plan_many: planner {k} has other trajectories than planner 0")


def replay_many(
    robot: Robot, loads: Sequence[LoadSet], t: np.ndarray, q0: Sequence[np.ndarray],
    v0: Sequence[np.ndarray], tau: Sequence[np.ndarray | None], tol: float | None = None,
    max_step: float | None = None, breakpoints: Sequence[Sequence[float]] | None = None,
    torque: Sequence[PiecewiseCubic | Callable[[float], np.ndarray] | None] | None = None,
    reach: Sequence[float] | None = None,
) -> list[Replay | BaseException]:
    """:func:`spacerobot.dynamics.replay` of many runs of one robot at once.

    Every argument but the robot, the grid and the options is per run (loads, initial
    states, torques or torque functions, breakpoints, reach). Returns per run its
    :class:`Replay`, or the exception its single replay would raise.
    """
    n_runs = len(loads)
    model = robot.model
    failed: dict[int, BaseException] = {}
    torque = list(torque) if torque is not None else [None] * n_runs
    inputs: list = []
    for i in range(n_runs):
        try:
            inputs.append(replay_inputs(robot, t, q0[i], v0[i], tau[i], tol, torque[i]))
        except Exception as exc:
            failed[i] = exc
            inputs.append(None)
    if failed:  # bad inputs are the caller's mistake for every run alike
        raise next(iter(failed.values()))
    grid = inputs[0][0]
    n = len(grid)
    if n == 1:
        return [Replay(t=grid, q=inp[1][None].copy(), v=inp[2][None].copy()) for inp in inputs]
    dt = float(grid[1] - grid[0])
    duration = float(grid[-1])
    datas = [model.createData() for _ in range(n_runs)]
    functions = [inp[3] for inp in inputs]
    splines = [f for f in torque if isinstance(f, PiecewiseCubic)]
    bank = _CubicBank(splines) if len(splines) == n_runs else None  # all rows at once

    fk, aba = pin.forwardKinematics, pin.aba
    f_ext = [ld.f_ext for ld in loads]
    layout = _LoadBank.of(loads)  # constant world loads laid out alike: f_ext inline
    world = None if layout is None else [
        [pin.Force(f, m) for f, m in zip(layout.forces[i], layout.moments[i])]
        for i in range(n_runs)]
    jids = layout.joint_ids if layout is not None else []
    n_loads = len(jids)
    to_joint = [pin.SE3(np.eye(3), p) for p in (layout.points if layout is not None else [])]
    first_load = [jids.index(j) == n for n, j in enumerate(jids)]
    shared = pin.StdVec_Force()  # f_ext of the row being evaluated
    for _ in range(model.njoints):
        shared.append(pin.Force.Zero())
    no_tau = np.zeros(model.nv - 6)
    last: list = [None, None]  # the stage times of the last bank evaluation and its torques

    def rhs(runs: np.ndarray, q: np.ndarray, v: np.ndarray, times: np.ndarray,
            stage: str | None) -> tuple[np.ndarray, np.ndarray]:
        out = np.empty_like(v)
        tau_rows = np.zeros((len(runs), model.nv))
        if bank is None:
            tau_rows[:, 6:] = no_tau
        elif times is last[0]:  # the second stage at the same times (RK4: 2-3, 4-5)
            tau_rows[:, 6:] = last[1]
        else:
            last[:] = [times, bank(runs, times)]
            tau_rows[:, 6:] = last[1]
        ids, ts = runs.tolist(), times.tolist()
        q_rows, v_rows, tau_list = list(q), list(v), list(tau_rows)  # row views, made once
        for j in range(len(ids)):
            i = ids[j]
            data = datas[i]
            qj = q_rows[j]
            try:
                fk(model, data, qj)
                if bank is None:
                    tau_rows[j, 6:] = functions[i](ts[j])
                if world is None:
                    forces = f_ext[i](data, ts[j])
                else:  # LoadSet.f_ext of constant world loads, inline
                    oMi, wrenches, forces = data.oMi, world[i], shared
                    for n in range(n_loads):
                        x = to_joint[n]
                        x.rotation = oMi[jids[n]].rotation.T
                        f = x.act(wrenches[n])
                        forces[jids[n]] = f if first_load[n] else forces[jids[n]] + f
                out[j] = aba(model, data, qj, v_rows[j], tau_list[j], forces)
            except Exception as exc:  # recorded for this run only
                failed.setdefault(i, exc)
                out[j] = np.nan
        return v, out

    reaches = np.ones(n_runs) if reach is None else np.asarray(reach, dtype=float)
    y_scale = np.array([replay_error(duration, model.nv, float(r)).y_scale for r in reaches])
    bps = [tuple(breakpoints[i] if breakpoints is not None else ()) + tuple(ld.breakpoints())
           for i, ld in enumerate(loads)]
    nodes = integrate_runs(
        model, np.array([inp[1] for inp in inputs]), np.array([inp[2] for inp in inputs]),
        duration, rhs, reaches, y_scale, tol, dt,
        max_step if max_step is not None else duration, bps, failed, what="replay",
        estimate="doubling")
    out: list[Replay | BaseException] = []
    for i, node in enumerate(nodes):
        if i in failed or node is None:
            out.append(failed.get(i, NonFiniteError("replay failed")))
            continue
        try:
            out.append(replay_output(robot, grid, node, tol))
        except Exception as exc:
            out.append(exc)
    return out
