"""Whether a plan is executable: its torques and joint rates against the actuator limits.

:func:`executability` checks the planned torques ``tau`` and joint rates on the output grid
and at the plan's nodes and its knots inside the steps (where the torques were computed) against the
joints' effort and velocity limits (:func:`spacerobot.physics.limits.joint_limits`: given
in ``[limits]``, else the URDF's) before any replay; the result goes to
``meta["executability"]``, the summary and the batch metrics ``executable`` and
``limit_ratio``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..physics.limits import KINDS, JointLimits


def executability(limits: JointLimits, joint_names: tuple[str, ...] | list[str],
                  t: np.ndarray, tau: np.ndarray, rates: np.ndarray,
                  nodes: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                  ) -> dict[str, Any]:
    """The plan's violations of the limits: ``meta["executability"]``.

    The output samples and, when given, the plan's nodes (its internal steps, where the
    torques were computed: a peak narrower than ``dt`` falls between samples) are checked
    together, in time order.

    Args:
        limits: The joints' limits.
        joint_names: Names of the joints (nj,).
        t: Times (N,) [s].
        tau: Planned joint torques (N, nj) [N·m or N].
        rates: Planned joint rates (N, nj) [rad/s or m/s].
        nodes: The plan's nodes: times (M,) [s], joint torques (M, nj) [N·m or N] and
            joint rates (M, nj) [rad/s or m/s] there, or ``None`` (the samples only).

    Returns:
        ``{"executable": bool, "violations": [{"joint", "kind", "time" (the first
        sample or node over the limit) [s], "value" (the value there), "limit", "at"
        ("sample" or "node": a node between samples)}], "worst_ratio" (the largest
        |value| / limit over the run and the limited joints; ``None`` without any limit),
        "source" (per kind: given or urdf), "unlimited" (per kind: the joints without a
        limit)}``.
    """
    at_node = np.zeros(len(t), dtype=bool)
    if nodes is not None and len(nodes[0]):
        node_t, node_tau, node_rates = nodes
        order = np.argsort(np.concatenate([t, node_t]), kind="stable")  # a sample first
        t = np.concatenate([t, node_t])[order]
        tau = np.concatenate([tau, node_tau])[order]
        rates = np.concatenate([rates, node_rates])[order]
        at_node = np.concatenate([at_node, np.ones(len(node_t), dtype=bool)])[order]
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
                                   "value": float(values[k, j]), "limit": float(bound[j]),
                                   "at": "node" if at_node[k] else "sample"})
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
        where = " (between samples)" if v.get("at") == "node" else ""
        lines.append(f"  {v['kind']} limit of {v['joint']} passed first at t = {v['time']:.4g} s"
                     f"{where}: {v['value']:.4g} vs limit {v['limit']:.4g}")
    return lines
