"""Time profiles of load vectors: constant, ramp, step, pulse, sine, CSV table.

A profile is a callable ``t [s] -> 3-vector`` (a force [N] or a moment [N·m]) that a
:class:`~spacerobot.motion.loads.Load` takes as its ``force`` or ``moment``, and that a scenario
file writes as an inline table (``force = { type = "ramp", ... }``, see the README).
Every profile has :meth:`Profile.to_dict`, which :func:`profile_from_table` reads back.

=========  ===============================================================================
type       value at time ``t``
=========  ===============================================================================
constant   ``value``
ramp       ``start`` until ``t_start``, linear to ``end`` at ``t_end``, then ``end``
step       ``before`` (default 0) for ``t < t_start``, ``value`` from ``t_start`` on
pulse      ``value`` for ``t_start ≤ t < t_end``, 0 otherwise
sine       ``offset + amplitude · sin(2π·frequency·t + phase)``
table      piecewise-linear through the rows ``t, x, y, z`` of a CSV file
=========  ===============================================================================

Step and pulse are discontinuous unless given a rise time ``t_rise`` > 0: the value then
changes as the quintic smoothstep ``σ(u) = 10u³ − 15u⁴ + 6u⁵`` of ``u = (t − t_edge) /
t_rise`` after each edge (C² in time; a pulse keeps its impulse ``value · (t_end −
t_start)``). A true jump costs the fixed-step integrators an error of order ``dt · jump``
(the momentum quadrature, and the replay's cubic interpolation of the torques, which jump
with a load on an arm); see the README for figures.
"""

from __future__ import annotations

import csv
import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from pydantic import ValidationError

from .._validate import NUMBER_TEXT, vector3
from ..errors import ScenarioError
from ..inputs.tables import (
    PROFILES,
    BuildContext,
    Finite,
    NonNegative,
    TableModel,
    Vec3,
    build,
    format_error,
    register_profile,
)

#: The header a load table must have.
TABLE_COLUMNS = ("t", "x", "y", "z")


class Profile(ABC):
    """A 3-vector as a function of time."""

    @abstractmethod
    def __call__(self, t: float) -> np.ndarray:
        """The value at time ``t`` [s]."""

    def to_dict(self) -> dict[str, Any]:
        """The profile as a scenario-file table.

        A registered type (:func:`~spacerobot.inputs.tables.register_profile`), or a subclass
        of one, writes the attributes named as its table's keys; override this when they are
        not so.
        """
        kind = next(filter(None, map(PROFILES.of_class, type(self).__mro__)), None)
        if kind is None:
            raise NotImplementedError(f"{type(self).__name__} is not a registered profile type")
        return kind.table_of(self)

    def breakpoints(self) -> tuple[float, ...]:
        """Times [s] where the profile or one of its derivatives jumps.

        The planner and the replay put a node at each (see :mod:`spacerobot.integrate.stepping`), so
        no integration step straddles an edge.
        """
        return ()

    def values(self, t: Sequence[float] | np.ndarray) -> np.ndarray:
        """Values at the times ``t`` [s], shape (N, 3)."""
        return np.array([self(float(tk)) for tk in np.atleast_1d(t)]).reshape(-1, 3)


def _time(value: float, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
            or not math.isfinite(value):
        raise ScenarioError(f"{what}: expected a finite number [s], got {value!r}")
    return float(value)


class Constant(Profile):
    """A constant vector.

    Args:
        value: The vector.
    """

    def __init__(self, value: Sequence[float]) -> None:
        self.value = vector3(value, "constant profile value")

    def __call__(self, t: float) -> np.ndarray:
        """``value``."""
        return self.value


class ConstantTable(TableModel):
    """``{ type = "constant", value }``."""

    label: ClassVar[str] = "a constant profile"
    value: Vec3


register_profile("constant", ConstantTable, cls=Constant)


class Ramp(Profile):
    """Linear change from ``start`` (at ``t_start``) to ``end`` (at ``t_end``), constant outside.

    Args:
        start: Value up to ``t_start``.
        end: Value from ``t_end`` on.
        t_start: Start of the ramp [s].
        t_end: End of the ramp [s] (> ``t_start``).
    """

    def __init__(self, start: Sequence[float], end: Sequence[float], t_start: float,
                 t_end: float) -> None:
        self.start = vector3(start, "ramp start")
        self.end = vector3(end, "ramp end")
        self.t_start = _time(t_start, "ramp t_start")
        self.t_end = _time(t_end, "ramp t_end")
        if not self.t_end > self.t_start:
            raise ScenarioError(f"ramp: t_end = {t_end} s must be after t_start = {t_start} s")

    def __call__(self, t: float) -> np.ndarray:
        """Value at ``t`` [s]."""
        u = min(max((t - self.t_start) / (self.t_end - self.t_start), 0.0), 1.0)
        return self.start + u * (self.end - self.start)

    def breakpoints(self) -> tuple[float, ...]:
        """Start and end of the ramp [s]."""
        return (self.t_start, self.t_end)


class RampTable(TableModel):
    """``{ type = "ramp", start, end, t_start, t_end }``."""

    label: ClassVar[str] = "a ramp profile"
    start: Vec3
    end: Vec3
    t_start: Finite
    t_end: Finite


register_profile("ramp", RampTable, cls=Ramp)


def _edge(t: float, t_edge: float, t_rise: float) -> float:
    """0 before ``t_edge``, 1 from ``t_edge + t_rise`` on, quintic smoothstep between."""
    if t < t_edge:
        return 0.0
    if t_rise <= 0.0 or t >= t_edge + t_rise:
        return 1.0
    u = (t - t_edge) / t_rise
    return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)


def _rise(t_rise: float, what: str) -> float:
    value = _time(t_rise, what)
    if value < 0:
        raise ScenarioError(f"{what}: must be ≥ 0 [s], got {t_rise}")
    return value


class Step(Profile):
    """``before`` until ``t_start``, ``value`` from then on (after ``t_rise``).

    Args:
        value: Value from ``t_start`` on.
        t_start: Time of the step [s].
        before: Value before the step (default zero).
        t_rise: Rise time [s] (quintic smoothstep from ``t_start``); 0 is a true jump.
    """

    def __init__(self, value: Sequence[float], t_start: float,
                 before: Sequence[float] = (0.0, 0.0, 0.0), t_rise: float = 0.0) -> None:
        self.value = vector3(value, "step value")
        self.before = vector3(before, "step before")
        self.t_start = _time(t_start, "step t_start")
        self.t_rise = _rise(t_rise, "step t_rise")

    def __call__(self, t: float) -> np.ndarray:
        """Value at ``t`` [s]."""
        s = _edge(t, self.t_start, self.t_rise)
        return self.before if s == 0.0 else self.value if s == 1.0 else (
            self.before + s * (self.value - self.before))

    def breakpoints(self) -> tuple[float, ...]:
        """The edge and the end of the rise [s]."""
        return (self.t_start, self.t_start + self.t_rise)


class StepTable(TableModel):
    """``{ type = "step", value, t_start, before, t_rise }``."""

    label: ClassVar[str] = "a step profile"
    value: Vec3
    t_start: Finite
    before: Vec3 = [0.0, 0.0, 0.0]
    t_rise: NonNegative = 0.0


register_profile("step", StepTable, cls=Step)


class Pulse(Profile):
    """``value`` in the window ``t_start ≤ t < t_end``, zero outside.

    With a rise time, the value rises over ``[t_start, t_start + t_rise]`` and falls over
    ``[t_end, t_end + t_rise]`` (same impulse as the sharp pulse).

    Args:
        value: Value inside the window.
        t_start: Start of the window [s].
        t_end: End of the window [s] (≥ ``t_start + t_rise``, > ``t_start``).
        t_rise: Rise (and fall) time [s]; 0 gives true jumps.
    """

    def __init__(self, value: Sequence[float], t_start: float, t_end: float,
                 t_rise: float = 0.0) -> None:
        self.value = vector3(value, "pulse value")
        self.t_start = _time(t_start, "pulse t_start")
        self.t_end = _time(t_end, "pulse t_end")
        self.t_rise = _rise(t_rise, "pulse t_rise")
        if not (self.t_end > self.t_start and self.t_end >= self.t_start + self.t_rise):
            raise ScenarioError(f"pulse: t_end = {t_end} s must be after t_start + t_rise = "
                                f"{self.t_start + self.t_rise:g} s")
        self._zero = np.zeros(3)

    def __call__(self, t: float) -> np.ndarray:
        """Value at ``t`` [s]."""
        s = _edge(t, self.t_start, self.t_rise) - _edge(t, self.t_end, self.t_rise)
        return self._zero if s == 0.0 else self.value if s == 1.0 else s * self.value

    def breakpoints(self) -> tuple[float, ...]:
        """Both edges and the ends of their rises [s]."""
        return (self.t_start, self.t_start + self.t_rise, self.t_end, self.t_end + self.t_rise)


class PulseTable(TableModel):
    """``{ type = "pulse", value, t_start, t_end, t_rise }``."""

    label: ClassVar[str] = "a pulse profile"
    value: Vec3
    t_start: Finite
    t_end: Finite
    t_rise: NonNegative = 0.0


register_profile("pulse", PulseTable, cls=Pulse)


class Sine(Profile):
    """``offset + amplitude · sin(2π · frequency · t + phase)``, per component.

    Args:
        amplitude: Amplitude per component.
        frequency: Frequency [Hz] (≥ 0).
        phase: Phase [rad].
        offset: Mean value (default zero).
    """

    def __init__(self, amplitude: Sequence[float], frequency: float, phase: float = 0.0,
                 offset: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        self.amplitude = vector3(amplitude, "sine amplitude")
        self.offset = vector3(offset, "sine offset")
        self.frequency = _time(frequency, "sine frequency")
        if self.frequency < 0:
            raise ScenarioError(f"sine frequency: must be ≥ 0 [Hz], got {frequency}")
        self.phase = _time(phase, "sine phase")

    def __call__(self, t: float) -> np.ndarray:
        """Value at ``t`` [s]."""
        return self.offset + self.amplitude * math.sin(2.0 * math.pi * self.frequency * t
                                                       + self.phase)


class SineTable(TableModel):
    """``{ type = "sine", amplitude, frequency, phase, offset }``."""

    label: ClassVar[str] = "a sine profile"
    amplitude: Vec3
    frequency: NonNegative
    phase: Finite = 0.0
    offset: Vec3 = [0.0, 0.0, 0.0]


register_profile("sine", SineTable, cls=Sine)


class Table(Profile):
    """Piecewise-linear interpolation through samples ``(t_i, value_i)``.

    Asking for a time outside ``[t_0, t_last]`` is an error (nothing is extrapolated).

    Args:
        times: Strictly increasing times [s] (at least two).
        values: Values (n, 3).
        file: The CSV file the samples come from (for messages and :meth:`to_dict`).
    """

    def __init__(self, times: Sequence[float] | np.ndarray, values: np.ndarray | Sequence,
                 file: str | Path | None = None) -> None:
        self.file = None if file is None else Path(file)
        label = f"table '{self.file}'" if self.file else "table"
        self.times = np.array(times, dtype=float)
        self.values_ = np.array(values, dtype=float)
        if self.times.ndim != 1 or self.times.size < 2:
            raise ScenarioError(f"{label}: needs at least 2 rows")
        if self.values_.shape != (self.times.size, 3):
            raise ScenarioError(f"{label}: expected values of shape ({self.times.size}, 3), "
                                f"got {self.values_.shape}")
        if not (np.all(np.isfinite(self.times)) and np.all(np.isfinite(self.values_))):
            raise ScenarioError(f"{label}: non-finite number")
        if np.any(np.diff(self.times) <= 0):
            i = int(np.flatnonzero(np.diff(self.times) <= 0)[0]) + 1
            raise ScenarioError(f"{label}: time {self.times[i]:g} s (row {i + 1}) is not after "
                                f"{self.times[i - 1]:g} s")
        self._label = label

    @classmethod
    def from_csv(cls, path: str | Path, where: str = "", quote: bool = True) -> Table:
        """Read a CSV file with the header ``t,x,y,z`` and one sample per line.

        Blank lines and lines starting with ``#`` are skipped. A cell is a decimal number
        (``1.5``, ``-2e-3``; not ``1_0`` or ``infinity``, which Python's ``float`` reads).

        Args:
            path: The file.
            where: Prefix of the messages (the scenario file and key).
            quote: Whether messages may quote the file's header and cells; ``False`` for a
                file outside the scenario's folder (messages name the line and column only).

        Raises:
            ScenarioError: On a missing file, a wrong header, a row with the wrong number
                of cells, a cell that is not a finite number, or times that do not
                increase; the message names the file, the line and the column.
        """
        path = Path(path)
        prefix = f"{where}: " if where else ""
        if not path.is_file():
            raise ScenarioError(f"{prefix}load table '{path}' not found")
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            reason = exc.reason if isinstance(exc, UnicodeDecodeError) else (exc.strerror or exc)
            raise ScenarioError(f"{prefix}{path}: cannot read: {reason}") from exc
        rows = [(n, row) for n, row in enumerate(csv.reader(text.splitlines()), start=1)
                if row and "".join(row).strip() and not row[0].lstrip().startswith("#")]
        if not rows:
            raise ScenarioError(f"{prefix}{path}: empty; expected the header "
                                f"{','.join(TABLE_COLUMNS)} and at least 2 rows")
        line, header = rows[0]
        names = tuple(cell.strip() for cell in header)
        hidden = "" if quote else " (outside the scenario's folder: its content is not shown)"
        if names != TABLE_COLUMNS:
            found = f"header {','.join(names)}; expected" if quote else "the header is not"
            raise ScenarioError(f"{prefix}{path}: line {line}: {found} "
                                f"{','.join(TABLE_COLUMNS)}{hidden}")
        data = np.empty((len(rows) - 1, 4))
        for k, (line, row) in enumerate(rows[1:]):
            if len(row) != len(TABLE_COLUMNS):
                raise ScenarioError(f"{prefix}{path}: line {line}: {len(row)} cells; expected "
                                    f"{len(TABLE_COLUMNS)} ({','.join(TABLE_COLUMNS)})")
            for c, (name, cell) in enumerate(zip(TABLE_COLUMNS, row)):
                value = float(cell) if NUMBER_TEXT.match(cell.strip()) else math.nan
                if not math.isfinite(value):
                    shown = f"{cell.strip()!r} is" if quote else "the cell is"
                    raise ScenarioError(f"{prefix}{path}: line {line}, column '{name}': "
                                        f"{shown} not a finite number{hidden}")
                data[k, c] = value
            if k > 0 and not data[k, 0] > data[k - 1, 0]:
                shown = (f"time {data[k, 0]:g} s is not after {data[k - 1, 0]:g} s"
                         if quote else "the time is not after the previous row's")
                raise ScenarioError(f"{prefix}{path}: line {line}, column 't': {shown} "
                                    f"(times must increase){hidden}")
        if len(data) < 2:
            raise ScenarioError(f"{prefix}{path}: needs at least 2 rows after the header")
        return cls(data[:, 0], data[:, 1:], file=path)

    def __call__(self, t: float) -> np.ndarray:
        """Value at ``t`` [s], linear between rows.

        Raises:
            ScenarioError: If ``t`` is outside the table.
        """
        times = self.times
        if not times[0] <= t <= times[-1]:
            raise ScenarioError(f"{self._label} covers t = {times[0]:g} .. {times[-1]:g} s; "
                                f"asked at t = {t:.6g} s")
        i = min(int(np.searchsorted(times, t, side="right")) - 1, times.size - 2)
        u = (t - times[i]) / (times[i + 1] - times[i])
        return self.values_[i] + u * (self.values_[i + 1] - self.values_[i])

    def breakpoints(self) -> tuple[float, ...]:
        """The table's rows [s] (the slope changes at each)."""
        return tuple(self.times.tolist())

    def to_dict(self) -> dict[str, Any]:
        """``{type = "table", file}`` (the samples stay in the file)."""
        if self.file is None:
            raise NotImplementedError("a table built in Python has no file to refer to")
        return {"type": "table", "file": str(self.file)}


class TableTable(TableModel):
    """``{ type = "table", file = "..." }``: a CSV file, relative to the scenario's folder."""

    label: ClassVar[str] = "a table profile"
    file: str


def _table(table: TableTable, context: BuildContext) -> Table:
    path = context.path(table.file)
    folder = (context.base_dir if context.base_dir is not None else Path.cwd()).resolve()
    try:  # a file outside the scenario's folder is named, its content never quoted
        return Table.from_csv(path, quote=path.is_relative_to(folder))
    except ScenarioError as exc:
        raise context.error(str(exc), key="file") from exc


register_profile("table", TableTable, _table, Table)


def profile_from_table(table: dict[str, Any], where: str, base_dir: Path | None = None) -> Profile:
    """A profile from its scenario-file table.

    Args:
        table: ``{type = ..., ...}`` (see the module docstring).
        where: Key path for messages (``"file.toml: loads[0].force"``).
        base_dir: Folder a relative table ``file`` is resolved against (the scenario's
            folder); the current directory when ``None``.

    Raises:
        ScenarioError: On an unknown type, a missing or unknown key, a wrong value.
    """
    from ..inputs.schema import profile_adapter

    try:
        model = profile_adapter().validate_python(table)
    except ValidationError as exc:
        raise ScenarioError(format_error(exc, "", at=where)) from None
    return build(PROFILES, model, BuildContext("", where, base_dir))
