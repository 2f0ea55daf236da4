"""The dual-panda scenario on models/dual_panda: plan, replay, summary (both momentum modes).

Run:  python scripts/dual_panda.py [--dt 0.01] [--duration 1] [--out DIR]
"""

from _compare_scenario import main

if __name__ == "__main__":
    main("dual-panda", __doc__.splitlines()[0])
