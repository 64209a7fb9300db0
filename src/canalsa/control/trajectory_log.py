"""The commanded trajectory in the session log: a compact ``path`` record at a modest rate.

:class:`TrajectoryRecorder` watches the controller's commands (the run loop calls
:meth:`~TrajectoryRecorder.observe` after every tick) and appends a ``path`` event to the
session log every :data:`TRAJECTORY_PERIOD` seconds of controller time while the command moves,
and at every change of state or direction::

    {"event": "path", "t": 12.3, "s": 0.4567, "p": [0.4123, -0.1234, 0.3456],
     "rho": 0.1234, "phi": -1.2345, "state": "running", "dir": 1}

``p`` is the commanded position (m, world frame, after the safety limits), ``s``, ``rho`` and
``phi`` the target's canal coordinates, ``state`` the controller's state and ``dir`` its direction
(+1 towards the far end). While the command holds still (idle, paused, waiting at an end) nothing
is written. Values are rounded to 0.1 mm, 0.1 ms and 1e-4 (``rho``, ``phi``): a minute of a run
adds about 75 kB (``docs/controller.md``). ``canalsa refine`` reads these records
(:mod:`canalsa.core.refine`).

The recorder also stores, in the log's header (``trajectory``), its period and the digest of the
canal (:func:`canalsa.core.canal_identity.canal_digest`), so that a log can be matched to its canal.
"""

from __future__ import annotations

from ..core.canal import Canal
from ..core.canal_identity import canal_digest
from .command import Command
from .session_log import SessionLog

__all__ = ["TRAJECTORY_EVENT", "TRAJECTORY_PERIOD", "TrajectoryRecorder"]

#: Name of the trajectory records in the session log.
TRAJECTORY_EVENT = "path"

#: Controller time between two trajectory records while the command moves, s.
TRAJECTORY_PERIOD = 0.1

#: Movement of the command below which a due record is skipped (the robot holds), m.
_STILL = 1e-4


class TrajectoryRecorder:
    """Appends the commanded trajectory to a session log.

    Parameters
    ----------
    log : SessionLog
        The controller's log; its header gets ``trajectory`` = ``{"period", "canal_digest"}``.
    canal : Canal
        The canal the controller runs.
    period : float
        Controller time between records while the command moves, s (> 0).
    """

    def __init__(self, log: SessionLog, canal: Canal, period: float = TRAJECTORY_PERIOD) -> None:
        if not period > 0.0:
            raise ValueError(f"trajectory period {period!r} s is not positive")
        self._log = log
        self._period = float(period)
        log.metadata["trajectory"] = {"period": self._period, "canal_digest": canal_digest(canal)}
        self._last: tuple | None = None  # (t, position, state, direction) of the latest record

    def observe(self, command: Command) -> None:
        """Record ``command`` if a record is due: a new state or direction, or a period passed and it moved."""
        last = self._last
        position = command.position
        if last is not None:
            t0, p0, state0, direction0 = last
            changed = command.state != state0 or command.direction != direction0
            if not changed:
                if command.time - t0 < self._period - 1e-9:
                    return
                if max(abs(a - b) for a, b in zip(position, p0)) < _STILL:
                    return
        self._record(command)

    def _record(self, command: Command) -> None:
        self._last = (command.time, command.position, command.state, command.direction)
        self._log.record(
            TRAJECTORY_EVENT,
            round(command.time, 4),
            s=round(command.s, 4),
            p=[round(v, 4) for v in command.position],
            rho=round(command.rho, 4),
            phi=round(command.phi, 4),
            state=str(command.state),
            dir=command.direction,
        )
