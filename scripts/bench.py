"""Benchmark: paper-3 at output dt = 1 ms, one momentum mode — time per stage vs. the floor.

Stages as :func:`spacerobot.run` does them: the plan (error-controlled RKMK4, dense output
on the grid), the torques (RNEA at the plan's nodes and knots, splines on the grid), the replay (its
own steps, dense output). The floor is the time of the bare Pinocchio and LAPACK calls for
the steps actually taken, measured at a representative state and multiplied by the number
of calls: per planner evaluation the centroidal map, the joint Jacobians, one frame Jacobian
per task, one stacked solve and one integrate; per planner node the analytic acceleration
(FK with v, classical frame accelerations, dAg, one solve) and the conditioning (one SVD);
per torque node FK + RNEA; per replay evaluation FK + ABA + integrate; per output sample the
forward kinematics and frames of plan and replay.

Run:  python scripts/bench.py [--scenario paper-3] [--momentum considered] [--repeat 5]
      python scripts/bench.py --tolerance 1e-6          # another accuracy target [m]
      python scripts/bench.py --fixed                   # also the fixed-step path (dt steps)
      python scripts/bench.py --duration                # cost vs duration (5, 10, 20 s)
      python scripts/bench.py --versus-dof              # cost vs DOF (paper, dual Panda, 3 arms)
      python scripts/bench.py --batch [--points 100]    # runs/min of the paper-2 force sweep
      python scripts/bench.py --versus-dof --seconds 1  # the first second of each (a smoke test)
      python scripts/bench.py --versus OLD_TREE --rounds 5  # this tree against another
                                                # checkout (e.g. git worktree add OLD_TREE REV):
                                                # child processes alternated, medians, new/old
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
import timeit
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

import spacerobot as sr

# --versus a checkout from before the subpackages (flat modules). Decided by where
# spacerobot lives: an editable install of another checkout would otherwise supply the
# subpackage modules that this one lacks (its import finder maps them).
if (Path(sr.__file__).parent / "runs").is_dir():
    from spacerobot.physics.dynamics import plan_torques, replay
    from spacerobot.runs.pipeline import RunCache, prepare, torques
else:  # pragma: no cover
    from spacerobot.dynamics import plan_torques, replay
    from spacerobot.pipeline import RunCache, prepare, torques

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
STUDY = Path(__file__).resolve().parent / "paper-2-force-study.toml"
#: Scenarios of the cost versus DOF table (``--versus-dof``).
DOF_SCENARIOS = ("paper-3", "dual-panda", "tri-arm")


def _per_call(fn, number: int = 20000) -> float:
    return min(timeit.repeat(fn, number=number, repeat=3)) / number


def stages(scenario: sr.Scenario, robot: sr.Robot, repeat: int) -> dict:
    """Best-of-``repeat`` times of plan, torques and replay, as ``spacerobot.run`` runs them."""
    setup = prepare(scenario, robot=robot)  # the planner, start and tolerance shares of run
    loads, planner, q0 = setup.loads, setup.planner, setup.q0
    tol, replay_tol = setup.plan_tol, setup.replay_tol
    max_step = scenario.internal_max_step
    best = {"plan": np.inf, "torques": np.inf, "replay": np.inf}
    for _ in range(repeat):
        t0 = time.perf_counter()
        plan = planner.plan(q0, scenario.initial.momentum, scenario.duration, scenario.dt,
                            tol=tol, max_step=max_step)
        t1 = time.perf_counter()
        nodes = plan.nodes
        if tol is None or replay_tol is None or nodes is None:
            tau, _ = plan_torques(robot, loads, plan.t, plan.q, plan.v, plan.a)
            t2 = time.perf_counter()
            sim = replay(robot, loads, plan.t, plan.q[0], plan.v[0], tau)
        else:
            tau, _, spline = torques(robot, loads, plan, replay_tol)  # as spacerobot.run
            t2 = time.perf_counter()
            sim = replay(robot, loads, plan.t, plan.q[0], plan.v[0], tau, tol=replay_tol,
                         max_step=max_step, breakpoints=planner.breakpoints(),
                         torque=spline, reach=plan.reach)  # (the spline, as run passes it)
        t3 = time.perf_counter()
        for key, value in (("plan", t1 - t0), ("torques", t2 - t1), ("replay", t3 - t2)):
            best[key] = min(best[key], value)
    return {"best": best, "plan": plan, "planner": planner, "loads": loads, "tau": tau,
            "sim": sim, "q0": q0}


def floor(robot: sr.Robot, out: dict, replay_evals: int, replay_steps: int) -> dict:
    """Bare-call floor of each stage for the calls the run made."""
    model, data = robot.model, robot.data
    plan, planner, loads = out["plan"], out["planner"], out["loads"]
    k = len(plan.t) // 2
    q, v, a = plan.q[k], plan.v[k], plan.a[k]
    fids = planner.frame_ids
    system = np.vstack(planner.matrices(q))
    rhs = np.ones(model.nv)
    gjm = system[6:, 6:].copy()
    fext = loads.f_ext(data, 0.0)
    tau_full = np.concatenate([np.zeros(6), out["tau"][k]])
    c = {
        "computeCentroidalMap": _per_call(lambda: pin.computeCentroidalMap(model, data, q)),
        "computeJointJacobians": _per_call(lambda: pin.computeJointJacobians(model, data)),
        "getFrameJacobian": _per_call(lambda: pin.getFrameJacobian(model, data, fids[0], LWA)),
        "dgesv": _per_call(lambda: lapack.dgesv(system, rhs)),
        "dgesdd": _per_call(lambda: lapack.dgesdd(gjm, compute_uv=0)),
        "integrate": _per_call(lambda: pin.integrate(model, q, v)),
        "forwardKinematics": _per_call(lambda: pin.forwardKinematics(model, data, q)),
        "forwardKinematics(q,v,a)": _per_call(
            lambda: pin.forwardKinematics(model, data, q, v, a)),
        "getFrameClassicalAcceleration": _per_call(
            lambda: pin.getFrameClassicalAcceleration(model, data, fids[0], LWA)),
        "computeCentroidalMapTimeVariation": _per_call(
            lambda: pin.computeCentroidalMapTimeVariation(model, data, q, v)),
        "updateFramePlacement": _per_call(lambda: pin.updateFramePlacement(model, data,
                                                                           fids[0])),
        "rnea(fext)": _per_call(lambda: pin.rnea(model, data, q, v, a, fext)),
        "aba(fext)": _per_call(lambda: pin.aba(model, data, q, v, tau_full, fext)),
    }
    nodes = plan.nodes
    n_out = len(plan.t)
    evals = nodes.evaluations if nodes is not None else 4 * (n_out - 1)
    n_nodes = len(nodes.t) if nodes is not None else n_out
    per_eval = (c["computeCentroidalMap"] + c["computeJointJacobians"]
                + len(fids) * c["getFrameJacobian"] + c["dgesv"] + c["integrate"])
    per_node = (c["forwardKinematics(q,v,a)"] + len(fids) * c["getFrameClassicalAcceleration"]
                + c["computeCentroidalMapTimeVariation"] + c["dgesv"] + c["dgesdd"])
    per_sample = c["computeCentroidalMap"] + len(fids) * c["updateFramePlacement"]
    dense = n_out * c["integrate"] if nodes is not None else 0.0
    return {
        "calls": c,
        "plan": evals * per_eval + n_nodes * per_node + n_out * per_sample + dense,
        "torques": n_nodes * (c["forwardKinematics"] + c["rnea(fext)"]),
        "replay": replay_evals * (c["forwardKinematics"] + c["aba(fext)"] + c["integrate"])
        + (n_out * c["integrate"] if replay_steps != n_out - 1 else 0.0),
    }


def report(scenario: sr.Scenario, robot: sr.Robot, repeat: int, label: str) -> None:
    out = stages(scenario, robot, repeat)
    plan = out["plan"]
    nodes_replay = (out["sim"].evaluations, out["sim"].steps)
    fl = floor(robot, out, *nodes_replay)
    n = len(plan.t)
    nodes = plan.nodes
    result = sr.run(scenario, robot=robot)
    err = np.abs(result.ee_simulated - result.ee_desired)[..., :2].max()
    t_run = min(_timed(lambda: sr.run(scenario, robot=robot)) for _ in range(repeat))
    t_summary = min(_timed(lambda: sr.run(scenario, robot=robot, outputs="summary"))
                    for _ in range(repeat))
    steps = f"{len(nodes.t) - 1} plan steps" if nodes is not None else f"{n - 1} steps"
    print(f"{label}: {scenario.name}, momentum {scenario.momentum}, output dt = {scenario.dt} s "
          f"({n} samples), tolerance {scenario.tolerance} m; {steps}, "
          f"{nodes_replay[1]} replay steps; nv = {robot.nv}")
    print("  bare calls [µs]: " + ", ".join(f"{k} {1e6 * t:.2f}" for k, t in fl["calls"].items()))
    print(f"  {'stage':10s}{'time [s]':>10s}{'floor [s]':>11s}{'ratio':>8s}")
    best = out["best"]
    for key in ("plan", "torques", "replay"):
        print(f"  {key:10s}{best[key]:10.3f}{fl[key]:11.3f}{best[key] / fl[key]:8.1f}")
    total, total_floor = sum(best.values()), sum(fl[k] for k in ("plan", "torques", "replay"))
    print(f"  {'total':10s}{total:10.3f}{total_floor:11.3f}{total / total_floor:8.1f}")
    print(f"  spacerobot.run (incl. IK, result arrays): {t_run:.3f} s; outputs='summary': "
          f"{t_summary:.3f} s; replay end-effector error {err * 1e3:.3g} mm")


def child_json(scenario: sr.Scenario, robot: sr.Robot) -> None:
    """One warm-up, then one timing of each stage and of ``spacerobot.run``, as JSON."""
    stages(scenario, robot, 1)
    best = stages(scenario, robot, 1)["best"]
    t_run = _timed(lambda: sr.run(scenario, robot=robot))
    print(json.dumps({**best, "total": sum(best.values()), "run": t_run}))


def _timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def versus_duration(scenario: sr.Scenario, robot: sr.Robot, repeat: int) -> None:
    """Cost for the same manoeuvre done in 2.5, 5 and 10 s.

    The lines' phases are stretched by ``k`` and the loads scaled by ``1/k²`` (the same
    path and, in the satellite's frame, the same dynamics, k times slower).
    """
    print("cost versus duration (lines stretched by k, loads scaled by 1/k²)")
    for k in (0.5, 1.0, 2.0):
        tasks = []
        for task in scenario.tasks:
            traj = task.trajectory
            if isinstance(traj, sr.Line):
                traj = sr.Line(traj.start, traj.end, k * traj.t_accel, k * traj.t_cruise,
                               k * traj.t_decel, k * traj.t_start, traj.r0,
                               None if traj.r0 is None else traj.r0 @ pin.exp3(traj.axis_angle))
            tasks.append(replace(task, trajectory=traj))
        loads = [replace(load, force=np.asarray(load.force) / k**2,
                         moment=np.asarray(load.moment) / k**2) for load in scenario.loads]
        case = replace(scenario, tasks=tasks, loads=loads, duration=k * scenario.duration)
        total = sum(stages(case, robot, repeat)["best"].values())
        print(f"  {case.duration:5.1f} s: {total:.3f} s, {total / case.duration * 1e3:.1f} ms "
              "per simulated second")


def versus_dof(dt: float, repeat: int, tolerance: float | None,
               seconds: float | None = None) -> None:
    """Cost per plan step and per output sample for robots of growing DOF.

    ``seconds``: only the first seconds of each scenario [s] (default: all of it).
    """
    print(f"cost versus DOF (momentum considered, output dt = {dt} s, best of {repeat})")
    print(f"  {'scenario':12s}{'joints':>7s}{'nv':>4s}{'steps':>7s}{'total [s]':>11s}"
          f"{'µs/step':>9s}{'µs/step/nv':>12s}")
    for name in DOF_SCENARIOS:
        scenario = sr.load_scenario(name)
        if seconds is not None:
            scenario = replace(scenario, duration=seconds)
        scenario = scenario.with_options("considered", dt)
        if tolerance is not None:
            scenario = replace(scenario, tolerance=tolerance)
        robot = sr.load_robot(scenario.robot)
        out = stages(scenario, robot, repeat)
        nodes = out["plan"].nodes
        steps = len(nodes.t) - 1 if nodes is not None else len(out["plan"].t) - 1
        total = sum(out["best"].values())
        per = 1e6 * total / steps
        print(f"  {name:12s}{robot.nj:7d}{robot.nv:4d}{steps:7d}{total:11.3f}{per:9.1f}"
              f"{per / robot.nv:12.2f}")


def batch(points: int, workers: int, tolerance: float | None) -> None:
    """Runs per minute of the paper-2 force sweep (both modes), serially and with workers."""
    data = tomllib.loads(STUDY.read_text(encoding="utf-8"))
    for axis in data["zip"].values():
        axis["linspace"][2] = points
    if tolerance is not None:
        data.setdefault("set", {})["planner.tolerance"] = tolerance
    study = sr.study_from_dict(data, source=str(STUDY), base_dir=STUDY.parent)
    n = len(study.runs)
    cache = RunCache()
    scenarios = [spec.build() for spec in study.runs]
    sr.run(scenarios[0], cache=cache, outputs="summary")  # robot and start loaded once
    alone = _timed(lambda: [sr.run(s, cache=cache, outputs="summary") for s in scenarios])
    with tempfile.TemporaryDirectory() as tmp:
        serial = _timed(lambda: sr.run_study(study, Path(tmp) / "serial", progress=False))
        with ProcessPoolExecutor(workers) as pool:
            pooled = _timed(lambda: sr.run_study(study, Path(tmp) / "pool", pool,
                                                 progress=False))
    tol = study.runs[0].build().tolerance
    print(f"batch: paper-2 force sweep, {n} runs, tolerance {tol} m, {os.cpu_count()} cores:")
    print(f"  one run after the other (spacerobot.run) {60 * n / alone:7.0f} runs/min")
    print(f"  runner, serial (runs advanced together)  {60 * n / serial:7.0f} runs/min")
    print(f"  runner, {workers} worker processes            {60 * n / pooled:7.0f} runs/min "
          "(pool start included)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-3")
    parser.add_argument("--momentum", default="considered", choices=("considered", "ignored"))
    parser.add_argument("--dt", type=float, default=1e-3, help="output step [s]")
    parser.add_argument("--tolerance", type=float, help="[planner] tolerance [m]")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--fixed", action="store_true", help="also the fixed-step path")
    parser.add_argument("--duration", action="store_true", help="cost versus duration")
    parser.add_argument("--versus-dof", action="store_true", help="cost versus DOF")
    parser.add_argument("--seconds", type=float, help="only the first SECONDS of each "
                        "scenario [s] (a smoke test of the script; default: all of it)")
    parser.add_argument("--batch", action="store_true", help="batch throughput (runs/min)")
    parser.add_argument("--points", type=int, default=100,
                        help="force magnitudes of the batch sweep (x 2 modes)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--versus", type=Path, help="another checkout to time side by side")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of --versus")
    parser.add_argument("--child-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.versus is not None:
        from _versus import alternate
        from _versus import report as report_versus

        passed = ["--scenario", args.scenario, "--momentum", args.momentum, "--dt",
                  str(args.dt)] + ([] if args.tolerance is None
                                   else ["--tolerance", str(args.tolerance)])
        print(f"{args.scenario} ({args.momentum}, dt = {args.dt} s): {args.versus} (old) "
              f"vs. {Path(__file__).resolve().parent.parent} (new)")
        results = alternate(Path(__file__).resolve(), args.versus,
                            Path(__file__).resolve().parent.parent, passed, args.rounds)
        report_versus(results, {"plan": "s", "torques": "s", "replay": "s", "total": "s",
                                "run": "s"})
        return

    scenario = sr.load_scenario(args.scenario)
    if args.seconds is not None:
        scenario = replace(scenario, duration=args.seconds)
    scenario = scenario.with_options(args.momentum, args.dt)
    if args.tolerance is not None:
        scenario = replace(scenario, tolerance=args.tolerance)
    robot = sr.load_robot(scenario.robot)
    if args.child_json:
        child_json(scenario, robot)
        return
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    report(scenario, robot, args.repeat, "default path")
    if args.fixed:
        report(replace(scenario, tolerance=None), robot, max(1, args.repeat // 2),
               "fixed steps")
    if args.duration:
        versus_duration(scenario, robot, args.repeat)
    if args.versus_dof:
        versus_dof(args.dt, args.repeat, args.tolerance, args.seconds)
    if args.batch:
        batch(args.points, args.workers, args.tolerance)


if __name__ == "__main__":
    main()
