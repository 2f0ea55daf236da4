"""The ``spacerobot batch`` and ``spacerobot batch-plot`` subcommands.

Exit status of ``batch``: 0 when every run of the study finished, 1 when some failed with
a spacerobot error (singular task, unreachable start, ...; they are in the summary with
their error), 3 when some raised an unexpected exception (a bug; type, message and
traceback are in ``runs.jsonl``), 2 on a bad study file or option (nothing is run), on an
output folder in use by another batch, and when results could not be written (status
``io-error``; a full disk stops the study), 130 when interrupted (finished runs stay
recorded: continue with ``--resume``).
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path
from typing import Any


def _whole(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be ≥ 1, got '{text}'")
    return value


def add_batch_parsers(sub: Any) -> None:
    """Add ``batch`` and ``batch-plot`` to the subcommands of the ``spacerobot`` parser."""
    p = sub.add_parser("batch", help="run a study (sweep over scenarios), in parallel")
    p.add_argument("study", metavar="STUDY", type=Path, help="study TOML file")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="output folder: summary.csv (+ .parquet), runs.jsonl, study.json")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_whole, metavar="N",
                       help="local worker processes (default: all cores; 1 = in this process)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on a Dask distributed cluster (e.g. tcp://host:8786)")
    p.add_argument("--resume", action="store_true",
                   help="continue the study in DIR: skip the runs already recorded")
    p.add_argument("--save-results", action="store_true",
                   help="also write DIR/runs/HASH/result.npz for every run")
    p.add_argument("--chunk-size", type=_whole, metavar="N",
                   help="runs per unit of work sent to a worker; the runs of a chunk that "
                        "share a robot and tasks are advanced together (default: two chunks "
                        "per worker, at most 64 runs)")
    p.add_argument("--dry-run", action="store_true",
                   help="check the study and list its runs; run nothing")
    from . import add_timeout_option

    add_timeout_option(p)

    p = sub.add_parser("batch-plot", help="plot a metric of a study against a swept value, "
                       "or its distribution (box, violin) per value of a key")
    p.add_argument("dir", metavar="DIR", type=Path, help="output folder of 'spacerobot batch'")
    p.add_argument("--kind", default="line", metavar="KIND",
                   help="line (METRIC against --x, one line per --hue value; the default), "
                   "box or violin (one per --hue value, per --x value if given)")
    p.add_argument("--x", metavar="KEY", help="numeric column for the x axis (--kind line; "
                   "box, violin: a column whose values are the categories along x)")
    p.add_argument("--y", required=True, metavar="METRIC", help="numeric metric column")
    p.add_argument("--hue", metavar="KEY", help="one line (box, violin) per value of this column")
    p.add_argument("--out", type=Path, metavar="FILE",
                   help="image file (default: DIR/plot-METRIC-vs-KEY.png; box and violin: "
                   "DIR/plot-METRIC-KIND-by-HUE-per-X.png)")
    p.add_argument("--logx", action="store_true", help="logarithmic x axis")
    p.add_argument("--logy", action="store_true", help="logarithmic y axis")


def _cmd_batch(args: argparse.Namespace) -> int:
    from ..errors import BatchError
    from ..runs.batch import RUNS_FILE, open_executor, run_study
    from ..runs.progress import terminal_progress
    from ..runs.study import load_study

    with terminal_progress(unit="run") as bar:  # (a bar on a terminal only)
        study = load_study(args.study, None if bar is None else
                           lambda done, total: bar("checking the study", done, total))
    if args.timeout is not None:
        study = study.with_timeout(args.timeout)
    if args.dry_run:
        print(f"{study.name}: {len(study.runs)} runs ({args.study}); swept: "
              f"{', '.join(study.labels)}")
        for run in study.runs:
            shown = ", ".join(f"{k}={v!r}" for k, v in run.values.items())
            print(f"{run.index:6d}  {run.hash[:12]}  {shown}")
        return 0
    if args.out is None:
        raise BatchError("batch: --out DIR is required (or --dry-run)")
    records = args.out / RUNS_FILE
    print(f"{study.name}: {len(study.runs)} runs -> {args.out}", flush=True)

    def terminate(signum: int, frame: object) -> None:  # SIGTERM: stop as on Ctrl-C
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, terminate)
    try:
        with open_executor(args.workers, args.scheduler) as executor:
            report = run_study(study, args.out, executor, resume=args.resume,
                               save_results=args.save_results, chunk_size=args.chunk_size)
    except KeyboardInterrupt:
        print(f"spacerobot: interrupted; finished runs are recorded in {records}; continue "
              f"with --resume", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(f"ran {report.ran} runs ({report.skipped} already recorded); "
          f"ok {report.ok}, failed {report.failed}, "
          + (f"io-errors {report.io_errors}, " if report.io_errors else "")
          + f"errors {report.errors} of {report.total}")
    print(f"wrote {report.summary}" + (f" and {report.parquet}" if report.parquet else ""))
    if report.failed:
        print(f"{report.failed} of {report.total} runs failed (status, error_type, error in "
              f"{report.summary})", file=sys.stderr)
    if report.io_errors:
        print(f"spacerobot: error: {report.io_errors} runs could not save their result "
              f"(status io-error; first: {report.first_io_error}); continue with --resume",
              file=sys.stderr)
    if report.errors:
        print(f"spacerobot: {report.errors} runs raised an unexpected exception — a bug, "
              f"please report it; tracebacks in {records}", file=sys.stderr)
    return report.exit_status


def _cmd_batch_plot(args: argparse.Namespace) -> int:
    from ..errors import BatchError
    from ..viz.studyplot import (
        check_kind,
        default_plot_path,
        plot_distribution,
        plot_study,
        save_figure,
    )

    kind = check_kind(args.kind)
    if kind == "line":
        if args.x is None:
            raise BatchError("batch-plot: --kind line needs --x KEY (the x axis); --kind box "
                             "and violin need none")
        out = args.out if args.out is not None else default_plot_path(args.dir, args.x, args.y)
        plot = plot_study(args.dir, args.x, args.y, args.hue, logx=args.logx, logy=args.logy)
    else:
        if args.logx:
            raise BatchError(f"batch-plot: --logx is for --kind line; --kind {kind} has "
                             "categories along x (the values of --x)")
        out = args.out if args.out is not None else default_plot_path(
            args.dir, args.x, args.y, kind, args.hue)
        plot = plot_distribution(args.dir, args.y, args.hue, x=args.x, kind=kind,
                                 logy=args.logy)
    path = save_figure(plot.figure, out)
    if plot.not_ok:
        print(f"note: {plot.not_ok} runs that did not finish are not plotted")
    if plot.no_value:
        print(f"note: {plot.no_value} runs without a value of {args.y} are not plotted")
    if plot.empty:
        print(f"note: no run of {'; '.join(plot.empty)} has a value of {args.y} (not drawn)")
    if plot.not_positive:
        print(f"note: {plot.not_positive} points ≤ 0 are not shown on the log axis")
    print(f"wrote {path}")
    return 0


BATCH_COMMANDS = {"batch": _cmd_batch, "batch-plot": _cmd_batch_plot}
