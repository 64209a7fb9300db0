"""What a user reads: the canal plot, the cheat sheet's labels and the build summary."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from canalsa.devices import load_profile  # noqa: E402
from canalsa.devices.cheatsheet import label_plan  # noqa: E402
from canalsa.devices.label_layout import Part, leader_conflicts, place_labels  # noqa: E402
from canalsa.plotting import fit_box, view_facing  # noqa: E402


@pytest.mark.parametrize("name", ["xbox", "dualsense", "ps5_access", "generic"])
def test_no_cheat_sheet_leader_line_passes_over_another_button(name):
    plan = label_plan(load_profile(name))
    over, crossings = leader_conflicts(plan.parts, plan.slots)
    assert over == 0
    assert crossings <= 2
    assert set(plan.slots) == set(plan.texts)
    assert len({(slot.side, slot.y) for slot in plan.slots.values()}) == len(plan.slots)  # one label a slot


def test_a_button_behind_another_is_labelled_from_its_own_side():
    # Three buttons in a row: a straight line from the middle of the page to either side would
    # pass over a neighbour unless the labels go up or down around it.
    parts = [Part("left", ((-1.0, 0.0, 0.4),), 1.0), Part("middle", ((0.0, 0.0, 0.4),), 1.0),
             Part("right", ((1.0, 0.0, 0.4),), 1.0)]  # fmt: skip
    slots = place_labels(parts, ["left", "middle", "right"], left_x=-6.0, right_x=6.0, top=3.0, bottom=-3.0)
    assert slots["left"].side == -1 and slots["right"].side == 1
    assert abs(slots["middle"].y) > 0.5
    assert leader_conflicts(parts, slots) == (0, 0)


def test_the_plot_box_hugs_the_canal_with_true_proportions():
    points = np.array([[0.40, -0.4, 0.4], [0.45, 0.4, 0.8]])
    axes = Figure().add_subplot(projection="3d")
    fit_box(axes, points)
    assert axes.get_ylim()[0] == pytest.approx(-0.4 - 0.04) and axes.get_ylim()[1] == pytest.approx(0.44)
    x_span, z_span = np.ptp(axes.get_xlim()), np.ptp(axes.get_zlim())
    assert x_span == pytest.approx(0.3 * 0.8 * 1.1)  # a thin side grows to 30 % of the longest
    assert z_span == pytest.approx(0.4 * 1.1)
    aspect = np.asarray(axes.get_box_aspect())
    assert aspect / aspect.max() == pytest.approx(np.array([x_span, 0.88, z_span]) / 0.88)


def test_the_view_looks_at_the_canal_plane():
    t = np.linspace(0.0, np.pi, 50)
    vertical_yz = np.column_stack([np.full_like(t, 0.4), 0.4 * np.cos(t), 0.4 + 0.2 * np.sin(t)])
    elevation, azimuth = view_facing(vertical_yz)
    assert elevation == pytest.approx(20.0) and azimuth % 180.0 == pytest.approx(25.0)
    horizontal = np.column_stack([0.4 + 0.2 * np.cos(t), 0.3 * np.sin(t), np.full_like(t, 0.1)])
    assert view_facing(horizontal)[0] == pytest.approx(60.0)


def test_build_output_says_how_far_apart_the_demonstrations_are():
    from canalsa.core.build import canal_from_directrix
    from canalsa.cli import demonstration_agreement

    line = np.column_stack([np.linspace(0.0, 0.5, 100), np.zeros(100), np.zeros(100)])
    canal = canal_from_directrix(line, 0.02)
    import dataclasses

    shifted = dataclasses.replace(canal, demonstrations=np.stack([line, line + [0.0, 0.01, 0.0]]))
    assert demonstration_agreement(shifted) == pytest.approx((0.01, 0.01))
    assert demonstration_agreement(dataclasses.replace(canal, demonstrations=None)) is None
