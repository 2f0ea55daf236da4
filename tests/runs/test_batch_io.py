"""A batch never loses or repeats a run: full disks, killed runners, two batches on one folder.

Faults are injected at the OS boundary (``OSError`` with ``ENOSPC`` from the writers) or made
real (``kill -9``, ``SIGINT`` to the process group, ``SIGSTOP``, read-only folders). Every
subprocess has a time limit, so a hang fails the test.
"""

from __future__ import annotations

import csv
import errno
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from collections import Counter
from contextlib import contextmanager
from pathlib import Path

import psutil
import pytest

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.errors import BatchError, SpaceRobotWarning
from spacerobot.inputs.scenario import SCENARIO_DIR
from spacerobot.runs import atomic, results
from spacerobot.runs import batch as batch_mod
from spacerobot.runs.lock import LOCK_FILE, folder_lock
from spacerobot.runs.study import load_study

# 2 modes x 3 force factors = 6 runs of the first second of paper-1 at dt = 50 ms (~0.15 s
# CPU each: the tests count runs, records and files, not the motion's numbers)
TINY = """
name = "tiny"
base = "paper-1"
[set]
dt = 0.05
duration = 1.0
[grid]
momentum = ["ignored", "considered"]
"loads[0].force" = { values = [0.0, 0.5, 1.0], apply = "scale" }
"""
# 16 runs of 2 s at dt = 10 ms (~0.4 s CPU each): long enough to be stopped half-way
LONGER = """
name = "longer"
base = "paper-1"
[set]
dt = 0.01
duration = 2.0
[grid]
momentum = ["ignored", "considered"]
"loads[0].force" = { linspace = [0.0, 1.0, 8], apply = "scale" }
"""
ENV = dict(os.environ, PYTHONPATH=str(Path(sr.__file__).parents[1]))
NO_SPACE = os.strerror(errno.ENOSPC)


def _study(tmp_path: Path, text: str = TINY) -> tuple[Path, object]:
    path = tmp_path / "study.toml"
    path.write_text(text, encoding="utf-8")
    return path, load_study(path)


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """The output folder of the tiny study, run once (copy it to change it)."""
    folder = tmp_path_factory.mktemp("finished")
    path, study = _study(folder)
    report = batch_mod.run_study(study, folder / "out")
    assert (report.ok, report.exit_status) == (6, 0)
    return folder / "out"


def _finished_copy(finished: Path, tmp_path: Path) -> tuple[Path, object, Path]:
    """A study file, its study and a copy of its finished output folder in ``tmp_path``."""
    path, study = _study(tmp_path)
    out = tmp_path / "out"
    shutil.copytree(finished, out)
    return path, study, out


def _csv_rows(out: Path) -> list[dict[str, str]]:
    with open(out / "summary.csv", encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def _lines(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def _one_error_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got {err!r}"
    assert "Traceback" not in err
    return lines[0]


def _full_disk_after(monkeypatch: pytest.MonkeyPatch, saves: int) -> list[int]:
    """Make every ``result.npz`` after the first ``saves`` fail half-way with ENOSPC."""
    real = results.write_npz
    count = [0]

    def writer(file, **arrays):
        count[0] += 1
        if count[0] <= saves:
            return real(file, **arrays)
        file.write(b"PK\x03\x04 partial")
        raise OSError(errno.ENOSPC, NO_SPACE)

    monkeypatch.setattr(results, "write_npz", writer)
    return count


def _batch(path: Path, out: Path, *options: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "spacerobot", "batch", str(path), "--out",
                             str(out), *options], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)


def _wait_for(condition, proc: subprocess.Popen, limit: float = 120.0) -> None:
    deadline = time.monotonic() + limit
    while not condition():
        if proc.poll() is not None:
            raise AssertionError(f"the batch ended first ({proc.returncode}): "
                                 f"{proc.stderr.read() if proc.stderr else ''}")
        if time.monotonic() > deadline:
            raise AssertionError("timed out waiting for the batch")
        time.sleep(0.02)


def _recorded(out: Path, n: int):
    runs = out / "runs.jsonl"
    return lambda: runs.is_file() and runs.read_bytes().count(b"\n") >= n


def _all_dead(processes: list[psutil.Process], limit: float) -> list[psutil.Process]:
    """The processes still running (not gone, not a zombie) ``limit`` seconds from now."""
    deadline = time.monotonic() + limit
    while True:
        alive = []
        for p in processes:
            try:
                if p.status() != psutil.STATUS_ZOMBIE:
                    alive.append(p)
            except psutil.NoSuchProcess:
                pass
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.05)


def _resume_completes(path: Path, study, out: Path, capsys, *options: str) -> None:
    """``--resume`` finishes the study: every run recorded ok exactly once, results saved."""
    assert main(["batch", str(path), "--out", str(out), "--workers", "1", "--resume",
                 *options]) == 0, capsys.readouterr().err
    final, _ = batch_mod.read_records(out)
    assert sorted(final) == sorted(run.hash for run in study.runs)
    assert {rec["status"] for rec in final.values()} == {"ok"}
    ok = Counter(rec["hash"] for rec in _lines(out) if rec["status"] == "ok")
    assert set(ok.values()) == {1}, "a run was done twice"
    if "--save-results" in options:
        for rec in final.values():
            assert sr.Result.load(out / rec["result_file"]).meta["scenario"]
    assert not (out / LOCK_FILE).exists()


# -- a full disk ---------------------------------------------------------------------------------
def test_full_disk_stops_the_study_and_resume_writes_every_missing_result(tmp_path, monkeypatch,
                                                                          capsys):
    path, study = _study(tmp_path)
    out = tmp_path / "out"
    _full_disk_after(monkeypatch, saves=2)
    status = main(["batch", str(path), "--out", str(out), "--workers", "1", "--chunk-size", "1",
                   "--save-results"])
    line = _one_error_line(capsys.readouterr().err)
    assert status == 2
    hash3 = study.runs[2].hash
    target = out.resolve() / "runs" / hash3[:16] / "result.npz"
    assert line == (f"spacerobot: error: {target}: cannot write ({NO_SPACE}): the disk is "
                    "full; stopped after 3 of 6 runs (the runs without a saved result are run "
                    "again on --resume once there is space)")
    lines = _lines(out)  # stopped at once: the other three were not run
    assert [(r["run"], r["status"]) for r in lines] == [(0, "ok"), (1, "ok"), (2, "io-error")]
    assert (lines[2]["error_type"], lines[2]["result_file"]) == ("ENOSPC", None)
    assert lines[2]["error"] == f"{target}: cannot write ({NO_SPACE})"
    # no temporary file, no empty folder of the failed run, no lock
    assert _files(out / "runs") == sorted(f"{r['hash'][:16]}/result.npz" for r in lines[:2])
    assert not target.parent.exists() and not (out / LOCK_FILE).exists()
    assert [r["status"] for r in batch_mod.read_records(out)[0].values()] == \
        ["ok", "ok", "io-error"]

    # what a batch killed while writing would leave: its temporary files
    target.parent.mkdir()
    leftovers = [target.parent / ".result-4242-0badf00d.npz", out / ".summary-4242-0badf00d.csv"]
    for leftover in leftovers:
        leftover.write_bytes(b"PK\x03\x04 partial")
    monkeypatch.undo()  # space again
    _resume_completes(path, study, out, capsys, "--save-results")
    assert "ran 4 runs (2 already recorded)" in capsys.readouterr().out
    assert [f for f in _files(out) if Path(f).name.startswith(".")] == []


def test_io_error_of_one_run_is_its_own_status_and_the_study_goes_on(tmp_path, monkeypatch,
                                                                     capsys):
    path, study = _study(tmp_path)
    out = tmp_path / "out"
    real = results.write_npz
    denied = study.runs[1].hash[:16]

    def writer(file, **arrays):
        if denied in str(file.name):
            raise OSError(errno.EACCES, os.strerror(errno.EACCES))
        return real(file, **arrays)

    monkeypatch.setattr(results, "write_npz", writer)
    status = main(["batch", str(path), "--out", str(out), "--workers", "1", "--save-results"])
    captured = capsys.readouterr()
    assert status == 2
    rows = {r["run"]: r for r in _lines(out)}
    assert [rows[k]["status"] for k in range(6)] == ["ok", "io-error", "ok", "ok", "ok", "ok"]
    target = out.resolve() / "runs" / denied / "result.npz"
    assert (rows[1]["error_type"], rows[1]["error"]) == \
        ("EACCES", f"{target}: cannot write ({os.strerror(errno.EACCES)})")
    assert "ok 5, failed 0, io-errors 1, errors 0 of 6" in captured.out
    assert _one_error_line(captured.err) == (
        f"spacerobot: error: 1 runs could not save their result (status io-error; first: "
        f"{rows[1]['error']}); continue with --resume")
    assert [r["status"] for r in _csv_rows(out)] == [rows[k]["status"] for k in range(6)]
    monkeypatch.undo()
    report = batch_mod.run_study(study, out, resume=True, save_results=True)
    assert (report.ran, report.ok, report.io_errors, report.exit_status) == (1, 6, 0, 0)


def test_full_disk_while_appending_a_record(tmp_path, monkeypatch, capsys):
    path, study = _study(tmp_path)
    out = tmp_path / "out"
    real = batch_mod._write_all
    appends = [0]

    def write_all(fd, data, done):
        appends[0] += 1
        if appends[0] == 3:  # half the line reaches the disk, then it is full
            done[0] += os.write(fd, data[:len(data) // 2])
            raise OSError(errno.ENOSPC, NO_SPACE)
        return real(fd, data, done)

    monkeypatch.setattr(batch_mod, "_write_all", write_all)
    status = main(["batch", str(path), "--out", str(out), "--workers", "1", "--chunk-size", "1"])
    line = _one_error_line(capsys.readouterr().err)
    assert status == 2
    assert line == (f"spacerobot: error: {out / 'runs.jsonl'}: cannot append 1 records "
                    f"({NO_SPACE}); they are run again on --resume")
    data = (out / "runs.jsonl").read_bytes()
    assert data.endswith(b"\n") and data.count(b"\n") == 2  # the half line was cut off
    monkeypatch.undo()
    _resume_completes(path, study, out, capsys)


def test_full_disk_with_two_workers_is_one_line(tmp_path, monkeypatch, capfd):
    """The workers (forked with the patched writer) fill the disk: one line, no traceback.

    The batch runs in this process (its workers are forked from it, as from the command's:
    a process of its own only cost its ~1.7 s of imports); stderr is read at the
    file-descriptor level, the workers' included."""
    path, study = _study(tmp_path)
    out = tmp_path / "out"

    def full(file, **arrays):
        raise OSError(errno.ENOSPC, NO_SPACE)

    monkeypatch.setattr(results, "write_npz", full)
    capfd.readouterr()
    status = main(["batch", str(path), "--out", str(out), "--workers", "2", "--chunk-size", "1",
                   "--save-results"])
    err = capfd.readouterr().err
    assert status == 2, err
    line = _one_error_line(err)
    assert f"cannot write ({NO_SPACE}): the disk is full; stopped after" in line
    statuses = [r["status"] for r in _lines(out)]
    assert set(statuses) == {"io-error"} and len(statuses) < 6
    if (out / "runs").exists():
        assert _files(out / "runs") == []  # no result, no temporary file
    assert not (out / LOCK_FILE).exists()


# -- records checked on reading --------------------------------------------------------------------
GOOD = {"run": 0, "hash": "a" * 64, "values": {}, "status": "ok", "error_type": None,
        "error": None, "metrics": {"x": 1.0}, "result_file": None, "wall_s": 0.1}


@pytest.mark.parametrize("bad, expected", [
    ({"metrics": [1, 2]}, "'metrics' is not a table (got list)"),
    ({"metrics": {"x": "big"}}, "metric 'x' is not a number (got str)"),
    ({"status": "done"}, "unknown status 'done' (valid: ok, failed, io-error, error)"),
    ({"hash": 5}, "'hash' is missing or not a string"),
    ({"run": "0"}, "'run' has the wrong type (str)"),
])
def test_a_damaged_record_is_one_line_naming_file_and_line(tmp_path, bad, expected):
    out = tmp_path / "out"
    out.mkdir()
    lines = [GOOD, {**GOOD, "hash": "b" * 64, **bad}]
    (out / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in lines))
    with pytest.raises(BatchError) as info:
        batch_mod.read_records(out)
    assert str(info.value) == (f"{out / 'runs.jsonl'}: line 2 is not a spacerobot run record: "
                               f"{expected}; the file is damaged: remove that line to resume")


def test_damaged_record_from_the_command_line(tmp_path, capsys):
    path, study = _study(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    (out / "runs.jsonl").write_text(json.dumps({**GOOD, "hash": study.runs[0].hash,
                                                "metrics": "none"}) + "\n")
    assert main(["batch", str(path), "--out", str(out), "--workers", "1", "--resume"]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == (f"spacerobot: error: {out / 'runs.jsonl'}: line 1 is not a spacerobot run "
                    "record: 'metrics' is not a table (got str); the file is damaged: remove "
                    "that line to resume")
    assert not (out / LOCK_FILE).exists()


def test_truncated_last_record_is_a_warning_and_its_run_is_run_again(finished, tmp_path,
                                                                     capsys):
    path, study, out = _finished_copy(finished, tmp_path)
    lines = (out / "runs.jsonl").read_text().splitlines(keepends=True)
    (out / "runs.jsonl").write_text("".join(lines[:4]) + lines[4][:30])  # killed mid-append
    capsys.readouterr()
    assert main(["batch", str(path), "--out", str(out), "--workers", "1", "--resume"]) == 0
    captured = capsys.readouterr()
    assert captured.err == (f"spacerobot: warning: {out / 'runs.jsonl'}: dropped an incomplete "
                            "last line (a batch stopped while writing it); its run is run "
                            "again\n")
    assert "ran 2 runs (4 already recorded)" in captured.out
    assert Counter(r["hash"] for r in _lines(out)) == Counter(r.hash for r in study.runs)


# -- read-only output folders ----------------------------------------------------------------------
@contextmanager
def _read_only(path: Path):
    """``path`` read-only for this process: chmod, or ``chattr +i`` for root (skip if neither)."""
    if os.geteuid() != 0:
        path.chmod(0o555)
        try:
            yield
        finally:
            path.chmod(0o755)
        return
    if shutil.which("chattr") is None or subprocess.run(
            ["chattr", "+i", str(path)], capture_output=True, timeout=30).returncode != 0:
        pytest.skip("root, and chattr +i is not available here")
    try:
        yield
    finally:
        subprocess.run(["chattr", "-i", str(path)], capture_output=True, timeout=30)


@pytest.mark.parametrize("what", ["folder", "records"])
def test_resume_on_a_read_only_folder_is_one_line(finished, tmp_path, capsys, what):
    path, study, out = _finished_copy(finished, tmp_path)
    before = {p: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    with _read_only(out if what == "folder" else out / "runs.jsonl"):
        status = main(["batch", str(path), "--out", str(out), "--workers", "1", "--resume"])
        line = _one_error_line(capsys.readouterr().err)
    assert status == 2
    expected = (f"--out {out}: folder {out} is not writable" if what == "folder" else
                f"{out / 'runs.jsonl'}: cannot open the records for writing (")
    assert line.startswith(f"spacerobot: error: {expected}"), line
    assert {p: p.read_bytes() for p in out.iterdir()} == before  # nothing changed, no stray


# -- run --html: all outputs or none -------------------------------------------------------------
def test_run_whose_html_cannot_be_written_leaves_no_result(tmp_path, tmp_path_factory,
                                                           monkeypatch, capsys):
    pytest.importorskip("meshcat")
    real = atomic.os.replace

    def replace(src, dst):
        if str(dst).endswith(".html"):
            raise OSError(errno.ENOSPC, NO_SPACE)
        return real(src, dst)

    # the first second of paper-1 (the scenario file outside tmp_path, which must stay empty)
    text = (SCENARIO_DIR / "paper-1.toml").read_text(encoding="utf-8")
    assert "\nduration = 5.0 " in text
    scenario = tmp_path_factory.mktemp("scenario") / "paper-1.toml"
    scenario.write_text(text.replace("\nduration = 5.0 ", "\nduration = 1.0 "), encoding="utf-8")
    monkeypatch.setattr(atomic.os, "replace", replace)
    out, html = tmp_path / "out", tmp_path / "page.html"
    status = main(["run", str(scenario), "--dt", "0.05", "--out", str(out), "--html", str(html)])
    line = _one_error_line(capsys.readouterr().err)
    assert status == 2
    assert line == f"spacerobot: error: {html}: cannot write ({NO_SPACE})"
    assert _files(tmp_path) == []  # no result.npz, no page, no temporary file
    assert not out.exists()  # the folder it created is gone too


# -- locked output folder ------------------------------------------------------------------------
def test_two_batches_on_one_folder_the_second_is_refused(tmp_path, capsys):
    path, study = _study(tmp_path)
    out = tmp_path / "out"
    first = _batch(path, out, "--workers", "1", "--chunk-size", "1")
    try:
        _wait_for(lambda: (out / LOCK_FILE).is_file()
                  and (out / LOCK_FILE).read_text().endswith("\n"), first)
        os.kill(first.pid, signal.SIGSTOP)  # holds the lock as long as the test needs it
        owner = json.loads((out / LOCK_FILE).read_text())
        assert owner["pid"] == first.pid and owner["host"]
        for resume in ([], ["--resume"]):
            assert main(["batch", str(path), "--out", str(out), "--workers", "1",
                         *resume]) == 2
            line = _one_error_line(capsys.readouterr().err)
            assert line.startswith(f"spacerobot: error: --out {out}: in use by another batch, "
                                   f"PID {first.pid} on host {owner['host']} (since "), line
            assert line.endswith(f"wait for it to end or stop it (lock file {out / LOCK_FILE})")
    finally:
        os.kill(first.pid, signal.SIGCONT)
    _, err = first.communicate(timeout=180)
    assert first.returncode == 0, err
    assert sorted(r["hash"] for r in _lines(out)) == sorted(r.hash for r in study.runs)
    assert not (out / LOCK_FILE).exists()


def test_stale_lock_of_a_dead_process_is_taken_over_with_a_warning(tmp_path):
    _, study = _study(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait(timeout=60)
    (out / LOCK_FILE).write_text(json.dumps({"pid": gone.pid, "host": "elsewhere",
                                             "since": "2026-01-01T00:00:00Z"}) + "\n")
    with pytest.warns(SpaceRobotWarning) as caught:
        report = batch_mod.run_study(study, out)
    assert report.ok == 6
    assert [str(w.message) for w in caught] == [
        f"output folder {out}: took over the lock of a batch that is gone (PID {gone.pid} on "
        f"host elsewhere (since 2026-01-01T00:00:00Z); lock file {out / LOCK_FILE})"]
    assert not (out / LOCK_FILE).exists()


def test_lock_in_one_process_and_released_without_a_trace(tmp_path, recwarn):
    with folder_lock(tmp_path) as lock:
        owner = json.loads(lock.read_text())
        assert (owner["pid"], owner["host"]) == (os.getpid(), socket.gethostname())
        with pytest.raises(BatchError, match=f"in use by another batch, PID {os.getpid()} "):
            with folder_lock(tmp_path):
                pass
    assert not lock.exists()
    with folder_lock(tmp_path):  # free again, and nothing stale to warn about
        pass
    assert [w for w in recwarn if issubclass(w.category, SpaceRobotWarning)] == []


def test_batches_starting_together_one_gets_the_lock(tmp_path):
    # each tries at the same instant, then leaves a mark; the winner holds on until all tried
    code = ("import os, sys, time\n"
            "from pathlib import Path\n"
            "from spacerobot.errors import BatchError\n"
            "from spacerobot.runs.lock import folder_lock\n"
            "folder, marks = Path(sys.argv[1]), Path(sys.argv[3])\n"
            "time.sleep(max(0.0, float(sys.argv[2]) - time.time()))\n"
            "try:\n"
            "    with folder_lock(folder):\n"
            "        (marks / str(os.getpid())).touch()\n"
            "        limit = time.monotonic() + 60\n"
            "        while len(list(marks.iterdir())) < 4 and time.monotonic() < limit:\n"
            "            time.sleep(0.01)\n"
            "        print('locked')\n"
            "except BatchError:\n"
            "    (marks / str(os.getpid())).touch()\n"
            "    print('refused')\n")
    folder, marks = tmp_path / "out", tmp_path / "marks"
    folder.mkdir()
    marks.mkdir()
    start = str(time.time() + 3.0)
    procs = [subprocess.Popen([sys.executable, "-c", code, str(folder), start, str(marks)],
                              env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for _ in range(4)]
    outcomes = [p.communicate(timeout=120) for p in procs]
    assert all(p.returncode == 0 for p in procs), outcomes
    assert sorted(out.strip() for out, _ in outcomes) == ["locked", "refused", "refused",
                                                           "refused"]
    assert not (folder / LOCK_FILE).exists()


def _is_open(fd: int) -> bool:
    try:
        os.fstat(fd)
    except OSError:
        return False
    return True


def test_workers_do_not_hold_the_lock_of_their_batch(tmp_path):
    from spacerobot.runs.lock import HELD
    from spacerobot.runs.workers import process_pool

    with folder_lock(tmp_path):
        (fd,) = HELD
        with process_pool(1) as pool:
            assert pool.submit(_is_open, fd).result(timeout=120) is False
        assert _is_open(fd)


def test_a_dead_owner_whose_child_holds_the_lock_is_named(tmp_path):
    code = ("import os, sys, time\n"
            "from spacerobot.runs.lock import folder_lock\n"
            "lock = folder_lock(sys.argv[1]); lock.__enter__()\n"
            "child = os.fork()\n"
            "if child == 0:  # a forked process of its own: keeps the lock\n"
            "    null = os.open(os.devnull, os.O_WRONLY); os.dup2(null, 1); os.dup2(null, 2)\n"
            "    time.sleep(60); os._exit(0)\n"
            "print(os.getpid(), child, flush=True); os._exit(0)  # the owner dies\n")
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path)], env=ENV,
                          capture_output=True, text=True, timeout=60)
    owner, child = map(int, done.stdout.split())
    holder = [psutil.Process(child)]
    try:
        with pytest.raises(BatchError) as info:
            with folder_lock(tmp_path):
                pass
    finally:
        for p in holder:
            p.kill()
    assert str(info.value) == (
        f"output folder {tmp_path}: in use: the batch of PID {owner} on host "
        f"{socket.gethostname()} (since {json.loads((tmp_path / LOCK_FILE).read_text())['since']}"
        f") is gone, but a process it started still holds the lock (a worker of its own "
        f"executor?); stop it (lock file {tmp_path / LOCK_FILE})")
    psutil.wait_procs(holder, timeout=30)
    with pytest.warns(SpaceRobotWarning, match=f"PID {owner} "):
        with folder_lock(tmp_path):
            pass


# -- killed and interrupted batches --------------------------------------------------------------
def test_sigkill_of_the_batch_leaves_no_worker_alive(tmp_path, capsys):
    path, study = _study(tmp_path)
    out = tmp_path / "out"
    proc = _batch(path, out, "--workers", "2", "--chunk-size", "1", "--save-results")
    try:
        _wait_for(_recorded(out, 1), proc)
        workers = psutil.Process(proc.pid).children()
        assert len(workers) == 2
    finally:
        proc.kill()  # the main process only, not its group
        proc.communicate(timeout=60)
    assert _all_dead(workers, 5.0) == [], "workers outlived their batch"
    recorded, _ = batch_mod.read_records(out)
    assert 1 <= len(recorded) < 6, f"{len(recorded)} runs recorded before the kill"
    assert (out / LOCK_FILE).exists()  # left behind: stale, taken over by the resume
    capsys.readouterr()
    _resume_completes(path, study, out, capsys, "--save-results")
    assert "took over the lock of a batch that is gone" in capsys.readouterr().err


def test_parent_watchdog_ends_an_orphaned_worker(tmp_path):
    """Where prctl is missing, the watchdog thread alone ends a worker whose parent is gone."""
    code = ("import time; from spacerobot.runs.workers import _watch_parent; "
            "_watch_parent(0); time.sleep(60)")  # parent 0: "the parent is gone"
    started = time.monotonic()
    done = subprocess.run([sys.executable, "-c", code], env=ENV, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 1 and done.stderr == ""
    assert time.monotonic() - started < 30


def test_ctrl_c_during_batch_with_two_workers_is_one_line(tmp_path):
    path, _ = _study(tmp_path, LONGER)
    out = tmp_path / "out"
    proc = _batch(path, out, "--workers", "2", "--chunk-size", "1")
    try:
        _wait_for(_recorded(out, 1), proc)
        workers = psutil.Process(proc.pid).children()
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole group
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=30)
    assert proc.returncode == 130
    assert _one_error_line(err) == (f"spacerobot: interrupted; finished runs are recorded in "
                                    f"{out / 'runs.jsonl'}; continue with --resume")
    assert _all_dead(workers, 5.0) == []
    assert not (out / LOCK_FILE).exists()
    recorded, _ = batch_mod.read_records(out)  # what finished is recorded, once
    assert 1 <= len(recorded) < 16 and len(_lines(out)) == len(recorded)


def test_ctrl_c_during_run_exits_130_without_traceback(tmp_path):
    out = tmp_path / "out"
    # paper-3 at a tight tolerance (about 6 000 plan steps, many seconds): the run is
    # still going when the signal comes (at dt = 0.5 ms alone it once ended before)
    scenario = tmp_path / "slow.toml"
    scenario.write_text((SCENARIO_DIR / "paper-3.toml").read_text(encoding="utf-8")
                        + "\n[planner]\ntolerance = 1e-11\n", encoding="utf-8")
    proc = subprocess.Popen([sys.executable, "-m", "spacerobot", "run", str(scenario),
                             "--out", str(out)], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        process = psutil.Process(proc.pid)
        deadline = time.monotonic() + 120
        while process.cpu_times().user < 1.5 and proc.poll() is None:  # imports done
            assert time.monotonic() < deadline, "timed out waiting for the run"
            time.sleep(0.02)
        assert proc.poll() is None, "the run ended before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
    assert proc.returncode == 130, err
    assert _one_error_line(err) in ("spacerobot: run: interrupted", "spacerobot: interrupted")
    assert not out.exists()
