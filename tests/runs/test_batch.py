"""Batch studies: study files, the runner on several executors, resume, failures, plots."""

from __future__ import annotations

import copy
import csv
import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.errors import BatchError, StudyError
from spacerobot.inputs.scenario import load_scenario, scenario_from_dict
from spacerobot.runs import batch as batch_mod
from spacerobot.runs.study import load_study, study_from_dict

SCALES = [0.0, 0.4, 0.8, 1.2, 1.6, 2.0]
#: The first 2.5 s of paper-2's 5 s motion: what the tests of this study check (expansion,
#: records and summaries, executors, resume, plots; the numbers against a direct run of the
#: same scenario) does not depend on the length of the runs, which costs CPU time (2.5x).
DURATION = 2.5
# 2 modes x 6 force factors (both end-effector forces together) = 12 runs, dt = 10 ms.
SMALL = f"""
name = "small"
base = "paper-2"
[set]
dt = 0.01
duration = {DURATION}
[grid]
momentum = ["ignored", "considered"]
[zip]
"loads[end-effector 1].force" = {{ values = {SCALES}, apply = "scale", label = "scale" }}
"loads.1.force" = {{ values = {SCALES}, apply = "scale", label = "scale" }}
"""


def _write(folder: Path, text: str, name: str = "study.toml") -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def _csv(folder: Path) -> list[dict[str, str]]:
    with open(folder / "summary.csv", encoding="utf-8", newline="") as fh:
        return list(csv.DictReader(fh))


def _without_wall(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in row.items() if k != "wall_s"} for row in rows]


def _four(folder: Path, serial: Path) -> tuple[object, list[dict[str, str]]]:
    """4 of the small study's runs (both modes at scales 0.4 and 2.0: the same scenarios,
    the same hashes and numbers) and their rows of the serial run (renumbered 0-3)."""
    text = SMALL.replace(str(SCALES), str([SCALES[1], SCALES[-1]]))
    study = load_study(_write(folder, text, "four.toml"))
    assert len(study.runs) == 4
    rows = {r["hash"]: r for r in _without_wall(_csv(serial))}
    return study, [{**rows[run.hash], "run": str(run.index)} for run in study.runs]


# one process for the module: the small study (module fixture) is run once
pytestmark = pytest.mark.xdist_group("batch-study")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """The small study, run serially once: (study file, study, output folder)."""
    folder = tmp_path_factory.mktemp("small")
    path = _write(folder, SMALL)
    study = load_study(path)
    report = batch_mod.run_study(study, folder / "serial")
    assert (report.total, report.ran, report.ok, report.exit_status) == (12, 12, 12, 0)
    return path, study, folder / "serial"


# -- study files --------------------------------------------------------------------------------
def test_study_expands_grid_times_zip_with_values_applied(small):
    _, study, _ = small
    base = load_scenario("paper-2").to_dict()
    f1, f2 = (np.array(base["loads"][i]["force"]) for i in (0, 1))
    assert study.labels == ["momentum", "scale"]
    assert len(study.runs) == 12
    for run in study.runs:
        mode, scale = ["ignored", "considered"][run.index // 6], SCALES[run.index % 6]
        assert run.values == {"momentum": mode, "scale": scale}
        table = run.scenario
        assert table["momentum"] == mode and table["dt"] == 0.01
        assert table["duration"] == DURATION
        np.testing.assert_allclose(table["loads"][0]["force"], scale * f1, rtol=0, atol=1e-15)
        np.testing.assert_allclose(table["loads"][1]["force"], scale * f2, rtol=0, atol=1e-15)
        assert table["loads"][1]["moment"] == base["loads"][1]["moment"]  # not swept
        # the hash: sha256 of the canonical JSON of the full scenario table
        text = json.dumps(table, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
        assert run.hash == hashlib.sha256(text.encode()).hexdigest()
    assert len({run.hash for run in study.runs}) == 12


def test_run_hashes_are_the_same_in_another_process(small):
    path, study, _ = small
    code = ("import sys; from spacerobot.runs.study import load_study; "
            "print(' '.join(r.hash for r in load_study(sys.argv[1]).runs))")
    done = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                          text=True, timeout=120, cwd="/")
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == [run.hash for run in study.runs]


def test_magnitude_and_component_paths(tmp_path):
    path = _write(tmp_path, """
base = "paper-2"
[grid]
"loads[0].force" = { values = [0.5], apply = "magnitude" }
"tasks[arm1_ee].trajectory.end[1]" = [0.25, 0.3]
"initial.base_rpy[2]" = { linspace = [0.0, 0.1, 2] }
""")
    study = load_study(path)
    assert len(study.runs) == 4
    base_force = np.array([-0.15, 0.1, 0.0])
    for run in study.runs:
        force = np.array(run.scenario["loads"][0]["force"])
        np.testing.assert_allclose(np.linalg.norm(force), 0.5, rtol=1e-15)
        np.testing.assert_allclose(force / 0.5, base_force / np.linalg.norm(base_force),
                                   rtol=1e-15)
    assert [r.scenario["tasks"][0]["trajectory"]["end"][1] for r in study.runs] == \
        [0.25, 0.25, 0.3, 0.3]
    assert [r.scenario["initial"]["base_rpy"][2] for r in study.runs] == [0.0, 0.1, 0.0, 0.1]
    assert study.labels == ["loads[0].force:magnitude", "tasks[arm1_ee].trajectory.end[1]",
                            "initial.base_rpy[2]"]


def test_random_samples_are_seeded_and_latin_hypercube_stratified(tmp_path):
    text = """
base = "paper-2"
[random]
samples = 16
seed = {seed}
sampler = "{sampler}"
"initial.base_rpy[2]" = {{ uniform = [-0.2, 0.2] }}
"loads[0].force" = {{ uniform = [[-0.2, 0.0, 0.0], [0.0, 0.2, 0.0001]] }}
"momentum" = {{ choice = ["ignored", "considered"] }}
"""
    def draws(seed, sampler):
        study = load_study(_write(tmp_path, text.format(seed=seed, sampler=sampler)))
        return [run.values for run in study.runs]

    first = draws(7, "random")
    assert first == draws(7, "random")
    assert first != draws(8, "random")
    yaw = np.array([v["initial.base_rpy[2]"] for v in first])
    assert ((yaw >= -0.2) & (yaw < 0.2)).all()
    forces = np.array([v["loads[0].force"] for v in first])
    assert ((forces >= [-0.2, 0, 0]) & (forces < [0, 0.2, 1e-4])).all()
    # Latin hypercube: every one of the 16 strata of each coordinate holds exactly one sample.
    lhs = draws(7, "latin-hypercube")
    yaw = np.array([v["initial.base_rpy[2]"] for v in lhs])
    assert sorted(np.floor((yaw + 0.2) / 0.4 * 16).astype(int)) == list(range(16))
    fx = np.array([v["loads[0].force"][0] for v in lhs])
    assert sorted(np.floor((fx + 0.2) / 0.2 * 16).astype(int)) == list(range(16))


BAD = [
    ("[grid]\n\"loads[0].forse\" = [1, 2]", "grid.\"loads[0].forse\": unknown key path"),
    ("[grid]\n\"loads[5].force\" = [[1, 0, 0]]", "loads has 2 entries"),
    ("[grid]\n\"loads[gripper].force\" = [[1, 0, 0]]", "no entry of loads has name or frame"),
    ("[grid]\n\"initial.base_rpy[3]\" = [0.1]", "initial.base_rpy has 3 entries"),
    ("[grid]\ndt = []", "grid.dt: empty sweep"),
    ("[grid]", "grid: empty sweep: no axes"),
    ("[zip]\ndt = [0.01, 0.02]\nduration = [5.0]", "zip: zipped axes need the same number"),
    ("[random]\nsamples = 4\nseed = 1\ndt = { gauss = [0.01, 0.001] }",
     "unknown distribution 'gauss'; valid: uniform, normal, choice"),
    ("[random]\nsamples = 4\nseed = 1\ndt = { uniform = [0.02, 0.01] }", "low must be < high"),
    ("[random]\nsamples = 4\nseed = 1\ndt = { normal = [0.01, 0.0] }", "std must be > 0"),
    ("[random]\nsamples = 4\nseed = 1\ndt = { uniform = [-1e308, 1e308] }",
     "low must be < high, and high - low a finite number, got [-1e+308, 1e+308]"),
    ("[random]\nsamples = 4\nseed = 1\ndt = { normal = [0.0, 1e307] }",
     "std must be > 0, and mean ± 40 std finite numbers"),
    ("[random]\nsamples = 4\ndt = { uniform = [0.01, 0.02] }",
     "random.seed: missing (random samples need a seed to be reproducible)"),
    ("[random]\nsamples = 4\nseed = 1\n\"loads[0].force\" = { uniform = [[0, 0, 0], [1, 1]] }",
     "random.\"loads[0].force\".uniform: low and high have different lengths (3 and 2)"),
    ("[grid]\ndt = { linspace = [0.01, 0.02, 2.0] }",
     "grid.dt.linspace[2]: expected a whole number, got 2.0"),
    ("[grid]\ndt = { values = [0.01], label = \"\" }",
     "grid.dt.label: expected a non-empty string, got ''"),
    ("[random]\nsamples = 4\nseed = 1\n",
     "random: empty sweep: no axes"),
    ("[random]\nsamples = 4\nseed = 1\nsampler = \"sobol\"\ndt = { uniform = [0.01, 0.02] }",
     "unknown sampler 'sobol'; valid: random, latin-hypercube"),
    ("[grid]\ndt = { uniform = [0.01, 0.02] }", "put this axis in [random]"),
    ("[grid]\nmomentum = { values = [\"ignored\"], apply = \"twice\" }", "unknown mode 'twice'"),
    ("[grid]\nmomentum = { values = [\"ignored\"], apply = \"scale\" }", "needs numbers"),
    ("[grid]\n\"loads[0].moment\" = { values = [1.0], apply = \"magnitude\" }",
     "the base vector is zero"),
    ("[grid]\ndt = [0.01, 0.01]", "are the same scenario"),
    ("[grid]\n\"loads[0].force\" = [[1.0, 0.0]]", "loads[0].force: expected 3 numbers, got 2"),
    ("[grid]\nmomentum = [\"ignored\", \"partly\"]", "momentum: unknown mode 'partly'"),
    ("[grid]\n\"tasks[0].frame\" = [\"arm1_ee\", \"arm9_ee\"]",
     "frame 'arm9_ee' is not in the model"),
    ("[grid]\n\"loads[0].force\" = [[1, 0, 0]]\n\"loads[0].force[1]\" = [0.5]",
     "sweep each value once"),
    ("[sweep]\ndt = [0.01]", "sweep: unknown key; valid keys"),
    ("", "nothing to sweep"),
]


@pytest.mark.parametrize("body,expected", BAD)
def test_bad_study_files_fail_before_any_run(tmp_path, body, expected):
    path = _write(tmp_path, f"base = \"paper-2\"\n[set]\ndt = 0.01\n{body}\n")
    with pytest.raises(StudyError) as info:
        load_study(path)
    message = str(info.value)
    assert expected in message
    assert message.startswith(str(path)) and "\n" not in message
    out = tmp_path / "out"
    assert main(["batch", str(path), "--out", str(out)]) == 2
    assert not out.exists()  # nothing started


def test_bad_base_and_missing_file(tmp_path):
    with pytest.raises(StudyError, match="study file not found"):
        load_study(tmp_path / "nope.toml")
    path = _write(tmp_path, "base = \"paper-9\"\n[grid]\ndt = [0.01]\n")
    with pytest.raises(StudyError,
                       match=r"study.toml: base: scenario '.*paper-9' is neither .* paper-1"):
        load_study(path)


# -- the runner ---------------------------------------------------------------------------------
def test_serial_summary_matches_a_direct_run(small):
    """Second route: the runner's numbers equal spacerobot.run on a hand-made scenario.

    The runner advances the runs of a chunk together (the one integrator, another
    implementation of the same steps): equal to 1e-9 in SI units (measured ~1e-14).
    """
    _, _, out = small
    rows = _csv(out)
    assert [int(r["run"]) for r in rows] == list(range(12))
    assert all(r["status"] == "ok" for r in rows)
    row = rows[6 + 4]  # considered, scale 1.6
    assert (row["momentum"], float(row["scale"])) == ("considered", 1.6)
    table = copy.deepcopy(load_scenario("paper-2").to_dict())
    for load in table["loads"]:
        load["force"] = [1.6 * f for f in load["force"]]
    table["duration"] = DURATION  # the study's (SMALL)
    result = sr.run(scenario_from_dict(table), "considered", dt=0.01)
    summary = result.summary()
    mm = pytest.approx  # errors in mm: 1e-9 m is 1e-6 mm
    for frame in ("arm1_ee", "arm2_ee"):
        for axis in ("x", "y"):
            assert float(row[f"ee_err_mm.{frame}.{axis}"]) == mm(
                summary["ee_error_mm"][frame][axis], rel=0, abs=1e-6)
        assert float(row[f"ee_err_mm.{frame}"]) == mm(
            max(summary["ee_error_mm"][frame].values()), rel=0, abs=1e-6)
    peaks = np.abs(result.tau).max(axis=0)
    for name, peak in zip(result.joint_names, peaks):
        assert float(row[f"tau_peak.{name}"]) == pytest.approx(peak, rel=0, abs=1e-9)
    for axis, value in zip(("x", "y", "z"), summary["final_base_position"]):
        assert float(row[f"final_base.{axis}"]) == pytest.approx(value, rel=0, abs=1e-9)
    assert float(row["final_base.yaw"]) == pytest.approx(summary["final_base_rpy"][2], rel=0,
                                                          abs=1e-9)
    assert float(row["base_residual_moment_max"]) == pytest.approx(
        summary["max_base_residual_moment"], rel=0, abs=1e-9)
    assert float(row["wall_s"]) > 0
    # the replayed error grows with the force when the momentum is ignored
    ignored = [float(r["ee_err_mm.arm1_ee"]) for r in rows[:6]]
    assert ignored == sorted(ignored)


def test_parquet_summary_equals_csv(small):
    pq = pytest.importorskip("pyarrow.parquet")
    _, _, out = small
    table = pq.read_table(out / "summary.parquet").to_pylist()
    rows = _csv(out)
    assert len(table) == len(rows)
    for prow, crow in zip(table, rows):
        assert prow["hash"] == crow["hash"] and prow["momentum"] == crow["momentum"]
        assert prow["ee_err_mm.arm1_ee"] == float(crow["ee_err_mm.arm1_ee"])
        assert prow["run"] == int(crow["run"])


@pytest.fixture(scope="class")
def dask_cluster():
    """A local Dask cluster of 2 worker processes for one class's tests (each worker a fresh
    interpreter that imports distributed and spacerobot, ~3 s of CPU: started once; gone
    with the class, not idling through the module's other tests)."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        yield cluster


class TestOnADaskCluster:
    """The runner on a Dask cluster (and on a process pool, to compare)."""

    def test_process_pool_and_dask_give_the_same_summary(self, small, dask_cluster, tmp_path):
        """4 of the small study's 12 runs (both modes at two scales; the same scenarios: the
        same hashes and numbers): on a pool of 2 processes in 2 chunks, and on the 2 Dask
        workers, the rows are the serial run's. Which executor ran a run cannot change its
        numbers however many runs there are; the 8 others only cost 2/3 of the CPU time."""
        import distributed

        study, expected = _four(tmp_path, small[2])
        with ProcessPoolExecutor(2) as pool:
            report = batch_mod.run_study(study, tmp_path / "pool", pool, chunk_size=2)
        assert report.ok == 4
        assert _without_wall(_csv(tmp_path / "pool")) == expected
        with distributed.Client(dask_cluster) as client:
            report = batch_mod.run_study(study, tmp_path / "dask", client.get_executor())
            workers = {w for w in client.run(os.getpid).values()}
        assert report.ok == 4 and len(workers) == 2
        assert _without_wall(_csv(tmp_path / "dask")) == expected

    def test_cli_scheduler_runs_on_a_dask_cluster(self, small, dask_cluster, tmp_path, capsys):
        _, _, serial = small
        # two runs of the small study (the same scenarios: the same hashes and numbers); that
        # the cluster gives the serial runs' rows is test_process_pool_and_dask_give_the_same_
        # summary's; here the command line's --scheduler
        text = SMALL.replace('momentum = ["ignored", "considered"]', 'momentum = ["considered"]')
        assert text.count(str(SCALES)) == 2
        text = text.replace(str(SCALES), str([SCALES[1], SCALES[-1]]))
        path = _write(tmp_path, text, "two.toml")
        status = main(["batch", str(path), "--out", str(tmp_path / "d"),
                       "--scheduler", dask_cluster.scheduler_address])
        assert status == 0, capsys.readouterr().err

        def by_hash(rows):
            return {r["hash"]: {k: v for k, v in r.items() if k != "run"} for r in rows}

        got = by_hash(_without_wall(_csv(tmp_path / "d")))
        assert len(got) == 2
        serial_rows = by_hash(_without_wall(_csv(serial)))
        assert got == {h: row for h, row in serial_rows.items() if h in got}


def test_resume_after_the_runner_is_killed(small, tmp_path, capsys):
    path, study, serial = small
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(Path(sr.__file__).parents[1]))
    proc = subprocess.Popen([sys.executable, "-m", "spacerobot", "batch", str(path), "--out",
                             str(out), "--workers", "2"], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    runs = out / "runs.jsonl"
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            if runs.is_file() and runs.read_bytes().count(b"\n") >= 3:
                break
            time.sleep(0.005)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the runner and its worker processes
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read().decode() if proc.stderr else ""
    recorded, _ = batch_mod.read_records(out)
    done = len(recorded)
    assert 3 <= done < 12, f"{done} runs recorded before the kill"

    assert main(["batch", str(path), "--out", str(out), "--workers", "1", "--resume"]) == 0
    printed = capsys.readouterr().out
    assert f"ran {12 - done} runs ({done} already recorded)" in printed
    lines = [json.loads(line) for line in runs.read_text().splitlines()]
    assert len(lines) == 12  # nothing run twice (an incomplete line would have been cut)
    assert sorted(rec["hash"] for rec in lines) == sorted(run.hash for run in study.runs)
    assert _without_wall(_csv(out)) == _without_wall(_csv(serial))
    # running it again without --resume refuses to mix two studies in one folder
    assert main(["batch", str(path), "--out", str(out)]) == 2
    assert "pass --resume" in capsys.readouterr().err


def test_incomplete_last_record_is_dropped_and_rerun(small, tmp_path):
    _, study, serial = small
    out = tmp_path / "out"
    out.mkdir()
    lines = (serial / "runs.jsonl").read_text().splitlines(keepends=True)
    (out / "runs.jsonl").write_text("".join(lines[:5]) + lines[5][:40])  # killed mid-line
    with pytest.warns(sr.SpaceRobotWarning, match="dropped an incomplete last line"):
        report = batch_mod.run_study(study, out, resume=True)
    assert (report.skipped, report.ran, report.ok, report.dropped_partial_line) == (5, 7, 12, True)
    assert len((out / "runs.jsonl").read_text().splitlines()) == 12
    assert _without_wall(_csv(out)) == _without_wall(_csv(serial))


def test_records_of_another_study_are_refused(small, tmp_path):
    path, _, serial = small
    other = load_study(_write(tmp_path, SMALL.replace("dt = 0.01", "dt = 0.02"), "b.toml"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "runs.jsonl").write_text((serial / "runs.jsonl").read_text())
    with pytest.raises(BatchError, match="12 recorded runs are not in this study"):
        batch_mod.run_study(other, out, resume=True)


INFEASIBLE = """
base = "paper-2"
[set]
dt = 0.01
# the default limit (1e6) is reached after ~3x the plan's steps as the steps shrink towards
# the workspace boundary (5.6 s of CPU, 1.9 s at 1e3); either way the run fails singular at
# t = 2.0039 s; the feasible run stays below 8
"planner.max_condition" = 1e3
[grid]
momentum = ["considered"]
# 1.3 m is reachable; 3.0 m is outside the workspace: unreachable start (inverse kinematics)
"tasks[arm1_ee].trajectory.start[0]" = [1.3, 3.0]
# y = 0.2 m is the paper's end; -1.5 m leaves the workspace during the motion (singular)
"tasks[arm1_ee].trajectory.end[1]" = [0.2, -1.5]
"""


def test_infeasible_runs_are_recorded_and_the_rest_finishes(tmp_path, capsys):
    path = _write(tmp_path, INFEASIBLE)
    out = tmp_path / "out"
    status = main(["batch", str(path), "--out", str(out), "--workers", "1", "--save-results"])
    captured = capsys.readouterr()
    assert status == 1
    assert "3 of 4 runs failed" in captured.err
    rows = _csv(out)
    assert [r["status"] for r in rows] == ["ok", "failed", "failed", "failed"]
    assert rows[1]["error_type"] == "SingularityError" and "singular" in rows[1]["error"]
    assert {rows[2]["error_type"], rows[3]["error_type"]} == {"InverseKinematicsError"}
    assert all(r["ee_err_mm.arm1_ee"] == "" and r["result_file"] == "" for r in rows[1:])
    result = sr.Result.load(out / rows[0]["result_file"])
    assert float(rows[0]["ee_err_mm.arm1_ee.y"]) == result.summary()["ee_error_mm"]["arm1_ee"]["y"]
    assert sorted(p.parent.name for p in (out / "runs").glob("*/result.npz")) == \
        [rows[0]["hash"][:16]]
    # failed runs count as done: a resume has nothing to run
    assert main(["batch", str(path), "--out", str(out), "--workers", "1", "--resume"]) == 1
    assert "ran 0 runs (4 already recorded)" in capsys.readouterr().out


def test_unexpected_exception_is_recorded_as_a_bug_and_rerun_on_resume(small, tmp_path,
                                                                        monkeypatch):
    """On 4 of the small study's runs (a bug in one run is that run's, however many)."""
    study, expected = _four(tmp_path, small[2])
    import spacerobot.runs.pipeline as pipeline

    real_prepare = pipeline.prepare  # each run of a chunk is set up by it (run_many)
    calls = []

    def flaky(scenario, *args, **kwargs):
        calls.append(scenario)
        if len(calls) == 3:
            raise TypeError("boom")
        return real_prepare(scenario, *args, **kwargs)

    monkeypatch.setattr(pipeline, "prepare", flaky)
    out = tmp_path / "out"
    report = batch_mod.run_study(study, out)
    assert (report.ok, report.failed, report.errors, report.exit_status) == (3, 0, 1, 3)
    bug = _csv(out)[2]
    assert (bug["status"], bug["error_type"], bug["error"]) == ("error", "TypeError", "boom")
    records, _ = batch_mod.read_records(out)
    assert "TypeError: boom" in records[study.runs[2].hash]["traceback"]
    monkeypatch.setattr(pipeline, "prepare", real_prepare)
    report = batch_mod.run_study(study, out, resume=True)
    assert (report.ran, report.ok, report.exit_status) == (1, 4, 0)
    assert _without_wall(_csv(out)) == expected


def test_study_from_python_with_a_scenario_object(tmp_path):
    base = replace(load_scenario("paper-2").with_options(dt=0.01), duration=DURATION)
    study = study_from_dict({"base": base, "grid": {"momentum": ["ignored", "considered"]}})
    assert [r.values for r in study.runs] == [{"momentum": "ignored"}, {"momentum": "considered"}]
    report = batch_mod.run_study(study, tmp_path / "py")
    assert report.exit_status == 0
    ignored = sr.run(base, "ignored").summary()["ee_error_mm"]["arm1_ee"]["y"]
    # the runner advances runs together (another implementation): 1e-9 m = 1e-6 mm
    assert float(_csv(tmp_path / "py")[0]["ee_err_mm.arm1_ee.y"]) == pytest.approx(
        ignored, rel=0, abs=1e-6)


def test_dry_run_lists_the_runs(small, capsys):
    path, study, _ = small
    assert main(["batch", str(path), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "small: 12 runs" in out
    assert f"{study.runs[7].hash[:12]}  momentum='considered', scale=0.4" in out


# -- plots --------------------------------------------------------------------------------------
def test_batch_plot_shows_the_summary_numbers(small, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from spacerobot.viz.studyplot import plot_study

    _, _, out = small
    rows = _csv(out)
    plot = plot_study(out, "scale", "ee_err_mm.arm1_ee", hue="momentum")
    lines = plot.figure.axes[0].get_lines()
    assert [line.get_label() for line in lines] == ["momentum = ignored",
                                                    "momentum = considered"]
    for line, mode in zip(lines, ("ignored", "considered")):
        mine = sorted((float(r["scale"]), float(r["ee_err_mm.arm1_ee"])) for r in rows
                      if r["momentum"] == mode)
        assert list(line.get_xdata()) == [x for x, _ in mine]
        assert list(line.get_ydata()) == [y for _, y in mine]
    assert plot.figure.axes[0].get_xlabel() == "scale"

    image = tmp_path / "fig.png"
    assert main(["batch-plot", str(out), "--x", "scale", "--y", "tau_peak.arm2_joint1",
                 "--hue", "momentum", "--out", str(image)]) == 0
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # without --hue the two modes share each x: a clear error, nothing written
    assert main(["batch-plot", str(out), "--x", "scale", "--y", "ee_err_mm.arm1_ee",
                 "--out", str(tmp_path / "no.png")]) == 2
    err = capsys.readouterr().err
    assert "they differ in momentum; give that key as --hue" in err
    assert not (tmp_path / "no.png").exists()
    assert main(["batch-plot", str(out), "--x", "scale", "--y", "ee_err"]) == 2
    assert "--y 'ee_err' is not a column; columns: run, hash" in capsys.readouterr().err


def test_readme_batch_example_runs(tmp_path, monkeypatch, capsys):
    pytest.importorskip("matplotlib")
    import re

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Batch studies", 1)[1].split("\n## ", 1)[0]
    code = re.findall(r"```python\n(.*?)```", section, re.S)[0]
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.split() == ["6", "0", "out/study/summary.csv"]
    assert (tmp_path / "out" / "study" / "f.png").is_file()
    # the example study file in scripts/ is valid and has the documented shape
    study = load_study(Path(__file__).resolve().parents[2] / "scripts" /
                       "paper-2-force-study.toml")
    assert len(study.runs) == 18 and study.labels == ["momentum", "force_scale"]
    assert study.runs[-1].scenario["loads"][0]["force"] == [-0.3, 0.2, 0.0]
    assert study.runs[-1].scenario["loads"][1]["moment"] == [0.0, 0.0, -0.3]


def test_scheduler_without_workers_is_a_clear_error():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        with pytest.raises(BatchError, match=rf"^scheduler {address}: no worker connected "
                           rf"within 0.5 s; start one with 'dask worker {address}'"):
            with batch_mod.open_executor(scheduler=address, wait_for_workers=0.5):
                pass


def test_robot_paths_are_relative_to_the_study_and_hashed_by_content(tmp_path):
    import shutil

    urdf = Path(sr.__file__).resolve().parents[1] / "models" / "paper_dual_arm"
    text = ("base = \"paper-2\"\n[set]\ndt = 0.01\n"
            "[grid]\nrobot = [\"paper_dual_arm\", \"robots/mine.urdf\"]\n")
    hashes = []
    for name in ("here", "there"):  # the same study in two folders
        folder = tmp_path / name
        (folder / "robots").mkdir(parents=True)
        shutil.copy(next(urdf.glob("*.urdf")), folder / "robots" / "mine.urdf")
        study = load_study(_write(folder, text))
        assert study.runs[1].scenario["robot"] == str((folder / "robots" / "mine.urdf").resolve())
        hashes.append([run.hash for run in study.runs])
    assert hashes[0] == hashes[1] and hashes[0][0] != hashes[0][1]
    missing = _write(tmp_path, text.replace("mine.urdf", "gone.urdf"), "missing.toml")
    with pytest.raises(StudyError, match=r"missing.toml: run 1 .*gone.urdf: URDF file not found"):
        load_study(missing)
