"""Issue 16: executability against the actuator limits, a plant that differs from the plan
([replay]: inertias, load errors, start errors) and joint PD feedback on top of the
planned torques (zero-order hold, saturation)."""

from __future__ import annotations

import copy
import re
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import tomllib

import spacerobot as sr
from spacerobot.errors import ScenarioError
from spacerobot.inputs.scenario import SCENARIO_DIR, scenario_from_dict
from spacerobot.physics.limits import Limits
from spacerobot.runs.metrics import result_metrics
from spacerobot.runs.results import format_summary
from spacerobot.runs.study import study_from_dict

PAPER3 = tomllib.loads((SCENARIO_DIR / "paper-3.toml").read_text())


def _paper3(**tables) -> dict:
    data = copy.deepcopy(PAPER3)
    data.update(copy.deepcopy(tables))
    return data


def _planned_once(tables: list[dict | sr.Scenario], outputs: str = "all") -> list[sr.Result]:
    """``[sr.run(scenario_from_dict(t), outputs=outputs) for t in tables]`` for tables (or
    scenarios) that differ in their ``[replay]`` table only, planned once.

    The steps of ``sr.run`` (``pipeline._run_one``: prepare, plan, torques, replay, result),
    with the plan and its torques shared: ``[replay]`` acts on the replay alone (its plant,
    its loads, its start, its feedback), so every run's plan is the first one's, bit for
    bit. Each run keeps its tolerance at the first try (asserted), so ``sr.run`` would
    return this result: no refinement. ``test_a_replay_table_without_errors_gives_todays_bits``
    compares the open loop made here with ``sr.run``'s, bit for bit.
    """
    from spacerobot.runs.pipeline import RunCache, prepare, refined_step, torques

    cache = RunCache()  # one robot, one start
    setups = [prepare(t if isinstance(t, sr.Scenario) else scenario_from_dict(t), cache=cache,
                      outputs=outputs) for t in tables]
    first = setups[0]
    sc = first.scenario
    plan = first.planner.plan(first.q0, sc.initial.momentum, sc.duration, sc.dt,
                              tol=first.plan_tol, max_step=sc.internal_max_step,
                              dense=outputs == "all", max_steps=sc.work_limits.max_steps)
    first.check_plan(plan)
    tau, residual, torque = torques(first.robot, first.loads, plan, first.replay_tol)
    results = []
    for setup in setups:
        assert setup.robot is first.robot and setup.scenario.duration == sc.duration
        setup.planner = first.planner  # the one that planned (its conditioning record)
        sim, control = setup.replay(plan, tau, torque, max_steps=sc.work_limits.max_steps)
        result = setup.result(plan, tau, residual, sim, torque, control)
        assert refined_step(setup.scenario, result) is None
        results.append(result)
    return results


#: The controllers without mismatch: 100 Hz, kp 10, kd 2.
KINDS = ("joint-pd", "computed-torque", "task-space")


def _controlled(kind: str, **tables) -> dict:
    return _paper3(**tables, replay={"controller": {"type": kind, "kp": 10.0, "kd": 2.0,
                                                    "rate_hz": 100.0}})


@pytest.fixture(scope="module")
def paper3_replays() -> dict[str, sr.Result]:
    """paper-3 as it is (``"none"``) and under each of :data:`KINDS` without mismatch: one
    plan (:func:`_planned_once`), four replays."""
    results = _planned_once([_paper3(), *[_controlled(kind) for kind in KINDS]])
    return dict(zip(("none", *KINDS), results))


@pytest.fixture(scope="module")
def paper3(paper3_replays) -> sr.Result:
    """``sr.run`` of paper-3 as it is (every output)."""
    return paper3_replays["none"]


# -- executability ------------------------------------------------------------------------------
def test_a_torque_limit_below_the_planned_peak_is_not_executable(paper3):
    tau = paper3.arrays["tau"]
    names = [str(n) for n in paper3.arrays["joint_names"]]
    j = names.index("arm1_joint2")
    peak = np.abs(tau[:, j]).max()
    effort = [100.0] * len(names)
    effort[j] = 0.7 * peak
    result = sr.run(replace(sr.load_scenario("paper-3"), limits=Limits(effort=tuple(effort))),
                    outputs="summary")
    info = result.meta["executability"]
    assert info["executable"] is False and info["source"]["effort"] == "given"
    assert len(info["violations"]) == 1
    (v,) = info["violations"]
    first = int(np.flatnonzero(np.abs(tau[:, j]) > 0.7 * peak)[0])  # from the result's array
    assert (v["joint"], v["kind"]) == ("arm1_joint2", "effort")
    assert v["time"] == pytest.approx(paper3.arrays["t"][first], abs=1e-12)
    assert v["value"] == pytest.approx(tau[first, j], rel=1e-9)
    assert v["limit"] == pytest.approx(0.7 * peak, rel=1e-12)
    assert info["worst_ratio"] == pytest.approx(1 / 0.7, rel=1e-9)
    metrics = result_metrics(result)
    assert metrics["executable"] == 0.0 and metrics["limit_ratio"] == pytest.approx(1 / 0.7)
    text = format_summary({"considered": result})
    assert "no (1)" in text and "effort limit of arm1_joint2 passed first at t = " in text


def test_limits_above_the_peaks_are_executable(paper3):
    info = paper3.meta["executability"]
    assert info["executable"] is True and info["violations"] == []
    # the URDF's limits (effort 100 N·m, velocity 10 rad/s): the worst ratio by hand
    tau, v = paper3.arrays["tau"], paper3.arrays["v"][:, 6:]
    expected = max(np.abs(tau).max() / 100.0, np.abs(v).max() / 10.0)
    assert info["worst_ratio"] == pytest.approx(expected, rel=1e-12)
    assert info["source"] == {"effort": "urdf", "velocity": "urdf"}
    assert result_metrics(paper3)["executable"] == 1.0


def test_a_velocity_limit_is_checked_and_missing_urdf_limits_are_named(tmp_path):
    robot = _one_joint_urdf(tmp_path, limits='effort="0" velocity="0"')
    data = _one_joint(robot, e0=0.0)
    data.pop("replay")
    result = sr.run(scenario_from_dict(data), outputs="summary")
    info = result.meta["executability"]
    assert info["unlimited"] == {"effort": ["j1"], "velocity": ["j1"]}
    assert info["executable"] and info["worst_ratio"] is None
    assert "note: no effort limit (none in the URDF) for j1" in format_summary(
        {"considered": result})


def test_a_limit_list_of_the_wrong_length_is_an_error():
    with pytest.raises(ScenarioError, match=r"limits.effort: expected one number or 4 "
                                            r"\(one per joint: arm1_joint1"):
        sr.run(scenario_from_dict(_paper3(limits={"effort": [1.0, 2.0]}), source="f.toml"))
    with pytest.raises(ScenarioError, match=r"f.toml: limits.velocity: expected one finite "
                                            r"number > 0"):
        scenario_from_dict(_paper3(limits={"velocity": 0}), source="f.toml")


# -- the plant ----------------------------------------------------------------------------------
def test_a_replay_table_without_errors_gives_todays_bits(paper3):
    names = [ld["name"] for ld in PAPER3["loads"]]
    same = sr.run(scenario_from_dict(_paper3(replay={
        "perturb": {"mass_scale": 1.0, "inertia_scale": 1.0},
        "loads": [{"name": n, "scale": 1.0} for n in names],
        "start": {"joints": [0.0] * 4}})))
    for key in ("q_simulated", "v_simulated", "ee_simulated", "momentum_simulated", "tau"):
        assert np.array_equal(same.arrays[key], paper3.arrays[key]), key
    assert "tau_feedback" not in same.arrays


def _miss(result: sr.Result) -> float:
    return float(np.linalg.norm(result.arrays["ee_simulated"] - result.arrays["ee_desired"],
                                axis=2).max())


def test_a_force_error_makes_the_replay_miss_in_proportion():
    misses = []
    runs = _planned_once([_paper3(planner={"max_step": 0.02}, replay={
        "loads": [{"name": "satellite", "scale": 1.0 + error}]}) for error in (0.1, 0.2)],
        outputs="summary")  # (one plan: the error acts on the replay)
    for result in runs:
        assert result.meta["accuracy"]["replay_checked"] is False
        assert result.meta["accuracy"]["status"] == "met"  # the plan's own accuracy
        # what is printed says so: the tracking error is not held to the tolerance
        text = format_summary({"considered": result})
        assert re.search(r"replay error \(tracked axes\) \[m\] +[0-9.e+-]+ tracking\n", text)
        assert re.search(r"\naccuracy +met \(plan\)\n", text), text
        assert ("* momentum considered: the replay's plant differs from the plan ([replay]): "
                "its error is a tracking error, not held to the tolerance; the accuracy is "
                "the plan's") in text
        ratio = result_metrics(result)["accuracy_ratio"]  # (<= 1: met)
        assert ratio == result.meta["accuracy"]["plan_deviation"] / 2e-8 and ratio <= 1.0
        misses.append(_miss(result))
    assert misses[0] > 1e-3  # (the plan is tracked to 1e-8 m without the error)
    assert misses[1] / misses[0] == pytest.approx(2.0, rel=0.03)


def test_a_bias_equals_the_same_extra_load():
    bias, extra = _planned_once([  # (one plan: both act on the replay)
        _paper3(planner={"max_step": 0.02}, replay={
            "loads": [{"name": "end-effector 1", "force_bias": [0.05, 0.0, 0.0]}]}),
        _paper3(planner={"max_step": 0.02}, replay={
            "loads": [{"frame": "arm1_ee", "force": [0.05, 0.0, 0.0]}]})], outputs="summary")
    assert _miss(bias) > 1e-4
    np.testing.assert_allclose(bias.arrays["q_simulated"], extra.arrays["q_simulated"],
                               rtol=0, atol=1e-9)


def test_plant_inertias_are_perturbed_on_a_copy():
    from spacerobot.physics.plant import BodyError, Perturbation, plant_robot

    robot = sr.load_robot("paper_dual_arm")
    before = [robot.model.inertias[j].mass for j in range(1, robot.model.njoints)]
    plant = plant_robot(robot, Perturbation(mass_scale=1.05, links=(
        BodyError("satellite", mass_scale=2.0, com_offset=(0.01, 0.0, 0.0)),)))
    assert [robot.model.inertias[j].mass for j in range(1, robot.model.njoints)] == before
    assert plant.model.inertias[1].mass == pytest.approx(before[0] * 1.05 * 2.0)
    assert plant.model.inertias[2].mass == pytest.approx(before[1] * 1.05)
    np.testing.assert_allclose(plant.model.inertias[1].lever - robot.model.inertias[1].lever,
                               [0.01, 0.0, 0.0], atol=1e-15)


@pytest.mark.parametrize("replay, match", [
    ({"perturb": {"links": [{"link": "nope"}]}},
     r"replay.perturb.links\[0\].link: 'nope' is not the first link of a body; valid: "),
    ({"loads": [{"name": "nope", "scale": 2.0}]},
     r"replay.loads\[0\].name: no planned load 'nope'; valid: 'satellite'"),
    ({"loads": [{"frame": "nope", "force": [1.0, 0.0, 0.0]}]}, r"replay.loads\[0\].frame"),
    ({"start": {"joints": [0.1]}}, r"replay.start.joints: expected 4 numbers"),
    ({"controller": {"type": "joint-pd", "kp": [1.0, 2.0]}},
     r"replay.controller.kp: expected one number or 4"),
])
def test_replay_errors_name_the_key(replay, match):
    with pytest.raises(sr.SpaceRobotError, match=match):
        sr.run(scenario_from_dict(_paper3(replay=replay), source="f.toml"))


def test_a_controller_needs_internal_steps():
    with pytest.raises(ScenarioError, match=r"f.toml: replay.controller.type: 'joint-pd' needs "
                                            "the internal steps"):
        scenario_from_dict(_paper3(planner={"fixed_step": True},
                                   replay={"controller": {"type": "joint-pd", "kp": 1.0}}),
                           source="f.toml")


# -- joint PD -----------------------------------------------------------------------------------
def test_joint_pd_without_mismatch_adds_nothing(paper3, paper3_replays):
    result = paper3_replays["joint-pd"]  # kp 10, kd 2, 100 Hz
    fb = result.arrays["tau_feedback"]
    assert fb.shape == result.arrays["tau"].shape
    assert np.abs(fb).max() <= 1e-9
    np.testing.assert_allclose(result.arrays["tau_applied"], result.arrays["tau"] + fb,
                               rtol=0, atol=0)
    np.testing.assert_allclose(result.arrays["q_simulated"], paper3.arrays["q_simulated"],
                               rtol=0, atol=2e-8)


def _one_joint_urdf(tmp_path: Path, limits: str = 'effort="100" velocity="10"') -> str:
    """A 2 kg rod of 1 m (CoM at 0.5 m, izz 0.1 kg·m²) on a 1e7 kg satellite: the joint sees
    I = 0.1 + 2 · 0.5² = 0.6 kg·m² (the satellite's share is 1e-7 of it)."""
    text = f"""<robot name="one">
 <link name="satellite"><inertial><origin xyz="0 0 0"/><mass value="1e7"/>
  <inertia ixx="1e7" ixy="0" ixz="0" iyy="1e7" iyz="0" izz="1e7"/></inertial></link>
 <link name="link1"><inertial><origin xyz="0.5 0 0"/><mass value="2.0"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
 <link name="ee"/>
 <joint name="j1" type="revolute"><parent link="satellite"/><child link="link1"/>
  <origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" {limits}/></joint>
 <joint name="ee_fixed" type="fixed"><parent link="link1"/><child link="ee"/>
  <origin xyz="1 0 0"/></joint>
</robot>"""
    path = tmp_path / "one.urdf"
    path.write_text(text)
    return str(path)


I_JOINT, KP, ZETA, E0 = 0.6, 6.0, 0.2, 0.01
KD = 2.0 * ZETA * np.sqrt(KP * I_JOINT)


def _one_joint(robot: str, e0: float = E0, **controller) -> dict:
    return {"robot": robot, "duration": 5.0, "dt": 0.001, "initial": {"joints": [np.pi / 2]},
            "tasks": [{"frame": "ee", "axes": ["x"],
                       "trajectory": {"type": "hold", "position": [0.0, 1.0, 0.0]}}],
            "replay": {"start": {"joints": [e0]},
                       "controller": {"type": "joint-pd", "kp": KP, "kd": KD, **controller}}}


def test_joint_pd_error_decays_as_the_second_order_law(tmp_path):
    result = sr.run(scenario_from_dict(_one_joint(_one_joint_urdf(tmp_path))))
    t = result.arrays["t"]
    e = result.arrays["q_simulated"][:, 7] - np.pi / 2
    wn = np.sqrt(KP / I_JOINT)
    wd = wn * np.sqrt(1 - ZETA**2)
    law = E0 * np.exp(-ZETA * wn * t) * (np.cos(wd * t) + ZETA / np.sqrt(1 - ZETA**2)
                                         * np.sin(wd * t))
    assert np.abs(e - law).max() < 1e-5 * E0
    first = int(np.argmin(e[: int(1.5 * np.pi / wd / 0.001)]))  # the first undershoot
    assert -e[first] / E0 == pytest.approx(np.exp(-ZETA * np.pi / np.sqrt(1 - ZETA**2)),
                                           rel=1e-2)
    assert t[first] == pytest.approx(np.pi / wd, rel=1e-2)
    # the feedback recorded is K_p e + K_d e' of the replayed state
    fb = result.arrays["tau_feedback"][:, 0]
    rate = result.arrays["v_simulated"][:, 6]
    np.testing.assert_allclose(fb, -KP * e - KD * rate, rtol=0, atol=1e-9)


def test_zero_order_hold_follows_the_sampled_data_law(tmp_path):
    """At 100 Hz the closed loop is the exact discretisation of I e'' = u with u held."""
    rate = 100.0
    result = sr.run(scenario_from_dict(_one_joint(_one_joint_urdf(tmp_path), rate_hz=rate)),
                    outputs="summary")
    step = 1.0 / rate
    phi = np.array([[1.0, step], [0.0, 1.0]])
    gamma = np.array([step**2 / (2 * I_JOINT), step / I_JOINT])
    x = np.array([E0, 0.0])
    e = result.arrays["q_simulated"][:, 7] - np.pi / 2
    for k in range(1, 500):
        u = -KP * x[0] - KD * x[1]
        x = phi @ x + gamma * u
        assert e[10 * k] == pytest.approx(x[0], abs=1e-6 * E0)
    fb = result.arrays["tau_feedback"][:, 0]  # held: constant between ticks
    assert np.all(fb[1:10] == fb[0]) and fb[10] != fb[0]


def test_saturation_never_exceeds_the_limit_and_costs_tracking(tmp_path):
    robot = _one_joint_urdf(tmp_path, limits='effort="0.02" velocity="10"')
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        free, held = _planned_once([_one_joint(robot), _one_joint(robot, saturate=True)],
                                   outputs="summary")  # (one plan)
    applied = held.arrays["tau_applied"]
    assert np.abs(applied).max() <= 0.02
    assert np.isclose(np.abs(applied).max(), 0.02)  # the limit is reached
    assert np.abs(free.arrays["tau_applied"]).max() > 0.05
    # independent: while the torque is held at -0.02, I e'' = -0.02 (a parabola), and with
    # |u| ≤ 0.02 the error can never fall faster than it
    e = held.arrays["q_simulated"][:, 7] - np.pi / 2
    t = held.arrays["t"]
    bound = E0 - 0.5 * 0.02 / I_JOINT * t**2
    saturated = int(np.flatnonzero(applied[:, 0] != -0.02)[0])
    assert saturated > 100  # (the first 0.1 s at least)
    np.testing.assert_allclose(e[:saturated], bound[:saturated], rtol=0, atol=1e-6 * E0)
    reach = t < np.sqrt(2 * E0 * I_JOINT / 0.02)
    assert np.all(e[reach] >= bound[reach] - 1e-6 * E0)
    e_free = free.arrays["q_simulated"][:, 7] - np.pi / 2
    assert e[300] > e_free[300] + 0.1 * E0  # the tracking loss: slower back


def test_a_sampled_feedback_too_stiff_for_its_rate_is_named_as_the_cause():
    """Joint PD at kp = kd = 1000 at 100 Hz on paper-3's light links: the held feedback
    grows geometrically from tick to tick (163 -> 8.5e5 N·m in 30 ms, measured), the steps
    collapse, and the run stops on its pace limit naming the feedback, not the loads."""
    data = _paper3(duration=1.0, replay={"start": {"joints": [0.01, 0.0, 0.0, 0.0]},
                                         "controller": {"type": "joint-pd", "kp": 1000.0,
                                                        "kd": 1000.0, "rate_hz": 100.0}})
    with pytest.raises(sr.WorkLimitError, match=r"replay stopped at t = .*: likely an unstable "
                       r"feedback: the joint-pd feedback held at the ticks grew from [0-9.e+]+ "
                       r"to [0-9.e+]+ \(N·m; N on prismatic joints\) by t = .* s, a sampled "
                       r"feedback too stiff for its rate: lower kp and kd, or raise rate_hz "
                       r"\(100 Hz\)$"):
        sr.run(scenario_from_dict(data), outputs="summary")


def test_growing_feedback_needs_growth_a_rate_and_four_ticks():
    from spacerobot.integrate.limits import growing_feedback

    ticks = [0.0, 0.01, 0.02, 0.03]
    grows = [np.array([1.0, -2.0]), np.array([2.0, 0.0]), np.array([-3.0, 1.0]),
             np.array([0.0, -4.5])]
    assert growing_feedback("joint-pd", ticks, grows, 100.0) == ("joint-pd", 2.0, 4.5, 0.03,
                                                                  100.0)
    assert growing_feedback("joint-pd", ticks, grows[::-1], 100.0) is None  # decays
    assert growing_feedback("joint-pd", ticks, [g * 0 for g in grows], 100.0) is None  # zero
    assert growing_feedback("joint-pd", ticks[:3], grows[:3], 100.0) is None  # 3 ticks
    assert growing_feedback("joint-pd", ticks, grows, None) is None  # continuous
    nan = [grows[0], grows[1], grows[2], np.array([np.nan, 0.0])]
    assert growing_feedback("joint-pd", ticks, nan, 100.0) is None


# -- studies over the new keys ------------------------------------------------------------------
def test_a_study_axis_over_a_replay_key():
    # (the first 2.5 s of paper-3: the sweep's values reach the runs on any length)
    base = scenario_from_dict(_paper3(dt=0.01, duration=2.5, planner={"max_step": 0.02}, limits={
        "effort": 100.0}, replay={"loads": [{"name": "satellite", "scale": 1.0}]}))
    study = study_from_dict({"base": base, "grid": {
        "replay.loads[satellite].scale": [1.0, 1.1], "limits.effort": [100.0, 0.1]}})
    assert len(study.runs) == 4
    runs = [spec.build() for spec in study.runs]
    assert [r.replay.loads[0].scale for r in runs] == [1.0, 1.0, 1.1, 1.1]
    assert [r.limits.effort for r in runs] == [100.0, 0.1, 100.0, 0.1]
    results = sr.run_many(runs)
    assert [r.meta["executability"]["executable"] for r in results] == [True, False] * 2
    assert _miss(results[0]) < 1e-6 < _miss(results[2])
    single = sr.run(runs[2], outputs="summary")  # batched runs equal single runs
    np.testing.assert_allclose(results[2].arrays["q_simulated"], single.arrays["q_simulated"],
                               rtol=0, atol=1e-9)


def test_the_cli_says_a_bad_replay_key_in_one_line(tmp_path, capfd):
    from conftest import cli_error

    text = (SCENARIO_DIR / "paper-3.toml").read_text()
    path = tmp_path / "bad.toml"
    path.write_text(text + '\n[[replay.loads]]\nname = "sattelite"\nscale = 1.2\n')
    line = cli_error(capfd, ["run", str(path), "--out", str(tmp_path / "out")])
    assert f"{path}: replay.loads[0].name: no planned load 'sattelite'; valid: 'satellite'" in line
    assert not (tmp_path / "out").exists()


# -- computed torque ----------------------------------------------------------------------------
def test_computed_torque_error_decays_with_unit_inertia(tmp_path):
    """On the plan's model the joint sees its own inertia cancelled: ë + kd ė + kp e = 0."""
    kp, zeta = 10.0, 0.2
    data = _one_joint(_one_joint_urdf(tmp_path))
    data["replay"]["controller"] = {"type": "computed-torque", "kp": kp,
                                    "kd": 2 * zeta * np.sqrt(kp)}
    result = sr.run(scenario_from_dict(data), outputs="summary")
    t = result.arrays["t"]
    e = result.arrays["q_simulated"][:, 7] - np.pi / 2
    wn = np.sqrt(kp)
    wd = wn * np.sqrt(1 - zeta**2)
    law = E0 * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2)
                                         * np.sin(wd * t))
    assert np.abs(e - law).max() < 1e-5 * E0


# -- measurement noise --------------------------------------------------------------------------
def test_noise_is_drawn_at_the_ticks_from_the_seed(tmp_path):
    robot = _one_joint_urdf(tmp_path)
    data = _one_joint(robot, e0=0.0, rate_hz=100.0, noise_joints=1e-3, noise_rates=2e-3,
                      seed=7)
    data["duration"] = 1.0
    first = sr.run(scenario_from_dict(data), outputs="summary")
    again = sr.run(scenario_from_dict(data), outputs="summary")
    batched = sr.run_many([scenario_from_dict(data), scenario_from_dict(data)])
    for other in (again, *batched):
        assert np.array_equal(other.arrays["tau_feedback"], first.arrays["tau_feedback"])
        assert np.array_equal(other.arrays["q_simulated"], first.arrays["q_simulated"])
    # the first tick: the state is the plan's, the feedback is -kp n - kd n' of the draw
    z = np.random.default_rng(7).standard_normal((2, 1))
    expected = -KP * 1e-3 * z[0, 0] - KD * 2e-3 * z[1, 0]
    assert first.arrays["tau_feedback"][0, 0] == pytest.approx(expected, rel=1e-9)
    data["replay"]["controller"]["seed"] = 8
    other = sr.run(scenario_from_dict(data), outputs="summary")
    assert not np.array_equal(other.arrays["tau_feedback"], first.arrays["tau_feedback"])


def test_noise_needs_a_rate():
    with pytest.raises(ScenarioError, match=r"f.toml: replay.controller.noise_joints: "
                                            "measurement noise needs a 'rate_hz'"):
        scenario_from_dict(_paper3(replay={"controller": {
            "type": "joint-pd", "kp": 1.0, "noise_joints": 1e-3}}), source="f.toml")


# -- task space ---------------------------------------------------------------------------------
def test_task_space_end_effector_errors_follow_the_second_order_law():
    """A start error of the joints; continuous resolved acceleration on an exact model: every
    tracked axis of both end-effectors follows e'' + kd e' + kp e = 0 (e'(0) = 0: paper-3
    starts at rest). (The first 2.5 s of paper-3: the error decays to e^-3.75 = 2 % of its
    start by then, the law is checked at every sample of the decay.)"""
    kp, zeta = 25.0, 0.3
    result = sr.run(scenario_from_dict(_paper3(duration=2.5, replay={
        "start": {"joints": [0.01, 0.0, 0.0, -0.01]},
        "controller": {"type": "task-space", "kp": kp, "kd": 2 * zeta * np.sqrt(kp)}})),
        outputs="summary")
    t = result.arrays["t"]
    e = result.arrays["ee_simulated"] - result.arrays["ee_desired"]
    wn = np.sqrt(kp)
    wd = wn * np.sqrt(1 - zeta**2)
    shape = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2)
                                      * np.sin(wd * t))
    for i in range(2):
        for axis in range(2):
            assert abs(e[0, i, axis]) > 3e-3  # (the start error)
            np.testing.assert_allclose(e[:, i, axis], e[0, i, axis] * shape, rtol=0,
                                       atol=1e-6 * abs(e[0, i, axis]))


def test_task_space_takes_one_gain():
    with pytest.raises(ScenarioError, match=r"replay.controller.kp: task-space takes one number"):
        sr.run(scenario_from_dict(_paper3(replay={"controller": {
            "type": "task-space", "kp": [1.0] * 4}}), source="f.toml"))


# -- task space on orientation axes (dual-panda: two 6-D pose tasks, 7 joints per arm) ------
DUAL_PANDA = tomllib.loads((SCENARIO_DIR / "dual-panda.toml").read_text())


def _dual_panda(**tables) -> dict:
    data = copy.deepcopy(DUAL_PANDA)
    data.update(copy.deepcopy(tables))
    return data


def test_task_space_on_full_poses_without_mismatch_is_the_open_loop_replay():
    """Redundant arms (6 rows for 7 joints): solved about the plan's acceleration, the
    feedback is the plan's own interpolation error between its nodes. (The first 2 s of
    dual-panda: its breakpoint at 1 s inside; half the CPU of the 4 s.)"""
    open_loop, result = _planned_once([  # (one plan)
        _dual_panda(duration=2.0),
        _dual_panda(duration=2.0, replay={"controller": {"type": "task-space", "kp": 10.0,
                                                         "kd": 2.0}})], outputs="summary")
    # measured 6.5e-9 N·m (2.9e-7 before the knots inside the plan's steps: between its
    # nodes its splined accelerations missed the task accelerations by ~1.6e-8 m/s²); the
    # least-norm v̇ instead of the plan's null-space motion gives 1.1e-3 N·m
    assert np.abs(result.arrays["tau_feedback"]).max() <= 1e-6
    # the same trajectory to the replay's share of the tolerance (measured 1.15e-9 m; 1.03e-8
    # m before the knots inside the plan's steps)
    tol = 0.75 * result.meta["accuracy"]["tolerance"]
    assert np.abs(result.arrays["ee_simulated"] - open_loop.arrays["ee_simulated"]).max() <= tol
    assert np.abs(result.arrays["ee_simulated"] - result.arrays["ee_desired"]).max() <= tol
    assert np.nanmax(result.arrays["ee_orientation_error"]) <= tol  # [rad] (measured 5e-10)


def test_task_space_orientation_error_follows_the_second_order_law():
    """A start error δ in one joint of the arm that holds its pose: the hand's rotation error
    log3(R_des Rᵀ) starts as -δ n (n: the joint's world axis) and, about that fixed axis,
    follows e'' + kd e' + kp e = 0 exactly (e'(0) = 0: the plan starts at rest); the other
    hand's error stays zero."""
    import pinocchio as pin

    kp, zeta, delta = 25.0, 0.3, 0.01
    names = sr.load_robot("dual_panda").joint_names
    joint = names.index("arm2_panda_joint5")
    start = [0.0] * len(names)
    start[joint] = delta
    result = sr.run(scenario_from_dict(_dual_panda(duration=2.0, replay={
        "start": {"joints": start},
        "controller": {"type": "task-space", "kp": kp, "kd": 2 * zeta * np.sqrt(kp)}})),
        outputs="summary")
    robot = sr.load_robot("dual_panda")
    model, data = robot.model, robot.model.createData()
    t = result.arrays["t"]
    tasks = scenario_from_dict(_dual_panda()).tasks
    refs = [task.trajectory.sample(t) for task in tasks]
    frames = [model.getFrameId(str(task.frame)) for task in tasks]
    e = np.empty((len(t), 2, 3))
    for k, q in enumerate(result.arrays["q_simulated"]):
        pin.framesForwardKinematics(model, data, q)
        for i in range(2):
            e[k, i] = pin.log3(refs[i].rotation[k] @ data.oMf[frames[i]].rotation.T)
    pin.forwardKinematics(model, data, result.arrays["q"][0])
    axis = data.oMi[model.getJointId(names[joint])].rotation[:, 2]  # (the Panda's joints: z)
    np.testing.assert_allclose(e[0, 1], -delta * axis, rtol=0, atol=1e-6 * delta)
    wn = np.sqrt(kp)
    wd = wn * np.sqrt(1 - zeta**2)
    shape = np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2)
                                      * np.sin(wd * t))
    for k in range(3):  # measured: within 1e-10 rad
        np.testing.assert_allclose(e[:, 1, k], e[0, 1, k] * shape, rtol=0, atol=1e-6 * delta)
    assert np.abs(e[:, 0]).max() < 1e-8
    assert np.abs(e[:, 1]).max() > 0.9 * delta  # (the error is there)
    first = int(np.argmin(e[: int(1.5 * np.pi / wd / 0.01), 1, 2] * np.sign(e[0, 1, 2])))
    assert -e[first, 1, 2] / e[0, 1, 2] == pytest.approx(
        np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2)), rel=1e-2)  # the overshoot


def test_task_space_refuses_a_part_of_the_rotational_axes_in_one_line(tmp_path, capfd):
    from conftest import cli_error

    data = _dual_panda(replay={"controller": {"type": "task-space", "kp": 1.0}})
    data["tasks"][1]["axes"] = ["position", "rz"]
    with pytest.raises(ScenarioError, match=r"replay.controller.type: 'task-space' feeds back "
                                            r"an orientation on all three rotational axes "
                                            r"together; tasks\[1\] \('arm2_ee'\) tracks only "
                                            r"rz; valid for task-space: any of x, y, z with all "
                                            r"of rx, ry, rz \('orientation', 'pose'\) or none$"):
        sr.run(scenario_from_dict(data))
    text = (SCENARIO_DIR / "dual-panda.toml").read_text()
    head, tail = text.rsplit('axes = ["pose"]', 1)
    path = tmp_path / "partial.toml"
    path.write_text(head + 'axes = ["x", "y", "z", "rx", "ry"]' + tail
                    + '\n[replay.controller]\ntype = "task-space"\nkp = 1.0\n')
    line = cli_error(capfd, ["run", str(path), "--out", str(tmp_path / "out")])
    assert f"{path}: replay.controller.type: 'task-space' " in line
    assert "tasks[1] ('arm2_ee') tracks only rx, ry; valid for task-space" in line
    assert not (tmp_path / "out").exists()


# -- executability between the output samples -------------------------------------------------
def test_a_torque_peak_between_samples_is_not_executable():
    """A 40 ms push on a hand between samples 0.1 s apart: the torques at the plan's nodes
    pass the limit, the samples do not. (The first 2.5 s of paper-3 hold the push.)"""
    limit, j = 0.5, 1  # arm1_joint2 [N·m]
    effort = [100.0] * 4
    effort[j] = limit
    data = _paper3(dt=0.1, duration=2.5, limits={"effort": effort})
    data["loads"].append({"name": "push", "frame": "arm1_ee", "force": {
        "type": "pulse", "value": [3.0, 0.0, 0.0], "t_start": 2.02, "t_end": 2.06}})
    result = sr.run(scenario_from_dict(data))
    # the samples alone (t = 2.0, 2.1, ...): within every limit (URDF velocity 10 rad/s)
    tau, rates = result.arrays["tau"], result.arrays["v"][:, 6:]
    assert np.all(np.abs(tau) <= np.array(effort)) and np.abs(tau[:, j]).max() < 0.2
    assert np.all(np.abs(rates) <= 10.0)
    info = result.meta["executability"]
    assert info["executable"] is False
    (v,) = info["violations"]
    assert (v["joint"], v["kind"], v["at"], v["limit"]) == ("arm1_joint2", "effort", "node",
                                                             limit)
    assert 2.02 <= v["time"] < 2.06 and abs(v["value"]) > limit
    assert info["worst_ratio"] > 1.0
    # the same plan sampled every 10 ms shows the peak at its samples too
    fine = sr.run(scenario_from_dict(dict(data, dt=0.01)), outputs="summary")
    over = np.flatnonzero(np.abs(fine.arrays["tau"][:, j]) > limit)
    assert 2.02 <= fine.arrays["t"][over[0]] < 2.06
    assert fine.arrays["tau"][over[0], j] == pytest.approx(v["value"], rel=1e-2)
    assert "effort limit of arm1_joint2 passed first at t = 2.02 s (between samples): " in \
        format_summary({"considered": result})


def test_a_torque_peak_at_a_knot_inside_a_step_is_not_executable():
    """The torques at the plan's knots inside its steps are checked too: a limit that the
    samples and the nodes pass but a knot does not is flagged there, at that knot."""
    from spacerobot.runs.pipeline import prepare, torques

    data = _paper3(dt=0.1, duration=3.0)
    setup = prepare(scenario_from_dict(data))
    sc = setup.scenario
    plan = setup.planner.plan(setup.q0, sc.initial.momentum, sc.duration, sc.dt,
                              tol=setup.plan_tol, max_step=sc.internal_max_step)
    tau, _, spline = torques(setup.robot, setup.loads, plan, setup.replay_tol)
    t, values, rates = spline.node_values
    m = len(plan.nodes.t)
    assert len(t) > m and np.array_equal(t[:m], plan.nodes.t)
    np.testing.assert_allclose(spline(t[m:]), values[m:], rtol=0, atol=1e-12)
    # a joint whose largest |torque| is at a knot: the limit just below it
    knot = np.abs(values[m:]).max(axis=0)
    others = np.maximum(np.abs(values[:m]).max(axis=0), np.abs(tau).max(axis=0))
    j = int(np.argmax(knot / others))
    assert knot[j] > others[j]
    limit = 0.5 * (knot[j] + others[j])
    effort = [1e3] * 4
    effort[j] = limit
    result = sr.run(scenario_from_dict(_paper3(dt=0.1, duration=3.0,
                                               limits={"effort": effort})), outputs="summary")
    (v,) = result.meta["executability"]["violations"]
    k = m + int(np.argmax(np.abs(values[m:, j])))
    assert (v["kind"], v["at"], v["limit"]) == ("effort", "node", limit)
    assert v["time"] == t[k] and v["value"] == values[k, j]


def test_executability_takes_nodes_in_time_order():
    from spacerobot.physics.limits import JointLimits
    from spacerobot.runs.executability import executability

    limits = JointLimits(np.array([1.0, 1.0]), np.array([2.0, 2.0]),
                         {"effort": "given", "velocity": "given"},
                         {"effort": [], "velocity": []})
    t = np.array([0.0, 1.0, 2.0])
    tau = np.array([[0.0, 0.0], [0.5, 0.0], [1.5, 0.0]])  # joint a over at the last sample
    rates = np.zeros((3, 2))
    nodes = (np.array([0.0, 0.4, 1.0, 1.6, 2.0]),
             np.array([[0.0, 0.0], [0.2, 0.0], [0.5, 0.0], [1.2, 0.0], [1.5, 0.0]]),
             np.array([[0.0, 0.0], [0.0, -2.5], [0.0, 1.0], [0.0, 0.0], [0.0, 0.0]]))
    samples = executability(limits, ["a", "b"], t, tau, rates)
    assert [(v["joint"], v["time"], v["at"]) for v in samples["violations"]] == [
        ("a", 2.0, "sample")]
    both = executability(limits, ["a", "b"], t, tau, rates, nodes)
    assert [(v["joint"], v["kind"], v["time"], v["value"], v["at"])
            for v in both["violations"]] == [("a", "effort", 1.6, 1.2, "node"),
                                            ("b", "velocity", 0.4, -2.5, "node")]
    assert both["worst_ratio"] == 1.5 and samples["worst_ratio"] == 1.5
    at_sample = executability(limits, ["a", "b"], t, tau, np.zeros((3, 2)),
                              (np.array([2.0]), np.array([[1.7, 0.0]]), np.zeros((1, 2))))
    assert at_sample["violations"][0]["at"] == "sample"  # a sample first at the same time
    assert at_sample["worst_ratio"] == 1.7


# -- every controller without mismatch ---------------------------------------------------------
TIGHT = (2e-9, 2e-10)  # [m] planner tolerances


#: The first 2.5 s of paper-3 for the runs at these tolerances (their cost is in the steps
#: the tight tolerances take over the motion's length; the claims hold on any length).
TIGHT_DURATION = 2.5


@pytest.fixture(scope="module")
def tight_replays() -> dict[float, dict[str, sr.Result]]:
    """At each of :data:`TIGHT`: the open loop (``"none"``) and :data:`KINDS` without
    mismatch, one plan per tolerance (:func:`_planned_once`)."""
    out = {}
    for tol in TIGHT:
        tables = [_paper3(duration=TIGHT_DURATION, planner={"tolerance": tol})]
        tables += [_controlled(kind, duration=TIGHT_DURATION, planner={"tolerance": tol})
                   for kind in KINDS]
        out[tol] = dict(zip(("none", *KINDS), _planned_once(tables, outputs="summary")))
    return out


@pytest.mark.parametrize("kind", KINDS)
def test_without_mismatch_the_feedback_shrinks_with_the_tolerance(kind, tight_replays):
    """Zero mismatch, no noise, 100 Hz: the feedback is what the discretisation leaves.

    Joint PD sees the replay's state error against the plan; computed torque and task space
    see, whatever their gains, the model's torque at the plan's state minus the planned
    torques' splines between the plan's nodes (and task space the plan's own deviation from
    its task). All shrink with the tolerance (measured from 2e-9 to 2e-10 m on the first
    2.5 s of paper-3: 1.1e-10 -> 5.9e-12, 9.0e-11 -> 5.0e-12, 2.5e-11 -> 1.4e-12 N·m; on
    all 5 s: 2.3e-11 -> 1.4e-12, 1.9e-11 -> 1.2e-12, 2.8e-11 -> 1.1e-12 N·m, 2.7x the CPU);
    at 2e-10 m every controller stays below 1e-9 N·m and on the open-loop replay's
    trajectory. (The open loop and the three controllers share one plan per tolerance.)
    """
    peaks = {}
    for tol in TIGHT:
        result = tight_replays[tol][kind]
        peaks[tol] = float(np.abs(result.arrays["tau_feedback"]).max())
        np.testing.assert_allclose(result.arrays["q_simulated"],
                                   tight_replays[tol]["none"].arrays["q_simulated"], rtol=0,
                                   atol=tol)
    assert peaks[2e-10] <= 1e-9, peaks
    assert peaks[2e-9] > 5.0 * peaks[2e-10], peaks


@pytest.mark.parametrize("kind", KINDS)
def test_without_mismatch_the_feedback_stays_below_1e_9_at_the_default_tolerance(
        kind, paper3, paper3_replays):
    """Zero mismatch, no noise, 100 Hz, kp 10, kd 2, tolerance 2e-8 m: feedback ≤ 1e-9 N·m.

    With knots inside the plan's steps (its state at their midpoints, and halves where the
    spline still misses) the planned torques and accelerations between the nodes are as
    accurate as the plan: measured 3.1e-10, 2.7e-10 and 3.4e-10 N·m (before: 8.9e-10,
    1.85e-9 and 7.7e-9). What is left is the plan's own integration error: it does not
    change with more knots or a 100x tighter replay, and falls 100x with a 100x tighter
    plan. (The replays of one plan with the open loop's: :func:`paper3_replays`.)
    """
    result = paper3_replays[kind]
    peak = float(np.abs(result.arrays["tau_feedback"]).max())
    print(f"{kind}: zero-mismatch feedback {peak:.3g} N·m")
    assert peak <= 1e-9
    np.testing.assert_allclose(result.arrays["q_simulated"],  # (the open-loop replay)
                               paper3.arrays["q_simulated"], rtol=0, atol=2e-8)
