"""Recording one demonstration: time-stamped poses between a start and a stop.

:class:`DemonstrationRecorder` is pure (no clock, no I/O, no threads): the caller feeds it
samples with their time stamps and the user's intents, and asks for the
:class:`~canalsa.core.demos.Demonstration` at the end. It waits, records, then is stopped::

    waiting --start--> recording --start or stop--> stopped

Samples given while waiting or after the stop are ignored. A sample with a non-finite value, a
zero quaternion, a gripper outside [0, 1] or the time stamp of the previous one (a repeated
message) is rejected and counted, never stored.

Time stamps are checked against the recording's timeline: a sample stamped before the last one
or more than ``max_gap`` after it is held back. If the next samples return to the timeline, the
held-back ones were stray (a pose stamped far in the future, a reordered message): they are
skipped and counted. If instead ``resync_samples`` of them follow each other regularly, the
clock has jumped (stepped back, leapt ahead, or the feed stalled): the recording carries on from
them, shifted to continue the timeline, and the jump is counted. Either way the recording never
silently stops; :attr:`DemonstrationRecorder.has_gaps` tells whether it happened, and
:meth:`DemonstrationRecorder.demonstration` refuses such a recording unless ``allow_gaps``.
"""

from __future__ import annotations

import math
from enum import Enum
from typing import Callable, NamedTuple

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


#: Shortest time step a timeline is continued with after a clock jump, s.
_MIN_STEP = 1e-6


class _Sample(NamedTuple):
    t: float
    position: np.ndarray
    orientation: np.ndarray
    gripper: float | None


#: Called with every stored sample: time (s, on the recording's timeline), position (3,),
#: unit quaternion (4,) and gripper (or None).
SampleSink = Callable[[float, np.ndarray, np.ndarray, "float | None"], None]


class DemonstrationRecorder:
    """Accumulates time-stamped end-effector samples into one demonstration.

    Parameters
    ----------
    source : str
        Name of the demonstration (the output file), used in error messages.
    with_gripper : bool
        Whether every sample carries a gripper closure (0 open, 1 closed).
    max_gap : float
        Largest time step between two samples still on the timeline, s.
    resync_samples : int
        Regular samples off the timeline after which the recording follows them (a clock jump).
    sink : callable, optional
        Called with every stored sample (see :data:`SampleSink`), e.g. to stream it to a file.

    Attributes
    ----------
    rejected : int
        Samples refused as invalid or repeated (see the module notes).
    skipped : int
        Samples off the timeline that were left out.
    clock_jumps : int
        Times the recording carried on after the time stamps jumped.
    gap_times : list of float
        Where each skip or jump happened, seconds from the first stored sample.
    """

    def __init__(
        self,
        source: str = "recording",
        with_gripper: bool = False,
        max_gap: float = 1.0,
        resync_samples: int = 5,
        sink: SampleSink | None = None,
    ):
        if not (max_gap > 0 and math.isfinite(max_gap)) or resync_samples < 1:
            raise ConfigError(
                f"max_gap={max_gap!r} s and resync_samples={resync_samples!r}",
                "DemonstrationRecorder",
                "Give a positive max_gap and at least one resync sample",
            )
        self.source = source
        self.with_gripper = with_gripper
        self.max_gap = float(max_gap)
        self.resync_samples = int(resync_samples)
        self.rejected = 0
        self.skipped = 0
        self.clock_jumps = 0
        self.gap_times: list[float] = []
        self._sink = sink
        self._offset = 0.0
        self._pending: list[_Sample] = []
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
            self._skip_pending()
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
        if not self._times:
            self._store(sample)
            return True
        step = sample.t + self._offset - self._times[-1]
        if step == 0.0:  # the same stamp again: a repeated message
            self.rejected += 1
            return False
        if not 0.0 < step <= self.max_gap:
            return self._off_timeline(sample)
        self._skip_pending()  # back on the timeline: the held-back samples were stray
        self._store(sample)
        return True

    @property
    def has_gaps(self) -> bool:
        """Whether samples were skipped or the clock jumped (see the module notes)."""
        return self.skipped + len(self._pending) > 0 or self.clock_jumps > 0

    def gap_report(self) -> str:
        """One phrase on the gaps, e.g. ``"3 samples skipped, 1 clock jump (first at 2.35 s)"``."""
        skipped = self.skipped + len(self._pending)
        parts = [f"{skipped} sample{'s' if skipped != 1 else ''} skipped"] if skipped else []
        if self.clock_jumps:
            parts.append(f"{self.clock_jumps} clock jump{'s' if self.clock_jumps != 1 else ''}")
        where = f" (first at {self.gap_times[0]:.2f} s)" if self.gap_times else ""
        return (", ".join(parts) or "no gaps") + where

    def _store(self, sample: _Sample) -> None:
        t = sample.t + self._offset
        self._times.append(t)
        self._positions.append(sample.position)
        self._orientations.append(sample.orientation)
        if sample.gripper is not None:
            self._gripper.append(sample.gripper)
        if self._sink is not None:
            self._sink(t - self._times[0], sample.position, sample.orientation, sample.gripper)

    def _mark_gap(self) -> None:
        self.gap_times.append(self._times[-1] - self._times[0])

    def _skip_pending(self) -> None:
        if self._pending:
            self._mark_gap()
            self.skipped += len(self._pending)
            self._pending.clear()

    def _typical_step(self) -> float:
        """The usual time between samples, s: the median of the last steps stored or held back."""
        steps = np.diff(self._times[-50:])
        if len(steps) == 0:
            steps = np.diff([s.t for s in self._pending])
        step = float(np.median(steps)) if len(steps) else self.max_gap
        return min(max(step, _MIN_STEP), self.max_gap)

    def _off_timeline(self, sample: _Sample) -> bool:
        """Hold back a sample off the timeline; follow the held-back ones once they are a timeline."""
        if self._pending and 0.0 < sample.t - self._pending[-1].t <= self.max_gap:
            self._pending.append(sample)
        else:
            self._skip_pending()
            self._pending.append(sample)
        if len(self._pending) < self.resync_samples:
            return False
        self._mark_gap()
        self.clock_jumps += 1
        last = self._times[-1]
        self._offset = last + self._typical_step() - self._pending[0].t
        while self._pending[0].t + self._offset <= last:  # rounding of large stamps
            self._offset = float(np.nextafter(self._offset, math.inf))
        held, self._pending = self._pending, []
        for pending in held:
            if pending.t + self._offset > self._times[-1]:
                self._store(pending)
            else:  # two stamps closer than the offset's precision: keep the times increasing
                self.skipped += 1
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
        return _Sample(t, p, q / norm, g)

    # -- result -------------------------------------------------------------------------------

    def demonstration(self, allow_gaps: bool = False) -> Demonstration:
        """The recorded demonstration, times from 0.

        Parameters
        ----------
        allow_gaps : bool
            Return it even if samples were skipped or the clock jumped (:attr:`has_gaps`).

        Raises
        ------
        DemonstrationError
            With fewer than :data:`~canalsa.core.demos.MIN_SAMPLES` samples, with gaps unless
            ``allow_gaps``, or when the demonstration is unusable (it does not move, ...).
        """
        if self.has_gaps and not allow_gaps:
            raise DemonstrationError(
                f"the recording has gaps: {self.gap_report()}",
                self.source,
                "Check the robot's clock and the pose topic and record again, or keep it with --allow-gaps",
            )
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
