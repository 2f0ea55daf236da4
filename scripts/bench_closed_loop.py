"""Benchmark: the replay of paper-3 open loop vs with feedback at 100 Hz (issue 16).

Plans once per controller, then times the replay alone (with the controller's
construction): today's open-loop replay, and with ``joint-pd``, ``computed-torque`` and
``task-space`` feedback at 100 Hz on an exact plant. The four are timed in turn, round
after round (the machine's load then weighs on all alike), and the median of the rounds is
reported with the internal steps and right-hand-side evaluations. The time is the
process's CPU time (``time.process_time``): on a machine shared with other work it varies
much less than the wall time. ``--continuous`` adds joint PD without a rate.

Run:  python scripts/bench_closed_loop.py [--repeat 5] [--continuous]
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import tomllib

import spacerobot as sr  # noqa: F401  (registers the built-in types)
from spacerobot.inputs.scenario import SCENARIO_DIR, scenario_from_dict
from spacerobot.runs.pipeline import prepare, torques


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--continuous", action="store_true",
                        help="also joint PD without a rate (continuous feedback)")
    args = parser.parse_args()
    base = tomllib.loads((SCENARIO_DIR / "paper-3.toml").read_text())
    kinds = ["none", "joint-pd", "computed-torque", "task-space"]
    if args.continuous:
        kinds.append("joint-pd continuous")
    cases = {}
    for kind in kinds:
        data = copy.deepcopy(base)
        if kind != "none":
            controller = {"type": kind.split()[0], "kp": 10.0, "kd": 2.0}
            if not kind.endswith("continuous"):
                controller["rate_hz"] = 100.0
            data["replay"] = {"controller": controller}
        setup = prepare(scenario_from_dict(data))
        sc = setup.scenario
        plan = setup.planner.plan(setup.q0, sc.initial.momentum, sc.duration, sc.dt,
                                  tol=setup.plan_tol, max_step=sc.internal_max_step)
        tau, _, torque = torques(setup.robot, setup.loads, plan, setup.replay_tol)
        cases[kind] = (setup, plan, tau, torque)
    times: dict[str, list[float]] = {kind: [] for kind in kinds}
    sims = {}
    for _ in range(args.repeat):
        for kind in kinds:
            setup, plan, tau, torque = cases[kind]
            start = time.process_time()
            sims[kind], _ = setup.replay(plan, tau, torque)
            times[kind].append(time.process_time() - start)
    open_loop = statistics.median(times["none"])
    for kind in kinds:
        median = statistics.median(times[kind])
        sim = sims[kind]
        print(f"{kind:>20s}: replay {median:.3f} s (median of {args.repeat}; {sim.steps} steps, "
              f"{sim.evaluations} evaluations, {sim.rejected} rejected), "
              f"{median / open_loop:.2f}x open loop")


if __name__ == "__main__":
    main()
