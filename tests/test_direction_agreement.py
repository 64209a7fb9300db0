"""Tests of the mapping alignment report on canals whose answer is known by hand."""

from __future__ import annotations

import math
import io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from canalsa.core.build import canal_from_directrix
from canalsa.core.canal import Canal
from canalsa.errors import ConfigError
from canalsa.core.mapping import DynamicMapping, MappedAxes, ViewFrame
from canalsa.core.disk_kinds import MIN_PROJECTION
from canalsa.study.direction_agreement import AngleSummary, agreement_report, expected_directions
from canalsa.study.cli import study_app
from canalsa.study.plots import plot_agreement
from canalsa.study.tables import agreement_markdown

FRONT = ViewFrame.front()  # at (1, 0, 0), facing -x, right = +y
X, Y, Z = np.eye(3)


def straight_canal(direction, start=(0.4, 0.1, 0.3), length=0.3, n=61) -> Canal:
    points = np.asarray(start) + np.outer(np.linspace(0.0, length, n), direction)
    return canal_from_directrix(points, 0.03)


def turning_canal(max_angle_deg: float = 180.0, n: int = 181) -> Canal:
    """Horizontal disks (canal going up) whose x axis turns from the front user's right (+y)
    towards their forward (-x) by 0 ... ``max_angle_deg`` degrees, linearly."""
    alpha = np.radians(np.linspace(0.0, max_angle_deg, n))
    x_axes = np.cos(alpha)[:, None] * Y + np.sin(alpha)[:, None] * -X
    tangents = np.tile(Z, (n, 1))
    s = np.linspace(0.0, 0.3, n)
    return Canal(
        s=s,
        centers=np.array([0.4, 0.0, 0.2]) + s[:, None] * Z,
        tangents=tangents,
        radii=np.full(n, 0.03),
        x_axes=x_axes,
        y_axes=np.cross(tangents, x_axes),
        handedness=np.ones(n),
        orientations=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
        orientation_spread=np.zeros(n),
    )


def test_canal_heading_away_from_the_user_has_vertical_disks_where_forward_means_up():
    canal = straight_canal(-X)  # away from the front user, disks in the y-z plane
    np.testing.assert_allclose(canal.x_axes[0], Y, atol=1e-12)
    np.testing.assert_allclose(canal.y_axes[0], -Z, atol=1e-12)
    report = agreement_report(canal, FRONT)
    assert report.vertical.all()
    np.testing.assert_allclose(report.expected_forward, np.tile(Z, (canal.n_disks, 1)))
    for name in ("dynamic", "view-aligned"):
        result = report[name]
        np.testing.assert_allclose(result.right, np.tile(Y, (canal.n_disks, 1)), atol=1e-9)
        np.testing.assert_allclose(result.forward, np.tile(Z, (canal.n_disks, 1)), atol=1e-9)
        assert result.right_summary.max < 1e-6 and result.forward_summary.max < 1e-6
        assert result.both_within_45 == 1.0
        assert set(result.forward_meaning) == {"up"} and set(result.right_meaning) == {"right"}
    assert set(report["dynamic"].cases) == {"vertical-facing"}
    fixed = report["fixed"]  # stick right along x_s = +y, stick forward along y_s = -z (down)
    assert fixed.right_summary.max == pytest.approx(0.0, abs=1e-6)
    assert fixed.forward_summary.mean == pytest.approx(math.pi)
    assert fixed.forward_summary.within_45 == 0.0 and set(fixed.forward_meaning) == {"down"}


def test_canal_going_up_has_horizontal_disks_where_fixed_axes_are_off_by_90_degrees():
    canal = straight_canal(Z)  # x_s = +x (the user's back), y_s = +y (the user's right)
    report = agreement_report(canal, FRONT)
    assert not report.vertical.any()
    fixed, dynamic = report["fixed"], report["dynamic"]
    assert fixed.right_summary.mean == pytest.approx(math.pi / 2) and fixed.forward_summary.mean == pytest.approx(math.pi / 2)
    assert set(fixed.right_meaning) == {"back"} and set(fixed.forward_meaning) == {"right"}
    assert dynamic.right_summary.max < 1e-6 and dynamic.forward_summary.max < 1e-6
    assert set(dynamic.cases) == {"horizontal"}
    np.testing.assert_allclose(dynamic.forward, np.tile(-X, (canal.n_disks, 1)), atol=1e-9)


def test_disk_whose_normal_is_the_users_right_is_degenerate_for_right_and_dynamic_right_goes_back():
    canal = straight_canal(Y, start=(0.4, 0.1, 0.3))  # on the user's right, heading further right
    report = agreement_report(canal, FRONT)
    assert report.right_degenerate.all() and not report.forward_degenerate.any()
    dynamic = report["dynamic"]
    assert set(dynamic.cases) == {"vertical-sideways"}
    # Paper's rule: on a sideways disk on the user's right, stick right moves back (+x).
    np.testing.assert_allclose(dynamic.right, np.tile(X, (canal.n_disks, 1)), atol=1e-9)
    assert set(dynamic.right_meaning) == {"back"}
    # Nothing in the disk plane is closer to the user's right: the raw angle, 90 degrees, is used.
    np.testing.assert_allclose(dynamic.right_error, math.pi / 2, atol=1e-9)
    np.testing.assert_allclose(dynamic.right_error, dynamic.right_raw_error)
    assert dynamic.forward_summary.max < 1e-6  # forward is up
    assert report["fixed"].forward_summary.mean == pytest.approx(math.pi)  # y_s = -z


def test_turning_axes_fixed_error_follows_the_turn_and_dynamic_swaps_axes_past_45_plus_margin():
    canal = turning_canal(180.0, n=181)  # one degree per disk
    report = agreement_report(canal, FRONT)
    alpha = np.radians(np.arange(181.0))
    fixed, dynamic = report["fixed"], report["dynamic"]
    np.testing.assert_allclose(fixed.right_error, alpha, atol=1e-9)
    np.testing.assert_allclose(fixed.right_raw_error, alpha, atol=1e-9)
    summary = fixed.right_summary
    assert summary.mean == pytest.approx(math.pi / 2)
    assert summary.median == pytest.approx(math.pi / 2)
    assert summary.p90 == pytest.approx(math.radians(162.0))
    assert summary.within_45 == pytest.approx(46 / 181)
    # The axes turn smoothly: no jump, no case change, but stick right stops meaning "right"
    # (past 55 deg: forward) and then means "left" (past 145 deg).
    assert fixed.mapping_changes == 0
    assert fixed.right_meaning[0] == "right" and fixed.right_meaning[-1] == "left"
    assert fixed.right_meaning[54] == "right" and fixed.right_meaning[56] == "forward"
    assert fixed.right_meaning[144] == "forward" and fixed.right_meaning[146] == "left"
    assert fixed.right_meaning_changes == 2
    # The dynamic mapping re-pairs at 50 deg and 140 deg (45 +- the 5 deg hysteresis): two
    # 90-degree jumps of the world direction, while stick right keeps meaning "right".
    assert dynamic.right_summary.max == pytest.approx(math.radians(50.0), abs=1e-9)
    assert dynamic.right_summary.within_45 < 1.0
    assert np.flatnonzero(dynamic.jumps).tolist() == [51, 141]
    assert dynamic.mapping_changes == 2 and not dynamic.case_changes.any()
    assert dynamic.right_meaning_changes == 0 and set(dynamic.right_meaning) == {"right"}
    assert report["view-aligned"].right_summary.max < 1e-6


def test_dynamic_mapping_is_reset_then_run_in_disk_order_with_its_hysteresis():
    canal = turning_canal(180.0, n=181)
    mapping = DynamicMapping()
    mapping.map(canal.centers[100], canal.tangents[100], canal.x_axes[100], canal.y_axes[100], FRONT)  # stale state
    report = agreement_report(canal, FRONT, mappings=[mapping])
    fresh = DynamicMapping()
    expected = [fresh.map(c, t, x, y, FRONT).right_direction for c, t, x, y in
                zip(canal.centers, canal.tangents, canal.x_axes, canal.y_axes)]  # fmt: skip
    np.testing.assert_allclose(report["dynamic"].right, expected, atol=1e-12)
    # Run backwards, the hysteresis swaps at other disks: order matters.
    backwards = DynamicMapping()
    reverse = [backwards.map(c, t, x, y, FRONT).right_direction for c, t, x, y in
               zip(canal.centers[::-1], canal.tangents[::-1], canal.x_axes[::-1], canal.y_axes[::-1])][::-1]  # fmt: skip
    assert not np.allclose(reverse, expected)


class _SameAxisTwice:
    name = "same-axis"

    def reset(self) -> None:
        pass

    def map(self, center, tangent, x_axis, y_axis, view) -> MappedAxes:
        return MappedAxes(x_axis, 1.0, x_axis, -1.0, "fixed")


class _DeadForward:
    name = "dead-forward"

    class _Axes:
        case = "fixed"

        def __init__(self, x_axis):
            self.x_axis = np.asarray(x_axis, dtype=float)

        def displacement(self, jx, jy):
            return jx * self.x_axis

    def reset(self) -> None:
        pass

    def map(self, center, tangent, x_axis, y_axis, view):
        return self._Axes(x_axis)


def test_duplicated_and_dead_directions_are_counted_and_dead_ones_score_90_degrees():
    canal = straight_canal(Z)
    report = agreement_report(canal, FRONT, mappings=["fixed", _SameAxisTwice(), _DeadForward()])
    assert report["fixed"].n_duplicated == 0 and report["fixed"].n_dead == 0
    same = report["same-axis"]
    assert same.n_duplicated == canal.n_disks and same.n_dead == 0
    dead = report["dead-forward"]
    assert dead.n_dead == canal.n_disks and dead.n_duplicated == 0
    np.testing.assert_allclose(dead.forward_error, math.pi / 2)
    assert set(dead.forward_meaning) == {"none"}
    np.testing.assert_allclose(dead.forward, 0.0)


def test_bad_arguments_raise_clear_errors():
    canal = straight_canal(Z)
    with pytest.raises(ConfigError, match="unknown input mapping"):
        agreement_report(canal, FRONT, mappings=["fixed", "joystick"])
    with pytest.raises(ConfigError, match="repeated"):
        agreement_report(canal, FRONT, mappings=["fixed", "fixed"])
    with pytest.raises(TypeError, match="view is a str. Pass a ViewFrame"):
        agreement_report(canal, "front")
    with pytest.raises(KeyError, match="no mapping"):
        agreement_report(canal, FRONT, mappings=["fixed"])["dynamic"]


def test_angle_summary_by_hand():
    summary = AngleSummary.of(np.radians([0.0, 10.0, 20.0, 90.0, 180.0]))
    assert math.degrees(summary.mean) == pytest.approx(60.0)
    assert math.degrees(summary.median) == pytest.approx(20.0)
    assert math.degrees(summary.p90) == pytest.approx(144.0)  # 90 + 0.6 * (180 - 90)
    assert math.degrees(summary.max) == pytest.approx(180.0)
    assert summary.within_45 == pytest.approx(0.6)


def _wavy_canal(amplitudes: list[float], phases: list[float]) -> Canal:
    u = np.linspace(0.0, 1.0, 120)
    points = np.c_[
        0.5 + amplitudes[0] * np.sin(2 * np.pi * u + phases[0]),
        -0.3 + 0.6 * u + amplitudes[1] * np.sin(3 * np.pi * u + phases[1]),
        0.3 + amplitudes[2] * np.sin(2 * np.pi * u + phases[2]),
    ]
    return canal_from_directrix(points, 0.03)


@settings(max_examples=12, deadline=None)
@given(
    amplitudes=st.lists(st.floats(0.0, 0.3), min_size=3, max_size=3),
    phases=st.lists(st.floats(0.0, 2 * math.pi), min_size=3, max_size=3),
    view=st.sampled_from(["front", "left", "right", "rear"]),
)
def test_projected_and_raw_errors_agree_on_which_side_of_90_degrees_they_are(amplitudes, phases, view):
    """For an in-plane direction p and expectation e: cos(raw) = |e_plane| cos(projected)."""
    canal = _wavy_canal(amplitudes, phases)
    report = agreement_report(canal, ViewFrame.from_name(view))
    vertical, right, forward = expected_directions(canal, ViewFrame.from_name(view))
    np.testing.assert_array_equal(vertical, report.vertical)
    for achievable, degenerate in ((report.achievable_right, report.right_degenerate),
                                   (report.achievable_forward, report.forward_degenerate)):  # fmt: skip
        np.testing.assert_allclose(np.linalg.norm(achievable, axis=1), 1.0, atol=1e-9)
        in_plane = np.abs(np.sum(achievable * canal.tangents, axis=1))
        assert (in_plane[~degenerate] < 1e-9).all()
    for result in report.mappings:
        assert (np.abs(np.sum(result.right * canal.tangents, axis=1)) < 1e-6).all()  # all move in the disk
        for axis, degenerate, expected in (("right", report.right_degenerate, right),
                                           ("forward", report.forward_degenerate, forward)):  # fmt: skip
            projected = getattr(result, f"{axis}_error")
            raw = getattr(result, f"{axis}_raw_error")
            assert ((projected >= 0) & (projected <= math.pi + 1e-12)).all()
            length = np.linalg.norm(expected - np.sum(expected * canal.tangents, axis=1)[:, None] * canal.tangents, axis=1)
            ok = ~degenerate
            assert (length[ok] >= MIN_PROJECTION).all()
            np.testing.assert_allclose(np.cos(raw[ok]), length[ok] * np.cos(projected[ok]), atol=1e-9)
            summary = getattr(result, f"{axis}_summary")
            assert summary.median <= summary.p90 + 1e-12 <= summary.max + 2e-12
        assert 0 <= result.mapping_changes < canal.n_disks


def test_plot_markdown_and_cli_on_a_saved_canal(tmp_path):
    canal = turning_canal(120.0, n=61)
    report = agreement_report(canal, FRONT)
    image = plot_agreement(report, tmp_path / "plots" / "alignment.png", title="turning")
    assert image.stat().st_size > 10_000 and image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    markdown = agreement_markdown(report)
    for name in ("fixed", "dynamic", "view-aligned"):
        assert f"| {name} |" in markdown
    canal_file = canal.save(tmp_path / "turn.npz")
    result = CliRunner().invoke(
        study_app, ["alignment", "--canal", str(canal_file), "--user", "front", "--output", str(tmp_path / "out")],
        env={"COLUMNS": "200"},
    )
    assert result.exit_code == 0, result.output
    assert "dynamic" in result.output and "view-aligned" in result.output
    assert (tmp_path / "out" / "alignment_turn_front.png").is_file()
    written = (tmp_path / "out" / "alignment_turn_front.md").read_text()
    assert "61 disks (0 near-vertical)" in written
    fixed_row = next(line for line in written.splitlines() if line.startswith("| fixed |"))
    assert "60.0° / 60.0° / 108.0° / 120.0°" in fixed_row  # mean, median, p90, max of 0..120 deg
    bad = CliRunner().invoke(study_app, ["alignment", "--canal", str(canal_file), "--task", "painting"])
    assert isinstance(bad.exception, ConfigError)


def test_alignment_table_fits_in_100_columns_with_every_mapping():
    from rich.console import Console

    from canalsa.study.cli import _alignment_table
    from canalsa.tasks import bundled_demonstrations
    from canalsa.core.build import build_canal

    canal = build_canal(bundled_demonstrations("painting"))
    report = agreement_report(canal, ViewFrame.from_name("left"), ["fixed", "geosacs-axes", "dynamic", "view-aligned"])
    console = Console(width=200, record=True, file=io.StringIO())
    console.print(_alignment_table(report, "painting, user left"))
    lines = console.export_text().splitlines()
    assert max(len(line.rstrip()) for line in lines) <= 100
    names = {m.name for m in report.mappings}
    rows = {line.split()[0]: line for line in lines if line.split() and line.split()[0] in names}
    assert set(rows) == {"fixed", "geosacs-axes", "dynamic", "view-aligned"}
    for row in report.summary_rows():  # every number whole, none cut off
        cells = rows[row["mapping"]].split()
        assert f"{row['right_mean']:.0f}/{row['right_p90']:.0f}/{row['right_max']:.0f}" in cells
        assert cells[-1] == str(row["duplicated"])
