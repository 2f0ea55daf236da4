"""The review of a real URDF before it becomes a robot: every link and joint, at once.

What Pinocchio (urdfdom) accepts is not always usable for dynamics, and much that it
refuses is usable. :func:`review_urdf` reads the file's XML (lxml, so that every finding
carries the line of its element) and records a :class:`Finding` for each thing it finds,
with what spacerobot does about it and how to fix the file:

* errors no assumption can fix: values that are not numbers, incomplete inertials, a
  negative mass, a zero joint axis, a floating joint inside the robot, yourdfpy's
  validation problems;
* assumptions (warnings; ``strict`` refuses them), applied to the element tree: zero mass
  with an inertia tensor (kept), a planar-only tensor (the robot is planar: placeholders),
  a tensor no rigid body has (the nearest physical one), missing ``<limit>`` values
  (unlimited), a massless root link (the satellite is chosen below it and the file
  re-rooted there);
* notes: a point mass (a fact, listed by ``spacerobot info``), a mesh that cannot be found
  (viewing needs it, the dynamics do not).

Mesh references resolve relative to the URDF's folder, as ``file://`` or absolute paths,
or as ``package://NAME/...`` in the package folders (:func:`package_dirs_for`).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import NUMBER_TEXT
from ..errors import ModelError
from .description import erd_share_dir, resolve_package_uri  # noqa: F401 (erd_share_dir: here too)
from .description import package_search_dirs as package_dirs_for

#: Relative tolerance of the triangle inequality and positive semi-definiteness checks.
INERTIA_RTOL = 1e-9
#: Most links a loaded URDF may have (example-robot-data's largest, tiago_dual: 130).
MAX_LINKS = 1000
#: Most revolute, continuous and prismatic joints a loaded URDF may have (tiago_dual:
#: 101): the memory of Pinocchio's data grows with the cube of the degrees of freedom
#: (measured ~85 MB at 100, ~580 MB at 200, a MemoryError at 2000).
MAX_MOVING_JOINTS = 128
#: The joint types that move (one degree of freedom each).
MOVING_JOINT_TYPES = ("revolute", "continuous", "prismatic")


def resolve_mesh(filename: str, urdf_dir: Path, package_dirs: Sequence[Path]) -> Path | None:
    """The file a mesh reference points at, or ``None`` if it cannot be found.

    Args:
        filename: The ``filename`` attribute of a ``<mesh>``.
        urdf_dir: Folder of the URDF file (relative paths start there).
        package_dirs: Package folders for ``package://`` paths (see
            :func:`spacerobot.model.description.resolve_package_uri`).
    """
    if filename.startswith("package://"):
        found = resolve_package_uri(filename, package_dirs)
        return found if found is not None and found.is_file() else None
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    candidate = Path(filename)
    if not candidate.is_absolute():
        candidate = urdf_dir / candidate
    return candidate if candidate.is_file() else None


# -- findings ------------------------------------------------------------------------------------
#: A fact ``spacerobot info`` lists, not an assumption (a point mass).
INFO = "info"
#: A finding the loader reports in both modes (missing meshes).
NOTE = "note"
#: Something spacerobot assumes to load the file (a warning; ``strict`` refuses it).
ASSUMED = "assumed"
#: A problem no assumption can fix (an error in both modes).
ERROR = "error"


@dataclass(frozen=True)
class Finding:
    """One thing the loader found in a URDF: where, what, what it does, how to fix it.

    Attributes:
        kind: ``"link"``, ``"joint"`` or ``"robot"``.
        name: The link's or joint's name (the robot's for ``"robot"``).
        line: Line of the element in the file, if known.
        found: What was found.
        action: What spacerobot does with it when it loads the file.
        fix: How to change the file so that nothing needs assuming.
        severity: :data:`INFO`, :data:`NOTE`, :data:`ASSUMED` or :data:`ERROR`.
    """

    kind: str
    name: str
    line: int | None
    found: str
    action: str = ""
    fix: str = ""
    severity: str = ASSUMED

    def where(self, path: Path | str) -> str:
        """``FILE: link 'x' (line N)``."""
        line = f" (line {self.line})" if self.line else ""
        label = f"{self.kind} '{self.name}'" if self.kind != "robot" else "robot"
        return f"{path}: {label}{line}"

    def warning(self, path: Path | str) -> str:
        """The one-line warning: where, what was found, what spacerobot does."""
        return f"{self.where(path)}: {self.found}" + (f": {self.action}" if self.action else "")

    def problem(self, path: Path | str) -> str:
        """The one-line problem: where, what was found, how to fix it."""
        return f"{self.where(path)}: {self.found}" + (f"; fix: {self.fix}" if self.fix else "")


def problems_error(path: Path | str, findings: Sequence[Finding | str], strict: bool = False
                   ) -> ModelError:
    """One :class:`ModelError` listing every problem (one line each, with its fix).

    A single problem is one line; several come as a count, then one line each. A problem
    given as text is its line.
    """
    lines = [f if isinstance(f, str) else f.problem(path) for f in findings]
    if len(lines) == 1:
        error = ModelError(lines[0])
    else:
        mode = " (strict: nothing is assumed)" if strict else ""
        error = ModelError(f"{path}: {len(lines)} problems{mode}:\n"
                           + "\n".join(f"  {line}" for line in lines))
    error.problems = list(lines)  # type: ignore[attr-defined]
    return error


def _line(element: Any) -> int | None:
    return getattr(element, "sourceline", None)


#: A number as URDF parsers read it (Python's float() also takes "1_0" or other digits).
_NUMBER = NUMBER_TEXT


def _floats(text: str | None, count: int, what: str) -> np.ndarray:
    if text is None:
        raise ValueError(f"{what} missing")
    parts = text.split()
    expected = "a number" if count == 1 else f"{count} numbers"
    if not all(_NUMBER.match(p) for p in parts):
        raise ValueError(f"{what} = '{text}' is not {expected}")
    try:
        values = np.array([float(p) for p in parts])
    except ValueError:
        raise ValueError(f"{what} = '{text}' is not {expected}") from None
    if values.shape != (count,):
        raise ValueError(f"{what} = '{text}' is not {expected}")
    if not np.isfinite(values).all():
        raise ValueError(f"{what} = '{text}' is not finite")
    return values


_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
#: Negative principal moments down to this fraction of the trace are rounding of the
#: written digits: they are clipped to zero.
ROUNDING_RTOL = 1e-6
#: A tensor whose entries are below ``mass · (this)²`` is a point mass (a radius of
#: gyration under 1 µm) [m]: its rounding-level moments are taken as zero.
POINT_MASS_GYRATION = 1e-6


def _tensor(values: dict[str, float]) -> np.ndarray:
    return np.array([[values["ixx"], values["ixy"], values["ixz"]],
                     [values["ixy"], values["iyy"], values["iyz"]],
                     [values["ixz"], values["iyz"], values["izz"]]])


def nearest_physical_inertia(tensor: np.ndarray) -> np.ndarray:
    """The nearest tensor [kg·m²] that a rigid body can have (same principal axes).

    Negative principal moments are clipped to zero; then, if the largest exceeds the sum
    of the other two, the three are moved by the same amount towards equality (the
    Euclidean projection onto ``I3 <= I1 + I2``).
    """
    moments, axes = np.linalg.eigh(tensor)
    moments = np.maximum(moments, 0.0)
    excess = moments[2] - moments[0] - moments[1]
    if excess > 0:
        moments = moments + np.array([1.0, 1.0, -1.0]) * excess / 3.0
    return (axes * moments) @ axes.T


def _moments_text(moments: np.ndarray) -> str:
    return ", ".join(f"{m:.6g}" for m in moments)


def review_mass_inertia(mass: float, tensor: np.ndarray, total_mass: float | None = None
                        ) -> tuple[list[tuple[str, str, str, str]], np.ndarray | None, int | None]:
    """Review a mass [kg] and inertia tensor [kg·m²] about the CoM.

    Returns:
        ``(issues, repaired, planar_axis)``: issues as ``(severity, found, action, fix)``;
        the tensor to use instead (or ``None`` to keep it); the inertial-frame axis (0, 1,
        2) of a planar-only tensor (or ``None``).
    """
    issues: list[tuple[str, str, str, str]] = []
    diag = np.diag(tensor)
    if mass < 0:
        return [(ERROR, f"negative mass {mass:g} kg", "", "give the mass in kg, ≥ 0")], None, None
    scale = float(np.abs(tensor).max())
    tol = INERTIA_RTOL * scale
    shown = f"ixx {diag[0]:g}, iyy {diag[1]:g}, izz {diag[2]:g} kg·m²"
    if mass == 0:
        if scale > 0:
            issues.append((ASSUMED, f"zero mass with a nonzero inertia tensor ({shown})", "",
                           "give the link its mass, or zero the tensor (a massless link)"))
        return issues, None, None
    if scale <= POINT_MASS_GYRATION ** 2 * mass:  # e.g. a tensor of 1e-35 kg·m²
        what = ("zero inertia tensor" if scale == 0 else
                f"inertia tensor of at most {scale:.3g} kg·m², taken as zero")
        return [(INFO, f"point mass ({mass:g} kg, {what})",
                 "accepted; every joint must still move some inertia", "")], (
                     None if scale == 0 else np.zeros((3, 3))), None
    off = np.abs(tensor - np.diag(diag)).max()
    big = np.flatnonzero(np.abs(diag) > tol)
    if off <= tol and big.size == 1 and diag[big[0]] > 0:
        axis = int(big[0])
        name = "ixx iyy izz".split()[axis]
        others = " and ".join(n for k, n in enumerate(("ixx", "iyy", "izz")) if k != axis)
        issues.append((ASSUMED, f"planar-only inertia (only {name} = {diag[axis]:g} kg·m²)",
                       f"the robot is planar, moving in the plane normal to the link's "
                       f"inertial {'xyz'[axis]} axis; {others} (which never enter a planar "
                       f"motion) are set to {diag[axis] / 2:g} kg·m² each",
                       f"give {others} (e.g. {diag[axis] / 2:g} kg·m² each for a thin plate)"))
        repaired = np.diag([diag[axis] if k == axis else diag[axis] / 2.0 for k in range(3)])
        return issues, repaired, axis
    moments = np.linalg.eigvalsh(tensor)
    bad_psd = moments[0] < -tol
    bad_triangle = moments[2] > moments[0] + moments[1] + tol
    if not (bad_psd or bad_triangle):
        return issues, None, None
    repaired = nearest_physical_inertia(tensor)
    used = _moments_text(np.linalg.eigvalsh(repaired))
    trace = float(np.trace(tensor))
    rounding = ROUNDING_RTOL * max(trace, scale)
    share = "" if not total_mass else f", {100 * mass / total_mass:.2g} % of the robot's mass"
    if moments[0] >= -rounding and moments[2] <= moments[0] + moments[1] + rounding:
        issues.append((ASSUMED, f"inertia tensor physical only within rounding (principal "
                       f"moments {_moments_text(moments)} kg·m²; tolerance "
                       f"{ROUNDING_RTOL:g}·trace)",
                       f"eigenvalues clipped to {used} kg·m²",
                       "write the tensor with more digits"))
    elif bad_psd:
        issues.append((ASSUMED, f"inertia tensor is not positive semi-definite on a "
                       f"{mass:g} kg link{share} (principal moments "
                       f"{_moments_text(moments)} kg·m²)",
                       f"replaced by the nearest physical tensor (principal moments {used})",
                       "check the signs of ixy, ixz, iyz (URDF wants +∫xy dm, not −)"))
    else:
        issues.append((ASSUMED, f"inertia tensor violates the triangle inequality on a "
                       f"{mass:g} kg link{share} (principal moments "
                       f"{_moments_text(moments)} kg·m²: the largest exceeds the sum of the "
                       "other two; no rigid body has it)",
                       f"replaced by the nearest physical tensor (principal moments {used})",
                       "give moments of a real body (e.g. from CAD, about the CoM)"))
    return issues, repaired, None


def check_mass_inertia(where: str, mass: float, tensor: np.ndarray) -> str | None:
    """Check a mass [kg] and inertia tensor [kg·m²] strictly; return a warning or ``None``.

    Raises:
        ModelError: If anything would have to be assumed (see :func:`review_mass_inertia`).
    """
    issues, _, _ = review_mass_inertia(mass, tensor)
    for severity, found, _action, fix in issues:
        if severity not in (INFO, NOTE):
            raise ModelError(f"{where}: {found}" + (f"; fix: {fix}" if fix else ""))
    return "; ".join(f"{where}: {found}: {action}" for _, found, action, _ in issues) or None


# -- the review of a whole file ---------------------------------------------------------------
@dataclass
class Review:
    """What :func:`review_urdf` found in a URDF and the tree it repaired.

    Attributes:
        root: The ``<robot>`` element with every assumption applied (fed to Pinocchio).
        findings: Everything found, in file order.
        limits: Per joint, the limits to set on the Pinocchio model after building it
            (``lower``, ``upper``, ``effort``, ``velocity``; ±inf for "unlimited").
        planar: Per link with a planar-only inertia: its plane normal in the link frame.
        base: The link taken as the satellite (the free-flyer's body).
    """

    root: Any
    findings: list[Finding] = field(default_factory=list)
    limits: dict[str, dict[str, float]] = field(default_factory=dict)
    planar: dict[str, np.ndarray] = field(default_factory=dict)
    base: str = ""

    def add(self, element: Any, kind: str, name: str, severity: str, found: str,
            action: str = "", fix: str = "") -> None:
        """Record a finding about ``element``."""
        self.findings.append(Finding(kind, name, _line(element), found, action, fix, severity))

    def of(self, *severities: str) -> list[Finding]:
        """The findings of these severities."""
        return [f for f in self.findings if f.severity in severities]


def _origin(element: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(xyz, rotation)`` of an element's ``<origin>`` (identity without one).

    Raises:
        ValueError: If ``xyz`` or ``rpy`` is not 3 finite numbers.
    """
    import pinocchio as pin

    origin = element.find("origin") if element is not None else None
    if origin is None:
        return np.zeros(3), np.eye(3)
    return (_floats(origin.get("xyz", "0 0 0"), 3, "<origin xyz>"),
            pin.rpy.rpyToMatrix(_floats(origin.get("rpy", "0 0 0"), 3, "<origin rpy>")))


def _set_origin(element: Any, xyz: np.ndarray, rot: np.ndarray) -> None:
    import pinocchio as pin
    from lxml import etree

    origin = element.find("origin")
    if origin is None:
        origin = etree.SubElement(element, "origin")
    origin.set("xyz", " ".join(repr(float(x)) for x in xyz))
    origin.set("rpy", " ".join(repr(float(x)) for x in pin.rpy.matrixToRpy(rot)))


class _Tree:
    """Links and joints of a ``<robot>`` element, by name."""

    def __init__(self, root: Any) -> None:
        self.links = {e.get("name"): e for e in root.findall("link")}
        self.joints = {e.get("name"): e for e in root.findall("joint")}
        self.parent_joint = {j.find("child").get("link"): j for j in self.joints.values()}
        self.children: dict[str, list[Any]] = {}
        for joint in self.joints.values():
            self.children.setdefault(joint.find("parent").get("link"), []).append(joint)
        self.root = next(n for n in self.links if n not in self.parent_joint)

    def mass(self, link: str) -> float:
        inertial = self.links[link].find("inertial")
        mass = inertial.find("mass") if inertial is not None else None
        try:
            return float(mass.get("value")) if mass is not None else 0.0
        except (TypeError, ValueError):
            return 0.0

    def fold_target(self, link: str) -> str:
        """The link whose body ``link`` is part of (up through fixed joints)."""
        while link in self.parent_joint and self.parent_joint[link].get("type") == "fixed":
            link = self.parent_joint[link].find("parent").get("link")
        return link


def _review_inertials(path: Path, tree: _Tree, review: Review) -> None:
    total = sum(max(tree.mass(n), 0.0) for n in tree.links)
    for name, link in tree.links.items():
        inertial = link.find("inertial")
        if inertial is None:
            continue
        try:
            _origin(inertial)
            mass_el = inertial.find("mass")
            if mass_el is None:
                raise ValueError("<inertial> has no <mass>")
            mass = float(_floats(mass_el.get("value"), 1, "<mass value>")[0])
            tensor_el = inertial.find("inertia")
            if tensor_el is None:
                raise ValueError("<inertial> has no <inertia>")
            values = {key: float(_floats(tensor_el.get(key), 1, f"<inertia {key}>")[0])
                      for key in _INERTIA_KEYS}
        except ValueError as exc:
            review.add(link, "link", name, ERROR, str(exc), fix="give every value as a number")
            continue
        issues, repaired, planar_axis = review_mass_inertia(mass, _tensor(values), total)
        for severity, found, action, fix in issues:
            if found.startswith("zero mass"):
                target = tree.fold_target(name)
                action = (f"kept as given, folded into '{target}' (its fixed joints join it "
                          "to that body)" if target != name else
                          "kept as given (a rotational inertia without mass, like a rotor)")
            review.add(link, "link", name, severity, found, action, fix)
        if repaired is not None:
            for key, (i, j) in zip(_INERTIA_KEYS, ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))):
                tensor_el.set(key, repr(float(repaired[i, j])))
        if planar_axis is not None:
            rot = _origin(inertial)[1]
            review.planar[name] = rot[:, planar_axis].copy()


_LIMIT_DEFAULT = {"lower": -np.inf, "upper": np.inf, "effort": np.inf, "velocity": np.inf}


def _review_mimic_joints(tree: _Tree, review: Review) -> None:
    """A joint that mimics another, and that other one, are fixed at 0 (an assumption).

    A joint that mimics one the file does not have is fixed alone.

    spacerobot plans every joint on its own and couples none: planned, a mimic joint would
    move independently of the joint it follows. Grippers are where URDFs use them (panda,
    baxter, talos, pr2); ``spacerobot mount`` fixes grippers the same way.
    """
    for name, joint in tree.joints.items():
        mimic = joint.find("mimic")
        if mimic is None or joint.get("type") not in MOVING_JOINT_TYPES:
            continue
        leader = mimic.get("joint") or ""
        if leader in tree.joints:
            review.add(joint, "joint", name, ASSUMED,
                       f"mimics joint '{leader}' (spacerobot couples no joints)",
                       "both fixed at 0, as spacerobot mount does with grippers",
                       f"make both fixed, or remove the <mimic> to plan '{name}' as a joint "
                       "of its own")
        else:
            review.add(joint, "joint", name, ASSUMED,
                       f"mimics joint '{leader}', which is not in the file",
                       "fixed at 0, as spacerobot mount does with grippers",
                       "name a joint of the file in <mimic joint=...>, or make it fixed")
        joint.remove(mimic)
        for element in (joint, tree.joints.get(leader, joint)):
            element.set("type", "fixed")


def _review_joints(path: Path, tree: _Tree, review: Review) -> None:
    from lxml import etree

    _review_mimic_joints(tree, review)
    for name, joint in tree.joints.items():
        kind = joint.get("type")
        try:
            _origin(joint)
            axis = joint.find("axis")
            if axis is not None:
                xyz = _floats(axis.get("xyz", "1 0 0"), 3, "<axis xyz>")
                if kind not in ("fixed", "floating", "planar") and not xyz.any():
                    raise ValueError(f"<axis xyz> = '{axis.get('xyz')}' is zero: the joint "
                                     "has no direction to move along")
            limit = joint.find("limit")
            if limit is not None:
                for key in ("lower", "upper", "effort", "velocity"):
                    if limit.get(key) is not None:
                        _floats(limit.get(key), 1, f"<limit {key}>")
        except ValueError as exc:
            fix = ("give a nonzero axis, e.g. xyz=\"0 0 1\"" if "is zero" in str(exc)
                   else "give it as numbers")
            review.add(joint, "joint", name, ERROR, str(exc), fix=fix)
            continue
        if kind in ("floating", "planar") and joint.find("child").get("link") != review.base:
            review.add(joint, "joint", name, ERROR,
                       f"a {kind} joint inside the robot (arm joints have one degree of "
                       "freedom)", fix="make it fixed, revolute, continuous or prismatic")
            continue
        if kind not in MOVING_JOINT_TYPES:
            continue
        unit = "rad" if kind != "prismatic" else "m"
        if (kind != "continuous" and limit is not None and limit.get("lower") is not None
                and limit.get("upper") is not None
                and float(limit.get("lower")) > float(limit.get("upper"))):
            review.add(joint, "joint", name, ERROR,
                       f"<limit lower=\"{limit.get('lower')}\" upper=\"{limit.get('upper')}\">: "
                       "lower is above upper", fix="swap them (lower ≤ upper) [" + unit + "]")
            continue
        if limit is None:
            if kind == "continuous":
                continue
            limit = etree.SubElement(joint, "limit")
            review.add(joint, "joint", name, ASSUMED, f"{kind} joint without <limit>",
                       "treated as unlimited (no position, effort or velocity limit)",
                       f'add <limit lower="..." upper="..." effort="..." velocity="..."/> '
                       f"[{unit}, N·m or N, {unit}/s]")
            missing = ["lower", "upper", "effort", "velocity"]
        else:
            missing = [k for k in ("lower", "upper", "effort", "velocity") if limit.get(k) is None]
            if kind == "continuous":
                missing = [k for k in missing if k in ("effort", "velocity")]
            bounds = [k for k in missing if k in ("lower", "upper")]
            rates = [k for k in missing if k in ("effort", "velocity")]
            if bounds:
                what = ("unlimited" if len(bounds) == 2 else
                        "unbounded below" if bounds == ["lower"] else "unbounded above")
                review.add(joint, "joint", name, ASSUMED,
                           f"<limit> without {' and '.join(repr(b) for b in bounds)}",
                           f"treated as {what}",
                           f"add {' and '.join(b + '=' for b in bounds)} [{unit}] to the <limit>")
            if rates:
                review.add(joint, "joint", name, ASSUMED,
                           f"<limit> without {' and '.join(repr(r) for r in rates)}",
                           f"no {' or '.join(rates)} limit",
                           f"add {' and '.join(r + '=' for r in rates)} to the <limit>")
        if missing:
            for key in missing:
                limit.set(key, "0")
            review.limits[name] = {key: _LIMIT_DEFAULT[key] for key in missing}


def _choose_base(path: Path, tree: _Tree, base: str | None, review: Review) -> None:
    """The satellite: ``base``, or the root if it has mass, else the first massive link.

    "First" is the shallowest depth below the root, through fixed (or floating) joints,
    at which a link carries mass; among those the heaviest. The file is then re-rooted
    there (the massless root dropped, or fixed joints on the way reversed).
    """
    import difflib

    root = tree.root
    if base is not None:
        if base not in tree.links:
            close = difflib.get_close_matches(base, list(tree.links), n=5)
            hint = f"closest: {', '.join(close)}; " if close else ""
            raise ModelError(f"{path}: base link '{base}' is not in the file; {hint}"
                             f"{len(tree.links)} links (spacerobot info lists them)")
        chosen = base
    elif tree.mass(root) > 0:
        chosen = root
    else:
        chosen = ""
        level = [root]
        while level and not chosen:
            below = [j.find("child").get("link") for link in level
                     for j in tree.children.get(link, ()) if j.get("type") in ("fixed",
                                                                                "floating")]
            massive = [n for n in below if tree.mass(n) > 0]
            if massive:
                chosen = max(massive, key=tree.mass)
            level = below
        if not chosen:
            review.base = root
            return  # the root has no mass and no massive link is fixed to it: Robot says so
    review.base = chosen
    if chosen == root:
        return
    path_joints = []
    link = chosen
    while link != root:
        joint = tree.parent_joint[link]
        if joint.get("type") not in ("fixed", "floating"):
            raise ModelError(
                f"{path}: base link '{chosen}' hangs from the {joint.get('type')} joint "
                f"'{joint.get('name')}' (line {_line(joint)}); the satellite must be the root "
                "link or be joined to it by fixed joints")
        path_joints.append(joint)
        link = joint.find("parent").get("link")
    offset = np.zeros(3)
    rot = np.eye(3)
    for joint in reversed(path_joints):
        xyz, r = _origin(joint)
        offset, rot = offset + rot @ xyz, rot @ r
    if base is None:
        review.add(tree.links[root], "link", root, ASSUMED,
                   f"root link without mass; the satellite is '{chosen}', "
                   f"{np.linalg.norm(offset):.6g} m from it",
                   f"the free-flyer and the reported satellite pose are the frame of "
                   f"'{chosen}' (choose another with base = \"LINK\")",
                   f"name the satellite link: base = \"{chosen}\" (or make it the root)")
    robot = review.root
    for joint in path_joints:  # reverse the joints from the root down to the base
        parent_el, child_el = joint.find("parent"), joint.find("child")
        parent, child = parent_el.get("link"), child_el.get("link")
        if parent == root and len(tree.children.get(root, ())) == 1 and not len(tree.links[root]):
            robot.remove(joint)  # a bare root link on its own: dropped with its joint
            robot.remove(tree.links[root])
            continue
        if joint.get("type") == "floating":
            raise ModelError(f"{path}: joint '{joint.get('name')}' (line {_line(joint)}) is "
                             f"floating; base '{chosen}' cannot be reached through it")
        xyz, r = _origin(joint)
        parent_el.set("link", child)
        child_el.set("link", parent)
        _set_origin(joint, -r.T @ xyz, r.T)


_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def _yourdfpy_finds_nothing(root: Any) -> bool:
    """Whether yourdfpy's reading and validation of ``root`` would pass (``False``: maybe not).

    The same conversions as yourdfpy 0.0.60's ``URDF._parse_robot`` (``float``, NumPy arrays;
    origins held to exactly three numbers) and the conditions of its ``_validate_link`` /
    ``_validate_joint``. It errs on the side of "maybe": then yourdfpy runs and says what it
    finds. Importing yourdfpy imports trimesh (~1 s), which a plain file does not need.
    """

    def floats(text: str, count: int | None = None) -> None:
        values = list(map(float, text.split()))
        if count is not None and len(values) != count:
            raise ValueError(text)

    def origin(el: Any) -> None:
        if el is not None:
            floats(el.get("xyz", "0 0 0"), 3)
            floats(el.get("rpy", "0 0 0"), 3)

    def optional(el: Any, *keys: str) -> None:
        for key in keys:
            if el.get(key) is not None:
                float(el.get(key))

    def material(el: Any) -> None:
        if el is not None and el.find("color") is not None:
            floats(el.find("color").get("rgba", "1 1 1 1"))

    def geometry(el: Any) -> None:
        shape = el[0]  # TypeError without <geometry>, IndexError if it is empty
        if shape.tag == "box":
            np.array(shape.attrib["size"].replace(",", " ").split(), dtype=np.float64)
        elif shape.tag == "cylinder":
            float(shape.attrib["radius"]), float(shape.attrib["length"])
        elif shape.tag == "sphere":
            float(shape.attrib["radius"])
        elif shape.tag == "mesh":
            floats(shape.get("scale", "").replace(",", " "))
        else:
            raise ValueError(shape.tag)

    try:
        root.attrib["name"]
        for link in root.findall("link"):
            if not link.get("name"):
                return False
            inertial = link.find("inertial")
            if inertial is not None:
                origin(inertial.find("origin"))
                x = inertial.find("inertia")
                if x is not None:
                    np.array([[x.get(k, default=d) for k, d in row] for row in (
                        (("ixx", 1.0), ("ixy", 0.0), ("ixz", 0.0)),
                        (("ixy", 0.0), ("iyy", 1.0), ("iyz", 0.0)),
                        (("ixz", 0.0), ("iyz", 0.0), ("izz", 1.0)))], dtype=np.float64)
                if inertial.find("mass") is not None:
                    float(inertial.find("mass").get("value", 0.0))
            for element in link.findall("visual") + link.findall("collision"):
                geometry(element.find("geometry"))
                origin(element.find("origin"))
                material(element.find("material") if element.tag == "visual" else None)
        for joint in root.findall("joint"):
            ends = [joint.find("parent"), joint.find("child")]
            if not joint.get("name") or joint.get("type") not in _JOINT_TYPES \
                    or any(end is None or not end.get("link") for end in ends):
                return False
            origin(joint.find("origin"))
            if joint.find("axis") is not None:
                floats(joint.find("axis").get("xyz", "1 0 0"))
            limit = joint.find("limit")
            if limit is None:
                if joint.get("type") in ("revolute", "prismatic"):
                    return False
            else:
                optional(limit, "effort", "velocity", "lower", "upper")
                needed = ["effort", "velocity"]
                if joint.get("type") in ("revolute", "prismatic"):
                    needed += ["lower", "upper"]
                if any(limit.get(key) is None for key in needed):
                    return False
            for tag, keys in (("mimic", ("multiplier", "offset")),
                              ("calibration", ("rising", "falling")),
                              ("safety_controller", ("soft_lower_limit", "soft_upper_limit",
                                                     "k_position", "k_velocity"))):
                if joint.find(tag) is not None:
                    optional(joint.find(tag), *keys)
        for element in root.findall("material"):
            material(element)
    except (ValueError, TypeError, KeyError, IndexError, AttributeError):
        return False
    return True


def _yourdfpy_problems(path: Path, root: Any, review: Review) -> None:
    """Run yourdfpy's validation element by element so that each problem names its element."""
    if _yourdfpy_finds_nothing(root):
        return
    import yourdfpy

    try:
        robot = yourdfpy.URDF._parse_robot(xml_element=root)
    except (ValueError, TypeError, AttributeError, KeyError) as exc:
        if review.of(ERROR):
            return  # what it cannot read is among the problems found already
        raise ModelError(f"{path}: yourdfpy cannot read it: {exc}") from None
    checker = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    elements = {("link", e.get("name")): e for e in root.findall("link")}
    elements.update({("joint", e.get("name")): e for e in root.findall("joint")})
    for kind, items, validate in (("link", robot.links, checker._validate_link),
                                  ("joint", robot.joints, checker._validate_joint)):
        for item in items:
            checker._errors = []
            validate(item)
            if checker._errors:
                problems = "; ".join(getattr(e, "msg", str(e)) for e in checker._errors)
                review.add(elements.get((kind, item.name)), kind, item.name, ERROR,
                           f"{problems} (yourdfpy validation)", fix="see the URDF format")


def review_urdf(path: Path, root: Any, package_dirs: Sequence[str | Path] | None = None,
                base: str | None = None, satellite: bool = True) -> Review:
    """Review a parsed URDF (lxml ``<robot>`` element with a sound link tree).

    Every link and joint is looked at; nothing stops at the first problem. The element
    tree is repaired in place where something is assumed (see :class:`Finding`).

    Args:
        path: The file (for messages and relative mesh paths).
        root: Its ``<robot>`` element (lxml, comments stripped).
        package_dirs: Extra folders for ``package://`` meshes (see :func:`package_dirs_for`).
        base: The satellite link (default: chosen as :func:`_choose_base` says).
        satellite: Choose the satellite and re-root there; ``False`` for a file that is
            not a whole robot (an arm to mount): its root stays the root.

    Raises:
        ModelError: Only when the base cannot be used (the other problems are findings).
    """
    tree = _Tree(root)
    review = Review(root=root)
    if satellite:
        _choose_base(path, tree, base, review)
    else:
        review.base = tree.root
    _review_inertials(path, tree, review)
    _review_joints(path, tree, review)
    _yourdfpy_problems(path, root, review)
    dirs = package_dirs_for(package_dirs)
    for name, link in _Tree(root).links.items():
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                mesh = element.find("geometry/mesh")
                if mesh is None:
                    continue
                filename = mesh.get("filename") or ""
                if resolve_mesh(filename, path.parent, dirs) is None:
                    searched = (f"; package folders: {', '.join(map(str, dirs)) or '(none)'}"
                                if filename.startswith("package://") else "")
                    review.add(link, "link", name, NOTE,
                               f"{kind} mesh '{filename}' not found{searched}",
                               "viewing only: the dynamics do not use meshes")
    return review
