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

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import NonFiniteError, ScenarioError, WorkLimitError
from ..integrate.limits import growing_feedback, likely_cause, load_size
from ..integrate.stepping import (
    DP54_C,
    CubicBank,
    ErrorScale,
    Nodes,
    PiecewiseCubic,
    integrate_runs,
    segments,
)
from ..model.robot import Robot
from ..motion.loads import LoadSet
from ..planning.planner import check_finite
from .control import JointPD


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
    fk, rnea, f_ext = pin.forwardKinematics, pin.rnea, loads.f_ext
    for k, (t_k, q_k, v_k, a_k) in enumerate(zip(t, q, v, a)):  # (t_k: as t[k])
        fk(model, data, q_k)
        out[k] = rnea(model, data, q_k, v_k, a_k, f_ext(data, t_k))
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
        steps: Internal steps taken.
        evaluations: Forward-dynamics evaluations (accepted and rejected steps).
        rejected: Rejected steps.
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    steps: int = 0
    evaluations: int = 0
    rejected: int = 0


def replay(
    robot: Robot, loads: LoadSet, t: np.ndarray, q0: np.ndarray, v0: np.ndarray,
    tau: np.ndarray | None = None, tol: float | None = None, max_step: float | None = None,
    breakpoints: Sequence[float] = (),
    torque: PiecewiseCubic | Callable[[float], np.ndarray] | None = None,
    reach: float = 1.0, progress: Callable[[int], None] | None = None,
    max_steps: int | None = None, deadline: float | None = None,
    controller: JointPD | None = None,
) -> Replay:
    """Integrate the forward dynamics with the given joint torques and the external loads.

    Args:
        robot: The robot.
        loads: External loads (evaluated at the current configuration).
        t: Uniform output grid (N,) [s].
        q0: Initial configuration.
        v0: Initial velocity.
        tau: Joint torques on the grid (N, nj); zero when ``None``. Between samples they
            are interpolated with cubics. The satellite is free floating (no base
            actuation).
        tol: Target integration error at the end-effectors [m]; the internal steps adapt
            to it. ``None``: fixed steps of the grid's spacing.
        max_step: Largest internal step [s] (default: the duration).
        breakpoints: Times where the torques or the loads switch [s].
        torque: Joint torques as a function of time (or a :class:`PiecewiseCubic` of time),
            instead of ``tau``'s interpolation.
        reach: Distance [m] that turns angle errors into end-effector errors for ``tol``.
        progress: Called with the number of samples done, every few steps.
        max_steps: Largest number of internal and rejected steps (``None``: no limit).
        deadline: ``time.monotonic()`` [s] at which the replay stops.
        controller: Feedback added to the torques (:class:`~spacerobot.physics.control.JointPD`;
            its ticks become breakpoints), or ``None`` (open loop).

    Raises:
        ScenarioError: If the grid is not uniform or ``tau`` has the wrong shape.
        NonFiniteError: If the simulation produces NaN or infinity.
        WorkLimitError: If ``max_steps`` or the deadline is crossed (with its cause).
    """
    out = replay_many(robot, [loads], t, [q0], [v0], [tau], tol, max_step, [breakpoints],
                      [torque], [reach], progress, max_steps=max_steps, deadline=deadline,
                      controllers=None if controller is None else [controller])[0]
    if isinstance(out, BaseException):
        raise out
    return out


def replay_inputs(
    robot: Robot, t: np.ndarray, q0: np.ndarray, v0: np.ndarray, tau: np.ndarray | None,
    tol: float | None, torque: PiecewiseCubic | Callable[[float], np.ndarray] | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Callable[[float], np.ndarray]]:
    """Checked inputs of :func:`replay`: grid, initial state and the torque function.

    Raises:
        ScenarioError: If the grid is not uniform or ``tau`` has the wrong shape.
    """
    t = np.asarray(t, dtype=float)
    n = len(t)
    dt = float(t[1] - t[0]) if n > 1 else 0.0
    if t.ndim != 1 or (n > 1 and not (dt > 0 and np.allclose(np.diff(t), dt, rtol=1e-9, atol=0))):
        raise ScenarioError("replay: t must be a uniform, increasing 1-D time grid")
    if t[0] != 0.0:
        raise ScenarioError(f"replay: the time grid must start at 0, got {t[0]}")
    if tau is not None and np.shape(tau) != (n, robot.nj):
        raise ScenarioError(
            f"replay: tau must have shape ({n}, {robot.nj}) (samples, joints), "
            f"got {np.shape(tau)}"
        )
    q0 = np.asarray(q0, dtype=float)
    v0 = np.asarray(v0, dtype=float)
    if isinstance(torque, PiecewiseCubic):
        torque = torque.at
    if torque is None:
        if tau is None:
            def torque(_: float) -> np.ndarray:
                return np.zeros(robot.nj)
        elif tol is None:  # fixed steps: samples and 4-point cubic midpoints
            tau_mid = midpoint_values(np.asarray(tau, dtype=float))
            half = 0.5 * dt

            def torque(time: float) -> np.ndarray:
                k = int(round(time / half))
                return tau[k // 2] if k % 2 == 0 else tau_mid[k // 2]
        else:
            torque = PiecewiseCubic.from_samples(t, np.asarray(tau, dtype=float)).at
    return t, q0, v0, torque


def replay_output(robot: Robot, t: np.ndarray, nodes: Nodes, tol: float | None) -> Replay:
    """The replay on the grid ``t`` from the integration's nodes (dense output)."""
    if tol is None:
        qs, vs = nodes.q, nodes.y
    else:
        qs = nodes.configurations(robot.model, t, nodes.f)
        vs = nodes.hermite(nodes.y, nodes.f, t)
    if not (np.isfinite(vs).all() and np.isfinite(qs).all()):
        check_finite(t, np.hstack([qs, vs]), len(t) - 1, "replay")
    return Replay(t=t, q=qs, v=vs, steps=int(nodes.step.sum()),
                  evaluations=nodes.evaluations, rejected=nodes.rejected)


def replay_error(duration: float, nv: int, reach: float) -> ErrorScale:
    """End-effector size [m] of a replay step's error in ``(q, v)``."""
    scale = np.concatenate([[duration] * 3, [duration * reach] * (nv - 3)])
    return ErrorScale(reach=reach, y_scale=scale, duration=duration)


def replay_many(
    robot: Robot, loads: Sequence[LoadSet], t: np.ndarray, q0: Sequence[np.ndarray],
    v0: Sequence[np.ndarray], tau: Sequence[np.ndarray | None], tol: float | None = None,
    max_step: float | None = None, breakpoints: Sequence[Sequence[float]] | None = None,
    torque: Sequence[PiecewiseCubic | Callable[[float], np.ndarray] | None] | None = None,
    reach: Sequence[float] | None = None, progress: Callable[[int], None] | None = None,
    max_steps: int | None = None, deadline: float | None = None,
    controllers: Sequence[JointPD | None] | None = None,
) -> list[Replay | BaseException]:
    """Forward-dynamics replays of many runs of one robot at once.

    Every argument but the robot, the grid and the options is per run (loads, initial
    states, torques or torque functions, breakpoints, reach, feedback controllers).
    Returns per run its :class:`Replay`, or the exception its single replay would raise.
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
    bank = CubicBank(splines) if len(splines) == n_runs else None  # all rows at once

    fk, aba = pin.forwardKinematics, pin.aba
    f_ext = [ld.f_ext for ld in loads]
    control = list(controllers) if controllers is not None else [None] * n_runs
    if any(c is not None for c in control) and tol is None:
        raise ScenarioError("replay: a feedback controller needs internal steps (a tolerance)")
    last: list = [None, None]  # the stage times of the last bank evaluation and its torques
    # id(stage times) -> (the times, their index in `held_arrays`, the runs and the times
    # as lists)
    fetched: dict[int, tuple[np.ndarray, int, list[int], list[float]]] = {}
    # the applied torques (S, K, nv) and the feed-forward ones (S, K, nj) at the S
    # distinct stage times of the step prefetched last
    held_arrays: list[np.ndarray] = []
    # run -> (t, q, v, feed-forward, applied torque, acceleration) at its last step's end
    ends: dict[int, tuple] = {}
    zero_v = np.zeros(model.nv)

    def at_tick(i: int, t: float, q: np.ndarray, v: np.ndarray) -> tuple | None:
        """The end of run ``i``'s last step if ``(t, q, v)`` starts a tick's segment there.

        That is: one ulp after that end, at its very state, and no other breakpoint (the
        loads and the feed-forward torques are continuous there).
        """
        before = ends.get(i)
        if (before is None or math.nextafter(before[0], math.inf) != t or t in others[i]
                or before[1].tobytes() != q.tobytes() or before[2].tobytes() != v.tobytes()):
            return None
        return before

    def one_rhs(i: int, lost: dict[int, BaseException]) -> Callable:
        """:func:`group_rhs` of one open-loop run (a batch of one), lean.

        The same calls with the same values (so the same bits), without the per-call
        arrays and lists of many rows. The torques are looked up once per distinct stage
        time (an RK4 step's two middle stages share theirs, and a doubled step's
        half-step end is the whole step's middle): the stage times come as one array
        object per time (:func:`~spacerobot.integrate.stepping.integrate_runs`).
        """
        data, torque_at, load_at = datas[i], functions[i], f_ext[i]
        cubic = bank is not None
        tau_full = np.zeros(model.nv)  # (the base's six stay zero)
        seen: list = [None]  # the stage times of the torques in tau_full

        def rhs(rows: np.ndarray, q: np.ndarray, v: np.ndarray, times: np.ndarray,
                stage: str | None) -> tuple[np.ndarray, np.ndarray]:
            qj = q[0]
            t_j = times.item()
            try:
                fk(model, data, qj)
                if times is not seen[0]:
                    seen[0] = None
                    tau_full[6:] = bank.rows((i,), (t_j,))[0] if cubic else torque_at(t_j)
                    seen[0] = times
                acc = aba(model, data, qj, v[0], tau_full, load_at(data, t_j))
            except Exception as exc:  # recorded for this run only
                lost.setdefault(int(rows[0]), exc)
                return v, np.full_like(v, np.nan)
            return v, acc[None]

        return rhs

    def group_rhs(members: np.ndarray, lost: dict[int, BaseException]) -> Callable:
        """The right-hand side of the runs ``members`` (rows: their positions in it)."""
        if len(members) == 1 and control[int(members[0])] is None:
            return one_rhs(int(members[0]), lost)

        def rhs(rows: np.ndarray, q: np.ndarray, v: np.ndarray, times: np.ndarray,
                stage: str | None) -> tuple[np.ndarray, np.ndarray]:
            out = np.empty_like(v)
            runs = members[rows]
            tau_rows = np.zeros((len(runs), model.nv))  # (the base's six stay zero)
            if bank is not None:
                if times is not last[0]:  # (else the second stage at the same times)
                    last[:] = [times, bank(runs, times)]
                tau_rows[:, 6:] = last[1]
            ids, ts, local = runs.tolist(), times.tolist(), rows.tolist()
            for j in range(len(ids)):
                i = ids[j]
                data = datas[i]
                qj = q[j]
                try:
                    fk(model, data, qj)
                    if bank is None:
                        tau_rows[j, 6:] = functions[i](ts[j])
                    ctrl = control[i]
                    if ctrl is not None:
                        tau_rows[j, 6:] = ctrl.torque(ts[j], qj, v[j], tau_rows[j, 6:],
                                                      stage is None)
                    out[j] = aba(model, data, qj, v[j], tau_rows[j], f_ext[i](data, ts[j]))
                except Exception as exc:  # recorded for this run only
                    lost.setdefault(local[j], exc)
                    out[j] = np.nan
            return v, out

        return rhs

    def held_rhs(members: np.ndarray, lost: dict[int, BaseException]) -> Callable:
        """:func:`group_rhs` of runs with a zero-order hold, stepped by Dormand-Prince.

        The stages take the applied torques of :func:`group_prefetch`; a segment that
        starts at a tick (:func:`at_tick`) takes the acceleration of one ulp before plus
        the change the new feedback makes, ``M⁻¹ Δτ`` (ABA at rest; gravity is zero).
        """
        member_list = members.tolist()
        tau_one = np.zeros(model.nv)  # a tick's applied torques (the base's six stay zero)

        def rhs(rows: np.ndarray, q: np.ndarray, v: np.ndarray, times: np.ndarray,
                stage: str | None) -> tuple[np.ndarray, np.ndarray]:
            ahead = fetched.get(id(times))
            if ahead is not None and ahead[0] is times:  # a stage: prefetched torques
                _, m, ids, ts = ahead  # (rows: the prefetched ones)
                applied, ff = held_arrays
                end = stage == "end"
                accelerations = []
                for j, i in enumerate(ids):
                    data, qj, vj, tau_j = datas[i], q[j], v[j], applied[m, j]
                    try:
                        fk(model, data, qj)
                        # (ABA returns an array of its own: kept as it is)
                        a = aba(model, data, qj, vj, tau_j, f_ext[i](data, ts[j]))
                        if end:
                            ends[i] = (ts[j], qj, vj, ff[m, j], tau_j, a)
                    except Exception as exc:  # recorded for this run only
                        lost.setdefault(int(rows[j]), exc)
                        a = np.full(model.nv, np.nan)
                    accelerations.append(a)
                return v, (accelerations[0][None] if len(accelerations) == 1
                           else np.array(accelerations))
            if len(rows) == 1:  # one run: a tick without the arrays of many rows
                j, t_j = rows.item(), times.item()
                i = member_list[j]
                qj, vj = q[0], v[0]
                before = at_tick(i, t_j, qj, vj)
                if before is not None:  # (the same operations as below, so the same bits)
                    try:
                        tau_one[6:] = control[i].torque(t_j, qj, vj, before[3], True)
                        acc = before[5] + aba(model, datas[i], qj, zero_v, tau_one - before[4])
                    except Exception as exc:  # recorded for this run only
                        lost.setdefault(j, exc)
                        return v, np.full_like(v, np.nan)
                    return v, acc[None]
            out = np.empty_like(v)
            runs = members[rows]
            ids, ts, local = runs.tolist(), times.tolist(), rows.tolist()
            tau_rows = np.zeros((len(runs), model.nv))  # (the base's six stay zero)
            ticks = [at_tick(i, tk, qk, vk) for i, tk, qk, vk in zip(ids, ts, q, v)]
            if bank is not None and not all(ticks):
                tau_rows[:, 6:] = bank(runs, times)
            for j in range(len(ids)):
                i = ids[j]
                data, qj, ctrl, before = datas[i], q[j], control[i], ticks[j]
                try:
                    if before is not None:  # a tick: the state, loads, feed-forward as before
                        tau_rows[j, 6:] = ctrl.torque(ts[j], qj, v[j], before[3], True)
                        out[j] = before[5] + aba(model, data, qj, zero_v, tau_rows[j] - before[4])
                        continue
                    if bank is None:
                        tau_rows[j, 6:] = functions[i](ts[j])
                    ff = tau_rows[j, 6:].copy()
                    tau_rows[j, 6:] = ctrl.torque(ts[j], qj, v[j], ff, stage is None)
                    fk(model, data, qj)
                    out[j] = aba(model, data, qj, v[j], tau_rows[j], f_ext[i](data, ts[j]))
                    if stage == "end":
                        ends[i] = (ts[j], qj, v[j], ff, tau_rows[j].copy(), out[j].copy())
                except Exception as exc:  # recorded for this run only
                    lost.setdefault(local[j], exc)
                    out[j] = np.nan
            return v, out

        return rhs

    def nominal_torques(i: int) -> dict[float, tuple[list[float], np.ndarray]]:
        """Run ``i``'s feed-forward torques at the stage times of one step per segment.

        A zero-order hold makes each tick interval a segment of (usually) one
        Dormand-Prince step: its distinct stage times ``a + c (b − a)`` and the left limit
        before ``b`` (as :func:`~spacerobot.integrate.stepping.integrate_runs` makes them).
        All are evaluated at once with the bank (the same pieces and operations as
        :meth:`~spacerobot.integrate.stepping.CubicBank.rows`, so the same bits). Keyed by
        the last stage time: the distinct stage times (S,) [s] and their torques (S, nj).
        """
        parts = segments(duration, bps[i])
        starts = np.array([a for a, _ in parts])
        lengths = np.array([b - a for a, b in parts])
        inner = [starts + c * lengths for c in dict.fromkeys(DP54_C) if c != 1.0]
        ends_ = np.array([math.nextafter(b, a) for a, b in parts])
        times = np.stack([*inner, ends_], axis=1)  # (segments, S)
        values = bank(np.full(times.size, i), times.ravel()).reshape(*times.shape, -1)
        values.setflags(write=False)  # (rows of it are held and stored as they are)
        return {end: (row, values[k]) for k, (row, end) in
                enumerate(zip(times.tolist(), ends_.tolist()))}

    def group_prefetch(members: np.ndarray) -> Callable:
        """The applied torques at a Dormand-Prince step's stage times, all at once.

        The step lies inside one tick interval: the feedback held is the one of its start.
        The feed-forward torques of a step over a whole tick interval are looked up
        (:func:`nominal_torques`, checked against the step's stage times), others computed.
        """
        nominal = ({i: nominal_torques(i) for i in members.tolist()} if bank is not None
                   else None)

        def prefetch(rows: np.ndarray, times: tuple[np.ndarray, ...]) -> None:
            fetched.clear()
            ids = members[rows].tolist()
            # each stage-time array once (the last two stages share theirs), in stage order
            distinct = list({id(ts): ts for ts in times}.values())
            n, k = len(distinct), len(ids)
            lists = [ts.tolist() for ts in distinct]
            per_run = []
            for j, i in enumerate(ids):
                mine = [ts[j] for ts in lists]
                known = None if nominal is None else nominal[i].get(mine[-1])
                if known is not None and known[0] == mine:
                    per_run.append(known[1])
                elif bank is not None:
                    per_run.append(np.array(bank.rows([i] * n, mine)))
                else:
                    per_run.append(np.array([functions[i](tk) for tk in mine]))
            ff = per_run[0][:, None] if k == 1 else np.stack(per_run, axis=1)  # (n, k, nj)
            applied = np.zeros((n, k, model.nv))  # (the base's six stay zero)
            for j, i in enumerate(ids):
                applied[:, j, 6:] = control[i].held_torques(lists[0][j], ff[:, j])
            held_arrays[:] = (applied, ff)
            for m, ts in enumerate(distinct):
                fetched[id(ts)] = (ts, m, ids, lists[m])

        return prefetch

    reaches = np.ones(n_runs) if reach is None else np.asarray(reach, dtype=float)
    errors = [replay_error(duration, model.nv, float(r)) for r in reaches]
    bps = [tuple(breakpoints[i] if breakpoints is not None else ()) + tuple(ld.breakpoints())
           + (control[i].breakpoints() if control[i] is not None else ())
           for i, ld in enumerate(loads)]
    # a zero-order hold makes every tick a breakpoint: one Dormand-Prince 5(4) step per
    # tick interval (7 evaluations) instead of a doubled RK4 step (12); the others double
    held = [c is not None and c.rate_hz is not None for c in control]
    others = [set(breakpoints[i] if breakpoints is not None else ()) | set(ld.breakpoints())
              for i, ld in enumerate(loads)]  # (the breakpoints of the loads and the plan)
    nodes: list[Nodes | None] = [None] * n_runs
    groups = [(kind, np.array([i for i in range(n_runs) if held[i] == (kind == "dp54")],
                              dtype=int)) for kind in ("doubling", "dp54")]
    groups = [(kind, members) for kind, members in groups if len(members)]
    for g, (kind, members) in enumerate(groups):
        lost: dict[int, BaseException] = {}
        got = integrate_runs(
            model, np.array([inputs[i][1] for i in members]),
            np.array([inputs[i][2] for i in members]), duration,
            (held_rhs if kind == "dp54" else group_rhs)(members, lost),
            [errors[i] for i in members], tol, dt,
            max_step if max_step is not None else duration, [bps[i] for i in members], lost,
            what="replay", estimate=kind,
            prefetch=group_prefetch(members) if kind == "dp54" else None,
            progress=progress if g == len(groups) - 1 else None,  # (the slowest: the last)
            max_steps=max_steps, deadline=deadline)
        for j, i in enumerate(members.tolist()):
            nodes[i] = got[j]
            if j in lost:
                failed.setdefault(i, lost[j])
    for i, error in list(failed.items()):
        if isinstance(error, WorkLimitError):
            ctrl = control[i]
            grown = None if ctrl is None else growing_feedback(
                ctrl.kind, ctrl.ticks, ctrl.held, ctrl.rate_hz)
            cause = likely_cause(error, loads[i].loads, load_size=load_size(loads[i], error.time),
                                 feedback=grown)
            failed[i] = error.with_cause(cause)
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
