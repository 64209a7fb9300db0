"""Who drives a run decides its pace: people get real time, scripts and the autopilot full speed."""

from __future__ import annotations

from canalsa.devices import ScriptedInput
from canalsa.launch import key_help_line, person_at_controls
from canalsa.runner import AutoPilot, MergedInput


class Pad:
    def poll(self, now):  # pragma: no cover - never polled here
        raise AssertionError


def test_a_pad_or_keyboard_means_a_person_and_real_time(tmp_path):
    script = tmp_path / "s.jsonl"
    script.write_text('{"t": 0.0, "press": ["start"]}\n')
    assert not person_at_controls(None)
    assert not person_at_controls(AutoPilot())
    assert not person_at_controls(ScriptedInput(script))
    assert person_at_controls(Pad())
    assert person_at_controls(MergedInput([ScriptedInput(script), Pad()]))


def test_the_terminal_is_told_the_keys():
    line = key_help_line()
    assert line.startswith("keys: ") and "stick forward" in line and "Space STOP" in line
