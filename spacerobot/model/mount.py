"""Building a space robot from parts: arms mounted on a satellite, written as one URDF.

:func:`mount` puts any number of arms — robots shipped by example-robot-data (see
:func:`available_arms`) or arm URDF files — onto a satellite body (a URDF, or a
:class:`BoxSatellite` of given mass, size and inertia) at given mounting poses, and
writes ONE combined URDF with yourdfpy that Pinocchio and yourdfpy both load (checked
before the file is written; the write is atomic).

Conventions (also in the README):

* **Names**: every link, joint and material of an arm gets the arm's prefix (default
  ``arm1_``, ``arm2_``, ... in the order given). The satellite keeps its names; a box
  satellite is one link ``satellite`` whose frame is its CoM.
* **Mounting pose**: ``xyz`` [m] and ``rpy`` [rad] place the arm's root link frame in the
  satellite's root link frame (joint ``<prefix>mount``, fixed). Pinocchio (urdfdom) orders
  sibling joints by name, so the model's arms (and joints) come in the order of the
  prefixes' names, not in the order given.
* **Grippers**: joints whose name contains ``finger`` or ``gripper`` are made fixed at
  their zero position (their links keep their mass, folded into the hand); give ``fix``
  to choose the fixed joints yourself. After that the arm's movable joints must form one
  serial chain (anything else is an error naming the branch).
* **Tip**: a massless link ``<prefix>ee`` on a fixed joint (``<prefix>ee_joint``, identity
  placement) is added at the arm's ``tip`` link (default: the link after the last movable
  joint, i.e. the flange); the loader takes it as the arm's end-effector.
* **Meshes**: ``package://`` references are kept (example-robot-data's resolve on any
  machine that has it; for other packages pass their folders when loading); relative
  paths are rewritten relative to the output file's folder; absolute paths are kept.
* **Dropped**: ``<transmission>``, ``<gazebo>``, ``<mimic>`` (an arm whose kept joints
  mimic others is rejected), ``<safety_controller>`` and ``<calibration>`` — yourdfpy
  does not write them; none of them enter the dynamics.
"""

from __future__ import annotations

import copy
import functools
import os
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ModelError, MountError, SpaceRobotError, SpaceRobotWarning, UnknownArm
from ..runs.atomic import atomic_path, check_writable_target
from .urdf import check_mass_inertia

#: Joints with one of these words in their name are fixed by default (grippers, fingers).
GRIPPER_WORDS = ("finger", "gripper")
_NAME = re.compile(r"^[A-Za-z0-9_.\-]*$")


# -- the arms example-robot-data ships ----------------------------------------------------------
@functools.lru_cache(maxsize=1)
def _erd_loaders() -> dict[str, Path]:
    """Every URDF robot of example-robot-data's loaders, as the loaders name them: name -> file."""
    try:
        import example_robot_data
    except ImportError:  # pragma: no cover - a runtime dependency
        return {}
    found = {}
    for name, loader in sorted(example_robot_data.ROBOTS.items()):
        filename = getattr(loader, "urdf_filename", "")
        if not filename:
            continue
        sub = os.path.join(loader.path, loader.urdf_subpath, filename)
        try:
            found[name] = Path(example_robot_data.getModelPath(sub), sub).resolve()
        except OSError:  # pragma: no cover - a loader whose files are not installed
            continue
    return found


def _squash(text: str) -> str:
    return re.sub(r"[^a-z0-9]", "", text.lower())


@functools.lru_cache(maxsize=1)
def _erd_misnamed() -> dict[str, tuple[Path, list[str]]]:
    """Loader names whose file is another name's: name -> (file, the names it shares it with).

    A name shares its file with another one and does not occur in the file's name:
    example-robot-data's ``ur3`` loads ``ur5_robot.urdf``, the file of ``ur5`` (its
    loader is the UR5's); a loader that makes its robot out of a shared file in Python
    code (``talos_legs``) is the same case, as spacerobot reads only the file. These
    names are not offered: a ``ur3`` mount would silently be a UR5.
    """
    by_file: dict[Path, list[str]] = {}
    for name, path in _erd_loaders().items():
        by_file.setdefault(path, []).append(name)
    misnamed = {}
    for path, names in by_file.items():
        if len(names) > 1:
            for name in names:
                if _squash(name) not in _squash(path.stem):
                    misnamed[name] = (path, [n for n in names if n != name])
    return misnamed


def _erd_urdfs() -> dict[str, Path]:
    """The URDF robots of example-robot-data whose loader name is their file's: name -> file."""
    misnamed = _erd_misnamed()
    return {name: path for name, path in _erd_loaders().items() if name not in misnamed}


@functools.lru_cache(maxsize=1)
def available_arms() -> dict[str, Path]:
    """Robots of example-robot-data usable as arms: name -> URDF file.

    Discovered from example-robot-data's loaders (not a fixed list): every URDF robot
    whose movable joints form one serial chain once its gripper joints are fixed
    (see :data:`GRIPPER_WORDS`), under the name of its loader — except loader names that
    read another name's file (``ur3`` reads the UR5's, see ``_erd_misnamed``).
    """
    arms = {}
    for name, path in _erd_urdfs().items():
        try:
            tree = ArmTree.read(path)
            tree.chain(tree.default_fixed(), name)
        except MountError:
            continue
        arms[name] = path
    return arms


# -- inputs ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ArmMount:
    """One arm and where it goes.

    Attributes:
        arm: Name of an example-robot-data arm (see :func:`available_arms`) or the path of
            an arm URDF.
        xyz: Position of the arm's root link frame in the satellite frame [m].
        rpy: Roll, pitch, yaw of the arm's root link frame in the satellite frame [rad].
        prefix: Prefix of the arm's names (default ``arm<i>_``, i = 1, 2, ... in order).
        tip: Link of the arm (its own name, without prefix) where ``<prefix>ee`` is
            attached (default: the link after the last movable joint).
        fix: Joints (own names) to make fixed; default: those whose name contains
            ``finger`` or ``gripper``.
    """

    arm: str | Path
    xyz: Sequence[float] = (0.0, 0.0, 0.0)
    rpy: Sequence[float] = (0.0, 0.0, 0.0)
    prefix: str | None = None
    tip: str | None = None
    fix: Sequence[str] | None = None


@dataclass(frozen=True)
class BoxSatellite:
    """A box-shaped satellite: one link whose frame is at its centre of mass.

    Attributes:
        mass: Mass [kg].
        size: Edge lengths along x, y, z [m].
        inertia: ``(ixx, iyy, izz)`` or ``(ixx, iyy, izz, ixy, ixz, iyz)`` about the CoM
            [kg·m²]; default: the solid box, ``m (b² + c²) / 12`` etc.
        name: Name of the link.
    """

    mass: float
    size: Sequence[float]
    inertia: Sequence[float] | None = None
    name: str = "satellite"

    def __post_init__(self) -> None:
        if isinstance(self.mass, bool) or not isinstance(self.mass, (int, float, np.integer,
                                                                     np.floating)):
            raise MountError(f"satellite box: mass must be a number [kg], got {self.mass!r}")
        for key in ("size", "inertia"):
            value = getattr(self, key)
            if value is None and key == "inertia":
                continue
            if isinstance(value, (str, bytes)) or not all(
                    isinstance(v, (int, float, np.integer, np.floating))
                    and not isinstance(v, bool) for v in np.ravel(np.asarray(value, dtype=object))):
                raise MountError(f"satellite box: {key} must be numbers, got {value!r}")
        if not (isinstance(self.name, str) and self.name.strip()):
            raise MountError(f"satellite box: name must be a link name (a string), got "
                             f"{self.name!r}")
        self.tensor()  # the values: mass > 0, sizes > 0, a physical tensor

    def tensor(self) -> np.ndarray:
        """The inertia tensor [kg·m²] (checked)."""
        if not (np.isfinite(self.mass) and self.mass > 0):
            raise MountError(f"satellite box: mass must be a finite number > 0, got {self.mass}")
        size = np.asarray(self.size, dtype=float)
        if size.shape != (3,) or not (np.isfinite(size).all() and (size > 0).all()):
            raise MountError(f"satellite box: size must be 3 finite numbers > 0 (x y z [m]), "
                             f"got {list(self.size)}")
        if self.inertia is None:
            a, b, c = size
            return np.diag([b * b + c * c, a * a + c * c, a * a + b * b]) * self.mass / 12.0
        values = np.asarray(self.inertia, dtype=float)
        if values.shape not in ((3,), (6,)) or not np.isfinite(values).all():
            raise MountError("satellite box: inertia must be 3 numbers (ixx iyy izz) or 6 "
                             f"(ixx iyy izz ixy ixz iyz) [kg·m²], got {list(self.inertia)}")
        ixx, iyy, izz = values[:3]
        ixy, ixz, iyz = values[3:] if values.size == 6 else (0.0, 0.0, 0.0)
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        try:
            check_mass_inertia("satellite box: inertia", float(self.mass), tensor)
        except ModelError as exc:
            raise MountError(str(exc)) from None
        return tensor


@dataclass
class MountedArm:
    """What :func:`mount` did with one arm (for the report and the README)."""

    prefix: str
    source: str
    path: Path
    dof: int
    joints: list[str]
    fixed: list[str]
    base_link: str
    tip_link: str
    ee_frame: str


@dataclass
class MountReport:
    """The result of :func:`mount`: the file written and what is in it."""

    path: Path
    name: str
    arms: list[MountedArm] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def summary(self) -> str:
        """Human-readable lines: one per arm, then the warnings."""
        lines = [f"wrote {self.path} ({self.name}: {len(self.arms)} arms, "
                 f"{sum(a.dof for a in self.arms)} joints)"]
        for arm in self.arms:
            fixed = f"; fixed: {', '.join(arm.fixed)}" if arm.fixed else ""
            lines.append(f"  {arm.prefix}: {arm.source}, {arm.dof} DOF, base "
                         f"{arm.base_link}, end-effector {arm.ee_frame} at {arm.tip_link}{fixed}")
        lines.extend(f"  warning: {w}" for w in self.warnings)
        return "\n".join(lines)


# -- arm structure --------------------------------------------------------------------------------
class ArmTree:
    """The link/joint tree of a URDF, read with the standard library (cheap)."""

    def __init__(self, path: Path, joints: list[dict[str, Any]], links: list[str]) -> None:
        self.path = path
        self.joints = joints
        self.links = links
        self.by_child = {j["child"]: j for j in joints}
        roots = [name for name in links if name not in self.by_child]
        if len(roots) != 1:
            raise MountError(f"{path}: expected one root link, found {', '.join(roots) or 'none'}")
        self.root = roots[0]

    @classmethod
    def read(cls, path: Path) -> ArmTree:
        """The tree of the URDF at ``path``."""
        import xml.etree.ElementTree as ET

        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as exc:
            raise MountError(f"{path}: malformed XML: {exc}") from None
        joints = []
        for j in root.findall("joint"):
            parent, child = j.find("parent"), j.find("child")
            if parent is None or child is None:
                raise MountError(f"{path}: joint '{j.get('name')}' lacks <parent> or <child>")
            joints.append({"name": j.get("name"), "type": j.get("type"),
                           "parent": parent.get("link"), "child": child.get("link"),
                           "mimic": j.find("mimic") is not None})
        return cls(path, joints, [link.get("name") or "" for link in root.findall("link")])

    def default_fixed(self) -> list[str]:
        """The movable joints whose names say gripper or finger (fixed by default)."""
        return [j["name"] for j in self.joints if j["type"] != "fixed"
                and any(w in j["name"].lower() for w in GRIPPER_WORDS)]

    def ancestors(self, link: str) -> list[dict[str, Any]]:
        """The joints from ``link`` up to the root (``link``'s parent joint first)."""
        out = []
        while link in self.by_child:
            joint = self.by_child[link]
            out.append(joint)
            link = joint["parent"]
        return out

    def chain(self, fixed: Sequence[str], label: str) -> list[dict[str, Any]]:
        """The movable joints (root to tip) once ``fixed`` are fixed; one serial chain.

        Raises:
            MountError: If they branch, if there are none, or a joint type is unsupported.
        """
        movable = [j for j in self.joints if j["type"] != "fixed" and j["name"] not in fixed]
        if not movable:
            raise MountError(f"arm '{label}' ({self.path}): no movable joint left "
                             f"(fixed: {', '.join(fixed) or 'none'})")
        for joint in movable:
            if joint["type"] not in ("revolute", "continuous", "prismatic"):
                raise MountError(
                    f"arm '{label}' ({self.path}): joint '{joint['name']}' is {joint['type']}; "
                    "arm joints must be revolute, continuous or prismatic (or fixed with fix=)")
            if joint["mimic"]:
                raise MountError(f"arm '{label}' ({self.path}): joint '{joint['name']}' mimics "
                                 "another joint, which the combined URDF cannot keep; fix it "
                                 "(fix=...)")
        names = {j["name"] for j in movable}
        depth = {j["name"]: sum(a["name"] in names for a in self.ancestors(j["child"])) - 1
                 for j in movable}
        ordered = sorted(movable, key=lambda j: depth[j["name"]])
        for k, joint in enumerate(ordered):
            before = [a["name"] for a in self.ancestors(joint["child"])[1:] if a["name"] in names]
            if depth[joint["name"]] != k or (k and before[0] != ordered[k - 1]["name"]):
                rivals = [j["name"] for j in ordered if depth[j["name"]] == depth[joint["name"]]]
                after = before[0] if before else "the root link"
                raise MountError(
                    f"arm '{label}' ({self.path}): its movable joints branch after {after} "
                    f"into {', '.join(rivals)}; a mounted arm must be one serial chain: fix the "
                    "joints of the other branches (fix=...) or choose another arm")
        return ordered


def _resolve_arm(arm: str | Path) -> tuple[Path, str]:
    """The URDF of an arm given by name or path, and its label."""
    text = str(arm)
    if Path(text).suffix.lower() == ".urdf" or "/" in text or Path(text).is_file():
        path = Path(text).expanduser()
        if not path.is_file():
            raise MountError(f"arm URDF file not found: {path}")
        return path.resolve(), text
    misnamed = _erd_misnamed()
    if text in misnamed:
        path, owners = misnamed[text]
        kin = sorted(p.name for p in path.parent.glob("*.urdf")
                     if p.stem.lower().startswith(text.lower()))
        files = f"; {path.parent} has {', '.join(kin)}" if kin else ""
        raise MountError(
            f"arm '{text}': example-robot-data's loader of that name reads {path.name}, the "
            f"file of {', '.join(repr(o) for o in owners)}, so it would not be a {text}; "
            f"give the arm's URDF file path instead{files}")
    urdfs = _erd_urdfs()
    if text not in urdfs:
        raise UnknownArm(text, available_arms())
    return urdfs[text], f"example-robot-data '{text}'"


def _check_pose(values: Sequence[float], what: str) -> np.ndarray:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise MountError(f"{what}: expected 3 numbers, got {values!r}") from None
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise MountError(f"{what}: expected 3 finite numbers, got {list(np.ravel(values))}")
    return arr


def _transform(xyz: np.ndarray, rpy: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    out = np.eye(4)
    out[:3, :3] = pin.rpy.rpyToMatrix(rpy)
    out[:3, 3] = xyz
    return out


def _rewrite_meshes(links: list[Any], source_dir: Path, out_dir: Path) -> None:
    """Relative mesh paths of ``source_dir`` become relative to ``out_dir``."""
    for link in links:
        for element in [*link.visuals, *link.collisions]:
            mesh = element.geometry.mesh if element.geometry is not None else None
            if mesh is None or not mesh.filename:
                continue
            name = mesh.filename
            if name.startswith(("package://", "file://")) or os.path.isabs(name):
                continue
            mesh.filename = Path(os.path.relpath(source_dir / name, out_dir)).as_posix()


def _load_yourdfpy(path: Path) -> Any:
    """Load a URDF with yourdfpy, mesh names kept as written (no look-ups, no logging)."""
    import logging

    import yourdfpy

    logger = logging.getLogger("yourdfpy")
    level = logger.level
    logger.setLevel(logging.CRITICAL)  # spacerobot checks the meshes itself
    try:
        return yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=False,
                                  build_collision_scene_graph=False,
                                  filename_handler=yourdfpy.filename_handler_null)
    finally:
        logger.setLevel(level)


def _box_robot(box: BoxSatellite) -> Any:
    import yourdfpy as y

    tensor = box.tensor()
    if not _NAME.match(box.name) or not box.name:
        raise MountError(f"satellite box: name '{box.name}' must be letters, digits, _ . -")
    size = np.asarray(box.size, dtype=float)
    material = y.Material(name=f"{box.name}_grey", color=y.Color(rgba=np.array(
        [0.6, 0.6, 0.65, 1.0])))
    link = y.Link(
        name=box.name,
        inertial=y.Inertial(origin=np.eye(4), mass=float(box.mass), inertia=tensor),
        visuals=[y.Visual(name=f"{box.name}_box", origin=np.eye(4),
                          geometry=y.Geometry(box=y.Box(size=size)),
                          material=y.Material(name=material.name))],
        collisions=[y.Collision(name=f"{box.name}_box", origin=np.eye(4),
                                geometry=y.Geometry(box=y.Box(size=size)))])
    return y.Robot(name="satellite", links=[link], joints=[], materials=[material])


def _prefixed_arm(spec: ArmMount, prefix: str, index: int, out_dir: Path,
                  package_dirs: Sequence[str | Path] | None) -> tuple[Any, MountedArm, list[str]]:
    """The arm's yourdfpy robot with prefixed names, fixed grippers and an ``ee`` link."""
    import yourdfpy as y

    from .robot import load_robot_checks

    where = f"arm {index} ({spec.arm})"
    path, label = _resolve_arm(spec.arm)
    notes = load_robot_checks(path, package_dirs)
    tree = ArmTree.read(path)
    joint_names = [j["name"] for j in tree.joints]
    if spec.fix is None:
        fixed = tree.default_fixed()
    else:
        fixed = [str(name) for name in spec.fix]
        unknown = [n for n in fixed if n not in joint_names]
        if unknown:
            raise MountError(f"{where}: fix: no joint named {', '.join(unknown)}; joints: "
                             f"{', '.join(joint_names)}")
    chain = tree.chain(fixed, str(spec.arm))
    tip = spec.tip if spec.tip is not None else chain[-1]["child"]
    if tip not in tree.links:
        raise MountError(f"{where}: tip link '{tip}' is not a link of {path.name}; links: "
                         f"{', '.join(tree.links)}")
    if chain[-1]["child"] != tip and chain[-1] not in tree.ancestors(tip):
        raise MountError(f"{where}: tip link '{tip}' is not beyond the last movable joint "
                         f"'{chain[-1]['name']}'; choose a link at the end of the chain")
    urdf = _load_yourdfpy(path)
    robot = copy.deepcopy(urdf.robot)
    _rewrite_meshes(robot.links, path.parent, out_dir)
    for link in robot.links:
        link.name = prefix + link.name
        for element in [*link.visuals, *link.collisions]:
            if getattr(element, "name", None):
                element.name = prefix + element.name
            material = getattr(element, "material", None)
            if material is not None and material.name:
                material.name = prefix + material.name
    for material in robot.materials:
        material.name = prefix + material.name
    for joint in robot.joints:
        if joint.name in fixed:
            joint.type = "fixed"
            joint.axis = None
            joint.limit = None
            joint.dynamics = None
            joint.mimic = None
        joint.name = prefix + joint.name
        joint.parent = prefix + joint.parent
        joint.child = prefix + joint.child
        joint.safety_controller = None
        joint.calibration = None
    ee = f"{prefix}ee"
    robot.links.append(y.Link(name=ee))
    robot.joints.append(y.Joint(name=f"{ee}_joint", type="fixed", parent=prefix + tip,
                                child=ee, origin=np.eye(4)))
    info = MountedArm(prefix=prefix, source=label, path=path, dof=len(chain),
                      joints=[prefix + j["name"] for j in chain], fixed=fixed,
                      base_link=prefix + tree.root, tip_link=prefix + tip, ee_frame=ee)
    return robot, info, notes


def mount(out: str | Path, satellite: BoxSatellite | str | Path, arms: Sequence[ArmMount],
          name: str | None = None, package_dirs: Sequence[str | Path] | None = None,
          comment: str | None = None) -> MountReport:
    """Mount arms on a satellite and write the combined URDF to ``out``.

    Args:
        out: Output URDF file (its folder is created if needed).
        satellite: A :class:`BoxSatellite`, or the path of a satellite URDF (its root link
            becomes the robot's root).
        arms: The arms and their mounting poses.
        name: The robot's name (default: the output file's stem).
        package_dirs: Folders for ``package://`` meshes of the input URDFs (checked only;
            example-robot-data's is always searched).
        comment: A line added to the comment at the top of the file (which says what was
            mounted where).

    Returns:
        What was written (:meth:`MountReport.summary` prints it).

    Raises:
        MountError: On any bad input (unknown arm, bad pose, duplicate prefix, missing
            file, an arm that is not a serial chain, a name clash), naming it.
        UnknownArm: For an arm name example-robot-data does not ship (lists the arms).
    """
    import yourdfpy as y
    from lxml import etree

    out = Path(out)
    if out.suffix.lower() != ".urdf":
        raise MountError(f"output file {out}: must be a .urdf file")
    check_writable_target(out, parents=True, error=MountError)  # before the work
    if not arms:
        raise MountError("no arm given; mount at least one arm")
    out_dir = out.resolve().parent
    robot_name = name or out.stem
    if not _NAME.match(robot_name) or not robot_name:
        raise MountError(f"robot name '{robot_name}' must be letters, digits, _ . -")

    notes: list[str] = []
    if isinstance(satellite, BoxSatellite):
        base = _box_robot(satellite)
    else:
        from .robot import load_robot_checks

        sat_path = Path(satellite).expanduser()
        if not sat_path.is_file():
            raise MountError(f"satellite URDF file not found: {sat_path}")
        notes += load_robot_checks(sat_path, package_dirs)
        base = copy.deepcopy(_load_yourdfpy(sat_path).robot)
        _rewrite_meshes(base.links, sat_path.resolve().parent, out_dir)
    sat_root = ArmTree(Path(str(satellite)), [
        {"name": j.name, "type": j.type, "parent": j.parent, "child": j.child, "mimic": False}
        for j in base.joints], [link.name for link in base.links]).root

    prefixes: list[str] = []
    for i, spec in enumerate(arms, start=1):
        prefix = spec.prefix if spec.prefix is not None else f"arm{i}_"
        if not _NAME.match(prefix):
            raise MountError(f"arm {i} ({spec.arm}): prefix '{prefix}' must be letters, "
                             "digits, _ . -")
        if prefix in prefixes:
            raise MountError(f"arm {i} ({spec.arm}): prefix '{prefix}' is already used by arm "
                             f"{prefixes.index(prefix) + 1}; each arm needs its own prefix")
        prefixes.append(prefix)

    combined = y.Robot(name=robot_name, links=list(base.links), joints=list(base.joints),
                       materials=list(base.materials))
    report = MountReport(path=out, name=robot_name)
    for i, (spec, prefix) in enumerate(zip(arms, prefixes), start=1):
        xyz = _check_pose(spec.xyz, f"arm {i} ({spec.arm}): mounting position xyz [m]")
        rpy = _check_pose(spec.rpy, f"arm {i} ({spec.arm}): mounting rotation rpy [rad]")
        arm_robot, info, arm_notes = _prefixed_arm(spec, prefix, i, out_dir, package_dirs)
        combined.links += arm_robot.links
        combined.joints += arm_robot.joints
        combined.joints.append(y.Joint(name=f"{prefix}mount", type="fixed", parent=sat_root,
                                       child=info.base_link, origin=_transform(xyz, rpy)))
        combined.materials += arm_robot.materials
        report.arms.append(info)
        notes += arm_notes
    for kind, items in (("link", combined.links), ("joint", combined.joints),
                        ("material", combined.materials)):
        seen: set[str] = set()
        for item in items:
            if item.name in seen:
                raise MountError(f"name clash: two {kind}s are named '{item.name}' in the "
                                 "combined robot; choose other prefixes")
            seen.add(item.name)

    lines = [f"{robot_name}: made by spacerobot mount (spacerobot.mount); do not edit, "
             "re-run the command in the README instead.",
             f"satellite: {_satellite_label(satellite)}"]
    for spec, info in zip(arms, report.arms):
        fixed = ", ".join(info.fixed) or "none"
        lines.append(f"{info.prefix}: {info.source}, xyz {_numbers(spec.xyz)} m, rpy "
                     f"{_numbers(spec.rpy)} rad on {sat_root}; {info.dof} DOF; end-effector "
                     f"{info.ee_frame} at {info.tip_link}; fixed joints: {fixed}")
    if comment:
        lines.append(comment)
    tree = y.URDF(robot=combined, build_scene_graph=False, load_meshes=False,
                  filename_handler=y.filename_handler_null).write_xml()
    root = tree.getroot()
    text_lines = "\n".join("  " + _comment_safe(line) for line in lines)
    root.insert(0, etree.Comment("\n" + text_lines + "\n"))
    text = etree.tostring(root, xml_declaration=True, pretty_print=True, encoding="utf-8")
    report.warnings = notes
    _write_checked(out, text, package_dirs)
    return report


def _numbers(values: Sequence[float]) -> str:
    return "(" + ", ".join(f"{float(v):g}" for v in values) + ")"


def _satellite_label(satellite: BoxSatellite | str | Path) -> str:
    if isinstance(satellite, BoxSatellite):
        inertia = ("solid box" if satellite.inertia is None
                   else "inertia " + _numbers(satellite.inertia) + " kg·m²")
        return (f"box '{satellite.name}', {float(satellite.mass):g} kg, size "
                f"{_numbers(satellite.size)} m, {inertia}")
    return f"URDF {satellite}"


def _comment_safe(line: str) -> str:
    """A line that an XML comment can hold (no ``--``, no trailing ``-``)."""
    while "--" in line:
        line = line.replace("--", "- -")
    return line + " " if line.endswith("-") else line


def _write_checked(out: Path, text: bytes, package_dirs: Sequence[str | Path] | None) -> None:
    """Write ``text`` to ``out`` atomically after Pinocchio and yourdfpy have loaded it."""
    from .robot import load_robot

    check_writable_target(out, parents=True, error=MountError)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MountError(f"output file {out}: cannot create its folder "
                         f"({exc.strerror or exc})") from exc
    with atomic_path(out, error=MountError) as tmp:
        with open(tmp, "xb") as handle:
            handle.write(text)
        try:
            with warnings.catch_warnings():  # said by the report, not of a temporary file
                warnings.simplefilter("ignore", SpaceRobotWarning)
                load_robot(tmp, package_dirs)
            again = _load_yourdfpy(tmp)
        except SpaceRobotError as exc:
            raise MountError(f"the combined URDF does not load: {exc}") from exc
        if not again.validate():
            raise MountError("the combined URDF does not pass yourdfpy's validation: "
                             + "; ".join(map(str, again.errors)))
