"""Bad inputs: one clear one-line error, exit status 2, and no result file left behind.

Project rule: every bad input gets a ONE-LINE error that says what is wrong and where
(file, key, frame name, time step); the CLI exits with status 2 and leaves no result file
(nor a partial one). Nothing is silently clamped or guessed.

Each bad scenario is the text of the built-in ``paper-1.toml`` with one targeted edit,
written into ``tmp_path``. Where the error only shows during the run, the manoeuvre is cut
to 0.05 s with dt = 0.01 s to keep the tests fast.

stderr is captured at the file-descriptor level (``capfd``), so messages printed by C++
libraries (urdfdom, Pinocchio) count too: the user sees them in the terminal.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import pytest

import spacerobot
from spacerobot import (
    FrameNotFound,
    InverseKinematicsError,
    ModelError,
    ScenarioError,
    SingularityError,
    SpaceRobotError,
    UnknownScenario,
)
from spacerobot.cli import main
from spacerobot.model.robot import builtin_models

SCENARIO_DIR = Path(spacerobot.__file__).resolve().parent / "scenarios"
PAPER1 = (SCENARIO_DIR / "paper-1.toml").read_text(encoding="utf-8")
DATA = Path(__file__).resolve().parent / "data"

#: Edits that shorten the manoeuvre (the line still starts at the same point).
FAST = (("duration = 5.0 ", "duration = 0.05 "), ("dt = 0.001 ", "dt = 0.01 "))


# -- helpers -------------------------------------------------------------------------------------
def scenario_text(*edits: tuple[str, str], fast: bool = True) -> str:
    """paper-1.toml with ``edits`` (old, new) applied to their first occurrence."""
    text = PAPER1
    for old, new in (FAST if fast else ()) + edits:
        assert old in text, f"edit target {old!r} is not in paper-1.toml"
        text = text.replace(old, new, 1)
    return text


def write(tmp_path: Path, text: str, name: str = "bad.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def files_under(folder: Path) -> list[Path]:
    """Every file (hidden ones too, e.g. a temporary .result-*.npz) under ``folder``."""
    return [p for p in folder.rglob("*") if not p.is_dir()] if folder.exists() else []


def cli_error(capfd: pytest.CaptureFixture[str], argv: list[str],
              out: Path | None = None) -> str:
    """Run the CLI, check the bad-input contract and return the one error line."""
    capfd.readouterr()  # drop anything printed before
    status = main(argv)
    err = capfd.readouterr().err
    assert status == 2, f"exit status {status}, stderr: {err!r}"
    lines = err.splitlines()
    assert len(lines) == 1, f"expected exactly one line on stderr, got {len(lines)}: {err!r}"
    assert lines[0].startswith("spacerobot: error: "), lines[0]
    if out is not None:
        assert files_under(out) == [], f"files left behind: {files_under(out)}"
    return lines[0]


def run_error(capfd: pytest.CaptureFixture[str], scenario: str | Path, tmp_path: Path,
              *options: str) -> str:
    out = tmp_path / "out"
    return cli_error(capfd, ["run", str(scenario), *options, "--out", str(out)], out)


def run_error_and_exception(capfd: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
                            scenario: str | Path, tmp_path: Path, *options: str
                            ) -> tuple[str, SpaceRobotError]:
    """The CLI's one error line (as :func:`run_error`) and the exception of the run it made.

    The CLI runs a scenario with ``spacerobot.runs.pipeline.run``, the function
    ``spacerobot.run`` is: a spy on it hands the test the exception that run raised, so that
    the library's exception and the command line's error line are checked on one plan, not
    on two of the same scenario (a plan into a singularity costs ~1-3 s).
    """
    from spacerobot.runs import pipeline

    raised: list[BaseException] = []
    real = pipeline.run

    def spy(*args: object, **kwargs: object) -> object:
        try:
            return real(*args, **kwargs)
        except BaseException as exc:
            raised.append(exc)
            raise

    monkeypatch.setattr(pipeline, "run", spy)
    line = run_error(capfd, scenario, tmp_path, *options)
    monkeypatch.setattr(pipeline, "run", real)
    assert len(raised) == 1, raised
    assert isinstance(raised[0], SpaceRobotError), repr(raised[0])
    return line, raised[0]


def assert_contains(message: str, *parts: str) -> None:
    for part in parts:
        assert part in message, f"{part!r} not in message: {message!r}"


def assert_one_line(exc: BaseException) -> None:
    assert "\n" not in str(exc), f"exception message has several lines: {str(exc)!r}"


# -- scenario-file errors (detected by load_scenario) ---------------------------------------------
# id -> (edits, expected message parts beyond the file name)
LOAD_CASES: dict[str, tuple[tuple[tuple[str, str], ...], tuple[str, ...]]] = {
    # unknown keys: key path plus the list of valid keys
    "unknown-top-key": (
        (('name = "paper-1"', 'name = "paper-1"\nspeed = 3.0'),),
        (": speed:", "unknown key", "valid keys", "duration", "tasks"),
    ),
    "unknown-initial-key": (
        (("[initial]", "[initial]\nvelocity = [0.0, 0.0, 0.0]"),),
        ("initial.velocity", "unknown key", "base_position", "ik_seed"),
    ),
    "unknown-task-key": (
        (('frame = "arm1_ee"', 'frame = "arm1_ee"\nweight = 2.0'),),
        ("tasks[0].weight", "unknown key", "axes", "trajectory"),
    ),
    "unknown-line-key": (
        (("t_decel = 1.5 }", "t_decel = 1.5, speed = 2.0 }"),),
        ("tasks[0].trajectory.speed", "unknown key", "t_cruise", "end"),
    ),
    "unknown-hold-key": (
        (('type = "hold",', 'type = "hold", velocity = 1.0,'),),
        ("tasks[1].trajectory.velocity", "unknown key", "position"),
    ),
    "unknown-load-key": (
        (("moment = [0.0, 0.0, 0.1]", "moment = [0.0, 0.0, 0.1]\ntorque = [0.0, 0.0, 0.0]"),),
        ("loads[0].torque", "unknown key", "force", "moment"),
    ),
    "unknown-planner-key": (
        (('momentum = "considered"', 'momentum = "considered"\nplanner = { max_cond = 10.0 }'),),
        ("planner.max_cond", "unknown key", "max_condition"),
    ),
    # vectors of the wrong length: key path and the expected length
    "start-2-numbers": (
        (("start = [1.3, 0.7, 0.0]", "start = [1.3, 0.7]"),),
        ("tasks[0].trajectory.start", "expected 3 numbers", "got 2"),
    ),
    "hold-4-numbers": (
        (("position = [1.2, -0.4, 0.0]", "position = [1.2, -0.4, 0.0, 0.0]"),),
        ("tasks[1].trajectory.position", "expected 3 numbers", "got 4"),
    ),
    "momentum-5-numbers": (
        (("momentum = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]", "momentum = [0.0, 0.0, 0.0, 0.0, 0.0]"),),
        ("initial.momentum", "expected 6 numbers", "got 5"),
    ),
    "base-position-2-numbers": (
        (("base_position = [0.0, 0.0, 0.0]", "base_position = [0.0, 0.0]"),),
        ("initial.base_position", "expected 3 numbers", "got 2"),
    ),
    "load-force-4-numbers": (
        (("force = [1.0, 0.6, 0.0]", "force = [1.0, 0.6, 0.0, 0.0]"),),
        ("loads[0].force", "expected 3 numbers", "got 4"),
    ),
    "offset-2-numbers": (
        (('frame = "arm1_ee"', 'frame = "arm1_ee"\noffset = [0.1, 0.0]'),),
        ("tasks[0].offset", "expected 3 numbers", "got 2"),
    ),
    # non-finite numbers (TOML nan / inf)
    "load-force-nan": (
        (("force = [1.0, 0.6, 0.0]", "force = [nan, 0.6, 0.0]"),),
        ("loads[0].force", "non-finite"),
    ),
    "load-moment-inf": (
        (("moment = [0.0, 0.0, 0.1]", "moment = [0.0, 0.0, -inf]"),),
        ("loads[0].moment", "non-finite"),
    ),
    "dt-inf": ((("dt = 0.01 ", "dt = inf "),), (": dt:", "non-finite")),
    "dt-nan": ((("dt = 0.01 ", "dt = nan "),), (": dt:", "non-finite")),
    "duration-nan": ((("duration = 0.05 ", "duration = nan "),), (": duration:", "non-finite")),
    "line-end-inf": (
        (("end = [1.3, 0.2, 0.0]", "end = [1.3, inf, 0.0]"),),
        ("tasks[0].trajectory.end", "non-finite"),
    ),
    "hold-position-nan": (
        (("position = [1.2, -0.4, 0.0]", "position = [1.2, nan, 0.0]"),),
        ("tasks[1].trajectory.position", "non-finite"),
    ),
    "t-accel-inf": (
        (("t_accel = 1.5", "t_accel = inf"),),
        ("tasks[0].trajectory", "t_accel", "non-finite"),
    ),
    "initial-momentum-inf": (
        (("momentum = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
          "momentum = [0.0, 0.0, 0.0, 0.0, 0.0, inf]"),),
        ("initial.momentum", "non-finite"),
    ),
    # unknown choices: the bad value and the valid ones
    "unknown-momentum-mode": (
        (('momentum = "considered"', 'momentum = "conserved"'),),
        (": momentum:", "'conserved'", "considered", "ignored"),
    ),
    "unknown-trajectory-type": (
        (('type = "line"', 'type = "circle"'),),
        ("tasks[0].trajectory.type", "'circle'", "line", "hold"),
    ),
    "unknown-axis": (
        (('axes = ["x", "y"]', 'axes = ["x", "w"]'),),
        ("tasks[0].axes", "'w'", "rz"),
    ),
    "unknown-load-point": (
        (('point = "com"', 'point = "centre"'),),
        ("loads[0].point", "'centre'", "com"),
    ),
    # bad numbers
    "negative-duration": ((("duration = 0.05 ", "duration = -1.0 "),), (": duration:", "> 0")),
    "zero-duration": ((("duration = 0.05 ", "duration = 0.0 "),), (": duration:", "> 0")),
    "negative-dt": ((("dt = 0.01 ", "dt = -0.01 "),), (": dt:", "> 0")),
    "negative-t-accel": (
        (("t_accel = 1.5", "t_accel = -1.5"),),
        ("tasks[0].trajectory.t_accel", "≥ 0", "-1.5"),
    ),
    "joints-and-ik-seed": (
        (("ik_seed = [0.5, -1.0, -0.5, 1.0]",
          "ik_seed = [0.5, -1.0, -0.5, 1.0]\njoints = [0.5, -1.0, -0.5, 1.0]"),),
        ("initial", "joints", "ik_seed"),
    ),
    "max-condition-below-1": (
        (('momentum = "considered"',
          'momentum = "considered"\nplanner = { max_condition = 0.5 }'),),
        ("planner.max_condition", "0.5"),
    ),
    "empty-robot": ((('robot = "paper_dual_arm"', 'robot = ""'),), (": robot:",)),
    # wrong types
    "duration-string": ((("duration = 0.05 ", 'duration = "5 s" '),), (": duration:", "number")),
}


@pytest.mark.parametrize("case", list(LOAD_CASES))
def test_bad_scenario_file(case: str, tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    edits, parts = LOAD_CASES[case]
    path = write(tmp_path, scenario_text(*edits))
    with pytest.raises(ScenarioError) as info:
        spacerobot.load_scenario(path)
    assert_one_line(info.value)
    assert_contains(str(info.value), str(path), *parts)
    line = run_error(capfd, path, tmp_path)
    assert_contains(line, str(path), *parts)


def test_toml_syntax_error(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, scenario_text(("duration = 0.05 ", "duration = = 0.05 ")))
    with pytest.raises(ScenarioError) as info:
        spacerobot.load_scenario(path)
    assert_one_line(info.value)
    bad_line = PAPER1.splitlines().index(next(x for x in PAPER1.splitlines()
                                              if x.startswith("duration = "))) + 1
    line = run_error(capfd, path, tmp_path)
    assert_contains(line, str(path), "invalid TOML", f"line {bad_line}")


def test_scenario_not_text(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00garbage\x80\x81")
    with pytest.raises(ScenarioError):
        spacerobot.load_scenario(path)
    assert_contains(run_error(capfd, path, tmp_path), str(path))


# -- errors that show while running ---------------------------------------------------------------
# id -> (edits, exception class, expected message parts, message must name the file)
RUN_CASES: dict[str, tuple[tuple[tuple[str, str], ...], type[SpaceRobotError], tuple[str, ...],
                           bool]] = {
    "ik-seed-3-values": (
        (("ik_seed = [0.5, -1.0, -0.5, 1.0]", "ik_seed = [0.5, -1.0, -0.5]"),),
        ScenarioError, ("initial.ik_seed", "expected 4 numbers", "got 3"), True,
    ),
    "joints-5-values": (
        (("ik_seed = [0.5, -1.0, -0.5, 1.0]", "joints = [0.5, -1.0, -0.5, 1.0, 0.0]"),),
        ScenarioError, ("initial.joints", "expected 4 numbers", "got 5"), True,
    ),
    "joints-off-the-start": (
        (("ik_seed = [0.5, -1.0, -0.5, 1.0]", "joints = [0.5, -1.0, -0.5, 1.0]"),),
        ScenarioError, ("initial.joints", "arm1_ee"), True,
    ),
    "unknown-task-frame": (
        (('frame = "arm1_ee"', 'frame = "arm9_ee"'),),
        FrameNotFound, ("tasks[0].frame", "'arm9_ee'", "closest: arm2_ee, arm1_ee", "frames"), True,
    ),
    "unknown-load-frame": (
        (('frame = "satellite"', 'frame = "sat"'),),
        FrameNotFound, ("loads[0].frame", "'sat'", "closest: satellite;", "frames"), True,
    ),
    "load-on-the-world": (
        (('frame = "satellite"', 'frame = "universe"'),),
        ScenarioError, ("loads[0].frame", "'universe'", "fixed to the world"), True,
    ),
    "unreachable-start": (
        (("start = [1.3, 0.7, 0.0]", "start = [5.0, 0.7, 0.0]"),),
        InverseKinematicsError, ("arm1_ee", "unreachable", "(5, 0.7, 0)"), True,
    ),
    "third-task-without-frame": (
        (("# Fs = [1, 0.6, 0] N",
          '[[tasks]]\ntrajectory = { type = "hold", position = [0.0, 1.0, 0.0] }\n'
          "# Fs = [1, 0.6, 0] N"),),
        ScenarioError, ("tasks[2]", "frame", "arm1", "arm2"), True,
    ),
    "unreachable-hold": (
        (("position = [1.2, -0.4, 0.0]", "position = [1.2, -4.0, 0.0]"),),
        InverseKinematicsError, ("arm2_ee", "unreachable"), True,
    ),
}


@pytest.mark.parametrize("case", list(RUN_CASES))
def test_bad_scenario_run(case: str, tmp_path: Path, capfd: pytest.CaptureFixture[str],
                          monkeypatch: pytest.MonkeyPatch) -> None:
    """The run's exception and the CLI's line, from one run (the CLI's; see
    :func:`run_error_and_exception`)."""
    edits, cls, parts, names_file = RUN_CASES[case]
    path = write(tmp_path, scenario_text(*edits))
    spacerobot.load_scenario(path)  # the file itself is fine
    line, exc = run_error_and_exception(capfd, monkeypatch, path, tmp_path)
    assert isinstance(exc, cls), repr(exc)
    assert_one_line(exc)
    assert_contains(str(exc), *parts)
    assert_contains(line, *parts)
    if names_file:
        assert_contains(line, str(path))


def test_unknown_frame_attributes(tmp_path: Path) -> None:
    path = write(tmp_path, scenario_text(('frame = "arm1_ee"', 'frame = "arm9_ee"')))
    with pytest.raises(FrameNotFound) as info:
        spacerobot.run(path)
    assert info.value.name == "arm9_ee"
    assert {"arm1_ee", "arm2_ee", "satellite"} <= set(info.value.frames)


def test_dt_not_dividing_duration(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, scenario_text(("duration = 5.0 ", "duration = 5.0005 "), fast=False))
    with pytest.raises(ScenarioError) as info:
        spacerobot.run(path)
    assert_one_line(info.value)
    line = run_error(capfd, path, tmp_path)
    assert_contains(line, str(path), "dt", "duration", "5.0005", "0.001")


def test_dt_option_not_dividing_duration(tmp_path: Path,
                                         capfd: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ScenarioError):
        spacerobot.run("paper-1", dt=0.003)
    line = run_error(capfd, "paper-1", tmp_path, "--dt", "0.003")
    assert_contains(line, "paper-1", "dt", "0.003", "duration")


def _singular_time(message: str) -> float:
    match = re.search(r"t = ([0-9.]+) s", message)
    assert match, f"no time 't = ... s' in {message!r}"
    return float(match.group(1))


def test_singular_line_out_of_reach(tmp_path: Path, capfd: pytest.CaptureFixture[str],
                                    monkeypatch: pytest.MonkeyPatch) -> None:
    """Arm 1's line ends 1.9 m from its shoulder (reach 1.219 m): it passes full stretch.

    The start is reachable, so the inverse kinematics succeeds; the plan must stop at the
    workspace boundary (arm1_joint2 reaches 0 at about t = 2.1 s) instead of stepping past
    it and writing a result that does not follow the task. (The exception and the CLI's
    line from one run: :func:`run_error_and_exception`.)
    """
    path = write(tmp_path, scenario_text(("end = [1.3, 0.2, 0.0]", "end = [1.3, 2.0, 0.0]"),
                                         ("dt = 0.001 ", "dt = 0.01 "), fast=False))
    line, exc = run_error_and_exception(capfd, monkeypatch, path, tmp_path)
    assert isinstance(exc, SingularityError), repr(exc)
    assert_one_line(exc)
    assert exc.task == "arm1_ee"
    assert exc.arm == "arm1"
    assert 1.0 < exc.time < 3.5
    assert_contains(line, "singular", "'arm1_ee'", "'arm1'")
    assert _singular_time(line) == pytest.approx(exc.time, abs=1e-4)


@pytest.mark.parametrize("dt", ["0.01", "0.001"])
def test_singular_line_out_of_reach_any_dt(dt: str, tmp_path: Path) -> None:
    """End 1.49 m from the shoulder (full stretch at about t = 3.23 s), at two steps.

    At dt = 0.01 s the unchecked plan steps past the boundary and the run "succeeds" with
    metres of tracking error; at dt = 0.001 s the replay blows up (NonFiniteError) instead.
    """
    path = write(tmp_path, scenario_text(("end = [1.3, 0.2, 0.0]", "end = [1.3, 1.5, 0.0]"),
                                         ("dt = 0.001 ", f"dt = {dt} "), fast=False))
    with pytest.raises(SingularityError) as info:
        spacerobot.run(path)
    assert info.value.task == "arm1_ee" and info.value.arm == "arm1"
    assert 3.0 < info.value.time < 3.5


def test_singular_condition_limit(tmp_path: Path, capfd: pytest.CaptureFixture[str],
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    """With [planner] max_condition = 50 the same line stops as the condition number grows
    (the exception and the CLI's line from one run: :func:`run_error_and_exception`)."""
    path = write(tmp_path, scenario_text(
        ("end = [1.3, 0.2, 0.0]", "end = [1.3, 1.5, 0.0]"),
        ("dt = 0.001 ", "dt = 0.01 "),
        ('momentum = "considered"', 'momentum = "considered"\nplanner = { max_condition = 50.0 }'),
        fast=False,
    ))
    line, exc = run_error_and_exception(capfd, monkeypatch, path, tmp_path)
    assert isinstance(exc, SingularityError), repr(exc)
    assert (exc.task, exc.arm) == ("arm1_ee", "arm1")
    assert exc.condition > 50.0
    assert 3.0 < exc.time < 3.3
    assert_contains(line, "singular", f"t = {exc.time:.4f} s", "'arm1_ee'", "'arm1'", "5.0e+01")


def test_singular_at_start(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    """A condition limit below the start's condition number (5.8, arm 1 the worst): singular
    at t = 0. (Two tasks on one frame, the rank-deficient start this test used, are refused
    when the scenario is read: tests/test_bad_inputs.py.)"""
    path = write(tmp_path, scenario_text(
        ('momentum = "considered"', 'momentum = "considered"\nplanner = { max_condition = 2.0 }'),
    ))
    with pytest.raises(SingularityError) as info:
        spacerobot.run(path)
    assert info.value.time == 0.0
    assert info.value.arm == "arm1"
    line = run_error(capfd, path, tmp_path)
    assert_contains(line, "t = 0.0000 s", "'arm1_ee'", "'arm1'")


# -- scenario names -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["paper-9", "Paper-1", "missing.toml"])
def test_unknown_scenario(name: str, tmp_path: Path, capfd: pytest.CaptureFixture[str],
                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(UnknownScenario) as info:
        spacerobot.load_scenario(name)
    assert {"paper-1", "paper-2", "paper-3"} <= set(info.value.builtins)
    with pytest.raises(UnknownScenario):
        spacerobot.run(name)
    line = run_error(capfd, name, tmp_path)
    assert_contains(line, f"'{name}'", "paper-1", "paper-2", "paper-3")


def test_unknown_scenario_compare(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    line = cli_error(capfd, ["compare", "paper-9", "--out", str(out)], out)
    assert_contains(line, "'paper-9'", "paper-1")


def test_compare_bad_scenario_leaves_nothing(tmp_path: Path,
                                             capfd: pytest.CaptureFixture[str]) -> None:
    path = write(tmp_path, scenario_text(('frame = "arm1_ee"', 'frame = "arm9_ee"')))
    out = tmp_path / "out"
    line = cli_error(capfd, ["compare", str(path), "--out", str(out)], out)
    assert_contains(line, "'arm9_ee'")


# -- robot models -------------------------------------------------------------------------------
def _with_robot(tmp_path: Path, robot: str) -> Path:
    return write(tmp_path, scenario_text(('robot = "paper_dual_arm"', f'robot = "{robot}"')))


def test_missing_urdf(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = _with_robot(tmp_path, "models/missing.urdf")
    with pytest.raises(ModelError) as info:
        spacerobot.run(path)
    assert_one_line(info.value)
    missing = (tmp_path / "models" / "missing.urdf").resolve()
    with pytest.raises(ModelError):
        spacerobot.load_robot(missing)
    line = run_error(capfd, path, tmp_path)
    assert_contains(line, str(missing), "not found")


def test_unknown_builtin_model(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    path = _with_robot(tmp_path, "paper_quad_arm")
    with pytest.raises(ModelError):
        spacerobot.run(path)
    line = run_error(capfd, path, tmp_path)
    assert_contains(line, "paper_quad_arm", "paper_dual_arm")


@pytest.mark.parametrize("urdf, parts", [
    ("truncated.urdf", ("malformed XML", "line 7")),
    ("missing_link.urdf", ("arm1_linkX", "arm1_joint2")),
    ("not_a_robot.urdf", ("not a URDF", "<sdf>")),
    ("no_arms.urdf", ("'satellite'", "no joints", "at least one arm")),
])
def test_bad_urdf(urdf: str, parts: tuple[str, ...], tmp_path: Path,
                  capfd: pytest.CaptureFixture[str]) -> None:
    file = DATA / urdf
    with pytest.raises(ModelError) as info:
        spacerobot.load_robot(file)
    assert_one_line(info.value)
    assert_contains(str(info.value), str(file), *parts)
    capfd.readouterr()
    path = _with_robot(tmp_path, file.as_posix())
    line = run_error(capfd, path, tmp_path)
    assert_contains(line, str(file), *parts)
    line = cli_error(capfd, ["info", str(file)])
    assert_contains(line, str(file), *parts)


def test_empty_urdf(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "empty.urdf"
    file.write_text("", encoding="utf-8")
    with pytest.raises(ModelError):
        spacerobot.load_robot(file)
    assert_contains(cli_error(capfd, ["info", str(file)]), str(file), "line 1")


def test_info_missing_file(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    file = tmp_path / "nothing_here.urdf"
    line = cli_error(capfd, ["info", str(file)])
    assert_contains(line, str(file), "not found")


def test_info_unknown_model(capfd: pytest.CaptureFixture[str]) -> None:
    line = cli_error(capfd, ["info", "paper_quad_arm"])
    assert_contains(line, "paper_quad_arm", "paper_dual_arm")


# -- command-line arguments ---------------------------------------------------------------------
@pytest.mark.parametrize("argv, parts", [
    (["run", "paper-1", "--dt", "-1", "--out", "OUT"], ("--dt", "-1")),
    (["run", "paper-1", "--dt", "0", "--out", "OUT"], ("--dt",)),
    (["run", "paper-1", "--dt", "nan", "--out", "OUT"], ("--dt", "nan")),
    (["run", "paper-1", "--dt", "inf", "--out", "OUT"], ("--dt", "inf")),
    (["run", "paper-1", "--dt", "fast", "--out", "OUT"], ("--dt", "fast")),
    (["run", "paper-1", "--momentum", "bogus", "--out", "OUT"],
     ("--momentum", "bogus", "considered")),
    (["compare", "paper-1", "--dt", "-1", "--out", "OUT"], ("--dt", "-1")),
    (["run", "paper-1"], ("--out",)),
    (["launch", "paper-1"], ("launch",)),
])
def test_bad_arguments(argv: list[str], parts: tuple[str, ...], tmp_path: Path,
                       capfd: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    argv = [str(out) if a == "OUT" else a for a in argv]
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capfd.readouterr().err
    last = err.strip().splitlines()[-1]
    assert last.startswith("spacerobot"), err
    assert "error:" in last
    assert_contains(last, *parts)
    assert not out.exists()


def test_no_command(capfd: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main([])
    assert info.value.code == 2
    assert "error:" in capfd.readouterr().err


# -- the output folder --------------------------------------------------------------------------
def test_out_is_a_file(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    """--out naming an existing file is bad input too: one line, status 2, file untouched."""
    out = tmp_path / "out"
    out.write_text("keep me", encoding="utf-8")
    path = write(tmp_path, scenario_text())
    line = cli_error(capfd, ["run", str(path), "--out", str(out)])
    assert_contains(line, str(out))
    assert out.read_text(encoding="utf-8") == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "out"]


def test_out_below_a_file(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("", encoding="utf-8")
    path = write(tmp_path, scenario_text())
    line = cli_error(capfd, ["compare", str(path), "--out", str(blocker / "out")])
    assert_contains(line, str(blocker))


def test_failed_save_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                    capfd: pytest.CaptureFixture[str]) -> None:
    """A save that fails half-way removes its temporary file (atomic save)."""
    from spacerobot.runs import results

    def broken(file: object, **arrays: object) -> None:
        file.write(b"PK\x03\x04 partial")  # type: ignore[attr-defined]
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(results, "write_npz", broken)  # the writer of result.npz
    out = tmp_path / "out"
    path = write(tmp_path, scenario_text())
    line = cli_error(capfd, ["run", str(path), "--out", str(out)], out)
    assert_contains(line, str(out), "No space left on device")


# -- every SpaceRobotError class is one line ------------------------------------------------------
ERROR_FACTORIES: list[Callable[[], SpaceRobotError]] = [
    lambda: FrameNotFound("x", ["a", "b"], "task 'x'"),
    lambda: UnknownScenario("x", ["paper-1"]),
    lambda: SingularityError(1.25, 3e7, "arm1_ee", "arm1", 1e6),
    lambda: spacerobot.CompareError({"ignored": SingularityError(1.25, 3e7, "arm1_ee", "arm1",
                                                                 1e6)}),
]


@pytest.mark.parametrize("factory", ERROR_FACTORIES)
def test_error_messages_are_one_line(factory: Callable[[], SpaceRobotError]) -> None:
    assert_one_line(factory())


def _tight_limit_urdf(tmp_path: Path) -> Path:
    """The paper robot with arm1_joint1 limited to [-0.2, 1.2] rad (the plan goes to -0.42)."""
    source = builtin_models()["paper_dual_arm"].read_text(encoding="utf-8")
    head, rest = source.split('<joint name="arm1_joint1"', 1)
    joint, tail = rest.split("</joint>", 1)
    joint = re.sub(r'lower="[^"]+"', 'lower="-0.2"', joint, count=1)
    joint = re.sub(r'upper="[^"]+"', 'upper="1.2"', joint, count=1)
    urdf = tmp_path / "tight.urdf"
    text = head + '<joint name="arm1_joint1"' + joint + "</joint>" + tail
    urdf.write_text(text, encoding="utf-8")
    return urdf


def test_plan_leaving_joint_limits(tmp_path: Path, capfd: pytest.CaptureFixture[str],
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    urdf = _tight_limit_urdf(tmp_path)
    path = write(tmp_path, scenario_text(('robot = "paper_dual_arm"', f'robot = "{urdf}"'),
                                         fast=False))
    # the exception and the CLI's line from one run (run_error_and_exception)
    line, exc = run_error_and_exception(capfd, monkeypatch, path, tmp_path, "--dt", "0.01")
    assert isinstance(exc, spacerobot.JointLimitError), repr(exc)
    assert_one_line(exc)
    assert_contains(str(exc), str(path), "arm1_joint1", "[-0.2, 1.2]", "t = ")
    assert_contains(line, "arm1_joint1", "-0.2")
    # the check can be switched off explicitly
    relaxed_text = path.read_text().replace(
        'momentum = "considered"',
        'momentum = "considered"\nplanner = { check_joint_limits = false }', 1)
    relaxed = write(tmp_path, relaxed_text, name="relaxed.toml")
    result = spacerobot.run(relaxed, dt=0.01)
    assert result.q[:, 7].min() < -0.2
