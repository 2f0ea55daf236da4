"""Benchmark of the batch runner on the example study (paper-2, force sweep, both modes).

Prints runs per minute serially (in this process) and with a local process pool of 2
workers, the speed-up, and the per-run overhead of the runner over bare ``spacerobot.run``
calls on the same scenarios. Run by hand; the figures depend on the load of the machine.

    python scripts/bench_batch.py                 # the study as shipped (dt = 1 ms, 18 runs)
    python scripts/bench_batch.py --dt 0.01       # coarser and faster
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

import spacerobot as sr
from spacerobot.batch import read_records, result_metrics, run_study
from spacerobot.study import study_from_dict

STUDY = Path(__file__).resolve().parent / "paper-2-force-study.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, help="override the study's time step [s]")
    parser.add_argument("--workers", type=int, default=2, help="pool size (default 2)")
    args = parser.parse_args()

    data = tomllib.loads(STUDY.read_text(encoding="utf-8"))
    if args.dt is not None:
        data.setdefault("set", {})["dt"] = args.dt
    study = study_from_dict(data, source=str(STUDY), base_dir=STUDY.parent)
    n = len(study.runs)
    print(f"study {study.name}: {n} runs, dt = {study.base['dt']} s; "
          f"{os.cpu_count()} cores (shared machine: rough figures)")

    start = time.perf_counter()
    scenarios = [spec.build() for spec in study.runs]
    build = time.perf_counter() - start
    start = time.perf_counter()
    results = [sr.run(scenario) for scenario in scenarios]
    bare = time.perf_counter() - start
    start = time.perf_counter()
    for result in results:
        result_metrics(result)
    metrics = time.perf_counter() - start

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

    print(f"{'bare spacerobot.run loop':32s} {bare:8.2f} s  {60 * n / bare:8.1f} runs/min")
    print(f"{'runner, serial':32s} {serial:8.2f} s  {60 * n / serial:8.1f} runs/min")
    print(f"{f'runner, {args.workers} worker processes':32s} {pooled:8.2f} s  "
          f"{60 * n / pooled:8.1f} runs/min")
    print(f"speed-up with {args.workers} workers: {serial / pooled:.2f}x "
          f"(includes starting the pool)")
    print(f"runner overhead per run (serial - bare, noisy): {1e3 * (serial - bare) / n:.1f} ms "
          f"({100 * (serial - bare) / bare:.1f} % of a bare run)")
    print(f"  of which measured directly: scenario from its table {1e3 * build / n:.2f} ms, "
          f"summary metrics {1e3 * metrics / n:.2f} ms per run; recording and summary files "
          f"{serial - inside:.3f} s in all (with the one-time pyarrow import)")


if __name__ == "__main__":
    main()
