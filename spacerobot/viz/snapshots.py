"""Stroboscopic snapshots of a replayed motion (paper Fig. 3) in top, side, front or 3-D views.

A view is a projection of the world frame: ``top`` (x–y, seen from +z), ``side`` (x–z,
seen from −y), ``front`` (y–z, seen from +x) or ``3d`` (an axonometric 3-D panel).
:func:`choose_views` picks them from the motion: a planar robot moving in a coordinate
plane gets that plane's view alone (the paper's robot: ``top``); any other motion gets the
view of its plane (or, for a motion in all three axes, the vertical view that shows it
best) and a 3-D view. Each snapshot carries its time [s]; the legend is drawn once per
figure. matplotlib is imported only inside these functions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import PlotError, SpaceRobotError
from ..model.robot import Robot
from ..runs.results import Result
from .viewer import visual_model

#: The snapshot views and the world axes each one shows (``3d``: all three).
VIEWS: dict[str, tuple[int, ...]] = {"top": (0, 1), "side": (0, 2), "front": (1, 2),
                                     "3d": (0, 1, 2)}
_VIEW_TITLES = {"top": "top view (x–y)", "side": "side view (x–z)",
                "front": "front view (y–z)", "3d": "3-D view"}
_PLANE_OF_FLAT_AXIS = {2: "top", 1: "side", 0: "front"}
_AXES = ("x", "y", "z")
#: An axis along which the paths move by less than this fraction of their largest motion
#: (or less than :data:`_FLAT_ABS`) is "flat": the motion lies in the plane of the others.
_FLAT_REL = 0.01
_FLAT_ABS = 1e-6  # [m]
#: The robot is planar when its joints spread along an axis by less than this fraction of
#: their largest spread.
_PLANAR_REL = 1e-6


def parse_views(text: str | Sequence[str] | None) -> tuple[str, ...] | None:
    """Views from ``"side,3d"`` or a list; ``None`` or ``"auto"`` means :func:`choose_views`.

    Raises:
        PlotError: On an unknown view or an empty list.
    """
    if text is None or (isinstance(text, str) and text.strip().lower() == "auto"):
        return None
    items = text.split(",") if isinstance(text, str) else list(text)
    views = tuple(dict.fromkeys(str(v).strip().lower() for v in items if str(v).strip()))
    bad = [v for v in views if v not in VIEWS]
    if bad or not views:
        raise PlotError(f"snapshot view '{', '.join(bad) or text}' unknown; valid: "
                        f"{', '.join(VIEWS)} (comma-separated), or auto")
    return views


def _flat(extent: np.ndarray, rel: float, floor: float) -> np.ndarray:
    """Which of the three axes are flat, given the extents (3,) [m]."""
    return extent <= max(rel * float(extent.max()), floor)


def _joint_points(results: Mapping[str, Result], robot: Robot, picks: int = 6) -> np.ndarray:
    """The joint origins of the robot at a few replayed samples of every result, (n, 3) [m]."""
    model, data = robot.model, robot.model.createData()
    points = []
    for res in results.values():
        qs = res.arrays["q_simulated"]
        for k in np.unique(np.linspace(0, len(qs) - 1, picks).round().astype(int)):
            pin.forwardKinematics(model, data, qs[k])
            points += [data.oMi[j].translation.copy() for j in range(1, model.njoints)]
    return np.array(points)


def choose_views(results: Mapping[str, Result], robot: Robot) -> tuple[str, ...]:
    """The views that show the motion (see the module docstring).

    The motion is the end-effector paths (desired and replayed, every result): the extent
    of each path along x, y and z, the largest over the paths. When the paths move along
    at most one axis (holds, a straight line along an axis), the robot's spread decides.
    """
    paths = [res.arrays[key][:, i] for res in results.values()
             for key in ("ee_desired", "ee_simulated") for i in range(res.arrays[key].shape[1])]
    motion = np.max([np.ptp(p, axis=0) for p in paths], axis=0)
    spread = np.ptp(_joint_points(results, robot), axis=0)
    planar = _flat(spread, _PLANAR_REL, 1e-12)
    moving = ~_flat(motion, _FLAT_REL, _FLAT_ABS)
    if moving.sum() < 2:  # no plane of motion: the robot's shape decides
        motion = np.maximum(motion, spread)
        moving = ~_flat(motion, _FLAT_REL, _FLAT_ABS)
    if moving.sum() == 2:
        plane = _PLANE_OF_FLAT_AXIS[int(np.flatnonzero(~moving)[0])]
        robot_in_plane = planar.sum() == 1 and not moving[planar].any()
        return (plane,) if robot_in_plane else (plane, "3d")
    if moving.sum() < 2:
        return ("top",)  # a single point: nothing to choose
    return ("side" if motion[0] >= motion[1] else "front", "3d")


def _satellite_edges(robot: Robot) -> np.ndarray | None:
    """The 12 edges of the satellite's box visual in its frame, (12, 2, 3) [m], or None."""
    try:
        import coal

        visuals = visual_model(robot, meshes=False)  # the box alone: no mesh file read
    except (ImportError, SpaceRobotError):
        return None
    for obj in visuals.geometryObjects:
        if obj.parentJoint == 1 and isinstance(obj.geometry, coal.Box):
            half = np.asarray(obj.geometry.halfSide)
            corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                                for sz in (-1, 1)]) * half
            edges = [(a, b) for a in range(8) for b in range(a + 1, 8)
                     if np.count_nonzero(corners[a] != corners[b]) == 1]
            return np.array([[obj.placement.act(corners[a]), obj.placement.act(corners[b])]
                             for a, b in edges])
    return None


def _polyline(segments: np.ndarray) -> np.ndarray:
    """Segments (m, 2, 3) as one polyline with NaN breaks, (3m, 3)."""
    gaps = np.full((len(segments), 1, 3), np.nan)
    return np.concatenate([segments, gaps], axis=1).reshape(-1, 3)


def _draw(ax: Any, points: np.ndarray, axes: tuple[int, ...], style: str, **kwargs: Any) -> Any:
    """Plot the world points (n, 3) projected on ``axes``; returns the line."""
    (line,) = ax.plot(*(points[:, a] for a in axes), style, **kwargs)
    return line


def _label_time(ax: Any, point: np.ndarray, axes: tuple[int, ...], t: float, alpha: float,
                gid: str, right: bool) -> None:
    """The time [s] of a snapshot at ``point`` (world [m]), on its right or its left."""
    text, side = f"{t:.3g} s", "left" if right else "right"
    if len(axes) == 3:
        artist = ax.text(*point, text, fontsize="x-small", alpha=alpha, ha=side)
    else:
        artist = ax.annotate(text, (point[axes[0]], point[axes[1]]),
                             xytext=(4 if right else -4, 3), textcoords="offset points",
                             fontsize="x-small", alpha=alpha, ha=side)
    artist.set_gid(gid)


def _equal_3d(ax: Any, points: np.ndarray) -> None:
    """Equal scales on a 3-D axes that holds ``points`` (n, 3) [m]."""
    points = points[np.isfinite(points).all(axis=1)]
    lo, hi = points.min(axis=0), points.max(axis=0)
    half = max(float((hi - lo).max()) / 2, 1e-3) * 1.05
    for setter, mid in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), (lo + hi) / 2):
        setter(mid - half, mid + half)
    ax.set_box_aspect((1, 1, 1))


def figure_snapshots(results: Mapping[str, Result], robot: Robot,
                     views: Sequence[str] | None = None, count: int = 6,
                     title: str = "result") -> Any:
    """Snapshots of the replayed motion with the desired and replayed end-effector paths.

    One row per view, one column per momentum mode; each snapshot labelled with its time
    [s], later snapshots darker.

    Args:
        results: Results by momentum mode.
        robot: Their robot.
        views: Names from :data:`VIEWS`; ``None`` chooses them (:func:`choose_views`).
        count: Snapshots per panel.
        title: The scenario's name, for the figure title.

    Raises:
        PlotError: On an unknown view.
    """
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    chosen = parse_views(views) if views is not None else None
    views = chosen if chosen is not None else choose_views(results, robot)
    fig = Figure(figsize=(max(5.5 * len(results), 7.5), 5.0 * len(views)), layout="constrained")
    fig.suptitle(f"{title}: snapshots (replay) and end-effector paths; labels: time [s]")
    grid = fig.add_gridspec(len(views), len(results))
    model, data = robot.model, robot.model.createData()
    edges = _satellite_edges(robot)
    for c, (mode, res) in enumerate(results.items()):
        qs, t = res.arrays["q_simulated"], res.arrays["t"]
        picks = np.unique(np.linspace(0, len(qs) - 1, count).round().astype(int))
        names = [str(n) for n in res.arrays["ee_names"]]
        des, sim = res.arrays["ee_desired"], res.arrays["ee_simulated"]
        mover = int(np.argmax([np.ptp(des[:, i], axis=0).max() for i in range(len(names))]))
        frames = []
        for k in picks:
            pin.forwardKinematics(model, data, qs[k])
            pin.updateFramePlacements(model, data)
            chains = []
            for arm in robot.arms:
                chain = [data.oMi[j].translation.copy() for j in arm.joint_ids]
                if arm.tip_frame:
                    chain.append(data.oMf[robot.frame_id(arm.tip_frame)].translation.copy())
                chains.append(np.array(chain))
            box = None if edges is None else _polyline(
                np.array([[data.oMi[1].act(p) for p in e] for e in edges]))
            frames.append((k, chains, box))
        for r, view in enumerate(views):
            axes = VIEWS[view]
            ax = fig.add_subplot(grid[r, c], projection="3d" if view == "3d" else None)
            drawn = [des.reshape(-1, 3), sim.reshape(-1, 3)]
            for n, (k, chains, box) in enumerate(frames):
                alpha = 0.25 + 0.75 * n / max(len(frames) - 1, 1)
                if box is not None:
                    _draw(ax, box, axes, "-", color="0.4", alpha=alpha, lw=1)
                    drawn.append(box)
                for chain in chains:
                    _draw(ax, chain, axes, "o-", color="C0", alpha=alpha, lw=1.5, ms=3)
                    drawn.append(chain)
                _label_time(ax, sim[k, mover], axes, float(t[k]), alpha,  # sides alternate
                            f"snapshots/{mode}/{view}/time/{n}", right=n % 2 == 0)
            for i, name in enumerate(names):
                _draw(ax, des[:, i], axes, "-", color="C2", lw=2).set_gid(
                    f"snapshots/{mode}/{view}/{name}/desired")
                _draw(ax, sim[:, i], axes, "--", color="C3", lw=1.5).set_gid(
                    f"snapshots/{mode}/{view}/{name}/simulated")
            ax.set_title(f"momentum {mode}: {_VIEW_TITLES[view]}")
            ax.set_xlabel(f"{_AXES[axes[0]]} [m]")
            ax.set_ylabel(f"{_AXES[axes[1]]} [m]")
            if view == "3d":
                ax.set_zlabel("z [m]")
                _equal_3d(ax, np.concatenate(drawn))
            else:
                ax.set_aspect("equal", adjustable="datalim")
                ax.grid(True, alpha=0.3)
    handles = [Line2D([], [], color="C0", marker="o", ms=3, label="robot (replay; later = "
                      "darker)"),
               Line2D([], [], color="C2", lw=2, label="desired path"),
               Line2D([], [], color="C3", ls="--", lw=1.5, label="replayed path")]
    if edges is not None:
        handles.insert(1, Line2D([], [], color="0.4", lw=1, label="satellite"))
    fig.legend(handles=handles, loc="outside lower center",
               ncol=len(handles) if len(results) > 1 else 2, fontsize="small")
    return fig

