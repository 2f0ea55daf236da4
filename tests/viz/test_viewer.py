"""Browser playback: the self-contained HTML export, rendered in headless Chromium; the
live meshcat server (127.0.0.1 only, no orphan process); bad inputs of ``view``."""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import spacerobot as sr
from spacerobot.cli import main
from spacerobot.viz.viewer import LiveViewer, Scene, animation_html, write_html

DATA = Path(__file__).resolve().parents[1] / "data"
MESH_SCENARIO = DATA / "mesh_arm" / "mesh_arm.toml"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                  "--no-first-run", "--disable-background-networking"]

# one process with the other users of paper3_compared (tests/conftest.py): run once
pytestmark = pytest.mark.xdist_group("paper-3-compared")


@pytest.fixture(scope="module")
def both(paper3_compared):
    return paper3_compared  # sr.compare("paper-3", dt=0.01), shared (tests/conftest.py)


@pytest.fixture(scope="module")
def paper3_scene(both) -> Scene:
    return Scene(both)  # read only, as the results


@pytest.fixture(scope="module")
def paper3_page(both) -> str:
    return animation_html(both)  # Scene(both).html(), built once for the tests that read it


@pytest.fixture(scope="module")
def mesh_compared() -> dict[str, sr.Result]:
    """Both modes of the mesh-arm scenario (tests/data/mesh_arm), computed once."""
    return sr.compare(sr.load_scenario(MESH_SCENARIO))


@pytest.fixture(scope="module")
def saved(both, tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    return {mode: res.save(root / mode) for mode, res in both.items()}


#: The robot of issue 14 (a 79 MB page before its meshes were decimated and shared).
KINOVA_Z1 = ["--box", "250", "1.2", "1.0", "1.0",
             "--arm", "kinova", "0.6", "0.25", "0", "0", "1.5708", "0.25",
             "--arm", "z1", "0.6", "-0.25", "0", "0", "1.5708", "-0.25"]


def _short_motion(toml: str) -> str:
    """The template's holds turned into 1 s lines of 5 cm (output every 50 ms)."""
    def line(match: re.Match) -> str:
        start = [float(x) for x in match.group(1).split(",")]
        end = [start[0], start[1] - 0.035, start[2] + 0.035]
        return (f'trajectory = {{ type = "line", start = {start}, end = {end}, '
                f't_accel = 0.3, t_cruise = 0.4, t_decel = 0.3 }}')

    toml = re.sub(r'trajectory = \{ type = "hold", position = \[([^\]]*)\] \}', line, toml)
    toml = re.sub(r"^duration = .*$", "duration = 1.0", toml, flags=re.M)
    return re.sub(r"^dt = .*$", "dt = 0.05", toml, flags=re.M)


@pytest.fixture(scope="module")
def kinova_z1(tmp_path_factory) -> dict[str, sr.Result]:
    """Both modes of a short motion of the Kinova + Z1 robot built with ``spacerobot mount``
    and ``spacerobot template`` (example-robot-data's arms, offline)."""
    folder = tmp_path_factory.mktemp("kinova_z1")
    urdf, toml = folder / "kz.urdf", folder / "kz.toml"
    assert main(["mount", "--out", str(urdf), *KINOVA_Z1]) == 0
    assert main(["template", str(urdf), "--out", str(toml)]) == 0
    toml.write_text(_short_motion(toml.read_text()))
    assert toml.read_text().count('type = "line"') == 2
    return sr.compare(sr.load_scenario(toml))


@pytest.fixture(scope="module")
def kinova_z1_scene(kinova_z1) -> Scene:
    return Scene(kinova_z1)  # the default mesh quality


# -- the HTML file ---------------------------------------------------------------------------
def _decoded_commands(page: str) -> list[dict]:
    import umsgpack

    blobs = json.loads(re.search(r"var commands = (\[.*?\]);", page, re.S).group(1))
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def test_html_is_self_contained_and_holds_the_motion(both, paper3_page, paper3_scene):
    page = paper3_page  # animation_html(both)
    assert not re.search(r"<(script|link|img|iframe)[^>]*\b(src|href)\s*=", page)  # all inline
    assert not re.search(r"https?://(?!www\.w3\.org)", page)  # no URL to fetch from
    assert "fetch(" not in page.split("var viewer = new MeshCat.Viewer")[1]
    cmds = _decoded_commands(page)
    anim = [c for c in cmds if c["type"] == "set_animation"]
    assert len(anim) == 1
    clips = {a["path"]: a["clip"] for a in anim[0]["animations"]}
    scene = paper3_scene  # Scene(both)
    # the satellite's animated position is the replayed base position, in both modes
    for mode in ("ignored", "considered"):
        clip = clips[f"/meshcat/spacerobot/{mode}/robot/satellite_0"]
        pos = next(t for t in clip["tracks"] if t["name"] == ".position")
        values = np.array([k["value"] for k in pos["keys"]])
        np.testing.assert_allclose(values, both[mode].q_simulated[scene.index, :3], atol=1e-12)
        assert [k["time"] for k in pos["keys"]] == list(range(len(scene.index)))
        assert clip["fps"] == pytest.approx(1.0 / (scene.stride * 0.01))
    # the ignored robot is semi-transparent, the considered one opaque
    objs = {c["path"]: c["object"] for c in cmds if c["type"] == "set_object"}
    ghost = objs["/meshcat/spacerobot/ignored/robot/satellite_0/shape"]["materials"][0]
    solid = objs["/meshcat/spacerobot/considered/robot/satellite_0/shape"]["materials"][0]
    assert ghost["transparent"] and ghost["opacity"] < 0.5
    assert solid["opacity"] == 1.0
    # desired paths drawn as lines with the reference points
    line = objs["/meshcat/spacerobot/desired/arm1_ee"]
    pts = np.frombuffer(line["geometries"][0]["data"]["attributes"]["position"]["array"].data,
                        dtype=np.float32).reshape(-1, 3)
    np.testing.assert_allclose(pts, both["considered"].ee_desired[:, 0], atol=1e-6)
    # three force arrows per mode (satellite, both end-effectors), scaled by |F|
    arrows = [p for p in clips if "/forces/" in p]
    assert len(arrows) == 6
    scale = next(t for t in clips[arrows[0]]["tracks"] if t["name"] == ".scale")
    assert scale["keys"][0]["value"][0] == pytest.approx(np.hypot(1.0, 0.6) * scene.force_scale)
    assert "1 m of arrow" in page and "semi-transparent" in page


def test_mesh_visuals_are_embedded(mesh_compared):
    result = mesh_compared["considered"]  # sr.run(sr.load_scenario(MESH_SCENARIO)): its mode
    assert result.meta["scenario"]["momentum"] == "considered"
    # full: the mesh files themselves, inline
    objs = [c["object"] for c in _decoded_commands(animation_html(result, mesh_quality="full"))
            if c["type"] == "set_object"]
    formats = sorted(g.get("format", "") for o in objs for g in o["geometries"]
                     if g["type"].startswith("_meshfile"))
    assert formats == ["dae", "stl"]
    dae = next(g for o in objs for g in o["geometries"] if g.get("format") == "dae")
    assert "<COLLADA" in dae["data"]  # the mesh itself, inline
    # the default: triangles decimated to the budget, as typed arrays (the UR5 wrist mesh
    # has 1658 faces: kept; at 500 faces per mesh both meshes are reduced)
    scene = Scene(result, mesh_quality=500)
    page = scene.html()
    assert "example-robot-data" not in page.split("var commands")[0][-2000:]
    meshes = [g for g in scene.geometries if g.key is not None]
    assert sorted(g.source_faces for g in meshes) == [424, 1658]
    assert all(0.9 * min(500, g.source_faces) <= g.faces <= 500 for g in meshes)
    objs = {c["path"]: c["object"] for c in _decoded_commands(page) if c["type"] == "set_object"}
    wrist = objs["/meshcat/spacerobot/considered/robot/arm_link1_0/shape"]
    index = wrist["geometries"][0]["data"]["index"]
    assert wrist["geometries"][0]["type"] == "BufferGeometry"
    faces = scene.geometries[[o.name for o in scene.visuals.geometryObjects]
                             .index("arm_link1_0")].faces
    assert len(index["array"].data) == 2 * 3 * faces <= 2 * 3 * 500  # 16-bit indices
    # the mesh's scale (2) is in its vertices, not in a transform any more
    position = np.frombuffer(wrist["geometries"][0]["data"]["attributes"]["position"]["array"]
                             .data, np.float32).reshape(-1, 3)
    assert np.ptp(position, axis=0).max() == pytest.approx(0.15, rel=0.03)  # 2 × 7.5 cm


def _robot_objects(page: str) -> dict[str, dict]:
    return {c["path"]: c["object"] for c in _decoded_commands(page)
            if c["type"] == "set_object" and "/robot/" in c["path"]}


def test_shared_meshes_are_embedded_once(kinova_z1_scene):
    scene = kinova_z1_scene
    objs = _robot_objects(scene.html())
    meshes = [o for o in scene.visuals.geometryObjects if o.meshPath.endswith(".dae")]
    files = {(o.meshPath, tuple(o.meshScale)) for o in meshes}
    assert (len(meshes), len(files)) == (26, 20)  # Kinova's rings and fingers repeat
    tags = [o["object"].get("userData", {}) for o in objs.values()]
    carriers = [t["spacerobotMesh"] for t in tags if "spacerobotMesh" in t]
    refs = [t["spacerobotMeshOf"] for t in tags if "spacerobotMeshOf" in t]
    assert sorted(carriers) == list(range(20))  # one copy per mesh file, both modes together
    assert len(refs) == 2 * 26 - 20 and set(refs) <= set(carriers)
    data = [g["data"]["attributes"]["position"]["array"].data for o in objs.values()
            for g in o["geometries"] if g["type"] == "BufferGeometry"]
    assert len([d for d in data if len(d) > 36]) == 20  # the rest: one-triangle placeholders
    assert len({d for d in data if len(d) > 36}) == 20
    # ring_big.dae: three Kinova links, two modes, one copy
    ring = [p for p, key in scene.shared.items() if key[0].endswith("ring_big.dae")]
    assert len(ring) == 6
    ring_tags = [objs[f"/meshcat/{p}"]["object"].get("userData", {}) for p in ring]
    assert sum("spacerobotMesh" in t for t in ring_tags) == 1
    # the live viewer's commands (no script on its page to resolve a reference) carry all
    live = [c for c in scene.commands() if type(c).__name__ == "SetObject"]
    assert not any("userData" in c.lower()["object"]["object"] for c in live)


def test_full_quality_embeds_each_mesh_file_once(mesh_compared):
    objs = _robot_objects(animation_html(mesh_compared, mesh_quality="full"))
    daes = [g["data"] for o in objs.values() for g in o["geometries"]
            if g.get("format") == "dae"]
    assert len(daes) == 1 and "<COLLADA" in daes[0]  # two modes, one copy
    assert sum("spacerobotMeshOf" in o["object"].get("userData", {}) for o in objs.values()) == 2


def _in_view(scene: Scene, points: np.ndarray) -> np.ndarray:
    """Each point's position in the view, as a fraction of the half field of view (meshcat's
    75° camera, up = world z, looking at the target): <= 1 means seen in a square window."""
    forward = scene.camera_target - scene.camera_position
    depth_axis = forward / np.linalg.norm(forward)
    right = np.cross(depth_axis, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, depth_axis)
    rel = points - scene.camera_position
    depth = rel @ depth_axis
    assert np.all(depth > 0.01)  # in front of the camera
    tan = np.tan(np.radians(75.0 / 2))
    return np.maximum(np.abs(rel @ right), np.abs(rel @ up)) / (depth * tan)


@pytest.mark.parametrize("which", ["kinova_z1_scene", "paper-3"])
def test_camera_frames_the_robot_and_the_paths(which, request):
    scene = request.getfixturevalue(which if which != "paper-3" else "paper3_scene")
    lo, hi = scene.box
    assert np.all(lo <= scene.camera_target) and np.all(scene.camera_target <= hi)
    # the box holds every body's origin over the motion and the paths (desired, replayed)
    held = [np.asarray(t.position) for p, t in scene.tracks.items() if "/robot/" in p]
    for res in scene.results.values():
        held += [res.ee_desired.reshape(-1, 3), res.ee_simulated.reshape(-1, 3)]
    held = np.vstack(held)
    assert np.all(held >= lo - 1e-12) and np.all(held <= hi + 1e-12)
    # the whole box is in view, and fills it (not a far-away satellite in the middle)
    corners = np.array([[a[0], b[1], c[2]] for a in (lo, hi) for b in (lo, hi) for c in (lo, hi)])
    seen = _in_view(scene, corners)
    assert seen.max() <= 1.0 and seen.max() > 0.85
    # the page's camera is there: the scene shifted by -target, the eye at position - target
    page = request.getfixturevalue("paper3_page") if which == "paper-3" else scene.html()
    cmds = _decoded_commands(page)
    shift = next(c for c in cmds if c["type"] == "set_transform"
                 and c["path"] == "/meshcat/spacerobot")
    np.testing.assert_allclose(np.reshape(shift["matrix"], (4, 4), order="F")[:3, 3],
                               -scene.camera_target, atol=1e-6)
    eye = next(c for c in cmds if c["type"] == "set_property" and c["property"] == "position")
    x, y, z = scene.camera_position - scene.camera_target
    np.testing.assert_allclose(eye["value"], [x, z, -y], atol=1e-9)  # meshcat's y-up frame
    if which == "kinova_z1_scene":  # the arms reach out of the satellite's 1.2 m box
        assert hi[0] > 1.2 and hi[1] > 0.8


def _chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        path = None
    if path is None:
        reason = "system chromium or the playwright package is missing"
        if os.environ.get("CI") == "true":
            pytest.fail(f"{reason}: .ci/run must install them")
        pytest.skip(reason)
    return path


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """Headless Chromium (playwright), started once for the module's pages (a start costs
    ~3 s of CPU); each test opens a page of its own and closes it."""
    chromium = _chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("profile")), executable_path=chromium, headless=True,
            args=CHROMIUM_FLAGS, viewport={"width": 800, "height": 600})
        try:
            yield ctx
        finally:
            ctx.close()


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)


def test_html_renders_in_headless_chromium(both, browser, tmp_path):
    html = write_html(both, tmp_path / "paper-3.html")
    requests: list[str] = []
    page = browser.new_page()
    try:
        page.on("request", lambda r: requests.append(r.url))
        page.goto(html.as_uri())
        page.wait_for_function("window.spacerobotReady === true", timeout=60000)
        page.evaluate("viewer.animator.pause()")

        def shot(t: float, robot_visible: bool = True) -> np.ndarray:
            page.evaluate(f"""() => {{
                for (const m of ["ignored", "considered"]) {{
                    viewer.scene_tree.find(["meshcat", "spacerobot", m, "robot"])
                        .set_property("visible", {str(robot_visible).lower()});
                }}
                viewer.animator.seek({t});
                viewer.set_dirty();
            }}""")
            page.evaluate("() => new Promise(r => requestAnimationFrame(() => "
                          "requestAnimationFrame(r)))")
            return _pixels(page.locator("canvas").first.screenshot())

        masks = []
        for t in (0.5, 4.5):
            shown, hidden = shot(t, True), shot(t, False)
            assert shown.std() > 10  # not a blank or uniform canvas
            masks.append(np.abs(shown - hidden).sum(axis=2) > 30)  # the robot's pixels
    finally:
        page.close()
    early, late = masks
    assert early.sum() > 2000 and late.sum() > 2000
    moved = np.logical_xor(early, late).sum()
    assert moved > 0.2 * early.sum()  # the arms moved between the two times
    assert requests == [html.as_uri()]  # nothing but the page itself


def test_kinova_z1_page_is_small_and_renders(kinova_z1_scene, browser, tmp_path):
    """Issue 14's robot: 79 MB and a blank page for tens of seconds before; now <= 10 MB
    (render times: scripts/bench_html.py)."""
    scene = kinova_z1_scene
    html = tmp_path / "kinova_z1.html"
    html.write_text(scene.html(), encoding="utf-8")
    assert html.stat().st_size <= 10e6
    expected = sorted(3 * g.faces for g in scene.geometries if g.faces is not None) * 2
    requests: list[str] = []
    page = browser.new_page()
    try:
        page.on("request", lambda r: requests.append(r.url))
        page.goto(html.as_uri(), timeout=60000)
        page.wait_for_function("window.spacerobotReady === true", timeout=60000)
        page.evaluate("viewer.animator.pause(); viewer.animator.seek(0.5)")
        # every mesh drawn with its own triangles (no placeholder left, 16-bit indices read)
        counts = page.evaluate("""() => {
            const out = [];
            viewer.scene.traverse(o => {
                if (o.isMesh && o.userData && (o.userData.spacerobotMesh !== undefined
                        || o.userData.spacerobotMeshOf !== undefined)) {
                    out.push(o.geometry.index.count);
                }
            });
            return out;
        }""")
        assert sorted(counts) == sorted(expected)

        def shot(robot_visible: bool) -> np.ndarray:
            page.evaluate(f"""() => {{
                for (const m of ["ignored", "considered"]) {{
                    viewer.scene_tree.find(["meshcat", "spacerobot", m, "robot"])
                        .set_property("visible", {str(robot_visible).lower()});
                }}
                viewer.set_dirty();
            }}""")
            page.evaluate("() => new Promise(r => requestAnimationFrame(() => "
                          "requestAnimationFrame(r)))")
            return _pixels(page.locator("canvas").first.screenshot())

        shown, hidden = shot(True), shot(False)
    finally:
        page.close()
    assert shown.std() > 10  # not a blank or uniform canvas
    robot = np.abs(shown - hidden).sum(axis=2) > 30
    assert robot.sum() > 5000
    rows, cols = np.nonzero(robot)
    # framed: the robot is not cut off by the window's edges and is not a speck in it
    assert rows.min() > 2 and cols.min() > 2
    assert rows.max() < robot.shape[0] - 3 and cols.max() < robot.shape[1] - 3
    assert max(np.ptp(rows) / robot.shape[0], np.ptp(cols) / robot.shape[1]) > 0.4
    assert requests == [html.as_uri()]


# -- the live viewer -------------------------------------------------------------------------
def _listening(pid: int) -> list[tuple[str, int]]:
    import psutil

    return [(c.laddr.ip, c.laddr.port) for c in psutil.Process(pid).net_connections("inet")
            if c.status == psutil.CONN_LISTEN]


def _refused(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(2.0)
        try:
            s.connect((host, port))
        except ConnectionRefusedError:
            return True
        return False


def _check_loopback_only(server_pid: int, url: str) -> None:
    port = int(re.search(r":(\d+)/", url).group(1))
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/static/", timeout=10) as reply:
        assert reply.status == 200 and b"MeshCat" in reply.read()
    sockets = _listening(server_pid)
    assert sockets and all(ip == "127.0.0.1" for ip, _ in sockets), sockets
    # another address of this machine: 127.0.0.2 is local too, and a server listening on
    # all interfaces (meshcat's default) would answer there; ours must refuse it
    assert _refused("127.0.0.2", port)


def test_live_viewer_api_binds_loopback_and_leaves_no_process(both):
    import psutil

    # 5 frames/s: each frame of play() is one request per animated node to the server; the
    # default 30 frames/s only sends 6 times as many of the same requests
    with LiveViewer(both["considered"], fps=5.0) as viewer:
        pid = viewer.pid
        assert psutil.pid_exists(pid)
        _check_loopback_only(pid, viewer.url)
        viewer.show(2.0)
        viewer.play(speed=50.0, loops=1)
    assert viewer.pid is None
    assert not psutil.pid_exists(pid)


def _start_cli_view(result: Path) -> tuple[subprocess.Popen, int, str]:
    import psutil

    env = dict(os.environ, PYTHONPATH=str(Path(sr.__file__).parent.parent))
    proc = subprocess.Popen([sys.executable, "-m", "spacerobot", "view", str(result)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)
    line = proc.stdout.readline()
    assert "127.0.0.1" in line, line + proc.stderr.read()
    url = line.split()[-1]
    children = psutil.Process(proc.pid).children()
    assert len(children) == 1
    return proc, children[0].pid, url


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_cli_view_stops_its_server_on_signal(saved, sig):
    import psutil

    proc, server, url = _start_cli_view(saved["considered"])
    try:
        _check_loopback_only(server, url)
        time.sleep(0.5)  # playing
        proc.send_signal(sig)
        assert proc.wait(timeout=20) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "viewer stopped" in proc.stderr.read()
    assert not psutil.pid_exists(server)


def test_server_exits_when_its_viewer_is_killed(saved):
    import psutil

    proc, server, _ = _start_cli_view(saved["considered"])
    proc.kill()  # no chance to clean up: the server notices it lost its parent
    proc.wait(timeout=10)
    psutil.Process(server).wait(timeout=10)
    assert not psutil.pid_exists(server)


# -- bad input -------------------------------------------------------------------------------
def _view_error(argv: list[str], capsys) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("spacerobot: error: ")
    return err


def test_view_rejects_a_result_of_another_robot(saved, tmp_path, capsys):
    target = tmp_path / "out.html"
    err = _view_error(["view", str(saved["considered"]), "--robot",
                       str(DATA / "mesh_arm" / "mesh_arm.urdf"), "--html", str(target)], capsys)
    assert "made with" in err and "arm1_joint1" in err and "arm_joint1" in err
    assert str(saved["considered"]) in err
    assert not target.exists() and list(tmp_path.iterdir()) == []


def test_view_rejects_a_result_missing_a_key(saved, tmp_path, capsys):
    with np.load(saved["considered"]) as npz:
        arrays = {k: npz[k] for k in npz.files if k != "q_simulated"}
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)
    err = _view_error(["view", str(bad), "--html", str(tmp_path / "out.html")], capsys)
    assert "missing keys: q_simulated" in err and str(bad) in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.npz"]


def test_view_rejects_a_file_that_is_not_a_result(tmp_path, capsys):
    bad = tmp_path / "notes.npz"
    bad.write_text("not an archive")
    err = _view_error(["view", str(bad), "--html", str(tmp_path / "out.html")], capsys)
    assert "not a spacerobot result file" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.npz"]


def test_view_rejects_two_results_of_one_mode(saved, capsys):
    err = _view_error(["view", str(saved["ignored"]), str(saved["ignored"]), "--html",
                       "/nonexistent-dir/x.html"], capsys)
    assert "folder /nonexistent-dir does not exist" in err  # checked before reading


def test_run_checks_html_target_before_running(tmp_path, capsys):
    err = _view_error(["run", "paper-3", "--dt", "0.01", "--out", str(tmp_path / "out"),
                       "--html", str(tmp_path / "missing" / "a.html")], capsys)
    assert "--html" in err and "does not exist" in err
    assert list(tmp_path.iterdir()) == []


def test_cli_view_writes_html_of_a_compare_folder(saved, tmp_path, capsys):
    folder = saved["considered"].parent.parent
    target = tmp_path / "both.html"
    assert main(["view", str(folder), "--html", str(target), "--mesh-quality", "full"]) == 0
    page = target.read_text()
    assert "/meshcat/spacerobot/ignored/robot" in json.dumps(
        [c.get("path") for c in _decoded_commands(page)])
    assert [p.name for p in tmp_path.iterdir()] == ["both.html"]  # no temporary file left


@pytest.mark.parametrize("value", ["abc", "0", "11", "1.5", "-0.2", "nan", "1.0"])
def test_cli_rejects_a_bad_mesh_quality(saved, tmp_path, capsys, value):
    target = tmp_path / "out.html"
    err = _view_error(["view", str(saved["considered"]), "--html", str(target),
                       "--mesh-quality", value], capsys)
    assert f"--mesh-quality {value}" in err or f"--mesh-quality '{value}'" in err
    assert "valid: full" in err and "face budget" in err and "fraction" in err
    assert list(tmp_path.iterdir()) == []


def test_run_and_compare_check_the_mesh_quality_before_running(tmp_path, capsys):
    err = _view_error(["run", "paper-3", "--out", str(tmp_path / "out"), "--html",
                       str(tmp_path / "a.html"), "--mesh-quality", "0.0"], capsys)
    assert "--mesh-quality 0.0" in err and "valid: full" in err
    err = _view_error(["compare", "paper-3", "--out", str(tmp_path / "out"),
                       "--mesh-quality", "2000"], capsys)
    assert "applies to the HTML page: give --html FILE too" in err
    assert list(tmp_path.iterdir()) == []
