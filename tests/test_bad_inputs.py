"""Hostile inputs of issue 15 (items 9-12): each one a one-line error, exit status 2, no file.

Every command runs in a child process with a time limit, so that a hang or a runaway
allocation fails the test instead of stalling the suite (one child for the module, which
runs the commands one after the other with ``spacerobot.cli.main`` and its output
captured at the file-descriptor level, C libraries' included; a hang kills it and the next
command gets a fresh one; each command in a fresh interpreter cost ~1.5 s of imports, 28
times): a dt longer than the
duration, TOML nested 5000 deep, a 2000-link URDF, result files that break the contract,
mimic joints, inverted joint limits, CSV cells Python's ``float`` reads but a CSV should not
hold, two tasks on one frame, Python arguments of the wrong type, a load table outside the
scenario's folder, a foreign ``Host`` at the live viewer, and planner errors that must name
the scenario file.
"""

from __future__ import annotations

import base64
import json
import os
import re
import select
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import spacerobot as sr
from spacerobot._validate import tomllib
from spacerobot.inputs.scenario import scenario_from_dict
from spacerobot.runs.results import write_npz

SCENARIOS = Path(sr.__file__).resolve().parent / "scenarios"
PAPER2 = (SCENARIOS / "paper-2.toml").read_text(encoding="utf-8")
#: Child processes import this checkout's spacerobot.
ENV = dict(os.environ, PYTHONPATH=str(Path(sr.__file__).resolve().parents[1]))
#: Longest a child command may take [s]: each takes ~1-3 s; a hang fails the test.
LIMIT = 120

#: A small scenario that runs in a fraction of a second (paper-2, 0.1 s in fixed steps).
TINY = """\
robot = "paper_dual_arm"
duration = 0.1
dt = 0.05
[initial]
ik_seed = [0.5, -1.0, -0.5, 1.0]
[[tasks]]
frame = "arm1_ee"
trajectory = { type = "line", start = [1.3, 0.7, 0.0], end = [1.3, 0.69, 0.0], t_accel = 0.05, \
t_cruise = 0.0, t_decel = 0.05 }
[[tasks]]
frame = "arm2_ee"
trajectory = { type = "hold", position = [1.2, -0.4, 0.0] }
[[loads]]
name = "push"
frame = "satellite"
force = [0.1, 0.0, 0.0]
[planner]
fixed_step = true
"""


def files_under(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if not p.is_dir()] if folder.exists() else []


#: The child's loop: one JSON request per line on stdin ({"argv", "cwd"}), one JSON answer
#: per line ({"status", "stdout", "stderr"}) on what was its stdout; fds 1 and 2 go to files
#: during a command, so that what C libraries print is captured too.
DRIVER = r"""
import json, os, sys, tempfile, traceback
from spacerobot.cli import main
answers = os.fdopen(os.dup(1), "w", encoding="utf-8")
home = os.getcwd()
for request in sys.stdin:
    job = json.loads(request)
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = os.dup(1), os.dup(2)
        os.dup2(out.fileno(), 1)
        os.dup2(err.fileno(), 2)
        try:
            os.chdir(job["cwd"] or home)
            status = main(job["argv"])
        except SystemExit as exc:  # argparse's errors
            status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except BaseException:  # as an interpreter would end on it
            traceback.print_exc()
            status = 1
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])
            os.chdir(home)
        out.seek(0)
        err.seek(0)
        answer = {"status": status, "stdout": out.read().decode("utf-8", "replace"),
                  "stderr": err.read().decode("utf-8", "replace")}
    answers.write(json.dumps(answer) + "\n")
    answers.flush()
"""


class _Child:
    """The child process that runs this module's commands (started on first use)."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen[str] | None = None

    def run(self, argv: list[str], cwd: Path | None) -> subprocess.CompletedProcess[str]:
        if self.proc is None or self.proc.poll() is not None:
            self.close()
            self.proc = subprocess.Popen([sys.executable, "-c", DRIVER], env=ENV,
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=subprocess.PIPE, text=True, encoding="utf-8")
        proc = self.proc
        assert proc.stdin is not None and proc.stdout is not None
        proc.stdin.write(json.dumps({"argv": argv, "cwd": None if cwd is None else str(cwd)})
                         + "\n")
        proc.stdin.flush()
        if not select.select([proc.stdout], [], [], LIMIT)[0]:
            self.close()
            raise AssertionError(f"spacerobot {' '.join(argv)}: no answer within {LIMIT} s")
        line = proc.stdout.readline()
        if not line:  # the child ended (a crash): what an interpreter of its own would show
            _, err = proc.communicate(timeout=LIMIT)
            self.proc = None
            return subprocess.CompletedProcess(argv, proc.returncode, "", err)
        answer = json.loads(line)
        return subprocess.CompletedProcess(argv, answer["status"], answer["stdout"],
                                           answer["stderr"])

    def close(self) -> None:
        if self.proc is not None:
            self.proc.kill()
            self.proc.communicate(timeout=LIMIT)
            self.proc = None


CHILD = _Child()
# one test process for the module: one child (its imports) for all its commands
pytestmark = pytest.mark.xdist_group("bad-inputs-child")


@pytest.fixture(scope="module", autouse=True)
def _child_ends_with_the_module() -> Iterator[None]:
    yield
    CHILD.close()


def cli(*argv: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """``spacerobot ARGV`` in the child process (time limit :data:`LIMIT`)."""
    return CHILD.run([str(a) for a in argv], cwd)


def one_error(proc: subprocess.CompletedProcess[str], *parts: str,
              out: Path | None = None) -> str:
    """Exit status 2, exactly one ``spacerobot: error:`` line containing ``parts``, no file."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    lines = [line for line in proc.stderr.splitlines()
             if not line.startswith("spacerobot: warning: ")]
    assert len(lines) == 1 and lines[0].startswith("spacerobot: error: "), proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr
    for part in parts:
        assert part in lines[0], f"{part!r} not in {lines[0]!r}"
    if out is not None:
        assert files_under(out) == [], files_under(out)
    return lines[0]


def write(folder: Path, name: str, text: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


# -- 9: dt beyond the duration, deep nesting, huge robots --------------------------------------
def test_dt_longer_than_the_duration_is_an_input_error(tmp_path: Path) -> None:
    out = tmp_path / "out"
    one_error(cli("run", "paper-2", "--dt", "1e10", "--out", out),
              "paper-2.toml: dt (option): dt = 1e+10 s is longer than the duration 5 s", out=out)
    path = write(tmp_path, "s.toml", PAPER2.replace("dt = 0.001 ", "dt = 1e300 "))
    one_error(cli("run", path, "--out", out), "s.toml: dt: dt = 1e+300 s is longer than the "
              "duration 5 s", out=out)
    with pytest.raises(sr.ScenarioError, match="longer than the duration"):
        sr.run("paper-2", dt=1e10)


def test_dt_longer_than_the_duration_in_a_study_is_an_input_error(tmp_path: Path) -> None:
    base = write(tmp_path, "tiny.toml", TINY)
    study = write(tmp_path, "study.toml", f'base = "{base.name}"\n[grid]\ndt = [0.05, 1e300]\n')
    out = tmp_path / "out"
    one_error(cli("batch", study, "--out", out, "--workers", "1"),
              "study.toml: run 1 (dt=1e+300)", "longer than the duration", out=out)
    study = write(tmp_path, "set.toml", f'base = "{base.name}"\n[set]\ndt = 1e10\n'
                  '[grid]\nmomentum = ["ignored", "considered"]\n')
    one_error(cli("batch", study, "--out", out, "--workers", "1"), "set.toml: base after [set]",
              "longer than the duration", out=out)


@pytest.mark.parametrize("kind", ["scenario", "study"])
@pytest.mark.parametrize("nesting", ["array", "inline table", "dotted keys"])
def test_toml_nested_5000_deep_is_refused_before_parsing(tmp_path: Path, kind: str,
                                                         nesting: str) -> None:
    deep = {"array": "x = " + "[" * 5000 + "]" * 5000,
            "inline table": "x = " + "{ a = " * 5000 + "1" + " }" * 5000,
            "dotted keys": "x." + ".".join(["a"] * 5000) + " = 1"}[nesting]
    rest = TINY if kind == "scenario" else 'base = "paper-2"\n'
    path = write(tmp_path, f"{kind}.toml", deep + "\n" + rest)
    out = tmp_path / "out"
    argv = ("run", path, "--out", out) if kind == "scenario" else ("batch", path, "--out", out)
    where = "line 1: " if nesting != "dotted keys" else "x: "
    one_error(cli(*argv), f"{kind}.toml: {where}arrays and tables nested deeper than 64 levels",
              out=out)


def test_nesting_of_python_tables_is_refused_too() -> None:
    table: dict = {"robot": "paper_dual_arm", "duration": 1.0, "tasks": []}
    node = table
    for _ in range(5000):
        node["x"] = {}
        node = node["x"]
    with pytest.raises(sr.ScenarioError, match="scenario: x: arrays and tables nested deeper"):
        scenario_from_dict(table)
    loop: dict = {"base": "paper-2"}
    loop["set"] = {"again": loop}  # a cycle: as deep as the walk goes
    with pytest.raises(sr.StudyError, match="study: set: arrays and tables nested deeper"):
        sr.study_from_dict(loop)


def chain_urdf(links: int) -> str:
    """A satellite and a chain of ``links`` revolute links."""
    inertial = ('<inertial><mass value="{m}"/><inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" '
                'ixz="0" iyz="0"/></inertial>')
    parts = ['<robot name="chain">',
             f'<link name="sat">{inertial.format(m=100, i=10)}</link>']
    parent = "sat"
    for k in range(links):
        parts.append(f'<link name="l{k}">{inertial.format(m=1, i=0.1)}</link>')
        parts.append(f'<joint name="j{k}" type="revolute"><parent link="{parent}"/>'
                     f'<child link="l{k}"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>'
                     '<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>')
        parent = f"l{k}"
    return "\n".join(parts + ["</robot>"])


@pytest.mark.parametrize(("links", "message"), [
    (2000, "2001 links; robots of at most 1000 links are loaded"),
    (200, "200 revolute, continuous or prismatic joints; robots of at most 128 are loaded"),
])
def test_huge_urdfs_hit_a_documented_limit(tmp_path: Path, links: int, message: str) -> None:
    path = write(tmp_path, "chain.urdf", chain_urdf(links))
    one_error(cli("info", path), f"chain.urdf: {message}")


def test_a_huge_description_file_is_not_read(tmp_path: Path) -> None:
    from spacerobot.model.description import MAX_DESCRIPTION_BYTES

    path = tmp_path / "big.urdf"
    with open(path, "wb") as fh:  # a sparse file: its size without its bytes
        fh.truncate(MAX_DESCRIPTION_BYTES + 1)
    one_error(cli("info", path), "big.urdf: 16.0 MB; robot descriptions of at most 16 MB")


# -- 10: result files against the contract -----------------------------------------------------
@pytest.fixture(scope="module")
def good_result(tmp_path_factory: pytest.TempPathFactory) -> dict[str, np.ndarray]:
    folder = tmp_path_factory.mktemp("good")
    result = sr.run(scenario_from_dict(tomllib.loads(TINY)))
    return dict(np.load(result.save(folder)))


def _with(good: dict[str, np.ndarray], path: Path, edit_meta: object = None,
          **changes: object) -> Path:
    arrays = dict(good)
    if edit_meta is not None:
        arrays["meta"] = np.array(json.dumps(edit_meta(json.loads(str(good["meta"])))))
    for key, value in changes.items():
        if value is None:
            arrays.pop(key)
        else:
            arrays[key] = value
    write_npz(path, **arrays)
    return path


def _scenario(**changes: object):
    return lambda m: {**m, "scenario": {**m["scenario"], **changes}}


BAD_RESULTS = {
    "1-D q": (lambda g: {"q": g["q"][:, 0]}, "key 'q': expected 2 dimensions, got shape (3,)"),
    "1-D q_simulated": (lambda g: {"q_simulated": g["q_simulated"][:, 0]},
                        "key 'q_simulated': expected 2 dimensions"),
    "string t": (lambda g: {"t": np.array(["a", "b", "c"])},
                 "key 't': expected numbers, got dtype <U1"),
    "scalar t": (lambda g: {"t": np.array(1.0)}, "key 't': expected 1 dimension, got shape ()"),
    "2-D t": (lambda g: {"t": g["t"][:, None]}, "key 't': expected 1 dimension, got shape (3, 1)"),
    "constant t": (lambda g: {"t": np.zeros(3)},
                   "key 't': not strictly increasing: t[1] = 0 s is not after t[0] = 0 s"),
    "decreasing t": (lambda g: {"t": g["t"][::-1].copy()}, "key 't': not strictly increasing"),
    "1-D ee_desired": (lambda g: {"ee_desired": g["ee_desired"][:, 0, 0]},
                       "key 'ee_desired': expected 3 dimensions, got shape (3,)"),
    "ee_desired (N,k,2)": (lambda g: {"ee_desired": g["ee_desired"][:, :, :2]},
                           "key 'ee_desired': expected shape (N, k, 3) = (3, 2, 3), got (3, 2, 2)"),
    "all-NaN q_simulated": (lambda g: {"q_simulated": np.full_like(g["q_simulated"], np.nan)},
                            "key 'q_simulated': non-finite value at index (0, 0) (33 of 33)"),
    "no unit quaternion": (lambda g: {"q": np.where(np.arange(11) == 6, 0.0, g["q"])},
                           "key 'q': row 0: base quaternion (columns 3..6) of norm 0"),
    "tau of another size": (lambda g: {"tau": g["tau"][:, :3]},
                            "key 'tau': expected shape (N, nj) = (3, 4), got (3, 3)"),
    "missing key": (lambda g: {"momentum": None}, "missing keys: momentum"),
    "meta.scenario a string": (lambda g: {"edit_meta": lambda m: {**m, "scenario": "paper-2"}},
                               "meta.scenario: expected a table, got 'paper-2'"),
    "loads = 5": (lambda g: {"edit_meta": _scenario(loads=5)},
                  "meta.scenario.loads: expected a list of tables, got 5"),
    "a load without frame": (lambda g: {"edit_meta": _scenario(loads=[{"force": [1, 0, 0]}])},
                             "meta.scenario.loads[0].frame: missing or not a string"),
    "meta not JSON text": (lambda g: {"meta": np.zeros(3)}, "key 'meta': expected a JSON string"),
}


@pytest.fixture(scope="module")
def bad_results(tmp_path_factory: pytest.TempPathFactory, good_result: dict[str, np.ndarray]
                ) -> dict[str, tuple[Path, Path, int, str]]:
    """Per case: the file, its HTML target, and the exit status and stderr of ``spacerobot
    view FILE --html PAGE``, run in the child process (time limit :data:`LIMIT` each)."""
    folder = tmp_path_factory.mktemp("bad")
    out = {}
    for k, (case, (make, _)) in enumerate(sorted(BAD_RESULTS.items())):
        path = _with(good_result, folder / f"{k}.npz", **make(good_result))
        html = folder / f"{k}.html"
        proc = cli("view", path, "--html", html)
        out[case] = (path, html, proc.returncode, proc.stderr)
    return out


@pytest.mark.parametrize("case", sorted(BAD_RESULTS))
def test_view_refuses_a_result_file_that_breaks_the_contract(
        bad_results: dict[str, tuple[Path, Path, int, str]], case: str) -> None:
    path, html, status, stderr = bad_results[case]
    message = BAD_RESULTS[case][1]
    with pytest.raises(sr.ResultError) as info:
        sr.Result.load(path)
    assert str(info.value).startswith(f"{path}: ") and "\n" not in str(info.value)
    assert message in str(info.value)
    one_error(subprocess.CompletedProcess([], status, "", stderr), message)
    assert not html.exists()


def test_the_contract_accepts_the_files_spacerobot_writes(
        tmp_path: Path, good_result: dict[str, np.ndarray]) -> None:
    from spacerobot.motion.loads import EXPRESSED_IN
    from spacerobot.runs.contract import EXPRESSED_IN as CONTRACT_EXPRESSED_IN

    assert CONTRACT_EXPRESSED_IN == EXPRESSED_IN
    path = _with(good_result, tmp_path / "result.npz")
    result = sr.Result.load(path)
    assert result.arrays["q"].shape == (3, 11)
    proc = cli("view", path, "--html", tmp_path / "page.html")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "page.html").stat().st_size > 10_000


# -- 11: mimic joints, limits, CSV numbers, repeated frames, Python argument types ----------------
PAPER_URDF = (Path(sr.__file__).resolve().parents[1] / "models" / "paper_dual_arm"
              / "paper_dual_arm.urdf").read_text(encoding="utf-8")


def _finger(name: str, mimic: str = "") -> str:
    return (f'<link name="{name}"><inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" '
            f'izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            f'<joint name="{name}_joint" type="prismatic"><parent link="arm1_link2"/>'
            f'<child link="{name}"/><origin xyz="0.6 0 0"/><axis xyz="0 1 0"/>'
            f'<limit lower="0" upper="0.04" effort="10" velocity="0.1"/>{mimic}</joint>')


def test_mimic_joints_are_fixed_with_a_warning_and_refused_in_strict_mode(tmp_path: Path) -> None:
    """A gripper whose second finger mimics the first (as panda's, baxter's): both fixed."""
    gripper = _finger("finger1") + _finger("finger2", '<mimic joint="finger1_joint"/>')
    path = write(tmp_path, "mimic.urdf", PAPER_URDF.replace("</robot>", gripper + "</robot>"))
    with pytest.warns(sr.SpaceRobotWarning, match="joint 'finger2_joint' .*mimics joint "
                                                  "'finger1_joint'.*both fixed at 0"):
        robot = sr.load_robot(path)
    assert robot.joint_names == sr.load_robot("paper_dual_arm").joint_names
    one_error(cli("info", path, "--strict"), "mimic.urdf: joint 'finger2_joint' (line ",
              "mimics joint 'finger1_joint' (spacerobot couples no joints); fix: make both "
              "fixed, or remove the <mimic>")
    path.write_text(PAPER_URDF.replace("</robot>", _finger("finger2", '<mimic joint="nope"/>')
                                       + "</robot>"), encoding="utf-8")
    with pytest.warns(sr.SpaceRobotWarning, match="joint 'finger2_joint' .*mimics joint "
                                                  "'nope', which is not in the file: fixed"):
        assert sr.load_robot(path).nj == 4


def test_joint_limits_with_lower_above_upper_are_refused(tmp_path: Path) -> None:
    text = PAPER_URDF.replace('<limit lower="-3.14159265" upper="3.14159265"',
                              '<limit lower="1.0" upper="-1.0"', 1)
    path = write(tmp_path, "limits.urdf", text)
    for strict in (False, True):
        with pytest.raises(sr.ModelError, match="joint 'arm1_joint1' .*lower is above upper"):
            sr.load_robot(path, strict=strict)
    one_error(cli("info", path), "limits.urdf: joint 'arm1_joint1' (line ",
              '<limit lower="1.0" upper="-1.0">: lower is above upper; fix: swap them')


@pytest.mark.parametrize("cell", ["1_0", "infinity", "١", "0x10", "1e", "nan"])
def test_csv_cells_are_decimal_numbers_only(tmp_path: Path, cell: str) -> None:
    write(tmp_path, "push.csv", f"t,x,y,z\n0,{cell},0,0\n1,0,0,0\n")
    path = write(tmp_path, "s.toml", TINY.replace(
        "force = [0.1, 0.0, 0.0]", 'force = { type = "table", file = "push.csv" }'))
    out = tmp_path / "out"
    one_error(cli("run", path, "--out", out), "s.toml: loads[0].force.file: ",
              f"push.csv: line 2, column 'x': {cell!r} is not a finite number", out=out)


def test_two_tasks_on_one_frame_are_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "s.toml", TINY.replace('frame = "arm2_ee"', 'frame = "arm1_ee"'))
    out = tmp_path / "out"
    one_error(cli("run", path, "--out", out), "s.toml: tasks[1].frame: 'arm1_ee' is the frame "
              "of tasks[0] too; give each end-effector one task", out=out)


def _one_line(error: pytest.ExceptionInfo[sr.SpaceRobotError], *parts: str) -> None:
    text = str(error.value)
    assert "\n" not in text
    for part in parts:
        assert part in text, f"{part!r} not in {text!r}"


def test_python_arguments_of_the_wrong_type() -> None:
    with pytest.raises(sr.ScenarioError) as info:
        sr.run_many("paper-2")
    _one_line(info, "scenarios: expected a list of scenarios", "got 'paper-2'")
    results = sr.run_many([5])
    assert isinstance(results[0], sr.ScenarioError) and "got 5" in str(results[0])
    with pytest.raises(sr.ScenarioError) as info:
        sr.EndEffectorTask("arm1_ee", trajectory="line")
    _one_line(info, "task 'arm1_ee': trajectory must be a Trajectory", "got 'line'")
    with pytest.raises(sr.ScenarioError) as info:
        sr.EndEffectorTask(3, sr.Hold([1.0, 0.0, 0.0]))
    _one_line(info, "task: frame must be a frame name", "got 3")
    with pytest.raises(sr.ScenarioError) as info:
        sr.Load("satellite", name=5)
    _one_line(info, "load: name must be a string, got 5")
    with pytest.raises(sr.ScenarioError) as info:
        sr.Load("satellite", force="strong")
    _one_line(info, "load on 'satellite': force: expected 3 numbers, got 'strong'")
    with pytest.raises(sr.MountError) as info:
        sr.BoxSatellite("heavy", [1.0, 1.0, 1.0])
    _one_line(info, "satellite box: mass must be a number [kg], got 'heavy'")
    with pytest.raises(sr.MountError) as info:
        sr.BoxSatellite(10.0, [1.0, -1.0, 1.0])
    _one_line(info, "satellite box: size must be 3 finite numbers > 0")


def test_configuration_takes_rotations_only() -> None:
    robot = sr.load_robot("paper_dual_arm")
    for rotation, what in ((np.zeros((3, 3)), "R^T R - I up to 1"),
                           (np.diag([1.0, 1.0, -1.0]), "a reflection")):
        with pytest.raises(sr.ScenarioError) as info:
            robot.configuration(base_rotation=rotation)
        _one_line(info, "configuration: base_rotation: not a rotation matrix", what)
    with pytest.raises(sr.ScenarioError) as info:
        robot.configuration(base_rotation=np.eye(2))
    _one_line(info, "expected a 3x3 rotation matrix, got shape (2, 2)")
    with pytest.raises(sr.ScenarioError) as info:
        robot.configuration(joints=[0.0, 1.0])
    _one_line(info, "configuration: joints: expected 4 finite numbers (arm1_joint1")
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90° about z
    q = robot.configuration(base_rotation=turn)
    assert np.allclose(q[3:7], [0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)])


# -- 12: files outside the scenario's folder, the viewer's Host, located planner errors ----------
def test_a_table_outside_the_scenarios_folder_is_named_not_quoted(tmp_path: Path) -> None:
    secret = write(tmp_path / "elsewhere", "secret.csv",
                   "SECRET-HEADER,token\n0,SECRET-CELL,0,0\n")
    scenario = write(tmp_path / "scenarios" / "a" / "b", "s.toml", TINY.replace(
        "force = [0.1, 0.0, 0.0]", 'force = { type = "table", file = "../../../elsewhere/'
        'secret.csv" }'))
    out = tmp_path / "out"
    line = one_error(cli("run", scenario, "--out", out), f"{secret}: line 1: the header is not "
                     "t,x,y,z (outside the scenario's folder: its content is not shown)", out=out)
    assert "SECRET" not in line and "token" not in line
    secret.write_text("t,x,y,z\n0,SECRET-CELL,0,0\n1,0,0,0\n", encoding="utf-8")
    line = one_error(cli("run", scenario, "--out", out), "line 2, column 'x': the cell is not a "
                     "finite number", out=out)
    assert "SECRET" not in line
    passwd = Path("/etc/passwd")
    if passwd.is_file():
        scenario.write_text(TINY.replace("force = [0.1, 0.0, 0.0]", 'force = { type = "table", '
                                         'file = "../../../../../../../../../../etc/passwd" }'))
        line = one_error(cli("run", scenario, "--out", out), "/etc/passwd: line ", out=out)
        first = passwd.read_text(errors="replace").splitlines()[0]
        assert first.split(":")[0] not in line.split("/etc/passwd")[1]


def _handshake(port: int, host: str, origin: str | None = None) -> str:
    """The status line of a websocket handshake with these headers."""
    key = base64.b64encode(os.urandom(16)).decode()
    lines = ["GET / HTTP/1.1", f"Host: {host}", "Upgrade: websocket", "Connection: Upgrade",
             f"Sec-WebSocket-Key: {key}", "Sec-WebSocket-Version: 13"]
    if origin is not None:
        lines.append(f"Origin: {origin}")
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        return s.recv(200).split(b"\r\n")[0].decode()


def test_the_live_viewer_checks_host_as_well_as_origin() -> None:
    from spacerobot.viz.viewer import start_server, stop_server

    proc, _, web_url = start_server()
    try:
        port = int(re.search(r":(\d+)/", web_url).group(1))
        for host in (f"127.0.0.1:{port}", f"localhost:{port}"):
            assert " 101 " in _handshake(port, host)
            assert " 101 " in _handshake(port, host, f"http://{host}")
        # DNS rebinding: a foreign name that resolves to 127.0.0.1, its page as the origin
        assert " 403 " in _handshake(port, f"evil.example:{port}")
        assert " 403 " in _handshake(port, f"evil.example:{port}", f"http://evil.example:{port}")
        assert " 403 " in _handshake(port, f"127.0.0.1:{port}", "http://evil.example")
        assert " 403 " in _handshake(port, f"127.0.0.1:{port + 1}")
    finally:
        stop_server(proc)


def test_planner_errors_name_the_scenario_file(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    from spacerobot.runs import pipeline

    path = write(tmp_path, "s.toml", TINY + "max_condition = 2.0\n")
    out = tmp_path / "out"
    one_error(cli("run", path, "--out", out), f"spacerobot: error: {path.resolve()}: task "
              "singular at t = 0.0000 s", out=out)

    def blow_up(*args: object, **kwargs: object) -> None:
        raise sr.NonFiniteError("non-finite state in the plan after t = 0.0000 s")

    monkeypatch.setattr(pipeline, "_run_one", blow_up)
    with pytest.raises(sr.NonFiniteError) as info:
        sr.run(path)
    assert str(info.value) == (f"{path.resolve()}: non-finite state in the plan after "
                               "t = 0.0000 s")
    monkeypatch.setattr(pipeline, "_run_together",
                        lambda setups: [sr.NonFiniteError("non-finite state in the replay")
                                        for _ in setups])
    (error,) = sr.run_many([path])
    assert str(error) == f"{path.resolve()}: non-finite state in the replay"
