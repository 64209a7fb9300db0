"""SIGINT and SIGTERM: a command ends cleanly, with the arm held and the log written.

One :class:`StopSignals` serves a whole command (``canalsa demo``, ``run``, ``record``); the
command line installs it before it does anything else. It has two modes:

* **start-up** (nothing has been commanded yet): the first signal raises :class:`Interrupted`
  where the program is; the start-up unwinds, closing what it opened, and nothing is written.
* **deferred** (inside :meth:`StopSignals.deferred`, from before the first command to the robot
  until the hold command and the log are written): a signal only sets
  :attr:`StopSignals.requested`. The robot loops poll it, end as the STOP button would, hold the
  arm and write the log; when the outermost deferred block of the command's instance ends,
  :class:`Interrupted` ends the command.

Only the first signal counts: repeated signals (three SIGTERMs 2 ms apart) are counted and
change nothing. The command's exit status is ``128 + signal number``: 130 for SIGINT, 143 for
SIGTERM. This module uses the standard library only, so that the command line can install it
before the heavy imports.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator

__all__ = ["SIGNALS", "Interrupted", "StopSignals", "current_stop_signals"]

#: The signals that stop a command.
SIGNALS = (signal.SIGINT, signal.SIGTERM)

_installed: "StopSignals | None" = None


class Interrupted(BaseException):
    """A command ended by SIGINT or SIGTERM (a ``BaseException``, like ``KeyboardInterrupt``).

    Parameters
    ----------
    signum : int
        The signal.
    during_startup : bool
        True when the signal came before anything was commanded or written; False when it
        came later and the command ended cleanly (the arm held, its files written).
    """

    def __init__(self, signum: int, during_startup: bool = True):
        self.signum = int(signum)
        self.during_startup = during_startup
        super().__init__(self.message)

    @property
    def exit_status(self) -> int:
        """``128 + signum``: 130 for SIGINT, 143 for SIGTERM (the shell's convention)."""
        return 128 + self.signum

    @property
    def message(self) -> str:
        """One line for the terminal."""
        name = signal.Signals(self.signum).name
        if self.during_startup:
            return f"interrupted by {name} during the start-up: nothing was commanded or written"
        return f"stopped by {name}: the command ended cleanly (the arm told to hold, its files written)"


class StopSignals:
    """The SIGINT and SIGTERM handlers of one command (see the module notes).

    Parameters
    ----------
    ends_command : bool
        Raise :class:`Interrupted` when the outermost :meth:`deferred` block ends after a signal
        (the command line's instance). False (a run loop used as a library) only sets
        :attr:`requested`: the caller reads it.
    """

    def __init__(self, ends_command: bool = False):
        self.ends_command = ends_command
        self.signum: int | None = None
        self.count = 0
        self._depth = 0
        self._previous: dict[int, object] | None = None
        self._owned: list[bool] = []

    @property
    def requested(self) -> bool:
        """Whether a signal has arrived."""
        return self.signum is not None

    @property
    def installed(self) -> bool:
        """Whether the handlers are installed (only the main thread can install them)."""
        return self._previous is not None

    def install(self) -> "StopSignals":
        """Install the handlers (main thread only; elsewhere nothing happens). Returns self."""
        global _installed
        if self.installed or threading.current_thread() is not threading.main_thread():
            return self
        self._previous = {sig: signal.signal(sig, self._handle) for sig in SIGNALS}
        _installed = self
        return self

    def restore(self) -> None:
        """Put back the handlers found by :meth:`install` (idempotent)."""
        global _installed
        if self._previous is None:
            return
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        self._previous = None
        if _installed is self:
            _installed = None

    def ignore_from_now(self) -> None:
        """The process is ending: ignore further signals (main thread only).

        Python's finalisation puts the default handlers back, so a late repeated signal would
        kill the exiting process with another status; ignored signals stay ignored.
        """
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                signal.signal(sig, signal.SIG_IGN)

    def __enter__(self) -> "StopSignals":
        """Install the handlers for the block, unless they are installed already (then they stay
        installed after it: a process that installed them first keeps them until it exits, so
        that a late repeated signal cannot kill it on its way out)."""
        self._owned.append(not self.installed)
        return self.install()

    def __exit__(self, *exc: object) -> None:
        if self._owned.pop():
            self.restore()

    @contextlib.contextmanager
    def deferred(self) -> Iterator["StopSignals"]:
        """While inside, a signal only sets :attr:`requested` (the robot loops poll it).

        Installs the handlers for the block if they are not installed yet (and restores the
        previous ones after it). Blocks nest; see ``ends_command`` for the end of the outermost.
        """
        own = not self.installed
        if own:
            self.install()
        self._depth += 1
        try:
            yield self
        finally:
            self._depth -= 1
            if own:
                self.restore()
        if self._depth == 0 and self.ends_command and self.signum is not None:
            raise Interrupted(self.signum, during_startup=False)

    def check(self) -> None:
        """Raise :class:`Interrupted` if a signal has arrived (before the robot is commanded)."""
        if self.signum is not None:
            raise Interrupted(self.signum)

    def _handle(self, signum: int, frame: object) -> None:
        self.count += 1
        if self.signum is not None:
            return  # a repeated signal changes nothing
        self.signum = signum
        if self._depth == 0:
            raise Interrupted(signum)


def current_stop_signals() -> StopSignals:
    """The installed instance (the command line's), or a new one for a run used as a library."""
    return _installed if _installed is not None else StopSignals()
