"""Stopping a command: Ctrl-C (SIGINT), SIGTERM and SIGHUP (a closed terminal) all end a run
or a sweep the same way, keeping what is finished, and the command exits 128 + the signal's
number (130, 143, 129). Python raises KeyboardInterrupt for each; a loop that runs outside
Python (the compiled core) takes the signal as a request to stop at its next check instead
(:func:`deferred`), so that no exception crosses it and the finished steps come back."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

#: the signals that stop a command as Ctrl-C does (SIGHUP: POSIX only)
STOPS = tuple(s for s in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None))
              if s is not None)

_received: list[int] = []  #: the stop signals received in this process, in order


def _raise(signum: int, frame: FrameType | None) -> None:
    _received.append(signum)
    raise KeyboardInterrupt


@contextmanager
def stopping() -> Iterator[None]:
    """Inside the block, SIGTERM and SIGHUP raise KeyboardInterrupt as SIGINT does (the
    command line's handlers; main thread only)."""
    _received.clear()
    before = {stop: signal.signal(stop, _raise) for stop in STOPS}
    try:
        yield
    finally:
        for stop, handler in before.items():
            signal.signal(stop, handler)
        if _received:
            _forget_unhandled()


def _forget_unhandled() -> None:
    """Clears CPython's mark of an unhandled KeyboardInterrupt. CPython (3.10 to 3.13) sets it
    when a KeyboardInterrupt leaves any ``exec`` of a string (dataclasses and namedtuple build
    their methods so), caught later or not, and under ``python -m`` a process whose last such
    ``exec`` was interrupted ends by SIGINT (-2) in place of its exit code. Each ``exec`` of a
    string clears the mark before it runs, so an empty one that completes leaves it clear."""
    exec("")


def exit_code() -> int:
    """128 + the last stop signal received (130 for Ctrl-C where none was noted)."""
    return 128 + (_received[-1] if _received else signal.SIGINT)


class StopRequest:
    """Whether a stop signal came while a :func:`deferred` block ran."""

    def __init__(self) -> None:
        self.requested = False

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        _received.append(signum)
        self.requested = True


@contextmanager
def deferred() -> Iterator[StopRequest]:
    """Inside the block, a stop signal that would raise KeyboardInterrupt is noted on the
    request it yields instead (in the main thread, where signals arrive; a signal left to
    the system's default, SIGTERM outside the command line, still ends the process)."""
    request = StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield request
        return
    before = {stop: signal.signal(stop, request) for stop in STOPS
              if callable(signal.getsignal(stop))}
    try:
        yield request
    finally:
        for stop, handler in before.items():
            signal.signal(stop, handler)
