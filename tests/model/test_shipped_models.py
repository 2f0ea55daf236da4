"""The models made with `spacerobot mount` (dual_panda, tri_arm): they load, their mass and
CoM match the URDF's inertials summed independently (yourdfpy forward kinematics), their
scenarios plan and replay with the momentum considered, the momentum-ignored plan misses by
centimetres, and re-running the README's command reproduces the committed URDF byte for
byte."""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np
import pytest
import yourdfpy

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.model.robot import builtin_models

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
SHIPPED = {"dual_panda": "dual-panda", "tri_arm": "tri-arm"}  # model -> its scenario

# one process for the module: each model's compare (module fixture) is run once
pytestmark = pytest.mark.xdist_group("shipped-models")


@pytest.fixture(scope="module")
def compares() -> dict[str, dict[str, sr.Result]]:
    """``sr.compare`` of each model's scenario, run on first use (the module's tests only
    read the results)."""
    return {}


def _compare(compares: dict[str, dict[str, sr.Result]], model: str) -> dict[str, sr.Result]:
    if model not in compares:
        compares[model] = sr.compare(SHIPPED[model])  # the scenario's own dt (0.01 s), 4 s
    return compares[model]


@pytest.fixture(scope="module", params=sorted(SHIPPED))
def compared(request: pytest.FixtureRequest, compares: dict[str, dict[str, sr.Result]]
             ) -> tuple[str, dict[str, sr.Result]]:
    model = request.param
    return model, _compare(compares, model)


def _tracked_error(result: sr.Result) -> np.ndarray:
    """Largest |replay - reference| per end-effector over its tracked position axes [m]."""
    err = np.abs(result.ee_simulated - result.ee_desired)
    axes = result.task_axes[:, :3]
    return np.array([err[:, i, axes[i]].max() for i in range(err.shape[1])])


def test_momentum_considered_tracks(compared: tuple[str, dict[str, sr.Result]]) -> None:
    model, results = compared
    result = results["considered"]
    assert result.meta["robot"] == str(builtin_models()[model].resolve())
    assert _tracked_error(result).max() < 1e-4  # 0.1 mm
    assert np.abs(result.base_residual).max() < 1e-4
    full = result.task_axes[:, 3:].all(axis=1)
    assert full.any()
    assert np.nanmax(result.ee_orientation_error[:, full]) < 1e-4  # [rad]
    # the momentum follows h0 + ∫W (trapezoid of the planned external wrench)
    integral = np.concatenate([np.zeros((1, 6)), np.cumsum(
        0.5 * (result.wrench[1:] + result.wrench[:-1]) * np.diff(result.t)[:, None], axis=0)])
    assert np.allclose(result.momentum, integral, atol=1e-4 * np.abs(integral).max())


def test_dual_panda_tracks_full_poses_of_both_hands(compares) -> None:
    scenario = sr.load_scenario("dual-panda")
    assert all(task.rows == (0, 1, 2, 3, 4, 5) for task in scenario.tasks)
    frames = {load.frame for load in scenario.loads}
    assert frames == {"satellite", "arm1_ee", "arm2_ee"}
    # sr.run(scenario) is the compare's considered run (the scenario's mode): run once
    assert scenario.momentum == "considered"
    result = _compare(compares, "dual_panda")["considered"]
    rot = result.ee_orientation_error
    assert rot.shape == (len(result.t), 2) and np.isfinite(rot).all()
    assert rot.max() < 1e-4
    assert np.abs(result.ee_simulated - result.ee_desired).max() < 1e-4


def test_momentum_ignored_misses(compared: tuple[str, dict[str, sr.Result]]) -> None:
    model, results = compared
    ignored = _tracked_error(results["ignored"])
    considered = _tracked_error(results["considered"])
    print(f"{model}: replay error ignored {np.round(ignored * 1e3, 2)} mm, "
          f"considered {np.round(considered * 1e3, 5)} mm")
    assert ignored.max() > 0.02  # > 20 mm (dual_panda ≈ 54 mm, tri_arm ≈ 197 mm)
    assert ignored.max() > 1e3 * considered.max()
    assert np.abs(results["ignored"].base_residual).max() > 0.5  # the thrust it would need


def _urdf_mass_com(path: Path, joints: dict[str, float]) -> tuple[float, np.ndarray]:
    """Total mass and CoM from the URDF's inertials, placed by yourdfpy's kinematics."""
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False, build_scene_graph=True,
                              filename_handler=yourdfpy.filename_handler_null)
    urdf.update_cfg(joints)
    total, moment = 0.0, np.zeros(3)
    for link in urdf.robot.links:
        if link.inertial is None or not link.inertial.mass:
            continue
        origin = link.inertial.origin if link.inertial.origin is not None else np.eye(4)
        pose = urdf.get_transform(link.name, urdf.base_link) @ origin
        total += link.inertial.mass
        moment += link.inertial.mass * pose[:3, 3]
    return total, moment / total


@pytest.mark.parametrize("model", sorted(p.name for p in MODELS.iterdir() if p.is_dir()))
def test_mass_and_com_match_the_urdf_inertials(model: str) -> None:
    robot = sr.load_robot(model)
    rng = np.random.default_rng(11)
    lo = robot.model.lowerPositionLimit[7:]
    hi = robot.model.upperPositionLimit[7:]
    angles = np.empty(robot.nj)
    for k, jid in enumerate(range(2, robot.model.njoints)):
        joint = robot.model.joints[jid]
        if joint.nq == 1:
            angles[k] = rng.uniform(lo[joint.idx_q - 7], hi[joint.idx_q - 7])
        else:
            angles[k] = rng.uniform(-np.pi, np.pi)
    total, com = _urdf_mass_com(builtin_models()[model], dict(zip(robot.joint_names, angles)))
    state = robot.state(robot.configuration(joints=angles))
    assert robot.mass == pytest.approx(total, rel=1e-12)
    assert np.allclose(state.com(), com, rtol=0, atol=1e-12)


def _readme_command(model: str) -> list[str]:
    text = (MODELS / model / "README.md").read_text()
    lines = [line for line in text.splitlines() if line.startswith("spacerobot mount ")]
    assert len(lines) == 1, f"{model}/README.md: expected one `spacerobot mount` line"
    return shlex.split(lines[0])[1:]


@pytest.mark.parametrize("model", sorted(SHIPPED))
def test_readme_command_reproduces_the_urdf(model: str, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    argv = _readme_command(model)
    committed = MODELS / model / f"{model}.urdf"
    out_index = argv.index("--out") + 1
    assert Path(argv[out_index]) == committed.relative_to(ROOT)
    argv[out_index] = str(tmp_path / committed.name)
    assert main(argv) == 0
    assert (tmp_path / committed.name).read_bytes() == committed.read_bytes()
    # the file also says how it was made
    assert b"made by spacerobot mount" in committed.read_bytes()[:400]


@pytest.mark.parametrize("script", ["dual_panda.py", "tri_arm.py"])
def test_robot_script_runs(script: str, run_script) -> None:
    # the first second of the scenario: the script runs and prints its summary (the full
    # scenarios' numbers are the compares' above)
    out = run_script(script, "--duration", "1")
    assert "considered" in out and "max |error| arm1_ee x [mm]" in out


def test_bench_versus_dof_runs(run_script) -> None:
    """scripts/bench.py: its default report (stages of paper-3) and the cost-versus-DOF table.

    One run of the script checks both (it prints the default report before the table; a
    separate smoke test of the default report alone would run it a second time); the first
    second of each scenario.
    """
    out = run_script("bench.py", "--versus-dof", "--dt", "0.02", "--repeat", "1",
                     "--seconds", "1")
    report, table = out.split("cost versus DOF", 1)
    for stage in ("plan", "torques", "replay", "total"):
        assert stage in report
    assert "replay end-effector error" in report
    for name in ("paper-3", "dual-panda", "tri-arm"):
        assert name in table
