"""External loads: forces and moments acting on the robot, in world or body axes.

A :class:`Load` is a force ``F`` and a moment ``M`` (constant, functions of time, or the
profiles of :mod:`spacerobot.motion.profiles`) applied at a point fixed to a body: a frame of the
model plus an offset in that frame's axes, or the centre of mass of the body that carries
the frame. Its components are in world axes (``expressed_in="world"``, the default) or in
the axes of its frame, turning with the body (``expressed_in="body"``: ``F_world = R F``,
``M_world = R M`` with ``R`` the frame's current rotation).

:class:`LoadSet` is the one place where loads are converted, at the current
configuration, to

* the wrench about the world origin, ``W_O = [F; M + p × F]`` summed over the loads
  (the rate of the system momentum ``[P; L]`` about the origin), and
* Pinocchio's per-joint ``f_ext`` (each wrench expressed in its joint's LOCAL frame), which
  RNEA and ABA use; this includes the loads' effect on the base rows and the principle of
  virtual work on the joint rows.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, Union

import numpy as np
import pinocchio as pin

from .._validate import vector3
from ..errors import ScenarioError
from ..model.robot import Robot
from ..physics.momentum import wrench_about_origin, wrench_of_loads
from . import guard
from .profiles import Constant, Pulse, Ramp, Sine, Step, Table

#: Profiles of spacerobot (called directly; any other callable goes through the guard).
_BUILTIN_PROFILES = frozenset({Constant, Ramp, Step, Pulse, Sine, Table})

Vector3Like = Union[Sequence[float], np.ndarray]  # noqa: UP007 (runtime alias, Python 3.10)
Profile = Union[Vector3Like, Callable[[float], Vector3Like]]  # noqa: UP007
#: Valid ``Load.expressed_in`` values.
EXPRESSED_IN = ("world", "body")


@dataclass
class Load:
    """A force and a moment applied at a point of a body, in world or body axes.

    Attributes:
        frame: Name of the frame (link, joint or operational frame) the load is attached to.
        force: Force [N]: a 3-vector or a function of time ``t`` [s] (e.g. a
            :class:`~spacerobot.motion.profiles.Profile`).
        moment: Free moment [N·m]: a 3-vector or a function of time.
        point: Application point in ``frame``'s axes [m], or ``"com"`` for the centre of
            mass of the rigid body that carries the frame (the links rigidly attached to
            it by fixed joints count as part of that body).
        name: Label used in summaries and plots.
        expressed_in: Axes of ``force`` and ``moment``: ``"world"``, or ``"body"`` (the
            axes of ``frame``, turning with it).
    """

    frame: str
    force: Profile = (0.0, 0.0, 0.0)
    moment: Profile = (0.0, 0.0, 0.0)
    point: Vector3Like | Literal["com"] = (0.0, 0.0, 0.0)
    name: str = ""
    expressed_in: str = "world"

    def __post_init__(self) -> None:
        for key in ("name", "frame", "expressed_in"):
            value = getattr(self, key)
            if not isinstance(value, str):
                named = f" '{self.name}'" if key != "name" and self.name else ""
                raise ScenarioError(f"load{named}: {key} must be a string, got {value!r}")
        label = self.name or f"load on '{self.frame}'"
        if self.expressed_in not in EXPRESSED_IN:
            raise ScenarioError(f"{label}: expressed_in '{self.expressed_in}' unknown; "
                                f"valid: {', '.join(EXPRESSED_IN)}")
        for key in ("force", "moment"):  # a constant profile is a plain vector
            value = getattr(self, key)
            if isinstance(value, Constant):
                setattr(self, key, value.value)
        if not callable(self.force):
            self.force = vector3(self.force, f"{label}: force")
        if not callable(self.moment):
            self.moment = vector3(self.moment, f"{label}: moment")
        if isinstance(self.point, str):
            if self.point != "com":
                raise ScenarioError(f"{label}: point must be 3 numbers or 'com', got "
                                    f"'{self.point}'")
        else:
            self.point = vector3(self.point, f"{label}: point")

    def force_at(self, t: float) -> np.ndarray:
        """Force at time ``t`` [N]."""
        return _evaluate(self.force, t, self.name or self.frame, "force")

    def moment_at(self, t: float) -> np.ndarray:
        """Moment at time ``t`` [N·m]."""
        return _evaluate(self.moment, t, self.name or self.frame, "moment")


def _evaluate(profile: Profile, t: float, label: str, what: str) -> np.ndarray:
    if not callable(profile):
        return profile  # type: ignore[return-value]
    if type(profile) in _BUILTIN_PROFILES:
        value = np.asarray(profile(t), dtype=float)
    else:  # the user's code: errors, sys.exit(), hangs as one-line input errors
        name = getattr(profile, "__name__", type(profile).__name__)
        value = np.asarray(guard.call(profile, t, f"load '{label}': {what} function "
                                                  f"'{name}'"), dtype=float)
    if value.shape != (3,) or not np.all(np.isfinite(value)):
        raise ScenarioError(f"load '{label}': {what}({t:.6g}) returned {value.tolist()}, "
                            "expected 3 finite numbers")
    return value


def _profile_values(profile: Profile, t: np.ndarray, label: str, what: str) -> np.ndarray:
    """A force or moment at the times ``t``: (3,) when constant, else (N, 3)."""
    if not callable(profile):
        return np.asarray(profile, dtype=float)
    return np.array([_evaluate(profile, float(tk), label, what) for tk in t]).reshape(-1, 3)


@dataclass
class LoadSet:
    """Loads compiled against a robot: joint indices and points in joint frames.

    Attributes:
        robot: The robot the loads act on.
        loads: The loads.
        source: Where the loads come from (a scenario file), for error messages.
    """

    robot: Robot
    loads: Sequence[Load] = field(default_factory=tuple)
    source: str = ""

    def __post_init__(self) -> None:
        model = self.robot.model
        self.loads = tuple(self.loads)
        #: Per load: index of the joint carrying it, and the point in that joint's frame [m].
        self.joint_ids: list[int] = []
        self.points_joint: list[np.ndarray] = []
        frame_rotations: list[np.ndarray] = []
        for k, load in enumerate(self.loads):
            where = f"{self.source}: loads[{k}].frame" if self.source else (
                f"load {k + 1}" + (f" ('{load.name}')" if load.name else ""))
            frame = model.frames[self.robot.frame_id(load.frame, where=where)]
            frame_rotations.append(frame.placement.rotation.copy())
            jid = frame.parentJoint
            if jid == 0:
                raise ScenarioError(f"{where}: '{load.frame}' is fixed to the world; "
                                    "loads act on bodies of the robot")
            self.joint_ids.append(int(jid))
            if isinstance(load.point, str):  # "com" of the rigid body (fixed children merged)
                self.points_joint.append(model.inertias[jid].lever.copy())
            else:
                self.points_joint.append(frame.placement.act(np.asarray(load.point)))
        #: Per load expressed in body axes: frame axes and point in the joint frame, so that
        #: ``X.act(Force(F, M))`` is the wrench about the joint origin in joint axes.
        self._body: list[pin.SE3 | None] = [
            pin.SE3(rot, p) if ld.expressed_in == "body" else None
            for ld, rot, p in zip(self.loads, frame_rotations, self.points_joint)]
        self.constant = all(not callable(ld.force) and not callable(ld.moment) for ld in self.loads)
        self._fm: tuple[np.ndarray, np.ndarray] | None = None
        self._constant_wrenches: list[pin.Force] | None = None
        if self.constant:
            self._fm = self._forces_moments(0.0)
            self._constant_wrenches = [pin.Force(f, m) for f, m in zip(*self._fm)]
        self._first = [self.joint_ids.index(j) == k for k, j in enumerate(self.joint_ids)]
        # constant loads in world axes: the lists wrench_origin sums, made once
        world = all(b is None for b in self._body)
        self._fm_lists = (self._fm[0].tolist(), self._fm[1].tolist()) \
            if self._fm is not None and world else None
        self._placed = list(zip(self.joint_ids, self.points_joint, self._body))
        # the data f_ext last saw and its loaded joints' placements, in load order: live
        # entries of data.oMi (they follow the kinematics computed on it), looked up once
        self._live: tuple[pin.Data, list[pin.SE3]] | None = None
        self._fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            self._fext.append(pin.Force.Zero())

    def __len__(self) -> int:
        return len(self.loads)

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where a load profile switches (steps, pulses, table rows).

        A force or moment profile reports them through a ``breakpoints()`` method; plain
        functions of time report none (give the planner a ``max_step`` then).
        """
        times: set[float] = set()
        for load in self.loads:
            for profile in (load.force, load.moment):
                report = getattr(profile, "breakpoints", None)
                if callable(report):
                    times.update(float(b) for b in report())
        return tuple(sorted(times))

    def _forces_moments(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        if self._fm is not None:
            return self._fm
        forces = np.array([ld.force_at(t) for ld in self.loads]).reshape(-1, 3)
        moments = np.array([ld.moment_at(t) for ld in self.loads]).reshape(-1, 3)
        return forces, moments

    def _point_wrenches(self, t: float) -> list[pin.Force]:
        """Per load, ``(F, M)`` at its application point as a ``pin.Force``.

        World axes for world loads; for body loads, the frame's axes.
        """
        if self._constant_wrenches is not None:
            return self._constant_wrenches
        forces, moments = self._forces_moments(t)
        return [pin.Force(f, m) for f, m in zip(forces, moments)]

    def wrench_origin(self, data: pin.Data, t: float) -> np.ndarray:
        """Total external wrench about the world origin ``[F; M + p × F]`` [N, N·m].

        ``data.oMi`` must hold the forward kinematics of the current configuration. The
        loads in world axes at their world points, summed by
        :func:`spacerobot.momentum.wrench_of_loads` (the bits of many runs at once).
        """
        return self.wrench_at(data.oMi, t)

    def wrench_at(self, oMi: Any, t: float) -> np.ndarray:
        """:meth:`wrench_origin` from the joint placements ``oMi``, indexed by joint id.

        ``oMi``: a ``pin.Data``'s ``oMi``, or a list of its entries (Pinocchio's entries
        follow the kinematics computed on that data): a caller that evaluates many
        configurations on one ``pin.Data`` looks them up once, not at every call.
        """
        return np.array(self.wrench_values(oMi, t))

    def wrench_values(self, oMi: Any, t: float) -> tuple[float, ...]:
        """:meth:`wrench_at` as six Python floats ``(F; M)`` [N, N·m] (rows of a batch)."""
        forces, moments = self._forces_moments(t)
        if self._fm_lists is not None:  # constant loads: their lists made once
            fs, ms = self._fm_lists
        else:
            fs, ms = forces.tolist(), moments.tolist()
        points = []
        for k, (jid, point, place) in enumerate(self._placed):
            joint = oMi[jid]
            points.append(joint.act(point).tolist())
            if place is not None:  # frame axes -> world axes (then no cached lists)
                axes = joint.rotation @ place.rotation
                fs[k], ms[k] = (axes @ forces[k]).tolist(), (axes @ moments[k]).tolist()
        return wrench_of_loads(points, fs, ms)

    def body_axes(self, k: int) -> np.ndarray | None:
        """Rotation from load ``k``'s frame axes to its joint's axes (body loads), else None."""
        place = self._body[k]
        return None if place is None else place.rotation

    @property
    def loaded_joints(self) -> list[int]:
        """The joints that carry a load (each once)."""
        return sorted(set(self.joint_ids))

    def wrench_origin_many(self, rotations: dict[int, np.ndarray],
                           positions: dict[int, np.ndarray], t: np.ndarray) -> np.ndarray:
        """:meth:`wrench_origin` at many samples at once, shape (N, 6) [N, N·m].

        Args:
            rotations: Per loaded joint (:attr:`loaded_joints`), its world rotation at each
                sample, (N, 3, 3).
            positions: Per loaded joint, its world position at each sample, (N, 3) [m].
            t: Times of the samples (N,) [s].
        """
        t = np.asarray(t, dtype=float)
        n = len(t)
        points, forces, moments = (np.empty((n, len(self.loads), 3)) for _ in range(3))
        for k, load in enumerate(self.loads):
            force = _profile_values(load.force, t, load.name or load.frame, "force")
            moment = _profile_values(load.moment, t, load.name or load.frame, "moment")
            jid = self.joint_ids[k]
            rot, origin = rotations[jid], positions[jid]
            place = self._body[k]
            if place is not None:  # frame axes -> world axes
                axes = rot @ place.rotation
                force = np.einsum("nij,nj->ni", axes, np.broadcast_to(force, (len(t), 3)))
                moment = np.einsum("nij,nj->ni", axes, np.broadcast_to(moment, (len(t), 3)))
            points[:, k] = rot @ self.points_joint[k] + origin
            forces[:, k], moments[:, k] = force, moment
        return wrench_about_origin(points, forces, moments)

    def f_ext(self, data: pin.Data, t: float) -> pin.StdVec_Force:
        """Pinocchio per-joint external forces, each in its joint's LOCAL frame.

        ``data.oMi`` must hold the forward kinematics of the current configuration. The
        returned vector is reused between calls: copy it to keep it.
        """
        fext = self._fext  # entries of loaded joints are overwritten by their first load
        first, body, points = self._first, self._body, self.points_joint
        live = self._live
        if live is None or live[0] is not data:  # the placements of data's loaded joints
            live = self._live = (data, [data.oMi[j] for j in self.joint_ids])
        for k, (wrench, jid, joint) in enumerate(zip(self._point_wrenches(t), self.joint_ids,
                                                     live[1])):
            place = body[k]
            if place is not None:  # frame axes at the point -> joint frame
                f_joint = place.act(wrench)
            else:  # world axes at the point -> joint frame: SE3(Rᵀ, point in joint frame)
                x = joint.inverse()  # (its rotation Rᵀ, exact; its translation replaced)
                x.translation = points[k]
                f_joint = x.act(wrench)
            fext[jid] = f_joint if first[k] else fext[jid] + f_joint
        return fext

    def evaluate(self, data: pin.Data, t: float) -> tuple[np.ndarray, pin.StdVec_Force]:
        """Wrench about the origin and Pinocchio ``f_ext``, both at once.

        Args:
            data: Pinocchio data with the forward kinematics (``oMi``) of the configuration.
            t: Time [s].

        Returns:
            ``(W_O, f_ext)``: the 6-vector ``[F; M_O]`` in world axes and one
            ``pin.Force`` per joint in that joint's LOCAL frame (reused between calls).
        """
        return self.wrench_origin(data, t), self.f_ext(data, t)


class LoadBank:
    """Constant loads in world axes of many runs with one layout (joints and points).

    The wrench about the origin of all rows at once, ``Σ [F; M + p × F]``, from the
    current points ``p`` of the loads (what :meth:`LoadSet.wrench_origin` sums per run).
    """

    def __init__(self, joint_ids: list[int], points: list[np.ndarray], forces: np.ndarray,
                 moments: np.ndarray) -> None:
        self.joint_ids = joint_ids
        self.points = points  # per load, the point in its joint's frame [m]
        self.forces = forces  # (N, L, 3) [N]
        self.moments = moments  # (N, L, 3) [N·m]
        self.force_sum = forces.sum(axis=1)  # (N, 3), per row as in wrench()

    @classmethod
    def of(cls, loadsets: Sequence[LoadSet]) -> LoadBank | None:
        """The bank of these load sets, or None if one is not constant or laid out otherwise."""
        first = loadsets[0]
        if not len(first):
            return None
        for ls in loadsets:
            if not ls.constant or any(ls.body_axes(k) is not None for k in range(len(ls))):
                return None
            if ls.joint_ids != first.joint_ids or any(
                    not np.array_equal(a, b) for a, b in zip(ls.points_joint, first.points_joint)):
                return None
        fm = [ls._forces_moments(0.0) for ls in loadsets]
        return cls(list(first.joint_ids), [np.array(p) for p in first.points_joint],
                   np.array([f for f, _ in fm]), np.array([m for _, m in fm]))

    def wrench(self, runs: np.ndarray, points: np.ndarray) -> np.ndarray:
        """Wrench about the origin (K, 6) of the rows of ``runs`` with load points (K, L, 3)."""
        return wrench_about_origin(points, self.forces[runs], self.moments[runs],
                                   self.force_sum[runs])
