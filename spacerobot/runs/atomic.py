"""Writing output files: all or nothing, and checked before the work.

Every file spacerobot writes goes through :func:`atomic_path`: the writer fills a hidden
temporary file in the target's folder (created like a normal file, ``0666 & ~umask``), which
then replaces the target (``os.replace``); on any failure the temporary file is removed and
the target is untouched. :func:`check_writable_target` says, before a long computation,
whether a file or a folder can be written at a path.

The errors are one line that names the file (``out/x.html: cannot write (Permission
denied)``, ``output folder out/x: folder out is not writable``); they are of the class the
caller passes (``error=``, default :class:`~spacerobot.errors.OutputError`), so each library
function keeps raising the error class it documents.
"""

from __future__ import annotations

import contextlib
import glob
import os
import re
from collections.abc import Iterator
from pathlib import Path

from ..errors import OutputError, SpaceRobotError

ErrorClass = type[SpaceRobotError]


@contextlib.contextmanager
def atomic_path(path: str | Path, *, error: ErrorClass = OutputError) -> Iterator[Path]:
    """The temporary file name to write instead of ``path``; it becomes ``path`` on exit.

    The name ends with the suffix of ``path`` (``np.savez`` and the loaders that go by the
    suffix see the right one). On an exception the temporary file is removed (a failed
    removal is ignored) and an ``OSError`` is raised again as ``error``.
    """
    path = Path(path)
    # os.urandom(4).hex() is secrets.token_hex(4), without importing secrets (hashlib, random)
    tmp = path.with_name(f".{path.stem}-{os.getpid()}-{os.urandom(4).hex()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):  # e.g. a read-only folder: never hide the cause
            tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise error(f"{path}: cannot write ({exc.strerror or exc})") from exc
        raise


def remove_temporaries(path: str | Path) -> list[Path]:
    """Remove the temporary files of :func:`atomic_path` for ``path`` that a killed writer left.

    Only for a target that nobody else writes now (a batch's folder under its lock, a run's
    folder while that run is written); returns the files removed.
    """
    path = Path(path)
    pattern = re.compile(rf"\.{re.escape(path.stem)}-\d+-[0-9a-f]{{8}}{re.escape(path.suffix)}")
    removed = []
    for tmp in path.parent.glob(f".{glob.escape(path.stem)}-*"):
        if pattern.fullmatch(tmp.name):
            with contextlib.suppress(OSError):
                tmp.unlink()
                removed.append(tmp)
    return removed


def write_bytes_atomic(path: str | Path, data: bytes, *,
                       error: ErrorClass = OutputError) -> Path:
    """Write ``data`` to ``path`` atomically; return the path."""
    path = Path(path)
    with atomic_path(path, error=error) as tmp, open(tmp, "xb") as fh:
        fh.write(data)
    return path


def write_text_atomic(path: str | Path, text: str, *, newline: str | None = None,
                      error: ErrorClass = OutputError) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the path."""
    path = Path(path)
    with atomic_path(path, error=error) as tmp, \
            open(tmp, "x", encoding="utf-8", newline=newline) as fh:
        fh.write(text)
    return path


def check_writable_target(path: str | Path, *, kind: str = "file", parents: bool = False,
                          label: str | None = None, error: ErrorClass = OutputError) -> Path:
    """Fail early (before a long run) when a ``kind`` ("file" or "folder") cannot be written.

    A folder, and the missing folders above it, are created by the writer: the closest
    existing one must be a writable folder. A file's folder must exist, unless ``parents``
    (the writer creates it).

    Args:
        path: The file or folder to write.
        kind: ``"file"`` or ``"folder"``.
        parents: For a file: its missing folders are created by the writer.
        label: What the messages call ``path`` (default ``"output file"`` / ``"output
            folder"``); the command line passes its flag (``"--out"``).
        error: The error class to raise.

    Raises:
        error: If ``path`` is of the other kind, a folder on the way is a file or is not
            writable, or (a file without ``parents``) its folder does not exist.
    """
    if kind not in ("file", "folder"):
        raise ValueError(f"kind must be 'file' or 'folder', got {kind!r}")
    path = Path(path)
    where = f"{label or 'output ' + kind} {path}"
    if kind == "file" and path.is_dir():
        raise error(f"{where}: is a folder, expected a file name")
    if kind == "folder" and path.exists() and not path.is_dir():
        raise error(f"{where}: exists and is not a folder")
    start = path if kind == "folder" else path.parent
    if kind == "file" and not parents and not start.is_dir():
        if start.exists():
            raise error(f"{where}: {start} is a file, not a folder")
        raise error(f"{where}: folder {start} does not exist")
    for folder in (start, *start.parents):
        if folder.exists():
            if not folder.is_dir():
                raise error(f"{where}: {folder} is a file, not a folder")
            if not os.access(folder, os.W_OK | os.X_OK):
                raise error(f"{where}: folder {folder} is not writable")
            break
    return path
