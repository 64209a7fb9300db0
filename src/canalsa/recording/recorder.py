"""Recording one demonstration: time-stamped poses between a start and a stop.

:class:`DemonstrationRecorder` is pure (no clock, no I/O, no threads): the caller feeds it
samples with their time stamps and the user's intents, and asks for the
:class:`~canalsa.core.demos.Demonstration` at the end. It waits, records, then is stopped::

    waiting --start--> recording --start or stop--> stopped

Samples given while waiting or after the stop are ignored. A sample with a non-finite value, a
zero quaternion, a gripper outside [0, 1] or a time stamp that does not increase (a repeated or
reordered message) is rejected and counted, never stored.
"""

from __future__ import annotations

import math
from enum import Enum

import numpy as np

from ..control.intent import Intent
from ..core.demos import MIN_SAMPLES, Demonstration
from ..errors import ConfigError, DemonstrationError

__all__ = ["RecorderState", "DemonstrationRecorder"]


class RecorderState(str, Enum):
    """Where a recording is."""

    WAITING = "waiting"
    RECORDING = "recording"
    STOPPED = "stopped"

    def __str__(self) -> str:
        return self.value


class DemonstrationRecorder:
    """Accumulates time-stamped end-effector samples into one demonstration.

    Parameters
    ----------
    source : str
        Name of the demonstration (the output file), used in error messages.
    with_gripper : bool
        Whether every sample carries a gripper closure (0 open, 1 closed).

    Attributes
    ----------
    rejected : int
        Samples refused (see the module notes).
    """

    def __init__(self, source: str = "recording", with_gripper: bool = False):
        self.source = source
        self.with_gripper = with_gripper
        self.rejected = 0
        self._state = RecorderState.WAITING
        self._times: list[float] = []
        self._positions: list[np.ndarray] = []
        self._orientations: list[np.ndarray] = []
        self._gripper: list[float] = []

    @property
    def state(self) -> RecorderState:
        return self._state

    @property
    def n_samples(self) -> int:
        """Samples stored so far."""
        return len(self._times)

    @property
    def duration(self) -> float:
        """Seconds from the first to the last stored sample (0 with fewer than two)."""
        return self._times[-1] - self._times[0] if len(self._times) > 1 else 0.0

    @property
    def positions(self) -> np.ndarray:
        """The recorded path so far, shape (N, 3), metres (a copy; for a live display)."""
        return np.array(self._positions, dtype=float).reshape(-1, 3)

    # -- start and stop -----------------------------------------------------------------------

    def start(self) -> None:
        """Begin recording (only from ``waiting``)."""
        if self._state is RecorderState.WAITING:
            self._state = RecorderState.RECORDING

    def stop(self) -> None:
        """End recording (only from ``recording``); later samples are ignored."""
        if self._state is RecorderState.RECORDING:
            self._state = RecorderState.STOPPED

    def handle(self, intent: Intent) -> bool:
        """Start on the ``start`` action; stop on ``start`` or ``stop`` while recording.

        Returns
        -------
        bool
            Whether the state changed.
        """
        before = self._state
        if before is RecorderState.WAITING and intent.start:
            self.start()
        elif before is RecorderState.RECORDING and (intent.start or intent.stop):
            self.stop()
        return self._state is not before

    # -- samples ------------------------------------------------------------------------------

    def add(self, time: float, position, orientation, gripper: float | None = None) -> bool:
        """Store one sample if recording and valid.

        Parameters
        ----------
        time : float
            Time stamp, seconds (any origin; the demonstration starts at 0).
        position : array_like, shape (3,)
            Metres, robot base frame.
        orientation : array_like, shape (4,)
            Quaternion ``(x, y, z, w)``, normalised here.
        gripper : float, optional
            Closure in [0, 1]; required when the recorder is ``with_gripper``.

        Returns
        -------
        bool
            Whether the sample was stored.

        Raises
        ------
        ConfigError
            If ``gripper`` is given to a recorder without gripper, or missing with one (a
            programming error, not bad data).
        """
        if (gripper is not None) != self.with_gripper:
            raise ConfigError(
                f"gripper={gripper!r} given to a recorder with_gripper={self.with_gripper}",
                "DemonstrationRecorder.add",
                "Pass a gripper value exactly when the recorder records the gripper",
            )
        if self._state is not RecorderState.RECORDING:
            return False
        sample = self._checked(time, position, orientation, gripper)
        if sample is None:
            self.rejected += 1
            return False
        t, p, q, g = sample
        self._times.append(t)
        self._positions.append(p)
        self._orientations.append(q)
        if g is not None:
            self._gripper.append(g)
        return True

    def _checked(self, time, position, orientation, gripper):
        try:
            t = float(time)
            p = np.array(position, dtype=float).reshape(3)
            q = np.array(orientation, dtype=float).reshape(4)
            g = None if gripper is None else float(gripper)
        except (TypeError, ValueError):
            return None
        norm = float(np.linalg.norm(q))
        if not (math.isfinite(t) and np.all(np.isfinite(p)) and math.isfinite(norm) and norm > 1e-6):
            return None
        if g is not None and not 0.0 <= g <= 1.0:
            return None
        if self._times and t <= self._times[-1]:
            return None
        return t, p, q / norm, g

    # -- result -------------------------------------------------------------------------------

    def demonstration(self) -> Demonstration:
        """The recorded demonstration, times from 0.

        Raises
        ------
        DemonstrationError
            With fewer than :data:`~canalsa.core.demos.MIN_SAMPLES` samples, or when the
            demonstration is unusable (it does not move, ...).
        """
        if self.n_samples < MIN_SAMPLES:
            raise DemonstrationError(
                f"only {self.n_samples} samples were recorded ({self.rejected} rejected), "
                f"at least {MIN_SAMPLES} are needed",
                self.source,
                "Record for longer between start and stop, and check that the pose topic is published",
            )
        times = np.array(self._times)
        return Demonstration(
            np.array(self._positions),
            np.array(self._orientations),
            np.array(self._gripper) if self.with_gripper else None,
            times - times[0],
            source=self.source,
        )
