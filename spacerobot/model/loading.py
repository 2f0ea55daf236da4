"""Loading a URDF (or xacro) file as a free-floating robot.

The file is checked and reviewed (:mod:`spacerobot.model.urdf`: every problem at once, what is
assumed said once), the assumptions are applied to its XML, Pinocchio builds the model with
a free-flyer root joint from that text, and :class:`~spacerobot.model.robot.Robot` finds the arms.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile
import warnings as _warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import ModelError, SpaceRobotWarning
from .description import check_description_size, expand_description, package_search_dirs
from .urdf import (
    ASSUMED,
    ERROR,
    INFO,
    MAX_LINKS,
    MAX_MOVING_JOINTS,
    MOVING_JOINT_TYPES,
    NOTE,
    problems_error,
    review_urdf,
)

if TYPE_CHECKING:
    from .robot import Robot

#: Folder of the models shipped with spacerobot (top-level ``models/`` in a checkout,
#: ``spacerobot/models`` in an installed wheel).
_MODEL_DIRS = (
    Path(__file__).resolve().parents[1] / "models",
    Path(__file__).resolve().parents[2] / "models",
)


def models_dir() -> Path:
    """Return the folder holding the built-in robot models.

    Raises:
        ModelError: If no models folder is found next to the package.
    """
    for folder in _MODEL_DIRS:
        if folder.is_dir():
            return folder
    looked = ", ".join(map(str, _MODEL_DIRS))
    raise ModelError(f"built-in models folder not found; looked in {looked}")


def builtin_models() -> dict[str, Path]:
    """Map each built-in model name (its folder) to its URDF file."""
    found = {}
    for folder in sorted(models_dir().iterdir()):
        urdfs = sorted(folder.glob("*.urdf")) if folder.is_dir() else []
        if urdfs:
            found[folder.name] = urdfs[0]
    return found


@contextlib.contextmanager
def _captured_stderr() -> Iterator[list[str]]:
    """Capture what C/C++ code writes to file descriptor 2 (urdfdom prints its errors)."""
    sys.stderr.flush()
    saved = os.dup(2)
    box: list[str] = []
    with tempfile.TemporaryFile() as tmp:
        os.dup2(tmp.fileno(), 2)
        try:
            yield box
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            box.append(tmp.read().decode("utf-8", "replace"))


def _check_urdf_tree(path: Path, root: ET.Element) -> None:
    """The structural checks of urdfdom, with messages that say what is wrong and where.

    Raises:
        ModelError: Listing every structural problem of the file.
    """
    links = [link.get("name") or "" for link in root.findall("link")]
    if not links:
        raise ModelError(f"{path}: not a usable URDF: no <link> element")
    if len(links) > MAX_LINKS:
        raise ModelError(f"{path}: {len(links)} links; robots of at most {MAX_LINKS} links "
                         "are loaded")
    moving = sum(j.get("type") in MOVING_JOINT_TYPES for j in root.findall("joint"))
    if moving > MAX_MOVING_JOINTS:
        raise ModelError(f"{path}: {moving} revolute, continuous or prismatic joints; robots "
                         f"of at most {MAX_MOVING_JOINTS} are loaded (Pinocchio's data of one "
                         "state grows with the cube of the joint count: ~165 MB at "
                         f"{MAX_MOVING_JOINTS})")
    problems: list[str] = []
    seen: set[str] = set()
    for k, name in enumerate(links):
        if not name:
            problems.append(f"<link> number {k + 1} has no name")
        elif name in seen:
            problems.append(f"link '{name}' is defined twice")
        seen.add(name)
    parent_of: dict[str, str] = {}
    joints: set[str] = set()
    for k, joint in enumerate(root.findall("joint")):
        name = joint.get("name") or ""
        if not name:
            problems.append(f"<joint> number {k + 1} has no name")
            continue
        if name in joints:
            problems.append(f"joint '{name}' is defined twice")
        joints.add(name)
        ends = {}
        for tag in ("parent", "child"):
            element = joint.find(tag)
            link = element.get("link") if element is not None else None
            if not link:
                problems.append(f"joint '{name}': <{tag} link=\"...\"/> missing")
            elif link not in seen:
                problems.append(f"joint '{name}': {tag} link '{link}' is not defined; "
                                f"links: {', '.join(links)}")
            else:
                ends[tag] = link
        if "child" not in ends:
            continue
        if ends["child"] in parent_of:
            problems.append(f"link '{ends['child']}' is the child of two joints "
                            f"('{parent_of[ends['child']]}' and '{name}')")
        parent_of[ends["child"]] = name
    if not problems:
        roots = [name for name in links if name not in parent_of]
        if len(roots) != 1:
            found = ", ".join(roots) if roots else "none (the joints form a loop)"
            problems.append(f"a URDF needs exactly one root link; found {found}")
    if problems:
        raise problems_error(path, [f"{path}: {p}" for p in problems])


def _urdfdom_message(text: str) -> str:
    """The messages urdfdom printed, on one line, without the C++ source locations."""
    text = re.sub(r"\s*at line \d+ in \S+", "", " ".join(text.split()))
    return "; ".join(p.strip() for p in re.split(r"\b(?:Error|Warning):", text) if p.strip())


def _build(path: Path, xml: str) -> pin.Model:
    """Pinocchio's model of a URDF text (free-flyer root); urdfdom's complaints are errors."""
    try:
        with _captured_stderr() as printed:
            model = pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
    except (ValueError, RuntimeError) as exc:
        detail = _urdfdom_message(printed[0] if printed else "") or " ".join(str(exc).split())
        raise ModelError(f"{path}: invalid URDF: {detail}") from exc
    said = printed[0] if printed else ""
    if "Could not parse" in said or "Error:" in said:  # urdfdom skipped part of the file
        detail = _urdfdom_message(said) or " ".join(said.split())
        raise ModelError(f"{path}: invalid URDF: {detail}")
    if said.strip():  # warnings of a model that loaded: pass them on
        sys.stderr.write(said)
    return model


def _inert_joints(model: pin.Model) -> list[int]:
    """Joints (1 DOF, beyond the root) whose motion moves no inertia (CRBA diagonal zero)."""
    data = model.createData()
    mass_matrix = pin.crba(model, data, pin.neutral(model))
    total = float(sum(inertia.mass for inertia in model.inertias))
    if not np.isfinite(mass_matrix).all():
        return []  # the Robot's own check says so
    return [jid for jid in range(2, model.njoints) if model.joints[jid].nv == 1
            and not mass_matrix[model.joints[jid].idx_v, model.joints[jid].idx_v]
            > 1e-12 * max(1.0, total)]


@dataclass
class _Loaded:
    model: pin.Model
    warnings: list[str]
    facts: list[str]
    planar: dict[str, np.ndarray]
    xml: str


def _checked_model(path: Path, package_dirs: Sequence[str | Path] | None, strict: bool = False,
                   base: str | None = None, text: str | None = None,
                   satellite: bool = True) -> _Loaded:
    """Review a URDF, apply what it assumes and build its Pinocchio model (free-flyer root).

    Raises:
        ModelError: Listing every problem of the file (with ``strict``: every assumption
            too), each with its line and fix.
    """
    from lxml import etree

    if text is None:
        if not path.is_file():
            raise ModelError(f"{path}: URDF file not found")
        check_description_size(path, path.stat().st_size)
        text = path.read_text(encoding="utf-8", errors="replace")
    else:
        check_description_size(path, len(text.encode("utf-8")))
    try:
        tree_root = ET.fromstring(text)
    except ET.ParseError as exc:
        line, column = exc.position
        raise ModelError(f"{path}: malformed XML at line {line}, column {column}") from exc
    if tree_root.tag != "robot":
        raise ModelError(f"{path}: not a URDF (root element is <{tree_root.tag}>, expected "
                         "<robot>)")
    _check_urdf_tree(path, tree_root)
    try:
        root = etree.fromstring(text.encode("utf-8"), etree.XMLParser(remove_blank_text=True))
    except etree.XMLSyntaxError as exc:  # pragma: no cover - ElementTree read it
        raise ModelError(f"{path}: malformed XML: {exc}") from None
    etree.strip_tags(root, etree.Comment)
    review = review_urdf(path, root, package_dirs, base, satellite)
    if review.of(ERROR):
        raise problems_error(path, review.of(ERROR, ASSUMED) if strict else review.of(ERROR),
                             strict)

    def built() -> tuple[pin.Model, str]:
        text = etree.tostring(root, encoding="unicode")
        model = _build(path, text)
        _set_limits(model, review.limits)
        return model, text

    model, text = built()
    inert = _inert_joints(model)
    if inert:
        joints = {e.get("name"): e for e in root.findall("joint")}
        groups: dict[int, list[int]] = {}  # by the chain that leaves the root body
        for jid in inert:
            top = jid
            while model.parents[top] > 1:
                top = model.parents[top]
            groups.setdefault(top, []).append(jid)
        for members in groups.values():
            names = [model.names[j] for j in members]
            element = joints[names[0]]
            more = ("" if len(names) == 1 else f", as do {len(names) - 1} more joints of its "
                    f"chain ({', '.join(repr(n) for n in names[1:])})")
            review.add(element, "joint", names[0], ASSUMED,
                       f"moves no inertia (the links beyond it have no mass or inertia){more}",
                       "fixed at 0, as spacerobot mount does with grippers",
                       "give the links beyond it inertial properties, or make the joint fixed")
            for name in names:
                joints[name].set("type", "fixed")
        model, text = built()
    if strict and review.of(ASSUMED):
        raise problems_error(path, review.of(ASSUMED), strict=True)
    notes = [f.warning(path) for f in review.of(NOTE, ASSUMED)]
    facts = [f.warning(path) for f in review.of(INFO)]
    return _Loaded(model, notes, facts, review.planar, text)


#: URDF limit -> (the Pinocchio model's vector, indexed by q or by v).
_LIMIT_VECTORS = {"lower": ("lowerPositionLimit", "q"), "upper": ("upperPositionLimit", "q"),
                  "effort": ("effortLimit", "v"), "velocity": ("velocityLimit", "v")}


def _set_limits(model: pin.Model, limits: dict[str, dict[str, float]]) -> None:
    """Put the limits the review assumed (±inf for "unlimited") on the built model."""
    vectors = {attr: getattr(model, attr).copy() for attr, _ in _LIMIT_VECTORS.values()}
    for name, given in limits.items():
        if not model.existJointName(name):
            continue
        joint = model.joints[model.getJointId(name)]
        for key, value in given.items():
            attr, index = _LIMIT_VECTORS[key]
            if index == "q" and joint.nq != 1:  # a continuous joint has no position limits
                continue
            vectors[attr][joint.idx_q if index == "q" else joint.idx_v] = value
    for attr, vector in vectors.items():
        setattr(model, attr, vector)


def load_robot_checks(urdf: str | Path, package_dirs: Sequence[str | Path] | None = None,
                      strict: bool = False) -> list[str]:
    """Run the checks of :func:`load_robot` on any URDF (e.g. an arm alone); return warnings.

    No satellite is chosen: the file's root stays its root (an arm's base is not one).

    Raises:
        ModelError: As :func:`load_robot`, except for the space-robot checks (satellite
            mass, arms).
    """
    loaded = _checked_model(Path(urdf), package_dirs, strict, satellite=False)
    return loaded.warnings + loaded.facts


def resolve_urdf(urdf: str | Path) -> Path:
    """The file of a URDF path or a built-in model name.

    Raises:
        ModelError: If neither names a file.
    """
    models = builtin_models() if not Path(urdf).suffix else {}
    path = models[str(urdf)] if str(urdf) in models else Path(urdf)
    if not path.is_file():
        hint = f"; built-in models: {', '.join(builtin_models())}" if not Path(urdf).suffix else ""
        raise ModelError(f"{path}: URDF file not found{hint}")
    return path


def load_robot(urdf: str | Path, package_dirs: Sequence[str | Path] | None = None, *,
               base: str | None = None, strict: bool = False,
               xacro_args: dict[str, str] | None = None) -> Robot:
    """Load a URDF (or xacro) file as a free-floating robot (free-flyer root, gravity zero).

    What the dynamics can use is loaded, and every assumption made on the way is said once
    as a :class:`~spacerobot.errors.SpaceRobotWarning` (and kept in ``Robot.warnings``):
    a zero mass with an inertia tensor, a planar-only inertia (the robot is then planar),
    a revolute or prismatic joint without ``<limit>`` bounds (unlimited), an inertia tensor
    no rigid body has (the nearest physical one is used), a joint that moves no inertia
    (fixed at 0), a massless root link (the satellite is the first link with mass below
    it), a mesh that cannot be found.

    Args:
        urdf: Path of the URDF or ``.xacro`` file, or the name of a built-in model (see
            :func:`builtin_models`).
        package_dirs: Folders that contain the packages named by ``package://`` paths
            (then ``ROS_PACKAGE_PATH``, then example-robot-data's share folder).
        base: The satellite link (default: the root link, or the first link with mass
            below a massless root). It must be joined to the root by fixed joints.
        strict: Refuse the file instead of assuming anything (every problem listed).
        xacro_args: Arguments of a ``.xacro`` file, ``{name: value}``.

    Raises:
        ModelError: If the file is missing, is not well-formed XML, is not a valid URDF,
            or has a problem no assumption can fix (all listed, each with its line).
    """
    from .robot import Robot

    path = resolve_urdf(urdf)
    text, xacro_notes = None, []
    if path.suffix == ".xacro" or xacro_args:
        text, xacro_notes = expand_description(path, xacro_args, package_search_dirs(package_dirs))
    loaded = _checked_model(path, package_dirs, strict, base, text)
    robot = Robot(loaded.model, source=path.resolve(), warnings=xacro_notes + loaded.warnings,
                  package_dirs=package_search_dirs(package_dirs), planar_links=loaded.planar,
                  urdf_xml=loaded.xml)
    robot.facts = loaded.facts
    for line in robot.warnings:
        _warnings.warn(line, SpaceRobotWarning, stacklevel=2)
    return robot


@dataclass(frozen=True)
class RobotOptions:
    """How a scenario's robot file is loaded (the options of :func:`load_robot`).

    Attributes:
        base: The satellite link, or ``None`` for the default choice.
        strict: Refuse the file rather than assume anything.
        package_dirs: Folders holding the packages of ``package://`` paths.
        xacro_args: Arguments of a ``.xacro`` file, as ``(name, value)`` pairs.
    """

    base: str | None = None
    strict: bool = False
    package_dirs: tuple[str, ...] = ()
    xacro_args: tuple[tuple[str, str], ...] = ()

    def load(self, urdf: str | Path) -> Robot:
        """:func:`load_robot` with these options."""
        return load_robot(urdf, list(self.package_dirs) or None, base=self.base,
                          strict=self.strict, xacro_args=dict(self.xacro_args) or None)

    def merged(self, other: RobotOptions) -> RobotOptions:
        """These options with what ``other`` sets on top (e.g. command-line flags)."""
        return RobotOptions(
            base=other.base if other.base is not None else self.base,
            strict=self.strict or other.strict,
            package_dirs=(*other.package_dirs, *self.package_dirs),
            xacro_args=tuple({**dict(self.xacro_args), **dict(other.xacro_args)}.items()))

    def to_dict(self) -> dict[str, object]:
        """The options as a scenario's ``[robot_options]`` table (empty when defaults)."""
        out = {"base": self.base, "strict": True if self.strict else None,
               "package_dirs": list(self.package_dirs) or None,
               "xacro_args": dict(self.xacro_args) or None}
        return {key: value for key, value in out.items() if value is not None}

