"""Benchmark: the replay of paper-3 open loop vs with feedback at 100 Hz (issue 16).

Plans once, then times the replay alone (best of ``--repeat``): today's open-loop replay,
and with ``joint-pd``, ``computed-torque`` and ``task-space`` feedback at 100 Hz on an
exact plant (the ticks add breakpoints: at least two internal steps per tick).

Run:  python scripts/bench_closed_loop.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import copy
import time

import tomllib

import spacerobot as sr  # noqa: F401  (registers the built-in types)
from spacerobot.inputs.scenario import SCENARIO_DIR, scenario_from_dict
from spacerobot.runs.pipeline import prepare, torques


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    base = tomllib.loads((SCENARIO_DIR / "paper-3.toml").read_text())
    times = {}
    for kind in ("none", "joint-pd", "computed-torque", "task-space"):
        data = copy.deepcopy(base)
        if kind != "none":
            data["replay"] = {"controller": {"type": kind, "kp": 10.0, "kd": 2.0,
                                             "rate_hz": 100.0}}
        setup = prepare(scenario_from_dict(data))
        sc = setup.scenario
        plan = setup.planner.plan(setup.q0, sc.initial.momentum, sc.duration, sc.dt,
                                  tol=setup.plan_tol, max_step=sc.internal_max_step)
        tau, _, torque = torques(setup.robot, setup.loads, plan, setup.replay_tol)
        best = float("inf")
        for _ in range(args.repeat):
            start = time.perf_counter()
            sim, _ = setup.replay(plan, tau, torque)
            best = min(best, time.perf_counter() - start)
        times[kind] = best
        print(f"{kind:>16s}: replay {best:.3f} s ({sim.steps} steps), "
              f"{best / times['none']:.2f}x open loop")


if __name__ == "__main__":
    main()
