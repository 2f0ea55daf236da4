"""The scripts in scripts/ run (coarse steps: a smoke test, not a benchmark).

Most run in this process, as ``python scripts/NAME.py ARGS`` would run them (``__main__``,
``sys.argv``, the scripts folder first on ``sys.path``): a fresh interpreter costs ~1.7 s
of imports (spacerobot, Pinocchio) a script. Those that do their work in child processes
of their own (``bench_startup``, ``compare_commits``, ``bench_study``) run in one, as before.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def _run(*args: str) -> str:
    done = subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_reproduce_paper(tmp_path, run_script):
    out = run_script("reproduce_paper.py", "--dt", "0.01", "--duration", "1",
                     "--out", str(tmp_path))
    for name in ("paper-1", "paper-2", "paper-3"):
        assert f"== {name}" in out
        for mode in ("ignored", "considered"):
            assert (tmp_path / name / mode / "result.npz").is_file()


def test_bench_batch(run_script):
    # 1 force magnitude x 2 modes = 2 runs of 1 s (the study's 9 x 2 = 18 runs of 5 s, or
    # 2 x 2, only take longer): every path (one after the other, serial runner with the two
    # runs advanced together, 2 workers with a run each) still runs and prints its line
    out = run_script("bench_batch.py", "--dt", "0.02", "--points", "1", "--duration", "1")
    assert "runs/min" in out and "speed-up with 2 workers" in out
    assert "runs advanced together vs one after the other" in out


def test_compare_commits_finds_a_commit_equal_to_itself():
    out = _run(str(SCRIPTS / "compare_commits.py"), "HEAD", "HEAD", "--only", "paper-1",
               "--dt", "0.05", "--duration", "1")
    assert "paper-1-considered-batched" in out and "paper-1-ignored-single" in out
    assert "largest: 0.000e+00 -> equal" in out


def test_bench_startup():
    out = _run(str(SCRIPTS / "bench_startup.py"), "--dt", "0.05", "--repeat", "1", "--source")
    for stage in ("import spacerobot", "load robot", "plan", "save", "outside plan+replay"):
        assert stage in out


def test_bench_html(run_script):
    import shutil

    if shutil.which("chromium") is None:
        pytest.skip("system chromium is missing")
    out = run_script("bench_html.py", "--pages", "paper-3", "--mesh-quality", "5000",
                     "--rounds", "1")
    line = next(x for x in out.splitlines() if x.startswith("paper-3"))
    size, build, render, cpu = (float(v) for v in line.split()[2:6])
    assert 0.5 < size <= 3.0  # the page of paper-3 stays <= 3 MB
    assert build > 0 and render > 0 and cpu > 0


def test_uncertain_paper3(run_script):
    # the first 2.5 s (the end of the speed-up): the considered feed-forward is ahead already
    # (joint PD miss 11 vs 91 mm, task-space rms 0.0650 vs 0.0657 N·m; 5 s: 39 vs 326 mm,
    # 0.0639 vs 0.0662 N·m); with momentum ignored in both, the two rows would be equal
    out = run_script("uncertain_paper3.py", "--dt", "0.01", "--duration", "2.5")
    rows = {tuple(line.split()[:2]): line.split() for line in out.splitlines()
            if line.split()[:1] in (["ignored"], ["considered"])}
    assert set(rows) == {(mode, kind) for mode in ("ignored", "considered")
                         for kind in ("open", "joint", "task")}
    # under the same PD feedback the considered feed-forward tracks better
    assert float(rows["considered", "joint"][-3]) < float(rows["ignored", "joint"][-3])
    # task space: the considered one needs less feedback (rms)
    assert float(rows["considered", "task"][-1]) < float(rows["ignored", "task"][-1])


def test_bench_study():
    # a grid of 200 runs on this tree: expansion, the first chunk, the dry run (the script
    # does its work in child processes of its own: little to spare in this one)
    out = _run(str(SCRIPTS / "bench_study.py"), "--sizes", "200", "--rounds", "1", "--kind",
               "grid")
    rows = [line.split() for line in out.splitlines() if line.startswith(("random", "grid"))]
    assert [row[:3] for row in rows] == [["grid", "200", "new"]]
    assert all(float(x) > 0 for row in rows for x in row[3:7])
