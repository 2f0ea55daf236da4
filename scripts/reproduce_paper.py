"""Reproduce the paper's Section 4: the three situations, momentum ignored vs considered.

Prints one table per situation (replayed tracking errors, torques at start and end, final
satellite pose, base residual) and writes the result files.

Run:  python scripts/reproduce_paper.py [--out spacerobot-results] [--dt 0.001]
      python scripts/reproduce_paper.py --dt 0.01 --duration 1   # a smoke test: 1 s of each
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import spacerobot as sr
from spacerobot.runs.results import format_summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("spacerobot-results"))
    parser.add_argument("--dt", type=float, default=1e-3, help="time step [s]")
    parser.add_argument("--duration", type=float, help="only the first DURATION seconds of "
                        "each situation [s] (default: all of it, as in the paper)")
    args = parser.parse_args()
    for name in ("paper-1", "paper-2", "paper-3"):
        scenario = sr.load_scenario(name)
        if args.duration is not None:
            scenario = replace(scenario, duration=args.duration)
        results = sr.compare(scenario, dt=args.dt)
        print(f"\n== {name}: {scenario.description}")
        print(format_summary(results))
        for mode, result in results.items():
            result.save(args.out / name / mode)
    print(f"\nresults in {args.out}/<situation>/<mode>/result.npz")


if __name__ == "__main__":
    main()
