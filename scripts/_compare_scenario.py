"""Shared body of the per-robot scripts: describe the robot, compare both momentum modes."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import spacerobot as sr
from spacerobot.runs.results import format_summary


def main(name: str, description: str) -> None:
    """Run scenario ``name`` in both momentum modes and print the summary."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--dt", type=float, default=None,
                        help="time step [s] (default: the scenario's)")
    parser.add_argument("--duration", type=float, default=None,
                        help="only the first DURATION seconds of the manoeuvre [s]")
    parser.add_argument("--out", type=Path, default=None,
                        help="write DIR/{ignored,considered}/result.npz")
    args = parser.parse_args()
    scenario = sr.load_scenario(name)
    if args.duration is not None:
        scenario = replace(scenario, duration=args.duration)
    print(sr.load_robot(scenario.robot).describe())
    results = sr.compare(scenario, dt=args.dt)
    print(f"\n== {scenario.name}: {scenario.description}")
    print(format_summary(results))
    if args.out is not None:
        for mode, result in results.items():
            print(f"wrote {result.save(args.out / mode)}")
