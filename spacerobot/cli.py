"""The ``spacerobot`` command: run, compare, list scenarios, inspect a URDF.

Every bad input ends with a one-line ``spacerobot: error: ...`` on stderr and exit status
2; result files are written only after the whole run has succeeded (atomically).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from ._version import __version__
from .batch_cli import BATCH_COMMANDS, add_batch_parsers
from .errors import ResultError, SpaceRobotError


def _check_out(out: Path) -> None:
    """Fail before the run (not after it) when ``--out`` cannot be a folder."""
    for folder in (out, *out.parents):
        if folder.exists():
            if not folder.is_dir():
                raise ResultError(f"--out {out}: {folder} exists and is not a folder")
            if not os.access(folder, os.W_OK | os.X_OK):
                raise ResultError(f"--out {out}: {folder} is not writable")
            return


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got '{text}'")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="spacerobot",
        description="Plan the motion of free-floating space robots under external loads "
        "(nonconserved linear and angular momenta).",
    )
    parser.add_argument("--version", action="version", version=f"spacerobot {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", help="plan, compute torques and replay one scenario")
    p.add_argument("scenario", metavar="SCENARIO",
                   help="built-in scenario name (see 'scenarios') or a TOML file")
    p.add_argument("--momentum", choices=("considered", "ignored"),
                   help="override the scenario's momentum mode")
    p.add_argument("--dt", type=_positive_float, metavar="S", help="override the time step [s]")
    p.add_argument("--out", required=True, type=Path, metavar="DIR",
                   help="output folder for result.npz")

    p = sub.add_parser("compare", help="run a scenario with momentum ignored and considered")
    p.add_argument("scenario", metavar="SCENARIO", help="built-in scenario name or a TOML file")
    p.add_argument("--dt", type=_positive_float, metavar="S", help="override the time step [s]")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="output folder (default: spacerobot-results/SCENARIO); gets "
                   "ignored/result.npz and considered/result.npz")

    sub.add_parser("scenarios", help="list the built-in scenarios")

    p = sub.add_parser("info", help="show what the loader finds in a URDF")
    p.add_argument("urdf", metavar="URDF", help="URDF file or built-in model name")

    add_batch_parsers(sub)  # batch studies: batch, batch-plot
    return parser


def _cmd_run(args: argparse.Namespace) -> int:
    from .pipeline import run
    from .results import format_summary

    _check_out(args.out)
    result = run(args.scenario, args.momentum, args.dt)
    path = result.save(args.out)
    print(format_summary({result.mode: result}))
    print(f"wrote {path}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .pipeline import compare
    from .results import format_summary
    from .scenario import load_scenario

    scenario = load_scenario(args.scenario)
    out = args.out if args.out is not None else Path("spacerobot-results") / scenario.name
    for mode in ("ignored", "considered"):
        _check_out(out / mode)
    results = compare(scenario, args.dt)
    paths = [result.save(out / mode) for mode, result in results.items()]  # both, then print
    print(f"{scenario.name}: {scenario.description}")
    print(format_summary(results))
    for path in paths:
        print(f"wrote {path}")
    return 0


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from .scenario import builtin_scenarios, load_scenario

    for name, path in builtin_scenarios().items():
        print(f"{name:10s} {load_scenario(path).description}  ({path})")
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from .robot import load_robot

    print(load_robot(args.urdf).describe())
    return 0


_COMMANDS = {"run": _cmd_run, "compare": _cmd_compare, "scenarios": _cmd_scenarios,
             "info": _cmd_info}
_COMMANDS.update(BATCH_COMMANDS)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``spacerobot`` command; returns the exit status."""
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        status = _COMMANDS[args.command](args)
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
        return status
    except SpaceRobotError as exc:
        print(f"spacerobot: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
