"""The README's first screen and Python example stay true."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test_first_screen_has_install_main_job_and_test_commands():
    first = _blocks("bash")[0]
    assert 'pip install -e ".[test]"' in first
    assert "spacerobot compare paper-3" in first
    assert "python -m pytest -q" in first
    ci = (README.parent / ".ci" / "run").read_text()
    assert 'pip install --no-input -e ".[test]"' in ci and "pytest -q" in ci


def test_python_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code = _blocks("python")[0]
    exec(compile(code, str(README), "exec"), {})
    assert (tmp_path / "out" / "paper-2" / "result.npz").is_file()
    assert "arm1_ee" in capsys.readouterr().out
