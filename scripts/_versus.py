"""Two checkouts timed side by side: child processes of one benchmark, alternated.

``alternate`` runs ``script --child-json ARGS`` once per round for each tree (``PYTHONPATH``
set to it; the order alternates, old-new then new-old, so that a drift of the machine's
load hits both alike) and collects the JSON each child prints on its last line; ``report``
prints the medians and the new/old ratio of each figure.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from pathlib import Path


def alternate(script: Path, old: Path, new: Path, args: list[str], rounds: int,
              ) -> dict[str, list[dict]]:
    """Per tree ("old", "new"), the JSON figures of ``rounds`` child runs."""
    trees = {"old": Path(old).resolve(), "new": Path(new).resolve()}
    out: dict[str, list[dict]] = {"old": [], "new": []}
    for k in range(rounds):
        for name in (("old", "new") if k % 2 == 0 else ("new", "old")):
            env = {**os.environ, "PYTHONPATH": str(trees[name])}
            done = subprocess.run([sys.executable, str(script), "--child-json", *args],
                                  capture_output=True, text=True, env=env, cwd=trees[name],
                                  check=False)
            if done.returncode != 0:
                raise SystemExit(f"{name} tree ({trees[name]}) failed:\n{done.stderr}")
            out[name].append(json.loads(done.stdout.strip().splitlines()[-1]))
            print(f"  round {k + 1} {name}: {out[name][-1]}", flush=True)
    return out


def report(results: dict[str, list[dict]], units: dict[str, str]) -> None:
    """Medians of each figure for both trees and the ratio new/old."""
    print(f"{'figure':28s}{'old':>12s}{'new':>12s}{'new/old':>10s}   (median of "
          f"{len(results['old'])}, load average {os.getloadavg()[0]:.2f})")
    for key, unit in units.items():
        old = statistics.median(r[key] for r in results["old"])
        new = statistics.median(r[key] for r in results["new"])
        print(f"{key + ' [' + unit + ']':28s}{old:12.3f}{new:12.3f}{new / old:10.3f}")
