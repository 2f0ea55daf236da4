"""Save or compare the arrays of run_many(..., outputs="all") for the shipped scenarios.

    python scripts/check_lockstep_bits.py save /tmp/bits.npz     # before a change
    python scripts/check_lockstep_bits.py compare /tmp/bits.npz  # after it

paper-1, paper-2, paper-3, dual-panda, tri-arm, both momentum modes, dt = 0.01: all ten
in one run_many call, and each as a batch of one. ``compare`` checks every array with
``np.array_equal`` and prints the largest difference of those that are not equal.
Run from the checkout to test (it puts its parent folder first on ``sys.path``).
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.environ.get("SPACEROBOT_SRC", os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))

import numpy as np  # noqa: E402

import spacerobot  # noqa: E402
from spacerobot.pipeline import RunCache, run_many  # noqa: E402
from spacerobot.scenario import load_scenario  # noqa: E402

NAMES = ("paper-1", "paper-2", "paper-3", "dual-panda", "tri-arm")


def collect() -> dict[str, np.ndarray]:
    scenarios = {f"{n}/{m}": load_scenario(n).with_options(dt=0.01, momentum=m)
                 for n in NAMES for m in ("ignored", "considered")}
    cache = RunCache()
    out: dict[str, np.ndarray] = {}
    together = run_many(list(scenarios.values()), cache=cache, outputs="all")
    for how, results in (("together", together),
                         ("alone", [run_many([s], cache=cache, outputs="all")[0]
                                    for s in scenarios.values()])):
        for key, res in zip(scenarios, results):
            if isinstance(res, BaseException):
                out[f"{how}/{key}/error"] = np.array(f"{type(res).__name__}: {res}")
                continue
            for name, arr in res.arrays.items():
                out[f"{how}/{key}/{name}"] = np.asarray(arr)
    return out


def main() -> None:
    mode, path = sys.argv[1], sys.argv[2]
    print("spacerobot from", spacerobot.__file__)
    got = collect()
    if mode == "save":
        np.savez(path, **got)
        print(f"saved {len(got)} arrays to {path}")
        return
    ref = dict(np.load(path))
    bad = 0
    if set(ref) != set(got):
        print("keys differ:", sorted(set(ref) ^ set(got)))
        bad += 1
    worst = 0.0
    for key in sorted(set(ref) & set(got)):
        a, b = ref[key], got[key]
        if a.shape != b.shape or not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
            bad += 1
            if a.dtype.kind == "f" and a.shape == b.shape:
                d = float(np.nanmax(np.abs(a - b)))
                rel = d / max(float(np.nanmax(np.abs(a))), 1e-300)
                worst = max(worst, rel)
                print(f"  {key}: max |diff| {d:.3g} (relative to max |a| {rel:.3g})")
            else:
                print(f"  {key}: {a.shape} vs {b.shape} / {a.dtype}")
    print(f"{len(ref)} arrays, {bad} not bitwise equal; largest relative difference {worst:.3g}")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
