"""The tri-arm scenario on models/tri_arm: plan, replay, summary (both momentum modes).

Run:  python scripts/tri_arm.py [--dt 0.01] [--out DIR]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import spacerobot as sr
from spacerobot.results import format_summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, default=None,
                        help="time step [s] (default: the scenario's)")
    parser.add_argument("--out", type=Path, default=None,
                        help="write DIR/{ignored,considered}/result.npz")
    args = parser.parse_args()
    scenario = sr.load_scenario("tri-arm")
    print(sr.load_robot(scenario.robot).describe())
    results = sr.compare(scenario, dt=args.dt)
    print(f"\n== {scenario.name}: {scenario.description}")
    print(format_summary(results))
    if args.out is not None:
        for mode, result in results.items():
            print(f"wrote {result.save(args.out / mode)}")


if __name__ == "__main__":
    main()
