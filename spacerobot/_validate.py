"""Input checks shared by the modules that take vectors and TOML files from users."""

from __future__ import annotations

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


def read_toml(path: Path, error: type[SpaceRobotError]) -> dict[str, Any]:
    """The table of a TOML file; ``error`` (one line, naming the file) if it is not one."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: invalid TOML: {exc}") from exc
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not a text file ({exc.reason})") from exc


def vector3(value: Sequence[float] | np.ndarray, what: str) -> np.ndarray:
    """``value`` as a new float array of 3 finite numbers.

    Raises:
        ScenarioError: On another shape or a non-finite value (``what`` names the input).
    """
    arr = np.array(value, dtype=float)  # a copy: never a view of the caller's (or pin's) data
    if arr.shape != (3,):
        raise ScenarioError(f"{what}: expected 3 numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ScenarioError(f"{what}: non-finite value {arr.tolist()}")
    return arr
