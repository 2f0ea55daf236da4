"""Study plots: a metric against a swept value, or its distribution per value of a key.

:func:`plot_study` reads a study's ``summary.csv`` and draws the common "metric vs swept
value per mode" figure with matplotlib (no pyplot, no display needed); runs that did not
finish are left out and counted. :func:`plot_distribution` draws one box (or violin) of a
metric per value of a key (e.g. the momentum mode of a study with random plant errors);
runs without a value of the metric (an empty cell) are left out and counted. Axis labels
carry names and units: a metric's from the metric registry
(:mod:`spacerobot.runs.metrics`), a swept key's from the scenario key it sets (``dt
[s]``, ``force [N]``...; a ``scale`` axis is a plain factor). Either axis may be
logarithmic; points that a log axis cannot show (values ≤ 0) are counted and said.
"""

from __future__ import annotations

import json
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import BatchError
from ..runs.atomic import atomic_path, check_writable_target
from ..runs.batch import STUDY_FILE, load_summary


@dataclass
class StudyPlot:
    """A study figure and what it shows.

    Attributes:
        figure: The matplotlib figure.
        series: Per line: its hue value (``None`` without ``hue``), x and y values.
        not_ok: Runs of the summary left out because they failed.
        not_positive: Points of finished runs a log axis cannot show (x or y ≤ 0).
        artists: A distribution's matplotlib artists by ``boxplot``'s or ``violinplot``'s
            names, as lists (``"boxes"`` or ``"bodies"`` hold one per group); ``None`` for
            lines.
        no_value: Finished runs left out of a distribution for an empty cell.
        empty: Groups of a distribution with no value (not drawn), named
            ``"x = ..., hue = ..."``.
    """

    figure: Any
    series: list[tuple[str | None, list[float], list[float]]]
    not_ok: int
    not_positive: int = 0
    artists: dict[str, list[Any]] | None = None
    no_value: int = 0
    empty: list[str] = field(default_factory=list)


#: What ``batch-plot`` can draw: lines against a swept value, or distributions per group.
PLOT_KINDS = ("line", "box", "violin")


def _numeric(rows: list[dict[str, str]], column: str, columns: list[str]) -> list[float]:
    out = []
    for row in rows:
        cell = row[column]
        try:
            out.append(float(cell))
        except ValueError:
            numeric = [c for c in columns if _is_numeric_column(rows, c)]
            raise BatchError(f"column '{column}' is not numeric (run {row['run']}: {cell!r}); "
                             f"numeric columns: {', '.join(numeric)}") from None
    return out


def _is_numeric_column(rows: list[dict[str, str]], column: str) -> bool:
    try:
        [float(row[column]) for row in rows]
    except ValueError:
        return False
    return True


def _study(out_dir: str | Path) -> dict[str, Any]:
    """The study's ``study.json`` (empty if it is missing or unreadable)."""
    try:
        data = json.loads((Path(out_dir) / STUDY_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _swept(out_dir: str | Path) -> list[str]:
    """The swept columns recorded in ``study.json`` (empty if it is missing)."""
    swept = _study(out_dir).get("swept")
    return [str(c) for c in swept] if isinstance(swept, list) else []


#: Units of the scenario keys a study sweeps, by the last name of the key path.
KEY_UNITS = {"dt": "s", "duration": "s", "t_accel": "s", "t_cruise": "s", "t_decel": "s",
             "t_start": "s", "force": "N", "moment": "N·m", "position": "m",
             "base_position": "m", "start": "m", "end": "m", "point": "m", "base_rpy": "rad",
             "rpy": "rad", "start_rpy": "rad", "end_rpy": "rad", "tolerance": "m",
             "max_step": "s", "mass": "kg"}


def plot_study(out_dir: str | Path, x: str, y: str, hue: str | None = None, *,
               logx: bool = False, logy: bool = False) -> StudyPlot:
    """Plot column ``y`` of a study summary against column ``x``, one line per ``hue``.

    Args:
        out_dir: The study's output folder (``spacerobot batch --out``).
        x: A numeric column, e.g. a swept value (``force_scale``).
        y: A numeric metric column (``ee_err_mm.arm1_ee``, ``tau_peak.arm1_joint1``...).
        hue: A column whose values get one line each (``momentum``).
        logx: A logarithmic x axis.
        logy: A logarithmic y axis.

    Raises:
        BatchError: On an unknown or non-numeric column, no finished run, or several runs
            at one (hue, x) point (another swept key varies: give it as ``hue``).
    """
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise BatchError("batch-plot needs matplotlib: pip install 'spacerobot[batch]'") from None

    columns, rows, ok = _finished_rows(out_dir, (("x", x), ("y", y), ("hue", hue)))
    xs, ys = _numeric(ok, x, columns), _numeric(ok, y, columns)
    groups: dict[str | None, list[tuple[float, float, dict[str, str]]]] = {}
    for row, xv, yv in zip(ok, xs, ys):
        groups.setdefault(row[hue] if hue else None, []).append((xv, yv, row))
    figure = Figure(figsize=(6.4, 4.2), layout="constrained")
    axes = figure.add_subplot()
    series = []
    for key, points in groups.items():
        points.sort(key=lambda p: p[0])
        for a, b in zip(points, points[1:]):
            if a[0] == b[0]:
                differ = [c for c in _swept(out_dir) if c not in (x, hue) and c in columns
                          and a[2][c] != b[2][c]]
                raise BatchError(
                    f"runs {a[2]['run']} and {b[2]['run']} are both at {x} = {a[0]:g}"
                    + (f", {hue} = {key}" if hue else "") + ": they differ in "
                    f"{', '.join(differ) or 'nothing swept'}; give that key as hue")
        px, py = [p[0] for p in points], [p[1] for p in points]
        axes.plot(px, py, marker="o", label=f"{hue} = {key}" if hue else None)
        series.append((key, px, py))
    study = _study(out_dir)
    axes.set_xlabel(_label(x, study))
    axes.set_ylabel(_label(y, study))
    for flag, setter in ((logx, axes.set_xscale), (logy, axes.set_yscale)):
        if flag:
            with warnings.catch_warnings():  # no positive value: said below (not_positive)
                warnings.filterwarnings("ignore", "Data has no positive values")
                setter("log", nonpositive="mask")
    axes.grid(True, alpha=0.3, which="both" if logx or logy else "major")
    if hue:
        axes.legend()
    not_ok = len(rows) - len(ok)
    not_positive = sum(1 for xv, yv in zip(xs, ys) if (logx and xv <= 0) or (logy and yv <= 0))
    notes = [f"{not_ok} failed runs not shown"] if not_ok else []
    if not_positive:
        notes.append(f"{not_positive} points ≤ 0 not shown on the log axis")
    if notes:
        axes.set_title("; ".join(notes), fontsize="small")
    return StudyPlot(figure=figure, series=series, not_ok=not_ok, not_positive=not_positive)


def check_kind(kind: str) -> str:
    """A plot kind of :data:`PLOT_KINDS`.

    Raises:
        BatchError: On another one (the message lists the valid kinds).
    """
    if kind not in PLOT_KINDS:
        raise BatchError(f"plot kind {kind!r} unknown; valid: {', '.join(PLOT_KINDS)}")
    return kind


def plot_distribution(out_dir: str | Path, y: str, by: str | None = None, *,
                      x: str | None = None, kind: str = "box", logy: bool = False,
                      ) -> StudyPlot:
    """One box (or violin) of column ``y`` of a study summary per value of column ``by``.

    With ``x`` too, the values of ``x`` are categories along the x axis and each holds one
    box per value of ``by`` side by side (coloured per ``by``, with a legend). Values come
    in the order they first appear in the summary.

    Args:
        out_dir: The study's output folder (``spacerobot batch --out``).
        y: A numeric metric column (``ee_err_mm.arm1_ee``, ``saturation_share``...).
        by: A column whose values get one box each (``momentum``); ``None``: one box of
            every finished run (per ``x`` value).
        x: A column whose values are the categories of the x axis (``feedback``), or
            ``None``.
        kind: ``"box"`` or ``"violin"``.
        logy: A logarithmic y axis.

    Raises:
        BatchError: On an unknown kind or column, a non-numeric cell of ``y``, no finished
            run, no value of ``y``, or a violin of fewer than two distinct values (its
            density is not defined).
    """
    check_kind(kind)
    if kind == "line":
        raise BatchError("plot_distribution draws kind 'box' or 'violin'; for 'line' use "
                         "plot_study")
    try:
        from matplotlib.figure import Figure
        from matplotlib.patches import Patch
    except ImportError:
        raise BatchError("batch-plot needs matplotlib: pip install 'spacerobot[batch]'") from None

    columns, rows, ok = _finished_rows(out_dir, (("y", y), ("hue", by), ("x", x)))
    cat, sub = (x, by) if x else (by, None)  # the categories along x, the boxes within one
    groups: dict[tuple[str | None, str | None], list[float]] = {}
    no_value = 0
    for row in ok:
        values = groups.setdefault((row[cat] if cat else None, row[sub] if sub else None), [])
        if row[y] == "":
            no_value += 1
            continue
        values.extend(_numeric([row], y, columns))

    def name(key: tuple[str | None, str | None]) -> str:
        parts = [f"{c} = {v}" for c, v in zip((cat, sub), key) if c is not None]
        return ", ".join(parts) or "all runs"

    empty = [name(key) for key, values in groups.items() if not values]
    drawn = {key: values for key, values in groups.items() if values}
    if not drawn:
        raise BatchError(f"{Path(out_dir) / 'summary.csv'}: no finished run has a value of "
                         f"{y!r} ({no_value} empty cells)")
    if kind == "violin":
        for key, values in drawn.items():
            if len(set(values)) < 2:
                raise BatchError(f"{y} of {name(key)}: a violin needs at least 2 different "
                                 f"values, got {len(values)} run(s) at {values[0]:g}; draw "
                                 "kind 'box'")
    cats = list(dict.fromkeys(k[0] for k in groups))
    hues = list(dict.fromkeys(k[1] for k in groups))
    width = 0.8 / len(hues)
    figure = Figure(figsize=(6.4, 4.2), layout="constrained")
    axes = figure.add_subplot()
    artists: dict[str, list[Any]] = {}
    series = []
    for j, hue in enumerate(hues):
        keys = [key for key in drawn if key[1] == hue]
        if not keys:
            continue
        data = [drawn[key] for key in keys]
        positions = [cats.index(key[0]) + 1 + (j - (len(hues) - 1) / 2) * width for key in keys]
        color = f"C{j % 10}" if sub else None
        if kind == "box":
            made = axes.boxplot(data, positions=positions, widths=0.85 * width,
                                patch_artist=color is not None,
                                medianprops={"color": "black"} if color else None)
            for box in made["boxes"] if color else ():
                box.set_facecolor(color)
        else:
            made = axes.violinplot(data, positions=positions, widths=0.85 * width,
                                   showmedians=True)
            for body in made["bodies"] if color else ():
                body.set_facecolor(color)
        for part, value in made.items():
            artists.setdefault(part, []).extend(value if isinstance(value, list) else [value])
        series += [(name(key), [p] * len(v), v) for key, p, v in zip(keys, positions, data)]
    axes.set_xticks(range(1, len(cats) + 1),
                    [str(c) for c in cats] if cat else ["all runs"])
    study = _study(out_dir)
    if cat:
        axes.set_xlabel(_label(cat, study))
    axes.set_ylabel(_label(y, study))
    if sub:
        axes.legend([Patch(facecolor=f"C{j % 10}") for j in range(len(hues))],
                    [f"{by} = {h}" for h in hues])
    if logy:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "Data has no positive values")
            axes.set_yscale("log", nonpositive="mask")
    axes.grid(True, axis="y", alpha=0.3, which="both" if logy else "major")
    not_ok = len(rows) - len(ok)
    not_positive = sum(1 for values in drawn.values() for v in values if logy and v <= 0)
    notes = [f"{not_ok} failed runs not shown"] if not_ok else []
    if no_value:
        notes.append(f"{no_value} runs without a value not shown")
    if empty:
        notes.append(f"no value for {'; '.join(empty)}")
    if not_positive:
        notes.append(f"{not_positive} points ≤ 0 not shown on the log axis")
    if notes:
        axes.set_title("; ".join(notes), fontsize="small")
    return StudyPlot(figure=figure, series=series, not_ok=not_ok, not_positive=not_positive,
                     artists=artists, no_value=no_value, empty=empty)


def _label(column: str, study: dict[str, Any] | None = None) -> str:
    """Axis label of a summary column: a metric's name and unit, a swept key's unit.

    A swept key's unit comes from the scenario key it sets (``study.json``); any other
    column is labelled with its name.
    """
    from ..runs.metrics import metric_of

    metric = metric_of(column)
    if metric is not None:
        return metric.axis_label(column)
    axes = [a for a in (study or {}).get("axes") or []
            if isinstance(a, dict) and a.get("label") == column]
    units = {KEY_UNITS.get((re.findall(r"[A-Za-z_]+", str(a.get("key", ""))) or [""])[-1])
             for a in axes}
    if axes and all(a.get("apply") in ("set", "magnitude") for a in axes) and \
            len(units) == 1 and None not in units:  # (a scale axis is a plain factor)
        return f"{column} [{units.pop()}]"
    return column


def default_plot_path(out_dir: str | Path, x: str | None, y: str, kind: str = "line",
                      hue: str | None = None) -> Path:
    """``out_dir/plot-Y-vs-X.png``, the column names made file-name safe.

    A distribution's (``kind`` box or violin) is ``plot-Y-KIND[-by-HUE][-per-X].png``.
    """
    def safe(text: str) -> str:
        return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_")

    if kind != "line":
        by = f"-by-{safe(hue)}" if hue else ""
        per = f"-per-{safe(x)}" if x else ""
        return Path(out_dir) / f"plot-{safe(y)}-{kind}{by}{per}.png"
    return Path(out_dir) / f"plot-{safe(y)}-vs-{safe(str(x))}.png"


def save_figure(figure: Any, path: str | Path) -> Path:
    """Write a figure atomically; the format follows the file suffix.

    Raises:
        BatchError: On an unsupported suffix or an unwritable path.
    """
    path = Path(path)
    formats = figure.canvas.get_supported_filetypes()
    fmt = path.suffix.lstrip(".").lower()
    if fmt not in formats:
        raise BatchError(f"output file {path}: unknown image format '{path.suffix}'; valid: "
                         f"{', '.join('.' + f for f in sorted(formats))}")
    check_writable_target(path, error=BatchError)
    with atomic_path(path, error=BatchError) as tmp:
        figure.savefig(tmp, format=fmt)
    return path


def _finished_rows(out_dir: str | Path, wanted: tuple[tuple[str, str | None], ...],
                   ) -> tuple[list[str], list[dict[str, str]], list[dict[str, str]]]:
    """The summary's columns, rows and finished rows; each ``(option, column)`` must exist.

    Raises:
        BatchError: On a column the summary does not have, or no finished run.
    """
    columns, rows = load_summary(out_dir)
    for option, column in wanted:
        if column is not None and column not in columns:
            raise BatchError(f"{Path(out_dir) / 'summary.csv'}: {option} {column!r} is not a "
                             f"column; columns: {', '.join(columns)}")
    ok = [row for row in rows if row["status"] == "ok"]
    if not ok:
        raise BatchError(f"{out_dir}: no run of the summary finished (all {len(rows)} failed)")
    return columns, rows, ok
