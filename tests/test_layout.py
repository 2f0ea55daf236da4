"""The package's layout rules (issue 13): no private name crosses a module boundary."""

from __future__ import annotations

import ast
from pathlib import Path

import spacerobot

PACKAGE = Path(spacerobot.__file__).parent


def _private_imports(path: Path) -> list[str]:
    """``module.name`` of every private name that ``path`` imports from spacerobot."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.ImportFrom):
            continue
        ours = node.level > 0 or (node.module or "").split(".")[0] == "spacerobot"
        for alias in node.names if ours else ():
            if alias.name.startswith("_") and not alias.name.startswith("__"):
                found.append(f"{'.' * node.level}{node.module or ''}.{alias.name}")
    return found


def test_no_module_imports_a_private_name_of_another() -> None:
    offenders = {str(p.relative_to(PACKAGE)): names for p in sorted(PACKAGE.rglob("*.py"))
                 if (names := _private_imports(p))}
    assert offenders == {}


def test_the_scan_finds_a_private_import(tmp_path: Path) -> None:
    module = tmp_path / "m.py"
    module.write_text("from ..runs.study import _hidden, shown\nfrom os import _exit\n"
                      "from spacerobot.model import _tree\nfrom ._version import __version__\n")
    assert _private_imports(module) == ["..runs.study._hidden", "spacerobot.model._tree"]
