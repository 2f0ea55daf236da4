"""Figures like the paper's (Figs. 3–8) from results, with matplotlib's Agg backend.

* ``snapshots`` (Fig. 3): stroboscopic snapshots of the robot in the x–y plane with the
  desired and the replayed end-effector paths, one panel per momentum mode;
* ``ee_error`` (Figs. 4–5): replayed end-effector errors in x and y [mm], per end-effector,
  one line per mode;
* ``torques`` (Fig. 6): planned joint torques [N·m], per joint, one line per mode;
* ``joints`` (Fig. 7): planned joint positions [rad], per joint, one line per mode;
* ``momentum`` (Fig. 8): linear [kg·m/s] and angular [kg·m²/s] momentum about the world
  origin, planned (solid) and replayed (dashed), one column per mode.

Every data line carries a ``gid`` (e.g. ``"ee_error/arm1_ee/x/considered"``) so that tests
and scripts can find it. matplotlib is imported only inside these functions.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import PlotError, SpaceRobotError
from ..model.robot import Robot
from ..runs.atomic import atomic_path, check_writable_target
from ..runs.results import Result
from .viewer import as_results, check_robot, robot_for, visual_model

#: File formats of :func:`write_plots`.
FORMATS = ("png", "svg", "pdf")
#: Figure names, in the paper's order.
FIGURES = ("snapshots", "ee_error", "torques", "joints", "momentum")
_STYLE = {"considered": "-", "ignored": "--"}
_AXES = ("x", "y", "z")


def parse_formats(text: str | Sequence[str]) -> tuple[str, ...]:
    """Formats from ``"png,svg"`` or a list; each must be one of :data:`FORMATS`.

    Raises:
        PlotError: On an unknown or empty format list.
    """
    items = text.split(",") if isinstance(text, str) else list(text)
    formats = tuple(dict.fromkeys(f.strip().lower().lstrip(".") for f in items if f.strip()))
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise PlotError(f"plot format '{', '.join(bad) or text}' unknown; valid: "
                        f"{', '.join(FORMATS)} (comma-separated)")
    return formats


def _label(mode: str) -> str:
    return f"momentum {mode}"


def _figure(rows: int, cols: int, title: str, width: float = 5.0, height: float = 3.0) -> Any:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * cols, height * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    fig.suptitle(title)
    return fig, axes


def _decorate(ax: Any, title: str, xlabel: str, ylabel: str, **legend: Any) -> None:
    """A panel's title, axis labels, grid and legend."""
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", **legend)


def _scenario(results: Mapping[str, Result]) -> str:
    first = next(iter(results.values()))
    return str(first.meta.get("scenario_name", "result"))


def figure_ee_error(results: Mapping[str, Result]) -> Any:
    """End-effector errors (replay − reference) in x and y [mm] (paper Figs. 4–5)."""
    first = next(iter(results.values()))
    names = [str(n) for n in first.arrays["ee_names"]]
    axes_mask = first.arrays.get("task_axes")
    axes_idx = [0, 1]
    if axes_mask is not None and np.any(axes_mask[:, 2]):
        axes_idx = [0, 1, 2]
    fig, axs = _figure(len(names), len(axes_idx),
                       f"{_scenario(results)}: end-effector errors (replay − reference)")
    for i, name in enumerate(names):
        for c, j in enumerate(axes_idx):
            ax = axs[i][c]
            for mode, res in results.items():
                err = (res.arrays["ee_simulated"][:, i, j] - res.arrays["ee_desired"][:, i, j])
                (line,) = ax.plot(res.arrays["t"], err * 1e3, _STYLE.get(mode, "-"),
                                  label=_label(mode))
                line.set_gid(f"ee_error/{name}/{_AXES[j]}/{mode}")
            tracked = axes_mask is None or bool(axes_mask[i, j])
            _decorate(ax, f"{name}: {_AXES[j]}" + ("" if tracked else " (not tracked)"),
                      "time [s]", f"error {_AXES[j]} [mm]")
    return fig


def _per_joint(results: Mapping[str, Result], joints: list[str], title: str,
               values: Mapping[str, np.ndarray], ylabels: list[str], kind: str) -> Any:
    """One panel per joint, one line per mode: ``values[mode][:, k]`` against time."""
    cols = 2 if len(joints) > 1 else 1
    rows = -(-len(joints) // cols)
    fig, axs = _figure(rows, cols, f"{_scenario(results)}: {title}")
    for k, name in enumerate(joints):
        ax = axs[k // cols][k % cols]
        for mode, res in results.items():
            (line,) = ax.plot(res.arrays["t"], values[mode][:, k], _STYLE.get(mode, "-"),
                              label=_label(mode))
            line.set_gid(f"{kind}/{name}/{mode}")
        _decorate(ax, name, "time [s]", ylabels[k])
    for k in range(len(joints), rows * cols):
        axs[k // cols][k % cols].set_visible(False)
    return fig


def figure_torques(results: Mapping[str, Result]) -> Any:
    """Planned joint torques (paper Fig. 6)."""
    first = next(iter(results.values()))
    joints = [str(n) for n in first.arrays["joint_names"]]
    units = [str(u) for u in first.arrays.get("joint_units", ["N·m"] * len(joints))]
    values = {mode: res.arrays["tau"] for mode, res in results.items()}
    return _per_joint(results, joints, "joint torques", values,
                      [f"torque [{u}]" for u in units], "torques")


def figure_joints(results: Mapping[str, Result], robot: Robot) -> Any:
    """Planned joint positions (paper Fig. 7)."""
    joints = list(robot.joint_names)
    units = ["m" if u == "N" else "rad" for u in robot.joint_units]
    values = {mode: np.array([robot.joints(q) for q in res.arrays["q"]])
              for mode, res in results.items()}
    return _per_joint(results, joints, "joint positions (plan)", values,
                      [f"position [{u}]" for u in units], "joints")


def figure_momentum(results: Mapping[str, Result]) -> Any:
    """Linear and angular momentum about the world origin (paper Fig. 8)."""
    fig, axs = _figure(2, len(results), f"{_scenario(results)}: system momentum about the "
                       "world origin (solid: plan, dashed: replay)")
    for c, (mode, res) in enumerate(results.items()):
        for r, (part, unit, off) in enumerate((("linear P", "kg·m/s", 0),
                                               ("angular L", "kg·m²/s", 3))):
            ax = axs[r][c]
            for j, axis in enumerate(_AXES):
                (line,) = ax.plot(res.arrays["t"], res.arrays["momentum"][:, off + j], "-",
                                  color=f"C{j}", label=f"{part[-1]}{axis} plan")
                line.set_gid(f"momentum/{mode}/{part[-1]}{axis}/planned")
                if "momentum_simulated" in res.arrays:
                    (line,) = ax.plot(res.arrays["t"],
                                      res.arrays["momentum_simulated"][:, off + j], "--",
                                      color=f"C{j}", label=f"{part[-1]}{axis} replay")
                    line.set_gid(f"momentum/{mode}/{part[-1]}{axis}/simulated")
            _decorate(ax, f"{part} ({_label(mode)})", "time [s]", f"{part} [{unit}]", ncol=2)
    return fig


def _satellite_outline(robot: Robot) -> np.ndarray | None:
    """Corners (4, 3) of the satellite's box visual in its frame, or None."""
    try:
        import coal

        visuals = visual_model(robot)
    except (ImportError, SpaceRobotError):
        return None
    for obj in visuals.geometryObjects:
        if obj.parentJoint == 1 and isinstance(obj.geometry, coal.Box):
            hx, hy, _ = np.asarray(obj.geometry.halfSide)
            corners = np.array([[-hx, -hy, 0], [hx, -hy, 0], [hx, hy, 0], [-hx, hy, 0],
                                [-hx, -hy, 0]])
            return np.array([obj.placement.act(c) for c in corners])
    return None


def figure_snapshots(results: Mapping[str, Result], robot: Robot, count: int = 6) -> Any:
    """Stroboscopic snapshots of the replayed motion and the paths, x–y plane (Fig. 3)."""
    fig, axs = _figure(1, len(results), f"{_scenario(results)}: snapshots (replay) and "
                       "end-effector paths", width=5.5, height=5.0)
    model, data = robot.model, robot.model.createData()
    outline = _satellite_outline(robot)
    for c, (mode, res) in enumerate(results.items()):
        ax = axs[0][c]
        qs = res.arrays["q_simulated"]
        picks = np.unique(np.linspace(0, len(qs) - 1, count).round().astype(int))
        for n, k in enumerate(picks):
            alpha = 0.25 + 0.75 * n / max(len(picks) - 1, 1)
            pin.forwardKinematics(model, data, qs[k])
            pin.updateFramePlacements(model, data)
            if outline is not None:
                pts = np.array([data.oMi[1].act(p) for p in outline])
                ax.plot(pts[:, 0], pts[:, 1], "-", color="0.4", alpha=alpha, lw=1)
            for arm in robot.arms:
                chain = [data.oMi[j].translation for j in arm.joint_ids]
                if arm.tip_frame:
                    chain.append(data.oMf[robot.frame_id(arm.tip_frame)].translation)
                pts = np.array(chain)
                ax.plot(pts[:, 0], pts[:, 1], "o-", color="C0", alpha=alpha, lw=1.5, ms=3)
        names = [str(n) for n in res.arrays["ee_names"]]
        for i, name in enumerate(names):
            des, sim = res.arrays["ee_desired"][:, i], res.arrays["ee_simulated"][:, i]
            (line,) = ax.plot(des[:, 0], des[:, 1], "-", color="C2", lw=2,
                              label="desired" if i == 0 else None)
            line.set_gid(f"snapshots/{mode}/{name}/desired")
            (line,) = ax.plot(sim[:, 0], sim[:, 1], "--", color="C3", lw=1.5,
                              label="replayed" if i == 0 else None)
            line.set_gid(f"snapshots/{mode}/{name}/simulated")
        ax.set_aspect("equal", adjustable="datalim")
        _decorate(ax, _label(mode), "x [m]", "y [m]")
    return fig


def figures(results: Result | Mapping[str, Result], robot: Robot | str | Path | None = None,
            ) -> dict[str, Any]:
    """All figures (matplotlib ``Figure`` objects) by name (see :data:`FIGURES`).

    Raises:
        ResultError: If a result does not match the robot.
    """
    res = as_results(results)
    first_mode = next(iter(res))
    rob = robot_for(res[first_mode], robot, f"result '{first_mode}'")
    for mode, r in res.items():
        check_robot(r, rob, f"result '{mode}'")
    return {
        "snapshots": figure_snapshots(res, rob),
        "ee_error": figure_ee_error(res),
        "torques": figure_torques(res),
        "joints": figure_joints(res, rob),
        "momentum": figure_momentum(res),
    }


def check_plot_target(out_dir: str | Path) -> Path:
    """Fail early when ``out_dir`` cannot hold the figures.

    Raises:
        PlotError: If matplotlib is missing, ``out_dir`` is a file or an existing ancestor
            is not a writable folder.
    """
    try:
        import matplotlib  # noqa: F401
    except ImportError as exc:
        raise PlotError("figures need matplotlib: pip install 'spacerobot[viz]'") from exc
    return check_writable_target(out_dir, kind="folder", label="figures folder", error=PlotError)


def write_plots(results: Result | Mapping[str, Result], out_dir: str | Path,
                formats: str | Sequence[str] = ("png",),
                robot: Robot | str | Path | None = None, dpi: int = 120) -> list[Path]:
    """Write every figure as ``out_dir/NAME.FORMAT``; all or nothing.

    The figures are drawn into temporary files first and renamed into place only when all
    of them succeeded.

    Returns:
        The paths written.

    Raises:
        PlotError: On a bad format or an unwritable folder.
        ResultError: If a result does not match the robot.
    """
    fmts = parse_formats(formats)
    out_dir = check_plot_target(out_dir)
    return write_figures(figures(results, robot), out_dir, fmts, dpi)


def write_figures(figs: Mapping[str, Any], out_dir: str | Path,
                  formats: str | Sequence[str] = ("png",), dpi: int = 120) -> list[Path]:
    """Write figures made by :func:`figures` as ``out_dir/NAME.FORMAT``; all or nothing.

    Raises:
        PlotError: On a bad format or an unwritable folder.
    """
    fmts = parse_formats(formats)
    out_dir = check_plot_target(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PlotError(f"{out_dir}: cannot create the folder ({exc.strerror or exc})") from exc
    staged = [(name, fmt, out_dir / f"{name}.{fmt}") for name in figs for fmt in fmts]
    laid_out: set[str] = set()
    with contextlib.ExitStack() as stack:  # all replaced at the end, or none
        for name, fmt, target in staged:
            tmp = stack.enter_context(atomic_path(target, error=PlotError))
            figure = figs[name]
            figure.savefig(tmp, format=fmt, dpi=dpi)
            if name not in laid_out and len(fmts) > 1:
                # the constrained layout is found while drawing, in figure units (half the
                # time of a save): the other formats keep the one of the first
                figure.set_layout_engine("none")
                laid_out.add(name)
    return [target for *_, target in staged]
