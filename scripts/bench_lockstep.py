"""Benchmark of the lock-step path for a batch of one against the single-run path.

In one process, interleaved, median of ``--repeat`` (≥ 5): (a) ``sr.run(sc, robot=robot,
cache=cache)`` and (b) ``run_many([sc], cache=cache, outputs="all")`` for paper-3 (both
momentum modes) and dual-panda (considered); prints the ratio batch-of-one / single. Both
share one :class:`RunCache` (the robot and the inverse kinematics solved once), so the
ratio compares the integration engines. (c) ``run_many`` of the 20-run paper-2 force
sweep (forces 0…2×, 10 points, both modes; dt of the study, 1 ms, or ``--sweep-dt``).

With ``--base PATH`` (e.g. a ``git archive`` of the base commit), the sweep is also timed
for that checkout: subprocesses of this script (``--sweep-only``) for PATH and for this
checkout, alternated, one timing each (after one warm-up run in that process).

    python scripts/bench_lockstep.py
    python scripts/bench_lockstep.py --base /tmp/lockstep-base --skip-single

Timings depend on the load of the machine: compare figures of one invocation only.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent


def _setup_path(src: str | None) -> None:
    sys.path.insert(0, src or str(HERE))


def sweep_scenarios(dt: float | None) -> list:
    import numpy as np

    from spacerobot.scenario import load_scenario

    base = load_scenario("paper-2")
    if dt is not None:
        base = base.with_options(dt=dt)
    else:
        base = base.with_options(dt=0.001)  # the study's step
    out = []
    for mode in ("ignored", "considered"):
        for s in np.linspace(0.0, 2.0, 10):
            loads = [replace(ld, force=s * np.asarray(ld.force)) for ld in base.loads]
            out.append(replace(base, loads=loads).with_options(momentum=mode))
    return out


def time_sweep(dt: float | None) -> float:
    from spacerobot.pipeline import RunCache, run_many

    scenarios = sweep_scenarios(dt)
    cache = RunCache()
    run_many(scenarios[:1], cache=cache, outputs="summary")  # warm-up: robot, IK, imports
    t0 = time.perf_counter()
    res = run_many(scenarios, cache=cache, outputs="summary")
    elapsed = time.perf_counter() - t0
    failed = [r for r in res if isinstance(r, BaseException)]
    if failed:
        print(f"# {len(failed)} runs failed: {failed[0]!r}", file=sys.stderr)
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timings per case (≥ 5)")
    parser.add_argument("--base", help="checkout to compare the sweep with")
    parser.add_argument("--sweep-dt", type=float, help="step of the sweep [s] (default 1 ms)")
    parser.add_argument("--skip-single", action="store_true", help="only the sweep")
    parser.add_argument("--skip-sweep", action="store_true", help="only the batch of one")
    parser.add_argument("--sweep-only", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--src", help=argparse.SUPPRESS)
    args = parser.parse_args()
    _setup_path(args.src)
    if args.sweep_only:
        print(f"{time_sweep(args.sweep_dt):.6f}")
        return

    import spacerobot as sr
    from spacerobot.pipeline import RunCache, run_many
    from spacerobot.scenario import load_scenario

    print(f"spacerobot from {sr.__file__}; {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f}; median of {args.repeat}")
    if not args.skip_single:
        cases = [("paper-3 ignored", load_scenario("paper-3").with_options(momentum="ignored")),
                 ("paper-3 considered",
                  load_scenario("paper-3").with_options(momentum="considered")),
                 ("dual-panda considered",
                  load_scenario("dual-panda").with_options(momentum="considered"))]
        cache = RunCache()
        for label, sc in cases:
            robot = cache.robot(sc.robot, sc.robot_options)
            sr.run(sc, robot=robot, cache=cache)  # warm-up (IK, imports)
            run_many([sc], cache=cache, outputs="all")
            single, batch = [], []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                sr.run(sc, robot=robot, cache=cache)
                t1 = time.perf_counter()
                run_many([sc], cache=cache, outputs="all")
                t2 = time.perf_counter()
                single.append(t1 - t0)
                batch.append(t2 - t1)
            s, b = statistics.median(single), statistics.median(batch)
            print(f"{label:24s} single {s:7.3f} s   batch of one {b:7.3f} s   "
                  f"ratio {b / s:5.2f}")
    if args.skip_sweep:
        return
    n = len(sweep_scenarios(args.sweep_dt))
    if args.base is None:
        times = [time_sweep(args.sweep_dt) for _ in range(args.repeat)]
        print(f"sweep paper-2 ({n} runs): {statistics.median(times):.3f} s")
        return
    cmd = [sys.executable, __file__, "--sweep-only"]
    if args.sweep_dt is not None:
        cmd += ["--sweep-dt", str(args.sweep_dt)]
    figures: dict[str, list[float]] = {"base": [], "this": []}
    for _ in range(args.repeat):
        for key, src in (("base", args.base), ("this", str(HERE))):
            out = subprocess.run(cmd + ["--src", src], capture_output=True, text=True,
                                 check=True, cwd=str(HERE))
            figures[key].append(float(out.stdout.split()[-1]))
    b, t = statistics.median(figures["base"]), statistics.median(figures["this"])
    print(f"sweep paper-2 ({n} runs, run_many): base {b:.3f} s   this {t:.3f} s   "
          f"ratio {t / b:.2f}  (base {figures['base']}, this {figures['this']})")


if __name__ == "__main__":
    main()
