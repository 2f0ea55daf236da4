"""Secondary objective for redundant arms: stay near a posture, in the task's null space.

When the tasks have fewer rows than the robot has joints, the generalized Jacobian
``J* = J_m − J_b A_b⁻¹ A_m`` (joint columns, base eliminated through the momentum rows)
has a null space, and the planner picks

    θ̇ = J*⁺_λ (ẋ − J_b A_b⁻¹ h)  +  (I − V Vᵀ) z,        z = k (θ_rest − θ)

with ``J*⁺_λ`` the (damped near singular values) least-squares inverse and ``V`` the right
singular vectors of the nonzero singular values of ``J*``, so that ``I − V Vᵀ`` projects
exactly onto the null space: ``J* (I − V Vᵀ) = 0``. The tracked task rows and the momentum
rows are untouched by ``z``; the base velocity follows as ``v_b = A_b⁻¹ (h − A_m θ̇)``.
Without an objective (the default) ``z = 0``: the minimum-norm joint rates.

``z`` is the gradient step of ``½ k ‖θ − θ_rest‖²``: joints drift back toward ``θ_rest``
with the time constant ``1/k`` as far as the tasks allow.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ScenarioError


@dataclass
class Posture:
    """Null-space objective: pull the joints toward a rest posture.

    Attributes:
        gain: ``k`` [1/s] (> 0). Keep ``k · dt`` well below 1 (RK4 stability bound ≈ 2.8).
        joints: Rest posture ``θ_rest``, one value per joint in model order [rad] or [m];
            ``None`` takes the plan's initial joints.
    """

    gain: float
    joints: Sequence[float] | None = None

    def __post_init__(self) -> None:
        gain = self.gain
        if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not (
                np.isfinite(gain) and gain > 0):
            raise ScenarioError(f"planner.posture.gain: must be a finite number > 0 [1/s], "
                                f"got {gain!r}")
        self.gain = float(gain)
        if self.joints is not None:
            arr = np.asarray(self.joints, dtype=float)
            if arr.ndim != 1 or not np.all(np.isfinite(arr)):
                raise ScenarioError(f"planner.posture.joints: expected finite numbers, "
                                    f"got {self.joints}")
            self.joints = tuple(arr.tolist())

    def to_dict(self) -> dict[str, Any]:
        """The objective as the ``[planner.posture]`` table."""
        out: dict[str, Any] = {"gain": self.gain}
        if self.joints is not None:
            out["joints"] = list(self.joints)
        return out


def null_space_rate(vt: np.ndarray, s: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``(I − V Vᵀ) z``: the part of ``z`` in the null space of ``J* = U S Vᵀ``.

    Args:
        vt: Right singular vectors (rows) of ``J*`` from a thin SVD, (r, nj).
        s: Its singular values (r,); exact zeros are not part of the range.
        z: Joint-rate objective (nj,).
    """
    rows = vt[s > 0]
    return z - rows.T @ (rows @ z)
