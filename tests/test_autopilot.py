"""The autopilot of headless demos does the task as a user would: painting paints a circle."""

from __future__ import annotations

import numpy as np
import pytest

from canalsa.core.build import build_canal
from canalsa.control import ControllerState, SharedController
from canalsa.core.mapping import ViewFrame, mapping_from_name
from canalsa.runner import AutoPilot
from canalsa.tasks import bundled_demonstrations


@pytest.fixture(scope="module")
def painting_canal():
    return build_canal(bundled_demonstrations("painting"))


def test_painting_autopilot_traces_a_circle_on_the_end_disk_then_comes_back(painting_canal):
    pilot = AutoPilot.for_canal(painting_canal, task="painting")
    assert pilot.carries and pilot.end_stroke > 0
    controller = SharedController(painting_canal, mapping_from_name("dynamic"), ViewFrame.front())
    dt, t, stroke = 0.01, 0.0, []
    while not pilot.finished and t < 200.0:
        command = controller.tick(dt, pilot.poll(t))
        pilot.observe(command)
        if pilot.phase == "stroking":
            stroke.append(command.position)
        t += dt
    assert pilot.finished and controller.state is ControllerState.AT_END
    end = painting_canal.disk_at(painting_canal.length)
    offsets = np.array(stroke) - np.asarray(end.center)
    # Every stroke point is on the end disk's plane (the board), and together they go round it.
    assert np.max(np.abs(offsets @ np.asarray(end.tangent))) < 1e-4  # 0.1 mm: the brush stays on the board
    on_disk = np.column_stack([offsets @ np.asarray(end.x_axis), offsets @ np.asarray(end.y_axis)])
    middle = on_disk.mean(axis=0)
    radii = np.linalg.norm(on_disk - middle, axis=1)
    assert radii.mean() > 0.01 and radii.std() < 0.15 * radii.mean()  # a circle, not a dot or a line
    angles = np.unwrap(np.arctan2(*(on_disk - middle).T[::-1]))
    assert np.ptp(angles) > 1.8 * np.pi  # all the way round


def test_other_tasks_keep_the_plain_round_trip(painting_canal):
    assert AutoPilot.for_canal(painting_canal, task="relocation").end_stroke == 0.0
    assert AutoPilot.for_canal(painting_canal).end_stroke == 0.0
