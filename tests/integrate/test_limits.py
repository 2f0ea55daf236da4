"""Bounded work and contained user code (issue 15, cases 6, 7 and 8).

Each case as a test: the expected one-line error, exit status 2 on the command line, no
result file left behind. Whatever could hang runs in a child process with a time limit
(``timeout=``), so that a hang fails the test instead of stalling the suite.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import cli_error

import spacerobot as sr
from spacerobot.errors import ScenarioError, StudyError, UserFunctionError, WorkLimitError
from spacerobot.inputs.scenario import load_scenario
from spacerobot.integrate.limits import DEFAULT_MAX_STEPS, MIN_TOLERANCE, output_bytes
from spacerobot.motion import guard

ROOT = Path(sr.__file__).resolve().parents[1]  # the checkout under test (PYTHONPATH)

SCENARIO = """
name = "limits"
robot = "paper_dual_arm"
duration = 1.0
dt = 0.01
[initial]
ik_seed = [0.5, -1.0, -0.5, 1.0]
[[tasks]]
frame = "arm1_ee"
trajectory = {trajectory}
[[tasks]]
frame = "arm2_ee"
trajectory = {{ type = "hold", position = [1.2, -0.4, 0.0] }}
{extra}
"""
HOLD = '{ type = "hold", position = [1.3, 0.7, 0.0] }'

FUNCTIONS = """
import sys, time

def fine(t):
    return [1.3, 0.7, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]

def hang(t):  # never returns once the run is under way
    while t > 0.2:
        pass
    return fine(t)

def nap(t):  # blocked in C, on the main thread
    if t > 0.2:
        time.sleep(1000)
    return fine(t)

def leave(t):
    sys.exit(0)

def interrupt(t):
    raise KeyboardInterrupt
"""


def _scenario(tmp_path: Path, trajectory: str = HOLD, extra: str = "") -> Path:
    (tmp_path / "funcs.py").write_text(FUNCTIONS)
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(trajectory=trajectory, extra=extra))
    return path


def _function(name: str) -> str:
    return f'{{ type = "function", file = "funcs.py", function = "{name}" }}'


def _child(args: list[str], limit: float = 120.0) -> subprocess.CompletedProcess[str]:
    """``spacerobot ARGS`` in a child process of this checkout, killed after ``limit`` [s]."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "spacerobot", *args], capture_output=True,
                          text=True, timeout=limit, env=env)


def _one_error_line(proc: subprocess.CompletedProcess[str]) -> str:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("spacerobot: error: "), proc.stderr
    return lines[0]


# -- case 6: unbounded work ---------------------------------------------------------------------
@pytest.mark.parametrize("extra, expected", [
    ("[planner]\ntolerance = 1e-300",
     "planner.tolerance: 1e-300 m is below the floor of 1e-13 m"),
    ("[planner]\nmax_step = 1e-300",
     "planner.max_step: 1e-300 s makes at least 1e+300 steps over the 1 s, more than "
     "max_steps = 100000; the floor is duration / max_steps = 1e-05 s"),
    ("[planner]\nmax_steps = 0", "planner.max_steps: must be ≥ 1, got 0"),
    ("[planner]\ntimeout = 0.0", "planner.timeout: must be > 0"),
    ("[planner]\nfixed_step = true\nmax_steps = 50",
     "planner.fixed_step: 100 steps of dt = 0.01 s are more than max_steps = 50"),
    ('[[loads]]\nframe = "satellite"\nmoment = { type = "sine", amplitude = [0, 0, 0.1], '
     'frequency = 1e12 }',
     "loads[0].moment.frequency: 1e+12 Hz makes 1e+12 periods in the 1 s run; at 8 steps "
     "per period that is 8e+12 steps, more than max_steps = 100000 (the largest frequency "
     "is 1.25e+04 Hz)"),
])
def test_settings_no_integration_can_meet_are_refused_at_read_time(
        tmp_path: Path, capfd: pytest.CaptureFixture[str], extra: str, expected: str) -> None:
    path = _scenario(tmp_path, extra=extra)
    out = tmp_path / "out"
    line = cli_error(capfd, ["run", str(path), "--out", str(out)])
    assert f"s.toml: {expected}" in line, line
    assert not out.exists()


def test_the_floors_hold_for_scenarios_built_in_python() -> None:
    base = load_scenario("paper-3")
    with pytest.raises(ScenarioError,
                       match=r"planner.tolerance: 1e-14 m is below the floor of 1e-13 m"):
        sr.run(replace(base, tolerance=MIN_TOLERANCE / 10))
    loads = [sr.Load("satellite", moment=sr.Sine([0, 0, 0.1], 1e12), point="com")]
    with pytest.raises(ScenarioError, match=r"loads\[0\]\.moment\.frequency: 1e\+12 Hz"):
        sr.run(replace(base, loads=loads))


def test_a_huge_force_stops_within_its_pace_not_after_minutes() -> None:
    """1e6 N on the satellite: ~500 steps (not 46 000 over 86-200 s), a load too large."""
    base = load_scenario("paper-3")
    loads = list(base.loads)
    loads[0] = sr.Load("satellite", force=[1e6, 0.6, 0.0], moment=[0, 0, 0.1], point="com",
                       name="satellite")
    with pytest.raises(WorkLimitError) as info:
        sr.run(replace(base, loads=loads))
    error = info.value
    assert error.kind == "pace" and error.steps < 600 and error.time < 0.01
    message = str(error)  # the run names its scenario file first (issue 15, item 12)
    assert message.startswith(f"{base.source}: plan stopped at t = ")
    assert "would need about" in message and "max_steps = 100000" in message
    assert message.endswith("likely a load too large: the rates grow and the steps shrink "
                            "(largest load 1e+06 N, 0.3 N·m)"), message
    assert "\n" not in message


def test_a_fast_load_is_named_with_its_frequency() -> None:
    """A 2 kHz sine moment passes the read-time check (8e4 steps) but not the pace."""
    base = load_scenario("paper-3")
    loads = list(base.loads)
    loads[0] = sr.Load("satellite", force=[1.0, 0.6, 0.0], moment=sr.Sine([0, 0, 1.0], 2000.0),
                       point="com", name="satellite")
    with pytest.raises(WorkLimitError, match=r"likely a fast load: loads\[0\] 'satellite' moment "
                                             r"is a sine of 2000 Hz \(period 0\.0005 s\)"):
        sr.run(replace(base, loads=loads))


def test_max_steps_stops_the_plan_and_says_it_is_not_stuck() -> None:
    base = load_scenario("paper-3")
    with pytest.raises(WorkLimitError) as info:
        sr.run(replace(base, max_steps=100))
    error = info.value
    assert error.kind == "max_steps" and error.steps == 101
    assert "101 internal and rejected steps reached max_steps = 100" in str(error)
    assert str(error).endswith("the run needs more steps, it is not stuck (at its pace "
                               f"about {error.projected:.3g} steps in all): raise max_steps")


def test_timeout_ends_the_run_with_one_line_and_no_file(tmp_path: Path,
                                                         capfd: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    line = cli_error(capfd, ["run", "paper-3", "--out", str(out), "--timeout", "0.001"])
    assert "stopped at t = " in line and "its wall-time limit (timeout) ran out" in line, line
    assert line.endswith("the run is slow, not stuck (at its pace about 4.8e+02 steps in "
                         "all): give it more time") or "steps done): give it more time" in line
    assert not out.exists()
    line = cli_error(capfd, ["compare", "paper-3", "--out", str(out), "--timeout", "0.001"])
    assert "its wall-time limit (timeout) ran out" in line and not out.exists()


def test_shipped_scenarios_stay_far_below_max_steps(paper3_compared: dict) -> None:
    for result in paper3_compared.values():
        diag = result.meta["diagnostics"]
        for stage in ("plan", "replay"):
            steps = diag[f"{stage}_steps"] + diag[f"{stage}_rejected"]
            assert 0 < steps < DEFAULT_MAX_STEPS / 100, (stage, steps)


def test_a_timeout_does_not_change_a_run_or_its_hash() -> None:
    from spacerobot.runs.study import scenario_hash

    base = load_scenario("paper-2").with_options(dt=0.01)
    timed = replace(base, timeout=600.0)
    # (summary outputs: q, tau and q_simulated are there, bit for bit as in "all")
    a, b = sr.run(base, outputs="summary"), sr.run(timed, outputs="summary")
    for key in ("q", "tau", "q_simulated"):
        assert np.array_equal(a.arrays[key], b.arrays[key])
    assert scenario_hash(base.to_dict()) == scenario_hash(timed.to_dict())
    assert timed.to_dict()["planner"]["timeout"] == 600.0


# -- case 7: sizes before anything is made -------------------------------------------------------
def test_a_billion_run_linspace_is_refused_at_once(tmp_path: Path,
                                                  capfd: pytest.CaptureFixture[str]) -> None:
    study = tmp_path / "study.toml"
    study.write_text('base = "paper-2"\n[grid]\n'
                     '"planner.max_condition" = { linspace = [1e6, 1e7, 1000000000] }\n')
    start = time.perf_counter()
    # in this process (a child bought no protection: sr.load_study below runs here anyway)
    line = cli_error(capfd, ["batch", str(study), "--dry-run"])
    assert line.endswith("study.toml: (top level): the study expands to 1000000000 runs, more "
                         "than the limit of 100000"), line
    assert time.perf_counter() - start < 60
    with pytest.raises(StudyError, match="expands to 1000000000 runs"):
        sr.load_study(study)


def test_an_output_too_large_for_memory_is_refused_before_it_is_made(
        tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    line = cli_error(capfd, ["run", "paper-3", "--dt", "1e-5", "--out", str(out)])
    need = output_bytes(500_001, 11, 10, 4, 2) / 1e9
    assert f"paper-3.toml: duration / dt: 500001 output samples need about {need:.3g} GB " \
           "(estimate), more than" in line, line
    assert "choose a larger dt or a shorter duration" in line
    assert not out.exists()


def test_the_memory_estimate_is_above_the_measured_peak() -> None:
    """Measured peaks per sample (README): paper-3 1 958 B, tri-arm 5 431 B."""
    assert output_bytes(1, 11, 10, 4, 2) >= 1958
    assert output_bytes(1, 25, 24, 18, 3) >= 5431


# -- case 8: user code is contained ----------------------------------------------------------------
@pytest.mark.parametrize("name, expected", [
    ("leave", "trajectory function 'leave' at t = 0 s: called sys.exit(0)"),
    ("interrupt", "trajectory function 'interrupt' at t = 0 s: raised KeyboardInterrupt"),
    ("hang", "trajectory function 'hang' at t = 0.21 s: did not return before the run's "
             "time limit (timeout) ran out; a loop that never ends?"),
    ("nap", "trajectory function 'nap' at t = 0.21 s: did not return before the run's "
            "time limit (timeout) ran out; a loop that never ends?"),
])
def test_a_trajectory_function_cannot_end_or_hang_spacerobot(tmp_path: Path, name: str,
                                                             expected: str) -> None:
    path = _scenario(tmp_path, trajectory=_function(name))
    out = tmp_path / "out"
    proc = _child(["run", str(path), "--out", str(out), "--timeout", "2"])
    line = _one_error_line(proc)
    assert line == f"spacerobot: error: {path}: task 'arm1_ee': {expected}", line
    assert not out.exists()


def test_a_call_past_the_limit_per_call_stops(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(guard, "CALL_LIMIT", 0.3)

    def spin(t: float) -> None:
        while True:
            pass

    def sleep(t: float) -> None:
        time.sleep(1000)

    for function in (spin, sleep):
        start = time.monotonic()
        with pytest.raises(UserFunctionError, match=r"^f at t = 1\.5 s: did not return within "
                                                    r"0\.3 s \(the limit per call\)") as info:
            guard.call(function, 1.5, "f")
        assert info.value.function == "f" and info.value.time == 1.5
        assert time.monotonic() - start < 30
    assert guard.call(abs, -2.0, "abs") == 2.0  # nothing left pending in this thread
    time.sleep(2 * guard.POLL)
    assert guard.call(abs, -3.0, "abs") == 3.0


def test_load_functions_are_contained_too() -> None:
    base = load_scenario("paper-1").with_options(dt=0.01)

    def leave(t: float) -> list[float]:
        raise SystemExit(3)

    loads = [sr.Load("satellite", force=leave, point="com", name="push")]
    with pytest.raises(UserFunctionError,
                       match=r"load 'push': force function 'leave' at t = 0 s: called "
                             r"sys\.exit\(3\)"):
        sr.run(replace(base, loads=loads))


def test_guard_messages_keep_the_first_line_of_an_exception() -> None:
    def broken(t: float) -> None:
        raise ValueError("first\nsecond")

    with pytest.raises(UserFunctionError, match=r"^g at t = 0\.25 s: raised ValueError: first$"):
        guard.call(broken, 0.25, "g")
    with guard.Watch("w") as watch:
        assert watch(abs, -1.0) == 1.0


@pytest.mark.parametrize("source", [textwrap.dedent("""
    import spacerobot as sr, sys
    sr.FunctionTrajectory(lambda t: sys.exit(7)).sample([0.5])
""")])
def test_sys_exit_in_python_is_an_exception_not_an_exit(source: str) -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-c", source], capture_output=True, text=True,
                          timeout=120, env=env)
    assert proc.returncode == 1  # an uncaught UserFunctionError, not sys.exit(7)
    assert "UserFunctionError: trajectory function '<lambda>' at t = 0.5 s: called " \
           "sys.exit(7)" in proc.stderr


def test_batch_timeout_reaches_every_run_and_keeps_the_hashes(tmp_path: Path) -> None:
    study = sr.study_from_dict({"base": "paper-2", "set": {"dt": 0.01},
                                "grid": {"momentum": ["ignored", "considered"]}})
    timed = study.with_timeout(0.001)
    assert [r.hash for r in timed.runs] == [r.hash for r in study.runs]
    assert all(r.scenario["planner"]["timeout"] == 0.001 for r in timed.runs)
    report = sr.run_study(timed, tmp_path / "out")
    assert report.failed == 2 and report.ok == 0
    text = (tmp_path / "out" / "summary.csv").read_text()
    assert text.count("WorkLimitError") == 2 and "its wall-time limit (timeout) ran out" in text


def test_a_run_stopped_on_a_limit_stops_alone_in_a_batch() -> None:
    """Advanced together, the run that crosses its pace fails with its single error and
    the other run's result is bitwise the one it has alone. (The first 2.5 s of paper-2:
    the huge load stops its run at once, equal bits do not need the rest of the calm one.)"""
    base = replace(load_scenario("paper-2").with_options(dt=0.01), duration=2.5)
    loads = list(base.loads) + [sr.Load("satellite", force=[1e6, 0.0, 0.0], point="com",
                                        name="huge")]
    huge = replace(base, loads=loads)
    calm = replace(base, loads=list(base.loads) + [sr.Load("satellite", force=[0.1, 0.0, 0.0],
                                                           point="com", name="huge")])
    together = sr.run_many([huge, calm], outputs="all")
    with pytest.raises(WorkLimitError) as alone:
        sr.run(huge)
    assert isinstance(together[0], WorkLimitError) and str(together[0]) == str(alone.value)
    single = sr.run(calm)
    for key in ("q", "v", "tau", "q_simulated"):
        assert np.array_equal(together[1].arrays[key], single.arrays[key]), key
