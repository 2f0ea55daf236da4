"""Feedback on top of the planned torques during the replay (``[replay.controller]``).

:class:`JointPD` adds ``τ_fb = K_p (θ_plan − θ) + K_d (θ̇_plan − θ̇)`` to the planned
(feed-forward) torques, per joint. With a ``rate_hz`` the feedback is a zero-order hold:
computed at the ticks ``k / rate_hz`` from the state there and held until the next tick
(the ticks are breakpoints of the replay's integration, so a step starts at each); without
one it is continuous (every evaluation). With ``saturate``, the applied torque
``τ_ff + τ_fb`` is clipped to the effort limits.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from ..integrate.stepping import PiecewiseCubic
from ..model.robot import Robot

#: Controller types of ``[replay.controller] type``.
CONTROLLERS = ("none", "joint-pd")


class JointPD:
    """Joint-space PD feedback about the plan, with zero-order hold and saturation.

    Args:
        robot: The robot (the plant's: the same joints as the plan's).
        t: The plan's times (N,) [s].
        joints: The plan's joint values (N, nj) [rad or m].
        rates: The plan's joint rates (N, nj) [rad/s or m/s].
        kp: Stiffness per joint (nj,) [N·m/rad or N/m].
        kd: Damping per joint (nj,) [N·m·s/rad or N·s/m].
        rate_hz: Control rate [Hz], or ``None`` (continuous).
        limit: Effort limit per joint (nj,) [N·m or N] to clip the applied torque to, or
            ``None`` (no saturation).
    """

    def __init__(self, robot: Robot, t: np.ndarray, joints: np.ndarray, rates: np.ndarray,
                 kp: np.ndarray, kd: np.ndarray, rate_hz: float | None,
                 limit: np.ndarray | None) -> None:
        self.robot = robot
        self.reference = PiecewiseCubic.from_samples(t, np.hstack([joints, rates]))
        self.nj = robot.nj
        self.kp, self.kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
        self.rate_hz = rate_hz
        self.limit = limit
        self.duration = float(t[-1])
        #: Tick times [s] and the feedback held from each (filled during the replay).
        self.ticks: list[float] = []
        self.held: list[np.ndarray] = []

    def breakpoints(self) -> tuple[float, ...]:
        """The tick times strictly inside the run [s] (none when continuous)."""
        if self.rate_hz is None:
            return ()
        n = int(math.floor(self.duration * self.rate_hz * (1.0 + 1e-12)))
        return tuple(k / self.rate_hz for k in range(1, n + 1) if k / self.rate_hz < self.duration)

    def feedback(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``K_p e + K_d ė`` at time ``t`` [s] from the state ``(q, v)`` [N·m or N]."""
        ref = self.reference.at(t)
        theta = self.robot.joints(q)
        e = ref[:self.nj] - theta
        de = ref[self.nj:] - v[6:]
        return self.kp * e + self.kd * de

    def _tick(self, t: float) -> int:
        """Index of the tick interval holding ``t``."""
        assert self.rate_hz is not None
        k = int(math.floor(t * self.rate_hz))
        if (k + 1) / self.rate_hz <= t:  # (rounding of t · rate)
            k += 1
        elif k / self.rate_hz > t:
            k -= 1
        return k

    def torque(self, t: float, q: np.ndarray, v: np.ndarray, tau_ff: np.ndarray,
               start: bool) -> np.ndarray:
        """The applied torque at ``t``: feed-forward plus feedback, clipped.

        ``start`` says the state is an accepted one at the start of a segment (where a
        tick's feedback is computed).
        """
        if self.rate_hz is None:
            fb = self.feedback(t, q, v)
        else:
            if start and (not self.ticks or self.ticks[-1] < t) and (
                    t == 0.0 or self._tick(t) / self.rate_hz == t):
                self.ticks.append(t)
                self.held.append(self.feedback(t, q, v))
            fb = self.held[self._held_index(t)]
        out = tau_ff + fb
        if self.limit is not None:
            out = np.clip(out, -self.limit, self.limit)
        return out

    def _held_index(self, t: float) -> int:
        """The last tick at or before ``t``."""
        i = len(self.ticks) - 1
        while i > 0 and self.ticks[i] > t:
            i -= 1
        return i

    def on_grid(self, t: np.ndarray, q: np.ndarray, v: np.ndarray,
                tau_ff: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Feedback and applied torques (N, nj) on the grid ``t`` from the replay's states.

        With a rate, the feedback held at each sample (from the last tick at or before it);
        continuous, the feedback of the replayed state there.
        """
        fb = np.empty((len(t), self.nj))
        for n, tn in enumerate(t.tolist()):
            if self.rate_hz is None or not self.ticks:
                fb[n] = self.feedback(tn, q[n], v[n])
            else:
                i = max(bisect.bisect_right(self.ticks, tn) - 1, 0)
                fb[n] = self.held[i]
        applied = tau_ff + fb
        if self.limit is not None:
            applied = np.clip(applied, -self.limit, self.limit)
        return fb, applied
