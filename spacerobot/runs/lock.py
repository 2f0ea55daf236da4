"""One batch per output folder: the lock file ``DIR/.lock``.

:func:`folder_lock` holds an exclusive ``flock`` on ``DIR/.lock`` while a study runs and
writes the owner into it (one JSON line: ``pid``, ``host``, ``since``). The kernel releases
the lock when the owner's process is gone, however it ends (the workers of
:mod:`spacerobot.runs.workers` close their inherited copies; other forked processes keep it
until they end: a dead owner's are given :data:`GRACE` s); the file then stays behind with
a dead owner: the next batch takes it over with a one-line warning naming that owner. A
second batch on a folder in use is refused with an error naming the owner's PID and host.
Where ``fcntl`` is missing (Windows) the file is created exclusively and a lock whose PID is
not running on this host is stale.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..errors import BatchError, SpaceRobotWarning

LOCK_FILE = ".lock"

try:
    import fcntl
except ImportError:  # pragma: no cover (Windows)
    fcntl = None  # type: ignore[assignment]


def _owner_text() -> str:
    owner = {"pid": os.getpid(), "host": socket.gethostname(),
             "since": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    return json.dumps(owner) + "\n"


def _read_owner(text: str) -> dict[str, Any] | None:
    """The owner recorded in a lock file's text, or ``None`` if it holds none."""
    try:
        owner = json.loads(text)
    except ValueError:
        return None
    return owner if isinstance(owner, dict) and isinstance(owner.get("pid"), int) else None


def _describe(owner: dict[str, Any] | None) -> str:
    if owner is None:
        return "no PID in the lock file yet"
    return (f"PID {owner['pid']} on host {owner.get('host', '?')} "
            f"(since {owner.get('since', '?')})")


def _pid_running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. EPERM: it exists
        return True
    return True


def _in_use(path: Path, owner: dict[str, Any] | None) -> BatchError:
    if _gone(owner):
        return BatchError(f"output folder {path.parent}: in use: the batch of "
                          f"{_describe(owner)} is gone, but a process it started still holds "
                          f"the lock (a worker of its own executor?); stop it (lock file "
                          f"{path})")
    return BatchError(f"output folder {path.parent}: in use by another batch, "
                      f"{_describe(owner)}; wait for it to end or stop it (lock file {path})")


def _gone(owner: dict[str, Any] | None) -> bool:
    """Whether the owner of a lock ran on this host and is not running any more."""
    return (owner is not None and owner.get("host") == socket.gethostname()
            and not _pid_running(owner["pid"]))


#: Lock file descriptors this process holds (a forked worker closes its copies).
HELD: set[int] = set()
#: How long to wait for the processes of a dead owner to let go of its lock [s].
GRACE = 2.0


def _warn_stale(path: Path, owner: dict[str, Any] | None) -> None:
    warnings.warn(f"output folder {path.parent}: took over the lock of a batch that is gone "
                  f"({_describe(owner)}; lock file {path})", SpaceRobotWarning, stacklevel=4)


def _flock(fd: int, path: Path) -> None:
    """Lock ``fd``; when its owner is dead, wait :data:`GRACE` s for its processes to end."""
    deadline = time.monotonic() + GRACE
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except BlockingIOError:
            owner = _read_owner(_read_fd(fd))
            if not _gone(owner) or time.monotonic() > deadline:
                raise _in_use(path, owner) from None
            time.sleep(0.05)


def _acquire_flock(path: Path) -> int:
    """Open, lock and claim ``path``; return its descriptor (kept open while locked)."""
    for _ in range(10):  # another batch may remove the file between our open and our lock
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o666)
        try:
            _flock(fd, path)
            try:
                same = os.stat(path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # locked a file its owner removed on release: try again
                os.close(fd)
                continue
            text = _read_fd(fd)
            if text.strip():  # the kernel lock is free: its owner is gone
                _warn_stale(path, _read_owner(text))
            os.ftruncate(fd, 0)
            os.pwrite(fd, _owner_text().encode(), 0)
            os.fsync(fd)
            HELD.add(fd)
            return fd
        except BaseException:
            with contextlib.suppress(OSError):
                os.close(fd)
            raise
    raise _in_use(path, None)


def _read_fd(fd: int) -> str:
    return os.pread(fd, 4096, 0).decode("utf-8", "replace")


def _acquire_exclusive(path: Path) -> int:  # pragma: no cover (Windows)
    """Without ``fcntl``: create ``path`` exclusively; a lock of a dead PID is stale."""
    for _ in range(2):
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            owner = _read_owner(path.read_text(encoding="utf-8", errors="replace"))
            if (owner is None or owner.get("host") != socket.gethostname()
                    or _pid_running(owner["pid"])):
                raise _in_use(path, owner) from None
            _warn_stale(path, owner)
            path.unlink(missing_ok=True)
            continue
        os.write(fd, _owner_text().encode())
        return fd
    raise _in_use(path, None)


@contextlib.contextmanager
def folder_lock(folder: str | Path) -> Iterator[Path]:
    """Hold the lock of the output folder ``folder`` (which must exist) while in the block.

    Raises:
        BatchError: If another batch holds it (the message names its PID and host), or the
            lock file cannot be written.
    """
    path = Path(folder) / LOCK_FILE
    try:
        fd = _acquire_flock(path) if fcntl is not None else _acquire_exclusive(path)
    except OSError as exc:
        raise BatchError(f"{path}: cannot write the lock file "
                         f"({exc.strerror or exc})") from exc
    try:
        yield path
    finally:
        # remove the file while still holding the lock: a batch waiting on this inode sees it
        # gone (the inode check above) and starts over on a new file
        with contextlib.suppress(OSError):
            if os.stat(path).st_ino == os.fstat(fd).st_ino:
                path.unlink()
        HELD.discard(fd)
        with contextlib.suppress(OSError):
            os.close(fd)


def forget_in_child() -> None:
    """In a forked worker: close the copies of the lock files its parent holds.

    The lock then ends with the batch's own process, not with the last of its workers (a
    ``kill -9`` of the batch frees the folder at once).
    """
    for fd in list(HELD):
        with contextlib.suppress(OSError):
            os.close(fd)
    HELD.clear()
