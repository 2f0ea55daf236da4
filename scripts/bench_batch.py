"""Benchmark of the batch runner on the example study (paper-2, force sweep, both modes).

Prints runs per minute of the same runs one after the other through ``spacerobot.run``, of
the runner serially (in this process; the runs of a chunk advanced together) and with a
local process pool of 2 workers, and the speed-ups. Run by hand; the figures depend on the
load of the machine.

    python scripts/bench_batch.py                 # the study as shipped (dt = 1 ms, 18 runs)
    python scripts/bench_batch.py --dt 0.01       # coarser and faster
    python scripts/bench_batch.py --dt 0.02 --points 1 --duration 1   # a smoke test
    python scripts/bench_batch.py --points 100 --tolerance 1e-6   # 200 runs, 1e-3 mm target
    python scripts/bench_batch.py --versus OLD_TREE --rounds 5    # against another checkout
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


import spacerobot as sr

# --versus a checkout from before the subpackages (flat modules). Decided by where
# spacerobot lives: an editable install of another checkout would otherwise supply the
# subpackage modules that this one lacks (its import finder maps them).
if (Path(sr.__file__).parent / "runs").is_dir():
    from spacerobot.runs.batch import read_records, run_study
    from spacerobot.runs.pipeline import RunCache
    from spacerobot.runs.study import study_from_dict
else:  # pragma: no cover
    from spacerobot.batch import read_records, run_study
    from spacerobot.pipeline import RunCache
    from spacerobot.study import study_from_dict

STUDY = Path(__file__).resolve().parent / "paper-2-force-study.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, help="override the study's time step [s]")
    parser.add_argument("--duration", type=float,
                        help="override the study's duration [s] (default: the scenario's)")
    parser.add_argument("--workers", type=int, default=2, help="pool size (default 2)")
    parser.add_argument("--points", type=int, help="force magnitudes (default: the study's 9)")
    parser.add_argument("--tolerance", type=float,
                        help="override [planner] tolerance [m] (default: the scenario's)")
    parser.add_argument("--skip-overhead", action="store_true",
                        help="skip the runs one after the other through spacerobot.run")
    parser.add_argument("--versus", type=Path, help="another checkout to time side by side")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of --versus")
    parser.add_argument("--child-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.versus is not None:
        from _versus import alternate, report

        passed = ["--workers", str(args.workers)]
        for flag, value in (("--dt", args.dt), ("--duration", args.duration),
                            ("--points", args.points),
                            ("--tolerance", args.tolerance)):
            if value is not None:
                passed += [flag, str(value)]
        print(f"{STUDY.name}: {args.versus} (old) vs. {STUDY.parent.parent} (new)")
        results = alternate(Path(__file__).resolve(), args.versus, STUDY.parent.parent,
                            passed, args.rounds)
        report(results, {"serial": "runs/min", "pooled": "runs/min"})
        return

    data = tomllib.loads(STUDY.read_text(encoding="utf-8"))
    if args.dt is not None:
        data.setdefault("set", {})["dt"] = args.dt
    if args.duration is not None:
        data.setdefault("set", {})["duration"] = args.duration
    if args.tolerance is not None:
        data.setdefault("set", {})["planner.tolerance"] = args.tolerance
    if args.points is not None:
        for axis in data["zip"].values():
            axis["linspace"][2] = args.points
    study = study_from_dict(data, source=str(STUDY), base_dir=STUDY.parent)
    n = len(study.runs)
    if args.child_json:
        print(json.dumps(_throughput(study, args.workers)))
        return
    print(f"study {study.name}: {n} runs, dt = {study.base['dt']} s; {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f} (shared machine: rough figures)")

    # the same runs one after the other through spacerobot.run (the single-run path)
    bare = []
    cache = RunCache()
    scenarios = [] if args.skip_overhead else [spec.build() for spec in study.runs]
    if scenarios:
        sr.run(scenarios[0], cache=cache, outputs="summary")  # robot and start once
    for scenario in scenarios:
        start = time.perf_counter()
        sr.run(scenario, cache=cache, outputs="summary")
        bare.append(time.perf_counter() - start)
    tol = study.runs[0].build().tolerance
    print(f"tolerance {tol} m; the runner asks for summary outputs unless results are saved")

    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        report = run_study(study, Path(tmp) / "serial", progress=False)
        serial = time.perf_counter() - start
        assert report.ok == n, report
        records, _ = read_records(Path(tmp) / "serial")
        inside = sum(rec["wall_s"] for rec in records.values())
        start = time.perf_counter()
        with ProcessPoolExecutor(args.workers) as pool:
            report = run_study(study, Path(tmp) / "pool", pool, progress=False)
        pooled = time.perf_counter() - start
        assert report.ok == n, report

    total = sum(bare)
    if bare:
        print(f"{'spacerobot.run, one after other':32s} {total:8.2f} s  "
              f"{60 * n / total:8.1f} runs/min")
    print(f"{'runner, serial':32s} {serial:8.2f} s  {60 * n / serial:8.1f} runs/min "
          "(runs advanced together)")
    print(f"{f'runner, {args.workers} worker processes':32s} {pooled:8.2f} s  "
          f"{60 * n / pooled:8.1f} runs/min")
    print(f"speed-up with {args.workers} workers: {serial / pooled:.2f}x "
          f"(includes starting the pool); load average {os.getloadavg()[0]:.2f}")
    if bare:
        print(f"runs advanced together vs one after the other: {total / serial:.2f}x; "
              f"recording and summary files {serial - inside:.3f} s for the whole study "
              "(with the one-time pyarrow import)")


def _throughput(study, workers: int) -> dict:
    """Runs/min of the runner, serially and with a pool (one warm-up run first)."""
    n = len(study.runs)
    sr.run(study.runs[0].build(), outputs="summary")
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        report = run_study(study, Path(tmp) / "serial", progress=False)
        out["serial"] = 60 * n / (time.perf_counter() - start)
        assert report.ok == n, report
        start = time.perf_counter()
        with ProcessPoolExecutor(workers) as pool:
            report = run_study(study, Path(tmp) / "pool", pool, progress=False)
        out["pooled"] = 60 * n / (time.perf_counter() - start)
        assert report.ok == n, report
    return out


if __name__ == "__main__":
    main()
