"""Benchmark: size of the HTML animation and its render time in headless Chromium.

Two pages, both momentum modes each (``compare``):

- ``kinova+z1``: issue 14's robot, built with ``spacerobot mount`` (example-robot-data's
  Kinova and Z1 arms on a 250 kg box, offline) and ``spacerobot template``, its holds turned
  into 1 s lines (output every 50 ms);
- ``paper-3``: the built-in scenario at dt = 10 ms (no meshes: boxes and cylinders).

For each page and mesh quality: the page's size [MB], the time to build it in Python [s],
and the render time [s] in Debian's Chromium driven by playwright (headless, software
WebGL, 800x600): from ``goto`` to the page's scene built (``window.spacerobotReady``) and
two animation frames drawn, the median over ``--rounds`` loads (a fresh browser profile
each), with the CPU time [s] the browser's processes spent meanwhile (less sensitive to
other work on the machine than the wall time; the load average is printed first).
Chromium's own start-up is not counted.

Run:  python scripts/bench_html.py [--mesh-quality 5000,full] [--rounds 3] [--pages paper-3]
      python scripts/bench_html.py --tree /work/main --mesh-quality default
            # another checkout (its own default mesh handling: "default" passes none)
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                  "--no-first-run", "--disable-background-networking"]
KINOVA_Z1 = ["--box", "250", "1.2", "1.0", "1.0",
             "--arm", "kinova", "0.6", "0.25", "0", "0", "1.5708", "0.25",
             "--arm", "z1", "0.6", "-0.25", "0", "0", "1.5708", "-0.25"]


def short_motion(toml: str) -> str:
    """The template's holds turned into 1 s lines of 5 cm (output every 50 ms)."""
    def line(match: re.Match[str]) -> str:
        start = [float(x) for x in match.group(1).split(",")]
        end = [start[0], start[1] - 0.035, start[2] + 0.035]
        return (f'trajectory = {{ type = "line", start = {start}, end = {end}, '
                f"t_accel = 0.3, t_cruise = 0.4, t_decel = 0.3 }}")

    toml = re.sub(r'trajectory = \{ type = "hold", position = \[([^\]]*)\] \}', line, toml)
    toml = re.sub(r"^duration = .*$", "duration = 1.0", toml, flags=re.M)
    return re.sub(r"^dt = .*$", "dt = 0.05", toml, flags=re.M)


def results(page: str, folder: Path) -> dict:
    """The results of a page's motion (both modes)."""
    import spacerobot as sr

    if page == "paper-3":
        return sr.compare("paper-3", dt=0.01)
    from spacerobot.cli import main

    urdf, toml = folder / "kz.urdf", folder / "kz.toml"
    with contextlib.redirect_stdout(io.StringIO()):  # their "wrote ..." lines
        made = main(["mount", "--out", str(urdf), *KINOVA_Z1]) == 0 and \
            main(["template", str(urdf), "--out", str(toml)]) == 0
    if not made:
        raise SystemExit("mount or template failed")
    toml.write_text(short_motion(toml.read_text()))
    return sr.compare(sr.load_scenario(toml))


def _browser_cpu() -> float:
    """CPU seconds of this process's children (playwright's driver and the browser)."""
    import psutil

    total = 0.0
    for child in psutil.Process().children(recursive=True):
        with contextlib.suppress(psutil.Error):
            cpu = child.cpu_times()
            total += cpu.user + cpu.system
    return total


def render_seconds(html: Path, rounds: int, folder: Path) -> list[tuple[float, float]]:
    """Wall and browser CPU seconds from ``goto`` to the scene built and two frames drawn,
    one pair per round."""
    from playwright.sync_api import sync_playwright

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("no chromium found (Debian: apt-get install chromium)")
    times = []
    with sync_playwright() as p:
        for k in range(rounds):
            ctx = p.chromium.launch_persistent_context(
                str(folder / f"profile-{html.stem}-{k}"), executable_path=chromium,
                headless=True, args=CHROMIUM_FLAGS, viewport={"width": 800, "height": 600})
            try:
                tab = ctx.new_page()
                start, cpu = time.perf_counter(), _browser_cpu()
                tab.goto(html.as_uri(), timeout=600_000)
                tab.wait_for_function("window.spacerobotReady === true", timeout=600_000)
                tab.evaluate("() => new Promise(r => requestAnimationFrame(() => "
                             "requestAnimationFrame(r)))")
                times.append((time.perf_counter() - start, _browser_cpu() - cpu))
            finally:
                ctx.close()
    return times


def main() -> None:
    """Measure and print one line per page and mesh quality."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mesh-quality", default="5000,full",
                        help="comma-separated qualities (full, faces per mesh, a fraction; "
                        "'default': the checkout's default, no argument passed)")
    parser.add_argument("--pages", default="kinova+z1,paper-3",
                        help="comma-separated among kinova+z1, paper-3")
    parser.add_argument("--rounds", type=int, default=3, help="page loads per measurement")
    parser.add_argument("--tree", type=Path, default=ROOT,
                        help="the checkout whose spacerobot is measured (default: this one)")
    parser.add_argument("--keep", type=Path, help="keep the pages in this folder")
    args = parser.parse_args()
    sys.path.insert(0, str(args.tree.resolve()))
    import spacerobot
    from spacerobot.viz.viewer import animation_html

    print(f"spacerobot from {Path(spacerobot.__file__).parent}; {args.rounds} load(s) each, "
          f"medians; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'page':10s} {'mesh quality':>12s} {'size [MB]':>10s} {'build [s]':>10s} "
          f"{'render [s]':>11s} {'browser CPU [s]':>16s}  (each load: wall [s])")
    with tempfile.TemporaryDirectory() as tmp:
        folder = args.keep or Path(tmp)
        folder.mkdir(parents=True, exist_ok=True)
        for page in args.pages.split(","):
            if page not in ("kinova+z1", "paper-3"):
                raise SystemExit(f"--pages: unknown page '{page}'; valid: kinova+z1, paper-3")
            made = results(page, folder)
            for quality in args.mesh_quality.split(","):
                options = {} if quality == "default" else {"mesh_quality": quality}
                start = time.perf_counter()
                text = animation_html(made, **options)
                build = time.perf_counter() - start
                html = folder / f"{page}-{quality}.html"
                html.write_text(text, encoding="utf-8")
                loads = render_seconds(html, args.rounds, folder)
                wall = [w for w, _ in loads]
                print(f"{page:10s} {quality:>12s} {html.stat().st_size / 1e6:10.2f} "
                      f"{build:10.1f} {statistics.median(wall):11.2f} "
                      f"{statistics.median(c for _, c in loads):16.2f}  "
                      f"({', '.join(f'{t:.2f}' for t in wall)})", flush=True)


if __name__ == "__main__":
    main()
