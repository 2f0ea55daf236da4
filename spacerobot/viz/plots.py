"""Figures like the paper's (Figs. 3–8), and the ones a researcher adds, with matplotlib (Agg).

* ``snapshots`` (Fig. 3): stroboscopic snapshots of the robot with the desired and the
  replayed end-effector paths, one column per momentum mode, one row per view (top, side,
  front, 3-D; chosen from the motion, see :mod:`spacerobot.viz.snapshots`);
* ``ee_error`` (Figs. 4–5): replayed end-effector errors per tracked axis, per
  end-effector, one line per mode: signed [mm], or ``log=True`` |e| [m] on a log axis with
  the tolerance drawn (both modes visible at once: ~cm and ~1e-9 m);
* ``torques`` (Fig. 6): planned joint torques [N·m], per joint, one line per mode;
* ``joints`` (Fig. 7): planned joint positions [rad], per joint, one line per mode;
* ``momentum`` (Fig. 8): linear [kg·m/s] and angular [kg·m²/s] momentum about the world
  origin, planned (solid) and replayed (dashed), one column per mode;
* ``condition``: the condition number of the generalized Jacobian along the plan (log
  axis) with the scenario's ``warn_condition``; made when the results hold ``condition``
  (:func:`skipped_figures` says why it is not, for results saved before it).

Each figure has one legend. Every data line carries a ``gid`` (e.g.
``"ee_error/arm1_ee/x/considered"``) so that tests and scripts can find it. matplotlib is
imported only inside these functions.
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import PlotError, ResultError
from ..model.robot import Robot
from ..runs.atomic import atomic_path, check_writable_target
from ..runs.results import Result
from .snapshots import VIEWS, figure_snapshots, parse_views
from .viewer import as_results, check_robot, load_for_view, robot_for

__all__ = ["FIGURES", "FORMATS", "VIEWS", "figures", "load_results", "parse_formats",
           "parse_views", "skipped_figures", "write_figures", "write_plots"]

#: File formats of :func:`write_plots`.
FORMATS = ("png", "svg", "pdf")
#: Figure names, in the paper's order, then the condition number.
FIGURES = ("snapshots", "ee_error", "torques", "joints", "momentum", "condition")
_STYLE = {"considered": "-", "ignored": "--"}
_AXES = ("x", "y", "z")
#: Results given as saved files: a result.npz, its folder or a compare folder, or several.
ResultFiles = str | Path | Sequence[str | Path]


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


def _decorate(ax: Any, title: str, xlabel: str, ylabel: str) -> None:
    """A panel's title, axis labels and grid (the legend is the figure's: :func:`_legend`)."""
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def _legend(fig: Any, handles: list[Any] | None = None) -> None:
    """One legend for the figure, below the panels: ``handles``, or every distinct label."""
    if handles is None:
        seen: dict[str, Any] = {}
        for ax in fig.axes:
            for handle, label in zip(*ax.get_legend_handles_labels()):
                seen.setdefault(label, handle)
        handles = list(seen.values())
    if handles:  # ~2.5 inches per entry: a row no wider than the figure
        width = float(fig.get_size_inches()[0])
        fig.legend(handles=handles, loc="outside lower center",
                   ncol=min(len(handles), max(2, int(width / 2.5))), fontsize="small")


def _scenario(results: Mapping[str, Result]) -> str:
    first = next(iter(results.values()))
    return str(first.meta.get("scenario_name", "result"))


def _planner_setting(res: Result, key: str) -> float | None:
    """A ``[planner]`` value the result's ``meta`` records, or None."""
    for table in ((res.meta.get("scenario") or {}).get("planner"), res.meta.get("planner"),
                  res.meta.get("accuracy"), res.meta.get("diagnostics")):
        if isinstance(table, dict) and isinstance(table.get(key), (int, float)):
            return float(table[key])
    return None


def _tolerances(results: Mapping[str, Result]) -> list[float]:
    """The distinct position tolerances [m] the results record."""
    found = (_planner_setting(res, "tolerance") for res in results.values())
    return list(dict.fromkeys(v for v in found if v is not None))


def figure_ee_error(results: Mapping[str, Result], log: bool = False) -> Any:
    """End-effector errors (replay − reference) per axis (paper Figs. 4–5).

    Args:
        results: Results by momentum mode.
        log: Draw |e| [m] on a log axis with the tolerance as a line (else e [mm]).
    """
    first = next(iter(results.values()))
    names = [str(n) for n in first.arrays["ee_names"]]
    axes_mask = first.arrays.get("task_axes")
    axes_idx = [0, 1]
    if axes_mask is not None and np.any(axes_mask[:, 2]):
        axes_idx = [0, 1, 2]
    tolerances = _tolerances(results)
    said = (", ".join(f"{v:.3g}" for v in tolerances) + " m") if tolerances else \
        "not recorded"
    what = "|error| (replay − reference), log scale" if log else \
        "errors (replay − reference)"
    fig, axs = _figure(len(names), len(axes_idx),
                       f"{_scenario(results)}: end-effector {what}; tolerance {said}")
    for i, name in enumerate(names):
        for c, j in enumerate(axes_idx):
            ax = axs[i][c]
            for mode, res in results.items():
                err = (res.arrays["ee_simulated"][:, i, j] - res.arrays["ee_desired"][:, i, j])
                (line,) = ax.plot(res.arrays["t"], np.abs(err) if log else err * 1e3,
                                  _STYLE.get(mode, "-"), label=_label(mode))
                line.set_gid(f"ee_error/{name}/{_AXES[j]}/{mode}")
            tracked = axes_mask is None or bool(axes_mask[i, j])
            if log:
                ax.set_yscale("log", nonpositive="mask")  # exact zeros (t = 0) leave a gap
                for k, tol in enumerate(tolerances):
                    ax.axhline(tol, color="k", lw=1, ls=":" if k else "-.",
                               label=f"tolerance {tol:.3g} m").set_gid(f"ee_error/tolerance/{k}")
            _decorate(ax, f"{name}: {_AXES[j]}" + ("" if tracked else " (not tracked)"),
                      "time [s]", f"|error {_AXES[j]}| [m]" if log else
                      f"error {_AXES[j]} [mm]")
    _legend(fig)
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
    _legend(fig)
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
    from matplotlib.lines import Line2D

    fig, axs = _figure(2, len(results), f"{_scenario(results)}: system momentum about the "
                       "world origin (solid: plan, dashed: replay)")
    for c, (mode, res) in enumerate(results.items()):
        for r, (part, unit, off) in enumerate((("linear P", "kg·m/s", 0),
                                               ("angular L", "kg·m²/s", 3))):
            ax = axs[r][c]
            for j, axis in enumerate(_AXES):
                (line,) = ax.plot(res.arrays["t"], res.arrays["momentum"][:, off + j], "-",
                                  color=f"C{j}")
                line.set_gid(f"momentum/{mode}/{part[-1]}{axis}/planned")
                if "momentum_simulated" in res.arrays:
                    (line,) = ax.plot(res.arrays["t"],
                                      res.arrays["momentum_simulated"][:, off + j], "--",
                                      color=f"C{j}")
                    line.set_gid(f"momentum/{mode}/{part[-1]}{axis}/simulated")
            _decorate(ax, f"{part} ({_label(mode)})", "time [s]", f"{part} [{unit}]")
    handles = [Line2D([], [], color=f"C{j}", label=f"{axis} component")
               for j, axis in enumerate(_AXES)]
    handles += [Line2D([], [], color="k", ls="-", label="plan"),
                Line2D([], [], color="k", ls="--", label="replay")]
    _legend(fig, handles)
    return fig


def _condition(res: Result, where: str) -> np.ndarray | None:
    """The result's ``condition`` array (N,), or None when it has none.

    Raises:
        ResultError: If it is not one number per time sample.
    """
    cond = res.arrays.get("condition")
    if cond is None:
        return None
    n = len(res.arrays["t"])
    if cond.shape != (n,) or not np.issubdtype(cond.dtype, np.number):
        raise ResultError(f"{where}: key 'condition' has shape {cond.shape} ({cond.dtype}), "
                          f"expected ({n},) numbers: one per time sample")
    return cond


def skipped_figures(results: Result | Mapping[str, Result]) -> dict[str, str]:
    """Figures of :data:`FIGURES` that :func:`figures` leaves out or draws in part, and why.

    Only ``condition`` can be: results saved before the condition number was recorded
    have no ``condition`` array.
    """
    res = as_results(results)
    lacking = [mode for mode, r in res.items() if r.arrays.get("condition") is None]
    if not lacking:
        return {}
    if len(lacking) == len(res):
        return {"condition": "not drawn: the results have no 'condition' array (saved "
                             "before it was recorded)"}
    return {"condition": f"momentum {', '.join(lacking)} not drawn: no 'condition' array "
                         "in that result (saved before it was recorded)"}


def figure_condition(results: Mapping[str, Result]) -> Any | None:
    """Condition number of the generalized Jacobian along the plan (log axis), or None.

    Draws the results that have a ``condition`` array, one line per mode, their largest
    value marked, and the scenario's ``warn_condition`` (the default when it records none).

    Raises:
        ResultError: If a ``condition`` array is not one number per time sample.
    """
    found = {mode: c for mode, res in results.items()
             if (c := _condition(res, f"result '{mode}'")) is not None}
    if not found:
        return None
    fig, axs = _figure(1, 1, f"{_scenario(results)}: condition number of the generalized "
                       "Jacobian (plan)", width=7.0, height=3.8)
    ax = axs[0][0]
    for mode, cond in found.items():
        t = results[mode].arrays["t"]
        (line,) = ax.plot(t, cond, _STYLE.get(mode, "-"), label=_label(mode))
        line.set_gid(f"condition/{mode}")
        if np.isfinite(cond).any():
            k = int(np.nanargmax(cond))
            ax.plot([t[k]], [cond[k]], "o", color=line.get_color(), ms=5,
                    label=f"largest ({mode}): {cond[k]:.3g} at {t[k]:.3g} s")
    default = _default_warn_condition()
    warns: dict[float, str] = {}  # the scenario records it when it is not the default
    for mode in found:
        value = _planner_setting(results[mode], "warn_condition")
        warns.setdefault(default if value is None else value,
                         " (default)" if value is None else "")
    for k, (value, note) in enumerate(warns.items()):
        ax.axhline(value, color="C3", lw=1, ls=":" if k else "-.",
                   label=f"warn_condition {value:.3g}{note}").set_gid(f"condition/warn/{k}")
    ax.set_yscale("log", nonpositive="mask")
    _decorate(ax, "", "time [s]", "condition number [-]")
    _legend(fig)
    return fig


def _default_warn_condition() -> float:
    """The ``[planner] warn_condition`` of a scenario that does not set it."""
    import dataclasses

    from ..inputs.scenario import Scenario

    return float(next(f.default for f in dataclasses.fields(Scenario)
                      if f.name == "warn_condition"))


def load_results(paths: ResultFiles) -> dict[str, Result]:
    """Saved results by mode: result.npz files, their folders or ``compare`` folders.

    A ``compare`` folder gives both of its results, or the one it holds (the other mode
    failed).

    Raises:
        ResultError: On a missing file, a file that is not a result, two of one mode, or a
            ``condition`` array that is not one number per time sample.
    """
    items = [paths] if isinstance(paths, (str, Path)) else list(paths)
    if not items:
        raise ResultError("no result file given")
    expanded: list[str | Path] = []
    for item in map(Path, items):  # a compare folder where one mode failed: the other
        modes = [item / m / "result.npz" for m in ("ignored", "considered")]
        if item.is_dir() and not (item / "result.npz").exists() and any(
                m.is_file() for m in modes):
            expanded += [m for m in modes if m.is_file()]
        else:
            expanded.append(item)
    results, sources = load_for_view(expanded)
    for mode, res in results.items():
        _condition(res, sources[mode])  # a bad array is said with its file
    return results


def _as_results(results: Result | Mapping[str, Result] | ResultFiles) -> dict[str, Result]:
    if isinstance(results, (str, Path)) or (
            isinstance(results, Sequence) and not isinstance(results, Mapping)):
        return load_results(results)
    return as_results(results)


def figures(results: Result | Mapping[str, Result] | ResultFiles,
            robot: Robot | str | Path | None = None, *, log: bool = False,
            views: str | Sequence[str] | None = None) -> dict[str, Any]:
    """The figures (matplotlib ``Figure`` objects) by name (see :data:`FIGURES`).

    Args:
        results: Results by mode, one result, or saved ones (see :func:`load_results`).
        robot: Their robot (default: the URDF the results record).
        log: The error plot on a log axis (|e| [m], with the tolerance).
        views: Snapshot views (:data:`VIEWS`, a list or ``"side,3d"``); ``None`` or
            ``"auto"`` chooses them from the motion.

    Returns:
        Every figure of :data:`FIGURES` but those of :func:`skipped_figures`.

    Raises:
        PlotError: On an unknown view.
        ResultError: If a result does not match the robot, or a saved one cannot be read.
    """
    chosen = parse_views(views)
    res = _as_results(results)
    first_mode = next(iter(res))
    rob = robot_for(res[first_mode], robot, f"result '{first_mode}'")
    for mode, r in res.items():
        check_robot(r, rob, f"result '{mode}'")
    out = {
        "snapshots": figure_snapshots(res, rob, chosen, title=_scenario(res)),
        "ee_error": figure_ee_error(res, log),
        "torques": figure_torques(res),
        "joints": figure_joints(res, rob),
        "momentum": figure_momentum(res),
        "condition": figure_condition(res),
    }
    return {name: fig for name, fig in out.items() if fig is not None}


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


def write_plots(results: Result | Mapping[str, Result] | ResultFiles, out_dir: str | Path,
                formats: str | Sequence[str] = ("png",),
                robot: Robot | str | Path | None = None, dpi: int = 120, *,
                log: bool = False, views: str | Sequence[str] | None = None) -> list[Path]:
    """Write every figure as ``out_dir/NAME.FORMAT``; all or nothing.

    The figures are drawn into temporary files first and renamed into place only when all
    of them succeeded. ``results`` may be saved ones: a ``result.npz``, its folder, a
    ``compare`` folder, or a list of them (no rerun).

    Args:
        results: Results by mode, one result, or saved ones.
        out_dir: The folder to write (created with its parents).
        formats: Among :data:`FORMATS`, a list or ``"png,pdf"``.
        robot: Their robot (default: the URDF the results record).
        dpi: Resolution of the raster formats [dots per inch].
        log: The error plot on a log axis (see :func:`figures`).
        views: Snapshot views (see :func:`figures`).

    Returns:
        The paths written (:func:`skipped_figures` says which figures are not).

    Raises:
        PlotError: On a bad format or view, or an unwritable folder.
        ResultError: If a result does not match the robot, or a saved one cannot be read.
    """
    fmts = parse_formats(formats)
    parse_views(views)
    out_dir = check_plot_target(out_dir)
    return write_figures(figures(results, robot, log=log, views=views), out_dir, fmts, dpi)


def write_figures(figs: Mapping[str, Any], out_dir: str | Path,
                  formats: str | Sequence[str] = ("png",), dpi: int = 120) -> list[Path]:
    """Write figures made by :func:`figures` as ``out_dir/NAME.FORMAT``; all or nothing.

    Raises:
        PlotError: On a bad format or an unwritable folder.
    """
    fmts = parse_formats(formats)
    out_dir = check_plot_target(out_dir)
    created = [d for d in (out_dir, *out_dir.parents) if not d.exists()]
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PlotError(f"{out_dir}: cannot create the folder ({exc.strerror or exc})") from exc
    try:
        return _write_all(figs, out_dir, fmts, dpi)
    except BaseException:
        for folder in created:  # the folders made for the figures go too (if still empty)
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


def _write_all(figs: Mapping[str, Any], out_dir: Path, fmts: tuple[str, ...],
               dpi: int) -> list[Path]:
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
