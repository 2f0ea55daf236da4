"""Quick to start: what ``import spacerobot``, the CLI's parser and a robot load import.

Each check runs in a fresh interpreter (this one has imported everything already) and looks
at ``sys.modules``, not at timings (those are ``scripts/bench_startup.py``'s).
"""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("scipy", "yourdfpy", "trimesh", "meshcat", "matplotlib", "dask")


def _imported(code: str) -> set[str]:
    """Top-level packages imported after running ``code`` in a fresh interpreter."""
    script = (f"import sys\n{code}\n"
              "import json; print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          cwd=ROOT, timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    return set(json.loads(done.stdout.strip().splitlines()[-1]))


def test_import_spacerobot_imports_nothing_heavy() -> None:
    imported = _imported("import spacerobot")
    assert not imported & {*HEAVY, "pinocchio", "numpy"}, imported & {*HEAVY, "pinocchio"}


def test_public_names_load_on_use() -> None:
    imported = _imported("import spacerobot as sr\nassert callable(sr.run)\n"
                         "assert callable(sr.mount) and 'run' in dir(sr)")
    assert "pinocchio" in imported
    assert not imported & set(HEAVY), imported & set(HEAVY)


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["run", "--help"],
                                  ["batch", "--help"]])
def test_cli_parser_imports_no_pinocchio(argv: list[str]) -> None:
    imported = _imported("from spacerobot.cli import main\n"
                         f"try:\n    main({argv!r})\nexcept SystemExit:\n    pass")
    assert not imported & {*HEAVY, "pinocchio", "numpy"}, imported & {*HEAVY, "pinocchio"}


def test_loading_a_builtin_robot_imports_no_trimesh() -> None:
    imported = _imported("import spacerobot as sr\nsr.load_robot('paper_dual_arm')")
    assert "pinocchio" in imported
    assert not imported & {"trimesh", "yourdfpy", "scipy", "meshcat", "matplotlib"}


def test_a_run_imports_no_scipy_trimesh_or_viewer(tmp_path) -> None:
    """A newcomer's ``spacerobot run paper-3 --out DIR`` (square tasks, no meshes) needs
    none of the heavy libraries: scipy's import alone was 1.2 s of it (splines, LAPACK)."""
    out = tmp_path / "out"
    imported = _imported("from spacerobot.cli import main\n"
                         f"main(['run', 'paper-3', '--dt', '0.05', '--out', {str(out)!r}])")
    assert (out / "result.npz").is_file()
    assert not imported & set(HEAVY), imported & set(HEAVY)


def _yourdfpy_says(root) -> str:
    """What yourdfpy's reading and validation say of ``root`` ("clean" when nothing)."""
    import yourdfpy

    try:
        robot = yourdfpy.URDF._parse_robot(xml_element=root)
    except (ValueError, TypeError, AttributeError, KeyError, IndexError) as exc:
        return f"cannot read: {exc}"
    checker = yourdfpy.URDF(robot=robot, build_scene_graph=False, load_meshes=False)
    checker._errors = []
    for link in robot.links:
        checker._validate_link(link)
    for joint in robot.joints:
        checker._validate_joint(joint)
    return "; ".join(e.msg for e in checker._errors) or "clean"


def _urdfs() -> list[Path]:
    from spacerobot.model.robot import builtin_models

    files = sorted((ROOT / "tests" / "data").rglob("*.urdf")) + list(builtin_models().values())
    import example_robot_data

    erd = Path(example_robot_data.getModelPath("panda_description"))
    return files + sorted(erd.rglob("*.urdf"))[::8]


def test_pre_scan_skips_yourdfpy_only_when_it_would_find_nothing() -> None:
    from lxml import etree

    from spacerobot.model.urdf import _yourdfpy_finds_nothing

    roots = []
    for path in _urdfs():
        try:
            root = etree.parse(str(path), etree.XMLParser(remove_blank_text=True)).getroot()
        except etree.XMLSyntaxError:
            continue
        etree.strip_tags(root, etree.Comment)
        roots.append(root)
    # and a few defects yourdfpy reports (or cannot read past)
    defects = []
    paper = next(r for r in roots if r.get("name") == "paper_dual_arm")
    for xpath, key, value in ((".//link", "name", ""), (".//joint", "type", "ball"),
                              (".//joint/parent", "link", ""),
                              (".//joint[@type='revolute']/limit", "effort", None),
                              (".//joint/origin", "rpy", "0 0"),
                              (".//inertia", "ixx", "two")):
        root = copy.deepcopy(paper)
        element = root.find(xpath)
        if element is None:
            continue
        if value is None:
            del element.attrib[key]
        else:
            element.set(key, value)
        defects.append(root)
    fixed = copy.deepcopy(paper)  # a fixed joint whose <limit> has no effort or velocity
    fixed.find(".//joint").set("type", "fixed")
    for key in ("effort", "velocity"):
        del fixed.find(".//joint/limit").attrib[key]
    defects.append(fixed)
    assert len(defects) == 7
    skipped = 0
    for root in roots + defects:
        if _yourdfpy_finds_nothing(root):
            skipped += 1
            assert _yourdfpy_says(root) == "clean", etree.tostring(root)[:200]
    assert skipped >= 4  # the plain files (the built-in models among them) skip yourdfpy
    for root in defects:
        assert not _yourdfpy_finds_nothing(root)
        assert _yourdfpy_says(root) != "clean"
