"""Study expansion: the fast way (local values checked alone) gives the runs of the full way.

The full way reads, checks and writes back every run's whole scenario (what every run took
before local values were checked alone); with ``is_local`` patched to refuse every path,
every run takes it. Both must give the same runs (index, hash, values, scenario, source,
order) and the same first error.
"""

from __future__ import annotations

import copy
import json
import re
from typing import Any

import numpy as np
import pytest

from spacerobot.errors import StudyError
from spacerobot.inputs.scenario import scenario_from_dict
from spacerobot.inputs.study_schema import validate_study
from spacerobot.runs import batch, expand
from spacerobot.runs.study import _Distribution, _sample, scenario_hash, study_from_dict

V = [[-1.0, -1.0, -1e-9], [1.0, 1.0, 1e-9]]
STUDIES: dict[str, dict[str, Any]] = {
    "grid x random": {
        "base": "paper-2", "set": {"dt": 0.01},
        "grid": {"momentum": ["ignored", "considered"]},
        "random": {"samples": 40, "seed": 1, "loads[end-effector 1].force": {"uniform": V},
                   "initial.momentum": {"normal": [[0] * 6, [0.01] * 6]},
                   "planner.max_condition": {"uniform": [1e5, 1e7]},
                   "initial.base_rpy[2]": {"uniform": [-0.1, 0.1]}}},
    "latin hypercube": {
        "base": "paper-2",
        "random": {"samples": 30, "seed": 3, "sampler": "latin-hypercube",
                   "loads[0].force": {"normal": [[0, 0, 0], [0.1, 0.1, 0.1]]},
                   "loads[1].moment[2]": {"uniform": [-0.5, 0.5]},
                   "momentum": {"choice": ["ignored", "considered"]},
                   "planner.max_drift": {"uniform": [1e-5, 1e-3]}}},
    "non-local grid x local": {  # dt and a task's end point: contexts taken the full way
        "base": "paper-2",
        "grid": {"dt": [0.01, 0.02], "tasks[arm1_ee].trajectory.end[1]": [0.25, 0.3],
                 "loads[0].point": [[0, 0, 0], [0.1, 0, 0], "com"],
                 "initial.base_position": [[0, 0, 0], [1, 2, 3]]},
        "zip": {"loads[end-effector 1].force": {"values": [0.0, 1, 2.5], "apply": "scale",
                                                "label": "s"},
                "loads.1.force": {"values": [0.0, 1, 2.5], "apply": "scale", "label": "s"}},
        "random": {"samples": 2, "seed": 2, "initial.momentum[5]": {"uniform": [-0.01, 0.01]}}},
    "magnitude, integers": {
        "base": "paper-2",
        "grid": {"loads[0].force": {"linspace": [0.1, 2, 4], "apply": "magnitude"},
                 "initial.momentum": [[0, 0, 0, 0, 0, 1], [0, 0, 0, 0, 0, 2 ** 60]],
                 "planner.max_condition": [10, 1e6]}},
    "trajectory parameters": {  # tasks' trajectories read alone: no run the full way
        "base": "paper-2", "set": {"dt": 0.01},
        "grid": {"momentum": ["ignored", "considered"],
                 "tasks[arm2_ee].trajectory.position[1]": [-0.4, -0.35]},
        "random": {"samples": 30, "seed": 4, "tasks[0].trajectory.end[0]": {"uniform": [1.2, 1.4]},
                   "tasks[0].trajectory.t_cruise": {"uniform": [1.5, 2.5]},
                   "initial.base_rpy[2]": {"uniform": [-0.1, 0.1]}}},
    "load profile parameters": {
        "base": "paper-2", "set": {"dt": 0.01, "loads[0].force": {
            "type": "sine", "amplitude": [0.1, 0.0, 0.0], "frequency": 0.5},
            "loads[1].moment": {"type": "ramp", "start": [0, 0, 0], "end": [0, 0, -0.3],
                                "t_start": 0.0, "t_end": 2.0}},
        "grid": {"duration": [5.0, 4.0], "loads[0].force.frequency": [0.5, 1, 2]},
        "zip": {"loads[0].force.amplitude": {"values": [1.0, 2.0], "apply": "scale"},
                "loads[1].moment.t_end": [1.0, 3.5]},
        "random": {"samples": 4, "seed": 5, "loads[0].force.phase": {"uniform": [0, 3]}}},
    "controller of a replay": {
        "base": "paper-2", "set": {"dt": 0.01, "replay": {
            "perturb": {"mass_scale": 1.05},
            "controller": {"type": "joint-pd", "kp": 10.0, "kd": 2.0}}},
        "grid": {"replay.controller.type": ["joint-pd", "computed-torque"],
                 "replay.controller.kd": [1.0, [1.0, 2.0, 3.0, 4.0]]},
        "random": {"samples": 10, "seed": 6, "replay.controller.kp": {"uniform": [1.0, 50.0]}}},
    "replay (loads the full way)": {
        "base": "paper-2", "set": {"dt": 0.01, "replay": {"loads": [{"name": "end-effector 1",
                                                                      "scale": 1.1}]}},
        "grid": {"loads[0].force[1]": [0.0, 0.2], "initial.base_rpy[0]": [0.0, 0.01]}},
}


def _runs(data: dict[str, Any]) -> list[tuple]:
    study = study_from_dict(copy.deepcopy(data), source="study")
    return [(r.index, r.hash, r.values, r.scenario, r.source) for r in study.runs]


@pytest.fixture
def full_way(monkeypatch):
    """Every run the full way (read, check and write back the whole scenario)."""
    def use() -> None:
        monkeypatch.setattr(expand, "is_local", lambda path: False)
        monkeypatch.setattr(expand, "unit_of", lambda path: None)
    return use


@pytest.fixture
def full_runs(monkeypatch) -> list[int]:
    """Indices of the runs that take the full way."""
    taken: list[int] = []
    full = expand._Runs._full

    def counted(self, index, choice, values):
        taken.append(index)
        return full(self, index, choice, values)
    monkeypatch.setattr(expand._Runs, "_full", counted)
    return taken


@pytest.mark.parametrize("name", list(STUDIES))
def test_fast_runs_are_those_of_the_full_way(name, full_way, full_runs):
    fast = _runs(STUDIES[name])
    fast_full = len(full_runs)
    full_way()
    assert _runs(STUDIES[name]) == fast
    assert len(full_runs) - fast_full == len(fast)  # (the second expansion: all full)
    if name.startswith("replay"):
        assert fast_full == len(fast)  # a replay's load errors scale the loads: full way
    else:
        assert fast_full == 0
    for index, digest, _, table, _ in fast[::7]:
        assert digest == scenario_hash(table)
        assert scenario_from_dict(copy.deepcopy(table)).to_dict() == table, index


MIXED = {"base": "paper-2", "set": {"dt": 0.01},
         "grid": {"momentum": ["ignored", "considered"]},
         "random": {"samples": 200, "seed": 51, "loads[0].force": {"uniform": V},
                    "planner.max_drift": {"normal": [1.2e-3, 4.5e-4]}}}


def test_mixed_study_with_a_late_bad_value_fails_as_the_full_way(full_way, full_runs):
    # planner.max_drift is drawn < 0 in a late sample: that run's error, before any run
    with pytest.raises(StudyError) as fast:
        study_from_dict(copy.deepcopy(MIXED), source="mixed.toml")
    assert fast.value.__cause__ is not None
    assert full_runs == [int(str(fast.value).split("run ")[1].split(" ")[0])]
    assert full_runs == [187]  # the first draw < 0: sample 187, the first grid point
    assert "planner.max_drift: " in str(fast.value)
    good = copy.deepcopy(MIXED)
    good["random"]["planner.max_drift"] = {"uniform": [1e-4, 1e-3]}
    runs = _runs(good)
    full_way()
    with pytest.raises(StudyError) as full:
        study_from_dict(copy.deepcopy(MIXED), source="mixed.toml")
    assert str(full.value) == str(fast.value)
    assert _runs(good) == runs
    assert len(runs) == 400 and [r[0] for r in runs] == list(range(400))


@pytest.mark.parametrize("axis,values,expected", [
    ("momentum", ["ignored", "partly"], "run 1 (dt=0.01, momentum='partly'): momentum: unknown "
                                        "mode 'partly'; valid: considered, ignored"),
    ("initial.base_rpy[1]", [0, True], "run 1 (dt=0.01, initial.base_rpy[1]=True): "
                                       "initial.base_rpy[1]: expected a number, got True"),
    ("loads[0].force", [[1, 0, 0], [1, 0]], "loads[0].force: expected 3 numbers, got 2"),
    ("planner.max_condition", [10, 1], "planner.max_condition: must be > 1"),
    ("initial.momentum", [[0] * 6, [0] * 7], "initial.momentum: expected 6 numbers, got 7"),
])
def test_a_value_the_schema_refuses_fails_as_the_full_way(axis, values, expected, full_way):
    data = {"base": "paper-2", "grid": {"dt": [0.01], axis: values}}
    with pytest.raises(StudyError, match=re.escape(expected)) as fast:
        study_from_dict(copy.deepcopy(data))
    full_way()
    with pytest.raises(StudyError) as full:
        study_from_dict(copy.deepcopy(data))
    assert str(full.value) == str(fast.value)


def test_a_failing_context_fails_as_the_full_way(full_way, full_runs):
    data = {"base": "paper-2", "grid": {"dt": [0.01, 7.0]},
            "random": {"samples": 3, "seed": 1, "loads[0].force": {"uniform": V}}}
    with pytest.raises(StudyError, match=r"run 3 \(dt=7.0, loads\[0\].force=") as fast:
        study_from_dict(copy.deepcopy(data))
    assert full_runs == [3]
    full_way()
    with pytest.raises(StudyError) as full:
        study_from_dict(copy.deepcopy(data))
    assert str(full.value) == str(fast.value)


def test_repeated_scenarios_are_found_the_fast_way(full_runs):
    data = {"base": "paper-2", "grid": {"loads[0].force[2]": [0, 0.5, 0.0]}}
    with pytest.raises(StudyError, match=r"runs 0 \(loads\[0\].force\[2\]=0\) and 2 "
                                         r"\(loads\[0\].force\[2\]=0.0\) are the same"):
        study_from_dict(data)
    assert full_runs == []


# -- the samplers: the values of one draw per call (the code before vectorising) ----------------
def _draw_one(d: _Distribution, rng: np.random.Generator) -> Any:
    if d.kind == "choice":
        return d.args[0][int(rng.integers(len(d.args[0])))]
    a, b = (np.asarray(x, float) for x in d.args)
    out = rng.uniform(a, b) if d.kind == "uniform" else rng.normal(a, b)
    return float(out) if np.ndim(out) == 0 else [float(v) for v in np.ravel(out)]


def _from_unit(d: _Distribution, u: np.ndarray) -> Any:
    from scipy.special import ndtri

    if d.kind == "choice":
        options = d.args[0]
        return options[min(int(u[0] * len(options)), len(options) - 1)]
    a, b = (np.asarray(x, float) for x in d.args)
    if a.ndim == 0:
        u = u[0]
    out = a + u * (b - a) if d.kind == "uniform" else a + b * ndtri(u)
    return float(out) if np.ndim(out) == 0 else [float(v) for v in np.ravel(out)]


def _reference(random: Any, dists: list[_Distribution]) -> list[list[Any]]:
    rng = np.random.default_rng(random.seed)
    if random.sampler == "random":
        points = [[_draw_one(d, rng) for d in dists] for _ in range(random.samples)]
    else:
        from scipy.stats import qmc

        unit = qmc.LatinHypercube(d=sum(d.size for d in dists), seed=rng).random(random.samples)
        points = []
        for row in unit:
            point, col = [], 0
            for d in dists:
                point.append(_from_unit(d, row[col:col + d.size]))
                col += d.size
            points.append(point)
    return [[p[i] for p in points] for i in range(len(dists))]


@pytest.mark.parametrize("sampler", ["random", "latin-hypercube"])
@pytest.mark.parametrize("axes", [
    {"a": {"uniform": [[-1, 0, 2], [1, 3, 2.5]]}, "b": {"uniform": [0.5, 7]}},
    {"a": {"normal": [[-1, 0, 2], [1, 3, 2.5]]}, "b": {"normal": [0.5, 7]}},
    {"a": {"uniform": [[-1, 0], [1, 3]]}, "b": {"normal": [0, 1]},
     "c": {"choice": ["x", "y", [1, 2]]}, "d": {"normal": [[1, 2, 3], [0.1, 0.2, 0.3]]}},
])
def test_samples_are_those_drawn_one_at_a_time(sampler, axes):
    study = validate_study({"base": "paper-2", "random": {"samples": 500, "seed": 9,
                                                          "sampler": sampler, **axes}})
    assert study.random is not None
    dists = [_Distribution.of(axis) for axis in study.random.axes.values()]
    assert _sample(study.random, dists) == _reference(study.random, dists)


def test_hash_template_gives_scenario_hash():
    study = study_from_dict(copy.deepcopy(STUDIES["grid x random"]))
    table = study.runs[0].scenario
    paths = [axis.path for axis in study.axes]
    template = expand.HashTemplate(table, paths)
    for run in study.runs[:10]:
        values = [expand.get_path(run.scenario, path) for path in paths]
        assert template.digest([expand._json(v) for v in values]) == run.hash


def test_study_json_holds_the_study_one_run_per_line():
    study = study_from_dict(copy.deepcopy(STUDIES["magnitude, integers"]))
    text = batch._study_text(study)
    assert json.loads(text) == batch._study_json(study)
    lines = text.splitlines()
    start = lines.index(' "runs": [')
    assert [json.loads(line.rstrip(",")) for line in lines[start + 1:start + 1 + len(study.runs)]] \
        == batch._study_json(study)["runs"]
    assert lines[start + 1 + len(study.runs):] == [" ]", "}"]


# -- sub-tables read alone: trajectories, load profiles, the replay's controller ------------------
PROFILE = {"type": "sine", "amplitude": [0.1, 0.0, 0.0], "frequency": 0.5}
CONTROLLER = {"type": "joint-pd", "kp": 10.0, "kd": 2.0, "rate_hz": 100.0}


@pytest.mark.parametrize("changes,axis,spec,run,message", [
    ({}, "tasks[0].trajectory.t_accel", {"normal": [1.0, 0.4]}, 125,
     "tasks[0].trajectory.t_accel: must be ≥ 0, got -0.0428"),
    ({}, "tasks[1].trajectory.position", {"choice": [[1.2, -0.4, 0.0]] * 9 + [[1.2, -0.4]]},
     12, "tasks[1].trajectory.position: expected 3 numbers, got 2"),
    ({"loads[0].force": PROFILE}, "loads[0].force.frequency", {"normal": [20.0, 8.0]}, 28,
     "loads[0].force.frequency: "),
    ({"loads[0].force": PROFILE}, "loads[0].force.frequency", {"uniform": [0, 2520.0]}, 256,
     "loads[0].force.frequency: "),  # (above max_steps' periods: check_limits)
    ({"replay": {"controller": CONTROLLER}}, "replay.controller.kp", {"normal": [20.0, 8.0]},
     43, "replay.controller.kp: "),
    ({"replay": {"controller": CONTROLLER}}, "replay.controller.noise_joints",
     {"choice": [0.0] * 30 + [[0.1, 0.1, 0.1]]}, 43, "replay.controller.noise_joints: "),
])
def test_a_bad_sub_table_value_fails_as_the_full_way(changes, axis, spec, run, message,
                                                      full_way, full_runs):
    data = {"base": "paper-2", "set": {"dt": 0.01, **changes},
            "grid": {"momentum": ["ignored", "considered"]},
            "random": {"samples": 300, "seed": len(axis), axis: spec,
                       "initial.base_rpy[2]": {"uniform": [-0.1, 0.1]}}}
    with pytest.raises(StudyError) as fast:
        study_from_dict(copy.deepcopy(data), source="bad.toml")
    assert f"run {run} (" in str(fast.value) and message in str(fast.value)
    assert full_runs == [run]  # the runs before it the fast way
    full_way()
    with pytest.raises(StudyError) as full:
        study_from_dict(copy.deepcopy(data), source="bad.toml")
    assert str(full.value) == str(fast.value)


class _Reads:
    """Makes an object note the attributes read from it (its class swapped for a subclass)."""

    def __init__(self, obj: Any) -> None:
        self.names: set[str] = set()
        names = self.names

        class Spy(type(obj)):  # type: ignore[misc]
            def __getattribute__(self, name: str) -> Any:
                names.add(name)
                return super().__getattribute__(name)
        object.__setattr__(obj, "__class__", Spy)


@pytest.mark.parametrize("position", [None, [1.2, -0.4, 0.0]])
def test_the_robot_checks_read_of_a_trajectory_what_check_trajectory_reads(position):
    from spacerobot.motion.trajectories import Hold
    from spacerobot.runs.study import check_scenario

    table = copy.deepcopy(STUDIES["trajectory parameters"])
    scenario = study_from_dict(table).runs[0].build()
    robot = scenario.robot_options.load(scenario.robot)
    if position is not None:  # a reference that does not move (the planner samples it)
        scenario.tasks[1].trajectory = Hold(position)
    spies = [_Reads(task.trajectory) for task in scenario.tasks]
    check_scenario(scenario, robot, "s")
    replayed = [_Reads(task.trajectory) for task in scenario.tasks]
    for task in scenario.tasks:
        expand.check_trajectory(task.trajectory)
    for spy, again in zip(spies, replayed):
        assert spy.names <= again.names | {"__class__"}, spy.names - again.names


def test_the_robot_checks_read_nothing_of_a_load_profile_or_the_controller(monkeypatch):
    from spacerobot.physics import plant
    from spacerobot.runs.study import check_scenario

    data = copy.deepcopy(STUDIES["load profile parameters"])
    data["set"]["replay"] = {"controller": CONTROLLER}
    scenario = study_from_dict(data).runs[0].build()
    robot = scenario.robot_options.load(scenario.robot)
    profiles = [_Reads(scenario.loads[0].force), _Reads(scenario.loads[1].moment)]
    assert scenario.replay is not None
    controller = _Reads(scenario.replay.controller)
    checked = []
    monkeypatch.setattr(plant, "check_controller", lambda c, *args: checked.append(c))
    check_scenario(scenario, robot, "s")
    assert checked == [scenario.replay.controller]  # all replay_plant does with it
    assert controller.names <= {"__class__"}
    for spy in profiles:
        assert spy.names <= {"__class__"}, spy.names  # (callable() reads no attribute)


@pytest.mark.parametrize("axes,rotation", [(["x", "y"], None), (["x", "y", "rz"], [0, 0, 1]),
                                           (["x", "y", "rz"], None)])
@pytest.mark.parametrize("function", [False, True])
def test_a_task_reads_of_its_trajectory_what_check_task_reads(axes, rotation, function):
    from spacerobot.errors import ScenarioError
    from spacerobot.motion.tasks import EndEffectorTask
    from spacerobot.motion.trajectories import FunctionTrajectory, Hold

    def trajectory() -> Any:
        if function:
            return FunctionTrajectory(lambda t: [0, 0, 0], orientation=rotation is not None)
        return Hold([1, 0, 0], rotation)
    task = EndEffectorTask("arm1_ee", Hold([1, 0, 0], [0, 0, 1]), axes)  # the context's
    outcomes = []
    for make in (lambda t: EndEffectorTask(task.frame, t, task.axes, task.offset),
                 lambda t: expand.check_task(task, t, "s")):
        spied = trajectory()
        reads = _Reads(spied)
        try:
            make(spied)
            outcomes.append("ok")
        except ScenarioError:
            outcomes.append("refused")
        outcomes.append(reads.names - {"__class__"})
    built, by_task, checked, by_check = outcomes
    assert built == checked
    assert by_task <= by_check, by_task - by_check


def test_progress_is_reported_while_the_runs_are_checked():
    calls: list[tuple[int, int]] = []
    data = {"base": "paper-2", "random": {"samples": 2100, "seed": 3,
                                          "tasks[0].trajectory.end[0]": {"uniform": [1.2, 1.4]}}}
    study = study_from_dict(data, progress=lambda done, total: calls.append((done, total)))
    assert len(study.runs) == 2100
    assert calls == [(0, 2100), (1000, 2100), (2000, 2100), (2100, 2100)]


def test_the_batch_command_shows_a_bar_on_a_terminal(tmp_path, monkeypatch, capsys):
    import io

    from spacerobot.cli import main

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True
    study = tmp_path / "s.toml"
    study.write_text('base = "paper-2"\n[grid]\n"tasks[0].trajectory.end[0]" = [1.2, 1.3]\n',
                     encoding="utf-8")
    err = Terminal()
    monkeypatch.setattr("sys.stderr", err)
    assert main(["batch", str(study), "--dry-run"]) == 0
    assert "checking the study" in err.getvalue() and "2/2" in err.getvalue()
    assert "2 runs" in capsys.readouterr().out
