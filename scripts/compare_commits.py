"""Results of two commits side by side: every array of every run equal to 1e-12?

Checks out both commits into temporary work trees (``git worktree``), runs the same runs
with each in a fresh Python process (``PYTHONPATH`` set to that tree), saves every result,
and compares every array of the old ``result.npz`` key by key (arrays only the new one has
are listed, not compared): the largest difference relative to
the array's scale (``max |a − b| / max |a|``, absolute where the array is all zero). An
error array (``ee_orientation_error`` [rad]: the angle between two orientations) is
measured against the quantities it compares, whose scale is 1 rad: relative to its own
scale, the rounding of an error of 1e-8 rad would count as 1e-9.

The runs: the built-in scenarios paper-1..3, dual-panda and tri-arm in both momentum
modes, and the 3-D test robot of ``tests/conftest.py`` (a 3-DOF and a 6-DOF arm on lines
under loads), each as a single run (``spacerobot.run``) and batched
(``spacerobot.run_many``, all of a scenario's modes together).

Run:  python scripts/compare_commits.py OLD [NEW]        # NEW defaults to the work tree
      python scripts/compare_commits.py 5bd159b HEAD --only paper-3 --dt 0.01
      python scripts/compare_commits.py HEAD --only paper-1 --dt 0.05 --duration 1  # quick
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
SCENARIOS = ("paper-1", "paper-2", "paper-3", "dual-panda", "tri-arm", "robot3d")
TOLERANCE = 1e-12

#: What each child process runs (the same text for both commits: public API only).
CHILD = r'''
import json, sys, warnings
from dataclasses import replace
from pathlib import Path
import numpy as np
import spacerobot as sr

out = Path(sys.argv[1]); names = json.loads(sys.argv[2]); dt = json.loads(sys.argv[3])
duration = json.loads(sys.argv[5])
warnings.simplefilter("ignore")

def robot3d_scenario():
    sys.path.insert(0, str(Path(sys.argv[4]) / "tests"))
    from conftest import build_3d_robot, q3d_start
    robot = build_3d_robot()
    q0 = q3d_start(robot)
    state = robot.state(q0)
    tasks = []
    for frame, move in (("arm3_ee", (0.04, -0.03, 0.02)), ("arm6_ee", (-0.03, 0.02, 0.04))):
        p = state.frame_position(frame)
        tasks.append(sr.EndEffectorTask(frame, sr.Line(p, p + np.array(move), 0.4, 0.6, 0.4),
                                        axes=["x", "y", "z"]))
    loads = [sr.Load("satellite", force=(1.0, -0.5, 0.3), moment=(0.1, 0.05, -0.2)),
             sr.Load("arm6_ee", force=(0.0, 0.4, -0.2))]
    scenario = sr.Scenario(name="robot3d", robot="(built in code)", tasks=tasks, loads=loads,
                           duration=1.4, dt=0.01,
                           initial=sr.InitialState(base_position=tuple(q0[:3]),
                                                   joints=tuple(robot.joints(q0))))
    import pinocchio as pin
    rpy = pin.rpy.matrixToRpy(pin.Quaternion(q0[3:7]).toRotationMatrix())
    return replace(scenario, initial=replace(scenario.initial, base_rpy=tuple(rpy))), robot

for name in names:
    if name == "robot3d":
        scenario, robot = robot3d_scenario()
    else:
        scenario, robot = sr.load_scenario(name), None
    if duration is not None:
        scenario = replace(scenario, duration=duration)
    if dt is not None:
        scenario = scenario.with_options(dt=dt)
    modes = ("ignored", "considered")
    for mode in modes:
        result = sr.run(scenario, mode, robot=robot)
        np.savez(out / f"{name}-{mode}-single.npz", **result.arrays)
    if robot is None:
        batched = sr.run_many([scenario.with_options(momentum=m) for m in modes],
                              outputs="all")
        for mode, result in zip(modes, batched):
            if isinstance(result, BaseException):
                raise result
            np.savez(out / f"{name}-{mode}-batched.npz", **result.arrays)
'''


def _checkout(commit: str, where: Path) -> Path:
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(where),
                    commit], check=True)
    return where


def _run(tree: Path, out: Path, names: list[str], dt: float | None,
         duration: float | None) -> None:
    out.mkdir(parents=True)
    env = {**os.environ, "PYTHONPATH": str(tree)}
    subprocess.run([sys.executable, "-c", CHILD, str(out), json.dumps(names), json.dumps(dt),
                    str(tree), json.dumps(duration)], check=True, env=env, cwd=tree)


#: Arrays that are errors (differences of two quantities), with the scale of those quantities.
ERROR_SCALES = {"ee_orientation_error": 1.0}


def _difference(a: np.ndarray, b: np.ndarray, floor: float = 0.0) -> tuple[float, float]:
    """``(relative, absolute)`` largest difference of two arrays (inf if they do not match).

    ``floor``: the smallest scale the difference is relative to.
    """
    if a.dtype.kind not in "fc":
        same = a.shape == b.shape and np.array_equal(a, b)
        return (0.0, 0.0) if same else (np.inf, np.inf)
    if a.shape != b.shape:
        return np.inf, np.inf
    both = np.isnan(a) & np.isnan(b)
    a, b = np.where(both, 0.0, a), np.where(both, 0.0, b)
    scale = max(float(np.abs(a).max()) if a.size else 0.0, floor)
    diff = float(np.abs(a - b).max()) if a.size else 0.0
    return (diff / scale if scale > 0 else diff), diff


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", help="the commit before (e.g. a hash or main~3)")
    parser.add_argument("new", nargs="?", default=None,
                        help="the commit after (default: this work tree as it is)")
    parser.add_argument("--only", nargs="+", choices=SCENARIOS, default=list(SCENARIOS))
    parser.add_argument("--dt", type=float, default=None, help="output step [s] of every run")
    parser.add_argument("--duration", type=float, default=None,
                        help="only the first DURATION seconds of every run [s]")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="compare-commits-") as tmp:
        root = Path(tmp)
        trees = []
        try:
            old_tree = _checkout(args.old, root / "old")
            trees.append(old_tree)
            if args.new is None:
                new_tree = REPO
            else:
                new_tree = _checkout(args.new, root / "new")
                trees.append(new_tree)
            _run(old_tree, root / "out-old", args.only, args.dt, args.duration)
            _run(new_tree, root / "out-new", args.only, args.dt, args.duration)
        finally:
            for tree in trees:
                subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force",
                                str(tree)], check=False)
        worst = 0.0
        print(f"{'run':32s} {'arrays':>6s} {'relative':>10s} {'absolute':>10s}  (key)")
        for old in sorted((root / "out-old").glob("*.npz")):
            new = root / "out-new" / old.name
            a, b = np.load(old, allow_pickle=False), np.load(new, allow_pickle=False)
            keys = sorted(a.files)  # an array the old commit had and the new one lacks: inf
            added = sorted(set(b.files) - set(a.files))  # new arrays: listed, not compared
            diffs = {k: (_difference(a[k], b[k], ERROR_SCALES.get(k, 0.0))
                         if k in b.files and k != "meta"
                         else ((0.0, 0.0) if k == "meta" else (np.inf, np.inf))) for k in keys}
            key = max(diffs, key=lambda k: diffs[k][0])
            worst = max(worst, diffs[key][0])
            print(f"{old.stem:32s} {len(keys):6d} {diffs[key][0]:10.3e} {diffs[key][1]:10.3e}"
                  f"  ({key})" + (f"  new: {', '.join(added)}" if added else ""))
        verdict = "equal" if worst <= TOLERANCE else "DIFFERENT"
        print(f"largest: {worst:.3e} -> {verdict} to {TOLERANCE:g}")
        return 0 if worst <= TOLERANCE else 1


if __name__ == "__main__":
    sys.exit(main())
