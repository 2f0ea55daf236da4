"""``spacerobot plot``: the figures from saved results, the log error plot, snapshot views,
the condition-number plot and ``batch-plot``'s log axes, read back from the matplotlib
artists (not from pixels)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.errors import PlotError, ResultError
from spacerobot.viz.plots import (
    FIGURES,
    figures,
    load_results,
    parse_views,
    skipped_figures,
    write_figures,
)
from spacerobot.viz.snapshots import choose_views, figure_snapshots

pytest.importorskip("matplotlib")
WARN = 50.0


def _lines(fig) -> dict:
    return {line.get_gid(): line for ax in fig.axes for line in ax.get_lines()
            if line.get_gid()}


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("spacerobot: error: ") and err.count("\n") == 1, err
    return err


@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> dict[str, Path]:
    """A ``compare`` folder of paper-1 at dt = 50 ms without the ``condition`` array (as
    saved before results had it), and a copy whose results hold a made-up ``condition``
    (a peak at 2.5 s) and a ``warn_condition``."""
    root = tmp_path_factory.mktemp("plot")
    plain = root / "paper-1"
    assert main(["compare", "paper-1", "--dt", "0.05", "--out", str(plain)]) == 0
    for mode in ("ignored", "considered"):  # as saved before results had `condition`
        res = sr.Result.load(plain / mode)
        assert res.arrays.pop("condition").shape == res.arrays["t"].shape
        res.save(plain / mode)
    with_condition = root / "paper-1-condition"
    for k, mode in enumerate(("ignored", "considered")):
        res = sr.Result.load(plain / mode)
        t = res.arrays["t"]
        res.arrays["condition"] = 3.0 + (k + 1) * 20.0 * np.exp(-((t - 2.5) ** 2))
        res.meta["scenario"]["planner"]["warn_condition"] = WARN
        res.save(with_condition / mode)
    return {"plain": plain, "condition": with_condition}


def test_plot_writes_every_figure_from_a_saved_compare_folder(saved, tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["plot", str(saved["condition"]), "--out", str(out)]) == 0
    expected = {f"{name}.png" for name in FIGURES}
    assert {p.name for p in out.iterdir()} == expected  # every figure, no temporary file
    printed = capsys.readouterr().out
    assert "note:" not in printed and printed.count("wrote ") == len(expected)
    # results saved before the condition number: the rest, and why not (the CLI prints it
    # as a note line: tests/viz/test_plots.py, run --plots)
    old = load_results(saved["plain"])
    assert skipped_figures(old) == {"condition": "not drawn: the results have no "
                                    "'condition' array (saved before it was recorded)"}
    assert "condition" not in figures(old, views="top")


def test_plot_takes_result_files_of_each_mode(saved, tmp_path):
    files = [str(saved["plain"] / m / "result.npz") for m in ("considered", "ignored")]
    results = load_results(files)
    assert list(results) == ["considered", "ignored"]  # in the order given
    # a compare folder where one mode failed: the mode that is there
    import shutil

    half = tmp_path / "half"
    shutil.copytree(saved["plain"] / "considered", half / "considered")
    assert list(load_results(half)) == ["considered"]


def test_log_error_plot_shows_both_modes_and_the_tolerance(saved):
    results = load_results(saved["plain"])
    fig = figures(results, log=True)["ee_error"]
    lines = _lines(fig)
    tolerance = results["considered"].meta["accuracy"]["tolerance"]
    assert tolerance == 2e-8
    for mode, res in results.items():
        for i, ee in enumerate(("arm1_ee", "arm2_ee")):
            for j, axis in enumerate("xy"):
                line = lines[f"ee_error/{ee}/{axis}/{mode}"]
                np.testing.assert_array_equal(line.get_xdata(), res.t)
                np.testing.assert_array_equal(
                    line.get_ydata(), np.abs(res.ee_simulated[:, i, j] - res.ee_desired[:, i, j]))
    for ax in fig.axes:
        assert ax.get_yscale() == "log"
        assert ax.get_ylabel() in ("|error x| [m]", "|error y| [m]")
        low, high = ax.get_ylim()
        data = [line.get_ydata() for line in ax.get_lines() if "/tolerance/" not in line.get_gid()]
        peaks = [float(np.max(y)) for y in data]
        # both modes visible at once: ~cm (ignored) and below the tolerance (considered)
        assert max(peaks) > 1e-3 and min(peaks) < tolerance
        assert all(low < p <= high for p in peaks)
        (tol_line,) = [line for line in ax.get_lines() if "/tolerance/" in line.get_gid()]
        assert list(tol_line.get_ydata()) == [tolerance, tolerance]
        assert ax.get_legend() is None
    (legend,) = fig.legends  # once per figure: modes and tolerance
    assert [t.get_text() for t in legend.get_texts()] == [
        "momentum ignored", "momentum considered", "tolerance 2e-08 m"]
    assert "tolerance 2e-08 m" in fig.get_suptitle()
    # the linear plot names the tolerance too, in mm panels
    linear = figures(results)["ee_error"]
    assert all(ax.get_yscale() == "linear" for ax in linear.axes)
    assert "tolerance 2e-08 m" in linear.get_suptitle()


def test_condition_plot_draws_the_array_on_a_log_axis_with_the_threshold(saved):
    results = load_results(saved["condition"])
    assert skipped_figures(results) == {}
    fig = figures(results)["condition"]
    lines = _lines(fig)
    for mode, res in results.items():
        np.testing.assert_array_equal(lines[f"condition/{mode}"].get_ydata(),
                                      res.arrays["condition"])
        np.testing.assert_array_equal(lines[f"condition/{mode}"].get_xdata(), res.t)
    assert list(lines["condition/warn/0"].get_ydata()) == [WARN, WARN]
    (ax,) = fig.axes
    assert ax.get_yscale() == "log"
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "warn_condition 50" in texts
    peak = results["considered"].arrays["condition"]
    assert f"largest (considered): {peak.max():.3g} at 2.5 s" in texts
    # a scenario that does not set warn_condition has the default (1e3), and says so
    res = sr.Result.load(saved["plain"] / "considered")
    res.arrays["condition"] = results["considered"].arrays["condition"]
    fig = figures(res)["condition"]
    assert list(_lines(fig)["condition/warn/0"].get_ydata()) == [1e3, 1e3]
    assert "warn_condition 1e+03 (default)" in [t.get_text() for t in fig.legends[0].get_texts()]


def test_a_condition_array_of_the_wrong_shape_is_one_line_error(saved, tmp_path, capsys):
    res = sr.Result.load(saved["condition"] / "considered")
    res.arrays["condition"] = res.arrays["condition"][:-1]
    res.save(tmp_path / "bad")
    assert main(["plot", str(tmp_path / "bad"), "--out", str(tmp_path / "figs")]) == 2
    err = _one_line_error(capsys)
    bad = tmp_path / "bad" / "result.npz"  # the result contract (spacerobot/runs/contract.py)
    assert f"{bad}: key 'condition': expected shape (N) = (101,), got (100,)" in err
    assert not (tmp_path / "figs").exists()
    # one mode without it: the other is drawn, and the note names the missing one
    mixed = {"considered": sr.Result.load(saved["condition"] / "considered"),
             "ignored": sr.Result.load(saved["plain"] / "ignored")}
    assert set(_lines(figures(mixed)["condition"])) == {"condition/considered",
                                                        "condition/warn/0"}
    assert "momentum ignored not drawn" in skipped_figures(mixed)["condition"]


@pytest.fixture(scope="module")
def panda() -> sr.Result:
    """The dual-panda scenario's first second at dt = 50 ms: a 3-D robot, 3-D hand path."""
    scenario = sr.load_scenario("dual-panda")
    return sr.run(replace(scenario, duration=1.0), dt=0.05)


def test_snapshots_of_a_3d_task_are_not_top_views(panda, saved):
    results = {panda.mode: panda}
    robot = sr.load_robot(panda.meta["robot"])
    views = choose_views(results, robot)
    assert "top" not in views and "3d" in views
    fig = figure_snapshots(results, robot)
    names = [ax.name for ax in fig.axes]
    assert names.count("3d") == 1
    for ax in fig.axes:
        if ax.name == "3d":
            assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "y [m]",
                                                                           "z [m]")
        else:  # a vertical plane: z is drawn
            assert ax.get_ylabel() == "z [m]"
    # the paths drawn in the 3-D panel are the result's, in x, y and z
    line = _lines(fig)[f"snapshots/considered/3d/{panda.ee_names[0]}/simulated"]
    np.testing.assert_array_equal(np.array(line.get_data_3d()).T, panda.ee_simulated[:, 0])
    # the paper's planar robot in its plane: the top view alone
    paper = load_results(saved["plain"])
    assert choose_views(paper, sr.load_robot("paper_dual_arm")) == ("top",)
    # a view asked for is drawn as asked
    fig = figure_snapshots(results, robot, views="top,side")
    assert [ax.get_title() for ax in fig.axes] == ["momentum considered: top view (x–y)",
                                                   "momentum considered: side view (x–z)"]
    assert len(fig.legends) == 1


def test_views_are_checked(saved, tmp_path, capsys):
    assert parse_views("auto") is None and parse_views(None) is None
    assert parse_views("Side, 3d,side") == ("side", "3d")
    with pytest.raises(PlotError, match="'iso' unknown; valid: top, side, front, 3d"):
        parse_views("top,iso")
    out = tmp_path / "figs"
    assert main(["plot", str(saved["plain"]), "--out", str(out), "--view", "top,iso"]) == 2
    err = _one_line_error(capsys)
    assert "--view 'iso' unknown; valid: top, side, front, 3d (comma-separated), or auto" in err
    assert not out.exists()


def test_a_file_that_is_not_a_result_is_one_line_error(saved, tmp_path, capsys):
    text = tmp_path / "notes.txt"
    text.write_text("not a result\n", encoding="utf-8")
    out = tmp_path / "figs"
    for bad in (text, tmp_path / "missing.npz", tmp_path):
        assert main(["plot", str(saved["plain"] / "ignored"), str(bad), "--out",
                     str(out)]) == 2
        err = _one_line_error(capsys)
        assert str(bad) in err and ("not a spacerobot result file" in err or
                                    "not found" in err), err
        assert not out.exists()
    # two results of one mode
    assert main(["plot", str(saved["plain"] / "ignored"), str(saved["plain"] / "ignored"),
                 "--out", str(out)]) == 2
    assert "a second result with momentum 'ignored'" in _one_line_error(capsys)
    # --out that is a file
    assert main(["plot", str(saved["plain"]), "--out", str(text)]) == 2
    assert f"--out {text}: exists and is not a folder" in _one_line_error(capsys)
    with pytest.raises(ResultError, match="no result file given"):
        load_results([])


def test_a_failed_write_leaves_the_folder_as_it_was(tmp_path):
    from matplotlib.figure import Figure

    # write_figures writes any figures all or nothing: three small ones under the names of
    # the library's (drawing those costs ~1 s a save; the write is what is checked here)
    figs = {}
    for name in ("snapshots", "ee_error", "joints"):
        figs[name] = Figure(figsize=(2.0, 2.0))
        figs[name].add_subplot().plot([0.0, 1.0], [0.0, 1.0])

    def broken(*args, **kwargs):
        raise OSError(28, "No space left on device")

    figs["joints"].savefig = broken  # the third figure fails, the first two were drawn
    fresh = tmp_path / "new" / "figs"
    with pytest.raises(PlotError, match="joints.png: cannot write"):
        write_figures(figs, fresh)
    assert not (tmp_path / "new").exists()  # the folders made for it are gone too
    kept = tmp_path / "kept"
    kept.mkdir()
    (kept / "snapshots.png").write_bytes(b"old")
    with pytest.raises(PlotError):
        write_figures(figs, kept)
    assert [(p.name, p.read_bytes()) for p in kept.iterdir()] == [("snapshots.png", b"old")]


def test_write_plots_takes_a_saved_folder_and_writes_every_figure_in_every_format(saved,
                                                                                 tmp_path):
    """Also the claim of test_plots.py's former ``test_write_plots_writes_every_figure_in_
    every_format`` (merged: it drew paper-3's figures once more for the same writer)."""
    fmts = ("png", "svg", "pdf")
    paths = sr.write_plots(saved["condition"], tmp_path / "api", ",".join(fmts), dpi=30,
                           log=True, views=["side"])
    drawn = [name for name in FIGURES if name not in skipped_figures(
        load_results(saved["condition"]))]
    assert drawn[:5] == ["snapshots", "ee_error", "torques", "joints", "momentum"]
    assert [p.name for p in paths] == [f"{n}.{fmt}" for n in drawn for fmt in fmts]
    assert drawn == list(FIGURES)  # every figure (the results have the condition number)
    expected = {p.name for p in paths}
    assert {p.name for p in (tmp_path / "api").iterdir()} == expected  # no temp files
    for p in paths:
        head = p.read_bytes()[:8]
        assert head.startswith({"png": b"\x89PNG", "pdf": b"%PDF", "svg": b"<?xml"}[p.suffix[1:]])


# -- batch-plot ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def study(tmp_path_factory) -> Path:
    """A 4-run study of paper-1's first second: momentum x dt."""
    from spacerobot.runs.batch import run_study

    out = tmp_path_factory.mktemp("study") / "out"
    spec = sr.study_from_dict({"name": "dt", "base": "paper-1", "set": {"duration": 1.0},
                               "grid": {"momentum": ["ignored", "considered"],
                                        "dt": [0.05, 0.1]}})
    assert run_study(spec, out).exit_status == 0
    return out


def test_batch_plot_log_axes_and_labels_with_units(study, tmp_path):
    plot = sr.plot_study(study, "dt", "ee_err_mm.arm1_ee", hue="momentum", logy=True)
    (ax,) = plot.figure.axes
    assert (ax.get_xscale(), ax.get_yscale()) == ("linear", "log")
    assert ax.get_xlabel() == "dt [s]"  # a swept scenario key: its unit
    assert ax.get_ylabel() == "largest replayed end-effector error arm1_ee [mm]"
    # both modes on the log axis: cm and below 1e-5 mm
    ys = {key: y for key, _, y in plot.series}
    assert min(ys["ignored"]) > 1.0 and max(ys["considered"]) < 1e-4
    image = tmp_path / "f.png"
    assert main(["batch-plot", str(study), "--x", "dt", "--y", "final_base.yaw", "--hue",
                 "momentum", "--logx", "--logy", "--out", str(image)]) == 0
    assert image.read_bytes()[:4] == b"\x89PNG"
    plot = sr.plot_study(study, "dt", "final_base.x", hue="momentum", logx=True)
    assert plot.figure.axes[0].get_xscale() == "log"
    assert plot.figure.axes[0].get_ylabel() == "final satellite pose (replay) x [m]"
    plot = sr.plot_study(study, "dt", "final_base.yaw", hue="momentum")
    assert plot.figure.axes[0].get_ylabel() == "final satellite pose (replay) yaw [rad]"


def test_batch_plot_says_the_points_a_log_axis_cannot_show(study, capsys):
    summary = json.loads((study / "study.json").read_text(encoding="utf-8"))
    assert summary["swept"] == ["momentum", "dt"]
    # final_base.z of paper-1 (planar) is 0: nothing to draw on a log axis, and it says so
    plot = sr.plot_study(study, "dt", "final_base.z", hue="momentum", logy=True)
    assert plot.not_positive == 4
    assert "4 points ≤ 0 not shown on the log axis" in plot.figure.axes[0].get_title()
    assert main(["batch-plot", str(study), "--x", "dt", "--y", "final_base.z", "--hue",
                 "momentum", "--logy"]) == 0
    assert "note: 4 points ≤ 0 are not shown on the log axis" in capsys.readouterr().out


# -- batch-plot distributions (issue 16) --------------------------------------------------------
def _summary(folder: Path, rows: list[tuple[str, str, str]]) -> Path:
    """A study folder holding only a summary.csv: (momentum, status, saturation_share)."""
    folder.mkdir()
    lines = ["run,hash,momentum,status,saturation_share"]
    lines += [f"{k},h{k},{m},{status},{value}" for k, (m, status, value) in enumerate(rows)]
    (folder / "summary.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return folder


@pytest.mark.parametrize("kind, key", [("box", "boxes"), ("violin", "bodies")])
def test_batch_plot_draws_one_distribution_per_hue_value(tmp_path, kind, key):
    folder = _summary(tmp_path / "s", [
        ("a", "ok", "0.1"), ("b", "ok", "0.2"), ("a", "ok", "0.3"), ("c", "ok", "0.4"),
        ("b", "ok", "0.6"), ("c", "ok", "0.5"), ("a", "ok", "0.2")])
    plot = sr.plot_distribution(folder, "saturation_share", "momentum", kind=kind)
    assert len(plot.artists[key]) == 3  # a, b, c: in the order they first appear
    (ax,) = plot.figure.axes
    assert [t.get_text() for t in ax.get_xticklabels()] == ["a", "b", "c"]
    assert {hue: y for hue, _, y in plot.series} == {
        "momentum = a": [0.1, 0.3, 0.2], "momentum = b": [0.2, 0.6], "momentum = c": [0.4, 0.5]}
    assert [pos[0] for _, pos, _ in plot.series] == [1.0, 2.0, 3.0]  # at the ticks
    assert ax.get_legend() is None
    if kind == "box":
        got = [float(m.get_ydata()[0]) for m in plot.artists["medians"]]
    else:
        (lines,) = plot.artists["cmedians"]
        got = [float(seg[0][1]) for seg in lines.get_segments()]
    assert got == pytest.approx([0.2, 0.4, 0.45], rel=1e-12)  # the groups' medians
    image = tmp_path / f"{kind}.png"
    assert main(["batch-plot", str(folder), "--kind", kind, "--y", "saturation_share",
                 "--hue", "momentum", "--out", str(image)]) == 0
    assert image.read_bytes()[:4] == b"\x89PNG"


def test_batch_plot_box_of_a_study_has_the_metric_label(study):
    plot = sr.plot_distribution(study, "ee_err_mm.arm1_ee", "momentum", logy=True)
    assert len(plot.artists["boxes"]) == 2  # ignored, considered
    (ax,) = plot.figure.axes
    assert [t.get_text() for t in ax.get_xticklabels()] == ["ignored", "considered"]
    assert ax.get_ylabel() == "largest replayed end-effector error arm1_ee [mm]"
    assert (ax.get_xlabel(), ax.get_yscale()) == ("momentum", "log")
    values = {hue: y for hue, _, y in plot.series}
    assert min(values["momentum = ignored"]) > 1.0 and max(values["momentum = considered"]) < 1e-4
    assert main(["batch-plot", str(study), "--kind", "box", "--y", "final_base.x"]) == 0
    path = study / "plot-final_base.x-box.png"  # one box of every run
    assert path.is_file()
    path.unlink()  # (the fixture's folder is shared)


@pytest.mark.parametrize("kind, key", [("box", "boxes"), ("violin", "bodies")])
def test_batch_plot_groups_hue_values_within_x_categories(tmp_path, kind, key):
    """--x feedback --hue momentum: per x category, one distribution per hue value."""
    folder = tmp_path / "s"
    folder.mkdir()
    lines = ["run,hash,momentum,feedback,status,err"]
    values = {("ignored", "none"): [9.0, 11.0], ("considered", "none"): [8.0, 10.0],
              ("ignored", "pd"): [3.0, 4.0], ("considered", "pd"): [0.5, 0.7, 0.6]}
    k = 0
    for (mode, feedback), errs in values.items():
        for err in errs:
            lines.append(f"{k},h{k},{mode},{feedback},ok,{err}")
            k += 1
    (folder / "summary.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    plot = sr.plot_distribution(folder, "err", "momentum", x="feedback", kind=kind)
    assert len(plot.artists[key]) == 4
    (ax,) = plot.figure.axes
    assert [t.get_text() for t in ax.get_xticklabels()] == ["none", "pd"]
    assert ax.get_xlabel() == "feedback"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "momentum = ignored", "momentum = considered"]
    got = {name: (pos[0], y) for name, pos, y in plot.series}
    assert got == {"feedback = none, momentum = ignored": (0.8, [9.0, 11.0]),
                   "feedback = pd, momentum = ignored": (1.8, [3.0, 4.0]),
                   "feedback = none, momentum = considered": (1.2, [8.0, 10.0]),
                   "feedback = pd, momentum = considered": (2.2, [0.5, 0.7, 0.6])}
    colors = {tuple(np.asarray(a.get_facecolor()).ravel()[:3]) for a in plot.artists[key]}
    assert len(colors) == 2  # one per hue value
    assert main(["batch-plot", str(folder), "--kind", kind, "--x", "feedback", "--hue",
                 "momentum", "--y", "err"]) == 0
    assert (folder / f"plot-err-{kind}-by-momentum-per-feedback.png").is_file()


def test_batch_plot_distributions_count_what_they_leave_out(tmp_path, capsys):
    folder = _summary(tmp_path / "s", [
        ("ignored", "ok", "0.25"), ("ignored", "ok", "0.5"), ("ignored", "ok", ""),
        ("considered", "ok", "0.0"), ("considered", "failed", ""), ("considered", "ok", "0.1"),
        ("none", "ok", "")])
    plot = sr.plot_distribution(folder, "saturation_share", "momentum", kind="violin")
    assert len(plot.artists["bodies"]) == 2 and plot.empty == ["momentum = none"]
    assert (plot.not_ok, plot.no_value) == (1, 2)
    title = plot.figure.axes[0].get_title()
    assert title == ("1 failed runs not shown; 2 runs without a value not shown; "
                     "no value for momentum = none")
    assert plot.figure.axes[0].get_ylabel() == \
        "share of the replay's samples with a joint torque at its limit"
    assert main(["batch-plot", str(folder), "--kind", "box", "--y", "saturation_share",
                 "--hue", "momentum"]) == 0
    out = capsys.readouterr().out
    assert "note: 2 runs without a value of saturation_share are not plotted" in out
    assert "note: no run of momentum = none has a value of saturation_share (not drawn)" in out
    assert (folder / "plot-saturation_share-box-by-momentum.png").is_file()


@pytest.mark.parametrize("argv, message", [
    (["--kind", "bar", "--y", "saturation_share"],
     "--kind 'bar' unknown; valid: line, box, violin"),
    (["--y", "saturation_share"], "batch-plot: --kind line needs --x KEY"),
    (["--kind", "box", "--logx", "--y", "saturation_share"],
     "batch-plot: --logx is for --kind line; --kind box has categories along x"),
    (["--kind", "violin", "--y", "saturation_share", "--hue", "run"],
     "saturation_share of run = 0: a violin needs at least 2 different values, got 1 run(s) "
     "at 0.25; draw --kind 'box'"),
    (["--kind", "box", "--y", "nope", "--hue", "momentum"], "--y 'nope' is not a column"),
])
def test_batch_plot_distribution_errors_are_one_line(tmp_path, capsys, argv, message):
    folder = _summary(tmp_path / "s", [("ignored", "ok", "0.25"), ("considered", "ok", "0.5")])
    capsys.readouterr()
    assert main(["batch-plot", str(folder), *argv]) == 2
    assert message in _one_line_error(capsys)
    assert [p.name for p in folder.iterdir()] == ["summary.csv"]  # no figure written
