"""User code is contained: calls of a user's function of time (trajectory, load).

:func:`call` runs ``function(t)`` so that nothing it does ends spacerobot in another way
than a one-line :class:`~spacerobot.errors.UserFunctionError` naming the function and the
time: an exception, ``sys.exit()`` (``SystemExit``), ``KeyboardInterrupt`` raised by it
(a Ctrl-C that arrives while the function runs is reported the same way), and a call that
does not return within :data:`CALL_LIMIT` seconds, or by the deadline of the run
(:func:`deadline`, from ``[planner] timeout``).

**How a call is stopped.** The functions are called thousands of times per run, so a call
costs no system call: it leaves a stamp (its thread, name, time and start) in a table.
A watchdog thread (a daemon, started at the first call) looks at the table every
:data:`POLL` seconds; a call past its limit gets an exception raised in its thread
(``PyThreadState_SetAsyncExc``), which stops Python code at its next bytecode (a loop that
never ends). A call that is blocked in C (``time.sleep``, a lock) on the main thread is
woken by a ``SIGINT`` sent to that thread one poll later (only when SIGINT has Python's
default handler); on another thread (a Dask worker thread) it stops when the C call
returns. ``signal.setitimer`` was the other choice: it interrupts blocking calls too, but
costs two system calls per call (19 µs here: 0.1 s for 5 000 calls) and takes the one
``SIGALRM`` timer of the process, which other code (pytest-timeout, the user) may use.
The cost here: ~1–3 µs per call (:class:`Watch` around a loop of calls: less).
"""

from __future__ import annotations

import contextlib
import signal
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

from ..errors import UserFunctionError

#: Longest a single call of a user's function may take [s].
CALL_LIMIT = 10.0
#: How often the watchdog looks at the running calls [s].
POLL = 0.05

_lock = threading.Lock()
_active: dict[int, list[Any]] = {}  # thread -> [name, t, start, limit, expired]
_deadlines: dict[int, float] = {}  # thread -> deadline of its run (time.monotonic)
_watchdog: list[threading.Thread] = []


class _Expired(BaseException):
    """Raised in a thread whose user call ran past its limit (never escapes :func:`call`)."""


def _set_async(ident: int, exc: type[BaseException] | None) -> None:
    import ctypes  # (only when a call runs late)

    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(ident),
                                               ctypes.py_object(exc) if exc else None)


def _watch() -> None:
    main = threading.main_thread().ident
    while True:
        time.sleep(POLL)
        now = time.monotonic()
        with _lock:  # (the calls flagged late take it to clear what it raised)
            for ident, stamp in list(_active.items()):
                if now <= stamp[2] + stamp[3]:
                    continue
                if not stamp[4]:
                    stamp[4] = True  # (set before the check: see call())
                    if _active.get(ident) is stamp:
                        _set_async(ident, _Expired)
                elif (ident == main and now > stamp[2] + stamp[3] + POLL
                      and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
                    signal.pthread_kill(ident, signal.SIGINT)  # blocked in C: wake it


def _start_watchdog() -> None:
    with _lock:
        if not _watchdog:
            thread = threading.Thread(target=_watch, name="spacerobot-user-calls", daemon=True)
            thread.start()
            _watchdog.append(thread)


@contextlib.contextmanager
def deadline(at: float | None) -> Iterator[None]:
    """User calls of this thread stop by ``at`` (``time.monotonic()`` [s]) as well."""
    ident = threading.get_ident()
    previous = _deadlines.get(ident)
    if at is not None:
        _deadlines[ident] = at if previous is None else min(at, previous)
    try:
        yield
    finally:
        if previous is None:
            _deadlines.pop(ident, None)
        else:
            _deadlines[ident] = previous


def current_deadline() -> float | None:
    """The deadline of this thread's run (:func:`deadline`), or ``None``."""
    return _deadlines.get(threading.get_ident())


class Watch:
    """Calls of one user's function at many times, each watched as :func:`call` does.

    Used as a context manager around a loop (the stamp is made once; each call only
    updates its time and start)::

        with Watch("trajectory function 'f'") as watch:
            values = [watch(f, t) for t in times]

    Args:
        what: The function in messages (``"trajectory function 'f'"``, with its task).
    """

    def __init__(self, what: str) -> None:
        self.what = what
        self.ident = threading.get_ident()
        self.stamp: list[Any] = [what, 0.0, 0.0, CALL_LIMIT, False]

    def __enter__(self) -> Watch:
        if not _watchdog:
            _start_watchdog()
        end = _deadlines.get(self.ident)
        self.stamp[2] = now = time.monotonic()  # (the watchdog may look before the call)
        if end is not None:
            self.stamp[3] = max(0.0, min(CALL_LIMIT, end - now))
            self.end = end
        else:
            self.end = None
        self.outer = _active.get(self.ident)  # (a watch inside another: restored after)
        _active[self.ident] = self.stamp
        return self

    def __call__(self, function: Callable[[float], Any], t: float) -> Any:
        """``function(t)`` (``t`` [s]); what it raises becomes a :class:`UserFunctionError`."""
        stamp = self.stamp
        stamp[1] = t
        stamp[2] = now = time.monotonic()
        if self.end is not None:
            stamp[3] = max(0.0, min(CALL_LIMIT, self.end - now))
        try:
            return function(t)
        except _Expired:
            raise _late(stamp) from None
        except KeyboardInterrupt:
            if stamp[4]:
                raise _late(stamp) from None
            raise _fail(stamp, "raised KeyboardInterrupt") from None
        except SystemExit as exc:
            raise _fail(stamp, f"called sys.exit({exc.code!r})") from None
        except Exception as exc:  # the user's code: report it as an input error
            first = (str(exc).splitlines() or [""])[0]
            raise _fail(stamp, f"raised {type(exc).__name__}: {first}") from exc

    def __exit__(self, kind: Any, exc: Any, tb: Any) -> None:
        # no lock on the way out: the watchdog flags a call before it checks that the call
        # still runs, under its lock; a call that finds itself flagged takes that lock,
        # after which nothing more is raised in it, and clears what is pending
        stamp = self.stamp
        if self.outer is None:
            _active.pop(self.ident, None)
        else:
            _active[self.ident] = self.outer
        if stamp[4]:
            with _lock:
                _set_async(self.ident, None)
            if kind is None or kind is _Expired:  # late, or stopped between two calls
                raise _late(stamp) from None


def call(function: Callable[[float], Any], t: float, what: str) -> Any:
    """``function(t)``, with whatever it does turned into a :class:`UserFunctionError`.

    Args:
        function: The user's function of time.
        t: Time [s].
        what: The function in messages (``"load 'x': force function 'f'"``).

    Raises:
        UserFunctionError: ``WHAT at t = T s: raised X: message`` (also for ``SystemExit``
            and ``KeyboardInterrupt``), or ``did not return within L s``.
    """
    with Watch(what) as watch:  # (a call returned after its limit: raised on the way out)
        return watch(function, t)


def _fail(stamp: list[Any], message: str) -> UserFunctionError:
    what, t = stamp[0], stamp[1]
    return UserFunctionError(f"{what} at t = {t:.6g} s: {message}", what, t)


def _late(stamp: list[Any]) -> UserFunctionError:
    if stamp[3] < CALL_LIMIT:
        why = "did not return before the run's time limit (timeout) ran out"
    else:
        why = f"did not return within {CALL_LIMIT:g} s (the limit per call)"
    return _fail(stamp, f"{why}; a loop that never ends?")
