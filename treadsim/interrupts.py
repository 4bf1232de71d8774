"""SIGINT, SIGTERM and SIGHUP: one way to stop a run, at any moment.

:func:`handling` installs one handler for the three signals (in the main thread; a no-op
elsewhere): the first signal raises :class:`Interrupted` (a ``KeyboardInterrupt``, so
code that stops on Ctrl-C stops on all three); later ones are only noted, so that the
completed part can be saved without a second interruption. :func:`deferred` marks a
stretch that must not be cut (a file write, a kernel call with its bookkeeping): a
signal arriving inside it is delivered when the stretch ends, outside any handler of
ours too (then the previous handler gets it: Python's ``KeyboardInterrupt`` for SIGINT,
the default action for SIGTERM). :func:`caught_signal` names the signal that stopped
the run.

Numerical kernels cannot be interrupted from Python: they are called in chunks of a
bounded number of steps (:mod:`treadsim.solvers.bristle.binding`), each a deferred
stretch, so a signal is honoured within about a second.

:func:`guard_startup` covers the moments before :func:`handling`: the ``treadsim``
command calls it first thing, so that a signal while its modules are still being
imported ends the process with one line and exit 130 (nothing is written before the
work starts); :func:`handling` then takes over, and its end restores the handlers that
were there before the guard.

Long NumPy work outside the kernels (grid building, :mod:`treadsim.grid`) runs in blocks
of rows: Python runs the handler between two NumPy calls, so no check is needed there.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any

__all__ = ["SIGNALS", "Interrupted", "handling", "deferred", "caught_signal", "signal_name",
           "guard_startup", "check", "held_back"]

SIGNALS: tuple[signal.Signals, ...] = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name))
"""The signals that stop a run, all handled alike."""

_Handler = Callable[[int, FrameType | None], Any] | int | signal.Handlers | None


class Interrupted(KeyboardInterrupt):
    """A run stopped by SIGINT, SIGTERM or SIGHUP; ``signum`` says which."""

    def __init__(self, signum: int = signal.SIGINT) -> None:
        self.signum = int(signum)
        super().__init__(f"interrupted by {signal_name(self.signum)}")


def signal_name(signum: int) -> str:
    """``"SIGINT"`` for 2, and so on (the number itself when unknown)."""
    try:
        return signal.Signals(signum).name
    except ValueError:
        return str(signum)


class _State:
    """What the handler needs: nesting depths, the first signal and those held back."""

    def __init__(self) -> None:
        self.installed = 0                 # nesting depth of handling()
        self.previous: dict[int, _Handler] = {}
        self.defer = 0                     # nesting depth of deferred()
        self.pending: int | None = None    # a signal held back by deferred()
        self.caught: int | None = None     # the first signal delivered (the run stops)
        self.before_guard: dict[int, _Handler] | None = None   # set by guard_startup()


_state = _State()


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _handler(signum: int, frame: FrameType | None) -> None:
    """Raise :class:`Interrupted` for the first signal; hold it back inside
    :func:`deferred`; only note the later ones."""
    if _state.defer > 0:
        if _state.pending is None:
            _state.pending = signum
        return
    if _state.caught is not None:
        import logging  # here, not at the top: this module is imported at start-up

        logging.getLogger(__name__).info("%s: already stopping, saving what is complete",
                                         signal_name(signum))
        return
    _state.caught = signum
    raise Interrupted(signum)


@contextlib.contextmanager
def handling() -> Iterator[None]:
    """SIGINT, SIGTERM and SIGHUP raise :class:`Interrupted` inside this block (nested
    blocks share the outermost's handlers; the previous handlers come back at its end)."""
    if not _in_main_thread():
        yield
        return
    outermost = _state.installed == 0
    if outermost:
        _state.caught = _state.pending = None
        _state.previous = {int(s): signal.signal(s, _handler) for s in SIGNALS}
        if _state.before_guard is not None:     # the start-up guard ends here
            _state.previous, _state.before_guard = _state.before_guard, None
    _state.installed += 1
    try:
        yield
    finally:
        _state.installed -= 1
        if outermost:
            for signum, previous in _state.previous.items():
                signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
            _state.previous = {}


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """Hold back SIGINT, SIGTERM and SIGHUP until the block has ended (normally or by an
    exception); then deliver the first one held back, to our handler (which raises
    :class:`Interrupted` unless the run is already stopping) or, outside
    :func:`handling`, to the handler that was there before."""
    if not _in_main_thread():
        yield
        return
    own = _state.installed == 0 and _state.defer == 0
    previous: dict[int, _Handler] = {}
    if own:
        _state.pending = None
        previous = {int(s): signal.signal(s, _handler) for s in SIGNALS}
    _state.defer += 1
    failed = False
    try:
        yield
    except BaseException:
        failed = True
        raise
    finally:
        _state.defer -= 1
        if own:
            for signum, handler in previous.items():
                signal.signal(signum, handler if handler is not None else signal.SIG_DFL)
        if _state.defer == 0 and _state.pending is not None:
            signum, _state.pending = _state.pending, None
            if own:
                signal.raise_signal(signum)   # the previous handler's action, now
            elif failed:                      # the block's own error goes on; we stop
                _state.caught = _state.caught or signum
            else:
                _handler(signum, None)


def guard_startup(line: str, code: int) -> None:
    """Until :func:`handling` starts: SIGINT, SIGTERM or SIGHUP writes ``line`` (with
    ``{signal}`` replaced by the signal's name) to stderr and ends the process at once
    with exit ``code`` (``os._exit``: no Python code runs after it, so no traceback
    whatever was being imported). For a program's first lines only: before it has opened
    any file. A no-op outside the main thread or when already guarded."""
    if not _in_main_thread() or _state.before_guard is not None:
        return

    def _startup_handler(signum: int, frame: FrameType | None) -> None:
        text = line.replace("{signal}", signal_name(signum)) + "\n"
        with contextlib.suppress(OSError):
            os.write(2, text.encode("utf-8", "replace"))
        os._exit(code)

    _state.before_guard = {int(s): signal.signal(s, _startup_handler) for s in SIGNALS}


def check() -> None:
    """Raise :class:`Interrupted` again if a signal already raised it inside the current
    :func:`handling` block but the run went on (the exception was swallowed by code that
    catches everything, e.g. while a library was being imported): call between units of
    work so that such a signal still stops the run."""
    if _state.installed > 0 and _state.caught is not None and _in_main_thread():
        raise Interrupted(_state.caught)


def held_back() -> bool:
    """Whether a signal is being held back by :func:`deferred` (it is delivered when the
    block ends): long work inside the block can stop early and keep what is complete."""
    return _state.pending is not None


def caught_signal() -> int | None:
    """The signal that stopped the current (or last) :func:`handling` block, if any."""
    return _state.caught
