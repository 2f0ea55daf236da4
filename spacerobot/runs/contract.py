"""The result-file contract, checked: what a reader of ``result.npz`` may rely on.

:func:`check_contract` checks the arrays and ``meta`` of a result file (as
:meth:`spacerobot.runs.results.Result.load` reads them) before anything uses them: shapes
(``t`` (N,), ``q`` and ``q_simulated`` (N, nq), ``v`` and ``a`` (N, nv) with nv = 6 + nj,
``tau`` (N, nj), ``ee_desired``/``ee_planned``/``ee_simulated`` (N, k, 3), ``momentum`` and
``base_residual`` (N, 6)), dtypes (numbers, strings), values (finite, ``t`` strictly
increasing, unit base quaternions) and the parts of ``meta`` that readers use. The first
problem is one line naming the file and the key.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ResultError

#: ``expressed_in`` of a load (:data:`spacerobot.motion.loads.EXPRESSED_IN`, which imports
#: Pinocchio: a test keeps the two equal).
EXPRESSED_IN = ("world", "body")

#: How far from 1 the norm of a stored base quaternion may be (files written by spacerobot:
#: rounding, ~1e-16).
QUATERNION_ATOL = 1e-6


def check_contract(arrays: dict[str, np.ndarray], meta: dict[str, Any], where: str) -> None:
    """Check result arrays against the result-file contract; raise on the first problem.

    Shapes (``t`` (N,), ``q`` and ``q_simulated`` (N, nq), ``v``, ``a`` (N, nv) with
    ``nv = 6 + nj``, ``tau`` (N, nj), ``ee_*`` (N, k, 3), ``momentum`` and
    ``base_residual`` (N, 6), names 1-D strings), dtypes (numbers, strings), values (finite,
    ``t`` strictly increasing, unit base quaternions) and ``meta`` (``scenario`` a table,
    its ``loads`` a list of tables with a ``frame``), and the optional keys spacerobot adds.

    Raises:
        ResultError: ``WHERE: key 'K': what is wrong`` (one line).
    """
    def fail(key: str, message: str) -> ResultError:
        return ResultError(f"{where}: key '{key}': {message}")

    def array(key: str, kind: str, ndim: int) -> np.ndarray:
        value = arrays[key]
        if not isinstance(value, np.ndarray):
            raise fail(key, f"expected an array, got {type(value).__name__}")
        if kind == "number" and (value.dtype.kind not in "fiu"):
            raise fail(key, f"expected numbers, got dtype {value.dtype}")
        if kind == "string" and value.dtype.kind != "U":
            raise fail(key, f"expected strings, got dtype {value.dtype}")
        if kind == "bool" and value.dtype.kind != "b":
            raise fail(key, f"expected booleans, got dtype {value.dtype}")
        if value.ndim != ndim:
            raise fail(key, f"expected {ndim} dimension{'s' if ndim != 1 else ''}, got shape "
                            f"{value.shape}")
        return value

    def shaped(key: str, shape: tuple[int, ...], names: str, finite: bool = True,
               kind: str = "number") -> np.ndarray:
        value = array(key, kind, len(shape))
        if value.shape != shape:
            raise fail(key, f"expected shape ({names}) = {shape}, got {value.shape}")
        if finite and kind == "number" and not np.isfinite(value).all():
            bad = np.argwhere(~np.isfinite(value))
            raise fail(key, f"non-finite value at index {tuple(int(i) for i in bad[0])} "
                            f"({bad.shape[0]} of {value.size})")
        return value

    t = array("t", "number", 1)
    n = t.shape[0]
    if n < 2:
        raise fail("t", f"expected at least 2 samples, got {n}")
    shaped("t", (n,), "N")
    steps = np.diff(t)
    if not (steps > 0).all():
        k = int(np.flatnonzero(~(steps > 0))[0])
        raise fail("t", f"not strictly increasing: t[{k + 1}] = {t[k + 1]:.6g} s is not "
                        f"after t[{k}] = {t[k]:.6g} s")
    joints = array("joint_names", "string", 1)
    ee = array("ee_names", "string", 1)
    nj, k = joints.shape[0], ee.shape[0]
    if k < 1:
        raise fail("ee_names", "no end-effector")
    for key, names in (("joint_names", joints), ("ee_names", ee)):
        seen: set[str] = set()
        for name in names.tolist():
            if name in seen:
                raise fail(key, f"'{name}' is listed twice")
            seen.add(name)
    nv = 6 + nj
    q = array("q", "number", 2)
    nq = q.shape[1]
    if not nv + 1 <= nq <= nv + 1 + nj:
        raise fail("q", f"{nq} columns: expected nq = 7 + nj .. 7 + 2 nj with nj = {nj} "
                        "joints (joint_names)")
    for key in ("q", "q_simulated"):
        value = shaped(key, (n, nq), "N, nq")
        norm = np.linalg.norm(value[:, 3:7], axis=1)
        if not (np.abs(norm - 1.0) <= QUATERNION_ATOL).all():
            i = int(np.flatnonzero(~(np.abs(norm - 1.0) <= QUATERNION_ATOL))[0])
            raise fail(key, f"row {i}: base quaternion (columns 3..6) of norm {norm[i]:.6g}, "
                            "expected 1")
    for key in ("v", "a"):
        shaped(key, (n, nv), "N, nv")
    shaped("tau", (n, nj), "N, nj")
    for key in ("ee_desired", "ee_planned", "ee_simulated"):
        shaped(key, (n, k, 3), "N, k, 3")
    for key in ("momentum", "base_residual"):
        shaped(key, (n, 6), "N, 6")
    optional = {"v_simulated": ((n, nv), "N, nv", True, "number"),
                "momentum_simulated": ((n, 6), "N, 6", True, "number"),
                "wrench": ((n, 6), "N, 6", True, "number"),
                "task_axes": ((k, 6), "k, 6", True, "bool"),
                "ee_orientation_error": ((n, k), "N, k", False, "number"),
                "joint_units": ((nj,), "nj", True, "string"),
                "condition": ((n,), "N", False, "number")}  # (inf where singular)
    for key, (shape, names, finite, kind) in optional.items():
        if key in arrays:
            shaped(key, shape, names, finite, kind)
    _check_meta(meta, where)


def _check_meta(meta: dict[str, Any], where: str) -> None:
    """The parts of ``meta`` that readers use: ``momentum``, ``robot``, ``scenario.loads``."""
    def fail(key: str, message: str) -> ResultError:
        return ResultError(f"{where}: meta.{key}: {message}")

    for key in ("momentum", "robot"):
        if key in meta and not isinstance(meta[key], str):
            raise fail(key, f"expected a string, got {meta[key]!r}")
    scenario = meta.get("scenario")
    if scenario is None:
        return
    if not isinstance(scenario, dict):
        raise fail("scenario", f"expected a table, got {_short(scenario)}")
    loads = scenario.get("loads", [])
    if not isinstance(loads, list):
        raise fail("scenario.loads", f"expected a list of tables, got {_short(loads)}")
    for i, load in enumerate(loads):
        at = f"scenario.loads[{i}]"
        if not isinstance(load, dict):
            raise fail(at, f"expected a table, got {_short(load)}")
        if not isinstance(load.get("frame"), str):
            raise fail(f"{at}.frame", "missing or not a string")
        if "name" in load and not isinstance(load["name"], str):
            raise fail(f"{at}.name", f"expected a string, got {_short(load['name'])}")
        if load.get("expressed_in", "world") not in EXPRESSED_IN:
            raise fail(f"{at}.expressed_in", f"expected one of {', '.join(EXPRESSED_IN)}, got "
                                             f"{_short(load['expressed_in'])}")
        point = load.get("point", [0.0, 0.0, 0.0])
        if point != "com" and not _numbers(point, 3):
            raise fail(f"{at}.point", f"expected 3 numbers or 'com', got {_short(point)}")
        for key in ("force", "moment"):
            value = load.get(key, [0.0, 0.0, 0.0])
            if not (isinstance(value, (str, dict)) or _numbers(value, 3)):
                raise fail(f"{at}.{key}", "expected 3 numbers, a profile table or a function's "
                                          f"name, got {_short(value)}")
    robot_options = scenario.get("robot_options", {})
    if not isinstance(robot_options, dict):
        raise fail("scenario.robot_options", f"expected a table, got {_short(robot_options)}")


def _numbers(value: Any, count: int) -> bool:
    """Whether ``value`` is a list of ``count`` finite numbers (not booleans)."""
    return (isinstance(value, list) and len(value) == count
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x)
                    for x in value))


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
