"""Batch metrics as an extension point: one function and one registration, found by the
batch records, the summary table and batch-plot's axis labels."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.inputs.scenario import scenario_from_dict
from spacerobot.runs import batch as batch_mod
from spacerobot.runs.metrics import METRICS, metric_of, result_metrics
from spacerobot.runs.study import study_from_dict

STUDY = {"name": "metrics", "base": "paper-1", "set": {"dt": 0.05, "duration": 1.0},
         "grid": {"momentum": ["ignored", "considered"]}}


def _excursion(result: sr.Result) -> dict[str, float]:
    """Range of each joint over the plan [rad]: a metric a user might add."""
    q = result.arrays["q"][:, 7:]  # (paper-1: one revolute joint per coordinate)
    return {str(n): float(v) for n, v in zip(result.arrays["joint_names"], np.ptp(q, axis=0))}


@pytest.fixture
def registered():
    sr.register_metric("joint_range", _excursion, "rad", "joint excursion")
    sr.register_metric("base_drift",
                    lambda r: float(np.linalg.norm(r.arrays["q_simulated"][-1, :3])), "m")
    yield
    for name in ("joint_range", "base_drift"):
        METRICS.pop(name, None)


def test_built_in_columns_keep_their_names_and_order() -> None:
    result = sr.run("paper-1", dt=0.05)
    columns = list(result_metrics(result))
    frames = [str(n) for n in result.arrays["ee_names"]]
    assert columns[0] == f"ee_err_mm.{frames[0]}"
    residual = columns.index("base_residual_force_max")
    assert columns[residual:residual + 2] == ["base_residual_force_max",
                                              "base_residual_moment_max"]
    assert columns[residual - 1] == "final_base.yaw"  # the columns before the new ones
    assert [c for c in columns if c.startswith("final_base.")] == [
        f"final_base.{a}" for a in ("x", "y", "z", "roll", "pitch", "yaw")]
    peaks = np.abs(result.arrays["tau"]).max(axis=0)
    for name, peak in zip(result.arrays["joint_names"], peaks):
        assert result_metrics(result)[f"tau_peak.{name}"] == float(peak)
    assert metric_of("tau_peak.arm1_joint1").axis_label("tau_peak.arm1_joint1") == \
        "peak |τ| arm1_joint1 [N·m or N]"
    assert metric_of("scale") is None  # a study key, not a metric


def test_a_metric_registered_outside_reaches_records_summary_and_plot(registered,
                                                                     tmp_path: Path) -> None:
    study = study_from_dict(STUDY, "metrics.toml")
    report = batch_mod.run_study(study, tmp_path / "out")
    assert report.ok == 2
    with open(tmp_path / "out" / "summary.csv", encoding="utf-8", newline="") as fh:
        rows = list(csv.DictReader(fh))
    joints = sr.load_robot("paper_dual_arm").joint_names
    for row, run in zip(rows, study.runs):
        assert {k for k in row if k.startswith("joint_range.")} == {
            f"joint_range.{j}" for j in joints}
        # the numbers of the same run done alone
        alone = sr.run(scenario_from_dict(run.scenario))
        for j, value in _excursion(alone).items():
            assert float(row[f"joint_range.{j}"]) == pytest.approx(value, rel=1e-12, abs=1e-15)
        assert float(row["base_drift"]) == pytest.approx(
            float(np.linalg.norm(alone.arrays["q_simulated"][-1, :3])), rel=1e-12)
    pytest.importorskip("matplotlib")
    from spacerobot.viz.studyplot import plot_study

    plot = plot_study(tmp_path / "out", "base_drift", f"joint_range.{joints[1]}")
    assert plot.figure.axes[0].get_ylabel() == f"joint excursion {joints[1]} [rad]"
    assert plot.figure.axes[0].get_xlabel() == "base_drift [m]"


def test_bad_metric_names_are_refused() -> None:
    for name in ("", "a,b", 'say "x"'):
        with pytest.raises(ValueError, match="metric name"):
            sr.register_metric(name, lambda r: 0.0)
