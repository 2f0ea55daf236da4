"""A free-floating robot: a Pinocchio model whose root joint is the satellite's free-flyer.

:class:`Robot` finds the arms (the joint chains that leave the root body) and their tip
frames, and offers the few conversions the rest of the package needs (joint angles <->
Pinocchio configuration, frame look-ups); :class:`RobotState` is a configuration with its
forward kinematics. Loading a URDF into one is :mod:`spacerobot.model.loading`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import FrameNotFound, JointLimitError, ModelError, ScenarioError


@dataclass(frozen=True)
class Arm:
    """One kinematic chain leaving the root body.

    Attributes:
        name: Arm name (common prefix of its joint names, or its first joint name).
        joints: Names of its actuated joints, in model order.
        joint_ids: Pinocchio joint indices.
        v_indices: Indices of its joints in the velocity vector ``v``.
        tip_frame: Name of the most distal frame of the chain (default end-effector).
    """

    name: str
    joints: tuple[str, ...]
    joint_ids: tuple[int, ...]
    v_indices: tuple[int, ...]
    tip_frame: str

    @property
    def dof(self) -> int:
        """Number of degrees of freedom of the arm."""
        return len(self.v_indices)


class Robot:
    """A free-floating robot: Pinocchio model with a free-flyer root, arms and frames.

    Attributes:
        model: Pinocchio model (gravity zero, free-flyer root joint with index 1).
        data: A Pinocchio data object for ``model``.
        source: Path of the URDF the model came from.
        root_link: Name of the root link (the satellite).
        arms: The chains leaving the root body.
    """

    def __init__(self, model: pin.Model, source: Path | None = None,
                 warnings: Sequence[str] = (),
                 package_dirs: Sequence[Path] = (),
                 planar_links: dict[str, np.ndarray] | None = None,
                 urdf_xml: str | None = None) -> None:
        #: What the loader assumed or noticed (meshes not found, ...), one line each.
        self.warnings: list[str] = list(warnings)
        #: Folders searched for ``package://`` meshes (for viewers).
        self.package_dirs: list[Path] = list(package_dirs)
        #: The URDF text the model was built from (assumptions applied), if any.
        self.urdf_xml = urdf_xml
        #: Per arm whose default end-effector needed choosing: what was chosen (said when
        #: a task uses that default).
        self.tip_notes: dict[str, str] = {}
        #: What the loader noticed that needs no assumption (point masses), one line each.
        self.facts: list[str] = []
        if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
            raise ModelError("model must have a free-flyer root joint (load it with load_robot)")
        model.gravity.setZero()
        self.model = model
        self.data = model.createData()
        self.source = source
        self.root_link = model.frames[self._first_body_frame(1)].name
        where = source or "model"
        if model.inertias[1].mass <= 0.0:
            raise ModelError(f"{where}: root link '{self.root_link}' has no mass; a free-floating "
                             "robot needs a satellite body with positive mass and inertia")
        for jid in range(2, model.njoints):
            if model.joints[jid].nv != 1:
                raise ModelError(f"{where}: joint '{model.names[jid]}' is a "
                                 f"{model.joints[jid].shortname()}; arm joints must have one "
                                 "degree of freedom (revolute, continuous or prismatic)")
        self.arms = self._find_arms()
        if not self.arms:
            raise ModelError(f"{where}: the root link '{self.root_link}' carries no joints; a "
                             "space robot needs at least one arm")
        self.joint_names: tuple[str, ...] = tuple(model.names[j] for j in range(2, model.njoints))
        #: Unit of each joint's effort: "N·m" (revolute) or "N" (prismatic).
        self.joint_units: tuple[str, ...] = tuple(
            "N" if model.joints[j].shortname().startswith("JointModelP") else "N·m"
            for j in range(2, model.njoints))
        self._check_inertia()
        #: The plane of a planar robot (links with planar-only inertias), or ``None``.
        self.plane: Plane | None = _plane(self, planar_links or {})

    def _check_inertia(self) -> None:
        """Every joint must move some inertia, or the dynamics are singular (NaN later)."""
        mass_matrix = pin.crba(self.model, self.data, pin.neutral(self.model))
        mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
        where = self.source or "model"
        if not np.isfinite(mass_matrix).all():
            raise ModelError(f"{where}: the mass matrix is not finite "
                             "(an inertial value is NaN or infinite)")
        base = np.linalg.eigvalsh(mass_matrix[:6, :6])
        if not base[0] > 1e-12 * max(1.0, base[-1]):
            raise ModelError(
                f"{where}: the robot as a whole has no rotational inertia about some axis "
                f"(locked-system inertia eigenvalues {base[0]:.3g} .. {base[-1]:.3g}); give the "
                f"satellite '{self.root_link}' a full inertia tensor")
        for jid in range(2, self.model.njoints):
            iv = self.model.joints[jid].idx_v
            if not mass_matrix[iv, iv] > 1e-12 * max(1.0, self.mass):
                raise ModelError(f"{where}: joint '{self.model.names[jid]}' moves no inertia "
                                 "(the links beyond it have zero mass and inertia); give them "
                                 "inertial properties or make the joint fixed")

    # -- structure ---------------------------------------------------------------------
    def _first_body_frame(self, joint_id: int) -> int:
        for fid, frame in enumerate(self.model.frames):
            if frame.parentJoint == joint_id and frame.type == pin.FrameType.BODY:
                return fid
        raise ModelError(f"joint '{self.model.names[joint_id]}' carries no body frame")

    def _leaf_frames(self, joint_id: int) -> list[int]:
        """Body frames on joint ``joint_id`` that no other frame hangs from, in model order."""
        frames = self.model.frames
        parents = {f.parentFrame for f in frames}
        return [fid for fid, f in enumerate(frames)
                if f.parentJoint == joint_id and f.type == pin.FrameType.BODY
                and fid not in parents]

    def _frame_depth(self, fid: int) -> int:
        depth = 0
        while fid > 0:
            fid = self.model.frames[fid].parentFrame
            depth += 1
        return depth

    def _tip_frame(self, joint_id: int, arm: str) -> str:
        """The default end-effector of the chain ``arm`` that ends at joint ``joint_id``.

        Among the body frames on the last joint that no other frame hangs from (the
        candidates): ``<arm>_ee`` (what ``spacerobot mount`` writes); else the one named
        ``ee`` or ``*_ee`` if exactly one is; else the deepest in the frame tree if
        unique; else the last in Pinocchio's order. A choice among several candidates
        is reported in :attr:`warnings`.
        """
        leaves = self._leaf_frames(joint_id)
        if not leaves:
            raise ModelError(f"joint '{self.model.names[joint_id]}' carries no body frame")
        names = [self.model.frames[fid].name for fid in leaves]
        if f"{arm}_ee" in names:
            return f"{arm}_ee"
        named = [n for n in names if n == "ee" or n.endswith("_ee")]
        if len(named) == 1:
            return named[0]
        depths = [self._frame_depth(fid) for fid in leaves]
        deepest = [n for n, d in zip(names, depths) if d == max(depths)]
        tip = deepest[0] if len(deepest) == 1 else names[-1]
        frame = self.model.frames[leaves[names.index(tip)]]
        at_joint = frame.placement.isIdentity() and \
            self.model.frames[frame.parentFrame].type == pin.FrameType.JOINT
        if at_joint:  # the link's own origin: on the last joint's axis, not a hand
            self.tip_notes[arm] = (
                f"arm '{arm}': no tip frame; its end-effector is the origin of link '{tip}', "
                f"on the axis of joint '{self.model.names[joint_id]}' (give the task an "
                f"offset = [x, y, z] [m] in the axes of '{tip}', or add a fixed tip link to "
                "the URDF)")
        elif len(names) > 1:
            self.tip_notes[arm] = (
                f"arm '{arm}': end-effector candidates {', '.join(names)}; the default "
                f"is '{tip}' (name a task's frame to track another)")
        return tip

    def end_effector_candidates(self, arm: Arm) -> list[str]:
        """Frames at the end of ``arm``: body frames on its last joints with nothing beyond."""
        model = self.model
        leaves = [j for j in arm.joint_ids if not any(model.parents[k] == j for k in arm.joint_ids)]
        return [model.frames[fid].name for j in leaves for fid in self._leaf_frames(j)]

    def _find_arms(self) -> tuple[Arm, ...]:
        model = self.model
        arms = []
        for jid in range(2, model.njoints):
            if model.parents[jid] != 1:
                continue
            subtree = list(model.subtrees[jid])
            leaves = [j for j in subtree if not any(model.parents[k] == j for k in subtree)]
            names = tuple(model.names[j] for j in subtree)
            links = [model.frames[self._first_body_frame(j)].name for j in subtree]
            serial = 1
            while serial < len(subtree) and model.parents[subtree[serial]] == \
                    subtree[serial - 1] and sum(model.parents[k] == subtree[serial - 1]
                                                for k in subtree) == 1:
                serial += 1
            bodies = [f.name for f in model.frames
                      if f.parentJoint in subtree and f.type == pin.FrameType.BODY]
            arm_name = _arm_name(bodies, links[:serial])
            # a branched chain has no unique default end-effector
            tip = self._tip_frame(leaves[0], arm_name) if len(leaves) == 1 else ""
            arms.append(Arm(name=arm_name, joints=names, joint_ids=tuple(subtree),
                            v_indices=tuple(model.joints[j].idx_v for j in subtree),
                            tip_frame=tip))
        arm_names = [arm.name for arm in arms]
        if len(set(arm_names)) < len(arm_names):  # ambiguous names: use the first links
            arms = [replace(arm, name=model.frames[self._first_body_frame(arm.joint_ids[0])]
                            .name) for arm in arms]
            if len({arm.name for arm in arms}) < len(arms):
                arms = [replace(arm, name=arm.joints[0]) for arm in arms]
        return tuple(arms)

    @property
    def nq(self) -> int:
        """Size of the configuration vector."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of the velocity vector (6 base + joints)."""
        return self.model.nv

    @property
    def nj(self) -> int:
        """Number of actuated joint degrees of freedom."""
        return self.model.nv - 6

    @property
    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @property
    def frame_names(self) -> list[str]:
        """Names of all frames of the model."""
        return [f.name for f in self.model.frames]

    def frame_id(self, name: str, where: str = "") -> int:
        """Return the index of frame ``name``.

        Raises:
            FrameNotFound: If the model has no such frame (the message lists the frames).
        """
        if not self.model.existFrame(name):
            raise FrameNotFound(name, [n for n in self.frame_names if n != "universe"], where)
        return self.model.getFrameId(name)

    def default_end_effectors(self) -> list[str]:
        """Tip frame of every arm, in arm order.

        Raises:
            ModelError: If an arm branches, so that its tip is not unique.
        """
        for arm in self.arms:
            if not arm.tip_frame:
                raise ModelError(f"arm '{arm.name}' branches; name its end-effector frame "
                                 "explicitly")
        return [arm.tip_frame for arm in self.arms]

    def add_point_frame(self, name: str, parent: str, offset: Sequence[float]) -> int:
        """Add a frame at ``offset`` [m] in frame ``parent``'s axes; return its index.

        The data object is recreated so that it has room for the new frame.

        Raises:
            FrameNotFound: If ``parent`` is not a frame of the model.
            ModelError: If ``name`` is already taken.
        """
        if self.model.existFrame(name):
            raise ModelError(f"frame '{name}' already exists")
        pid = self.frame_id(parent)
        pf = self.model.frames[pid]
        placement = pf.placement * pin.SE3(np.eye(3), np.asarray(offset, dtype=float))
        fid = self.model.addFrame(pin.Frame(name, pf.parentJoint, pid, placement,
                                            pin.FrameType.OP_FRAME))
        self.data = self.model.createData()
        return fid

    def arm_of_frame(self, frame: str) -> str:
        """Name of the arm that carries ``frame``, or the root link's name."""
        jid = self.model.frames[self.frame_id(frame)].parentJoint
        for arm in self.arms:
            if jid in arm.joint_ids:
                return arm.name
        return self.root_link

    # -- configurations ----------------------------------------------------------------
    def configuration(self, base_position: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0),
                      base_rotation: np.ndarray | None = None,
                      joints: Sequence[float] | None = None) -> np.ndarray:
        """Build a Pinocchio configuration.

        Args:
            base_position: Satellite (root frame) position in the world [m].
            base_rotation: Satellite rotation matrix (identity by default).
            joints: One value per joint DOF [rad] or [m], in model order (zeros by default).

        Raises:
            ScenarioError: If ``base_position`` is not 3 finite numbers, ``base_rotation``
                not a rotation matrix or ``joints`` not one finite number per joint.
        """
        from .._validate import as_floats, rotation_matrix, vector3

        q = pin.neutral(self.model)
        q[:3] = vector3(base_position, "configuration: base_position")
        rot = np.eye(3) if base_rotation is None else rotation_matrix(
            base_rotation, "configuration: base_rotation")
        q[3:7] = pin.Quaternion(rot).normalized().coeffs()
        if joints is not None:
            values = as_floats(joints, "configuration: joints", f"{self.nj} numbers")
            if values.shape != (self.nj,) or not np.isfinite(values).all():
                raise ScenarioError(f"configuration: joints: expected {self.nj} finite numbers "
                                    f"({', '.join(self.joint_names)}), got {joints!r}")
            self.set_joints(q, values)
        return q

    def set_joints(self, q: np.ndarray, joints: Sequence[float] | np.ndarray) -> None:
        """Write joint values (one per DOF, model order) into configuration ``q`` in place."""
        values = np.asarray(joints, dtype=float)
        if values.shape != (self.nj,):
            raise ValueError(f"expected {self.nj} joint values, got shape {values.shape}")
        for k, jid in enumerate(range(2, self.model.njoints)):
            joint = self.model.joints[jid]
            if joint.nq == 1:
                q[joint.idx_q] = values[k]
            else:  # unbounded revolute: (cos, sin)
                q[joint.idx_q] = np.cos(values[k])
                q[joint.idx_q + 1] = np.sin(values[k])

    def joints(self, q: np.ndarray) -> np.ndarray:
        """Joint values (one per DOF, model order) of configuration ``q`` [rad] or [m].

        ``q`` is one configuration (nq,) or many (N, nq) (then (N, nj) values).
        """
        slots = self.__dict__.get("_joint_slots")
        if slots is None:  # (idx_q, one coordinate?) per joint: Pinocchio's joint objects
            slots = self.__dict__["_joint_slots"] = [  # cost more than the copy
                (self.model.joints[jid].idx_q, self.model.joints[jid].nq == 1)
                for jid in range(2, self.model.njoints)]
        q = np.asarray(q)
        out = np.empty(q.shape[:-1] + (self.nj,))
        for k, (i, single) in enumerate(slots):
            if single:
                out[..., k] = q[..., i]
            else:
                out[..., k] = np.arctan2(q[..., i + 1], q[..., i])
        return out

    def state(self, q: np.ndarray, v: np.ndarray | None = None) -> RobotState:
        """A :class:`RobotState` of this robot at ``q`` (and ``v``)."""
        return RobotState(self, q, v)

    def check_joint_limits(self, qs: np.ndarray, t: np.ndarray, what: str = "plan") -> None:
        """Raise if a joint of the configurations ``qs`` (N, nq) leaves its URDF limits.

        Joints with one position coordinate (revolute, prismatic) are checked against
        ``model.lowerPositionLimit`` / ``upperPositionLimit``; unbounded revolute joints have
        none.

        Raises:
            JointLimitError: At the first sample out of limits (time, joint, value, limits).
        """
        model = self.model
        for jid in range(2, model.njoints):
            joint = model.joints[jid]
            if joint.nq != 1:
                continue
            lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
            values = qs[:, joint.idx_q]
            bad = np.flatnonzero((values < lo) | (values > hi))
            if bad.size:
                k = int(bad[0])
                raise JointLimitError(
                    f"{what} leaves the limits of joint '{model.names[jid]}' at t = {t[k]:.4f} s: "
                    f"{values[k]:.6g} outside [{lo:.6g}, {hi:.6g}] (limits from the URDF)")

    def describe(self) -> str:
        """Human-readable summary: root, arms, end-effectors, masses and DOF."""
        model = self.model
        lines = [
            f"robot: {self.source or '(built in code)'}",
            f"root link (satellite): {self.root_link}  mass {model.inertias[1].mass:.6g} kg",
            f"total mass: {self.mass:.6g} kg   DOF: 6 (free-flyer) + {self.nj} joints   "
            f"nq = {self.nq}, nv = {self.nv}",
            f"arms: {len(self.arms)}"]
        for arm in self.arms:
            masses = sum(model.inertias[j].mass for j in arm.joint_ids)
            lines.append(f"  {arm.name}: {arm.dof} DOF, mass {masses:.6g} kg, joints "
                         f"{', '.join(arm.joints)}; end-effector (tip) "
                         f"{arm.tip_frame or '(branched)'}")
        return "\n".join(lines)

    def report(self) -> str:
        """Everything ``spacerobot info`` shows.

        That is :meth:`describe`, the end-effector candidates, the CoM, the kinematic tree
        and every warning.
        """
        state = self.state(self.configuration())
        com = state.com()
        lines = [self.describe()]
        lines.append("end-effector candidates (frames at the end of each arm):")
        for arm in self.arms:
            lines.append(f"  {arm.name}: {', '.join(self.end_effector_candidates(arm))}")
        lines.append(f"centre of mass at zero joint angles, satellite frame: "
                     f"[{com[0]:.6g}, {com[1]:.6g}, {com[2]:.6g}] m")
        lines.append("tree (links and the joints between them; fixed joints are folded "
                     "into their parent body):")
        lines.extend("  " + line for line in self.tree_lines())
        if self.plane is not None:
            lines.append(f"planar: moves in the plane normal to "
                         f"{np.round(self.plane.normal, 6).tolist()} (satellite frame); "
                         f"planar-only inertias on {', '.join(self.plane.links)}")
        notes = [*self.warnings, *self.tip_notes.values()]
        lines.append(f"warnings: {len(notes)}")
        lines.extend(f"  warning: {w}" for w in notes)
        lines.extend(f"  note: {w}" for w in self.facts)
        return "\n".join(lines)

    def end_effector_poses(self, joints: Sequence[float] | np.ndarray,
                           base_position: Sequence[float] = (0.0, 0.0, 0.0),
                           base_rpy: Sequence[float] = (0.0, 0.0, 0.0),
                           ) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World pose of every default end-effector and end-effector candidate.

        Args:
            joints: One value per joint DOF [rad] or [m], in model order
                (:attr:`joint_names`).
            base_position: Satellite (root frame) position [m].
            base_rpy: Satellite roll, pitch, yaw [rad].

        Returns:
            ``{frame: (position [m], rpy [rad])}``, arm by arm, each arm's default
            end-effector first, then its other candidates.

        Raises:
            ModelError: If ``joints`` does not have one finite value per joint DOF.
        """
        values = np.asarray(joints, dtype=float)
        if values.shape != (self.nj,) or not np.isfinite(values).all():
            got = (f"{values.size} value{'s' if values.size != 1 else ''}"
                   if values.ndim == 1 else f"shape {values.shape}")
            if values.shape == (self.nj,):
                got = "a value that is not finite"
            raise ModelError(
                f"expected {self.nj} finite joint values (one per joint DOF, in model order: "
                f"{', '.join(self.joint_names)}), got {got}")
        base = np.asarray(base_position, dtype=float)
        rpy = np.asarray(base_rpy, dtype=float)
        if base.shape != (3,) or rpy.shape != (3,) or not (
                np.isfinite(base).all() and np.isfinite(rpy).all()):
            raise ModelError("the base pose is 3 finite numbers [m] and 3 finite angles [rad]")
        state = self.state(self.configuration(base, pin.rpy.rpyToMatrix(rpy), values))
        names: list[str] = []
        for arm in self.arms:
            names += [n for n in ([arm.tip_frame] if arm.tip_frame else [])
                      + self.end_effector_candidates(arm) if n not in names]
        out = {}
        for name in names:
            pose = state.frame_pose(name)
            out[name] = (pose.translation.copy(), pin.rpy.matrixToRpy(pose.rotation))
        return out

    def tree_lines(self) -> list[str]:
        """The link tree, one line per link, with the joint that carries it."""
        frames = self.model.frames
        children: dict[int, list[int]] = {}
        root = -1
        for fid, frame in enumerate(frames):
            if frame.type != pin.FrameType.BODY:
                continue
            joint_frame = frames[frame.parentFrame]
            if joint_frame.type == pin.FrameType.JOINT and joint_frame.parentJoint == 1:
                root = fid  # the body on the free-flyer
            else:
                children.setdefault(joint_frame.parentFrame, []).append(fid)
        out: list[str] = []

        def label(fid: int) -> str:
            joint = frames[frames[fid].parentFrame]
            if joint.type == pin.FrameType.FIXED_JOINT:
                kind = "fixed"
            else:
                kind = self.model.joints[joint.parentJoint].shortname().replace("JointModel", "")
            return f"{joint.name} [{kind}] -> {frames[fid].name}"

        def walk(fid: int, indent: str) -> None:
            kids = children.get(fid, [])
            for i, kid in enumerate(kids):
                last = i == len(kids) - 1
                out.append(f"{indent}{'└── ' if last else '├── '}{label(kid)}")
                walk(kid, indent + ("    " if last else "│   "))

        if root >= 0:
            out.append(f"{frames[root].name} (root, free-flyer)")
            walk(root, "")
        return out


class RobotState:
    """A configuration (and velocity) of a robot with its forward kinematics done once.

    The state object at the Pinocchio boundary: ``q`` and ``v`` are stored read-only, and
    every query answers from one ``update()`` (placements of joints and frames).

    Args:
        robot: The robot.
        q: Configuration (nq,).
        v: Velocity (nv,); zero by default.

    Raises:
        ValueError: If ``q`` or ``v`` has the wrong size or is not finite.
    """

    def __init__(self, robot: Robot, q: np.ndarray, v: np.ndarray | None = None) -> None:
        q = np.array(q, dtype=float)
        v = np.zeros(robot.nv) if v is None else np.array(v, dtype=float)
        if q.shape != (robot.nq,) or v.shape != (robot.nv,):
            raise ValueError(f"expected q ({robot.nq},) and v ({robot.nv},), "
                             f"got {q.shape} and {v.shape}")
        if not (np.isfinite(q).all() and np.isfinite(v).all()):
            raise ValueError("q and v must be finite")
        q.setflags(write=False)
        v.setflags(write=False)
        self.robot, self.q, self.v = robot, q, v
        self.data = robot.model.createData()
        self.update()

    def update(self) -> None:
        """Forward kinematics of ``q`` (joint and frame placements)."""
        pin.framesForwardKinematics(self.robot.model, self.data, self.q)

    def frame_pose(self, name: str) -> pin.SE3:
        """Placement of frame ``name`` in the world.

        Raises:
            FrameNotFound: If the model has no such frame.
        """
        fid = self.robot.frame_id(name)
        if fid >= len(self.data.oMf):  # a frame added to the model after this state was made
            self.data = self.robot.model.createData()
            self.update()
        return self.data.oMf[fid]

    def frame_position(self, name: str) -> np.ndarray:
        """World position of frame ``name`` [m]."""
        return self.frame_pose(name).translation.copy()

    def frame_rotation(self, name: str) -> np.ndarray:
        """World rotation matrix of frame ``name``."""
        return self.frame_pose(name).rotation.copy()

    def com(self) -> np.ndarray:
        """Centre of mass of the whole robot [m]."""
        return pin.centerOfMass(self.robot.model, self.data, self.q).copy()

    def momentum(self) -> np.ndarray:
        """System momentum ``[P; L]`` about the world origin [kg·m/s, kg·m²/s]."""
        from ..physics.momentum import momentum

        return momentum(self.robot.model, self.data, self.q, self.v)

    def joints(self) -> np.ndarray:
        """Joint values, one per DOF [rad] or [m]."""
        return self.robot.joints(self.q)


def _arm_name(links: Sequence[str], serial: Sequence[str]) -> str:
    """An arm's name: the common prefix of its links (``left`` for ``left_...``).

    The prefix ends at a separator (``_ - / : .``). When all the links share none, the
    moving links of the arm's serial part (before it branches) are tried, then the first
    moving link's name is used (without a ``_link`` ending).
    """
    for group in (links, serial):
        prefix = _separator_prefix(group)
        if prefix:
            return prefix
    first = serial[0]
    for ending in ("_link", "-link", "link"):
        if first.endswith(ending) and len(first) > len(ending):
            return first[: -len(ending)]
    return first


def _separator_prefix(names: Sequence[str]) -> str:
    """The longest common prefix of ``names`` that ends just before a separator."""
    if len(names) < 2:
        return ""
    prefix = os.path.commonprefix(list(names))
    cut = max(prefix.rfind(sep) for sep in "_-/:.")
    prefix = prefix[:cut].rstrip("_-/:.") if cut > 0 else ""
    return prefix if len(prefix) >= 2 and not prefix.isdigit() else ""


@dataclass(frozen=True)
class Plane:
    """The plane a planar robot moves in (its links have planar-only inertias).

    Attributes:
        normal: Unit normal in the satellite (root) frame.
        links: The links whose inertia is planar-only (``ixx``, ``iyy`` undefined).
    """

    normal: np.ndarray
    links: tuple[str, ...]


def _plane(robot: Robot, planar_links: dict[str, np.ndarray]) -> Plane | None:
    """The plane of the links with planar-only inertias (normals at the neutral pose).

    Raises:
        ModelError: If those links' planes are not parallel.
    """
    if not planar_links:
        return None
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    normals = {}
    for link, axis in planar_links.items():
        if not model.existFrame(link):
            continue
        normals[link] = data.oMf[model.getFrameId(link)].rotation @ axis
    if not normals:
        return None
    first, normal = next(iter(normals.items()))
    for link, other in normals.items():
        if np.linalg.norm(np.cross(normal, other)) > 1e-9:
            raise ModelError(
                f"{robot.source or 'model'}: links '{first}' and '{link}' have planar-only "
                f"inertias in different planes (normals {np.round(normal, 6).tolist()} and "
                f"{np.round(other, 6).tolist()}); give them ixx and iyy")
    return Plane(normal / np.linalg.norm(normal), tuple(normals))


# the loader's names, where they were before it had a module of its own
from .loading import (  # noqa: E402
    RobotOptions,
    builtin_models,
    load_robot,
    load_robot_checks,
    models_dir,
    resolve_urdf,
)

__all__ = ["Arm", "Plane", "Robot", "RobotOptions", "RobotState", "builtin_models",
           "load_robot", "load_robot_checks", "models_dir", "resolve_urdf"]
