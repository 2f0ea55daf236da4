"""The scenario schema: tables unchanged by the reader; a trajectory type as an extension.

``tests/data/schema/tables.json`` holds ``Scenario.to_dict()`` of every built-in scenario
and of ``rich.toml`` / ``fixed.toml`` (every table type), written by the reader before the
schema (pydantic) replaced it; batch studies resume by the hash of these tables.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.inputs import schema
from spacerobot.inputs.scenario import builtin_scenarios, load_scenario, scenario_from_dict
from spacerobot.inputs.tables import TRAJECTORIES, trajectory_key
from spacerobot.motion.trajectories import Reference
from spacerobot.runs.study import scenario_hash

DATA = Path(__file__).resolve().parents[1] / "data" / "schema"
TABLES = json.loads((DATA / "tables.json").read_text(encoding="utf-8"))
FILES = {**builtin_scenarios(), "rich": DATA / "rich.toml", "fixed": DATA / "fixed.toml"}


@pytest.mark.parametrize("name", sorted(FILES))
def test_scenario_tables_unchanged(name: str) -> None:
    table = load_scenario(FILES[name]).to_dict()
    text = json.dumps(table, sort_keys=True).replace(str(DATA), "<DATA>")
    assert json.loads(text) == TABLES[name]
    if name in builtin_scenarios():
        assert scenario_hash(table) == TABLES[name + ":hash"]


# -- a trajectory type from outside the package -----------------------------------------------
class CircleTable(sr.TableModel):
    """``{ type = "circle", center, radius, period }``: a circle in the x-y plane."""

    center: schema.Vec3
    radius: schema.Positive
    period: schema.Positive


class Circle(sr.Trajectory):
    """Counter-clockwise from ``center + (radius, 0, 0)`` at t = 0, exact derivatives."""

    def __init__(self, center, radius: float, period: float) -> None:
        self.center, self.radius, self.period = np.array(center, float), float(radius), \
            float(period)

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = 2 * np.pi / self.period
        c, s, z = np.cos(w * t), np.sin(w * t), np.zeros_like(t)
        r = self.radius
        pos = self.center + r * np.column_stack([c, s, z])
        vel = r * w * np.column_stack([-s, c, z])
        acc = -r * w * w * np.column_stack([c, s, z])
        zeros = np.zeros_like(pos)
        return Reference(pos, vel, acc, None, zeros, zeros.copy())


@pytest.fixture
def circle_type():
    """``circle`` registered for one test (test_errors.py expects it to be unknown)."""
    sr.register_trajectory("circle", CircleTable, cls=Circle)
    yield
    TRAJECTORIES.unregister("circle")


CIRCLE = (DATA.parent.parent.parent / "spacerobot" / "scenarios" / "paper-1.toml").read_text(
    encoding="utf-8").replace("duration = 5.0 ", "duration = 0.2 ").replace(
    "dt = 0.001 ", "dt = 0.01 ").replace(
    "trajectory = { type = \"line\", start = [1.3, 0.7, 0.0], end = [1.3, 0.2, 0.0], "
    "t_accel = 1.5, t_cruise = 2.0, t_decel = 1.5 }",
    "trajectory = { type = \"circle\", center = [1.25, 0.7, 0.0], radius = 0.05, period = 4 }")


def test_a_registered_trajectory_type_runs_and_round_trips(circle_type, tmp_path: Path) -> None:
    assert 'type = "circle"' in CIRCLE and "duration = 0.2 " in CIRCLE
    path = tmp_path / "circle.toml"
    path.write_text(CIRCLE, encoding="utf-8")
    scenario = load_scenario(path)
    circle = scenario.tasks[0].trajectory
    assert isinstance(circle, Circle) and circle.radius == 0.05
    table = scenario.to_dict()
    assert table["tasks"][0]["trajectory"] == {"type": "circle", "center": [1.25, 0.7, 0.0],
                                               "radius": 0.05, "period": 4.0}
    again = scenario_from_dict(table, source="round-trip")
    assert again.to_dict() == table
    # batch grouping: equal tables are the same trajectory, other ones are not
    assert trajectory_key(circle) == trajectory_key(again.tasks[0].trajectory)
    assert trajectory_key(circle) != trajectory_key(Circle([1.25, 0.7, 0], 0.06, 4.0))
    result = sr.run(path)
    desired = circle.sample(result.t).position[:, :2]
    np.testing.assert_allclose(result.ee_desired[:, 0, :2], desired, atol=1e-12)
    assert np.abs(result.ee_simulated - result.ee_desired)[..., :2].max() < 1e-5


@pytest.mark.parametrize("old, new, message", [
    ("radius = 0.05", "radius = -0.05", "tasks[0].trajectory.radius: must be > 0, got -0.05"),
    ("period = 4", 'period = "4"', "tasks[0].trajectory.period: expected a number, got '4'"),
    ("center = [1.25, 0.7, 0.0]", "center = [1.25, 0.7]",
     "tasks[0].trajectory.center: expected 3 numbers, got 2"),
    ("radius = 0.05", "size = 1",
     "tasks[0].trajectory.size: unknown key; valid keys: center, period, radius, type"),
])
def test_a_registered_type_is_checked_like_the_built_in_ones(circle_type, tmp_path, old, new,
                                                             message) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(CIRCLE.replace(old, new), encoding="utf-8")
    with pytest.raises(sr.ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == f"{path}: {message}"


def test_unknown_types_list_the_registered_ones(circle_type) -> None:
    table = load_scenario("paper-1").to_dict()
    table["tasks"][0]["trajectory"] = {"type": "ellipse"}
    with pytest.raises(sr.ScenarioError, match=r"s\.toml: tasks\[0\]\.trajectory\.type: unknown "
                                               r"trajectory type 'ellipse'; valid: line, hold, "
                                               r"spline, function, circle$"):
        scenario_from_dict(table, source="s.toml")


def test_registered_types_leave_with_their_registration() -> None:
    table = load_scenario("paper-1").to_dict()
    table["tasks"][0]["trajectory"] = {"type": "circle", "center": [0, 0, 0], "radius": 1,
                                       "period": 1}
    with pytest.raises(sr.ScenarioError, match="unknown trajectory type 'circle'"):
        scenario_from_dict(table, source="s.toml")
