"""Row-wise kernels: many small vectors or matrices (one per run or per sample) at once.

Each gives every row the bits it gets computed alone (the same IEEE operations, one LAPACK
call per matrix), so that a run's result does not depend on the runs it is advanced with.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from .lie import compose

try:  # what numpy.linalg.solve calls, without its checks and conversions
    from numpy._core._ufunc_config import _extobj_contextvar
    from numpy.linalg import _umath_linalg
    from numpy.linalg._linalg import (
        _raise_linalgerror_singular,
        _raise_linalgerror_svd_nonconvergence,
    )
except ImportError:  # pragma: no cover - another numpy layout: the public calls
    _umath_linalg = None
else:  # the floating-point error states numpy.linalg sets around its gufuncs, made once
    # (entering np.errstate costs as much as solving a 10 x 10 system)
    _STATES = {}
    for _name, _call in (("solve", _raise_linalgerror_singular),
                         ("svd", _raise_linalgerror_svd_nonconvergence)):
        with np.errstate(call=_call, invalid="call", over="ignore", divide="ignore",
                         under="ignore"):
            _STATES[_name] = _extobj_contextvar.get()


_F64 = np.dtype(np.float64)


def singular_values(a: np.ndarray) -> np.ndarray:
    """``np.linalg.svd(a, compute_uv=False)`` of a float64 stack: the same bits (its gufunc)."""
    if _umath_linalg is None:  # pragma: no cover
        return np.linalg.svd(a, compute_uv=False)
    token = _extobj_contextvar.set(_STATES["svd"])
    try:  # (float64 in: its d->d loop, found without a signature)
        return _umath_linalg.svd(a)
    finally:
        _extobj_contextvar.reset(token)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (..., 3) arrays (``np.cross`` without its overhead).

    A few vectors go through Python floats: the same IEEE operations, so the bits do not
    depend on how many rows are computed together.
    """
    if a.shape != b.shape:
        a, b = np.broadcast_arrays(a, b)
    if a.size <= 48:  # a few vectors: Python floats, the same IEEE operations, no overhead
        rows = [(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)
                for (a0, a1, a2), (b0, b1, b2) in zip(a.reshape(-1, 3).tolist(),
                                                      b.reshape(-1, 3).tolist())]
        return np.array(rows, dtype=float).reshape(a.shape)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(a.shape)
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def integrate_rows(model: pin.Model, q: np.ndarray, xi: np.ndarray) -> np.ndarray:
    """``pin.integrate`` row by row (for the few rows of a batch, cheaper than numpy)."""
    if len(q) == 1:  # (a single run: its one row, without the copy)
        return pin.integrate(model, q[0], xi[0])[None]
    out = np.empty_like(q)
    for k in range(len(q)):
        out[k] = pin.integrate(model, q[k], xi[k])
    return out


def compose_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """:func:`spacerobot.integrate.lie.compose` row by row."""
    out = np.empty_like(a)
    for k in range(len(a)):
        out[k] = compose(a[k], b[k])
    return out


def solve_rows(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """``a[k] x[k] = b[k]`` for every row (K, n, n) x (K, n[, r]).

    Returns ``x`` and the rows that could not be solved (not finite, or singular), whose
    ``x`` is NaN; ``None`` instead of the rows when every row was solved (the common case,
    checked with one sum). The other rows get the bits a batch without the bad ones gives
    (numpy solves each matrix on its own), so a failing run does not disturb the others.
    """
    vec = b.ndim == a.ndim - 1
    if _umath_linalg is not None and a.dtype == _F64 and b.dtype == _F64:
        token = _extobj_contextvar.set(_STATES["solve"])
        try:  # the gufunc of numpy.linalg.solve (solve1: one right-hand side per matrix;
            # float64 in: its dd->d loop, found without a signature)
            x = (_umath_linalg.solve1 if vec else _umath_linalg.solve)(a, b)
        except np.linalg.LinAlgError:  # one is singular: the rows one by one below
            pass
        else:  # a NaN row gives NaN (quietly): every entry finite, or the checks below
            total = sum(x.ravel().tolist()) if x.size <= 256 else np.add.reduce(x, None)
            if math.isfinite(total):  # (a sum may overflow: then the checks)
                return x, None
        finally:
            _extobj_contextvar.reset(token)
    bb = b[..., None] if vec else b
    bad = ~(np.isfinite(a).all(axis=(1, 2)) & np.isfinite(bb).all(axis=(1, 2)))
    if bad.any():
        a = np.where(bad[:, None, None], np.eye(a.shape[1]), a)
        bb = np.where(bad[:, None, None], 0.0, bb)
    try:
        x = np.linalg.solve(a, bb)
    except np.linalg.LinAlgError:  # one is singular: find it, matrix by matrix
        x = np.full(bb.shape, np.nan)
        for k in range(len(a)):
            try:
                x[k] = np.linalg.solve(a[k], bb[k])
            except np.linalg.LinAlgError:
                bad[k] = True
    x[bad] = np.nan
    return (x[..., 0] if vec else x), bad
