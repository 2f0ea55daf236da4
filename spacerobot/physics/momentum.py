"""System momentum ``h = [P; L]`` about the world origin, from Pinocchio's centroidal map.

Every use of the momentum map goes through this module: the map at the centre of mass
(:func:`centroidal_map`) and about the origin (:func:`momentum_matrix`), its rate
(:func:`centroidal_map_rate`, :func:`momentum_bias`), the shift of a momentum or a wrench
between the centre of mass and the origin (:func:`about_com`, :func:`about_origin`, and
their row-wise forms), and the locked inertia (:func:`locked_inertia`).

The external wrench about the origin, ``W_O = Σ [F; M + p × F]`` over loads at points
``p``, is :func:`wrench_about_origin` (row-wise).

``computeCentroidalMap`` gives ``A_g`` (momentum at the centre of mass, world axes). The
angular part is shifted to the world origin with ``L_O = L_G + c × P``, so that

    h = A_O(q) v,       dh/dt = W_O        (sum of external wrenches about the origin).

The base columns of ``A_O`` are the paper's ``H_2`` (eq. 26), the joint columns its
``[H_31 H_32]`` (eqs. 27-28).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..integrate.rowwise import cross


def about_com(h: np.ndarray, com: np.ndarray) -> np.ndarray:
    """``[P; L_O] -> [P; L_O − c × P]``: a momentum (or its rate) from the origin to the CoM."""
    return np.array(about_com_values(h.tolist(), com.tolist()))


def about_com_values(h: Sequence[float], com: Sequence[float]) -> tuple[float, ...]:
    """:func:`about_com` of six and three Python floats, as six Python floats."""
    c0, c1, c2 = com
    p0, p1, p2, l0, l1, l2 = h
    return (p0, p1, p2, l0 - (c1 * p2 - c2 * p1), l1 - (c2 * p0 - c0 * p2),
            l2 - (c0 * p1 - c1 * p0))


def about_origin(h: np.ndarray, com: np.ndarray) -> np.ndarray:
    """``[P; L_G] -> [P; L_G + c × P]``: a momentum (or its rate) from the CoM to the origin."""
    c0, c1, c2 = com.tolist()
    p0, p1, p2, l0, l1, l2 = h.tolist()
    return np.array((p0, p1, p2, l0 + (c1 * p2 - c2 * p1), l1 + (c2 * p0 - c0 * p2),
                     l2 + (c0 * p1 - c1 * p0)))


def about_com_rows(h: np.ndarray, com: np.ndarray) -> np.ndarray:
    """:func:`about_com` of many rows: ``h`` (N, 6), ``com`` (N, 3) [m] (the same bits)."""
    if len(h) == 1:  # one row: about_com's Python floats are cheaper than numpy calls
        return about_com(h[0], com[0])[None]
    out = np.array(h, dtype=float)
    out[:, 3:] -= cross(com, h[:, :3])
    return out


def about_origin_rows(h: np.ndarray, com: np.ndarray) -> np.ndarray:
    """:func:`about_origin` of many rows: ``h`` (N, 6), ``com`` (N, 3) [m]."""
    out = np.array(h, dtype=float)
    out[:, 3:] += cross(com, h[:, :3])
    return out


def wrench_about_origin(points: np.ndarray, forces: np.ndarray, moments: np.ndarray,
                        force_sum: np.ndarray | None = None) -> np.ndarray:
    """``[Σ F; Σ (M + p × F)]`` of loads at world points, row-wise: (..., L, 3) -> (..., 6).

    Forces [N] and moments [N·m] in world axes, points [m]; ``force_sum`` (..., 3), if
    known, saves summing the forces.
    """
    if points.shape[-2] == 0:  # no loads
        return np.zeros(points.shape[:-2] + (6,))
    if points.size <= 24:  # a few loads: Python floats, the same operations in the same order
        return _wrench_few(points, forces, moments)
    out = np.empty(points.shape[:-2] + (6,))
    out[..., :3] = forces.sum(axis=-2) if force_sum is None else force_sum
    out[..., 3:] = (moments + cross(points, forces)).sum(axis=-2)
    return out


def _wrench_few(points: np.ndarray, forces: np.ndarray, moments: np.ndarray) -> np.ndarray:
    """:func:`wrench_about_origin` row by row in Python floats (sums in the order of numpy's)."""
    shape, n_loads = points.shape[:-2], points.shape[-2]
    rows = [wrench_of_loads(pts, fs, ms)
            for pts, fs, ms in zip(points.reshape(-1, n_loads, 3).tolist(),
                                   forces.reshape(-1, n_loads, 3).tolist(),
                                   moments.reshape(-1, n_loads, 3).tolist())]
    return np.array(rows, dtype=float).reshape(shape + (6,))


def wrench_of_loads(points: list, forces: list, moments: list) -> tuple[float, ...]:
    """``[Σ F; Σ (M + p × F)]`` of one configuration's loads, as six Python floats.

    ``points``, ``forces``, ``moments``: per load a 3-sequence (world axes) [m, N, N·m];
    the operations of :func:`wrench_about_origin`, in its order (the same bits).
    """
    F0 = F1 = F2 = M0 = M1 = M2 = 0.0
    first = True
    for (p0, p1, p2), (f0, f1, f2), (m0, m1, m2) in zip(points, forces, moments):
        t0 = m0 + (p1 * f2 - p2 * f1)
        t1 = m1 + (p2 * f0 - p0 * f2)
        t2 = m2 + (p0 * f1 - p1 * f0)
        if first:
            F0, F1, F2, M0, M1, M2 = f0, f1, f2, t0, t1, t2
            first = False
        else:
            F0, F1, F2 = F0 + f0, F1 + f1, F2 + f2
            M0, M1, M2 = M0 + t0, M1 + t1, M2 + t2
    return F0, F1, F2, M0, M1, M2


def centroidal_map(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """Pinocchio's ``A_g(q)``: momentum ``[P; L_G]`` at the CoM in world axes, (6, nv).

    Side effects: ``data.com[0]`` holds the CoM [m], ``data.oMi`` the forward kinematics
    and ``data.J`` the joint Jacobians (world frame): the frame Jacobians need no
    ``computeJointJacobians`` after it (the same bits, checked by
    ``tests/physics/test_manifold_fd.py``).
    """
    return pin.computeCentroidalMap(model, data, q)


def centroidal_map_rate(model: pin.Model, data: pin.Data, q: np.ndarray,
                        v: np.ndarray) -> np.ndarray:
    """``dA_g/dt`` at ``(q, v)``, (6, nv) (``data.com[0]`` holds the CoM afterwards).

    Use a data object of its own: Pinocchio 4.1 returns a wrong ``dAg`` on a data that
    ``computeCentroidalMomentum`` has seen (see :func:`momentum`).
    """
    pin.computeCentroidalMapTimeVariation(model, data, q, v)
    return data.dAg


def locked_inertia(model: pin.Model, data: pin.Data, q: np.ndarray) -> pin.Inertia:
    """The robot's locked (composite) spatial inertia at the CoM, world axes (``data.Ig``)."""
    pin.ccrba(model, data, q, np.zeros(model.nv))
    return data.Ig


def _skew(c: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])


def momentum_matrix(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """Momentum map about the world origin, ``h = A_O v``, shape (6, nv).

    Side effect: ``data.oMi`` holds the forward kinematics of ``q`` afterwards.
    """
    ag = pin.computeCentroidalMap(model, data, q)
    out = ag.copy()
    out[3:] += _skew(data.com[0]) @ ag[:3]
    return out


def momentum(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """System momentum ``[P; L]`` about the world origin [kg·m/s, kg·m²/s].

    Computed as ``A_G(q) v``: Pinocchio 4.1's ``computeCentroidalMomentum`` leaves ``data``
    in a state that makes a later ``computeCentroidalMapTimeVariation`` on the same data
    return a wrong ``dAg`` (found through a robot reused between runs); the centroidal map
    has no such effect.
    """
    hg = pin.computeCentroidalMap(model, data, q) @ v  # at the CoM, world axes
    return about_origin(hg, data.com[0])


def momentum_bias(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The velocity-product part of the momentum rate, ``dA_O/dt · v``, shape (6,).

    With it, ``dh/dt = A_O a + dA_O/dt · v`` for an acceleration ``a``.
    """
    pin.computeCentroidalMapTimeVariation(model, data, q, v)
    # L_O = L_G + c x P  =>  dL_O/dt = dL_G/dt + c x dP/dt   (c' is parallel to P)
    return about_origin(data.dAg @ v, data.com[0])  # rate of [P; L_G] with a = 0
