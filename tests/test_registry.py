"""The scenario schema: tables unchanged by the reader, and trajectory types as extensions.

``tests/data/schema/tables.json`` holds ``Scenario.to_dict()`` of every built-in scenario
and of ``rich.toml`` / ``fixed.toml`` (every table type), written by the reader before the
schema (pydantic) replaced it; batch studies resume by the hash of these tables.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import spacerobot as sr
from spacerobot.scenario import builtin_scenarios, load_scenario
from spacerobot.study import scenario_hash

DATA = Path(__file__).resolve().parent / "data" / "schema"
TABLES = json.loads((DATA / "tables.json").read_text(encoding="utf-8"))
FILES = {**builtin_scenarios(), "rich": DATA / "rich.toml", "fixed": DATA / "fixed.toml"}


@pytest.mark.parametrize("name", sorted(FILES))
def test_scenario_tables_unchanged(name: str) -> None:
    table = load_scenario(FILES[name]).to_dict()
    text = json.dumps(table, sort_keys=True).replace(str(DATA), "<DATA>")
    assert json.loads(text) == TABLES[name]
    if name in builtin_scenarios():
        assert scenario_hash(table) == TABLES[name + ":hash"]
