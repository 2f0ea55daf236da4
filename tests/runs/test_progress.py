"""Progress reporting: the loops call their hook up to the last step; a bar is drawn on a
terminal only."""

from __future__ import annotations

import io
from dataclasses import replace

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.runs.progress import terminal_progress


def test_run_reports_plan_and_replay_up_to_the_last_step():
    calls: list[tuple[str, int, int]] = []
    # (summary outputs: the same loops, the same calls)
    result = sr.run("paper-3", dt=0.01, progress=lambda *a: calls.append(a), outputs="summary")
    n = len(result.t)
    for stage in ("plan", "replay"):
        done = [d for s, d, total in calls if s == stage]
        assert {total for s, _, total in calls if s == stage} == {n}
        assert done == sorted(done) and done[-1] == n and len(done) >= n // 50


def test_compare_prefixes_the_mode():
    calls: list[str] = []
    # (the first 2.5 s of paper-1: the stages are the same on any length)
    scenario = replace(sr.load_scenario("paper-1"), duration=2.5)
    sr.compare(scenario, dt=0.05, progress=lambda s, d, t: calls.append(s))
    assert list(dict.fromkeys(calls)) == ["ignored plan", "ignored replay", "considered plan",
                                          "considered replay"]


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_bar_only_on_a_terminal():
    with terminal_progress(io.StringIO()) as progress:
        assert progress is None
    stream = _Tty()
    with terminal_progress(stream, label="considered") as progress:
        assert progress is not None
        progress("plan", 50, 100)
        progress("plan", 100, 100)
    text = stream.getvalue()
    assert "considered plan" in text and "100/100" in text


def test_cli_is_quiet_when_not_on_a_terminal(tmp_path, capsys):
    assert main(["run", "paper-1", "--dt", "0.05", "--out", str(tmp_path)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    assert "step/s" not in captured.out
