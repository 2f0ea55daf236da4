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
  ``save`` (``result.npz``) and ``summary`` (formatted and printed);
- ``exit``: from the child's last line to the end of its process (the interpreter's
  shutdown), as the parent sees it; the child sets up the exit as ``spacerobot``'s
  ``main`` does.

"outside" is everything but plan and torques+replay, interpreter start-up and exit included;
"process" is the child's wall time seen from the parent. Medians over the repeats, of the
wall time and of the CPU time (``time.process_time``: less sensitive to other processes on
a busy machine; the children's own, from ``getrusage``, for the start-up and the process).

The children run with compiled bytecode, as an installed package has it (cached in a
temporary ``PYTHONPYCACHEPREFIX``, filled by one warm-up run; ``--source`` compiles every
module from source each time instead, as under ``PYTHONDONTWRITEBYTECODE`` without caches).

Run:  python scripts/bench_startup.py [--scenario paper-3] [--repeat 5] [--dt 0.01]
      python scripts/bench_startup.py --importtime     # also the slowest imports (one run)
      python scripts/bench_startup.py --versus OLD_TREE  # this tree against another checkout
                                    # (git worktree add OLD_TREE REV): children alternated
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORK = ("plan", "torques+replay")


def child(scenario_name: str, dt: float | None, out: str, root: Path = ROOT) -> None:
    """One run, timed stage by stage; prints the times as JSON on the last line."""
    sys.path.insert(0, str(root))  # this checkout's spacerobot, not an installed one
    times: dict[str, float] = {}
    cpu: dict[str, float] = {}
    t, c = time.perf_counter(), time.process_time()

    def lap(name: str) -> None:
        nonlocal t, c
        now, now_c = time.perf_counter(), time.process_time()
        times[name], cpu[name] = now - t, now_c - c
        t, c = now, now_c

    import pinocchio  # noqa: F401

    lap("import pinocchio")
    import spacerobot

    lap("import spacerobot")
    assert Path(spacerobot.__file__).is_relative_to(root), spacerobot.__file__
    import spacerobot.cli
    from spacerobot.inputs.scenario import load_scenario
    from spacerobot.runs.pipeline import prepare, torques_and_replay
    from spacerobot.runs.progress import stage, terminal_progress
    from spacerobot.runs.results import format_summary

    getattr(spacerobot.cli, "_freeze_at_exit", lambda: None)()  # as main() (if it does)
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
    print(json.dumps({**times, "heavy": heavy, "cpu": cpu, "end": time.monotonic(),
                      "end cpu": time.process_time()}), flush=True)


def _env(pycache: str | None) -> dict[str, str]:
    """The children's environment: the bytecode cache (or none)."""
    env = dict(os.environ)
    if pycache is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = pycache
    return env


def _child_times(scenario: str, dt: float | None, out: str, env: dict[str, str],
                 root: Path = ROOT, flags: tuple[str, ...] = ()) -> tuple[dict, float, float]:
    """The child's stage times (JSON), its wall and CPU time; with ``flags`` (-X importtime)
    its stderr as ``times["stderr"]``."""
    cmd = [sys.executable, *flags, __file__, "--child", "--scenario", scenario, "--out", out,
           "--root", str(root)]
    if dt is not None:
        cmd += ["--dt", str(dt)]
    env = {**env, "PYTHONPATH": str(root)}
    t0, c0 = time.perf_counter(), _children_cpu()
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=root, check=False, env=env)
    wall, cpu, end = time.perf_counter() - t0, _children_cpu() - c0, time.monotonic()
    if done.returncode != 0:
        sys.exit(done.stderr)
    times = json.loads(done.stdout.strip().splitlines()[-1])
    times["exit"] = end - times.pop("end")  # CLOCK_MONOTONIC: the same clock in both
    times["cpu"]["exit"] = cpu - times.pop("end cpu")
    if flags:
        times["stderr"] = done.stderr
    return times, wall, cpu


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _python_startup(env: dict[str, str]) -> tuple[float, float]:
    """Wall and CPU time of ``python -c pass``."""
    t0, c0 = time.perf_counter(), _children_cpu()
    subprocess.run([sys.executable, "-c", "pass"], check=True, cwd=ROOT, env=env)
    return time.perf_counter() - t0, _children_cpu() - c0


#: Libraries a plain run should not need (imported only where used).
HEAVY = ("scipy", "yourdfpy", "trimesh", "meshcat", "matplotlib", "dask")


def _importtime_report(stderr: str, top: int) -> None:
    """The slowest imports of a run (``-X importtime``), and what spacerobot's modules cost."""
    rows = []  # (self, cumulative, depth, name), children before their parent
    for line in stderr.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit():
            name = parts[2].rstrip()
            rows.append((int(parts[0].split(":")[1]), int(parts[1]),
                         (len(name) - len(name.lstrip())) // 2, name.strip()))
    print(f"\nslowest imports of the run (cumulative, one run, top {top}):")
    for _, us, depth, name in sorted(rows, key=lambda r: r[1])[-top:]:
        print(f"  {us / 1e6:6.3f} s  {'  ' * depth}{name}")
    ours = sorted((r for r in rows if r[3].split(".")[0] == "spacerobot"), key=lambda r: r[0])
    print(f"spacerobot's modules, own time (without what they import): "
          f"{sum(r[0] for r in ours) / 1e6:.3f} s; the slowest:")
    for us, _, _, name in ours[-8:]:
        print(f"  {us / 1e6:6.3f} s  {name}")


def _measure(args: argparse.Namespace, root: Path, tmp: str, env: dict[str, str],
             i: int) -> dict:
    """One repeat: the interpreter's start-up, then one timed child."""
    start, start_cpu = _python_startup(env)
    times, wall, cpu = _child_times(args.scenario, args.dt,
                                    str(Path(tmp) / f"run{i}-{root.name}"), env, root)
    times["python"], times["cpu"]["python"] = start, start_cpu
    times["process"], times["cpu"]["process"] = wall, cpu
    return times


def _summary(runs: list[dict]) -> dict[str, float]:
    """Medians per stage (wall, and ``cpu NAME`` for the CPU time), outside and process."""
    med = {name: statistics.median(r[name] for r in runs) for name in runs[0]
           if name not in ("heavy", "cpu")}
    for name in runs[0]["cpu"]:
        med[f"cpu {name}"] = statistics.median(r["cpu"][name] for r in runs)
    for key, pick in (("outside", lambda r: r), ("cpu outside", lambda r: r["cpu"])):
        med[key] = statistics.median(
            sum(v for k, v in pick(r).items() if k not in (*WORK, "heavy", "cpu", "process"))
            for r in runs)
    return med


def _stages(runs: list[dict]) -> list[str]:
    return ["python", *(n for n in runs[0] if n not in ("heavy", "cpu", "python", "process"))]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="paper-3")
    ap.add_argument("--dt", type=float, default=None, help="override the output step [s]")
    ap.add_argument("--repeat", type=int, default=5, help="fresh processes (median)")
    ap.add_argument("--importtime", action="store_true",
                    help="also list the slowest imports of a run (one run, -X importtime)")
    ap.add_argument("--source", action="store_true",
                    help="no bytecode: compile every module from source in each run")
    ap.add_argument("--versus", type=Path, default=None,
                    help="another checkout to time alternately with this one")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--root", type=Path, default=ROOT, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.scenario, args.dt, args.out, args.root.resolve())
        return
    trees = {"new": ROOT} if args.versus is None else {"old": args.versus.resolve(), "new": ROOT}
    data: dict[str, list[dict]] = {name: [] for name in trees}
    heavy: set[str] = set()
    imports = ""
    with tempfile.TemporaryDirectory() as tmp:
        env = _env(None if args.source else str(Path(tmp) / "pycache"))
        if not args.source:  # warm-up: fills the bytecode cache
            for root in trees.values():
                _child_times(args.scenario, args.dt, str(Path(tmp) / "warm-up"), env, root)
        for i in range(args.repeat):
            order = list(trees) if i % 2 == 0 else list(trees)[::-1]  # drifts hit both alike
            for name in order:
                data[name].append(_measure(args, trees[name], tmp, env, i))
                heavy.update(data[name][-1]["heavy"])
        if args.importtime:
            imports = _child_times(args.scenario, args.dt, str(Path(tmp) / "importtime"), env,
                                   ROOT, flags=("-X", "importtime"))[0]["stderr"]
    meds = {name: _summary(data[name]) for name in trees}
    stages = _stages(data["new"])
    print(f"spacerobot run {args.scenario}"
          + (f" --dt {args.dt}" if args.dt is not None else "")
          + f": median of {args.repeat} fresh processes"
          + (" (from source)" if args.source else " (bytecode cached)")
          + f" [s], load average {os.getloadavg()[0]:.2f}")
    if args.versus is not None:
        print(f"  old: {trees['old']}\n  new: {ROOT}")
    columns = [(f"{name} " if args.versus is not None else "") + kind
               for name in trees for kind in ("wall", "cpu")]
    print(f"  {'':22s}" + "".join(f"{c:>10s}" for c in columns))

    def line(label: str, key: str, note: str = "") -> None:
        values = []
        for name in trees:
            values += [meds[name][key], meds[name].get(f"cpu {key}", float("nan"))]
        print(f"  {label:22s}" + "".join(f"{v:10.3f}" for v in values) + note)

    for name in stages:
        line(name, name, "   (work)" if name in WORK else "")
    line("outside plan+replay", "outside")
    line("process", "process")
    print(f"  (of the outside: import spacerobot beyond pinocchio "
          f"{meds['new']['import spacerobot']:.3f} s wall)")
    print(f"  heavy libraries the run imported: {', '.join(sorted(heavy)) or 'none'} "
          f"(of {', '.join(HEAVY)})")
    if imports:
        _importtime_report(imports, 25)


if __name__ == "__main__":
    main()
