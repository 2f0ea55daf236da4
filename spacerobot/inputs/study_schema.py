"""The study file's own tables, described once: pydantic models of every table and key.

:func:`validate_study` checks a parsed study TOML table against :class:`StudyTable` and
returns the validated model (or raises one-line :class:`StudyError`,
``FILE: key.path: what is wrong``, with the valid keys or choices);
:func:`spacerobot.runs.study.study_from_dict` then resolves the key paths against the base
scenario and expands the runs. Each run's scenario table goes through the scenario schema
(:mod:`spacerobot.inputs.schema`). The field types and the error formatter are those of
:mod:`spacerobot.inputs.tables`.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, ClassVar, Literal, Optional, get_args

import numpy as np
from pydantic import (
    AfterValidator,
    BeforeValidator,
    ConfigDict,
    Field,
    PlainValidator,
    ValidationError,
    model_validator,
)

from ..errors import StudyError
from .scenario import Scenario
from .tables import Finite, TableModel, format_error, problem

#: Largest number of runs a study may expand to.
MAX_RUNS = 100_000
DISTRIBUTIONS = ("uniform", "normal", "choice")


def is_number(x: Any) -> bool:
    """Whether ``x`` is an int or float (not a bool)."""
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def is_number_list(x: Any) -> bool:
    """Whether ``x`` is a non-empty list of numbers."""
    return isinstance(x, list) and len(x) > 0 and all(is_number(v) for v in x)


def _nonblank(value: str) -> str:
    if not value.strip():
        raise problem(f"expected a non-empty string, got {value!r}")
    return value


def _linspace(value: Any) -> Any:
    if not (isinstance(value, list) and len(value) == 3):
        raise problem(f"expected [start, stop, num], got {value!r}")
    return tuple(value)


def _nonempty(value: list[Any]) -> list[Any]:
    if not value:
        raise problem(f"expected a non-empty list of values, got {value!r}")
    return value


def _number_or_vector(name: str, value: Any) -> np.ndarray:
    if not (is_number(value) or is_number_list(value)):
        raise problem(f"{name} must be a number or a list of numbers, got {value!r}")
    array = np.array(value, float)
    if not np.isfinite(array).all():
        raise problem(f"{name}: expected a finite number, got {value!r}")
    return array


def _pair(first: str, second: str, ok: Any, rule: str) -> PlainValidator:
    """``[first, second]``: two numbers or two vectors of one length, ``ok(a, b)`` true."""
    def validate(value: Any) -> list[Any]:
        if not (isinstance(value, list) and len(value) == 2):
            raise problem(f"expected [{first}, {second}], got {value!r}")
        a, b = (_number_or_vector(n, v) for n, v in zip((first, second), value))
        if a.shape != b.shape:
            raise problem(f"{first} and {second} have different lengths ({a.size} and {b.size})")
        with np.errstate(over="ignore", invalid="ignore"):  # (an overflow is a refusal)
            fine = ok(a, b).all()
        if not fine:
            raise problem(f"{rule}, got {value!r}")
        return [a.tolist(), b.tolist()]
    return PlainValidator(validate)


def _base(value: Any) -> Any:
    if isinstance(value, Scenario) or (isinstance(value, str) and value.strip()):
        return value
    raise problem("expected a built-in scenario name or a scenario TOML file")


def _limit(samples: int) -> int:
    if samples > MAX_RUNS:
        raise problem(f"{samples} exceeds the limit of {MAX_RUNS} runs")
    return samples


#: How an axis value acts on the addressed value; the samplers of [random].
Apply = Literal["set", "scale", "magnitude"]
Sampler = Literal["random", "latin-hypercube"]
APPLY_MODES: tuple[str, ...] = get_args(Apply)
SAMPLERS: tuple[str, ...] = get_args(Sampler)
#: ``[start, stop, num]`` of evenly spaced values.
Linspace = Annotated[tuple[Finite, Finite, Annotated[int, Field(ge=1)]], BeforeValidator(_linspace)]
def _spread(centre: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Whether ``centre ± width`` is finite (a draw's arithmetic must not overflow)."""
    return np.isfinite(np.abs(centre) + width)


Uniform = Annotated[Any, _pair("low", "high", lambda a, b: (a < b) & _spread(a, b - a),
                               "low must be < high, and high - low a finite number")]
#: (a normal draw lies within 40 std of its mean: ndtri of a double's open unit interval)
Normal = Annotated[Any, _pair("mean", "std", lambda a, b: (b > 0) & _spread(a, 40.0 * b),
                              "std must be > 0, and mean ± 40 std finite numbers")]
Choice = Annotated[list[Any], AfterValidator(_nonempty)]


class AxisTable(TableModel):
    """What every axis table may hold besides its values (``label`` is ``column`` here)."""

    apply: Apply = "set"
    column: Annotated[str, AfterValidator(_nonblank)] | None = Field(None, alias="label")


class PointAxis(AxisTable):
    """A ``[grid]`` or ``[zip]`` axis: ``[...]``, ``{ values = [...] }`` or ``{ linspace }``."""

    values: list[Any] | None = None
    linspace: Linspace | None = None

    @classmethod
    def check_keys(cls, data: Any) -> Any:
        """A list is its values; distributions and unquoted dotted keys are named."""
        if isinstance(data, list):
            data = {"values": data}
        if not isinstance(data, dict):
            raise problem("expected a list of values or a table "
                          "{ values = [...] } / { linspace = [start, stop, num] }")
        dist = next((k for k in DISTRIBUTIONS if k in data), None)
        if dist is not None:
            raise problem(f"'{dist}' draws random values: put this axis in [random]")
        given = [k for k in ("values", "linspace") if k in data]
        unknown = next((k for k in data if k not in ("values", "linspace", "apply", "label")), None)
        if unknown is not None and not given:  # most likely an unquoted dotted key
            raise problem("unknown key; valid keys: apply, label, linspace, values",
                          key=str(unknown), nested=True)
        data = super().check_keys(data)
        if len(given) != 1:
            raise problem("give exactly one of 'values' or 'linspace'")
        return data

    @model_validator(mode="after")
    def _some(self) -> PointAxis:
        if self.values == [] or self.linspace is None and self.values is None:
            raise problem("empty sweep: no values")
        return self

    def size(self) -> int:
        """Number of values, without making them (``linspace = [a, b, 1e9]``: 1e9)."""
        if self.linspace is not None:
            return int(self.linspace[2])
        return len(self.values or [])

    def points(self) -> list[Any]:
        """The axis values."""
        if self.linspace is not None:
            start, stop, num = self.linspace
            return np.linspace(start, stop, num).tolist()
        return list(self.values or [])


class RandomAxis(AxisTable):
    """A ``[random]`` axis: ``{ uniform = [low, high] }``, ``normal`` or ``choice``.

    ``low``/``high`` and ``mean``/``std`` are numbers or vectors of one length.
    """

    uniform: Optional[Uniform] = None  # noqa: UP045 (an Annotated Any in a union)
    normal: Optional[Normal] = None  # noqa: UP045
    choice: Optional[Choice] = None  # noqa: UP045

    @classmethod
    def check_keys(cls, data: Any) -> Any:
        """Exactly one distribution (named among the valid ones otherwise)."""
        if not isinstance(data, dict):
            raise problem("in [random] give a distribution: { uniform = [low, high] }, "
                          "{ normal = [mean, std] } or { choice = [a, b, ...] }")
        given = [k for k in data if k not in ("apply", "label")]
        if len(given) != 1 or given[0] not in DISTRIBUTIONS:
            bad = next((k for k in given if k not in DISTRIBUTIONS), None)
            what = f"unknown distribution '{bad}'" if bad else "no distribution"
            if not bad and len(given) > 1:
                what = f"more than one distribution ({', '.join(given)})"
            raise problem(f"{what}; valid: {', '.join(DISTRIBUTIONS)} (options: apply, label)")
        return super().check_keys(data)


class RandomTable(TableModel):
    """``[random]``: the draws, and the axes (the other keys)."""

    model_config = ConfigDict(extra="allow")
    hints: ClassVar[dict[str, str]] = {
        "samples": "give the number of draws",
        "seed": "random samples need a seed to be reproducible",
    }
    __pydantic_extra__: dict[str, RandomAxis] = Field(init=False)  # type: ignore[assignment]
    samples: Annotated[int, Field(ge=1), AfterValidator(_limit)]
    seed: Annotated[int, Field(ge=0)]
    sampler: Sampler = "random"

    @property
    def axes(self) -> dict[str, RandomAxis]:
        """The axes by key path, in file order."""
        return dict(self.__pydantic_extra__ or {})

    @model_validator(mode="after")
    def _some(self) -> RandomTable:
        if not self.axes:
            raise problem("empty sweep: no axes")
        return self


Points = dict[str, PointAxis]


class StudyTable(TableModel):
    """A study file (``set`` and ``zip`` are ``changes`` and ``zipped`` here)."""

    hints: ClassVar[dict[str, str]] = {
        "base": "name the base scenario: a built-in name or a scenario TOML file"}
    name: str | None = None
    description: str = ""
    base: Annotated[Any, PlainValidator(_base)]
    changes: dict[str, Any] = Field({}, alias="set")
    grid: Points | None = None
    zipped: Points | None = Field(None, alias="zip")
    random: RandomTable | None = None

    @model_validator(mode="after")
    def _sweeps(self) -> StudyTable:
        for key, table in (("grid", self.grid), ("zip", self.zipped)):
            if table == {}:
                raise problem("empty sweep: no axes", key=key)
        if not (self.grid or self.zipped or self.random):
            raise problem("nothing to sweep: give a [grid], [zip] or [random] table")
        # sizes before any value is made: linspace = [a, b, 1e9] is refused at once
        sizes = [axis.size() for axis in (self.grid or {}).values()]
        if self.zipped:
            lengths = {key: axis.size() for key, axis in self.zipped.items()}
            if len(set(lengths.values())) > 1:
                shown = ", ".join(f"{quote_key(k)}: {n}" for k, n in lengths.items())
                raise problem(f"zipped axes need the same number of values; got {shown}", key="zip")
            sizes.append(next(iter(lengths.values())))
        total = math.prod(sizes + ([self.random.samples] if self.random else []))
        if total > MAX_RUNS:
            raise problem(f"the study expands to {total} runs, more than the limit of {MAX_RUNS}")
        return self

    def sections(self) -> list[tuple[str, dict[str, PointAxis] | dict[str, RandomAxis]]]:
        """``(section, axes by key path)`` of the sweep sections given, in study order."""
        return [(name, axes) for name, axes in (
            ("grid", self.grid), ("zip", self.zipped),
            ("random", self.random.axes if self.random else None)) if axes]


def validate_study(data: Any, source: str = "study") -> StudyTable:
    """The validated study table.

    Raises:
        StudyError: ``SOURCE: key.path: message`` for the first problem (one line).
    """
    try:
        return StudyTable.model_validate(data)
    except ValidationError as exc:
        message = format_error(exc, source)
        first = exc.errors(include_url=False)[0]
        if (first.get("ctx") or {}).get("nested"):
            path = f"{first['loc'][1]}.{first['ctx']['key']}"
            message = re.sub(r"( \(\+\d+ more errors?\))?$", lambda m: (
                f" (to sweep a nested value, quote its key path: \"{path}\" = [...])"
                f"{m.group(1) or ''}"), message, count=1)
        raise StudyError(message) from None


def quote_key(key: str) -> str:
    """A TOML key as written in a key path: bare if it can be, else quoted."""
    return key if re.fullmatch(r"[A-Za-z0-9_]+", key) else f'"{key}"'
