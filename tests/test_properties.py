"""Property-based: generated scenario files, study files and result files never break spacerobot.

Hypothesis draws tables from the JSON schemas of the readers' own pydantic models
(:class:`~spacerobot.inputs.schema.ScenarioTable`,
:class:`~spacerobot.inputs.study_schema.StudyTable`) and from the result-file contract,
mostly valid values with hostile ones mixed in (wrong types, NaN, 1e300, unknown keys,
deep nesting, missing keys, broken TOML text, wrong shapes and dtypes), writes them to files
and calls the command line in this process (``spacerobot.cli.main(argv)``). Every case ends
in one of two ways, within a time limit:

* exit status 0 (a batch: 0 or 1, runs that failed recorded) with a complete result;
* exit status 2 with one ``spacerobot: error:`` line (warnings aside) and no file written;

never a traceback, another status or a hang. The runs are tiny (a 0.1 s manoeuvre in fixed
steps of 0.05 s), so that the three tests make more than 500 cases in well under a minute.
Derandomized: CI draws the same cases every time; a failing case is printed (with the file
it wrote).
"""

from __future__ import annotations

import contextlib
import copy
import json
import shutil
import signal
import threading
from collections.abc import Callable, Iterator
from datetime import timedelta
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from spacerobot._validate import tomllib
from spacerobot.cli import main
from spacerobot.inputs.schema import ScenarioTable, refresh_models
from spacerobot.inputs.study_schema import StudyTable
from spacerobot.runs.results import REQUIRED_KEYS, Result, write_npz

#: Longest one case may take [s] before it counts as a hang (a tiny run takes ~0.15 s).
CASE_LIMIT = 30.0
#: Cases per test: 520 in all.
EXAMPLES = {"scenario": 230, "study": 110, "result": 180}


def _settings(examples: int) -> settings:
    return settings(max_examples=examples, deadline=timedelta(seconds=CASE_LIMIT),
                    derandomize=True, database=None, print_blob=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much,
                                           HealthCheck.function_scoped_fixture])


class CaseTimeout(BaseException):  # noqa: N818  (not an Exception: no handler swallows it)
    """A case ran longer than :data:`CASE_LIMIT`."""


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    """Raise :class:`CaseTimeout` in this thread after ``seconds`` (main thread only)."""
    if threading.current_thread() is not threading.main_thread():  # pragma: no cover
        yield
        return

    def expire(signum: int, frame: object) -> None:
        raise CaseTimeout(f"the case ran longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


# -- the base files ------------------------------------------------------------------------------
#: A valid scenario: 0.1 s in fixed steps of 0.05 s, the start given (no start solve).
BASE: dict[str, Any] = {
    "robot": "paper_dual_arm", "duration": 0.1, "dt": 0.05,
    "initial": {"joints": [1.07147708, -1.31285673, -0.98000988, 1.74168611]},
    "tasks": [
        {"frame": "arm1_ee", "axes": ["x", "y"],
         "trajectory": {"type": "line", "start": [1.3, 0.7, 0.0], "end": [1.3, 0.69, 0.0],
                        "t_accel": 0.05, "t_cruise": 0.0, "t_decel": 0.05}},
        {"frame": "arm2_ee", "trajectory": {"type": "hold", "position": [1.2, -0.4, 0.0]}},
    ],
    "loads": [{"name": "push", "frame": "satellite", "point": "com",
               "force": [0.1, 0.0, 0.0]}],
    "planner": {"fixed_step": True},
}
PUSH_CSV = "t,x,y,z\n0,0.1,0,0\n1,0.2,0,0\n"


def _schema(model: Any) -> tuple[dict[str, Any], dict[str, Any]]:
    refresh_models()
    schema = model.model_json_schema()
    return schema, schema.get("$defs", {})


SCENARIO_SCHEMA, SCENARIO_DEFS = _schema(ScenarioTable)
STUDY_SCHEMA, STUDY_DEFS = _schema(StudyTable)


# -- values from a JSON schema -------------------------------------------------------------------
#: Strings a key of this name may hold: valid ones and near misses.
NAMED_STRINGS = {
    "robot": ["paper_dual_arm", "paper_dual_arm", "tri_arm", "no_such_robot", "", " ",
              "missing.urdf", "push.csv"],
    "frame": ["arm1_ee", "arm2_ee", "satellite", "arm1_link2", "arm1_joint1", "nope", ""],
    "file": ["push.csv", "push.csv", "missing.csv", "../push.csv", "scenario.toml", ""],
    "function": ["sin", "nope", ""],
    "module": ["math", "nope_module"],
    "base": ["satellite", "arm1_link1", "nope"],
    "name": ["push", "run", "", "x" * 200],
    "label": ["f", "dt", "status", "ee_err_mm.x", ""],
    "sampler": ["random", "latin-hypercube", "sobol"],
}
#: Numbers a key of this name may hold (besides the generic ones).
NAMED_NUMBERS = {
    "duration": [0.1, 0.1, 0.05, 0.2, 1e-300, 1e300],
    "dt": [0.05, 0.05, 0.1, 0.025, 0.03, 1e10, 1e300, 1e-300],
    "max_condition": [1e6, 2.0, 1.0, 1e300],
    "samples": [1, 2, 3, 0, -1],
    "seed": [0, 1, -1],
}
#: Hostile scalars: every TOML type, the edges of floats.
EDGE_NUMBERS = [0.0, -0.0, 1.0, -1.0, 1e300, -1e300, 1e-300, float("nan"), float("inf"),
                -float("inf"), 2**63 - 1, -(2**63)]


def chance(draw: Any, n: int) -> bool:
    """True about once in ``n`` draws (a middle value: hypothesis favours the ends)."""
    return draw(st.integers(0, n - 1)) == n // 2


#: Any character but a surrogate: the set of ``st.text()``'s default alphabet
#: (``characters(codec="utf-8")``), the same draws, without hypothesis building that set from
#: the codec by encoding each of the 1.1 million code points (~4 s of CPU in a fresh clone,
#: where no ``.hypothesis/`` folder caches it).
CHARS = st.characters(exclude_categories=("Cs",))


def deep(levels: int) -> Any:
    value: Any = 1.0
    for _ in range(levels):
        value = [value]
    return value


_SCALARS = st.one_of(st.booleans(), st.sampled_from(EDGE_NUMBERS), st.floats(-5, 5),
                    st.integers(-3, 3), st.text(CHARS, max_size=6),
                    st.sampled_from(sorted(NAMED_STRINGS["frame"])))
#: Any TOML value (no schema): scalars of every type, short lists and tables, deep ones.
HOSTILE = st.one_of(
    _SCALARS, _SCALARS,
    st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=4)
                 | st.dictionaries(st.text(CHARS, max_size=4), inner, max_size=3), max_leaves=5),
    st.sampled_from([deep(70), {"a": deep(70)}, [], {}]))


def hostile() -> st.SearchStrategy[Any]:
    """:data:`HOSTILE`."""
    return HOSTILE


def resolve(schema: dict[str, Any], defs: dict[str, Any]) -> dict[str, Any]:
    while "$ref" in schema:
        schema = defs[schema["$ref"].split("/")[-1]]
    return schema


@st.composite
def valid(draw: Any, schema: dict[str, Any], defs: dict[str, Any], name: str = "",
          depth: int = 0) -> Any:
    """A value the schema allows (strings and numbers guided by the key's name)."""
    schema = resolve(schema, defs)
    if "const" in schema:
        return schema["const"]
    if "enum" in schema:
        return draw(st.sampled_from(schema["enum"]))
    for key in ("anyOf", "oneOf"):
        if key in schema:
            options = [s for s in schema[key] if s.get("type") != "null"]
            return draw(valid(draw(st.sampled_from(options)), defs, name, depth))
    kind = schema.get("type")
    if kind == "boolean":
        return draw(st.booleans())
    if kind == "string":
        if name in NAMED_STRINGS:
            return draw(st.sampled_from(NAMED_STRINGS[name]))
        return draw(st.text(CHARS, max_size=8))
    if kind in ("number", "integer"):
        low = schema.get("minimum", schema.get("exclusiveMinimum"))
        if name in NAMED_NUMBERS:
            return draw(st.sampled_from(NAMED_NUMBERS[name]))
        if kind == "integer":
            return draw(st.integers(0 if low is None else int(low), 4))
        return draw(st.floats(0.0 if low is not None else -3.0, 3.0,
                              exclude_min="exclusiveMinimum" in schema))
    if kind == "array":
        if "prefixItems" in schema:
            return [draw(valid(s, defs, name, depth + 1)) for s in schema["prefixItems"]]
        items = schema.get("items", {})
        low, high = schema.get("minItems", 0), schema.get("maxItems", 4)
        size = draw(st.integers(low, max(low, min(high, low + 3))))
        if not items:  # any values (a study axis): numbers
            return draw(st.lists(st.floats(-2, 2), min_size=size, max_size=size))
        return [draw(valid(items, defs, name, depth + 1)) for _ in range(size)]
    if kind == "object" or "properties" in schema:
        props = schema.get("properties", {})
        required = set(schema.get("required", []))
        out: dict[str, Any] = {}
        for key, sub in props.items():
            if key in required or (depth < 3 and draw(st.integers(0, 3)) == 0):
                out[key] = draw(valid(sub, defs, key, depth + 1))
        return out
    return draw(hostile())  # a schema without a type (any value)


@st.composite
def value_for(draw: Any, schema: dict[str, Any], defs: dict[str, Any], name: str) -> Any:
    """Mostly a valid value; one in four hostile."""
    if chance(draw, 4):
        return draw(hostile())
    return draw(valid(schema, defs, name))


# -- edits of a table ----------------------------------------------------------------------------
def _subschema(schema: dict[str, Any], defs: dict[str, Any], table: Any,
               key: str | int) -> dict[str, Any] | None:
    """The schema of ``table[key]`` (a table of this ``schema``), if the schema says."""
    schema = resolve(schema, defs)
    for union in ("anyOf", "oneOf"):
        if union in schema:
            members = [resolve(s, defs) for s in schema[union]]
            tag = table.get("type") if isinstance(table, dict) else None
            for member in members:
                if "properties" in member and (
                        tag is None or member["properties"].get("type", {}).get("const") == tag):
                    return _subschema(member, defs, table, key)
            return None
    if isinstance(key, int):
        return schema.get("items") if isinstance(schema.get("items"), dict) else None
    return schema.get("properties", {}).get(key) or (
        schema.get("additionalProperties") if isinstance(schema.get("additionalProperties"),
                                                         dict) else None)


@st.composite
def edited(draw: Any, base: dict[str, Any], schema: dict[str, Any], defs: dict[str, Any],
           keep: Callable[[tuple[Any, ...]], bool] = lambda path: True,
           edits: int = 3) -> dict[str, Any]:
    """``base`` with up to ``edits`` changes: a value replaced (schema-valid or hostile), a
    key removed, an unknown key added, a list entry added."""
    table = copy.deepcopy(base)
    for _ in range(draw(st.integers(0, edits))):
        node: Any = table
        node_schema: dict[str, Any] | None = schema
        path: tuple[Any, ...] = ()
        key: Any = None
        while True:  # walk down to a random depth
            keys = list(node) if isinstance(node, dict) else list(range(len(node)))
            if not keys:
                break
            key = draw(st.sampled_from(keys))
            child = node[key]
            sub = _subschema(node_schema, defs, node, key) if node_schema else None
            if not isinstance(child, (dict, list)) or not child or draw(st.integers(0, 2)) == 0:
                break
            node, node_schema, path = child, sub, path + (key,)
        action = draw(st.integers(0, 9))  # 4, 5, 6: delete, add unknown, append; else set
        if key is None or not keep(path + (key,)):
            continue
        if isinstance(node, dict) and action == 4:
            node.pop(key, None)
        elif isinstance(node, dict) and action == 5:
            node[draw(st.sampled_from(["nope", "Dt", "tolerances", "frames"]))] = 1.0
        elif isinstance(node, list) and action == 6 and len(node) < 4:
            node.append(copy.deepcopy(node[-1]) if node else draw(hostile()))
        else:
            sub = _subschema(node_schema, defs, node, key) if node_schema else None
            node[key] = draw(value_for(sub, defs, str(key)) if sub else hostile())
    return table


def _keep_fixed_steps(path: tuple[Any, ...]) -> bool:
    """Never turn the fixed steps off (internal steps make a case slower, not different)."""
    return path[:2] != ("planner", "fixed_step") and path != ("planner",)


def _toml(table: dict[str, Any]) -> str:
    return tomli_w.dumps(table)


@st.composite
def toml_text(draw: Any, table: dict[str, Any]) -> str:
    """The table as TOML; one time in eight broken (cut short or a character put in)."""
    text = _toml(table)
    damage = draw(st.integers(0, 15))
    if damage == 7 and text:
        return text[: draw(st.integers(0, len(text) - 1))]
    if damage == 8:
        at = draw(st.integers(0, len(text)))
        return text[:at] + draw(st.sampled_from(["[", "{", '"', "=", "\x00", "\ud7ff", "\n["])) \
            + text[at:]
    return text


# -- checking an outcome -------------------------------------------------------------------------
def files_under(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if not p.is_dir()] if folder.exists() else []


def outcome(argv: list[str], capsys: pytest.CaptureFixture[str],
            in_case: bool = True) -> tuple[int, str]:
    """Exit status and stderr of ``spacerobot ARGV`` in this process, within the time limit."""
    capsys.readouterr()
    with time_limit(CASE_LIMIT):
        status = main(argv)
    err = capsys.readouterr().err
    if in_case:
        note(f"exit status {status}; stderr:\n{err}")
    return status, err


def check_error(status: int, err: str, out: Path) -> None:
    """Exit status 2: one error line (warnings aside), nothing written to ``out``."""
    lines = [line for line in err.splitlines() if not line.startswith("spacerobot: warning: ")]
    assert len(lines) == 1 and lines[0].startswith("spacerobot: error: "), err
    assert files_under(out) == [], files_under(out)


@contextlib.contextmanager
def case_folder(root: Path) -> Iterator[Path]:
    folder = root / "case"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir()
    (folder / "push.csv").write_text(PUSH_CSV, encoding="utf-8")
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


# -- the properties ------------------------------------------------------------------------------
def test_generated_scenarios_run_or_fail_with_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cases = []

    @_settings(EXAMPLES["scenario"])
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        table = data.draw(edited(BASE, SCENARIO_SCHEMA, SCENARIO_DEFS, _keep_fixed_steps))
        text = data.draw(toml_text(table))
        cases.append(1)
        with case_folder(tmp_path) as folder:
            path = folder / "scenario.toml"
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
            note(f"scenario.toml:\n{text}")
            out = folder / "out"
            status, err = outcome(["run", str(path), "--out", str(out)], capsys)
            if status == 0:
                result = Result.load(out)  # complete: it passes the contract
                assert files_under(out) == [out / "result.npz"]
                assert result.arrays["q"].shape[0] == len(result.arrays["t"])
            else:
                assert status == 2, err
                check_error(status, err, out)

    check()
    assert len(cases) >= EXAMPLES["scenario"]


#: Key paths a generated study sweeps: valid ones of the base scenario and near misses.
STUDY_KEYS = {
    "dt": ("dt",), "duration": ("duration",), "momentum": ("momentum",),
    "initial.base_rpy": ("initial", "base_rpy"), "initial.momentum": ("initial", "momentum"),
    "loads[0].force": ("loads", 0, "force"), "loads[push].force": ("loads", 0, "force"),
    "loads[push].force[0]": None, "tasks[arm1_ee].trajectory.end": ("tasks", 0, "trajectory"),
    "tasks[1].axes": ("tasks", 0, "axes"), "planner.max_condition": ("planner",
                                                                     "max_condition"),
    "robot": ("robot",), "loads[7].force": None, "tasks[nope].offset": None, "nope": None,
    "planner.fixed_step": None,
}


def _scenario_schema_at(path: tuple[Any, ...] | None) -> dict[str, Any] | None:
    schema: dict[str, Any] | None = SCENARIO_SCHEMA
    node: Any = BASE
    for key in path or ():
        if schema is None:
            return None
        schema = _subschema(schema, SCENARIO_DEFS, node, key)
        node = node[key] if isinstance(node, (dict, list)) and (
            isinstance(node, list) or key in node) else {}
    return schema if path else None


@st.composite
def axis_values(draw: Any, key: str, count: int) -> list[Any]:
    schema = _scenario_schema_at(STUDY_KEYS[key])
    if key == "loads[push].force[0]":
        schema = {"type": "number"}
    if key == "tasks[arm1_ee].trajectory.end":
        schema = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
    if key == "planner.fixed_step":
        return draw(st.lists(st.sampled_from([True, 1, "yes", True]), min_size=count,
                             max_size=count))
    element = value_for(schema, SCENARIO_DEFS, key.split(".")[-1]) if schema else hostile()
    return draw(st.lists(element, min_size=count, max_size=count))


@st.composite
def study_table(draw: Any) -> dict[str, Any]:
    """A study of the base scenario: up to 4 runs, from the study schema."""
    table: dict[str, Any] = {"base": "scenario.toml"}
    if chance(draw, 10):
        table = draw(valid(STUDY_SCHEMA, STUDY_DEFS))  # straight from the schema
        table.setdefault("base", draw(st.sampled_from(["scenario.toml", "paper-2", "nope"])))
    sections = draw(st.lists(st.sampled_from(["grid", "set", "random", "zip"]), min_size=1,
                             max_size=3, unique=True))
    keys = sorted(STUDY_KEYS)
    for section in sections:
        axes = draw(st.lists(st.sampled_from(keys), min_size=1, max_size=2, unique=True))
        if section == "set":
            table["set"] = {k: draw(axis_values(k, 1))[0] for k in axes}
        elif section == "random":
            body: dict[str, Any] = {"samples": draw(st.sampled_from([2, 0, "2", -1, 2.5, 1])),
                                    "seed": draw(st.sampled_from([0, -1, 7]))}
            for k in axes:
                body[k] = draw(st.sampled_from([{"choice": draw(axis_values(k, 2))},
                                                {"uniform": [1.0]}, {"triangle": [0, 1]},
                                                {"uniform": draw(axis_values(k, 2))},
                                                {"normal": [0.1, 0.01]},
                                                {"uniform": [0.02, 0.05]}]))
            table["random"] = body
        else:
            size = draw(st.integers(1, 2))
            table[section] = {}
            for k in axes:
                values = draw(axis_values(k, size))
                form = draw(st.integers(0, 4))
                table[section][k] = (values if form < 2 else {"values": values} if form == 2
                                     else {"values": values, "apply": draw(st.sampled_from(
                                         ["scale", "magnitude", "add"]))} if form == 3
                                     else {"linspace": [0.5, 1.0, size], "apply": "scale",
                                           "label": draw(st.sampled_from(["f", "status"]))})
    if chance(draw, 3):  # one edit more, anywhere but the base
        table = draw(edited(table, STUDY_SCHEMA, STUDY_DEFS, lambda path: path != ("base",),
                            edits=1))
    return table


def test_generated_studies_run_or_fail_with_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    cases = []

    @_settings(EXAMPLES["study"])
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        study = data.draw(study_table())
        text = data.draw(toml_text(study))
        cases.append(1)
        with case_folder(tmp_path) as folder:
            (folder / "scenario.toml").write_text(_toml(BASE), encoding="utf-8")
            path = folder / "study.toml"
            path.write_text(text, encoding="utf-8", errors="surrogatepass")
            note(f"study.toml:\n{text}")
            out = folder / "out"
            status, err = outcome(["batch", str(path), "--out", str(out), "--workers", "1"],
                                  capsys)
            if status in (0, 1):  # every run recorded once (1: some failed, as recorded)
                records = [json.loads(line) for line in
                           (out / "runs.jsonl").read_text(encoding="utf-8").splitlines()]
                assert sorted(r["run"] for r in records) == list(range(len(records)))
                assert all(r["status"] in ("ok", "failed") for r in records), records
                assert (status == 1) == any(r["status"] == "failed" for r in records)
                assert (out / "summary.csv").is_file()
            else:
                assert status == 2, err
                check_error(status, err, out)

    check()
    assert len(cases) >= EXAMPLES["study"]


@pytest.fixture(scope="module")
def result_arrays(tmp_path_factory: pytest.TempPathFactory) -> dict[str, np.ndarray]:
    from spacerobot.inputs.scenario import scenario_from_dict
    from spacerobot.runs.pipeline import run

    folder = tmp_path_factory.mktemp("result")
    return dict(np.load(run(scenario_from_dict(copy.deepcopy(BASE))).save(folder)))


#: Other dtypes an array may come in.
DTYPES = [np.float64, np.float32, np.int64, np.bool_, np.complex128, "<U3"]


@st.composite
def edited_array(draw: Any, value: np.ndarray) -> np.ndarray:
    """Another shape, dtype or content of ``value``."""
    change = draw(st.integers(0, 7))
    if value.dtype.kind == "U" and change < 4:
        change = 4
    if change == 0 and value.size:  # a NaN, an inf or a big number somewhere
        out = value.astype(float).copy()
        out.flat[draw(st.integers(0, out.size - 1))] = draw(st.sampled_from(
            [np.nan, np.inf, 1e300, -0.0]))
        return out
    if change == 1 and value.ndim:  # reversed, constant
        return value[::-1].copy() if draw(st.booleans()) else np.repeat(value[:1], len(value),
                                                                        axis=0)
    if change == 2:
        return value.astype(draw(st.sampled_from(DTYPES)))
    if change == 3:
        return value * draw(st.sampled_from([0.0, 2.0, -1.0]))
    if change == 4 and value.ndim:  # a dimension fewer
        return value.reshape(value.shape[0], -1)[:, 0] if value.ndim > 1 else value[0]
    if change == 5:  # a dimension more
        return value[..., None]
    if change == 6 and value.ndim:  # a size one off
        axis = draw(st.integers(0, value.ndim - 1))
        return np.delete(value, 0, axis=axis) if value.shape[axis] else value
    return np.zeros(draw(st.sampled_from([(), (0,), (3,), (3, 2), (3, 2, 2)])))


@st.composite
def edited_meta(draw: Any, text: str) -> np.ndarray:
    meta = json.loads(text)
    edit = draw(edited(meta, {}, {}, edits=2))
    if chance(draw, 6):
        return np.array(draw(st.sampled_from(["{", "[]", "null", "5", '"x"'])))
    try:
        return np.array(json.dumps(edit, allow_nan=True))
    except (TypeError, ValueError):
        return np.array(text)


@st.composite
def result_file(draw: Any, good: dict[str, np.ndarray]) -> dict[str, np.ndarray] | bytes:
    """The arrays of a result file with up to 2 edits, or the bytes of a file that is none."""
    if chance(draw, 15):
        return draw(st.sampled_from([b"", b"PK\x03\x04", b"\x93NUMPY", b"not a zip"]))
    arrays = dict(good)
    for _ in range(draw(st.integers(0, 2))):
        key = draw(st.sampled_from(sorted(arrays) + ["extra"]))
        action = draw(st.integers(0, 9))
        if action == 5 and key in arrays:
            del arrays[key]
        elif key == "meta" and key in arrays:
            arrays[key] = draw(edited_meta(str(arrays[key])))
        elif key in arrays:
            arrays[key] = draw(edited_array(arrays[key]))
        else:
            arrays[key] = np.zeros(3)
    return arrays


def test_generated_result_files_show_or_fail_with_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        result_arrays: dict[str, np.ndarray]) -> None:
    assert set(REQUIRED_KEYS) <= set(result_arrays)
    import meshcat.geometry  # noqa: F401  (it raises the recursion limit: before hypothesis runs)

    cases = []

    @_settings(EXAMPLES["result"])
    @given(data=st.data())
    def check(data: st.DataObject) -> None:
        content = data.draw(result_file(result_arrays))
        cases.append(1)
        with case_folder(tmp_path) as folder:
            path = folder / "result.npz"
            if isinstance(content, bytes):
                path.write_bytes(content)
            else:
                with contextlib.suppress(ValueError):  # an array np.save refuses: no file
                    write_npz(path, **content)
                note({k: (v.dtype, v.shape) for k, v in content.items()})
            if not path.is_file():
                return
            out = folder / "out"
            out.mkdir()
            page = out / "page.html"
            status, err = outcome(["view", str(path), "--html", str(page)], capsys)
            if status == 0:
                assert files_under(out) == [page] and page.stat().st_size > 10_000
            else:
                assert status == 2, err
                check_error(status, err, out)

    check()
    assert len(cases) >= EXAMPLES["result"]


def test_the_generated_base_files_are_valid(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """The cases start from files that run: their errors are the edits'."""
    assert tomllib.loads(_toml(BASE)) == BASE
    with case_folder(tmp_path) as folder:
        path = folder / "scenario.toml"
        path.write_text(_toml(BASE), encoding="utf-8")
        status, err = outcome(["run", str(path), "--out", str(folder / "out")], capsys,
                              in_case=False)
        assert status == 0, err
        Result.load(folder / "out")
