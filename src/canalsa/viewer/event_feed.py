"""The run's events on the page: a line with the latest event, and a short sound for each kind.

The run loop reports each event of :class:`canalsa.feedback.FeedbackEvents` (started, paused,
outside the canal, reach on, ...) to :meth:`EventFeed.show`. Every page has its own event line
(a viser HTML widget of that page, below the status), so a page opened later shows the latest
event without playing its sound again. When an event arrives, each page's line is rewritten with
a hidden image whose empty ``data:`` URL fails to load; its ``onerror`` handler calls the page's
``window.canalsaSound(kind)``, defined once by :func:`sound_script_html`. That function plays
the kind's tones from :data:`SOUNDS` with Web Audio oscillators (synthesised in the page: no
audio file, no request), unless the page's *Mute event sounds* box is ticked. The box is the
page's own (kept in the browser's ``localStorage``); the profile's ``[speech] sounds = false``
ticks it by default.

For tests and other tools the page also keeps ``window.canalsaSoundLog`` (every kind asked for)
and calls ``window.canalsaOnSound(kind, muted)`` when a page script has set it.
"""

from __future__ import annotations

import collections
import html
import json
import threading
from dataclasses import dataclass

import viser

from ..feedback.events import DEFAULT_PHRASES, EVENTS

__all__ = ["SOUNDS", "EVENT_ICONS", "ShownEvent", "EventFeed", "event_line_html", "sound_script_html"]

#: Each event's sound: the oscillator's waveform and its notes, ``(frequency Hz, duration s)``.
#: Short (at most 0.6 s), each kind its own melody; the urgent ones are square waves.
SOUNDS: dict[str, tuple[str, tuple[tuple[float, float], ...]]] = {
    "started": ("sine", ((523.25, 0.09), (783.99, 0.14))),
    "paused": ("sine", ((659.25, 0.09), (440.0, 0.16))),
    "correcting": ("triangle", ((880.0, 0.06),)),
    "outside": ("triangle", ((349.23, 0.08), (349.23, 0.08))),
    "inside": ("triangle", ((440.0, 0.07), (659.25, 0.1))),
    "at_end": ("sine", ((523.25, 0.08), (659.25, 0.08), (783.99, 0.18))),
    "stopped": ("square", ((220.0, 0.35),)),
    "tracking_lost": ("square", ((880.0, 0.1), (440.0, 0.1), (880.0, 0.1), (440.0, 0.1))),
    "pad_disconnected": ("square", ((659.25, 0.1), (329.63, 0.1), (220.0, 0.18))),
    "pad_connected": ("sine", ((329.63, 0.08), (659.25, 0.14))),
    "reach_on": ("sawtooth", ((392.0, 0.06), (493.88, 0.06), (587.33, 0.1))),
    "reach_off": ("sawtooth", ((587.33, 0.06), (493.88, 0.06), (392.0, 0.1))),
    "orientation_mode": ("triangle", ((523.25, 0.07), (587.33, 0.07), (523.25, 0.12))),
    "position_mode": ("triangle", ((523.25, 0.07), (440.0, 0.07), (523.25, 0.12))),
}

#: A symbol before each event's text on the page.
EVENT_ICONS = {
    "started": "▶",
    "paused": "❚❚",
    "correcting": "◉",
    "outside": "⚠",
    "inside": "✓",
    "at_end": "⚑",
    "stopped": "■",
    "tracking_lost": "⚠",
    "pad_disconnected": "⚠",
    "pad_connected": "🎮",
    "reach_on": "⤢",
    "reach_off": "⤡",
    "orientation_mode": "⟲",
    "position_mode": "✥",
}

# One line always (a long phrase is cut with an ellipsis), so the joystick below never moves.
_ONE_LINE = "height:1.7em;line-height:1.7em;padding:0 0.4em;border-radius:4px;white-space:nowrap;overflow:hidden;" \
    "text-overflow:ellipsis"
_LINE_STYLE = f"{_ONE_LINE};background:#f1f3f5"
_URGENT_STYLE = f"{_ONE_LINE};background:#ffe3e3"
_URGENT = ("stopped", "tracking_lost", "pad_disconnected")


@dataclass(frozen=True)
class ShownEvent:
    """One event as the page shows it.

    Attributes
    ----------
    kind : str
        One of :data:`canalsa.feedback.events.EVENTS`.
    text : str
        What the page says (the profile's phrase, or the default one).
    number : int
        1 for the first event shown, then counting up.
    time : float
        The viewer's clock when it was shown, s.
    """

    kind: str
    text: str
    number: int
    time: float


def event_line_html(event: ShownEvent | None, sound: bool) -> str:
    """The event line's HTML: the event's symbol and text, and (``sound``) the call of its sound.

    Parameters
    ----------
    event : ShownEvent or None
        None: the line before the first event.
    sound : bool
        Whether rendering the line plays the event's sound (not for a page that opens later).
    """
    if event is None:
        return f'<div class="canalsa-event" data-kind="" data-number="0" style="{_LINE_STYLE}">No events yet</div>'
    style = _URGENT_STYLE if event.kind in _URGENT else _LINE_STYLE
    text = html.escape(event.text)
    line = (
        f'<div class="canalsa-event" data-kind="{event.kind}" data-number="{event.number}" style="{style}" '
        f'title="{text}">{EVENT_ICONS[event.kind]} <b>{text}</b></div>'
    )
    if not sound:
        return line
    call = f"window.canalsaSound && window.canalsaSound({json.dumps(event.kind)})"
    return f'{line}<img alt="" src="data:," style="display:none" onerror="{html.escape(call, quote=True)}">'


# The page script behind the sounds. It sets up once per page (window.canalsaSound set); each
# time viser renders the widget again (a new mute box), the box is ticked as the page's choice
# is, and a listener on the document (not on the box) hears its changes. The AudioContext starts
# on the first key or pointer press, as browsers allow sound only after a gesture; before that a
# sound is asked for (and logged) but not heard.
_SCRIPT = """
if (!window.canalsaSound) {
  const sounds = %(sounds)s;
  const stored = window.localStorage ? localStorage.getItem('canalsa-muted') : null;
  window.canalsaMuted = stored === null ? %(muted)s : stored === '1';
  document.addEventListener('change', (ev) => {
    const box = ev.target;
    if (!box || box.id !== 'canalsa-mute') return;
    window.canalsaMuted = box.checked;
    try { localStorage.setItem('canalsa-muted', box.checked ? '1' : '0'); } catch (e) {}
    box.blur();
  }, true);
  window.canalsaSoundLog = [];
  const context = () => {
    const Audio = window.AudioContext || window.webkitAudioContext;
    if (!Audio) return null;
    if (!window.canalsaAudio) window.canalsaAudio = new Audio();
    if (window.canalsaAudio.state === 'suspended') window.canalsaAudio.resume();
    return window.canalsaAudio;
  };
  for (const type of ['pointerdown', 'keydown']) window.addEventListener(type, context, {capture: true, once: true});
  window.canalsaSound = (kind) => {
    window.canalsaSoundLog.push(kind);
    if (typeof window.canalsaOnSound === 'function') window.canalsaOnSound(kind, window.canalsaMuted);
    const sound = sounds[kind];
    if (window.canalsaMuted || !sound) return false;
    try {
      const audio = context();
      if (!audio) return false;
      let t = audio.currentTime + 0.01;
      for (const [frequency, duration] of sound[1]) {
        const tone = audio.createOscillator(), gain = audio.createGain();
        tone.type = sound[0];
        tone.frequency.setValueAtTime(frequency, t);
        gain.gain.setValueAtTime(0.0001, t);
        gain.gain.exponentialRampToValueAtTime(%(volume)s, t + 0.01);
        gain.gain.exponentialRampToValueAtTime(0.0001, t + duration);
        tone.connect(gain).connect(audio.destination);
        tone.start(t);
        tone.stop(t + duration + 0.02);
        t += duration + 0.03;
      }
      return true;
    } catch (e) { return false; }
  };
}
const canalsaMuteBox = document.getElementById('canalsa-mute');
if (canalsaMuteBox) canalsaMuteBox.checked = window.canalsaMuted;
"""

#: Loudness of the tones (Web Audio gain, 0–1): clearly heard, not startling.
VOLUME = 0.2


def sound_script_html(muted: bool = False) -> str:
    """HTML for ``gui.add_html``: the *Mute event sounds* box and the script of the sounds.

    Parameters
    ----------
    muted : bool
        Whether the box starts ticked on a browser that has not chosen yet (the profile's
        ``[speech] sounds = false``).
    """
    script = _SCRIPT % {"sounds": json.dumps(SOUNDS), "muted": json.dumps(bool(muted)), "volume": VOLUME}
    return (
        '<label style="font-size:0.85em"><input type="checkbox" id="canalsa-mute"> Mute event sounds</label>'
        f'<img alt="" src="data:," style="display:none" onerror="{html.escape(script, quote=True)}">'
    )


class EventFeed:
    """The events shown on the pages: the latest, a short history, and each page's event line.

    Parameters
    ----------
    phrases : dict of str to str, optional
        Replacements of :data:`~canalsa.feedback.events.DEFAULT_PHRASES` (the profile's).
    history : int
        How many of the latest events :attr:`history` keeps.

    Notes
    -----
    :meth:`show` is called by the run loop, :meth:`page_opened` and :meth:`page_closed` by
    viser's threads; a lock keeps them consistent.
    """

    def __init__(self, phrases: dict[str, str] | None = None, history: int = 20):
        self._phrases = dict(phrases or {})
        self._lock = threading.Lock()
        self._lines: dict[int, viser.GuiHtmlHandle] = {}
        self.history: collections.deque[ShownEvent] = collections.deque(maxlen=history)
        """deque of ShownEvent: the latest events, oldest first."""
        self._count = 0

    @property
    def latest(self) -> ShownEvent | None:
        """The last event shown, or None."""
        with self._lock:
            return self.history[-1] if self.history else None

    def text(self, kind: str) -> str:
        """What the page says for ``kind``."""
        return self._phrases.get(kind, DEFAULT_PHRASES[kind])

    def show(self, kind: str, now: float) -> ShownEvent:
        """Show event ``kind`` on every page and play its sound there.

        Raises
        ------
        ValueError
            For a kind that is not one of :data:`~canalsa.feedback.events.EVENTS`.
        """
        if kind not in EVENTS:
            raise ValueError(f"unknown event {kind!r}; the viewer shows {list(EVENTS)}")
        with self._lock:
            self._count += 1
            event = ShownEvent(kind, self.text(kind), self._count, float(now))
            self.history.append(event)
            content = event_line_html(event, sound=True)
            for line in self._lines.values():
                line.content = content
        return event

    def page_opened(self, client: viser.ClientHandle, order: float) -> None:
        """Give page ``client`` its event line (showing the latest event, silently) at ``order``."""
        with self._lock:  # so that no event falls between the line's first content and its updates
            latest = self.history[-1] if self.history else None
            self._lines[client.client_id] = client.gui.add_html(event_line_html(latest, sound=False), order=order)

    def page_closed(self, client_id: int) -> None:
        """Forget page ``client_id``'s line."""
        with self._lock:
            self._lines.pop(client_id, None)
