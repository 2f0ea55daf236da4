"""The ``spacerobot`` command and the result-file contract.

Runs use dt = 0.01 s: accuracy is not the point here (the paper tests check it).
"""

from __future__ import annotations

import contextlib
import importlib
import io
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import spacerobot
from spacerobot import Result, ResultError, SpaceRobotError
from spacerobot.cli import main
from spacerobot.runs.results import REQUIRED_KEYS

DT = 0.01
N = 501  # 5 s at 0.01 s, both ends included
JOINTS = ["arm1_joint1", "arm1_joint2", "arm2_joint1", "arm2_joint2"]
EES = ["arm1_ee", "arm2_ee"]

# one process for the module: its result files (module fixtures) are made once
pytestmark = pytest.mark.xdist_group("cli-results")


def _main(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def run_considered(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("run") / "out"
    status, stdout, stderr = _main(["run", "paper-1", "--dt", str(DT), "--out", str(out)])
    assert status == 0, stderr
    assert stderr == ""
    return out, stdout


@pytest.fixture(scope="module")
def run_ignored(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("run") / "out"
    status, stdout, stderr = _main(["run", "paper-1", "--dt", str(DT), "--momentum", "ignored",
                                    "--out", str(out)])
    assert status == 0, stderr
    return out, stdout


@pytest.fixture(scope="module")
def compared(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    out = tmp_path_factory.mktemp("compare") / "out"
    status, stdout, stderr = _main(["compare", "paper-2", "--dt", str(DT), "--out", str(out)])
    assert status == 0, stderr
    return out, stdout


# -- scenarios / info ---------------------------------------------------------------------------
def test_scenarios_lists_the_builtins(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["scenarios"]) == 0
    lines = {line.split()[0]: line for line in capsys.readouterr().out.splitlines()}
    for n in (1, 2, 3):
        line = lines[f"paper-{n}"]
        assert f"Situation {n}" in line
        assert f"paper-{n}.toml" in line


def test_info_builtin_model(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["info", "paper_dual_arm"]) == 0
    out = capsys.readouterr().out
    assert "arms: 2" in out
    assert "total mass: 72.15 kg" in out
    assert "4 joints" in out
    assert "root link (satellite): satellite" in out
    for arm, ee in (("arm1", "arm1_ee"), ("arm2", "arm2_ee")):
        line = next(x for x in out.splitlines() if x.strip().startswith(f"{arm}:"))
        assert "2 DOF" in line
        assert f"end-effector (tip) {ee}" in line
        assert f"{arm}_joint1, {arm}_joint2" in line


def test_info_urdf_path(capsys: pytest.CaptureFixture[str]) -> None:
    urdf = Path(__file__).resolve().parents[2] / "models" / "paper_dual_arm" / "paper_dual_arm.urdf"
    assert main(["info", str(urdf)]) == 0
    out = capsys.readouterr().out
    assert str(urdf) in out
    assert "total mass: 72.15 kg" in out


# -- run: the result-file contract --------------------------------------------------------------
def test_run_prints_summary(run_considered: tuple[Path, str]) -> None:
    out, stdout = run_considered
    assert "considered" in stdout.splitlines()[0]
    assert "max |error| arm1_ee x [mm]" in stdout
    assert f"wrote {out / 'result.npz'}" in stdout


def test_run_writes_only_result_npz(run_considered: tuple[Path, str]) -> None:
    out, _ = run_considered
    assert sorted(p.name for p in out.iterdir()) == ["result.npz"]


def test_result_file_contract(run_considered: tuple[Path, str]) -> None:
    out, _ = run_considered
    path = out / "result.npz"
    with np.load(path, allow_pickle=False) as npz:  # no pickles in the file
        raw = {k: npz[k] for k in npz.files}
    assert set(REQUIRED_KEYS) <= set(raw)
    shapes = {
        "t": (N,), "q": (N, 11), "v": (N, 10), "a": (N, 10), "tau": (N, 4),
        "joint_names": (4,), "ee_names": (2,),
        "ee_desired": (N, 2, 3), "ee_planned": (N, 2, 3), "ee_simulated": (N, 2, 3),
        "q_simulated": (N, 11), "momentum": (N, 6), "base_residual": (N, 6), "meta": (),
    }
    assert set(shapes) == set(REQUIRED_KEYS)
    for key, shape in shapes.items():
        assert raw[key].shape == shape, key
    for key in set(shapes) - {"joint_names", "ee_names", "meta"}:
        assert raw[key].dtype == np.float64, key
        assert np.isfinite(raw[key]).all(), key
    assert raw["joint_names"].tolist() == JOINTS
    assert raw["ee_names"].tolist() == EES
    assert raw["t"][0] == 0.0
    assert raw["t"][-1] == pytest.approx(5.0, abs=1e-12)
    assert np.allclose(np.diff(raw["t"]), DT, rtol=0, atol=1e-12)
    meta = json.loads(str(raw["meta"]))
    assert {"scenario", "momentum", "dt", "versions"} <= set(meta)
    assert meta["momentum"] == "considered"
    assert meta["dt"] == DT
    assert meta["scenario"]["name"] == "paper-1"
    assert {"spacerobot", "pinocchio", "numpy", "python"} <= set(meta["versions"])
    assert meta["versions"]["spacerobot"] == spacerobot.__version__


def test_result_load_reads_the_file(run_considered: tuple[Path, str]) -> None:
    out, _ = run_considered
    for where in (out, out / "result.npz", str(out / "result.npz")):
        result = Result.load(where)
        assert set(REQUIRED_KEYS) - {"meta"} <= set(result.arrays)
        assert result.mode == "considered"
        assert result.meta["dt"] == DT
        assert result.q.shape == (N, 11)
        assert result.ee_names.tolist() == EES
    summary = Result.load(out).summary()
    assert set(summary["ee_error_mm"]) == set(EES)


def test_run_momentum_ignored_in_meta(run_ignored: tuple[Path, str]) -> None:
    out, stdout = run_ignored
    result = Result.load(out)
    assert result.mode == "ignored"
    assert result.meta["momentum"] == "ignored"
    assert result.meta["scenario"]["momentum"] == "ignored"
    assert result.meta["dt"] == DT
    assert result.meta["scenario"]["dt"] == DT
    assert "ignored" in stdout.splitlines()[0]


def test_momentum_modes_differ(run_considered: tuple[Path, str],
                               run_ignored: tuple[Path, str]) -> None:
    considered, ignored = Result.load(run_considered[0]), Result.load(run_ignored[0])
    # ignoring the satellite's load needs a thruster wrench; considering it does not
    assert np.abs(considered.base_residual).max() < 1e-6
    assert np.abs(ignored.base_residual).max() > 1e-2


def test_result_file_permissions_follow_umask(run_considered: tuple[Path, str]) -> None:
    """result.npz is an ordinary file: mode 0666 minus the umask, like `open()` makes."""
    mask = os.umask(0)
    os.umask(mask)
    mode = (run_considered[0] / "result.npz").stat().st_mode & 0o777
    assert mode == 0o666 & ~mask, oct(mode)


# -- compare ------------------------------------------------------------------------------------
def test_compare_writes_both_modes(compared: tuple[Path, str]) -> None:
    out, stdout = compared
    assert sorted(p.name for p in out.iterdir()) == ["considered", "ignored"]
    for mode in ("ignored", "considered"):
        assert sorted(p.name for p in (out / mode).iterdir()) == ["result.npz"]
        result = Result.load(out / mode)
        assert result.mode == mode
        assert result.meta["dt"] == DT
        assert result.t.shape == (N,)
        assert f"wrote {out / mode / 'result.npz'}" in stdout


def test_compare_prints_both_columns(compared: tuple[Path, str]) -> None:
    _, stdout = compared
    lines = stdout.splitlines()
    assert lines[0].startswith("paper-2: Situation 2")
    header = lines[1].split()
    assert header == ["ignored", "considered"]
    row = next(line for line in lines if line.startswith("max |error| arm1_ee x [mm]"))
    assert len(row[len("max |error| arm1_ee x [mm]"):].split()) == 2


# -- the console script ---------------------------------------------------------------------------
def test_module_help() -> None:
    proc = subprocess.run([sys.executable, "-m", "spacerobot.cli", "--help"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    for command in ("run", "compare", "scenarios", "info"):
        assert command in proc.stdout


def test_console_script() -> None:
    exe = shutil.which("spacerobot") or shutil.which(
        "spacerobot", path=sysconfig.get_path("scripts"))
    assert exe is not None, "the console script 'spacerobot' is not installed"
    proc = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: spacerobot")
    proc = subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"spacerobot {spacerobot.__version__}"


def test_console_script_error_is_one_line(tmp_path: Path) -> None:
    """In a real process (C-level output included): one line, status 2, nothing written."""
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "spacerobot.cli", "run", "paper-9",
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1
    assert proc.stderr.startswith("spacerobot: error: scenario 'paper-9'")
    assert not out.exists()


# -- the public API -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", spacerobot.__all__)
def test_public_name_imports(name: str) -> None:
    module = importlib.import_module("spacerobot")
    assert hasattr(module, name), name
    namespace: dict[str, object] = {}
    exec(f"from spacerobot import {name}", namespace)  # noqa: S102
    assert namespace[name] is getattr(module, name)


def test_all_is_complete_and_unique() -> None:
    assert len(set(spacerobot.__all__)) == len(spacerobot.__all__)
    errors = [n for n in spacerobot.__all__ if n.endswith(("Error", "NotFound", "Scenario"))
              and isinstance(getattr(spacerobot, n), type)
              and issubclass(getattr(spacerobot, n), Exception)]
    assert len(errors) >= 8
    for name in errors:
        assert issubclass(getattr(spacerobot, name), SpaceRobotError), name


# -- Result.load rejects what is not a result -----------------------------------------------------
@pytest.fixture(scope="module")
def good_arrays(run_considered: tuple[Path, str]) -> dict[str, np.ndarray]:
    with np.load(run_considered[0] / "result.npz", allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def _rejects(path: Path, *parts: str) -> None:
    with pytest.raises(ResultError) as info:
        Result.load(path)
    message = str(info.value)
    assert "\n" not in message
    assert str(path) in message
    for part in parts:
        assert part in message, message


def test_load_rejects_random_bytes(tmp_path: Path) -> None:
    path = tmp_path / "result.npz"
    path.write_bytes(np.random.default_rng(0).bytes(4096))
    _rejects(path)


def test_load_rejects_text(tmp_path: Path) -> None:
    path = tmp_path / "result.npz"
    path.write_text("t,q\n0,1\n", encoding="utf-8")
    _rejects(path)


def test_load_rejects_empty_file(tmp_path: Path) -> None:
    path = tmp_path / "result.npz"
    path.write_bytes(b"")
    _rejects(path)


def test_load_rejects_npy(tmp_path: Path) -> None:
    path = tmp_path / "result.npy"
    np.save(path, np.arange(10.0))
    _rejects(path)


def test_load_rejects_missing_file(tmp_path: Path) -> None:
    _rejects(tmp_path / "nothing.npz", "not found")
    _rejects(tmp_path, "not found")  # a folder without result.npz


@pytest.mark.parametrize("key", ["tau", "meta", "ee_simulated"])
def test_load_rejects_missing_key(key: str, tmp_path: Path,
                                  good_arrays: dict[str, np.ndarray]) -> None:
    path = tmp_path / "result.npz"
    np.savez(path, **{k: v for k, v in good_arrays.items() if k != key})
    _rejects(path, key)


def test_load_rejects_meta_not_json(tmp_path: Path, good_arrays: dict[str, np.ndarray]) -> None:
    path = tmp_path / "result.npz"
    np.savez(path, **dict(good_arrays, meta=np.array("{not json")))
    _rejects(path, "meta")


def test_load_rejects_meta_not_an_object(tmp_path: Path,
                                         good_arrays: dict[str, np.ndarray]) -> None:
    path = tmp_path / "result.npz"
    np.savez(path, **dict(good_arrays, meta=np.array("[1, 2, 3]")))
    _rejects(path, "meta")


def test_load_rejects_pickled_arrays(tmp_path: Path, good_arrays: dict[str, np.ndarray]) -> None:
    path = tmp_path / "result.npz"
    np.savez(path, **dict(good_arrays, tau=np.array([{"a": 1}], dtype=object)))
    _rejects(path)


def test_compare_into_a_closed_pipe_keeps_both_results(tmp_path):
    """`spacerobot compare ... | head -2`: both result files, no traceback."""
    import subprocess
    import sys

    out = tmp_path / "piped"
    cmd = (f"{sys.executable} -m spacerobot.cli compare paper-1 --dt 0.01 --out {out} "
           "| head -n 1 > /dev/null")
    done = subprocess.run(["bash", "-c", f"set -o pipefail; {cmd}"], capture_output=True,
                          text=True, timeout=120)
    assert "Traceback" not in done.stderr
    assert (out / "ignored" / "result.npz").is_file()
    assert (out / "considered" / "result.npz").is_file()
