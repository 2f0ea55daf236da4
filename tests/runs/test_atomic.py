"""spacerobot.runs.atomic: the one atomic write and the one writable-target check."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import pytest

from spacerobot.cli import _in_flags
from spacerobot.errors import BatchError, OutputError, PlotError
from spacerobot.runs.atomic import atomic_path, check_writable_target, write_text_atomic


def test_write_is_atomic_with_a_normal_mode(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    target.write_text("old")
    assert write_text_atomic(target, "new\n") == target
    assert target.read_text() == "new\n"
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_a_failed_write_leaves_the_target_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "a.npz"
    target.write_text("keep me")
    with pytest.raises(PlotError) as info:
        with atomic_path(target, error=PlotError) as tmp:
            assert tmp.parent == tmp_path and tmp.suffix == ".npz"
            tmp.write_text("half")
            raise OSError(28, "No space left on device")
    assert str(info.value) == f"{target}: cannot write (No space left on device)"
    assert target.read_text() == "keep me"
    assert [p.name for p in tmp_path.iterdir()] == ["a.npz"]
    with pytest.raises(KeyboardInterrupt):  # not an OSError: raised as it is
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise KeyboardInterrupt
    assert [p.name for p in tmp_path.iterdir()] == ["a.npz"]


def test_a_failed_clean_up_does_not_hide_the_error(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    def unlink(self: Path, missing_ok: bool = False) -> None:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "unlink", unlink)  # a read-only folder
    with pytest.raises(OutputError, match="cannot write .Read-only file system"):
        with atomic_path(tmp_path / "x.csv"):
            raise OSError(30, "Read-only file system")


def test_check_writable_target(tmp_path: Path) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    assert check_writable_target(tmp_path / "new" / "deeper", kind="folder") \
        == tmp_path / "new" / "deeper"
    assert check_writable_target(tmp_path / "new" / "f.urdf", parents=True)
    cases = [
        (dict(path=blocker, kind="folder"), f"output folder {blocker}: exists and is not a "
                                            "folder"),
        (dict(path=blocker / "x", kind="folder"), f"output folder {blocker / 'x'}: {blocker} "
                                                  "is a file, not a folder"),
        (dict(path=tmp_path), f"output file {tmp_path}: is a folder, expected a file name"),
        (dict(path=tmp_path / "no" / "a.html", label="--html"),
         f"--html {tmp_path / 'no' / 'a.html'}: folder {tmp_path / 'no'} does not exist"),
        (dict(path=blocker / "a.png"), f"output file {blocker / 'a.png'}: {blocker} is a "
                                       "file, not a folder"),
    ]
    for kwargs, message in cases:
        with pytest.raises(BatchError) as info:
            check_writable_target(**kwargs, error=BatchError)  # type: ignore[arg-type]
        assert str(info.value) == message


def test_the_command_line_says_its_flags() -> None:
    args = argparse.Namespace(out=Path("out/x"), scheduler="tcp://h:1", y="ee")
    exc = _in_flags(BatchError("output folder out/x: already holds study results "
                               "(runs.jsonl); pass resume=True to continue"), args)
    assert isinstance(exc, BatchError)
    assert str(exc) == ("--out out/x: already holds study results (runs.jsonl); pass "
                        "--resume to continue")
    assert str(_in_flags(BatchError("scheduler tcp://h:1: cannot connect"), args)) \
        == "--scheduler tcp://h:1: cannot connect"
    assert str(_in_flags(BatchError("s.csv: y 'ee' is not a column"), args)) \
        == "s.csv: --y 'ee' is not a column"
    assert str(_in_flags(BatchError("output file out/y: x"), args)) == "output file out/y: x"
