"""Input checks shared by the modules that take vectors from users."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .errors import ScenarioError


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
