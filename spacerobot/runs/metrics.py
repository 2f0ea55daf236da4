"""Batch metrics: the columns a run contributes to a study's summary, one registry.

A metric is one function of a :class:`~spacerobot.runs.results.Result` plus one
:func:`register_metric` call; the batch records, the summary table and ``batch-plot``'s
axis labels find it there. A metric returns a number (one column, its name) or a table of
numbers (columns ``NAME.KEY``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

MetricValue = float | dict[str, float]


@dataclass(frozen=True)
class Metric:
    """A registered batch metric.

    Attributes:
        name: Column name, or the prefix of its columns (``NAME.KEY``).
        compute: ``compute(result)`` -> a number or ``{KEY: number}``.
        unit: Unit of its values (``"mm"``, ``"N·m"``; ``""`` for a ratio).
        label: What it is, for axis labels (default: the name).
        units: Units of some of its columns by ``KEY``, where they differ from ``unit``.
    """

    name: str
    compute: Callable[[Any], MetricValue]
    unit: str = ""
    label: str = ""
    units: Mapping[str, str] = field(default_factory=dict, hash=False)

    def axis_label(self, column: str) -> str:
        """``label KEY [unit]`` of one of its columns."""
        key = column[len(self.name) + 1:] if column != self.name else ""
        text = " ".join(part for part in (self.label or self.name, key) if part)
        unit = self.units.get(key, self.unit)
        return f"{text} [{unit}]" if unit else text


#: The metrics by name, in the order of the summary's columns.
METRICS: dict[str, Metric] = {}


def register_metric(name: str, compute: Callable[[Any], MetricValue], unit: str = "",
                    label: str = "", units: Mapping[str, str] | None = None) -> Metric:
    """Register (or replace) a batch metric; returns it.

    Args:
        name: Its column, or the prefix of its columns (``NAME.KEY``).
        compute: ``compute(result)`` -> a number or ``{KEY: number}``.
        unit: Unit of its values, for axis labels.
        label: What it is, for axis labels.
        units: Units of some columns by ``KEY`` where they differ from ``unit``.

    Raises:
        ValueError: If ``name`` is empty or holds a comma or a newline (a CSV column).
    """
    if not name or any(c in name for c in ",\n\r\""):
        raise ValueError(f"metric name {name!r}: give a non-empty name without commas, "
                         "quotes or line breaks")
    metric = Metric(name, compute, unit, label, dict(units or {}))
    METRICS[name] = metric
    return metric


class _Summarised:
    """A result whose :meth:`summary` is computed once (for all the metrics of a run)."""

    def __init__(self, result: Any) -> None:
        self._result, self._summary = result, None

    def summary(self) -> dict[str, Any]:
        if self._summary is None:
            self._summary = self._result.summary()
        return self._summary

    def __getattr__(self, name: str) -> Any:
        return getattr(self._result, name)


def result_metrics(result: Any) -> dict[str, float]:
    """Every registered metric of one result, by column name."""
    out: dict[str, float] = {}
    result = _Summarised(result)
    for metric in METRICS.values():
        value = metric.compute(result)
        if isinstance(value, dict):
            out.update({f"{metric.name}.{key}": float(v) for key, v in value.items()})
        elif value is not None:
            out[metric.name] = float(value)
    return out


def metric_of(column: str) -> Metric | None:
    """The metric a summary column comes from (``None`` for a study key or another column)."""
    best = None
    for name, metric in METRICS.items():
        if (column == name or column.startswith(name + ".")) and (
                best is None or len(name) > len(best.name)):
            best = metric
    return best


# -- the built-in metrics ---------------------------------------------------------------------
def _ee_error(result: Any) -> dict[str, float]:
    out: dict[str, float] = {}
    for frame, axes in result.summary()["ee_error_mm"].items():
        if axes:
            out[frame] = max(axes.values())
        for axis, value in axes.items():
            out[f"{frame}.{axis}"] = value
    return out


def _final_base(result: Any) -> dict[str, float]:
    summary = result.summary()
    out = dict(zip(("x", "y", "z"), map(float, summary["final_base_position"])))
    out.update(zip(("roll", "pitch", "yaw"), map(float, summary["final_base_rpy"])))
    return out


register_metric("ee_err_mm", _ee_error, "mm", "largest replayed end-effector error")
register_metric("ee_rot_err_rad",
                lambda r: dict(r.summary()["ee_orientation_error_rad"]), "rad",
                "largest replayed orientation error")
register_metric("tau_peak", lambda r: {
    str(name): float(value) for name, value in zip(r.arrays["joint_names"],
                                                   np.abs(r.arrays["tau"]).max(axis=0))},
    "N·m or N", "peak |τ|")
register_metric("final_base", _final_base, "m or rad", "final satellite pose (replay)",
                {**dict.fromkeys(("x", "y", "z"), "m"),
                 **dict.fromkeys(("roll", "pitch", "yaw"), "rad")})
register_metric("base_residual_force_max", lambda r: r.summary()["max_base_residual_force"],
                "N", "largest base residual force")
register_metric("base_residual_moment_max", lambda r: r.summary()["max_base_residual_moment"],
                "N·m", "largest base residual moment")


def _accuracy(result: Any) -> dict[str, float]:
    acc = result.summary().get("accuracy") or {}
    return {key: acc[key] for key in ("plan_deviation", "replay_error")
            if acc.get(key) is not None}


def _accuracy_ratio(result: Any) -> float | None:
    acc = result.summary().get("accuracy") or {}
    # (a replay on another plant: its error is a tracking error, not held to the tolerance)
    figures = [v for key, v in _accuracy(result).items()
               if key != "replay_error" or acc.get("replay_checked") is not False]
    return max(figures) / acc["tolerance"] if acc.get("tolerance") and figures else None


register_metric("accuracy", _accuracy, "m", "achieved accuracy")
register_metric("accuracy_ratio", _accuracy_ratio, "", "achieved error / tolerance (≤ 1: met)")
register_metric("condition_max",
                lambda r: (r.summary().get("diagnostics") or {}).get("condition_max"), "",
                "largest condition number of the generalized Jacobian")
register_metric("steps", lambda r: {
    key: float(value) for key, value in (r.summary().get("diagnostics") or {}).items()
    if key.endswith(("_steps", "_rejected"))}, "", "internal steps")


def _executable(result: Any) -> float | None:
    info = result.meta.get("executability")
    return None if info is None else float(bool(info["executable"]))


def _feedback_peak(result: Any) -> float | None:
    fb = result.arrays.get("tau_feedback")
    return float(np.abs(fb).max()) if fb is not None and len(fb) else None


def _feedback_rms(result: Any) -> float | None:
    fb = result.arrays.get("tau_feedback")
    return float(np.sqrt(np.mean(fb * fb))) if fb is not None and len(fb) else None


register_metric("executable", _executable, "",
                "plan within the effort and velocity limits (1: yes)")
register_metric("limit_ratio",
                lambda r: (r.meta.get("executability") or {}).get("worst_ratio"), "",
                "largest |τ| / effort or |θ̇| / velocity limit of the plan")
register_metric("tau_feedback_peak", _feedback_peak, "N·m or N", "peak |feedback torque|")
register_metric("tau_feedback_rms", _feedback_rms, "N·m or N", "rms feedback torque")


def saturation_share(result: Any) -> float | None:
    """The share of the replay's samples at which some joint's applied torque is at its limit.

    Only for a replay that saturates (``[replay.controller] saturate = true``; its
    ``meta["saturation"]`` holds the effort limits [N·m or N], ``None`` for a joint without
    one). Otherwise ``None``, an empty cell (as ``tau_feedback_peak`` without a
    controller), not NaN or 0: the torques are not held to the limits then (they may pass
    them: see ``executable``), so "at the limit" is not defined.
    """
    info = result.meta.get("saturation")
    applied = result.arrays.get("tau_applied")
    if info is None or applied is None or not len(applied):
        return None
    limit = np.array([np.inf if x is None else x for x in info["effort"]], dtype=float)
    return float(np.mean(np.any(np.abs(applied) >= limit, axis=1)))


register_metric("saturation_share", saturation_share, "",
                "share of the replay's samples with a joint torque at its limit")
