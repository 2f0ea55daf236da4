"""Browser playback of results with meshcat: a self-contained HTML animation, a live viewer.

* :func:`animation_html` / :func:`write_html` build one HTML file (meshcat's viewer with its
  JavaScript inlined, every command and mesh embedded, no network request) that plays the
  replayed motion with meshcat's play/pause/time controls: the robot with its URDF visuals
  (primitives and DAE/STL/OBJ meshes, decimated to ``mesh_quality`` and embedded once per
  mesh file: :mod:`spacerobot.viz.meshes`), the desired end-effector paths, the replayed
  end-effector trails, arrows for the external forces and a camera fitted to the box that
  holds the robot over the motion and the paths. Given both momentum modes (``compare``),
  both robots appear, the momentum-ignored one semi-transparent.
* :class:`LiveViewer` starts a meshcat server bound to 127.0.0.1 only (meshcat's own server
  listens on all interfaces; ``spacerobot.viz._meshcat_server`` does not), plays the motion in a
  loop with a speed factor and stops its server process on :meth:`LiveViewer.close`, at
  interpreter exit, and when the calling process dies.

meshcat is imported only inside the functions that use it.
"""

from __future__ import annotations

import base64
import html as html_lib
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import ModelError, ResultError, SpaceRobotError, ViewerError
from ..model.robot import Robot, RobotOptions
from ..motion.loads import Load, LoadSet
from ..runs.atomic import check_writable_target, write_text_atomic
from ..runs.results import Result
from .meshes import MeshQuality, PageGeometry, page_mesh, placeholder_geometry, tagged_mesh
from .meshes import mesh_quality as _mesh_quality

#: Momentum modes drawn semi-transparent when several results are shown together.
GHOST_MODES = ("ignored",)
_GHOST_OPACITY = 0.35
_ROOT = "spacerobot"
_TRAIL_SEGMENTS = 40
_DESIRED_COLOR = 0x1a9e2f  # green
_TRAIL_COLORS = {"considered": 0xd62728, "ignored": 0x9467bd}  # red, purple
_FORCE_COLOR = 0xffd92f  # yellow


# -- inputs ----------------------------------------------------------------------------------
def as_results(results: Result | Mapping[str, Result]) -> dict[str, Result]:
    """Results by mode: one result alone is the table of its own mode."""
    if isinstance(results, Result):
        return {results.mode: results}
    out = dict(results)
    if not out:
        raise ViewerError("no result to show")
    return out


def robot_for(result: Result, robot: Robot | str | Path | None = None,
              where: str = "result") -> Robot:
    """The robot of ``result``: the one given, or the URDF recorded in its ``meta``.

    Args:
        result: A result.
        robot: A :class:`Robot`, a URDF path or a built-in model name; ``None`` uses the URDF
            the result was made with (``meta["robot"]``).
        where: Name of the result (its file) for error messages.

    Raises:
        ResultError: If the robot does not match the result (joints, frames, sizes) or the
            result records no usable URDF.
    """
    if robot is None:
        recorded = result.meta.get("robot")
        if not recorded:
            raise ResultError(f"{where}: meta records no robot URDF; pass the URDF as robot")
        if not Path(str(recorded)).is_file():
            raise ResultError(f"{where}: the robot URDF it was made with, {recorded}, is not "
                              "found; pass the URDF as robot")
        robot = str(recorded)
    if not isinstance(robot, Robot):
        robot = _recorded_options(result).load(robot)
    check_robot(result, robot, where)
    return robot


def _recorded_options(result: Result) -> RobotOptions:
    """The robot options the result's scenario recorded (base link, package folders...)."""
    scenario = result.meta.get("scenario")
    table = scenario.get("robot_options") if isinstance(scenario, dict) else None
    if not isinstance(table, dict):
        return RobotOptions()
    args = table.get("xacro_args") if isinstance(table.get("xacro_args"), dict) else {}
    dirs = table.get("package_dirs") if isinstance(table.get("package_dirs"), list) else []
    base = table.get("base")
    return RobotOptions(base=base if isinstance(base, str) else None,
                        strict=table.get("strict") is True,
                        package_dirs=tuple(str(d) for d in dirs),
                        xacro_args=tuple((str(k), str(v)) for k, v in args.items()))


def check_robot(result: Result, robot: Robot, where: str = "result") -> None:
    """Raise :class:`ResultError` unless ``result`` was made with a robot like ``robot``.

    The joint names, the configuration size and the end-effector frames must match.
    """
    names = [str(n) for n in result.arrays["joint_names"]]
    made_with = result.meta.get("robot") or "another robot"
    if names != list(robot.joint_names) or result.arrays["q"].shape[1] != robot.nq:
        raise ResultError(
            f"{where}: made with {made_with} (joints {', '.join(names) or '(none)'}, "
            f"nq = {result.arrays['q'].shape[1]}), not with {robot.source or 'this robot'} "
            f"(joints {', '.join(robot.joint_names)}, nq = {robot.nq})")
    for name in (str(n) for n in result.arrays["ee_names"]):
        if not robot.model.existFrame(name):
            raise ResultError(
                f"{where}: end-effector frame '{name}' is not in {robot.source or 'the robot'}; "
                f"frames: {', '.join(f for f in robot.frame_names if f != 'universe')}")
    for key in ("q", "q_simulated", "ee_desired", "ee_simulated", "t"):
        if len(result.arrays[key]) != len(result.arrays["t"]):
            raise ResultError(f"{where}: key '{key}' has {len(result.arrays[key])} samples, "
                              f"'t' has {len(result.arrays['t'])}")
    if len(result.arrays["t"]) < 2:
        raise ResultError(f"{where}: fewer than two time samples")


def _default_package_dirs(robot: Robot) -> list[str]:
    from ..model.description import erd_share_dir

    dirs: list[str] = []
    if robot.source is not None:
        here = Path(robot.source).resolve().parent
        dirs += [str(here), str(here.parent), str(here.parent.parent)]
    share = erd_share_dir()  # meshes of example-robot-data ("package://example-robot-data/...")
    return dirs + ([str(share)] if share is not None else [])


def _found_meshes_only(robot: Robot, meshes: bool = True) -> str:
    """The robot's URDF text without the visuals whose mesh file cannot be found.

    Loading said which (a warning each); the rest of the robot is still drawn. Without
    ``meshes``: without any mesh visual (the primitive shapes alone).
    """
    from lxml import etree

    from ..model.urdf import resolve_mesh

    assert robot.urdf_xml is not None
    root = etree.fromstring(robot.urdf_xml.encode("utf-8"))
    folder = Path(robot.source).parent if robot.source is not None else Path.cwd()
    for visual in list(root.iter("visual")):
        mesh = visual.find("geometry/mesh")
        if mesh is not None and (not meshes or resolve_mesh(
                mesh.get("filename") or "", folder, robot.package_dirs) is None):
            visual.getparent().remove(visual)
    return etree.tostring(root, encoding="unicode")


def visual_model(robot: Robot, package_dirs: Sequence[str | Path] | None = None,
                 meshes: bool = True) -> pin.GeometryModel:
    """Pinocchio visual geometry model of ``robot`` from its URDF.

    ``package://`` mesh paths are searched in ``package_dirs``, then next to the URDF and in
    example-robot-data's share folder.

    Args:
        robot: A robot loaded from a URDF.
        package_dirs: More folders to search for ``package://`` meshes.
        meshes: ``False``: the primitive shapes (boxes, cylinders, spheres) alone, no mesh
            file read for a robot that kept its URDF text (``load_robot``'s do); for the
            snapshot figures' satellite box: a CAD robot's meshes take seconds to load.

    Raises:
        ModelError: If the robot has no URDF or a mesh file is not found.
    """
    if robot.source is None:
        raise ModelError("robot built in code has no URDF to take visuals from")
    dirs = [str(d) for d in (package_dirs or ())] + _default_package_dirs(robot)
    for folder in robot.package_dirs:  # Pinocchio wants the folders holding the packages
        dirs += [str(folder), str(Path(folder).parent)]
    try:
        if robot.urdf_xml is not None:  # the file as loaded (assumptions applied, xacro)
            return pin.buildGeomFromUrdfString(robot.model, _found_meshes_only(robot, meshes),
                                               pin.GeometryType.VISUAL, package_dirs=dirs)
        return pin.buildGeomFromUrdf(robot.model, str(robot.source), pin.GeometryType.VISUAL,
                                     package_dirs=dirs)
    except (ValueError, RuntimeError) as exc:
        detail = " ".join(str(exc).split())
        raise ModelError(f"{robot.source}: cannot load the visuals ({detail}); searched "
                         f"package folders: {', '.join(dirs)}") from exc


# -- geometry --------------------------------------------------------------------------------
def _color_int(rgba: Sequence[float] | np.ndarray) -> int:
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgba[:3])
    return (r << 16) + (g << 8) + b


def _shape(obj: pin.GeometryObject, quality: MeshQuality,
           cache: dict[Any, PageGeometry] | None = None) -> PageGeometry:
    """Meshcat geometry of a visual, its fixed transform in the geometry frame, its sharing key.

    Meshes (DAE/STL/OBJ) come at ``quality``, one object per mesh file and scale in
    ``cache`` (see :func:`~spacerobot.viz.meshes.page_mesh`).
    """
    import coal
    import meshcat.geometry as mg

    geom, local = obj.geometry, np.eye(4)
    to_y = np.array([[1.0, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]])  # z -> y
    if obj.meshPath and Path(obj.meshPath).suffix.lower() in (".dae", ".stl", ".obj") \
            and not isinstance(geom, (coal.Box, coal.Sphere, coal.Cylinder, coal.Capsule,
                                      coal.Cone)):
        return page_mesh(obj, quality, cache)
    if isinstance(geom, coal.Box):
        return PageGeometry(mg.Box((2.0 * np.asarray(geom.halfSide)).tolist()), local)
    if isinstance(geom, coal.Sphere):
        return PageGeometry(mg.Sphere(float(geom.radius)), local)
    if isinstance(geom, (coal.Cylinder, coal.Capsule)):
        return PageGeometry(mg.Cylinder(2.0 * float(geom.halfLength), float(geom.radius)), to_y)
    if isinstance(geom, coal.Cone):
        return PageGeometry(mg.Cylinder(2.0 * float(geom.halfLength), 0.0, 0.0,
                                        float(geom.radius)), to_y)
    raise ModelError(f"visual '{obj.name}': geometry {type(geom).__name__} cannot be shown; "
                     "supported: box, sphere, cylinder, capsule, cone, DAE/STL/OBJ mesh")


def _local_box(obj: pin.GeometryObject) -> np.ndarray:
    """The 8 corners of a visual's bounding box in its geometry frame [m] (for the camera).

    A geometry without one (none of those :func:`_shape` draws) gives its origin.
    """
    geom = obj.geometry
    try:
        geom.computeLocalAABB()
        lo, hi = np.asarray(geom.aabb_local.min_), np.asarray(geom.aabb_local.max_)
    except (AttributeError, RuntimeError):
        return np.zeros((1, 3))
    pick = np.array([[i >> k & 1 for k in range(3)] for i in range(8)], dtype=bool)
    return np.where(pick, hi, lo)


def _look_rotation(direction: np.ndarray) -> np.ndarray:
    """A rotation whose x axis is ``direction`` (unit)."""
    x = direction / np.linalg.norm(direction)
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    y = np.cross(helper, x)
    y /= np.linalg.norm(y)
    return np.column_stack([x, y, np.cross(x, y)])


_FOV = 75.0  # meshcat's camera: vertical field of view [deg]
_MARGIN = 1.1  # the box fills at most 1/1.1 of the view


def _view_direction(planar: bool, offset: np.ndarray, size: float) -> np.ndarray:
    """Unit vector from the camera target towards the camera (world frame).

    A planar motion is seen from above, slightly tilted; a 3-D one obliquely from the side
    of the end-effector paths (``offset``: their centre minus the satellite's start
    position [m]), so that the satellite does not hide the arms.
    """
    if planar:
        d = np.array([0.0, -0.35, 1.0])
    else:
        sx = np.sign(offset[0]) if abs(offset[0]) > 0.05 * size else 1.0
        sy = np.sign(offset[1]) if abs(offset[1]) > 0.05 * size else -1.0
        d = np.array([0.8 * sx, 1.0 * sy, 0.7])
    return d / np.linalg.norm(d)


def _camera_offset(lo: np.ndarray, hi: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """Camera position relative to the box centre [m], along ``direction``.

    As near as the whole box ``[lo, hi]`` allows in meshcat's field of view, in a window at
    least as wide as it is high, with a margin.
    """
    back = direction / np.linalg.norm(direction)
    forward = -back
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    half = 0.5 * (np.asarray(hi) - np.asarray(lo))
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                        for sz in (-1, 1)]) * half
    tan = np.tan(np.radians(_FOV / 2.0)) / _MARGIN
    # corner x in view from distance s along back: |x·right|, |x·up| <= (s + x·forward) tan
    need = np.maximum(np.abs(corners @ right), np.abs(corners @ up)) / tan - corners @ forward
    near = float(np.max(-(corners @ forward))) + 0.05  # in front of the camera's near plane
    return max(float(need.max()), near, 0.1) * back


# -- the scene -------------------------------------------------------------------------------
@dataclass
class _Track:
    position: list[list[float]] = field(default_factory=list)
    quaternion: list[list[float]] = field(default_factory=list)  # three.js order x y z w
    scale: list[list[float]] | None = None
    visible: list[bool] | None = None


class Scene:
    """The meshcat scene of one or more results (the same robot): objects and animation.

    Args:
        results: A result, or results by momentum mode (e.g. the output of ``compare``).
        robot: The robot (a :class:`Robot`, URDF path or model name); default: the URDF the
            results were made with.
        which: ``"simulated"`` (the replay, default) or ``"planned"`` configurations.
        fps: Animation frame rate [1/s]; samples are taken every ``round(1/(fps·dt))`` steps.
        force_scale: Arrow length per newton [m/N]; default: the largest force is 0.25 of
            the scene's size.
        package_dirs: Folders searched for ``package://`` meshes.
        sources: Name of each result (its file) for error messages, by mode.
        mesh_quality: Triangles each mesh keeps (see
            :func:`~spacerobot.viz.meshes.mesh_quality`): ``"full"`` (the mesh files
            untouched), a face budget per mesh (default 5000) or a fraction of the faces.

    Attributes:
        box: ``(lo, hi)``, the box holding the robot over the motion and the end-effector
            paths (desired and replayed), world frame [m].
        camera_target: Point the camera looks at and orbits about, world frame [m].
        camera_position: Camera position, world frame [m]: the whole box is in view in a
            window at least as wide as it is high.
        geometries: The page geometry of each visual (in the visual model's order; one
            object for the visuals of one mesh file and scale), with its face counts.

    Raises:
        ResultError: If a result does not match the robot.
        ViewerError: On an unknown ``which``, a bad ``fps`` or a bad ``mesh_quality``.
    """

    def __init__(self, results: Result | Mapping[str, Result],
                 robot: Robot | str | Path | None = None, which: str = "simulated",
                 fps: float = 30.0, force_scale: float | None = None,
                 package_dirs: Sequence[str | Path] | None = None,
                 sources: Mapping[str, str] | None = None,
                 mesh_quality: MeshQuality | str | int | float | None = None) -> None:
        self.mesh_quality = _mesh_quality(mesh_quality)
        if which not in ("simulated", "planned"):
            raise ViewerError(f"which = '{which}' unknown; valid: simulated, planned")
        if not (fps > 0 and np.isfinite(fps)):
            raise ViewerError(f"fps must be a finite number > 0, got {fps}")
        self.results = as_results(results)
        sources = dict(sources or {})
        first_mode = next(iter(self.results))
        first = self.results[first_mode]
        self.robot = robot_for(first, robot, sources.get(first_mode, f"result '{first_mode}'"))
        t = first.arrays["t"]
        for mode, res in self.results.items():
            where = sources.get(mode, f"result '{mode}'")
            check_robot(res, self.robot, where)
            if len(res.arrays["t"]) != len(t) or not np.allclose(res.arrays["t"], t):
                raise ResultError(f"{where}: its time grid differs from the other result's")
        self.which = which
        self.ghosts = [m for m in self.results if m in GHOST_MODES and len(self.results) > 1]
        dt = float(t[1] - t[0])
        self.stride = max(1, int(round(1.0 / (fps * dt))))
        self.index = np.arange(0, len(t), self.stride)
        self.fps = 1.0 / (self.stride * dt)
        self.times = t[self.index]
        self.visuals = visual_model(self.robot, package_dirs)
        if not self.visuals.ngeoms:
            raise ViewerError(f"{self.robot.source or 'robot'}: no <visual> element in the URDF: "
                              "nothing to draw")
        self.objects: list[tuple[str, Any, Any, np.ndarray | None]] = []  # path, geom, mat, T
        self.shared: dict[str, tuple[str, tuple[float, ...]]] = {}  # object path -> mesh key
        self.tracks: dict[str, _Track] = {}
        self.notes: list[str] = []
        self.legend: list[tuple[int, str]] = []
        self._build(force_scale)

    # -- construction ------------------------------------------------------------------------
    def _add(self, path: str, geometry: Any, material: Any = None,
             transform: np.ndarray | None = None,
             key: tuple[str, tuple[float, ...]] | None = None) -> None:
        self.objects.append((f"{_ROOT}/{path}", geometry, material, transform))
        if key is not None:
            self.shared[f"{_ROOT}/{path}"] = key

    def _build(self, force_scale: float | None) -> None:
        import meshcat.geometry as mg

        model = self.robot.model
        data, gdata = model.createData(), pin.GeometryData(self.visuals)
        first = next(iter(self.results.values()))
        ee_names = [str(n) for n in first.arrays["ee_names"]]
        desired = first.arrays["ee_desired"]
        points = [desired.reshape(-1, 3)]
        cache: dict[Any, PageGeometry] = {}  # one page geometry per mesh file and scale
        self.geometries = [_shape(obj, self.mesh_quality, cache)
                           for obj in self.visuals.geometryObjects]
        corners = [_local_box(obj) for obj in self.visuals.geometryObjects]
        for mode, res in self.results.items():
            ghost = mode in self.ghosts
            qs = res.arrays["q_simulated" if self.which == "simulated" else "q"][self.index]
            for obj, page in zip(self.visuals.geometryObjects, self.geometries):
                rgba = np.asarray(obj.meshColor, dtype=float)
                opacity = _GHOST_OPACITY if ghost else float(rgba[3])
                material = mg.MeshPhongMaterial(color=_color_int(rgba), opacity=opacity,
                                                transparent=opacity < 1.0)
                self._add(f"{mode}/robot/{obj.name}/shape", page.geometry, material,
                          page.local, page.key)
            tracks = [_Track() for _ in self.visuals.geometryObjects]
            for q in qs:
                pin.forwardKinematics(model, data, q)
                pin.updateGeometryPlacements(model, data, self.visuals, gdata)
                for track, pose, box in zip(tracks, gdata.oMg, corners):
                    track.position.append(pose.translation.tolist())
                    xyzw = pin.Quaternion(pose.rotation).coeffs()
                    track.quaternion.append([float(c) for c in xyzw])
                    points.append(box @ pose.rotation.T + pose.translation)
            points.append(res.arrays["ee_simulated"].reshape(-1, 3))
            for obj, track in zip(self.visuals.geometryObjects, tracks):
                self.tracks[f"{_ROOT}/{mode}/robot/{obj.name}"] = track
            self._trails(mode, res, ee_names)
        for i, name in enumerate(ee_names):
            self._add(f"desired/{name}", mg.Line(
                mg.PointsGeometry(desired[:, i].T.astype(np.float32)),
                mg.LineBasicMaterial(color=_DESIRED_COLOR, linewidth=2)))
        if ee_names:  # (a still pose, see pose_result, has none)
            self.legend.insert(0, (_DESIRED_COLOR, "desired end-effector paths"))
        allpts = np.vstack(points)
        lo, hi = allpts.min(axis=0), allpts.max(axis=0)
        self.box = (lo, hi)
        self.center = 0.5 * (lo + hi)
        self.size = float(max(np.max(hi - lo), 0.2))
        origins = np.vstack([np.asarray(track.position) for track in self.tracks.values()
                             if track.position])
        planar = float(np.ptp(origins[:, 2])) < 0.05 * self.size  # the bodies' origins
        base = first.arrays["q_simulated" if self.which == "simulated" else "q"][0, :3]
        offset = desired.reshape(-1, 3).mean(axis=0) - base if ee_names else np.zeros(3)
        self.camera_target = self.center.copy()
        self.camera_position = self.center + _camera_offset(
            lo, hi, _view_direction(planar, offset, self.size))
        self._forces(force_scale)

    def _trails(self, mode: str, res: Result, ee_names: list[str]) -> None:
        """Replayed end-effector paths, growing with time (segments made visible in turn)."""
        import meshcat.geometry as mg

        if not ee_names:
            return
        color = _TRAIL_COLORS.get(mode, 0xd62728)
        sim = res.arrays["ee_simulated"]
        n_frames = len(self.index)
        cuts = np.unique(np.linspace(0, n_frames - 1, min(_TRAIL_SEGMENTS, n_frames - 1) + 1)
                         .round().astype(int))
        for i, name in enumerate(ee_names):
            for s, (a, b) in enumerate(zip(cuts[:-1], cuts[1:])):
                pts = sim[self.index[a]: self.index[b] + 1, i]
                path = f"{mode}/trail/{name}/{s:03d}"
                self._add(f"{path}/line", mg.Line(
                    mg.PointsGeometry(pts.T.astype(np.float32)),
                    mg.LineBasicMaterial(color=color, linewidth=2)))
                track = _Track(visible=[bool(k >= b) for k in range(n_frames)])
                self.tracks[f"{_ROOT}/{path}"] = track
        label = f"replayed end-effector trails ({mode})" if len(self.results) > 1 else \
            "replayed end-effector trails"
        self.legend.append((color, label))

    def _forces(self, force_scale: float | None) -> None:
        """Arrows for the external forces at their current application points."""
        import meshcat.geometry as mg

        arrows: list[tuple[str, str, np.ndarray, np.ndarray]] = []  # path, label, points, F
        for mode, res in self.results.items():
            loads = _loads_of(res, self.notes)
            if not loads:
                continue
            sim = res.arrays["q_simulated" if self.which == "simulated" else "q"][self.index]
            loadset = LoadSet(self.robot, loads)
            data = self.robot.model.createData()
            pts = np.empty((len(loads), len(sim), 3))
            forces = np.empty((len(loads), len(sim), 3))
            for k, q in enumerate(sim):
                pin.forwardKinematics(self.robot.model, data, q)
                for j, load in enumerate(loads):
                    pose = data.oMi[loadset.joint_ids[j]]
                    pts[j, k] = pose.act(loadset.points_joint[j])
                    force = load.force_at(float(self.times[k]))
                    body = loadset.body_axes(j)
                    # a body-frame force turns with its frame: drawn in world axes
                    forces[j, k] = force if body is None else pose.rotation @ body @ force
            for j, load in enumerate(loads):
                label = load.name or f"load on {load.frame}"
                arrows.append((f"{mode}/forces/{j:02d}", label, pts[j], forces[j]))
        if not arrows:
            return
        largest = max(float(np.linalg.norm(f, axis=1).max()) for _, _, _, f in arrows)
        if force_scale is None:
            force_scale = 0.3 * self.size / largest if largest > 0 else 1.0
        self.force_scale = float(force_scale)
        radius = 0.012 * self.size
        shaft = np.array([[0.0, 1, 0, 0.4], [-1, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
        head = shaft.copy()
        head[0, 3] = 0.9
        # drawn on top of the robot: a force at a CoM sits inside its body
        material = mg.MeshLambertMaterial(color=_FORCE_COLOR, depthTest=False)
        for path, _label, pts, forces in arrows:
            # unit arrow along +x: shaft [0, 0.8], head [0.8, 1]; scaled along x by |F|·scale
            self._add(f"{path}/shaft", mg.Cylinder(0.8, radius), material, shaft)
            self._add(f"{path}/head", mg.Cylinder(0.2, 0.0, 0.0, 2.5 * radius), material, head)
            scales: list[list[float]] = []
            track = _Track(scale=scales)
            for p, f in zip(pts, forces):
                norm = float(np.linalg.norm(f))
                rot = _look_rotation(f) if norm > 0 else np.eye(3)
                track.position.append(p.tolist())
                track.quaternion.append([float(c) for c in pin.Quaternion(rot).coeffs()])
                scales.append([max(norm * self.force_scale, 1e-9), 1.0, 1.0])
            self.tracks[f"{_ROOT}/{path}"] = track
        self.legend.append((_FORCE_COLOR, f"external forces: 1 m of arrow = "
                            f"{1.0 / self.force_scale:.3g} N"))

    # -- output ------------------------------------------------------------------------------
    @property
    def title(self) -> str:
        """Page title: scenario, modes, what is shown."""
        first = next(iter(self.results.values()))
        if "title" in first.meta:  # a still pose (pose_result)
            return str(first.meta["title"])
        name = first.meta.get("scenario_name", "result")
        if len(self.results) > 1:
            modes = ", ".join(f"{m} (semi-transparent)" if m in self.ghosts else m
                              for m in self.results)
            return f"spacerobot {name}: momentum {modes}"
        return f"spacerobot {name}: momentum {first.mode}"

    def commands(self, share_meshes: bool = False) -> list[Any]:
        """Meshcat commands that build the static scene (objects, camera, transforms).

        Args:
            share_meshes: Embed each mesh (file and scale) once: the first visual that uses
                it carries it, tagged ``userData.spacerobotMesh = i``; the others carry a
                one-triangle placeholder tagged ``userData.spacerobotMeshOf = i``, which the
                page's script replaces by the first one's geometry (:meth:`html`). Off for
                the live viewer, whose page has no such script.
        """
        import meshcat.commands as mc
        from meshcat.path import Path as MPath

        def path(p: str) -> MPath:
            return MPath(tuple(p.strip("/").split("/")))

        out: list[Any] = []
        shift = np.eye(4)
        shift[:3, 3] = -self.camera_target  # meshcat's camera orbits about the origin
        for p in ("Grid", "Axes", f"meshcat/{_ROOT}"):
            out.append(mc.SetTransform(shift, path(p)))
        carriers: dict[tuple[str, tuple[float, ...]], int] = {}
        for p, geometry, material, transform in self.objects:
            key = self.shared.get(p)
            if share_meshes and key is not None:
                if key in carriers:
                    obj = tagged_mesh(placeholder_geometry(), material,
                                      {"spacerobotMeshOf": carriers[key]})
                else:
                    carriers[key] = len(carriers)
                    obj = tagged_mesh(geometry, material, {"spacerobotMesh": carriers[key]})
                out.append(mc.SetObject(obj, path=path(f"meshcat/{p}")))
            else:
                out.append(mc.SetObject(geometry, material, path(f"meshcat/{p}")))
            if transform is not None:
                out.append(mc.SetTransform(transform, path(f"meshcat/{p}")))
        out.extend(self._frame_commands(0))
        # camera: meshcat's "rotated" camera frame is y-up
        eye_world = self.camera_position - self.camera_target
        eye = [float(eye_world[0]), float(eye_world[2]), float(-eye_world[1])]
        out.append(mc.SetTransform(np.eye(4), path("Cameras/default")))
        out.append(mc.SetProperty("position", eye, path("Cameras/default/rotated/<object>")))
        return out

    def _frame_commands(self, k: int) -> list[Any]:
        """Transforms (and visibility) of every animated node at animation frame ``k``."""
        import meshcat.commands as mc
        from meshcat.path import Path as MPath

        out: list[Any] = []
        for p, track in self.tracks.items():
            mpath = MPath(("meshcat", *p.split("/")))
            if track.position:
                mat = np.eye(4)
                x, y, z, w = track.quaternion[k]
                mat[:3, :3] = pin.Quaternion(w, x, y, z).matrix()
                if track.scale is not None:
                    mat[:3, :3] = mat[:3, :3] @ np.diag(track.scale[k])
                mat[:3, 3] = track.position[k]
                out.append(mc.SetTransform(mat, mpath))
            if track.visible is not None:
                out.append(mc.SetProperty("visible", bool(track.visible[k]), mpath))
        return out

    def animation(self) -> Any:
        """The meshcat ``SetAnimation`` command of the whole motion."""
        import meshcat.animation as ma
        import meshcat.commands as mc
        from meshcat.path import Path as MPath

        frames = list(range(len(self.index)))
        anim = ma.Animation(default_framerate=self.fps)
        for p, track in self.tracks.items():
            clip = ma.AnimationClip(fps=self.fps)
            if track.position:
                clip.tracks["position"] = ma.AnimationTrack(
                    "position", "vector3", frames, track.position)
                clip.tracks["quaternion"] = ma.AnimationTrack(
                    "quaternion", "quaternion", frames, track.quaternion)
            if track.scale is not None:
                clip.tracks["scale"] = ma.AnimationTrack("scale", "vector3", frames, track.scale)
            if track.visible is not None:
                clip.tracks["visible"] = ma.AnimationTrack("visible", "boolean", frames,
                                                           track.visible)
            anim.clips[MPath(("meshcat", *p.split("/")))] = clip
        return mc.SetAnimation(anim, play=True, repetitions=1)

    def html(self) -> str:
        """One self-contained HTML page: meshcat's viewer, the scene and the animation."""
        import meshcat
        import umsgpack

        js_path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
        script = js_path.read_text(encoding="utf-8")
        blobs = [base64.b64encode(umsgpack.packb(cmd.lower())).decode("ascii")
                 for cmd in [*self.commands(share_meshes=True), self.animation()]]
        legend = "".join(
            f'<div><span style="display:inline-block;width:1.6em;height:0.35em;'
            f'vertical-align:middle;background:#{color:06x}"></span> {html_lib.escape(text)}'
            f"</div>" for color, text in self.legend)
        legend += "".join(f"<div>{html_lib.escape(note)}</div>" for note in self.notes)
        legend += ("<div>time controls: Open Controls &rarr; Animations (play, pause, time, "
                   "timeScale)</div>")
        return _PAGE.format(title=html_lib.escape(self.title), script=script, legend=legend,
                            commands=json.dumps(blobs), duration=float(self.times[-1]))


def _loads_of(result: Result, notes: list[str]) -> list[Load]:
    """The loads recorded in a result's scenario (``meta``); callables noted, not drawn.

    Profile tables (ramp, step, ..., table files) are rebuilt with the scenario reader's
    profile parser; one that cannot be (e.g. a table file moved away) is noted, not drawn.
    """
    from ..motion.profiles import profile_from_table

    entries = result.meta.get("scenario", {}).get("loads", []) or []
    loads = []
    for i, entry in enumerate(entries):
        label = entry.get("name") or f"load on {entry.get('frame')}"
        force = entry.get("force", [0.0, 0.0, 0.0])
        if isinstance(force, str):
            note = f"force of '{label}' is a Python function ({force}): no arrow"
            if note not in notes:
                notes.append(note)
            continue
        if isinstance(force, dict):
            try:
                force = profile_from_table(force, f"loads[{i}].force")
            except SpaceRobotError as exc:
                note = f"force of '{label}' cannot be rebuilt ({exc}): no arrow"
                if note not in notes:
                    notes.append(note)
                continue
        elif not np.any(np.asarray(force, dtype=float)):
            continue  # a pure moment: no force arrow
        point = entry.get("point", [0.0, 0.0, 0.0])
        loads.append(Load(str(entry["frame"]), force=force, point=point, name=label,
                          expressed_in=entry.get("expressed_in", "world")))
    return loads


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#spacerobot-legend {{ position: absolute; left: 8px; top: 8px; padding: 6px 10px;
  background: rgba(255,255,255,0.85); font: 13px sans-serif; border-radius: 4px; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="spacerobot-legend"><b>{title}</b>{legend}</div>
<script>
{script}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = {commands};
  for (var i = 0; i < commands.length; i++) {{
    var raw = atob(commands[i]);
    var bytes = new Uint8Array(raw.length);
    for (var j = 0; j < raw.length; j++) {{ bytes[j] = raw.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
  // one embedded copy per mesh: the visuals tagged spacerobotMeshOf take the carrier's
  var meshes = {{}};
  viewer.scene.traverse(function (o) {{
    var i = o.userData.spacerobotMesh;
    if (i !== undefined) {{ meshes[i] = o.geometry; }}
  }});
  viewer.scene.traverse(function (o) {{
    var i = o.userData.spacerobotMeshOf;
    if (i !== undefined) {{ o.geometry.dispose(); o.geometry = meshes[i]; }}
  }});
  window.spacerobotDuration = {duration};
  window.spacerobotReady = true;
}})();
</script>
</body>
</html>
"""


def pose_result(robot: Robot, q: np.ndarray, fps: float = 30.0) -> Result:
    """A still "result": the robot at configuration ``q`` (``spacerobot view URDF``).

    For :class:`Scene`, :func:`write_html` and :class:`LiveViewer`: two equal samples one
    animation frame apart; no end-effector paths, no loads.

    Raises:
        ValueError: If ``q`` is not a finite configuration of ``robot``.
    """
    q = np.array(robot.state(q).q)  # checks the size and finiteness
    joints = robot.joints(q)
    where = robot.source.name if robot.source is not None else "robot"
    title = f"spacerobot {where}: joints {', '.join(f'{v:.4g}' for v in joints)} [rad or m]"
    qs = np.vstack([q, q])
    empty = np.zeros((2, 0, 3))
    return Result(
        arrays={"t": np.array([0.0, 1.0 / fps]), "q": qs, "q_simulated": qs.copy(),
                "joint_names": np.array(robot.joint_names), "ee_names": np.array([], dtype=str),
                "ee_desired": empty, "ee_simulated": empty.copy()},
        meta={"robot": str(robot.source) if robot.source is not None else "",
              "momentum": "pose", "title": title})


# -- files -----------------------------------------------------------------------------------
def animation_html(results: Result | Mapping[str, Result], robot: Robot | str | Path | None = None,
                   **options: Any) -> str:
    """The self-contained HTML animation of ``results`` (see :class:`Scene` for options)."""
    return Scene(results, robot, **options).html()


def write_html(results: Result | Mapping[str, Result], path: str | Path,
               robot: Robot | str | Path | None = None, **options: Any) -> Path:
    """Write the HTML animation of ``results`` to ``path`` atomically; return the path.

    Raises:
        ResultError: If a result does not match the robot.
        ViewerError: If the file cannot be written.
    """
    path = check_writable_target(path, label="HTML file", error=ViewerError)
    page = animation_html(results, robot, **options)  # everything computed before writing
    return write_text_atomic(path, page, error=ViewerError)


# -- live viewer -----------------------------------------------------------------------------
class LiveViewer:
    """A meshcat server on 127.0.0.1 showing results, for the CLI and notebooks.

    Usage::

        with LiveViewer(result) as viewer:   # starts the server, sends the scene
            print(viewer.url)                # open it in a browser
            viewer.play(speed=2.0, loops=3)  # returns after three loops
        # the server process is gone here

    Args:
        results: A result or results by mode (see :class:`Scene`).
        robot: The robot (default: the URDF recorded in the result).
        host: Address the server binds (loopback only: ``127.0.0.1``).
        **options: Passed to :class:`Scene` (``which``, ``fps``, ``force_scale``, ...).

    Raises:
        ViewerError: If the server does not start.
    """

    def __init__(self, results: Result | Mapping[str, Result],
                 robot: Robot | str | Path | None = None, **options: Any) -> None:
        self.scene = Scene(results, robot, **options)
        self._proc: subprocess.Popen[bytes] | None = None
        self._proc, self.zmq_url, self.url = start_server()
        import atexit

        atexit.register(self.close)
        try:
            self._connect()
            for cmd in self.scene.commands():
                self._send(cmd)
        except BaseException:
            self.close()
            raise

    def _connect(self) -> None:
        import zmq

        self._socket: Any = zmq.Context.instance().socket(zmq.REQ)
        self._socket.setsockopt(zmq.LINGER, 0)
        self._socket.setsockopt(zmq.RCVTIMEO, 10000)
        self._socket.connect(self.zmq_url)

    def _send(self, command: Any) -> None:
        import umsgpack
        import zmq

        data = command.lower()
        self._socket.send_multipart([data["type"].encode(), data["path"].encode(),
                                     umsgpack.packb(data)])
        try:
            self._socket.recv()
        except zmq.Again as exc:
            raise ViewerError(f"meshcat server at {self.zmq_url} does not answer") from exc

    @property
    def pid(self) -> int | None:
        """Process id of the server, or ``None`` once closed."""
        return self._proc.pid if self._proc is not None else None

    @property
    def duration(self) -> float:
        """Length of the motion [s]."""
        return float(self.scene.times[-1])

    def show(self, t: float) -> None:
        """Show the robot at time ``t`` [s] (the nearest animation frame)."""
        k = int(np.argmin(np.abs(self.scene.times - t)))
        for cmd in self.scene._frame_commands(k):
            self._send(cmd)

    def play(self, speed: float = 1.0, loops: int | None = 1,
             on_frame: Callable[[float], None] | None = None) -> None:
        """Play the motion at ``speed`` times real time, ``loops`` times (``None``: forever).

        Raises:
            ViewerError: On a speed that is not a finite number > 0 or a negative ``loops``.
        """
        if not (speed > 0 and np.isfinite(speed)):
            raise ViewerError(f"speed must be a finite number > 0, got {speed}")
        if loops is not None and loops < 0:
            raise ViewerError(f"loops must be >= 0 or None, got {loops}")
        done = 0
        while loops is None or done < loops:
            start = time.monotonic()
            for k, t in enumerate(self.scene.times):
                wait = start + t / speed - time.monotonic()
                if wait > 0:
                    time.sleep(wait)
                for cmd in self.scene._frame_commands(k):
                    self._send(cmd)
                if on_frame is not None:
                    on_frame(float(t))
            done += 1

    def close(self) -> None:
        """Stop the server process (idempotent)."""
        sock = getattr(self, "_socket", None)
        if sock is not None:
            sock.close(0)
            self._socket = None
        if self._proc is not None:
            stop_server(self._proc)
            self._proc = None

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def start_server(timeout: float = 20.0) -> tuple[subprocess.Popen[bytes], str, str]:
    """Start ``spacerobot.viz._meshcat_server`` (meshcat bound to 127.0.0.1) as a child process.

    Returns:
        ``(process, zmq_url, web_url)``.

    Raises:
        ViewerError: If it does not report its URLs within ``timeout`` [s].
    """
    env = dict(os.environ)
    package_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
    proc = subprocess.Popen(
        [sys.executable, "-u", "-m", "spacerobot.viz._meshcat_server",
         "--parent", str(os.getpid())],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, env=env,
        start_new_session=True)  # a Ctrl-C in the terminal reaches the parent, which stops it
    assert proc.stdout is not None
    urls: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    while len(urls) < 2 and time.monotonic() < deadline:
        line = proc.stdout.readline().decode("utf-8", "replace").strip()
        if not line and proc.poll() is not None:
            break
        key, _, value = line.partition("=")
        if key in ("zmq_url", "web_url"):
            urls[key] = value
    if len(urls) < 2:
        stop_server(proc)
        raise ViewerError(f"the meshcat server did not start (exit status {proc.poll()})")
    return proc, urls["zmq_url"], urls["web_url"]


def stop_server(proc: subprocess.Popen[bytes], timeout: float = 5.0) -> None:
    """Terminate the server process and wait for it (kill it if it does not stop)."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    if proc.stdout is not None:
        proc.stdout.close()


def load_for_view(paths: Iterable[str | Path]) -> tuple[dict[str, Result], dict[str, str]]:
    """Read result files for viewing; a ``compare`` folder gives both of its results.

    Returns:
        ``(results by mode, file name by mode)``.

    Raises:
        ResultError: On a missing or invalid file, or two results of the same mode.
    """
    results: dict[str, Result] = {}
    sources: dict[str, str] = {}
    expanded: list[Path] = []
    for p in map(Path, paths):
        subs = [p / m / "result.npz" for m in ("ignored", "considered")]
        if p.is_dir() and not (p / "result.npz").exists() and all(s.is_file() for s in subs):
            expanded += subs
        else:
            expanded.append(p)
    for path in expanded:
        res = Result.load(path)
        if res.mode in results:
            raise ResultError(f"{path}: a second result with momentum '{res.mode}' (the first "
                              f"is {sources[res.mode]}); give at most one per mode")
        results[res.mode] = res
        sources[res.mode] = str(path)
    return results, sources
