"""Ctrl-C on the command line: one clean stop, wherever it arrives.

Python raises ``KeyboardInterrupt`` in whatever Python code runs when the
signal comes.  That is wrong in one place: Python code that FreeCAD's C++
calls back (its start-up scripts, a proxy restored with a document, a
document being saved).  FreeCAD catches the exception there, prints its
traceback and carries on.  So the command line installs :class:`CtrlC`,
and the calls into FreeCAD that can call Python back run inside
:func:`deferred`: a Ctrl-C that arrives there is kept and raised as soon as
the call has returned.  A Ctrl-C during an import (which C code such as
numpy's may run, and report in its own way) is raised again a moment
later, after the import.  :func:`check` raises a Ctrl-C that was seen but
swallowed, before anything is written.

Outside the command line (the GUI, the Python API) nothing is installed and
:func:`deferred` and :func:`check` do nothing.
"""

from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager
from typing import Iterator


class CtrlC:
    """The Ctrl-C handler of one command-line run.

    Attributes
    ----------
    seen : list of int
        One entry per SIGINT received (truthy once Ctrl-C was pressed).
    """

    def __init__(self) -> None:
        self.seen: list[int] = []
        self._depth = 0
        self._pending = False
        self._again = False

    def install(self) -> "CtrlC":
        """Make SIGINT call this handler (only from the main thread).

        Returns
        -------
        CtrlC
            ``self``.
        """
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, self._on_sigint)
        return self

    def _on_sigint(self, signum, frame) -> None:
        if self._again:
            self._again = False
        else:
            self.seen.append(signum)
        if self._depth:
            self._pending = True
            return
        if _inside_import(frame):
            # C code (FreeCAD, numpy) may run this import and swallow or print
            # the exception: ask again once the import is likely over.
            self._again = True
            timer = threading.Timer(_RETRY_S, os.kill, (os.getpid(), signal.SIGINT))
            timer.daemon = True
            timer.start()
            return
        raise KeyboardInterrupt

    @contextmanager
    def deferred(self) -> Iterator[None]:
        """Hold a Ctrl-C back until the block has ended, then raise it."""
        self._depth += 1
        try:
            yield
        finally:
            self._depth -= 1
        if not self._depth and self._pending:
            self._pending = False
            raise KeyboardInterrupt

    def check(self) -> None:
        """Raise ``KeyboardInterrupt`` if Ctrl-C was pressed at any time."""
        if self.seen:
            raise KeyboardInterrupt


_ACTIVE: list[CtrlC] = []
_RETRY_S = 0.05  # how soon a Ctrl-C that came during an import is raised again


def _inside_import(frame) -> bool:
    """Whether ``frame`` or one of its callers is Python's import machinery."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def watch() -> CtrlC:
    """Install a fresh :class:`CtrlC` for this process and make it the active one.

    Returns
    -------
    CtrlC
    """
    handler = CtrlC().install()
    _ACTIVE[:] = [handler]
    return handler


@contextmanager
def deferred() -> Iterator[None]:
    """Run a call into FreeCAD with Ctrl-C held back (see the module text)."""
    if not _ACTIVE:
        yield
        return
    with _ACTIVE[0].deferred():
        yield


def check() -> None:
    """Raise ``KeyboardInterrupt`` if Ctrl-C was pressed during this run."""
    if _ACTIVE:
        _ACTIVE[0].check()


__all__ = ["CtrlC", "watch", "deferred", "check"]
