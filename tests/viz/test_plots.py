"""Figures like the paper's: every file written, and the plotted data are the result's
arrays (read back from the matplotlib artists, not from pixels)."""

from __future__ import annotations

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.viz.plots import (
    FIGURES,
    PlotError,
    figures,
    parse_formats,
)

# one process with the other users of paper3_compared (tests/conftest.py): run once
pytestmark = pytest.mark.xdist_group("paper-3-compared")


@pytest.fixture(scope="module")
def both(paper3_compared):
    return paper3_compared  # sr.compare("paper-3", dt=0.01), shared (tests/conftest.py)


@pytest.fixture(scope="module")
def figs(both):
    return figures(both)


def _lines(fig) -> dict:
    return {line.get_gid(): line for ax in fig.axes for line in ax.get_lines()
            if line.get_gid()}


def test_ee_error_lines_are_replay_minus_reference_in_mm(both, figs):
    lines = _lines(figs["ee_error"])
    assert len(lines) == 2 * 2 * 2  # end-effectors x axes x modes
    for mode, res in both.items():
        for i, ee in enumerate(("arm1_ee", "arm2_ee")):
            for j, axis in enumerate("xy"):
                line = lines[f"ee_error/{ee}/{axis}/{mode}"]
                np.testing.assert_array_equal(line.get_xdata(), res.t)
                expected = (res.ee_simulated[:, i, j] - res.ee_desired[:, i, j]) * 1e3
                np.testing.assert_allclose(line.get_ydata(), expected, rtol=0, atol=1e-12)
    # the labels carry units
    assert {ax.get_ylabel() for ax in figs["ee_error"].axes} == {"error x [mm]",
                                                                 "error y [mm]"}


def test_torque_joint_and_momentum_lines_are_the_result_arrays(both, figs):
    torques, joints, momentum = (_lines(figs[k]) for k in ("torques", "joints", "momentum"))
    robot = sr.load_robot("paper_dual_arm")
    for mode, res in both.items():
        for k, name in enumerate(res.joint_names):
            np.testing.assert_array_equal(torques[f"torques/{name}/{mode}"].get_ydata(),
                                          res.tau[:, k])
            # joint angle = the configuration's joint coordinate (revolute: one per joint)
            np.testing.assert_allclose(joints[f"joints/{name}/{mode}"].get_ydata(),
                                       res.q[:, 7 + k], atol=1e-15)
        for j, comp in enumerate(("Px", "Py", "Pz", "Lx", "Ly", "Lz")):
            np.testing.assert_array_equal(
                momentum[f"momentum/{mode}/{comp}/planned"].get_ydata(), res.momentum[:, j])
            np.testing.assert_array_equal(
                momentum[f"momentum/{mode}/{comp}/simulated"].get_ydata(),
                res.momentum_simulated[:, j])
    assert robot.nj == 4
    # momentum ignored: the plan assumes the initial momentum throughout; the replay's
    # linear momentum grows by the integral of the net force (1 - 0.15 + 0.1 N in x)
    ign = both["ignored"]
    np.testing.assert_allclose(momentum["momentum/ignored/Px/planned"].get_ydata(), 0.0,
                               atol=1e-12)
    np.testing.assert_allclose(ign.momentum_simulated[-1, 0], 0.95 * ign.t[-1], rtol=1e-6)
    assert "N·m" in " ".join(ax.get_ylabel() for ax in figs["torques"].axes)


def test_snapshot_paths_are_the_result_paths(both, figs):
    lines = _lines(figs["snapshots"])
    for mode, res in both.items():
        for i, ee in enumerate(("arm1_ee", "arm2_ee")):
            for which in ("desired", "simulated"):
                line = lines[f"snapshots/{mode}/top/{ee}/{which}"]  # planar: the top view
                arr = res.arrays[f"ee_{which}"][:, i]
                np.testing.assert_array_equal(line.get_xdata(), arr[:, 0])
                np.testing.assert_array_equal(line.get_ydata(), arr[:, 1])
    axes = figs["snapshots"].axes
    assert [ax.get_title() for ax in axes] == ["momentum ignored: top view (x–y)",
                                               "momentum considered: top view (x–y)"]
    assert [(ax.get_xlabel(), ax.get_ylabel()) for ax in axes] == [("x [m]", "y [m]")] * 2
    # the robot is drawn: more lines than the four paths per panel
    assert all(len(ax.get_lines()) > 4 for ax in axes)
    # each snapshot carries its time [s], at the moving hand (arm1_ee) of that sample
    for ax, (mode, res) in zip(axes, both.items()):
        labels = [a for a in ax.texts if (a.get_gid() or "").startswith(f"snapshots/{mode}/")]
        assert [a.get_text() for a in labels] == [f"{t:.3g} s" for t in
                                                  res.t[np.linspace(0, len(res.t) - 1, 6)
                                                        .round().astype(int)]]
        picks = np.linspace(0, len(res.t) - 1, 6).round().astype(int)
        np.testing.assert_allclose([a.xy for a in labels], res.ee_simulated[picks, 0, :2])
    # one legend for the figure, none per panel
    assert len(figs["snapshots"].legends) == 1 and not any(ax.get_legend() for ax in axes)


# (every figure in every format: test_plot_command.py's
# test_write_plots_takes_a_saved_folder_and_writes_every_figure_in_every_format)


def test_plot_formats_are_checked():
    assert parse_formats("PNG, svg") == ("png", "svg")
    with pytest.raises(PlotError, match="'gif' unknown; valid: png, svg, pdf"):
        parse_formats("png,gif")


def test_cli_run_writes_plots_and_rejects_a_bad_format_before_running(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "paper-3", "--dt", "0.01", "--momentum", "ignored", "--out",
                 str(out), "--plots", str(tmp_path / "figs")]) == 0
    written = {p.name for p in (tmp_path / "figs").iterdir()}
    printed = capsys.readouterr().out
    assert written - {"condition.png"} == {f"{n}.png" for n in FIGURES if n != "condition"}
    # the condition number is drawn when the result has it, else a note says why not
    assert ("condition.png" in written) != ("note: figure condition: not drawn" in printed)
    assert main(["run", "paper-3", "--out", str(tmp_path / "other"), "--plots",
                 str(tmp_path / "f2"), "--plot-format", "bmp"]) == 2
    err = capsys.readouterr().err
    assert err.strip().count("\n") == 0 and "valid: png, svg, pdf" in err
    assert not (tmp_path / "other").exists() and not (tmp_path / "f2").exists()
