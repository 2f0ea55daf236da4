"""Local worker processes of a batch: they ignore Ctrl-C and die with their parent.

:func:`process_pool` gives the ``ProcessPoolExecutor`` of ``spacerobot batch --workers N``.
Each worker runs :func:`worker_init` first:

* ``SIGINT`` is ignored (Ctrl-C on a terminal reaches the whole process group: the parent
  alone handles it, records what finished and stops the workers) and ``SIGTERM`` has its
  default action (the parent's handler, inherited on ``fork``, would raise
  ``KeyboardInterrupt`` and print a traceback in the worker);
* on Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` ends the worker the moment its parent
  dies, and on every platform a watchdog thread ends it when its parent process is gone
  (``os.getppid()`` changes, checked every :data:`WATCH_INTERVAL` s) — as the live viewer's
  server does. A ``kill -9`` of the batch leaves no worker behind to write results that no
  record lists.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from concurrent.futures import ProcessPoolExecutor

#: How often a worker checks that its parent is alive [s].
WATCH_INTERVAL = 0.25
_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _die_with_parent_linux() -> None:
    """Ask the kernel to SIGKILL this process when the thread that forked it ends."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # no prctl: the watchdog thread does it
        pass


def _watch_parent(parent: int) -> None:
    """End this process when its parent ``parent`` is gone (its PPID changes)."""
    event = threading.Event()
    while not event.wait(WATCH_INTERVAL):
        if os.getppid() != parent:
            os._exit(1)  # nothing to clean: the runs in flight are not recorded anyway


def worker_init(parent: int) -> None:
    """Set up a batch worker process: signals, and death with its parent (pid ``parent``)."""
    from .lock import forget_in_child

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    forget_in_child()  # the output folder's lock is the parent's alone
    if sys.platform.startswith("linux"):
        _die_with_parent_linux()
    if os.getppid() != parent:  # the parent died before this process got here
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="spacerobot-parent-watch",
                     daemon=True).start()


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes set up by :func:`worker_init`."""
    return ProcessPoolExecutor(max_workers=workers, initializer=worker_init,
                               initargs=(os.getpid(),))
