"""Feedback the user can hear: run events (:mod:`.events`) spoken with eSpeak NG (:mod:`.speech`)."""

from .events import DEFAULT_PHRASES, EVENTS, FeedbackEvents
from .speech import SpeechSettings, Speaker, render_speech

__all__ = ["DEFAULT_PHRASES", "EVENTS", "FeedbackEvents", "SpeechSettings", "Speaker", "render_speech"]
