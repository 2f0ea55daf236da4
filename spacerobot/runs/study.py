"""Study files: a base scenario plus sweep axes, expanded into the runs of a batch study.

A study file (TOML, see the README section "Batch studies") names a base scenario and the
values to sweep. Each axis addresses one value of the scenario's table form
(:meth:`Scenario.to_dict`, the layout of a scenario TOML file) by a *key path*:

* ``dt``, ``momentum``, ``robot``, ``planner.max_condition``, ``initial.base_rpy``;
* ``[i]`` or ``.i`` picks list element ``i``: ``loads[0].force``, ``loads.1.force[0]``;
* ``[NAME]`` or ``.NAME`` picks the task whose ``frame`` is NAME (``tasks[arm1_ee]``), or
  the load whose ``name`` is NAME (or, when no load has that name, the only load on frame
  NAME): ``tasks.arm1_ee.trajectory.end``, ``loads[end-effector 2].moment[2]``.

An axis value replaces the addressed value (``apply = "set"``, the default), multiplies it
(``apply = "scale"``: a number or a vector times each value) or sets the length of a vector
keeping its direction (``apply = "magnitude"`` [units of the vector]). The sections:

* ``[set]`` — fixed changes to the base scenario (``dt = 0.01``);
* ``[grid]`` — every combination of its axes (cartesian product);
* ``[zip]`` — axes advanced together (equal lengths): their i-th values form point i;
* ``[random]`` — ``samples`` draws with a ``seed`` and a ``sampler`` (``"random"``,
  ``"latin-hypercube"``) from ``uniform``, ``normal`` or ``choice`` distributions.

The study file's own tables are described once by pydantic models (:class:`StudyTable`,
:class:`PointAxis`, :class:`RandomAxis`, :class:`RandomTable` of
:mod:`spacerobot.inputs.study_schema`, with the field types and one-line errors of
:mod:`spacerobot.inputs.tables`);
:func:`validate_study` checks a parsed file.

The runs are the cartesian product of the grid axes (file order, the last one varying
fastest), the zipped points and the random samples. Every run's scenario is built through
the strict scenario reader and checked against its robot (frames, loads, joint counts)
before any run starts (:mod:`spacerobot.runs.expand`: the values that depend on nothing
else are checked once each, with the same outcome). A run is identified by
:func:`scenario_hash`, the SHA-256 of the canonical JSON of its full scenario table (a URDF
file enters by its content, so the hash is the same on every machine).
"""

from __future__ import annotations

import copy
import gc
import hashlib
import json
import math
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import check_nesting, read_toml
from ..errors import ScenarioError, StudyError, UnknownScenario
from ..inputs.scenario import Scenario, load_scenario, scenario_from_dict
from ..inputs.schema import keys_at
from ..inputs.study_schema import (
    RandomAxis,
    RandomTable,
    StudyTable,
    is_number,
    is_number_list,
    quote_key,
    validate_study,
)

PathKey = tuple[str | int, ...]


@dataclass(frozen=True)
class Axis:
    """One swept value.

    Attributes:
        section: ``"grid"``, ``"zip"`` or ``"random"``.
        key: The key path as written in the study.
        path: The key path resolved against the base scenario table.
        label: Column name of its values in the summary (default: ``key``, with
            ``:scale`` / ``:magnitude`` appended for those modes).
        apply: ``"set"``, ``"scale"`` or ``"magnitude"``.
        values: Its values, one per point of its section (drawn ones for ``random``).
    """

    section: str
    key: str
    path: PathKey
    label: str
    apply: str
    values: tuple[Any, ...]


@dataclass(frozen=True)
class RunSpec:
    """One run of a study: what is sent to a worker.

    Attributes:
        index: Position in the study (0-based).
        hash: :func:`scenario_hash` of ``scenario``.
        values: The swept values by axis label (factors for ``scale``, lengths for
            ``magnitude``).
        scenario: The full scenario table (:meth:`Scenario.to_dict`); the runs of a study
            share the tables it does not change (read it, do not change it in place).
        source: Name used in the run's error messages (the base scenario file).
    """

    index: int
    hash: str
    values: dict[str, Any]
    scenario: dict[str, Any]
    source: str

    def build(self) -> Scenario:
        """The run's :class:`Scenario` (the table through the strict reader)."""
        scenario = scenario_from_dict(self.scenario, source=self.source)
        source = Path(self.source)
        scenario.source = source if source.suffix == ".toml" else None
        return scenario


@dataclass(frozen=True)
class Study:
    """A batch study: its runs and how they were generated.

    Attributes:
        name: Label of the study.
        description: One line of text.
        source: The study file (or the name given to :func:`study_from_dict`).
        base: The base scenario table, after the ``[set]`` changes.
        axes: The swept axes.
        runs: The runs, in study order.
    """

    name: str
    description: str
    source: str
    base: dict[str, Any]
    axes: tuple[Axis, ...]
    runs: tuple[RunSpec, ...]

    @property
    def labels(self) -> list[str]:
        """Axis labels (the swept columns of the summary), in study order."""
        return list(dict.fromkeys(axis.label for axis in self.axes))

    def with_timeout(self, seconds: float) -> Study:
        """The same study with a wall-time limit [s] on every run (the hashes stay)."""
        runs = tuple(RunSpec(r.index, r.hash, r.values,
                             {**r.scenario, "planner": {**r.scenario.get("planner", {}),
                                                        "timeout": float(seconds)}},
                             r.source) for r in self.runs)
        return Study(self.name, self.description, self.source, self.base, self.axes, runs)


# -- hashing ----------------------------------------------------------------------------------
def canonical_json(data: Any) -> str:
    """Canonical JSON: sorted keys, no spaces, shortest float repr, no NaN."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False,
                      allow_nan=False)


def scenario_hash(table: dict[str, Any]) -> str:
    """SHA-256 (hex) of a scenario table's canonical JSON.

    Every file the scenario reads — the ``robot`` URDF, load ``table`` CSV files, the
    ``file`` of function trajectories — enters by the SHA-256 of its content, not its
    path: the hash changes when their data change and not when the study folder moves.
    A wall-time limit (``planner.timeout``) changes no result and does not enter.
    """
    return hashlib.sha256(hash_text(table).encode("utf-8")).hexdigest()


def hash_text(table: dict[str, Any]) -> str:
    """The text :func:`scenario_hash` hashes: the canonical JSON of what enters the hash."""
    planner = table.get("planner")
    if isinstance(planner, dict) and "timeout" in planner:
        table = {**table, "planner": {k: v for k, v in planner.items() if k != "timeout"}}
    return canonical_json(_with_file_contents(table))


def hash_part(value: Any, key: str) -> str:
    """The text :func:`hash_text` writes for ``value``, a table held at ``key`` of its parent.

    (``key``: the name of the table's key, or of the list holding it: ``"tasks"``,
    ``"loads"``, ``"replay"``; the file digests of :func:`scenario_hash` included.)
    """
    return canonical_json(_with_file_contents(value, key))


def _file_digest(value: Any) -> Any:
    path = Path(str(value))
    if path.suffix and path.is_file():
        return "sha256:" + hashlib.sha256(path.read_bytes()).hexdigest()
    return value


def _with_file_contents(data: Any, key: str = "") -> Any:
    """A copy of ``data`` with the paths of the files it reads replaced by their digests."""
    if isinstance(data, dict):
        out = {k: _with_file_contents(v, k) for k, v in data.items()}
        if "robot" in out and key in ("", "replay"):  # the scenario's and replay.robot
            out["robot"] = _file_digest(data["robot"])
        if data.get("type") in ("table", "function") and "file" in data:
            out["file"] = _file_digest(data["file"])
        return out
    if isinstance(data, list):
        return [_with_file_contents(v, key) for v in data]
    return data


# -- key paths --------------------------------------------------------------------------------
_FIRST = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NEXT = re.compile(r"\.([A-Za-z0-9_]+)|\[([^\[\]]+)\]")


def parse_key_path(key: str) -> list[str]:
    """Split a key path (``loads[0].force[2]``) into its segments.

    Raises:
        ValueError: If it does not follow ``name(.name|.index|[index]|[NAME])*``.
    """
    match = _FIRST.match(key)
    if not match:
        raise ValueError("a key path starts with a scenario key (e.g. dt, loads[0].force)")
    parts = [match.group(0)]
    pos = match.end()
    while pos < len(key):
        match = _NEXT.match(key, pos)
        if not match:
            raise ValueError(f"cannot read '{key[pos:]}'; expected .name, .index or [index]")
        parts.append(match.group(1) if match.group(1) is not None else match.group(2).strip())
        pos = match.end()
    return parts


def format_path(path: PathKey) -> str:
    """``("loads", 0, "force")`` -> ``loads[0].force``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def _select(items: list[Any], part: str, where: str) -> int:
    """Index of the list element named by ``part`` (an index, a task frame, a load name)."""
    if re.fullmatch(r"-?[0-9]+", part):
        index = int(part)
        if not 0 <= index < len(items):
            raise ValueError(f"{where} has {len(items)} entries (indices 0-{len(items) - 1}), "
                             f"not {index}")
        return index
    if not all(isinstance(x, dict) for x in items):
        raise ValueError(f"{where} is a list of values: pick an element by index, not '{part}'")
    by_name = [i for i, x in enumerate(items) if x.get("name") == part]
    by_frame = [i for i, x in enumerate(items) if x.get("frame") == part]
    for found in (by_name, by_frame):
        if len(found) == 1:
            return found[0]
        if len(found) > 1:
            raise ValueError(f"'{part}' names {len(found)} entries of {where} "
                             f"({', '.join(map(str, found))}); pick one by index")
    labels = [f"{i}" + "".join(f" {x[k]!r}" for k in ("name", "frame") if x.get(k))
              for i, x in enumerate(items)]
    raise ValueError(f"no entry of {where} has name or frame '{part}'; entries: "
                     f"{'; '.join(labels) or '(none)'}")


def resolve_key_path(table: dict[str, Any], key: str) -> PathKey:
    """Resolve a key path against a scenario table (names of list elements to indices).

    The last segment may name a key the table does not have yet (an optional scenario
    key); the strict scenario reader then checks it.

    Raises:
        ValueError: With a one-line reason.
    """
    parts = parse_key_path(key)
    node: Any = table
    out: list[str | int] = []
    for n, part in enumerate(parts):
        where = format_path(tuple(out)) or "the scenario"
        last = n == len(parts) - 1
        if isinstance(node, dict):
            if part not in node:
                allowed = keys_at(table, tuple(out))
                if last and part in allowed:  # an optional key the table does not hold
                    out.append(part)
                    return tuple(out)
                keys = sorted(set(node) | allowed)
                raise ValueError(f"{where} has no key '{part}'; keys: {', '.join(keys)}")
            out.append(part)
            node = node[part]
        elif isinstance(node, list):
            index = _select(node, part, where)
            out.append(index)
            node = node[index]
        else:
            raise ValueError(f"{where} is a value ({node!r}), it has no '{part}'")
    return tuple(out)


def get_path(table: Any, path: PathKey) -> Any:
    """The value at a resolved path (``KeyError`` if its last key is absent)."""
    node = table
    for part in path:
        node = node[part]
    return node


def set_path(table: Any, path: PathKey, value: Any) -> None:
    """Set the value at a resolved path (in place)."""
    node = table
    for part in path[:-1]:
        node = node[part]
    node[path[-1]] = value


# -- the study file ---------------------------------------------------------------------------
@dataclass
class _Distribution:
    kind: str
    args: tuple[Any, ...]
    size: int  # number of uniform variates it takes (vector length; 1 for choice)

    @classmethod
    def of(cls, axis: RandomAxis) -> _Distribution:
        """The distribution of a ``[random]`` axis."""
        if axis.choice is not None:
            return cls("choice", (list(axis.choice),), 1)
        kind = "uniform" if axis.uniform is not None else "normal"
        a, b = getattr(axis, kind)
        return cls(kind, (a, b), max(np.asarray(a).size, 1))

    def from_units(self, u: np.ndarray) -> list[Any]:
        """Map unit variates (samples, size) to values (latin-hypercube sampler).

        Element by element the same operations as on one row at a time (the values do
        not depend on how many are mapped at once).
        """
        from scipy.special import ndtri

        if self.kind == "choice":
            options = self.args[0]
            picks = np.minimum((u[:, 0] * len(options)).astype(int), len(options) - 1)
            return [options[k] for k in picks.tolist()]
        a, b = (np.asarray(x, float) for x in self.args)
        if a.ndim == 0:  # a number, not a vector
            u = u[:, 0]
        out = a + u * (b - a) if self.kind == "uniform" else a + b * ndtri(u)
        return out.tolist()

    def drawer(self, rng: np.random.Generator) -> Any:
        """``draw()`` of one value from ``rng`` (random sampler); arguments converted once."""
        if self.kind == "choice":
            options = self.args[0]
            return lambda: options[int(rng.integers(len(options)))]
        a, b = (np.asarray(x, float) for x in self.args)
        method = rng.uniform if self.kind == "uniform" else rng.normal
        if a.ndim == 0:
            low, high = float(a), float(b)
            return lambda: float(method(low, high))
        # a vector element by element: numpy draws an array of parameters one element
        # after the other with the function of one draw (the same values), at a fifth of
        # the cost of its broadcasting
        pairs = list(zip(a.tolist(), b.tolist()))
        return lambda: [float(method(x, y)) for x, y in pairs]


def study_error(source: str, where: str, message: str) -> StudyError:
    """The study error ``source: where: message``."""
    return StudyError(f"{source}: {where}: {message}")


def _sample(random: RandomTable, dists: list[_Distribution]) -> list[list[Any]]:
    """Draw ``samples`` points; returns one list of values per distribution."""
    samples = random.samples
    rng = np.random.default_rng(random.seed)
    if random.sampler == "random":
        kinds = {d.kind for d in dists}
        if kinds in ({"uniform"}, {"normal"}):
            return _draw_all(rng, dists, samples)
        draws = [d.drawer(rng) for d in dists]
        points = [[draw() for draw in draws] for _ in range(samples)]
        return [[p[i] for p in points] for i in range(len(dists))]
    from scipy.stats import qmc

    dims = sum(d.size for d in dists)
    unit = qmc.LatinHypercube(d=dims, seed=rng).random(samples)
    columns, col = [], 0
    for d in dists:
        columns.append(d.from_units(unit[:, col:col + d.size]))
        col += d.size
    return columns


def _draw_all(rng: np.random.Generator, dists: list[_Distribution],
              samples: int) -> list[list[Any]]:
    """The draws of distributions of one kind (uniform or normal), in one call.

    numpy draws the elements of an array of parameters one after the other, in C order,
    each with the function of a single draw: the rows of ``(samples, total size)`` are
    the values the per-sample loop draws (the same variates, the same arithmetic).
    """
    a, b = (np.concatenate([np.atleast_1d(np.asarray(d.args[k], float)) for d in dists])
            for k in (0, 1))
    method = "uniform" if dists[0].kind == "uniform" else "normal"
    drawn = getattr(rng, method)(a, b, size=(samples, a.size))
    columns, col = [], 0
    for d in dists:
        scalar = np.ndim(d.args[0]) == 0
        columns.append(drawn[:, col].tolist() if scalar else drawn[:, col:col + d.size].tolist())
        col += d.size
    return columns


def apply_value(axis: Axis, table: dict[str, Any], value: Any) -> Any:
    """The value an axis puts at its path for one of its values."""
    if axis.apply == "set":
        return copy.deepcopy(value)
    if not is_number(value):
        raise ValueError(f"apply = '{axis.apply}' needs numbers, got {value!r}")
    try:
        base = get_path(table, axis.path)
    except (KeyError, IndexError):
        raise ValueError(f"apply = '{axis.apply}' needs a value in the base scenario; "
                         f"{format_path(axis.path)} is not set") from None
    if axis.apply == "scale":
        if is_number(base):
            return float(base) * value
        if is_number_list(base):
            return [float(x) * value for x in base]
        raise ValueError(f"apply = 'scale' needs a number or a vector, the base has {base!r}")
    if not is_number_list(base):
        raise ValueError(f"apply = 'magnitude' needs a vector, the base has {base!r}")
    if value < 0:
        raise ValueError(f"a magnitude must be ≥ 0, got {value!r}")
    norm = math.sqrt(sum(float(x) ** 2 for x in base))
    if norm == 0:
        raise ValueError("apply = 'magnitude' needs a direction: the base vector is zero")
    return [float(x) / norm * value for x in base]


def _base_scenario(source: str, base: str | Scenario, base_dir: Path | None) -> Scenario:
    if isinstance(base, Scenario):
        return base
    from ..inputs.scenario import builtin_scenarios

    target: str | Path = base
    if base not in builtin_scenarios() and base_dir is not None and not Path(base).is_absolute():
        target = base_dir / base
    try:
        return load_scenario(target)
    except UnknownScenario as exc:
        raise study_error(source, "base", str(exc)) from exc


@contextmanager
def _no_collection() -> Iterator[None]:
    """No cyclic garbage collection inside (restored after).

    A study's values and run tables make no reference cycles, and with 100 000 runs the
    collections that their growing number sets off cost a third of the expansion.
    """
    collecting = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if collecting:
            gc.enable()


def study_from_dict(data: dict[str, Any], source: str = "study",
                    base_dir: Path | None = None,
                    progress: Callable[[int, int], None] | None = None) -> Study:
    """Build a :class:`Study` from a parsed study table and check every run.

    Args:
        data: The table (see the module docstring); ``base`` may also be a
            :class:`Scenario`.
        source: Name used in error messages (the study file).
        base_dir: Folder that the base scenario and swept robot paths are relative to.
        progress: ``progress(checked, total)`` while the runs are checked [runs] (every
            1000 runs and at the end).

    Raises:
        StudyError: On a bad study (unknown key path, empty sweep, zip lengths, bad
            distribution, unknown sampler) or an invalid run scenario, naming the run.
        ScenarioError: If the base scenario file itself is invalid.
    """
    check_nesting(data, source, StudyError)
    study = validate_study(data, source)
    base_scenario = _base_scenario(source, study.base, base_dir)
    base_source = str(base_scenario.source or base_scenario.name)
    base = base_scenario.to_dict()
    name = study.name if study.name is not None else Path(source).stem

    def resolve(section: str, key: str) -> PathKey:
        try:
            return resolve_key_path(base, key)
        except ValueError as exc:
            raise study_error(source, f"{section}.{quote_key(key)}",
                              f"unknown key path: {exc}") from None

    def apply_set(key: str, value: Any) -> None:
        path = resolve("set", key)
        try:
            current = get_path(base, path)
        except (KeyError, IndexError, TypeError):
            current = None
        if isinstance(value, dict) and isinstance(current, dict):
            # a table (also what unquoted dotted keys give: initial.ik_seed = ...) sets
            # its keys one by one; the other keys of the base's table stay
            for sub, item in value.items():
                apply_set(f"{key}.{sub}", item)
            return
        set_path(base, path, robot_path(path, value, base_dir))

    for key, value in study.changes.items():
        apply_set(key, value)
    try:
        scenario_from_dict(copy.deepcopy(base), source=f"{source}: base after [set]")
    except ScenarioError as exc:
        raise StudyError(str(exc)) from exc

    with _no_collection():
        axes, runs = _axes_and_runs(source, base_dir, study, base, base_source, resolve,
                                    progress)
    return Study(name=name, description=study.description, source=source, base=base,
                 axes=tuple(axes), runs=tuple(runs))


def _axes_and_runs(source: str, base_dir: Path | None, study: StudyTable, base: dict[str, Any],
                   base_source: str, resolve: Callable[[str, str], PathKey],
                   progress: Callable[[int, int], None] | None = None,
                   ) -> tuple[list[Axis], list[RunSpec]]:
    """The swept axes (values drawn) and the checked runs of a study."""
    axes: list[Axis] = []
    groups: list[list[list[Any]]] = []  # per group: per axis of the group: values
    group_axes: list[list[int]] = []
    for section, table in study.sections():
        found: list[tuple[str, PathKey, list[Any] | _Distribution, str, str | None]] = []
        for key, spec in table.items():
            values = _Distribution.of(spec) if isinstance(spec, RandomAxis) else spec.points()
            found.append((key, resolve(section, key), values, spec.apply, spec.column))
        if section == "random":
            dists = [v for _, _, v, _, _ in found if isinstance(v, _Distribution)]
            assert study.random is not None
            columns = _sample(study.random, dists)
        else:
            columns = [v for _, _, v, _, _ in found if isinstance(v, list)]
        start = len(axes)
        for (key, path, _, mode, label), column in zip(found, columns):
            default = key if mode == "set" else f"{key}:{mode}"
            axes.append(Axis(section, key, path, label or default, mode, tuple(column)))
        if section == "grid":
            for i, column in enumerate(columns):
                groups.append([column])
                group_axes.append([start + i])
        else:
            groups.append(columns)
            group_axes.append(list(range(start, len(axes))))
    _check_axes(source, axes)
    from .expand import expand_runs

    return axes, expand_runs(source, base_dir, base, base_source, axes, groups, group_axes,
                             progress)


def robot_path(path: PathKey, value: Any, base_dir: Path | None) -> Any:
    """A relative URDF path given in the study is relative to the study file."""
    if path in (("robot",), ("replay", "robot")) and isinstance(value, str) \
            and base_dir is not None:
        p = Path(value)
        if p.suffix and not p.is_absolute():
            return str((base_dir / p).resolve())
    return value


#: Summary columns of the runner, and prefixes of its metric columns: not axis labels.
RESERVED_LABELS = ("run", "hash", "status", "error_type", "error", "wall_s", "result_file")
RESERVED_PREFIXES = ("ee_err_mm.", "ee_rot_err_rad.", "tau_peak.", "final_base.", "base_residual_")


def _check_axes(source: str, axes: list[Axis]) -> None:
    labels: dict[str, Axis] = {}
    for axis in axes:
        where = f"{axis.section}.{quote_key(axis.key)}"
        if axis.label in RESERVED_LABELS or axis.label.startswith(RESERVED_PREFIXES):
            raise study_error(
                source, where, f"label '{axis.label}' is a summary column of the runner "
                f"(reserved: {', '.join(RESERVED_LABELS)} and the metric columns "
                f"{', '.join(p + '*' for p in RESERVED_PREFIXES)}); choose another")
        first = labels.get(axis.label)
        if first is not None and not (axis.section == first.section == "zip"
                                      and axis.values == first.values):
            raise study_error(
                source, where, f"label '{axis.label}' is used twice; give each axis its own "
                "label = \"...\" (zipped axes with equal values may share one)")
        labels.setdefault(axis.label, axis)
        for other in axes:
            if other is axis:
                continue
            n = min(len(other.path), len(axis.path))
            if other.path[:n] == axis.path[:n] and axes.index(other) < axes.index(axis):
                raise study_error(source, where, f"addresses {format_path(axis.path)}, which "
                                  f"{other.section}.{quote_key(other.key)} sweeps too "
                                  f"({format_path(other.path)}); sweep each value once")


def cached_loader(robots: dict[str, Any], options: Any) -> Callable[[str | Path], Any]:
    """A robot loader with ``options`` that keeps what it loads in ``robots`` (by file)."""
    def load(ref: str | Path) -> Any:
        key = f"{ref}{options!r}"
        if key not in robots:
            robots[key] = options.load(ref)
        return robots[key]
    return load


def copy_along(table: dict[str, Any], paths: list[PathKey]) -> dict[str, Any]:
    """A copy of ``table`` whose tables and lists along ``paths`` are new, the rest shared.

    What a run changes are the values at the swept paths (the reader does not change its
    table): a deep copy per run cost a fifth of a study's expansion.
    """
    root = copy.copy(table)
    made = {id(root)}
    for path in paths:
        node: Any = root
        for part in path[:-1]:
            child = node[part]
            if id(child) not in made:
                child = copy.copy(child)
                node[part] = child
                made.add(id(child))
            node = child
    return root


def show_values(values: dict[str, Any]) -> str:
    """A run's swept values as ``key=value, ...``."""
    return ", ".join(f"{k}={v!r}" for k, v in values.items())


def check_scenario(scenario: Scenario, robot: Any, where: str,
                   load: Callable[[str | Path], Any] | None = None) -> None:
    """Check a scenario against its robot without planning (frames, loads, joint counts).

    ``load`` loads ``replay.robot`` (default: with the scenario's ``robot_options``).

    Raises:
        SpaceRobotError: The first problem found (unknown frame, wrong number of joints...).
    """
    from ..motion.loads import LoadSet
    from ..motion.tasks import resolve_tasks
    from ..planning.planner import Planner

    tasks = resolve_tasks(robot, scenario.tasks, where)
    loads = LoadSet(robot, scenario.loads, source=where)
    Planner(robot, tasks, loads, momentum=scenario.momentum,
            max_condition=scenario.max_condition, max_drift=scenario.max_drift, source=where)
    for key in ("joints", "ik_seed"):
        value = getattr(scenario.initial, key)
        if value is not None and len(value) != robot.nj:
            raise ScenarioError(f"{where}: initial.{key}: expected {robot.nj} numbers (one per "
                                f"joint: {', '.join(robot.joint_names)}), got {len(value)}")
    from ..physics.limits import joint_limits
    from ..physics.plant import replay_plant

    joint_limits(robot, scenario.limits, where)
    if scenario.replay is not None:
        replay_plant(robot, scenario.replay, scenario.loads, scenario.tolerance is not None,
                     where, load or scenario.robot_options.load,
                     [(str(t.frame), f"tasks[{i}]") for i, t in enumerate(tasks)])


def load_study(path: str | Path, progress: Callable[[int, int], None] | None = None) -> Study:
    """Read and check a study TOML file (every run is validated; nothing runs).

    ``progress(checked, total)`` is called while the runs are checked [runs].

    Raises:
        StudyError: If the file is missing, is not TOML, or is not a valid study.
        ScenarioError: If the base scenario file is invalid.
    """
    path = Path(path)
    if not path.is_file():
        raise StudyError(f"{path}: study file not found")
    data = read_toml(path, StudyError)
    return study_from_dict(data, source=str(path), base_dir=path.resolve().parent,
                           progress=progress)
