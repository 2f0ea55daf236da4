"""Checks of a real URDF before it becomes a robot: inertials, yourdfpy validation, meshes.

What Pinocchio (urdfdom) accepts is not always usable for dynamics. This module reads the
URDF a second time (with lxml, so that every message carries the line of the element)
and

* rejects inertials that are not numbers, are incomplete, or describe no physical body:
  negative or non-finite mass, an inertia tensor that is not positive semi-definite, one
  whose principal moments violate the triangle inequality (e.g. a planar-only tensor with
  only ``izz``), or rotational inertia without mass;
* accepts massless links (no ``<inertial>``, or zero mass and zero tensor): Pinocchio folds
  a link on a fixed joint into its parent body, and the robot loader rejects a joint that
  moves no inertia; a point mass (mass, zero tensor) is accepted with a warning;
* reports the problems yourdfpy's validation finds, naming the element;
* resolves every mesh reference (relative to the URDF's folder, ``file://`` or absolute,
  ``package://NAME/...`` searched in the package folders) — a mesh that cannot be found
  is a warning (viewing needs it, the dynamics do not).

Package folders are folders that *contain* package folders (ROS convention): for
``package://example-robot-data/robots/...`` that is example-robot-data's ``share`` folder,
which is always searched (see :func:`erd_share_dir`).
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ModelError

#: Relative tolerance of the triangle inequality and positive semi-definiteness checks.
INERTIA_RTOL = 1e-9


@functools.lru_cache(maxsize=1)
def erd_share_dir() -> Path | None:
    """The folder holding example-robot-data's ``example-robot-data`` package (or ``None``).

    ``package://example-robot-data/robots/...`` paths resolve under it.
    """
    try:
        import example_robot_data
    except ImportError:  # pragma: no cover - a runtime dependency
        return None
    try:
        robots = Path(example_robot_data.getModelPath("panda_description")).resolve()
    except OSError:  # pragma: no cover
        return None
    return robots.parent.parent  # .../share/example-robot-data/robots -> .../share


def package_dirs_for(package_dirs: Sequence[str | Path] | None) -> list[Path]:
    """The package folders searched: the user's, ``ROS_PACKAGE_PATH``'s, example-robot-data's.

    See :func:`spacerobot.description.package_search_dirs`.

    Raises:
        ModelError: If a folder the user gave does not exist.
    """
    from .description import package_search_dirs

    return package_search_dirs(package_dirs)


def resolve_mesh(filename: str, urdf_dir: Path, package_dirs: Sequence[Path]) -> Path | None:
    """The file a mesh reference points at, or ``None`` if it cannot be found.

    Args:
        filename: The ``filename`` attribute of a ``<mesh>``.
        urdf_dir: Folder of the URDF file (relative paths start there).
        package_dirs: Package folders for ``package://`` paths (see
            :func:`spacerobot.description.resolve_package_uri`).
    """
    if filename.startswith("package://"):
        from .description import resolve_package_uri

        found = resolve_package_uri(filename, package_dirs)
        return found if found is not None and found.is_file() else None
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    candidate = Path(filename)
    if not candidate.is_absolute():
        candidate = urdf_dir / candidate
    return candidate if candidate.is_file() else None


def _where(path: Path, kind: str, name: str, element: Any) -> str:
    line = getattr(element, "sourceline", None)
    return f"{path}: {kind} '{name}'" + (f" (line {line})" if line else "")


#: A number as URDF parsers read it (Python's float() also takes "1_0" or other digits).
_NUMBER = re.compile(r"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|nan|inf|infinity)\Z",
                     re.ASCII | re.IGNORECASE)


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


def _check_origin(element: Any) -> None:
    """The ``<origin xyz rpy>`` of an element are 3 finite numbers each (ValueError)."""
    origin = element.find("origin")
    if origin is not None:
        _floats(origin.get("xyz", "0 0 0"), 3, "<origin xyz>")
        _floats(origin.get("rpy", "0 0 0"), 3, "<origin rpy>")


_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def check_inertial(where: str, inertial: Any) -> str | None:
    """Check one ``<inertial>`` element; return a warning or ``None``.

    Args:
        where: The link and its location, for the messages.
        inertial: The lxml element.

    Raises:
        ModelError: If it is incomplete, not numbers, or not a physical body.
    """
    try:
        _check_origin(inertial)
        mass_el = inertial.find("mass")
        if mass_el is None:
            raise ValueError("<inertial> has no <mass>")
        mass = float(_floats(mass_el.get("value"), 1, "<mass value>")[0])
        tensor_el = inertial.find("inertia")
        if tensor_el is None:
            raise ValueError("<inertial> has no <inertia>")
        values = {}
        for key in _INERTIA_KEYS:
            values[key] = float(_floats(tensor_el.get(key), 1, f"<inertia {key}>")[0])
    except ValueError as exc:
        raise ModelError(f"{where}: {exc}") from None
    tensor = np.array([[values["ixx"], values["ixy"], values["ixz"]],
                       [values["ixy"], values["iyy"], values["iyz"]],
                       [values["ixz"], values["iyz"], values["izz"]]])
    return check_mass_inertia(where, mass, tensor)


def check_mass_inertia(where: str, mass: float, tensor: np.ndarray) -> str | None:
    """Check a mass [kg] and inertia tensor [kg·m²] about the CoM; return a warning or ``None``.

    Raises:
        ModelError: If they describe no physical body (see the module docstring).
    """
    values = {"ixx": tensor[0, 0], "iyy": tensor[1, 1], "izz": tensor[2, 2]}
    if mass < 0:
        raise ModelError(f"{where}: negative mass {mass:g} kg")
    scale = float(np.abs(tensor).max())
    if mass == 0:
        if scale > 0:
            raise ModelError(
                f"{where}: zero mass with a nonzero inertia tensor (ixx {values['ixx']:g}, iyy "
                f"{values['iyy']:g}, izz {values['izz']:g} kg·m²): rotational inertia needs "
                "mass; give the mass or zero the tensor (a massless link)"
            )
        return None
    if scale == 0:
        return (f"{where}: point mass ({mass:g} kg, zero inertia tensor); accepted, the "
                "dynamics check that every joint still moves some inertia")
    moments = np.linalg.eigvalsh(tensor)
    tol = INERTIA_RTOL * scale
    shown = ", ".join(f"{m:.6g}" for m in moments)
    if moments[0] < -tol:
        raise ModelError(
            f"{where}: inertia tensor is not positive semi-definite (principal moments "
            f"{shown} kg·m²)"
        )
    if moments[2] > moments[0] + moments[1] + tol:
        planar = ""
        if abs(values["ixx"]) <= tol and abs(values["iyy"]) <= tol:
            planar = " (a planar-only tensor: only izz given; a 3-D body needs ixx and iyy too)"
        raise ModelError(
            f"{where}: inertia tensor violates the triangle inequality (principal moments "
            f"{shown} kg·m²: the largest exceeds the sum of the other two){planar}; no rigid "
            "body has this inertia"
        )
    return None


def check_joint(where: str, joint: Any) -> None:
    """Check the numbers of one ``<joint>`` element (origin, axis, limits).

    Raises:
        ModelError: If one is not a number, or a moving joint's axis is zero.
    """
    try:
        _check_origin(joint)
        axis = joint.find("axis")
        if axis is not None:
            xyz = _floats(axis.get("xyz", "1 0 0"), 3, "<axis xyz>")
            if joint.get("type") not in ("fixed", "floating", "planar") and not xyz.any():
                raise ValueError(f"<axis xyz> = '{axis.get('xyz')}' is zero: the joint has "
                                 "no direction to move along")
        limit = joint.find("limit")
        if limit is not None:
            for key in ("lower", "upper", "effort", "velocity"):
                if limit.get(key) is not None:
                    _floats(limit.get(key), 1, f"<limit {key}>")
    except ValueError as exc:
        raise ModelError(f"{where}: {exc}") from None


def _yourdfpy_problems(path: Path, root: Any) -> None:
    """Run yourdfpy's validation element by element so that each problem names its element."""
    import yourdfpy

    try:
        robot = yourdfpy.URDF._parse_robot(xml_element=root)
    except (ValueError, TypeError, AttributeError, KeyError) as exc:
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
                where = _where(path, kind, item.name, elements.get((kind, item.name)))
                raise ModelError(f"{where}: {problems} (yourdfpy validation)")


def check_urdf(path: Path, package_dirs: Sequence[str | Path] | None = None) -> list[str]:
    """Check a URDF file that is well-formed XML with a sound link tree.

    Args:
        path: The URDF file.
        package_dirs: Extra folders for ``package://`` meshes (see :func:`package_dirs_for`).

    Returns:
        Warnings, one line each (point masses, meshes that cannot be found).

    Raises:
        ModelError: On a bad inertial or a yourdfpy validation problem (the message names
            the link or joint and its line).
    """
    from lxml import etree

    try:
        root = etree.parse(str(path), etree.XMLParser(remove_blank_text=True)).getroot()
    except etree.XMLSyntaxError as exc:  # the caller's XML check normally comes first
        raise ModelError(f"{path}: malformed XML: {exc}") from None
    etree.strip_tags(root, etree.Comment)
    warnings: list[str] = []
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is not None:
            note = check_inertial(_where(path, "link", link.get("name"), link), inertial)
            if note:
                warnings.append(note)
    for joint in root.findall("joint"):
        check_joint(_where(path, "joint", joint.get("name"), joint), joint)
    _yourdfpy_problems(path, root)
    dirs = package_dirs_for(package_dirs)
    for link in root.findall("link"):
        for kind in ("visual", "collision"):
            for element in link.findall(kind):
                mesh = element.find("geometry/mesh")
                if mesh is None:
                    continue
                filename = mesh.get("filename") or ""
                if resolve_mesh(filename, path.parent, dirs) is None:
                    searched = (f"; package folders: {', '.join(map(str, dirs)) or '(none)'}"
                                if filename.startswith("package://") else "")
                    warnings.append(
                        f"{_where(path, 'link', link.get('name'), link)}: {kind} mesh "
                        f"'{filename}' not found{searched} (viewing only: the dynamics do "
                        "not use meshes)"
                    )
    return warnings
