"""Input checks shared by the modules that take vectors and TOML files from users."""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ScenarioError, SpaceRobotError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


#: A number as URDF parsers and spacerobot's CSV reader read it: Python's ``float()`` also
#: takes ``"1_0"`` (= 10), other scripts' digits and ``"infinity"`` in any case.
NUMBER_TEXT = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)\Z",
                         re.ASCII | re.IGNORECASE)

#: Deepest nesting of arrays and tables a scenario or study file may have (a scenario
#: needs 7: ``tasks[0].trajectory.waypoints[0].position``); deeper input is refused before
#: it reaches a recursive parser or validator.
MAX_NESTING = 64
#: What opens or closes a nesting level of TOML text, starts a string or a comment.
_TOML_TOKEN = re.compile(r"""\"\"\"|'''|["'#\[\]{}\n]""")
#: The rest of each kind of string, up to its closing quotes.
_TOML_STRING_END = {
    '"""': re.compile(r'(?:[^"\\]|\\.|"(?!""))*"""', re.S),
    "'''": re.compile(r"(?:[^']|'(?!''))*'''", re.S),
    '"': re.compile(r'(?:[^"\\\n]|\\.)*"'),
    "'": re.compile(r"[^'\n]*'"),
}
_DEEP = ("arrays and tables nested deeper than {limit} levels (spacerobot's files need at "
         "most 10)")


def toml_nesting_line(text: str, limit: int = MAX_NESTING) -> int | None:
    """The line where the brackets of TOML ``text`` nest deeper than ``limit``, or ``None``.

    Counts ``[`` and ``{`` outside strings and comments, in one linear scan.
    """
    depth, line, pos = 0, 1, 0
    while True:
        match = _TOML_TOKEN.search(text, pos)
        if match is None:
            return None
        token, pos = match.group(), match.end()
        if token == "\n":
            line += 1
        elif token in "[{":
            depth += 1
            if depth > limit:
                return line
        elif token in "]}":
            depth = max(depth - 1, 0)
        elif token == "#":
            end = text.find("\n", pos)
            pos = len(text) if end < 0 else end
        else:  # a string: skip to its end (an unterminated one is the parser's to report)
            end = _TOML_STRING_END[token].match(text, pos)
            if end is None:
                return None
            line += text.count("\n", pos, end.end())
            pos = end.end()


def check_nesting(data: Any, source: str, error: type[SpaceRobotError],
                  limit: int = MAX_NESTING) -> None:
    """Refuse tables and lists nested deeper than ``limit`` (an iterative walk: cycles too).

    Raises:
        error: ``SOURCE: KEY: nested deeper than ...``, naming the top-level key.
    """
    stack: list[tuple[Any, int, str]] = [(data, 0, "")]
    while stack:
        node, depth, top = stack.pop()
        if isinstance(node, dict):
            children = [(v, str(k) if depth == 0 else top) for k, v in node.items()]
        elif isinstance(node, (list, tuple)):
            children = [(v, top) for v in node]
        else:
            continue
        if depth >= limit:
            raise error(f"{source}: {top or '(top level)'}: {_DEEP.format(limit=limit)}")
        stack.extend((v, depth + 1, key) for v, key in children)


def read_toml(path: Path, error: type[SpaceRobotError]) -> dict[str, Any]:
    """The table of a TOML file; ``error`` (one line, naming the file) if it is not one.

    Arrays and tables nested deeper than :data:`MAX_NESTING` are refused, before parsing
    where brackets nest (the parser recurses), after it where dotted keys do.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not a text file ({exc.reason})") from exc
    line = toml_nesting_line(text)
    if line is not None:
        raise error(f"{path}: line {line}: {_DEEP.format(limit=MAX_NESTING)}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: invalid TOML: {exc}") from exc
    check_nesting(data, str(path), error)
    return data


def vector3(value: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    """``value`` as a new float array of 3 finite numbers.

    Raises:
        ScenarioError: On another shape or a non-finite value (``what`` names the input).
    """
    if type(value) in (list, tuple) and len(value) == 3 and all(
            type(x) is float and math.isfinite(x) for x in value):
        return np.array(value, dtype=float)  # (the common case, without numpy's checks)
    arr = as_floats(value, what, "3 numbers")  # a copy: never a view of the caller's data
    if arr.shape != (3,):
        raise ScenarioError(f"{what}: expected 3 numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ScenarioError(f"{what}: non-finite value {arr.tolist()}")
    return arr


def as_floats(value: Any, what: str, expected: str) -> np.ndarray:
    """``value`` as a new float array.

    Raises:
        ScenarioError: ``WHAT: expected EXPECTED, got VALUE`` if it holds something else
            than numbers (strings, None, objects).
    """
    if isinstance(value, (str, bytes)) or (
            isinstance(value, Sequence) and any(isinstance(v, (str, bytes)) for v in value)):
        raise ScenarioError(f"{what}: expected {expected}, got {value!r}")
    try:
        return np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ScenarioError(f"{what}: expected {expected}, got {value!r}") from None


def real_number(value: Any, what: str) -> float:
    """``value`` as a float: an int or float, not a bool or a string.

    Raises:
        ScenarioError: Otherwise (``what`` names the input).
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ScenarioError(f"{what}: expected a number, got {value!r}")
    return float(value)


#: How far from orthonormal a rotation matrix may be (rounding of its written digits).
ROTATION_ATOL = 1e-6


def rotation_matrix(value: Any, what: str) -> np.ndarray:
    """``value`` as a 3x3 rotation matrix (orthonormal within :data:`ROTATION_ATOL`, det +1).

    Raises:
        ScenarioError: On another shape, a non-finite entry, or a matrix that is no rotation.
    """
    rot = as_floats(value, what, "a 3x3 rotation matrix")
    if rot.shape != (3, 3):
        raise ScenarioError(f"{what}: expected a 3x3 rotation matrix, got shape {rot.shape}")
    if not np.isfinite(rot).all():
        raise ScenarioError(f"{what}: non-finite entry in {rot.tolist()}")
    error = float(np.abs(rot.T @ rot - np.eye(3)).max())
    if error > ROTATION_ATOL or np.linalg.det(rot) < 0:
        what_is = "a reflection" if error <= ROTATION_ATOL else f"R^T R - I up to {error:.3g}"
        raise ScenarioError(f"{what}: not a rotation matrix ({what_is}); give an "
                            f"orthonormal matrix with determinant +1 (within {ROTATION_ATOL:g})")
    return rot
