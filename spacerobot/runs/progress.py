"""Progress reporting of long runs: a tqdm bar on a terminal, silence otherwise.

The long loops (:meth:`spacerobot.Planner.plan`, :func:`spacerobot.replay`) take an optional
``progress(k)`` callback called every few steps with the number of steps done;
:func:`spacerobot.run` takes ``progress(stage, done, total)`` and adapts it.
:func:`terminal_progress` builds that callback: tqdm bars on stderr when stderr is a
terminal, ``None`` (no reporting at all) otherwise.
"""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Callable, Iterator
from typing import Any, TextIO

#: ``progress(stage, done, total)``: ``stage`` is ``"plan"`` or ``"replay"``; steps [-].
StageProgress = Callable[[str, int, int], None]


@contextlib.contextmanager
def terminal_progress(stream: TextIO | None = None, label: str = "",
                      force: bool = False, unit: str = "step") -> Iterator[StageProgress | None]:
    """A ``progress(stage, done, total)`` callback drawing tqdm bars, or ``None``.

    Args:
        stream: Where the bars go (default ``sys.stderr``).
        label: Prefix of the bar descriptions (e.g. the momentum mode).
        force: Draw even when ``stream`` is not a terminal (for tests).
        unit: What is counted (``"step"``, ``"run"``).

    Yields:
        The callback, or ``None`` when ``stream`` is not a terminal.
    """
    stream = sys.stderr if stream is None else stream
    if not (force or (hasattr(stream, "isatty") and stream.isatty())):
        yield None
        return
    from tqdm import tqdm

    bars: dict[str, Any] = {}

    def progress(stage: str, done: int, total: int) -> None:
        bar = bars.get(stage)
        if bar is None:
            desc = f"{label} {stage}".strip()
            bar = bars[stage] = tqdm(total=total, desc=desc, unit=unit, file=stream, leave=False)
        bar.update(done - bar.n)
        if done >= total:
            bar.refresh()  # tqdm throttles redraws: show the finished stage

    try:
        yield progress
    finally:
        for bar in bars.values():
            bar.close()


def stage(progress: StageProgress | None, name: str, total: int) -> Callable[[int], None] | None:
    """Adapt ``progress(stage, done, total)`` to a loop's ``progress(done)`` (or ``None``)."""
    if progress is None:
        return None
    return lambda done: progress(name, done, total)
