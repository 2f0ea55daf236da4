"""Benchmark: paper-3 at dt = 1 ms, one momentum mode — time per stage vs. the floor.

The floor is the time of the bare Pinocchio and linear-algebra calls the steps need
(centroidal map, joint Jacobians, frame Jacobians, one stacked LAPACK solve and one
integrate per planner stage; FK + RNEA per torque sample; FK + ABA + integrate per replay stage),
measured at a representative state and multiplied by the number of calls.

Run:  python scripts/bench.py [--scenario paper-3] [--momentum considered] [--repeat 3]
      python scripts/bench.py --versus-dof [--dt 0.001]   # time per step vs DOF
"""

from __future__ import annotations

import argparse
import time
import timeit

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

import spacerobot as sr
from spacerobot.dynamics import plan_torques, replay
from spacerobot.loads import LoadSet
from spacerobot.pipeline import initial_configuration
from spacerobot.planner import Planner, task_frame_id


def _per_call(fn, number: int = 20000) -> float:
    return min(timeit.repeat(fn, number=number, repeat=3)) / number


#: Scenarios of the time-per-step versus DOF table (``--versus-dof``).
DOF_SCENARIOS = ("paper-3", "dual-panda", "tri-arm")


def versus_dof(dt: float, repeat: int) -> None:
    """Time per step of plan, torques and replay for robots of growing DOF."""
    print(f"time per step versus DOF (momentum considered, dt = {dt} s, best of {repeat}); "
          "a shared machine: rough figures")
    print(f"{'scenario':12s}{'joints':>7s}{'nv':>4s}{'steps':>7s}{'plan':>9s}{'torques':>9s}"
          f"{'replay':>9s}{'total':>9s}{'total/nv':>10s}   [µs per step]")
    for name in DOF_SCENARIOS:
        scenario = sr.load_scenario(name).with_options("considered", dt)
        robot = sr.load_robot(scenario.robot)
        loads = LoadSet(robot, scenario.loads)
        planner = Planner(robot, scenario.tasks, loads, momentum=scenario.momentum)
        q0 = initial_configuration(robot, scenario)
        best = {"plan": np.inf, "torques": np.inf, "replay": np.inf}
        for _ in range(repeat):
            t0 = time.perf_counter()
            plan = planner.plan(q0, scenario.initial.momentum, scenario.duration, scenario.dt)
            t1 = time.perf_counter()
            tau, _ = plan_torques(robot, loads, plan.t, plan.q, plan.v, plan.a)
            t2 = time.perf_counter()
            replay(robot, loads, plan.t, plan.q[0], plan.v[0], tau)
            t3 = time.perf_counter()
            for key, value in (("plan", t1 - t0), ("torques", t2 - t1), ("replay", t3 - t2)):
                best[key] = min(best[key], value)
        steps = len(plan.t) - 1
        per = {key: 1e6 * value / steps for key, value in best.items()}
        total = sum(per.values())
        print(f"{name:12s}{robot.nj:7d}{robot.nv:4d}{steps:7d}{per['plan']:9.1f}"
              f"{per['torques']:9.1f}{per['replay']:9.1f}{total:9.1f}{total / robot.nv:10.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-3")
    parser.add_argument("--momentum", default="considered", choices=("considered", "ignored"))
    parser.add_argument("--dt", type=float, default=1e-3)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--versus-dof", action="store_true",
                        help=f"time per step for {', '.join(DOF_SCENARIOS)} (growing DOF)")
    args = parser.parse_args()
    if args.versus_dof:
        versus_dof(args.dt, args.repeat)
        return

    scenario = sr.load_scenario(args.scenario).with_options(args.momentum, args.dt)
    robot = sr.load_robot(scenario.robot)
    loads = LoadSet(robot, scenario.loads)
    planner = Planner(robot, scenario.tasks, loads, momentum=scenario.momentum)
    q0 = initial_configuration(robot, scenario)

    best = {"plan": np.inf, "torques": np.inf, "replay": np.inf}
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        plan = planner.plan(q0, scenario.initial.momentum, scenario.duration, scenario.dt)
        t1 = time.perf_counter()
        tau, _ = plan_torques(robot, loads, plan.t, plan.q, plan.v, plan.a)
        t2 = time.perf_counter()
        replay(robot, loads, plan.t, plan.q[0], plan.v[0], tau)
        t3 = time.perf_counter()
        best["plan"] = min(best["plan"], t1 - t0)
        best["torques"] = min(best["torques"], t2 - t1)
        best["replay"] = min(best["replay"], t3 - t2)
    t_all = time.perf_counter()
    result = sr.run(scenario, robot=robot)
    t_run = time.perf_counter() - t_all

    # the floor: bare calls at a representative state
    model, data = robot.model, robot.data
    q, v, a = plan.q[len(plan.t) // 2], plan.v[len(plan.t) // 2], plan.a[len(plan.t) // 2]
    fids = [task_frame_id(robot, task) for task in scenario.tasks]
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    k_mat = np.vstack(planner.matrices(q))
    rhs = np.ones(model.nv)
    fext = loads.f_ext(data, 0.0)
    tau_full = np.concatenate([np.zeros(6), tau[len(tau) // 2]])
    c = {
        "computeCentroidalMap": _per_call(lambda: pin.computeCentroidalMap(model, data, q)),
        "computeJointJacobians": _per_call(lambda: pin.computeJointJacobians(model, data)),
        "getFrameJacobian": _per_call(lambda: pin.getFrameJacobian(model, data, fids[0], lwa)),
        "solve (nv x nv)": _per_call(lambda: lapack.dgesv(k_mat, rhs)),
        "integrate": _per_call(lambda: pin.integrate(model, q, v)),
        "forwardKinematics": _per_call(lambda: pin.forwardKinematics(model, data, q)),
        "rnea(fext)": _per_call(lambda: pin.rnea(model, data, q, v, a, fext)),
        "aba(fext)": _per_call(lambda: pin.aba(model, data, q, v, tau_full, fext)),
    }
    n = len(plan.t)
    stages = 4 * (n - 1)
    floor_stage_plan = (c["computeCentroidalMap"] + c["computeJointJacobians"]
                        + len(fids) * c["getFrameJacobian"] + c["solve (nv x nv)"]
                        + c["integrate"])
    floor = {
        "plan": stages * floor_stage_plan,
        "torques": n * (c["forwardKinematics"] + c["rnea(fext)"]),
        "replay": stages * (c["forwardKinematics"] + c["aba(fext)"] + c["integrate"]),
    }
    err = np.abs(result.ee_simulated - result.ee_desired)[..., :2].max()

    print(f"{scenario.name}, momentum {scenario.momentum}, dt = {scenario.dt} s, "
          f"{n - 1} steps ({stages} RK stages), nv = {model.nv}")
    print("bare calls [µs]: " + ", ".join(f"{k} {1e6 * t:.2f}" for k, t in c.items()))
    print(f"{'stage':10s}{'time [s]':>10s}{'per step [µs]':>15s}{'floor [s]':>11s}{'ratio':>8s}")
    for key in ("plan", "torques", "replay"):
        print(f"{key:10s}{best[key]:10.3f}{1e6 * best[key] / (n - 1):15.1f}"
              f"{floor[key]:11.3f}{best[key] / floor[key]:8.1f}")
    total, total_floor = sum(best.values()), sum(floor.values())
    print(f"{'total':10s}{total:10.3f}{1e6 * total / (n - 1):15.1f}{total_floor:11.3f}"
          f"{total / total_floor:8.1f}")
    print(f"spacerobot.run (incl. IK, post-processing): {t_run:.3f} s; "
          f"replay end-effector error {err * 1e3:.3g} mm")


if __name__ == "__main__":
    main()
