"""The tri-arm scenario on models/tri_arm: plan, replay, summary (both momentum modes).

Run:  python scripts/tri_arm.py [--dt 0.01] [--duration 1] [--out DIR]
"""

from _compare_scenario import main

if __name__ == "__main__":
    main("tri-arm", __doc__.splitlines()[0])
