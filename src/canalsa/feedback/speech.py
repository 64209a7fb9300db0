"""Spoken feedback with eSpeak NG, never blocking the control loop.

:class:`Speaker` queues the events of a run and speaks them on its own thread with the
``espeak-ng`` program (Debian's ``espeak-ng`` package; no Python binding is maintained well
enough to depend on). The control loop only appends to a bounded queue: when the user cannot
keep up, the oldest unspoken phrase is dropped, and STOP-class events (stopped, tracking lost,
disconnected) go first. :func:`render_speech` writes a phrase to a WAV file instead of the
sound card — what the tests check, and a way to make the phrases for a web page.
"""

from __future__ import annotations

import collections
import shutil
import subprocess
import threading
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ConfigError
from .events import DEFAULT_PHRASES, EVENTS

__all__ = ["SpeechSettings", "Speaker", "render_speech", "espeak_program"]

#: Events spoken before any other waiting phrase.
URGENT = ("stopped", "tracking_lost", "pad_disconnected")


@dataclass(frozen=True)
class SpeechSettings:
    """A user's spoken feedback (the ``[speech]`` table of a controller profile).

    Parameters
    ----------
    enabled : bool
    voice : str
        An eSpeak NG voice (``espeak-ng --voices``), e.g. ``"en"``, ``"en-us"``, ``"de"``.
    rate : int
        Words per minute, 80–450.
    events : tuple of str
        Which of :data:`~canalsa.feedback.events.EVENTS` are spoken.
    phrases : dict of str to str
        Replacements of :data:`~canalsa.feedback.events.DEFAULT_PHRASES` (e.g. in another
        language); the viewer shows the same words.
    sounds : bool
        Whether the browser viewer plays its short sound for each event (the page's own mute
        toggle still silences them); independent of ``enabled``.
    """

    enabled: bool = False
    voice: str = "en"
    rate: int = 170
    events: tuple[str, ...] = EVENTS
    phrases: dict[str, str] = field(default_factory=dict)
    sounds: bool = True

    def __post_init__(self) -> None:
        if isinstance(self.rate, bool) or not isinstance(self.rate, int) or not 80 <= self.rate <= 450:
            raise ConfigError(f"speech rate {self.rate!r} is not 80–450 words per minute", "[speech] rate")
        unknown = sorted((set(self.events) | set(self.phrases)) - set(EVENTS))
        if unknown:
            raise ConfigError(f"unknown speech event(s) {unknown}", "[speech]", f"Use some of {list(EVENTS)}")
        if not self.voice or not all(c.isalnum() or c in "-_+" for c in self.voice):
            raise ConfigError(f"speech voice {self.voice!r} is not a voice name", "[speech] voice", "e.g. en-us")
        object.__setattr__(self, "events", tuple(self.events))
        if not isinstance(self.sounds, bool):
            raise ConfigError(f"speech sounds {self.sounds!r} is not true or false", "[speech] sounds")

    def phrase(self, event: str) -> str:
        """What is said for ``event``."""
        return self.phrases.get(event, DEFAULT_PHRASES[event])


def espeak_program() -> str:
    """Path of ``espeak-ng``.

    Raises
    ------
    ConfigError
        If it is not installed.
    """
    program = shutil.which("espeak-ng")
    if program is None:
        raise ConfigError(
            "spoken feedback needs the espeak-ng program", "speech", "Install it: sudo apt-get install espeak-ng"
        )
    return program


def render_speech(text: str, path: str | Path, voice: str = "en", rate: int = 170) -> Path:
    """Speak ``text`` into a WAV file (16-bit mono, 22.05 kHz); returns the path."""
    path = Path(path)
    command = [espeak_program(), "-v", voice, "-s", str(rate), "-w", str(path), "--", text]
    result = subprocess.run(command, capture_output=True, text=True, timeout=30)
    if result.returncode != 0 or not path.is_file():
        raise ConfigError(f"espeak-ng failed ({result.stderr.strip() or result.returncode})", str(path))
    return path


class Speaker:
    """Speaks events on a background thread; :meth:`say` returns at once.

    Parameters
    ----------
    settings : SpeechSettings
    play : callable(str) -> None, optional
        How a phrase is spoken; by default ``espeak-ng`` to the sound card. Tests pass a
        recorder or :func:`render_speech` into a folder.
    max_pending : int
        Phrases waiting at most; older ones are dropped.

    Attributes
    ----------
    spoken : list of str
        The events spoken so far, in order.
    dropped : int
        Events dropped because the queue was full.
    failures : int
        Phrases the speech program could not say (no sound card, ...); never raised.
    """

    def __init__(self, settings: SpeechSettings, play=None, max_pending: int = 4):
        self.settings = settings
        self._play = play or self._espeak
        self._pending: collections.deque[str] = collections.deque()
        self._max_pending = max_pending
        self._wake = threading.Condition()
        self._closed = False
        self.spoken: list[str] = []
        self.dropped = 0
        self.failures = 0
        self._idle = threading.Event()
        self._idle.set()
        self._thread = threading.Thread(target=self._run, name="canalsa-speech", daemon=True)
        self._thread.start()

    def say(self, event: str) -> None:
        """Queue ``event`` if the settings speak it (never blocks, never raises)."""
        if not self.settings.enabled or event not in self.settings.events:
            return
        with self._wake:
            if event in URGENT:
                self._pending.appendleft(event)
            else:
                self._pending.append(event)
            while len(self._pending) > self._max_pending:
                self._drop_oldest()
            self._idle.clear()
            self._wake.notify()

    def _drop_oldest(self) -> None:
        """Forget the oldest waiting phrase that is not urgent (or the oldest, if all are)."""
        index = next((k for k, e in enumerate(self._pending) if e not in URGENT), 0)
        del self._pending[index]
        self.dropped += 1

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Wait until everything queued was spoken; whether it was (within ``timeout`` s)."""
        return self._idle.wait(timeout)

    def close(self) -> None:
        """Stop the thread after the phrase being spoken (idempotent)."""
        with self._wake:
            self._closed = True
            self._wake.notify()
        self._thread.join(timeout=5.0)

    def __enter__(self) -> "Speaker":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _run(self) -> None:
        while True:
            with self._wake:
                while not self._pending and not self._closed:
                    self._idle.set()
                    self._wake.wait()
                if self._closed:
                    self._idle.set()
                    return
                event = self._pending.popleft()
            try:
                self._play(self.settings.phrase(event))
                self.spoken.append(event)
            except Exception:  # a broken sound card must never reach the control loop
                self.failures += 1

    def _espeak(self, text: str) -> None:
        settings = self.settings
        command = [espeak_program(), "-v", settings.voice, "-s", str(settings.rate), "--", text]
        result = subprocess.run(command, capture_output=True, timeout=30)
        if result.returncode != 0:
            raise RuntimeError(result.stderr)
