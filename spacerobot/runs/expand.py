"""The runs of a study: every run's scenario built and checked, fast where values are local.

The *full way* to a run (what every run took before): put the swept values into the base
table, read the table with the strict scenario reader, check it against its robot
(:func:`~spacerobot.runs.study.check_scenario`), write it back with
:meth:`~spacerobot.inputs.scenario.Scenario.to_dict` and hash it — about 4 ms per run.

Most swept values are *local*: whether the run is valid and what its table holds there
depend on the value and the table it sits in only, not on the rest of the scenario:

* ``momentum`` (a mode name);
* ``initial.base_position``, ``initial.base_rpy``, ``initial.momentum`` and their elements
  (validated with the ``[initial]`` table they sit in);
* ``loads[i].force``, ``loads[i].moment``, ``loads[i].point`` given as numbers, and their
  elements, when the scenario has no ``[replay]`` (whose load errors scale them) and the
  load has no profile (whose checks need the duration);
* ``planner.max_condition``, ``planner.max_drift``.

Others are *sub-table* values: a value inside a table that is read, built and checked
alone, with what it needs of the rest of the scenario (its task, the duration, the
tolerance, the robot):

* a trajectory's parameters (``tasks[i].trajectory.KEY...``, not its ``type``): the
  trajectory table validated with its type's model and built with its builder, then what
  the task checks of it (:func:`check_task`) and what the robot checks read of it
  (:func:`check_trajectory`: a reference that does not move is sampled at t = 0);
* a load profile's parameters (``loads[i].force.KEY...``, ``loads[i].moment.KEY...``, not
  its ``type``; no ``[replay]``): the profile validated and built (a table profile must
  cover the duration), the load built again, the scenario's work limits checked again
  (the periods of a sine);
* ``replay.controller.KEY``: the controller table validated, built (its type needs a
  tolerance) and checked against the robot (:func:`check_controller`).

The tests check that the robot checks read nothing else of a trajectory, a profile or a
controller than what these do.

For both, the other axes' values make a *context*: the base with them, taken the full way
once per distinct combination. A run's table is then its context's checked table with each
local value put in after checking it with the table (pydantic model) it sits in and
building the object the reader builds from it (a :class:`Load`, the initial state) — once
per value, not once per run — and each sub-table written back as ``to_dict`` writes it (its
trajectory, its load, ``[replay.controller]``); its hash is the SHA-256 of the context's
hashed text with the values' JSON spliced in: the same text :func:`scenario_hash` hashes
(the file digests of the context kept; a sub-table that names a file or a robot digested
again).

Any doubt takes the full way: a context that fails, a value that fails its check (the
full way then raises the error the reader gives, naming the run), a table that does not
write back as it was read, a sub-table of an unregistered type. The full way decides every
error, so the runs, their order, hashes and errors are those of the full way.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import itertools
import math
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import ConfigDict, TypeAdapter, ValidationError

from ..errors import SpaceRobotError, StudyError
from ..inputs.scenario import (
    Scenario,
    controller_of,
    load_table,
    load_vector,
    load_vector_table,
    scenario_from_dict,
    task_of,
    trajectory_table,
)
from ..inputs.schema import (
    ControllerTable,
    InitialTable,
    LoadTable,
    PlannerTable,
    ScenarioTable,
    TableModel,
    refresh_models,
)
from ..inputs.study_schema import quote_key
from ..inputs.tables import PROFILES, TRAJECTORIES, BuildContext, build
from ..motion.loads import Load
from ..motion.tasks import EndEffectorTask
from ..motion.trajectories import Trajectory
from ..physics.plant import check_controller
from .study import (
    Axis,
    PathKey,
    RunSpec,
    apply_value,
    cached_loader,
    canonical_json,
    check_scenario,
    copy_along,
    get_path,
    hash_part,
    hash_text,
    robot_path,
    scenario_hash,
    set_path,
    show_values,
    study_error,
)

#: ``[initial]`` vectors that are local values.
INITIAL_VECTORS = ("base_position", "base_rpy", "momentum")
#: A load's keys that are local values when given as numbers.
LOAD_VECTORS = ("force", "moment", "point")
#: ``[planner]`` numbers that are local values (always written by ``to_dict``).
PLANNER_NUMBERS = ("max_condition", "max_drift")

Check = Callable[[Any], Any]
#: ``progress(checked, total)`` of a study's expansion [runs].
Progress = Callable[[int, int], None]
#: Runs between two calls of the expansion's ``progress``.
PROGRESS_EVERY = 1000


class _Doubt(Exception):
    """A value the fast way does not vouch for: its run takes the full way."""


def is_local(path: PathKey) -> bool:
    """Whether a swept key path can be local (its kind; the table decides, see module)."""
    shape = tuple("#" if isinstance(p, int) else p for p in path)
    vector = shape[2:] in ((), ("#",))  # the vector, or one of its numbers
    return (shape == ("momentum",)
            or shape in {("planner", key) for key in PLANNER_NUMBERS}
            or (vector and shape[:2] in {("initial", key) for key in INITIAL_VECTORS})
            or (len(shape) in (3, 4) and shape[:2] == ("loads", "#")
                and shape[2] in LOAD_VECTORS and shape[3:] in ((), ("#",))))


def value_check(path: PathKey, table: dict[str, Any]) -> Check | None:
    """The check of a local value at ``path`` of a checked scenario table, or ``None``.

    The check validates the value with the type of its field in the scenario schema (for an
    element, the vector with it) and returns it as the reader writes it back (floats), or
    raises :class:`_Doubt`.
    """
    if not is_local(path):
        return None
    model: type[TableModel]
    if path[0] == "loads":
        model, unit, rel = LoadTable, get_path(table, path[:2]), path[2:]
        if "replay" in table or not all(isinstance(unit.get(k), (list, str))
                                        for k in LOAD_VECTORS):
            return None  # a replay scales the loads; a profile is checked with the duration
    else:
        model = {"momentum": ScenarioTable, "initial": InitialTable,
                 "planner": PlannerTable}[str(path[0])]
        unit, rel = (table, path) if path == ("momentum",) else (table[path[0]], path[1:])
    if not isinstance(unit, dict) or rel[0] not in unit:
        return None
    old = unit[rel[0]]
    if len(rel) == 2 and not (isinstance(old, list) and isinstance(rel[1], int)):
        return None
    adapter = _field_adapter(model, str(rel[0]))
    element = rel[1] if len(rel) == 2 else None
    return lambda value: _check_field(adapter, old, element, value)


def _field_adapter(model: type[TableModel], name: str) -> TypeAdapter:
    """A validator of one field of a table model (its type and constraints, strict)."""
    return _adapter(model, name, TRAJECTORIES.version, PROFILES.version)


@functools.cache
def _adapter(model: type[TableModel], name: str, *versions: int) -> TypeAdapter:
    """:func:`_field_adapter` for the registered types of ``versions``."""
    info = model.model_fields[name]
    kind = Annotated[(info.annotation, *info.metadata)] if info.metadata else info.annotation
    return TypeAdapter(kind, config=ConfigDict(strict=True))


def _check_field(adapter: TypeAdapter, old: Any, element: int | None, value: Any) -> Any:
    """``value`` (or the vector ``old`` with it at ``element``) validated and written back."""
    given = value if element is None else [*old[:element], value, *old[element + 1:]]
    try:
        out = adapter.validate_python(given)
    except ValidationError:
        raise _Doubt from None
    # what the reader writes back: floats (pydantic's are new), a mode or "com" as given
    if type(out) is list:
        for x in out:
            if type(x) is not float:
                raise _Doubt
    elif type(out) not in (float, str):
        raise _Doubt
    return out if element is None else out[element]


def _json(value: Any) -> str:
    """:func:`canonical_json` of a checked value (floats written as ``json`` does)."""
    if type(value) is float:
        return float.__repr__(value)
    if type(value) is list:
        try:
            return "[" + ",".join(map(float.__repr__, value)) + "]"
        except TypeError:  # not all floats
            pass
    return canonical_json(value)


def _table_json(table: dict[str, Any], key: str) -> str:
    """:func:`hash_part` of a table held at ``key``; without the walk when it reads no file.

    The walk changes only the tables that hold a ``file`` or a ``robot``: a table whose
    JSON has no such key is hashed as it is written.
    """
    text = canonical_json(table)
    if '"file":' in text or '"robot":' in text:
        return hash_part(table, key)
    return text


class HashTemplate:
    """The text :func:`scenario_hash` hashes for a table, with slots at given paths.

    Filling the slots with the canonical JSON of values gives the text of the table with
    those values at those paths (JSON is written value by value; the keys' order does not
    depend on the values), so the hash is the same without writing the table again.
    """

    def __init__(self, table: dict[str, Any], paths: list[PathKey]) -> None:
        marks = [f"\x00slot {k} {uuid.uuid4().hex}\x00" for k in range(len(paths))]
        marked = copy_along(table, paths)
        for path, mark in zip(paths, marks):
            set_path(marked, path, mark)
        text = hash_text(marked)
        found = []
        for k, mark in enumerate(marks):
            written = canonical_json(mark)
            if text.count(written) != 1:
                raise ValueError(f"slot {k} appears {text.count(written)} times")
            found.append((text.index(written), k, len(written)))
        found.sort()
        self.pieces: list[str] = []
        self.order: list[int] = []
        pos = 0
        for at, k, size in found:
            self.pieces.append(text[pos:at])
            self.order.append(k)
            pos = at + size
        self.tail = text[pos:]

    def digest(self, texts: list[str]) -> str:
        """SHA-256 (hex) with ``texts[k]`` (canonical JSON) in slot ``k``."""
        parts: list[str] = []
        for piece, k in zip(self.pieces, self.order):
            parts.append(piece)
            parts.append(texts[k])
        parts.append(self.tail)
        return hashlib.sha256("".join(parts).encode("utf-8")).hexdigest()


def unit_of(path: PathKey) -> tuple[PathKey, PathKey] | None:
    """The sub-table a swept key path is read with alone: ``(its slot, the part)``, or ``None``.

    The *part* is the table the path is in (a trajectory, a load's force or moment profile,
    ``replay.controller``); the *slot* is the table of the run the part's object is written
    back to (the trajectory, the load, ``replay.controller``). A trajectory's or a
    profile's ``type`` is not a parameter (its table becomes another kind): ``None``.
    """
    shape = tuple("#" if isinstance(p, int) else p for p in path)
    if len(path) >= 4 and shape[:3] == ("tasks", "#", "trajectory") and path[3] != "type":
        return path[:3], path[:3]
    if len(path) >= 4 and shape[:2] == ("loads", "#") and path[2] in ("force", "moment") \
            and path[3] != "type":
        return path[:2], path[:3]
    if len(path) >= 3 and path[:2] == ("replay", "controller"):
        return path[:2], path[:2]
    return None


class _Unit:
    """A sub-table of a context whose swept parameters are read with it alone (see module).

    ``at(choice)`` reads its parts with the run's values (their table models), builds their
    objects with the reader's builders, checks them with the robot checks that read them and
    returns the slot's table as :meth:`Scenario.to_dict` writes it and its hashed text,
    or raises :class:`_Doubt`.
    """

    def __init__(self, context: _Context, slot: PathKey, parts: dict[PathKey, list[int]],
                 raw: dict[str, Any]) -> None:
        runs = context.runs
        self.runs, self.context, self.slot = runs, context, slot
        self.scenario: Scenario = context.scenario
        self.changed = copy.copy(self.scenario)
        self.written = get_path(context.table, slot)  # the slot's table in the context
        self.where = f"{runs.source}: (context)"
        #: per part: its path, model, raw table (the context's), axes and their paths in it
        self.parts: list[tuple[PathKey, type[TableModel], dict[str, Any], list[int],
                               Callable[[list[Any]], Any]]] = []
        for part, members in parts.items():
            table = get_path(raw, part)
            if not isinstance(table, dict):
                raise _Doubt
            if part[0] == "replay":
                model: type[TableModel] = ControllerTable
            else:
                registry = TRAJECTORIES if part[0] == "tasks" else PROFILES
                kind = registry.get(table.get("type"))  # type: ignore[arg-type]
                if kind is None:
                    raise _Doubt
                model = kind.model
            rel = [runs.axes[a].path[len(part):] for a in members]
            self.parts.append((part, model, table, members, _copier(table, rel)))
        kind_of = slot[0]
        if kind_of == "loads" and (self.scenario.replay is not None or "replay" in raw):
            raise _Doubt  # a replay's load errors scale the planned loads
        if kind_of == "replay" and self.scenario.replay is None:
            raise _Doubt
        self.groups = sorted({runs.of_group[a] for *_, members, _ in self.parts
                              for a in members})
        # the same values again (a grid's other axes): read once
        repeats = math.prod(runs.sizes[g] for g in self.groups) < math.prod(runs.sizes)
        self.cache: dict[tuple[int, ...], tuple[Any, str]] | None = {} if repeats else None

    def at(self, choice: tuple[int, ...]) -> tuple[Any, str]:
        """The slot's table and its hashed text for a run's choice of points."""
        key = tuple(choice[g] for g in self.groups)
        if self.cache is not None and key in self.cache:
            return self.cache[key]
        runs = self.runs
        read: dict[PathKey, Any] = {}
        for part, model, _, members, copy_part in self.parts:
            values = []
            for a in members:
                axis = runs.axes[a]
                value = axis.values[choice[runs.of_group[a]]]
                if axis.apply != "set":
                    value = apply_value(axis, runs.base, value)
                elif type(value) not in (float, int, str, bool):
                    value = copy.deepcopy(value)  # (what apply_value gives)
                values.append(value)
            read[part] = model.model_validate(copy_part(values))
        got = self._build(read)
        if self.cache is not None:
            self.cache[key] = got
        return got

    def _build(self, read: dict[PathKey, Any]) -> tuple[Any, str]:
        """The parts' objects built and checked; the slot's table and its hashed text."""
        scenario, where, slot = self.scenario, self.where, self.slot
        runs = self.runs
        if slot[0] == "tasks":
            (part, table), = read.items()
            i = int(part[1])
            context = BuildContext(where, f"tasks[{i}].trajectory", runs.base_dir)
            trajectory = build(TRAJECTORIES, table, context)
            check_task(scenario.tasks[i], trajectory, where)
            check_trajectory(trajectory)
            written = trajectory_table(trajectory)
            return written, _table_json(written, "trajectory")
        if slot[0] == "loads":
            i = int(slot[1])
            old = scenario.loads[i]
            vectors = {"force": _plain(old.force), "moment": _plain(old.moment)}
            for part, table in read.items():
                vectors[str(part[2])] = load_vector(
                    table, BuildContext(where, f"loads[{i}].{part[2]}", runs.base_dir),
                    scenario.duration)
            load = Load(frame=old.frame, force=vectors["force"], moment=vectors["moment"],
                        point=_plain(old.point), name=old.name, expressed_in=old.expressed_in)
            changed = self.changed  # (a copy of the context's scenario, for the checks)
            changed.loads = [*scenario.loads[:i], load, *scenario.loads[i + 1:]]
            changed.check_limits(where)
            # its table: the context's, with the vectors read again as the load has them
            written = dict(self.written)
            for part in read:
                written[str(part[2])] = load_vector_table(getattr(load, str(part[2])))
            return written, _table_json(written, "loads")
        (_, table), = read.items()
        if scenario.replay is None:  # (a context without one has no controller unit)
            raise _Doubt
        replay = dataclasses.replace(scenario.replay,
                                     controller=controller_of(table, scenario.tolerance, where))
        check_controller(replay.controller, self.context.robot, scenario.tolerance is not None,
                         where)
        written = replay.to_dict(load_table)["controller"]
        return written, _table_json(written, "controller")


def _plain(vector: Any) -> Any:
    """A checked vector as a list (the same numbers; a profile or ``"com"`` as it is)."""
    return vector.tolist() if isinstance(vector, np.ndarray) else vector


def check_task(task: EndEffectorTask, trajectory: Trajectory, where: str) -> None:
    """What building ``task`` with ``trajectory`` instead of its own checks of the trajectory.

    Its class, whether it has an orientation when the task tracks one, and a function
    trajectory's label (``tests/runs/test_study.py`` checks that nothing else of it is
    read); the task is built again when in doubt.

    Raises:
        ScenarioError: What the task and its trajectory say together.
    """
    if isinstance(trajectory, Trajectory) and not hasattr(trajectory, "task_label") \
            and (trajectory.has_orientation or not task.tracks_orientation):
        return
    task_of(task, trajectory, where)


def check_trajectory(trajectory: Trajectory) -> None:
    """What :func:`~spacerobot.runs.study.check_scenario` does with a task's trajectory.

    The planner samples a reference that does not move once, at t = 0
    (``tests/runs/test_study.py`` checks that nothing else of it is read).
    """
    if trajectory.static:
        trajectory.sample(np.zeros(1))


def _copier(table: dict[str, Any], paths: list[PathKey]) -> Callable[[list[Any]], Any]:
    """``copy(values)``: :func:`copy_along` ``paths`` with ``values[k]`` at ``paths[k]``.

    The tables and lists along the paths are found once; a copy only copies them.
    """
    node_of: dict[PathKey, int] = {(): 0}
    steps: list[tuple[int, str | int]] = []  # (parent node, key): a node copied, in order
    for path in paths:
        for n in range(1, len(path)):
            if path[:n] not in node_of:
                node_of[path[:n]] = len(node_of)
                steps.append((node_of[path[:n - 1]], path[n - 1]))
    slots = [(node_of[path[:-1]], path[-1]) for path in paths]

    def copy(values: list[Any]) -> Any:
        nodes = [table.copy()]
        for parent, key in steps:
            child = nodes[parent][key].copy()
            nodes[parent][key] = child
            nodes.append(child)
        for (node, key), value in zip(slots, values):
            nodes[node][key] = value
        return nodes[0]
    return copy


class _Runs:
    """The study's runs, one after the other, the fast way where it can."""

    def __init__(self, source: str, base_dir: Path | None, base: dict[str, Any],
                 base_source: str, axes: list[Axis], groups: list[list[list[Any]]],
                 group_axes: list[list[int]], progress: Progress | None = None) -> None:
        self.source, self.base_dir, self.base, self.base_source = (source, base_dir, base,
                                                                   base_source)
        self.progress = progress
        self.axes, self.group_axes = axes, group_axes
        self.sizes = [len(g[0]) for g in groups]
        self.robots: dict[str, Any] = {}
        self.of_group = {a: g for g, members in enumerate(group_axes) for a in members}
        local = [is_local(axis.path) for axis in axes]
        unit = [None if local[a] else unit_of(axis.path) for a, axis in enumerate(axes)]
        self.slow_groups = [g for g, members in enumerate(group_axes)
                            if not all(local[a] or unit[a] for a in members)]
        fast = [a for a in range(len(axes)) if self.of_group[a] not in self.slow_groups]
        self.local = [a for a in fast if local[a]]
        #: per slot, per part: the axes read with that part (see :class:`_Unit`)
        self.units: dict[PathKey, dict[PathKey, list[int]]] = {}
        for a in fast:
            if not local[a]:
                slot, part = unit[a]  # type: ignore[misc]
                self.units.setdefault(slot, {}).setdefault(part, []).append(a)
        contexts = math.prod(self.sizes[g] for g in self.slow_groups)
        # a context per run is the full way and more: then the full way alone
        self.fast = bool(fast) and 2 * contexts <= math.prod(self.sizes)
        self.contexts: dict[tuple[int, ...], _Context | None] = {}
        if self.fast:
            refresh_models()  # the table models as the registered types make them

    def __iter__(self) -> Any:
        seen: dict[str, RunSpec] = {}
        total = math.prod(self.sizes)
        for index, choice in enumerate(itertools.product(*(range(n) for n in self.sizes))):
            if self.progress is not None and index % PROGRESS_EVERY == 0:
                self.progress(index, total)
            values = {self.axes[a].label: self.axes[a].values[point]
                      for g, point in enumerate(choice) for a in self.group_axes[g]}
            spec = None
            if self.fast:
                key = tuple(choice[g] for g in self.slow_groups)
                if key not in self.contexts:
                    self.contexts[key] = self._context(choice)
                context = self.contexts[key]
                if context is not None:
                    spec = context.run(index, choice, values)
            if spec is None:
                spec = self._full(index, choice, values)
            other = seen.get(spec.hash)
            if other is not None:
                raise study_error(
                    self.source, "(runs)",
                    f"runs {other.index} ({show_values(other.values)}) and {index} "
                    f"({show_values(values)}) are the same scenario; remove the repeated values")
            seen[spec.hash] = spec
            yield spec
        if self.progress is not None:
            self.progress(total, total)

    def _table(self, index: int, choice: tuple[int, ...], which: list[int]) -> dict[str, Any]:
        """The base with the values of the axes ``which`` (in study order) of a run."""
        table = copy_along(self.base, [self.axes[a].path for a in which])
        for a in which:
            axis = self.axes[a]
            value = axis.values[choice[self.of_group[a]]]
            try:
                set_path(table, axis.path,
                         robot_path(axis.path, apply_value(axis, table, value), self.base_dir))
            except ValueError as exc:
                raise study_error(self.source, f"{axis.section}.{quote_key(axis.key)}",
                                  f"value {value!r} (run {index}): {exc}") from None
        return table

    def _checked(self, table: dict[str, Any], where: str) -> dict[str, Any]:
        """A run's table read, checked against its robot and written back (the full way)."""
        return self._read(table, where)[0].to_dict()

    def _read(self, table: dict[str, Any], where: str) -> tuple[Scenario, Any]:
        """A run's table read and checked against its robot: the scenario and its robot."""
        # the scenario reader and check_scenario prefix their errors with ``where``;
        # the robot loader names only its file
        try:
            scenario = scenario_from_dict(table, source=where, base_dir=self.base_dir)
            robot_key = f"{scenario.robot}{scenario.robot_options!r}"
            if robot_key not in self.robots:
                try:
                    self.robots[robot_key] = scenario.robot_options.load(scenario.robot)
                except SpaceRobotError as exc:
                    raise StudyError(f"{where}: {exc}") from exc
            check_scenario(scenario, self.robots[robot_key], where,
                           cached_loader(self.robots, scenario.robot_options))
        except SpaceRobotError as exc:
            raise StudyError(str(exc)) from exc
        return scenario, self.robots[robot_key]

    def _full(self, index: int, choice: tuple[int, ...], values: dict[str, Any]) -> RunSpec:
        table = self._table(index, choice, list(range(len(self.axes))))
        full = self._checked(table, f"{self.source}: run {index} ({show_values(values)})")
        return RunSpec(index, scenario_hash(full), values, full, self.base_source)

    def _context(self, choice: tuple[int, ...]) -> _Context | None:
        """The checked base with the non-local values of a run, or ``None`` if it fails."""
        inside = set(self.local) | {a for parts in self.units.values()
                                    for members in parts.values() for a in members}
        slow = [a for a in range(len(self.axes)) if a not in inside]
        try:
            raw = self._table(-1, choice, slow)
            scenario, robot = self._read(raw, f"{self.source}: (context)")
        except SpaceRobotError:
            return None
        table = scenario.to_dict()
        checks = [value_check(self.axes[a].path, table) for a in self.local]
        if any(check is None for check in checks):
            return None
        try:
            return _Context(self, table, checks, scenario, robot, raw)  # type: ignore[arg-type]
        except _Doubt:
            return None


class _Context:
    """The checked table of a combination of non-local values; its local values' checks."""

    def __init__(self, runs: _Runs, table: dict[str, Any], checks: list[Check],
                 scenario: Scenario, robot: Any, raw: dict[str, Any]) -> None:
        self.runs, self.table, self.checks = runs, table, checks
        self.scenario, self.robot = scenario, robot
        self.units = [_Unit(self, slot, parts, raw) for slot, parts in runs.units.items()]
        self.paths = [runs.axes[a].path for a in runs.local] + [u.slot for u in self.units]
        self.copy = _copier(table, self.paths)
        try:
            self.template: HashTemplate | None = HashTemplate(table, self.paths)
        except ValueError:
            self.template = None
        # per local axis, its checked values (and their JSON) by point, ``None`` in doubt
        self.columns = [[self._value(k, point) for point in range(runs.sizes[runs.of_group[a]])]
                        for k, a in enumerate(runs.local)]
        self.where = [(self.columns[k], runs.of_group[a]) for k, a in enumerate(runs.local)]

    def _value(self, k: int, point: int) -> tuple[Any, str] | None:
        """The checked value of local axis ``k`` at a point and its JSON, or ``None``."""
        axis = self.runs.axes[self.runs.local[k]]
        value = axis.values[point]
        try:  # (the check makes new lists: no copy of a value that is set)
            value = self.checks[k](value if axis.apply == "set" else
                                   apply_value(axis, self.runs.base, value))
        except (_Doubt, ValueError):
            return None
        return value, _json(value)

    def run(self, index: int, choice: tuple[int, ...], values: dict[str, Any]) -> RunSpec | None:
        """The run's spec, or ``None`` when a value is in doubt (then the full way)."""
        checked = []
        for column, group in self.where:
            got = column[choice[group]]
            if got is None:
                return None
            checked.append(got)
        for unit in self.units:
            try:
                checked.append(unit.at(choice))
            except Exception:  # noqa: BLE001  (any doubt: the full way decides)
                return None
        table = self.copy([list(value) if type(value) is list else value
                           for value, _ in checked])
        digest = (self.template.digest([text for _, text in checked])
                  if self.template is not None else scenario_hash(table))
        return RunSpec(index, digest, values, table, self.runs.base_source)


def expand_runs(source: str, base_dir: Path | None, base: dict[str, Any], base_source: str,
                axes: list[Axis], groups: list[list[list[Any]]],
                group_axes: list[list[int]], progress: Progress | None = None) -> list[RunSpec]:
    """Every run of a study, in study order, each checked (see the module docstring).

    Args:
        source: The study file (for messages).
        base_dir: Folder of relative paths of the study.
        base: The base scenario table after ``[set]``.
        base_source: Name in the runs' messages (the base scenario file).
        axes: The swept axes.
        groups: Per group of axes advanced together, per axis, its values.
        group_axes: Per group, the indices of its axes in ``axes``.
        progress: ``progress(checked, total)``, called every :data:`PROGRESS_EVERY` runs
            and at the end [runs].

    Raises:
        StudyError: The first run that fails (its index and values named), or two runs
            that are the same scenario.
    """
    return list(_Runs(source, base_dir, base, base_source, axes, groups, group_axes, progress))
