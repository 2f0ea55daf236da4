"""Where a robot description comes from: URDF or xacro files, and ROS package folders.

A robot description is a URDF file (``.urdf``) or a xacro file (``.xacro``,
``.urdf.xacro``) that expands into one. :func:`expand_description` returns the URDF XML
text either way; xacro files are expanded with the PyPI package ``xacro``, with the
arguments ``name:=value`` of the command line (:func:`parse_xacro_args`) as its mappings.

``package://NAME/...`` paths (meshes, xacro includes) and xacro's ``$(find NAME)`` resolve
through the package folders of :func:`package_search_dirs`, in this order:

1. the user's folders (``--package-dir`` / ``package_dirs``);
2. the entries of the ``ROS_PACKAGE_PATH`` environment variable (colon-separated);
3. example-robot-data's ``share`` folder (see :func:`erd_share_dir`).

Each folder is either a package folder itself (it holds a ``package.xml``; its package
name is the ``<name>`` of that file or the folder's name) or a folder that contains
package folders ``NAME/`` (the ROS convention; folders are not searched recursively).
No ROS installation is needed: xacro's ``$(find)`` is pointed at these folders for the
duration of the expansion (and falls back to ROS 2's ament index when that is installed).
"""

from __future__ import annotations

import contextlib
import functools
import io
import os
import re
import threading
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import ModelError

#: Suffix of the files that are expanded with xacro (also matches ``.urdf.xacro``).
XACRO_SUFFIX = ".xacro"

_PACKAGE_SCHEME = "package://"

#: Largest robot description read (a file, or the URDF text a xacro file expands to) [bytes]:
#: 16 MB, 80 times example-robot-data's largest URDF (tiago_dual, 0.2 MB).
MAX_DESCRIPTION_BYTES = 16 * 2**20


def check_description_size(path: Path, size: int) -> None:
    """Refuse a robot description of more than :data:`MAX_DESCRIPTION_BYTES`.

    Raises:
        ModelError: Naming the file, its size and the limit.
    """
    if size > MAX_DESCRIPTION_BYTES:
        raise ModelError(f"{path}: {size / 2**20:.1f} MB; robot descriptions of at most "
                         f"{MAX_DESCRIPTION_BYTES // 2**20} MB are read (a URDF of a few "
                         "hundred links is well under 1 MB)")

#: xacro keeps its state (file stack, arguments) in module globals: one expansion at a time.
_XACRO_LOCK = threading.Lock()


def is_xacro(path: Path) -> bool:
    """Whether ``path`` names a xacro file (``.xacro`` or ``.urdf.xacro``)."""
    return path.name.endswith(XACRO_SUFFIX)


def parse_xacro_args(items: Sequence[str]) -> dict[str, str]:
    """Turn command-line strings ``name:=value`` into xacro arguments.

    Args:
        items: Strings such as ``"arm_length:=0.6"`` (the value may be empty or hold
            ``:=`` itself; the first ``:=`` separates).

    Returns:
        The arguments by name (a later item overrides an earlier one of the same name).

    Raises:
        ModelError: If an item is not of the form ``name:=value`` with a non-empty name.
    """
    args: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition(":=")
        name = name.strip()
        if not sep or not name or any(c.isspace() for c in name):
            raise ModelError(f"xacro argument '{item}': expected the form name:=value "
                             "(e.g. arm_length:=0.6)")
        args[name] = value
    return args


@functools.lru_cache(maxsize=1)
def erd_share_dir() -> Path | None:
    """The folder holding example-robot-data's ``example-robot-data`` package (or ``None``).

    ``package://example-robot-data/robots/...`` paths resolve under it.
    """
    try:
        import example_robot_data
    except ImportError:  # pragma: no cover - a runtime dependency
        return None
    try:
        robots = Path(example_robot_data.getModelPath("panda_description")).resolve()
    except OSError:  # pragma: no cover
        return None
    return robots.parent.parent  # .../share/example-robot-data/robots -> .../share


def package_search_dirs(user_dirs: Sequence[str | Path] | None,
                        env: Mapping[str, str] = os.environ) -> list[Path]:
    """The folders searched for ROS packages, in order (see the module docstring).

    Args:
        user_dirs: The user's package folders (``--package-dir``), searched first; each
            must exist.
        env: The environment whose ``ROS_PACKAGE_PATH`` is read (entries that do not
            exist, and empty ones, are skipped, as ROS does).

    Returns:
        Absolute folders, without repetitions: the user's, then ``ROS_PACKAGE_PATH``'s,
        then example-robot-data's share folder.

    Raises:
        ModelError: If a folder the user gave does not exist.
    """
    dirs: list[Path] = []
    for given in user_dirs or ():
        folder = Path(given).expanduser().resolve()
        if not folder.is_dir():
            raise ModelError(f"package folder {given}: not found (package_dirs: folders "
                             "holding the packages of package:// paths)")
        if folder not in dirs:
            dirs.append(folder)
    for entry in env.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if not entry.strip():
            continue
        folder = Path(entry).expanduser().resolve()
        if folder.is_dir() and folder not in dirs:
            dirs.append(folder)
    share = erd_share_dir()
    if share is not None and share not in dirs:
        dirs.append(share)
    return dirs


def _manifest_name(folder: Path) -> str | None:
    """The ``<name>`` of ``folder/package.xml`` (``None`` if there is none or it is unreadable)."""
    try:
        root = ET.parse(folder / "package.xml").getroot()
    except (OSError, ET.ParseError):
        return None
    name = root.findtext("name")
    return name.strip() if name else None


def _package_roots(name: str, folder: Path) -> Iterator[Path]:
    """Where package ``name`` may be in the package folder ``folder``, in order.

    ``folder`` itself if it holds a ``package.xml`` and its folder name or its manifest's
    ``<name>`` is ``name``; then ``folder/name``.
    """
    if (folder / "package.xml").is_file() and name in (folder.name, _manifest_name(folder)):
        yield folder
    yield folder / name


def find_package(name: str, dirs: Sequence[Path]) -> Path | None:
    """The folder of package ``name`` in the package folders ``dirs`` (first match), or ``None``.

    See :func:`_package_roots` for what a folder of ``dirs`` may be.
    """
    return next((root for folder in dirs for root in _package_roots(name, folder)
                 if root.is_dir()), None)


def resolve_package_uri(uri: str, dirs: Sequence[Path]) -> Path | None:
    """The existing file or folder that ``package://NAME/REST`` names, or ``None``.

    The package folders ``dirs`` are tried in order (see :func:`_package_roots` for what a
    folder may be); the first one that holds ``REST`` in package ``NAME`` wins, so a
    package that is found in several folders can still supply a file the first lacks.

    Args:
        uri: A ``package://`` URI.
        dirs: Package folders, e.g. from :func:`package_search_dirs`.

    Raises:
        ValueError: If ``uri`` does not start with ``package://``.
    """
    if not uri.startswith(_PACKAGE_SCHEME):
        raise ValueError(f"'{uri}' is not a package:// URI")
    name, _, rest = uri[len(_PACKAGE_SCHEME):].partition("/")
    if not name:
        return None
    for folder in dirs:
        for root in _package_roots(name, folder):
            candidate = root / rest if rest else root
            if candidate.exists():
                return candidate
    return None


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


@contextlib.contextmanager
def _xacro_using(xacro: Any, dirs: Sequence[Path], path: Path) -> Iterator[None]:
    """Point xacro's ``$(find)`` and ``package://`` includes at ``dirs`` while in the block.

    xacro 2 resolves ``$(find PKG)`` with ROS 2's ``ament_index_python`` (not available
    without ROS) and does not resolve ``package://`` in ``<xacro:include>`` at all. Its
    module functions ``substitution_args._eval_find`` (``$(find)``, and ``find()`` in
    ``$(eval)``) and ``abs_filename_spec`` (include and YAML file names) are replaced for
    the duration of the call and restored afterwards, under a lock.
    """
    from xacro import substitution_args

    original_find = substitution_args._eval_find
    original_eval_find = substitution_args._eval_dict.get("find")
    original_abs = xacro.abs_filename_spec
    searched = ", ".join(map(str, dirs)) or "(none)"

    def find(pkg: str) -> str:
        folder = find_package(pkg, dirs)
        if folder is not None:
            return str(folder)
        try:  # a ROS 2 installation: its ament index
            return str(original_find(pkg))
        except Exception:  # not installed, or not a package there either
            raise ModelError(f"{path}: xacro $(find {pkg}): package '{pkg}' not found; "
                             f"package folders: {searched} (add one to package_dirs "
                             "or ROS_PACKAGE_PATH)") from None

    def abs_filename_spec(spec: str) -> str:
        if spec.startswith(_PACKAGE_SCHEME):
            found = resolve_package_uri(spec, dirs)
            if found is None:
                raise ModelError(f"{path}: xacro file '{spec}' not found; package folders: "
                                 f"{searched}")
            return str(found)
        return original_abs(spec)

    substitution_args._eval_find = find
    substitution_args._eval_dict["find"] = find
    xacro.abs_filename_spec = abs_filename_spec
    try:
        yield
    finally:
        substitution_args._eval_find = original_find
        if original_eval_find is not None:
            substitution_args._eval_dict["find"] = original_eval_find
        xacro.abs_filename_spec = original_abs


def _xacro_error(xacro: Any, path: Path, exc: Exception) -> ModelError:
    """A one-line ModelError for an exception of xacro's expansion of ``path``."""
    inner = exc
    while isinstance(inner, xacro.XacroException) and inner.exc is not None:
        inner = inner.exc
    if isinstance(inner, ModelError):  # from our $(find) / package:// hooks
        return inner
    stack = [f for f in (xacro.filestack or []) if f]
    where = ""
    if stack and Path(stack[-1]).resolve() != path.resolve():
        where = f" (in {stack[-1]})"
    from xacro.substitution_args import ArgException

    if isinstance(inner, ArgException):
        detail = (f"xacro argument '{_one_line(str(inner))}' is not given and has no "
                  f"default (give it as {_one_line(str(inner))}:=VALUE)")
    elif isinstance(inner, OSError) and inner.filename:
        detail = f"xacro include '{inner.filename}' not found: {inner.strerror}"
    elif type(exc).__name__ == "ExpatError":
        detail = f"malformed XML: {_one_line(str(exc))}"
    else:
        detail = f"xacro: {_one_line(str(exc))}"
    return ModelError(f"{path}: {detail}{where}")


def _xacro_warnings(path: Path, printed: str) -> list[str]:
    """The ``warning: ...`` lines xacro printed (with their location lines), one line each."""
    warnings: list[str] = []
    for line in printed.splitlines():
        line = line.strip()
        if not line:
            continue
        if line.startswith("warning:") or not warnings:
            warnings.append(f"{path}: xacro {line}")
        else:  # "when processing file: ..." etc. belongs to the warning above it
            warnings[-1] += f"; {line}"
    return warnings


def _expand_xacro(path: Path, xacro_args: Mapping[str, str], package_dirs: Sequence[Path]
                  ) -> tuple[str, list[str]]:
    try:
        import xacro
    except ImportError:
        raise ModelError(f"{path}: xacro files need the Python package xacro "
                         "(pip install xacro)") from None
    printed = io.StringIO()
    with _XACRO_LOCK, _xacro_using(xacro, package_dirs, path), contextlib.redirect_stderr(printed):
        try:
            doc = xacro.process_file(str(path), mappings=dict(xacro_args))
        except Exception as exc:  # xacro raises many kinds; all become one line
            raise _xacro_error(xacro, path, exc) from None
        finally:
            xacro.substitution_args_context["arg"] = {}  # not reset by xacro after an error
        text = doc.toprettyxml(indent="  ")
    check_description_size(path, len(text.encode("utf-8")))
    notes = _xacro_warnings(path, printed.getvalue())
    declared = _declared_args(path, package_dirs)
    unknown = [name for name in xacro_args if name not in declared]
    if unknown:
        known = ", ".join(sorted(declared)) or "none"
        notes.append(f"{path}: xacro argument{'s' if len(unknown) > 1 else ''} "
                     f"{', '.join(repr(n) for n in unknown)} not declared by an <xacro:arg> "
                     f"of the file or its includes (declared: {known}): ignored by xacro")
    return text, notes


_ARG = re.compile(r"<xacro:arg\s[^>]*?name\s*=\s*[\"']([^\"']+)[\"']")
_INCLUDE = re.compile(r"<xacro:include\s[^>]*?filename\s*=\s*[\"']([^\"']+)[\"']")
_FIND = re.compile(r"\$\(find\s+([^)\s]+)\)")


def _declared_args(path: Path, package_dirs: Sequence[Path]) -> set[str]:
    """Names of the ``<xacro:arg>`` of a xacro file and the includes that can be found."""
    declared: set[str] = set()
    todo, seen = [path], set()
    while todo:
        file = todo.pop()
        if file in seen or not file.is_file():
            continue
        seen.add(file)
        text = file.read_text(encoding="utf-8", errors="replace")
        declared.update(_ARG.findall(text))
        for name in _INCLUDE.findall(text):
            name = _FIND.sub(lambda m: str(find_package(m.group(1), package_dirs) or ""), name)
            if name.startswith("package://"):
                found = resolve_package_uri(name, package_dirs)
                if found is not None:
                    todo.append(found)
            elif "$(" not in name:
                todo.append((file.parent / name).resolve())
    return declared


def expand_description(path: Path, xacro_args: Mapping[str, str] | None,
                       package_dirs: Sequence[Path]) -> tuple[str, list[str]]:
    """The URDF XML text of a robot description file, and warnings.

    Args:
        path: A ``.urdf`` file (its text is returned as it is) or a ``.xacro`` /
            ``.urdf.xacro`` file (expanded with xacro).
        xacro_args: xacro arguments by name (``<xacro:arg>``, ``$(arg name)``), or
            ``None``; only for xacro files.
        package_dirs: Package folders for ``$(find PKG)`` and ``package://`` includes
            (e.g. from :func:`package_search_dirs`).

    Returns:
        The URDF XML text and the warnings xacro printed (one line each).

    Raises:
        ModelError: If the file is missing, ``xacro_args`` are given for a plain URDF,
            xacro is not installed, or the expansion fails (an argument without value,
            an undefined property or macro, an include or package that is not found,
            malformed XML); the one-line message names the file.
    """
    path = Path(path)
    if not path.is_file():
        raise ModelError(f"{path}: robot description file not found")
    if not is_xacro(path):
        if xacro_args:
            raise ModelError(f"{path}: xacro arguments given ("
                             f"{', '.join(f'{k}:={v}' for k, v in xacro_args.items())}) but "
                             f"{path.name} is not a .xacro file")
        try:
            check_description_size(path, path.stat().st_size)
            return path.read_text(encoding="utf-8"), []
        except (OSError, UnicodeDecodeError) as exc:
            raise ModelError(f"{path}: cannot read it: {_one_line(str(exc))}") from None
    return _expand_xacro(path, xacro_args or {}, package_dirs)
