"""Paper-3 under a plant that differs from the plan: momentum ignored vs considered in the
feed-forward, with and without joint PD feedback (issue 16).

The actual loads are 20 % larger than the planned ones (every force and moment of the
three loads) and every body is 5 % heavier; the table prints the largest end-effector
miss [mm] of the replay and the peak and rms feedback torque [N·m], open loop, with joint
PD feedback and with task-space (resolved-acceleration) feedback.

Run:  python scripts/uncertain_paper3.py [--dt 0.01] [--duration 2.5]
"""

from __future__ import annotations

import argparse
import copy
import warnings

import numpy as np
import tomllib

import spacerobot as sr
from spacerobot.inputs.scenario import SCENARIO_DIR, scenario_from_dict


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, default=0.001, help="output step [s]")
    parser.add_argument("--duration", type=float, help="only the first DURATION seconds "
                        "of the manoeuvre [s] (default: all of it, 5 s)")
    parser.add_argument("--force-error", type=float, default=0.2, help="load scale error")
    parser.add_argument("--mass-error", type=float, default=0.05, help="mass scale error")
    args = parser.parse_args()
    base = tomllib.loads((SCENARIO_DIR / "paper-3.toml").read_text())
    base["dt"] = args.dt
    if args.duration is not None:
        base["duration"] = args.duration
    names = [ld["name"] for ld in base["loads"]]
    print(f"paper-3 ({base['duration']:g} s), loads x{1 + args.force_error:g}, "
          f"masses x{1 + args.mass_error:g}")
    print(f"{'momentum':>10s} {'feedback':>24s} {'max miss [mm]':>14s} "
          f"{'peak |fb| [N·m]':>16s} {'rms fb [N·m]':>13s}")
    for mode in ("ignored", "considered"):
        for controller in ({"type": "none"},
                           {"type": "joint-pd", "kp": 50.0, "kd": 10.0, "rate_hz": 100.0},
                           {"type": "task-space", "kp": 25.0, "kd": 10.0, "rate_hz": 100.0}):
            data = copy.deepcopy(base)
            data["momentum"] = mode
            data["replay"] = {
                "perturb": {"mass_scale": 1.0 + args.mass_error},
                "loads": [{"name": n, "scale": 1.0 + args.force_error} for n in names],
                "controller": controller}
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                result = sr.run(scenario_from_dict(data), outputs="summary")
            miss = np.linalg.norm(result.arrays["ee_simulated"] - result.arrays["ee_desired"],
                                  axis=2).max() * 1e3
            fb = result.arrays.get("tau_feedback")
            label = {"none": "open loop", "joint-pd": "joint PD 50/10 @100 Hz",
                     "task-space": "task space 25/10 @100 Hz"}[controller["type"]]
            peak = "-" if fb is None else f"{np.abs(fb).max():.4g}"
            rms = "-" if fb is None else f"{np.sqrt(np.mean(fb * fb)):.4g}"
            print(f"{mode:>10s} {label:>24s} {miss:14.4g} {peak:>16s} {rms:>13s}")


if __name__ == "__main__":
    main()
