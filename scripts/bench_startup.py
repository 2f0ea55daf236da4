"""Benchmark: where a ``spacerobot run SCENARIO --out DIR`` process spends its time.

Each repeat is a fresh interpreter (imports are cached within a process, so only a new one
shows what a newcomer waits for). The child does what ``spacerobot run`` does
(:func:`spacerobot.cli._cmd_run` calling :func:`spacerobot.runs.pipeline.run`), stage by stage:

- ``python``: interpreter start-up alone (``python -c pass``, measured separately);
- ``import pinocchio``, then ``import spacerobot`` (beyond Pinocchio) and the CLI with the
  modules ``run`` needs (``spacerobot.cli``, ``pipeline``, ``results``, ``progress``);
- ``load scenario``, ``load robot`` (URDF checks, Pinocchio model), ``prepare`` (tasks,
  loads, planner, start solve);
- ``plan``, ``torques+replay`` (the work itself), then ``check plan``, ``result``,
  ``save`` (``result.npz``) and ``summary`` (formatted and printed).

"outside" is everything but plan and torques+replay, interpreter start-up included;
"process" is the child's wall time seen from the parent. Medians over the repeats.

The children run with compiled bytecode, as an installed package has it (cached in a
temporary ``PYTHONPYCACHEPREFIX``, filled by one warm-up run; ``--source`` compiles every
module from source each time instead, as under ``PYTHONDONTWRITEBYTECODE`` without caches).

Run:  python scripts/bench_startup.py [--scenario paper-3] [--repeat 5] [--dt 0.01]
      python scripts/bench_startup.py --importtime     # also the slowest imports (one run)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORK = ("plan", "torques+replay")


def child(scenario_name: str, dt: float | None, out: str) -> None:
    """One run, timed stage by stage; prints the times as JSON on the last line."""
    sys.path.insert(0, str(ROOT))  # this checkout's spacerobot, not an installed one
    times: dict[str, float] = {}
    t = time.perf_counter()

    def lap(name: str) -> None:
        nonlocal t
        now = time.perf_counter()
        times[name] = now - t
        t = now

    import pinocchio  # noqa: F401

    lap("import pinocchio")
    import spacerobot

    lap("import spacerobot")
    assert Path(spacerobot.__file__).is_relative_to(ROOT), spacerobot.__file__
    import spacerobot.cli  # noqa: F401
    from spacerobot.inputs.scenario import load_scenario
    from spacerobot.runs.pipeline import prepare, torques_and_replay
    from spacerobot.runs.progress import stage, terminal_progress
    from spacerobot.runs.results import format_summary

    lap("import cli+pipeline")
    scenario = load_scenario(scenario_name).with_options(None, dt)
    lap("load scenario")
    robot = scenario.robot_options.load(scenario.robot)
    lap("load robot")
    setup = prepare(scenario, robot=robot)
    lap("prepare")
    with terminal_progress() as progress:
        plan = setup.planner.plan(setup.q0, setup.scenario.initial.momentum,
                                  setup.scenario.duration, setup.scenario.dt,
                                  tol=setup.plan_tol, max_step=setup.scenario.internal_max_step,
                                  progress=stage(progress, "plan", setup.samples), dense=True)
        lap("plan")
        setup.check_plan(plan)
        lap("check plan")
        tau, residual, sim = torques_and_replay(
            robot, setup.loads, setup.planner, plan, setup.replay_tol,
            setup.scenario.internal_max_step,
            progress=stage(progress, "replay", setup.samples))
        lap("torques+replay")
    result = setup.result(plan, tau, residual, sim)
    lap("result")
    path = result.save(out)
    lap("save")
    print(format_summary({result.mode: result}))
    print(f"wrote {path}")
    lap("summary")
    heavy = sorted({m.split(".")[0] for m in sys.modules} & set(HEAVY))
    print(json.dumps({**times, "heavy": heavy}))


def _env(pycache: str | None) -> dict[str, str]:
    env = dict(os.environ)
    if pycache is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = pycache
    return env


def _child_times(scenario: str, dt: float | None, out: str,
                 env: dict[str, str]) -> tuple[dict[str, float], float]:
    cmd = [sys.executable, __file__, "--child", "--scenario", scenario, "--out", out]
    if dt is not None:
        cmd += ["--dt", str(dt)]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False, env=env)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        sys.exit(done.stderr)
    return json.loads(done.stdout.strip().splitlines()[-1]), wall


def _python_startup(env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True, cwd=ROOT, env=env)
    return time.perf_counter() - t0


#: Libraries a plain run should not need (imported only where used).
HEAVY = ("scipy", "yourdfpy", "trimesh", "meshcat", "matplotlib", "dask")


def _importtime(top: int, env: dict[str, str]) -> None:
    done = subprocess.run([sys.executable, "-X", "importtime", "-c", "import spacerobot.cli"],
                          capture_output=True, text=True, cwd=ROOT, check=True, env=env)
    rows = []
    for line in done.stderr.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit():
            rows.append((int(parts[1]), parts[2].rstrip()))
    print(f"\nslowest imports of `import spacerobot.cli` (cumulative, one run, top {top}):")
    for us, name in sorted(rows)[-top:]:
        print(f"  {us / 1e6:6.3f} s  {name}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper-3")
    ap.add_argument("--dt", type=float, default=None, help="override the output step [s]")
    ap.add_argument("--repeat", type=int, default=5, help="fresh processes (median)")
    ap.add_argument("--importtime", action="store_true", help="also list the slowest imports")
    ap.add_argument("--source", action="store_true",
                    help="no bytecode: compile every module from source in each run")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.scenario, args.dt, args.out)
        return
    runs, walls, starts, heavy = [], [], [], set()
    with tempfile.TemporaryDirectory() as tmp:
        env = _env(None if args.source else str(Path(tmp) / "pycache"))
        if not args.source:  # warm-up: fills the bytecode cache
            _child_times(args.scenario, args.dt, str(Path(tmp) / "warm-up"), env)
        for i in range(args.repeat):
            starts.append(_python_startup(env))
            times, wall = _child_times(args.scenario, args.dt, str(Path(tmp) / f"run{i}"), env)
            heavy.update(times.pop("heavy"))
            runs.append(times)
            walls.append(wall)
        if args.importtime:
            _importtime(25, env)
    med = {name: statistics.median(r[name] for r in runs) for name in runs[0]}
    python = statistics.median(starts)
    outside = [s + sum(v for k, v in r.items() if k not in WORK) for s, r in zip(starts, runs)]
    print(f"spacerobot run {args.scenario}"
          + (f" --dt {args.dt}" if args.dt is not None else "")
          + f": median of {args.repeat} fresh processes"
          + (" (from source)" if args.source else " (bytecode cached)") + " [s]")
    print(f"  {'python':22s} {python:7.3f}")
    for name, value in med.items():
        print(f"  {name:22s} {value:7.3f}" + ("   (work)" if name in WORK else ""))
    print(f"  {'outside plan+replay':22s} {statistics.median(outside):7.3f}"
          f"   (of which import spacerobot beyond pinocchio: {med['import spacerobot']:.3f})")
    print(f"  {'process':22s} {statistics.median(walls):7.3f}")
    print(f"  heavy libraries the run imported: {', '.join(sorted(heavy)) or 'none'} "
          f"(of {', '.join(HEAVY)})")


if __name__ == "__main__":
    main()
