"""Benchmark of a study's expansion: the time to check every run before the first one starts.

Studies on paper-2 (dt = 10 ms), of N runs each:

* ``random``: ``[grid] momentum`` (2) x ``[random]`` N/2 samples of a load force (uniform
  vector), the initial momentum (normal vector) and ``planner.max_condition`` (uniform);
* ``grid``: ``momentum`` (2) x ``loads[0].force[0]`` (50 values) x ``initial.base_rpy[2]``
  (N/100 values);
* ``trajectory``: N random end points of arm 1 (``tasks[0].trajectory.end[0]``);
* ``profile``: N random frequencies of a sine force (``loads[0].force.frequency``);
* ``replay``: N random gains of a joint PD feedback (``replay.controller.kp``).

Prints, per study and size, the expansion (:func:`spacerobot.runs.study.load_study`) in
wall time and CPU time per run, and for the largest size the time ``spacerobot batch
--dry-run`` takes to answer and the time until a batch would hand its first chunk to an
executor (the study read and checked, the output folder prepared). Run by hand; the
figures depend on the load of the machine (CPU time less so). With ``--versus``, it also
says whether both trees give the same runs (index, hash and swept values of every run).

    python scripts/bench_study.py                         # 1 000, 10 000, 100 000 runs
    python scripts/bench_study.py --sizes 2000 --kind random
    python scripts/bench_study.py --kind all --sizes 2000,100000 --versus /work/main
    python scripts/bench_study.py --versus /work/main --rounds 3   # against another checkout
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import Executor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
STUDIES = {
    "random": """
base = "paper-2"
[set]
dt = 0.01
[grid]
momentum = ["ignored", "considered"]
[random]
samples = {half}
seed = 1
"loads[end-effector 1].force" = {{ uniform = [[-1.0, -1.0, -1e-9], [1.0, 1.0, 1e-9]] }}
"initial.momentum" = {{ normal = [[0, 0, 0, 0, 0, 0], [0.01, 0.01, 0.01, 0.01, 0.01, 0.01]] }}
"planner.max_condition" = {{ uniform = [1e5, 1e7] }}
""",
    "grid": """
base = "paper-2"
[set]
dt = 0.01
[grid]
momentum = ["ignored", "considered"]
"loads[0].force[0]" = {{ linspace = [-1.0, 1.0, 50] }}
"initial.base_rpy[2]" = {{ linspace = [-0.1, 0.1, {hundredth}] }}
""",
    "trajectory": """
base = "paper-2"
[set]
dt = 0.01
[random]
samples = {n}
seed = 1
"tasks[0].trajectory.end[0]" = {{ uniform = [1.2, 1.4] }}
""",
    "profile": """
base = "paper-2"
[set]
dt = 0.01
"loads[0].force" = {{ type = "sine", amplitude = [0.1, 0.0, 0.0], frequency = 0.5 }}
[random]
samples = {n}
seed = 1
"loads[0].force.frequency" = {{ uniform = [0.1, 2.0] }}
""",
    "replay": """
base = "paper-2"
[set]
dt = 0.01
replay.controller = {{ type = "joint-pd", kp = 10.0, kd = 2.0 }}
[random]
samples = {n}
seed = 1
"replay.controller.kp" = {{ uniform = [1.0, 50.0] }}
""",
}


def _write(folder: Path, kind: str, n: int) -> Path:
    if n % 100:
        raise SystemExit(f"sizes must be multiples of 100, got {n}")
    path = folder / f"{kind}-{n}.toml"
    path.write_text(STUDIES[kind].format(n=n, half=n // 2, hundredth=n // 100),
                    encoding="utf-8")
    return path


class _Stop(Exception):
    """Raised by the executor below when the batch hands it its first chunk."""


class _FirstChunk(Executor):
    """An executor that notes when it is handed the first chunk, and stops the batch."""

    handed = 0.0

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
        _FirstChunk.handed = time.perf_counter()
        raise _Stop


def _child(kind: str, n: int, first_run: bool) -> dict[str, float]:
    """Figures of one tree (this process's ``spacerobot``) for one study."""
    from spacerobot.runs.batch import run_study
    from spacerobot.runs.study import load_study

    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = _write(Path(tmp), kind, n)
        load_study(_write(Path(tmp), kind, 100))  # imports and first model builds
        wall, cpu = time.perf_counter(), time.process_time()
        study = load_study(path)
        out["wall_ms_per_run"] = 1e3 * (time.perf_counter() - wall) / len(study.runs)
        out["cpu_ms_per_run"] = 1e3 * (time.process_time() - cpu) / len(study.runs)
        listed = json.dumps([[r.index, r.hash, r.values] for r in study.runs]).encode()
        out["runs_sha256"] = hashlib.sha256(listed).hexdigest()  # type: ignore[assignment]
        if first_run:
            start = time.perf_counter()
            study = load_study(path)
            try:
                run_study(study, Path(tmp) / "out", _FirstChunk(), progress=False)
            except _Stop:
                pass
            out["first_chunk_s"] = _FirstChunk.handed - start
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "spacerobot", "batch", str(path), "--dry-run"],
                           stdout=subprocess.DEVNULL, check=True)
            out["dry_run_s"] = time.perf_counter() - start
    return out


def _run_tree(tree: Path, kind: str, n: int, first_run: bool) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    args = [sys.executable, str(Path(__file__).resolve()), "--child-json", "--kind", kind,
            "--sizes", str(n)] + (["--first-run"] if first_run else [])
    done = subprocess.run(args, capture_output=True, text=True, env=env, cwd=tree, check=False)
    if done.returncode != 0:
        raise SystemExit(f"{tree} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1000,10000,100000",
                        help="runs per study, comma-separated (multiples of 100)")
    parser.add_argument("--kind", choices=[*STUDIES, "both", "all"], default="both",
                        help="a study, both of random and grid, or all")
    parser.add_argument("--versus", type=Path, help="another checkout to time side by side")
    parser.add_argument("--old-max", type=int, default=10_000,
                        help="largest size timed on the --versus tree (the old expansion "
                             "takes about 5 ms per run)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds per figure (median)")
    parser.add_argument("--first-run", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--child-json", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    kinds = {"both": ["random", "grid"], "all": list(STUDIES)}.get(args.kind, [args.kind])
    if args.child_json:
        print(json.dumps(_child(kinds[0], sizes[0], args.first_run)))
        return
    trees = {"new": ROOT} | ({"old": args.versus.resolve()} if args.versus else {})
    print(f"trees: {', '.join(f'{k} = {v}' for k, v in trees.items())}; {os.cpu_count()} "
          f"cores, load average {os.getloadavg()[0]:.2f} (shared machine: rough figures)")
    print(f"{'study':11s}{'runs':>8s}{'tree':>6s}{'wall ms/run':>13s}{'cpu ms/run':>12s}"
          f"{'first chunk s':>15s}{'dry-run s':>11s}")
    for kind in kinds:
        for n in sizes:
            first = n == max(sizes)
            names = [t for t in trees if t == "new" or n <= args.old_max]
            got: dict[str, list[dict[str, float]]] = {t: [] for t in names}
            for k in range(args.rounds):
                for name in (names if k % 2 == 0 else names[::-1]):
                    got[name].append(_run_tree(trees[name], kind, n, first and name == "new"))
            listed = {r.pop("runs_sha256") for name in names for r in got[name]}
            for name in names:
                med = {key: statistics.median(r[key] for r in got[name]) for key in got[name][0]}
                extra = "".join(f"{med[key]:>{w}.2f}" if key in med else f"{'-':>{w}s}"
                                for key, w in (("first_chunk_s", 15), ("dry_run_s", 11)))
                print(f"{kind:11s}{n:8d}{name:>6s}{med['wall_ms_per_run']:13.4f}"
                      f"{med['cpu_ms_per_run']:12.4f}{extra}", flush=True)
            if len(names) > 1:  # the runs (index, hash, values) of both trees
                print(f"{'':25s}" + ("the same runs in both trees" if len(listed) == 1 else
                                     "the trees' runs DIFFER"), flush=True)
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
