"""Whether a plan is executable: its torques and joint rates against the actuator limits.

:func:`executability` checks the planned torques ``tau`` and joint rates on the output grid
against the joints' effort and velocity limits (:func:`spacerobot.physics.limits.joint_limits`:
given in ``[limits]``, else the URDF's) before any replay; the result goes to
``meta["executability"]``, the summary and the batch metrics ``executable`` and
``limit_ratio``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..physics.limits import KINDS, JointLimits


def executability(limits: JointLimits, joint_names: tuple[str, ...] | list[str],
                  t: np.ndarray, tau: np.ndarray, rates: np.ndarray) -> dict[str, Any]:
    """The plan's violations of the limits: ``meta["executability"]``.

    Args:
        limits: The joints' limits.
        joint_names: Names of the joints (nj,).
        t: Times (N,) [s].
        tau: Planned joint torques (N, nj) [N·m or N].
        rates: Planned joint rates (N, nj) [rad/s or m/s].

    Returns:
        ``{"executable": bool, "violations": [{"joint", "kind", "time" (the first
        sample over the limit) [s], "value" (the value there), "limit"}], "worst_ratio"
        (the largest |value| / limit over the run and the limited joints; ``None``
        without any limit), "source" (per kind: given or urdf), "unlimited" (per kind:
        the joints without a limit)}``.
    """
    violations: list[dict[str, Any]] = []
    worst: float | None = None
    for kind, values in (("effort", tau), ("velocity", rates)):
        bound = getattr(limits, kind)
        for j, name in enumerate(joint_names):
            if not math.isfinite(bound[j]) or len(values) == 0:
                continue
            size = np.abs(values[:, j])
            ratio = float(size.max()) / float(bound[j])
            worst = ratio if worst is None else max(worst, ratio)
            over = np.flatnonzero(size > bound[j])
            if len(over):
                k = int(over[0])
                violations.append({"joint": str(name), "kind": kind, "time": float(t[k]),
                                   "value": float(values[k, j]), "limit": float(bound[j])})
    return {"executable": not violations, "violations": violations, "worst_ratio": worst,
            "source": dict(limits.source),
            "unlimited": {kind: list(limits.unlimited[kind]) for kind in KINDS}}


def executability_lines(info: dict[str, Any]) -> list[str]:
    """Lines of text on ``meta["executability"]`` for the summary.

    A note on the joints without a limit (once), then one line per violation.
    """
    lines = []
    for kind in KINDS:
        names = info.get("unlimited", {}).get(kind) or []
        if names:
            lines.append(f"note: no {kind} limit (none in the URDF) for {', '.join(names)}")
    for v in info.get("violations", []):
        lines.append(f"  {v['kind']} limit of {v['joint']} passed first at t = {v['time']:.4g} s: "
                     f"{v['value']:.4g} vs limit {v['limit']:.4g}")
    return lines
