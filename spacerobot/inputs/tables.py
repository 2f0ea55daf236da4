"""Building blocks of the scenario-file schema: field types, tables, registries, errors.

Every table of a scenario file is a pydantic model derived from :class:`TableModel`
(strict: ``true`` is not a number, ``"1"`` is not a number; unknown keys are refused with
the list of valid ones). The trajectory and load-profile types a file can name are
*registered*: one table model plus a builder per type, e.g. ::

    class CircleTable(TableModel):
        center: Vec3
        radius: Positive

    @register_trajectory("circle", CircleTable)
    class Circle(Trajectory):
        def __init__(self, center, radius): ...

The scenario reader (:mod:`spacerobot.inputs.schema`) accepts every registered type, ``to_dict``
writes it back, and batch runs group it, without edits elsewhere. A failed validation
becomes one line, ``FILE: key.path[0].sub: what is wrong (value, valid choices)``
(:func:`format_error`).

This module imports nothing else of spacerobot but its errors, so that the modules that
define the types (:mod:`~spacerobot.motion.trajectories`,
:mod:`~spacerobot.motion.profiles`) can use it.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Union

from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    create_model,
    model_validator,
)
from pydantic_core import PydanticCustomError

from ..errors import ScenarioError

# -- field types --------------------------------------------------------------------------------
#: A finite number (an integer is a number; ``true``, ``"1"``, nan and inf are not).
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: A finite number > 0.
Positive = Annotated[float, Field(allow_inf_nan=False, gt=0)]
#: A finite number ≥ 0.
NonNegative = Annotated[float, Field(allow_inf_nan=False, ge=0)]
#: Finite numbers, any count.
Floats = list[Finite]
#: Exactly 3 / 4 / 6 finite numbers.
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
Vec4 = Annotated[list[Finite], Field(min_length=4, max_length=4)]
Vec6 = Annotated[list[Finite], Field(min_length=6, max_length=6)]


def problem(message: str, key: str | None = None, **context: Any) -> PydanticCustomError:
    """A validation error of a table (at ``key`` of it, when given) with a ready message.

    ``context`` is kept in the error's ``ctx`` (for a reader that adds to the message).
    """
    return PydanticCustomError("problem", "{message}",
                               {"key": key, "message": message, **context})


class TableModel(BaseModel):
    """A table of a scenario file: strict types, no unknown keys.

    Class attributes:
        label: What the table is, for messages (``"a ramp profile"``).
        hints: Per required key, what to give when it is missing.
    """

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, defer_build=True)
    label: ClassVar[str] = ""
    hints: ClassVar[dict[str, str]] = {}

    @model_validator(mode="before")
    @classmethod
    def _keys(cls, data: Any) -> Any:
        if isinstance(data, BaseModel):
            return data
        return cls.check_keys(data)

    @classmethod
    def check_keys(cls, data: Any) -> Any:
        """Unknown and missing keys, with the valid ones (before the values are read).

        Returns the table to validate; a model may override it to accept other forms
        (calling this one). Keys are the fields' aliases when they have one; with
        ``extra = "allow"`` other keys are the model's to check.
        """
        if not isinstance(data, dict):
            raise problem(f"expected a table, got {data!r}")
        fields, required = _keys_of(cls, cls.model_fields)
        kind = f" for {cls.label}" if cls.label else ""
        for key in data:
            if key not in fields and cls.model_config.get("extra") != "allow":
                raise problem(f"unknown key{kind}; valid keys: {', '.join(sorted(fields))}",
                              key=str(key))
        for key in required:
            if key not in data:
                hint = cls.hints.get(key) or (
                    f"{cls.label} needs {', '.join(required)}" if cls.label else "")
                raise problem(f"missing ({hint})" if hint else "missing", key=key)
        return data


_KEYS: dict[type, tuple[Any, dict[str, Any], list[str]]] = {}


def _keys_of(model: type, fields: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """A model's keys (aliases where given) and its required ones but ``type`` (kept)."""
    kept = _KEYS.get(model)
    if kept is None or kept[0] is not fields:  # (a model rebuilt has new fields)
        keys = {f.alias or k: f for k, f in fields.items()}
        kept = _KEYS[model] = (fields, keys, sorted(
            k for k, f in keys.items() if f.is_required() and k != "type"))
    return kept[1], kept[2]


# -- registries ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Kind:
    """A registered table type.

    Attributes:
        name: The ``type = "..."`` of its tables.
        model: Its table model (with ``type: Literal[name]``).
        build: ``(table, context) -> object``.
        cls: The class of the objects it builds (``None`` if not a class).
    """

    name: str
    model: type[TableModel]
    build: Callable[[Any, BuildContext], Any]
    cls: type | None

    def table_of(self, obj: Any) -> dict[str, Any]:
        """The table of an object of this type, from its attributes named as the keys.

        Raises:
            NotImplementedError: If the object lacks one of them.
        """
        out: dict[str, Any] = {"type": self.name}
        for key in self.model.model_fields:
            if key == "type":
                continue
            if not hasattr(obj, key):
                raise NotImplementedError(f"{type(obj).__name__} has no attribute '{key}' for "
                                          f"its '{self.name}' table; give it a to_dict()")
            value = _plain(getattr(obj, key))
            if value is not None:
                out[key] = value
        return out


def _plain(value: Any) -> Any:
    """Numbers, strings, lists and tables of them (numpy arrays and scalars as lists/floats)."""
    if type(value) in (float, int, str, bool) or value is None:
        return value
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, Path):
        return str(value)
    return value


class Registry(dict[str, Kind]):
    """Registered types by name; ``version`` counts the changes (the schema rebuilds then)."""

    def __init__(self, what: str) -> None:
        super().__init__()
        self.what = what
        self.version = 0

    def register(self, name: str, model: type[TableModel],
                 build: Callable[[Any, BuildContext], Any] | None = None,
                 cls: type | None = None) -> Kind:
        """Add (or replace) a type; see :func:`register_trajectory`."""
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_-]*", name):
            raise ValueError(f"{self.what} type name {name!r}: letters, digits, _ and -")
        if not (isinstance(model, type) and issubclass(model, TableModel)):
            raise TypeError(f"{self.what} type '{name}': the model must derive from TableModel")
        if "type" not in model.model_fields:  # the tag: written once, in the registration
            model = create_model(model.__name__, __base__=model, __module__=model.__module__,
                                 type=(Literal[name], ...))  # type: ignore[call-overload]
        if build is None:
            if cls is None:
                raise TypeError(f"{self.what} type '{name}': give a builder or a class")
            target = cls

            def build(table: Any, context: BuildContext) -> Any:
                return target(**{k: getattr(table, k) for k in type(table).model_fields
                                 if k != "type"})
        kind = Kind(name, model, build, cls)
        self[name] = kind
        self.version += 1
        return kind

    def unregister(self, name: str) -> None:
        """Remove a type."""
        del self[name]
        self.version += 1

    def of_class(self, cls: type) -> Kind | None:
        """The type registered for exactly this class."""
        return next((k for k in self.values() if k.cls is cls), None)

    def of_model(self, model: type) -> Kind:
        """The type of a (registered) table model."""
        return next(k for k in self.values() if k.model is model)

    def union(self, expected: str, extra: dict[str, Any] | None = None,
              extra_tag: Callable[[Any], str | None] = lambda v: None) -> Any:
        """The tagged union of the registered models (plus ``extra`` tagged types).

        Tags start with ``@`` (dropped from error locations). ``extra_tag`` tags an
        input that is not a table of a registered type (e.g. a vector).
        """
        members = [Annotated[k.model, Tag("@" + n)] for n, k in self.items()]
        members += [Annotated[t, Tag("@" + n)] for n, t in (extra or {}).items()]

        def tag(value: Any) -> str | None:
            if isinstance(value, BaseModel):
                return "@" + str(getattr(value, "type", ""))
            if isinstance(value, dict):
                kind = value.get("type")
                return "@" + kind if isinstance(kind, str) and kind in self else None
            return extra_tag(value)

        return Annotated[Union[tuple(members)], Discriminator(  # noqa: UP007
            tag, custom_error_type="tagged_type", custom_error_message="{expected}",
            custom_error_context={"what": self.what, "valid": ", ".join(self),
                                  "expected": expected})]


#: Trajectory types of scenario files (``[tasks.trajectory] type = ...``).
TRAJECTORIES = Registry("trajectory")
#: Load profile types (``force = { type = ... }``).
PROFILES = Registry("profile")


def _registrar(registry: Registry) -> Callable[..., Any]:
    def register(name: str, model: type[TableModel],
                 build: Callable[[Any, BuildContext], Any] | None = None,
                 cls: type | None = None) -> Any:
        if build is not None or cls is not None:
            registry.register(name, model, build, cls)
            return None

        def decorate(target: type) -> type:  # @register_...(name, Model) on the class
            registry.register(name, model, None, target)
            return target
        return decorate
    register.__name__ = f"register_{registry.what}"
    register.__doc__ = f"""Register a {registry.what} type of scenario files.

    ``register_{registry.what}(name, Model, build)`` or, on a class,
    ``@register_{registry.what}(name, Model)`` (built as ``Class(**keys but type)``).

    Args:
        name: The ``type`` of its tables.
        model: The table (a :class:`TableModel`; a ``type`` field is added if absent).
        build: ``(table, context: BuildContext) -> object``; may raise
            :class:`ScenarioError` (placed at the table, or at ``context.error(.., key)``).
        cls: The class of what ``build`` returns (``to_dict`` and batch grouping find
            the type by it).
    """
    return register


register_trajectory = _registrar(TRAJECTORIES)
register_profile = _registrar(PROFILES)


@dataclass(frozen=True)
class BuildContext:
    """What a builder knows besides its table.

    Attributes:
        source: The file (for messages; builders' errors get it and ``where`` prefixed).
        where: Key path of the table (``tasks[0].trajectory``).
        base_dir: Folder relative paths are resolved against (``None``: the current one).
    """

    source: str
    where: str
    base_dir: Path | None = None

    def path(self, file: str) -> Path:
        """A file named in the table, resolved (relative to :attr:`base_dir`)."""
        path = Path(file)
        if not path.is_absolute():
            path = (self.base_dir if self.base_dir is not None else Path.cwd()) / path
        return path.resolve()

    def error(self, message: str, key: str | None = None) -> ScenarioError:
        """An error at ``key`` of the table (the caller raises it)."""
        exc = ScenarioError(message)
        exc.key = key  # type: ignore[attr-defined]
        return exc


def build(registry: Registry, table: TableModel, context: BuildContext) -> Any:
    """The object of a validated table; errors as ``SOURCE: where[.key]: message``."""
    kind = registry.of_model(type(table))
    try:
        return kind.build(table, context)
    except ScenarioError as exc:
        key = getattr(exc, "key", None)
        where = join(context.where, key) if key else context.where
        raise ScenarioError(f"{locate(context.source, where)}{exc}") from exc


# -- one-line errors ----------------------------------------------------------------------------
#: What the entries of a list are, for "expected a list of at least N ..." messages.
_ENTRIES = {"tasks": "[[tasks]] tables", "waypoints": "tables { t = ..., position = [...] }"}
#: What a choice is, for "unknown mode 'x'; valid: ..." messages.
_CHOICES = {"momentum": "mode ", "apply": "mode ", "sampler": "sampler "}


#: A bare TOML key, or one with list indices (``waypoints[1]``): never quoted. A key with
#: dots or other characters (a study's ``"loads[0].force"``) is quoted, as in the file.
_KEY_PATH = re.compile(r"[A-Za-z0-9_-]+(\[\d+\])*")


def join(where: str, key: str | int | None) -> str:
    """``loads[0]`` + ``force`` -> ``loads[0].force``; + 2 -> ``loads[0][2]``."""
    if key is None or key == "":
        return where
    if isinstance(key, int):
        return f"{where}[{key}]"
    if key.startswith("["):
        return where + key
    if not _KEY_PATH.fullmatch(key):  # not a bare TOML key (with [i]): quoted, as in a file
        key = f'"{key}"'
    return f"{where}.{key}" if where else key


def locate(source: str, where: str) -> str:
    """The message prefix ``SOURCE: where: `` (either part may be empty)."""
    return "".join(f"{part}: " for part in (source, where) if part)


def _number(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _message(error: dict[str, Any]) -> tuple[str | None, str]:
    """``(key below the location or None, message)`` of one pydantic error."""
    kind, ctx, value = error["type"], error.get("ctx") or {}, error.get("input")
    if kind == "problem":
        return ctx.get("key"), str(ctx["message"])
    if kind == "tagged_type":
        if isinstance(value, dict) and ctx.get("what"):
            if "type" not in value:
                return "type", f"missing; valid: {ctx['valid']}"
            return "type", (f"unknown {ctx['what']} type {value['type']!r}; "
                            f"valid: {ctx['valid']}")
        return None, f"expected {ctx['expected']}, got {value!r}"
    if kind in ("float_type", "float_parsing"):
        return None, f"expected a number, got {value!r}"
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return None, f"expected a whole number, got {value!r}"
    if kind == "finite_number":
        return None, f"non-finite number {value}"
    if kind == "string_type":
        return None, f"expected a string, got {value!r}"
    if kind == "bool_type":
        return None, f"expected true or false, got {value!r}"
    if kind == "list_type":
        return None, f"expected a list, got {value!r}"
    if kind in ("dict_type", "model_type", "model_attributes_type"):
        return None, f"expected a table, got {value!r}"
    if kind in ("too_short", "too_long"):  # the vectors have exact lengths
        size = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        got = ctx.get("actual_length", len(value) if hasattr(value, "__len__") else value)
        entries = _ENTRIES.get(str(error["loc"][-1] if error["loc"] else ""))
        if entries is None and isinstance(value, list) and all(
                isinstance(x, (int, float)) for x in value):
            return None, f"expected {size} numbers, got {got}"
        least = "at least" if kind == "too_short" else "at most"
        return None, f"expected a list of {least} {size} {entries or 'entries'}, got {got}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op, bound = {"greater_than": (">", "gt"), "greater_than_equal": ("≥", "ge"),
                     "less_than": ("<", "lt"), "less_than_equal": ("≤", "le")}[kind]
        return None, f"must be {op} {_number(ctx[bound])}, got {value!r}"
    if kind == "literal_error":
        valid = re.findall(r"'([^']*)'", str(ctx.get("expected", "")))
        noun = _CHOICES.get(str(error["loc"][-1] if error["loc"] else ""), "")
        return None, f"unknown {noun}{value!r}; valid: {', '.join(valid)}"
    if kind == "missing":
        return None, "missing"
    if kind == "extra_forbidden":
        return None, "unknown key"
    return None, f"{error['msg']} (got {value!r})"


def format_error(exc: ValidationError, source: str, at: str = "") -> str:
    """The first error of a validation as one line: ``SOURCE: at.key.path: message``.

    More errors are counted at the end (``(+2 more errors)``); fixing the first shows the
    next.
    """
    errors = exc.errors(include_url=False)
    first = errors[0]
    where = at
    for part in first["loc"]:
        if isinstance(part, str) and part.startswith("@"):  # a tag of a tagged union
            continue
        where = join(where, part)
    key, message = _message(first)
    where = join(where, key)
    more = f" (+{len(errors) - 1} more error{'s' if len(errors) > 2 else ''})" \
        if len(errors) > 1 else ""
    return f"{locate(source, where or '(top level)')}{message}{more}"


def trajectory_key(trajectory: Any) -> str:
    """What makes two trajectories the same for a batch: a registered type's class and table.

    Any other trajectory (a subclass may sample otherwise, or hold state its table does
    not record) and one without a table (a Python function) is only its very self.
    """
    kind = type(trajectory)
    if TRAJECTORIES.of_class(kind) is None:  # its table may not say all
        return f"{kind.__module__}.{kind.__qualname__} object {id(trajectory)}"
    try:
        table = trajectory.to_dict()
    except NotImplementedError:
        return f"{kind.__qualname__} object {id(trajectory)}"
    return kind.__qualname__ + " " + json.dumps(table, sort_keys=True, allow_nan=True)
