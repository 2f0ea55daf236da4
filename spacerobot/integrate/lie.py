"""Lie-group pieces of Runge-Kutta-Munthe-Kaas (RKMK4) on the configuration manifold.

The configuration ``q`` of a free-floating robot lives on SE(3) × R^n; its velocity ``v``
is the body twist of the root (LOCAL frame) followed by the joint rates. An RKMK4 step
(:func:`spacerobot.integrate.stepping.integrate`) writes the stages as ``q_k ⊕ σ``
(``pin.integrate``) and integrates ``σ`` in the tangent space with ``σ̇ = dexp⁻¹(σ) v``,
where, for the free-flyer block (Pinocchio's right trivialisation ``q ⊕ σ = q · exp(σ)``),

    dexp⁻¹(σ) v = v + ½ [σ, v] + 1/12 [σ, [σ, v]] + O(|σ|⁴),

which is exact enough for order 4. Joints with one degree of freedom (revolute, unbounded
revolute, prismatic) live on abelian groups and need no correction. Vector-valued states
(momentum ``h``, velocity ``v``) are carried along with the classical RK4 weights.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import repeat

import numpy as np
import pinocchio as pin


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


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Tangent ``c`` with ``q ⊕ c = (q ⊕ a) ⊕ b`` (any ``q``).

    Exact: the free-flyer block composes in SE(3), ``log6(exp6(a) · exp6(b))``, the
    one-degree-of-freedom joints add. It is rounded relative to the size of the tangents,
    unlike ``pin.difference`` of two configurations (rounded to their own size).
    """
    out = a + b
    out[:6] = pin.log6(pin.exp6(a[:6]) * pin.exp6(b[:6])).vector
    return out


def _bracket_columns(s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """:func:`_bracket` of many rows at once, transposed: (6, N) from (6, N) ``s`` and ``x``.

    The same operations in the same order as :func:`_bracket` (so the same bits per row).
    """
    a0, a1, a2, w0, w1, w2 = s
    b0, b1, b2, x0, x1, x2 = x
    out = np.empty((6, s.shape[1]))
    out[0] = w1 * b2 - w2 * b1 + a1 * x2 - a2 * x1
    out[1] = w2 * b0 - w0 * b2 + a2 * x0 - a0 * x2
    out[2] = w0 * b1 - w1 * b0 + a0 * x1 - a1 * x0
    out[3] = w1 * x2 - w2 * x1
    out[4] = w2 * x0 - w0 * x2
    out[5] = w0 * x1 - w1 * x0
    return out


def bracket_rows(s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """se(3) bracket ``[s, x]`` of the free-flyer blocks, row-wise; zero on the joints."""
    out = np.zeros_like(x)
    out[:, :6] = _bracket_columns(s[:, :6].T, x[:, :6].T).T
    return out


#: Up to this many rows, :func:`dexp_inv_rows` goes row by row (Python floats are cheaper
#: than numpy calls for a few rows; both do the same operations, so the bits agree).
_FEW = 16


def dexp_inv_rows(sigma: np.ndarray, v: np.ndarray, more: np.ndarray | None = None
                  ) -> np.ndarray:
    """:func:`dexp_inv` of every row: (N, nv) x (N, nv) -> (N, nv), the same bits per row.

    With ``more`` (N, m), its columns follow: ``[dexp⁻¹(σ) v | more]`` (N, nv + m) in one
    array (a Dormand-Prince stage's ``[k | f]``, made without another array operation).
    """
    width = v.shape[1] + (0 if more is None else more.shape[1])
    if len(sigma) <= _FEW:  # each row made in Python floats (v + the same terms)
        rows = []
        for s, x, m in zip(sigma.tolist(), v.tolist(), repeat(()) if more is None
                           else more.tolist()):
            s = s[:6]
            c0, c1, c2, c3, c4, c5 = c = _bracket(s, x[:6])
            d0, d1, d2, d3, d4, d5 = _bracket(s, c)
            x0, x1, x2, x3, x4, x5 = x[:6]
            rows.append([x0 + (0.5 * c0 + d0 / 12.0), x1 + (0.5 * c1 + d1 / 12.0),
                         x2 + (0.5 * c2 + d2 / 12.0), x3 + (0.5 * c3 + d3 / 12.0),
                         x4 + (0.5 * c4 + d4 / 12.0), x5 + (0.5 * c5 + d5 / 12.0), *x[6:], *m])
        out = np.array(rows, dtype=float)
        return out if rows else out.reshape(0, width)
    st = sigma[:, :6].T
    c = _bracket_columns(st, v[:, :6].T)
    d = _bracket_columns(st, c)
    if more is None:
        out = v.copy()
    else:
        out = np.empty((len(v), width))
        out[:, :v.shape[1]], out[:, v.shape[1]:] = v, more
    out[:, :6] += (0.5 * c + d / 12.0).T
    return out
