"""CPU seconds per test: the process plus its children, over setup + call + teardown.

Runs pytest in this process (``-n 0 -p no:randomly``, so that every test's CPU is this
process's and its subprocesses') with a small plugin that takes
``resource.getrusage(RUSAGE_SELF)`` and ``getrusage(RUSAGE_CHILDREN)`` (user + system)
before and after each test's setup, call and teardown, and prints the tests sorted by CPU
with the total. Wall time on a shared machine says little; CPU time is what the suite's
workers have to share.

Children count once they have ended and been waited for (``RUSAGE_CHILDREN``): a
subprocess a test leaves running is not counted, nor are the workers of a pool kept alive
past the test (a session fixture's pool is charged to no test). A session or module fixture
is charged to the first test that uses it.

Usage::

    python scripts/test_costs.py tests/runs/test_batch_io.py tests/test_scripts.py
    python scripts/test_costs.py --top 20 --json costs.json tests/viz -- -k plot

Arguments after ``--`` go to pytest unchanged.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time

import pytest


def _cpu() -> float:
    """User + system CPU seconds of this process and its waited-for children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


class CostPlugin:
    """Per test id: CPU [s] and wall [s] summed over its setup, call and teardown phases."""

    def __init__(self) -> None:
        self.cpu: dict[str, float] = {}
        self.wall: dict[str, float] = {}
        self.outcome: dict[str, str] = {}

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_protocol(self, item: pytest.Item, nextitem: pytest.Item | None):
        """Time the whole protocol of one test (setup, call, teardown, reporting)."""
        cpu0, wall0 = _cpu(), time.perf_counter()
        yield
        self.cpu[item.nodeid] = self.cpu.get(item.nodeid, 0.0) + _cpu() - cpu0
        self.wall[item.nodeid] = self.wall.get(item.nodeid, 0.0) + time.perf_counter() - wall0

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        """Keep the worst outcome of a test's phases (failed > skipped > passed)."""
        rank = {"passed": 0, "skipped": 1, "failed": 2}
        old = self.outcome.get(report.nodeid, "passed")
        if rank[report.outcome] > rank[old]:
            self.outcome[report.nodeid] = report.outcome
        else:
            self.outcome.setdefault(report.nodeid, old)


def main(argv: list[str] | None = None) -> int:
    """Run pytest on the given paths and print the CPU table; return pytest's exit code."""
    argv = sys.argv[1:] if argv is None else argv
    extra: list[str] = []
    if "--" in argv:
        k = argv.index("--")
        argv, extra = argv[:k], argv[k + 1:]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("paths", nargs="+", help="test files, folders or node ids")
    parser.add_argument("--top", type=int, default=0, help="print only the N costliest tests")
    parser.add_argument("--json", help="also write {nodeid: cpu seconds} to this file")
    args = parser.parse_args(argv)

    plugin = CostPlugin()
    status = pytest.main(["-n", "0", "-p", "no:randomly", "-p", "no:cacheprovider", "-q",
                          *extra, *args.paths], plugins=[plugin])
    rows = sorted(plugin.cpu, key=lambda n: -plugin.cpu[n])
    shown = rows[:args.top] if args.top else rows
    print(f"\n{'cpu [s]':>8} {'wall [s]':>8}  test")
    for nodeid in shown:
        flag = "" if plugin.outcome.get(nodeid) == "passed" else f"  ({plugin.outcome.get(nodeid)})"
        print(f"{plugin.cpu[nodeid]:8.2f} {plugin.wall[nodeid]:8.2f}  {nodeid}{flag}")
    total = sum(plugin.cpu.values())
    print(f"{total:8.2f} {sum(plugin.wall.values()):8.2f}  total of {len(rows)} tests")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({n: round(plugin.cpu[n], 3) for n in rows}, f, indent=1)
    return int(status)


if __name__ == "__main__":
    sys.exit(main())
