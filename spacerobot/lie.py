"""Fourth-order Runge-Kutta on the configuration manifold (Runge-Kutta-Munthe-Kaas).

The configuration ``q`` of a free-floating robot lives on SE(3) × R^n; its velocity ``v``
is the body twist of the root (LOCAL frame) followed by the joint rates. One RKMK4 step
writes the stages as ``q_k ⊕ σ`` (``pin.integrate``) and integrates ``σ`` in the tangent
space with ``σ̇ = dexp⁻¹(σ) v``, where, for the free-flyer block (Pinocchio's right
trivialisation ``q ⊕ σ = q · exp(σ)``),

    dexp⁻¹(σ) v = v + ½ [σ, v] + 1/12 [σ, [σ, v]] + O(|σ|⁴),

which is exact enough for order 4. Joints with one degree of freedom (revolute, unbounded
revolute, prismatic) live on abelian groups and need no correction. Vector-valued states
(momentum ``h``, velocity ``v``) are carried along with the classical RK4 weights.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import pinocchio as pin

#: Right-hand side: (q, y, stage index) -> (velocity in the tangent space, dy/dt).
Rhs = Callable[[np.ndarray, np.ndarray, int], tuple[np.ndarray, np.ndarray]]


def _bracket(s: Sequence[float], x: Sequence[float]) -> tuple[float, ...]:
    """se(3) bracket ``[(a, α), (b, β)] = (α × b + a × β, α × β)`` on 6-tuples."""
    a0, a1, a2, w0, w1, w2 = s
    b0, b1, b2, x0, x1, x2 = x
    return (w1 * b2 - w2 * b1 + a1 * x2 - a2 * x1,
            w2 * b0 - w0 * b2 + a2 * x0 - a0 * x2,
            w0 * b1 - w1 * b0 + a0 * x1 - a1 * x0,
            w1 * x2 - w2 * x1,
            w2 * x0 - w0 * x2,
            w0 * x1 - w1 * x0)


def dexp_inv(sigma: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Tangent-space rate ``σ̇`` that produces velocity ``v`` at ``q ⊕ σ``.

    The series is truncated after the |σ|² term (error O(|σ|⁴) relative to ``v``).
    Only the free-flyer block (first six components, ``[linear; angular]``) is corrected:
    ``v + ½ [σ, v] + 1/12 [σ, [σ, v]]``.
    """
    s = sigma[:6].tolist()
    c0, c1, c2, c3, c4, c5 = c = _bracket(s, v[:6].tolist())
    d0, d1, d2, d3, d4, d5 = _bracket(s, c)
    out = v.copy()
    out[:6] += (0.5 * c0 + d0 / 12.0, 0.5 * c1 + d1 / 12.0, 0.5 * c2 + d2 / 12.0,
                0.5 * c3 + d3 / 12.0, 0.5 * c4 + d4 / 12.0, 0.5 * c5 + d5 / 12.0)
    return out


def rkmk4_step(
    model: pin.Model, q: np.ndarray, y: np.ndarray, dt: float, rhs: Rhs, first: tuple | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Advance ``(q, y)`` by one RKMK4 step of length ``dt`` [s].

    Args:
        model: Pinocchio model (for ``pin.integrate``).
        q: Configuration at the start of the step.
        y: Vector state at the start of the step.
        dt: Step [s].
        rhs: ``rhs(q, y, stage)`` with stage 0 at the start, 1 and 2 at the midpoint, 3 at
            the end of the step; returns ``(velocity, dy/dt)``.
        first: The already evaluated ``rhs(q, y, 0)``, if the caller has it.

    Returns:
        ``(q_next, y_next)``.
    """
    v1, f1 = first if first is not None else rhs(q, y, 0)
    k1 = v1
    s2 = 0.5 * dt * k1
    v2, f2 = rhs(pin.integrate(model, q, s2), y + 0.5 * dt * f1, 1)
    k2 = dexp_inv(s2, v2)
    s3 = 0.5 * dt * k2
    v3, f3 = rhs(pin.integrate(model, q, s3), y + 0.5 * dt * f2, 2)
    k3 = dexp_inv(s3, v3)
    s4 = dt * k3
    v4, f4 = rhs(pin.integrate(model, q, s4), y + dt * f3, 3)
    k4 = dexp_inv(s4, v4)
    sigma = (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return pin.integrate(model, q, sigma), y + (dt / 6.0) * (f1 + 2.0 * f2 + 2.0 * f3 + f4)
