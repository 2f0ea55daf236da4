"""Benchmark of the batch runner on the example study (paper-2, force sweep, both modes).

Prints runs per minute serially (in this process) and with a local process pool of 2
workers, the speed-up, and the per-run overhead of the runner over bare ``spacerobot.run``
calls on the same scenarios. Run by hand; the figures depend on the load of the machine.

    python scripts/bench_batch.py                 # the study as shipped (dt = 1 ms, 18 runs)
    python scripts/bench_batch.py --dt 0.01       # coarser and faster
    python scripts/bench_batch.py --points 100 --tolerance 1e-6   # 200 runs, 1e-3 mm target
"""

from __future__ import annotations

import argparse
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

import numpy as np

import spacerobot as sr
from spacerobot.batch import read_records, run_chunk, run_study
from spacerobot.study import study_from_dict

STUDY = Path(__file__).resolve().parent / "paper-2-force-study.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, help="override the study's time step [s]")
    parser.add_argument("--workers", type=int, default=2, help="pool size (default 2)")
    parser.add_argument("--points", type=int, help="force magnitudes (default: the study's 9)")
    parser.add_argument("--tolerance", type=float,
                        help="override [planner] tolerance [m] (default: the scenario's)")
    parser.add_argument("--skip-overhead", action="store_true",
                        help="skip the per-run overhead measurement (bare vs runner)")
    args = parser.parse_args()

    data = tomllib.loads(STUDY.read_text(encoding="utf-8"))
    if args.dt is not None:
        data.setdefault("set", {})["dt"] = args.dt
    if args.tolerance is not None:
        data.setdefault("set", {})["planner.tolerance"] = args.tolerance
    if args.points is not None:
        for axis in data["zip"].values():
            axis["linspace"][2] = args.points
    study = study_from_dict(data, source=str(STUDY), base_dir=STUDY.parent)
    n = len(study.runs)
    print(f"study {study.name}: {n} runs, dt = {study.base['dt']} s; {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f} (shared machine: rough figures)")

    # per-run overhead: a bare spacerobot.run and the runner's run_chunk on the same run,
    # interleaved so that the load of the (shared) machine hits both alike
    bare, chunk = [], []
    for spec in [] if args.skip_overhead else study.runs:
        scenario = spec.build()
        start = time.perf_counter()
        sr.run(scenario)
        bare.append(time.perf_counter() - start)
        start = time.perf_counter()
        (record,) = run_chunk([spec])
        chunk.append(time.perf_counter() - start)
        assert record["status"] == "ok", record
    overhead = np.array(chunk) - np.array(bare)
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
        print(f"{'bare spacerobot.run loop':32s} {total:8.2f} s  {60 * n / total:8.1f} runs/min")
    print(f"{'runner, serial':32s} {serial:8.2f} s  {60 * n / serial:8.1f} runs/min")
    print(f"{f'runner, {args.workers} worker processes':32s} {pooled:8.2f} s  "
          f"{60 * n / pooled:8.1f} runs/min")
    print(f"speed-up with {args.workers} workers: {serial / pooled:.2f}x "
          f"(includes starting the pool); load average {os.getloadavg()[0]:.2f}")
    if not bare:
        return
    print(f"runner overhead per run (run_chunk - bare run, interleaved): median "
          f"{1e3 * np.median(overhead):.2f} ms ({100 * np.median(overhead / bare):.2f} % of a "
          f"bare run of {1e3 * np.median(bare):.0f} ms); recording and summary files "
          f"{serial - inside:.3f} s for the whole study (with the one-time pyarrow import)")


if __name__ == "__main__":
    main()
