"""Placing canals in another arm's frame, the reach check before moving, and ``canalsa place``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.errors import ConfigError
from canalsa.core.placement import Placement, place_canal

#: Where "another arm" recorded the relocation task: 0.6 m aside, 0.25 m lower, turned 90°.
ELSEWHERE = Placement((0.6, 0.5, -0.25), math.radians(90.0))


@pytest.fixture(scope="module")
def relocation():
    from canalsa.cli import _bundled_canal

    return _bundled_canal("relocation")[0]


@pytest.fixture(scope="module")
def solver():
    pytest.importorskip("mujoco")
    from canalsa.robots.sim.reach import ReachSolver

    return ReachSolver()


# --- the placement itself ----------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, translation, yaw",
    [("0.1 -0.2 0 90deg", (0.1, -0.2, 0.0), math.pi / 2), ("0,0,0.5,-1.5", (0.0, 0.0, 0.5), -1.5)],
)
def test_placements_read_metres_and_radians_or_degrees(text, translation, yaw):
    placement = Placement.parse(text)
    assert placement.translation == pytest.approx(translation) and placement.yaw == pytest.approx(yaw)
    assert Placement.parse(placement.describe()).yaw == pytest.approx(yaw, abs=1e-4)


@pytest.mark.parametrize(
    "text, problem", [("0 0 0", "3 values, not 4"), ("a b c d", "not four numbers"), ("500 0 0 0", "beyond 10 m")]
)
def test_bad_placements_say_what_to_write(text, problem):
    with pytest.raises(ConfigError, match=problem):
        Placement.parse(text)


angles = st.floats(-2 * math.pi, 2 * math.pi)
shifts = st.tuples(*(st.floats(-2.0, 2.0),) * 3)


@settings(max_examples=30, deadline=None)
@given(shifts, angles, st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(-math.pi, math.pi))
def test_a_placed_canal_is_the_same_canal_moved_rigidly(relocation, shift, yaw, u, rho, phi):
    placement = Placement(shift, yaw)
    placed = place_canal(relocation, placement)
    s = u * relocation.length
    point = relocation.point(s, rho * relocation.disk_at(s).radius, phi)
    assert np.allclose(placed.point(s, rho * placed.disk_at(s).radius, phi), placement.apply(point), atol=1e-9)
    assert np.array_equal(placed.radii, relocation.radii) and np.array_equal(placed.s, relocation.s)
    frames = np.cross(placed.x_axes, placed.y_axes)
    assert np.allclose(frames, placed.handedness[:, None] * placed.tangents, atol=1e-9)
    assert np.allclose(np.linalg.norm(placed.orientations, axis=1), 1.0)
    assert np.all(np.sum(placed.orientations[1:] * placed.orientations[:-1], axis=1) >= 0.0)


def test_the_tool_turns_with_the_canal_and_placements_compose(relocation, tmp_path):
    from scipy.spatial.transform import Rotation

    placed = place_canal(relocation, ELSEWHERE)
    tool_z = Rotation.from_quat(relocation.orientations).apply([0.0, 0.0, 1.0])
    placed_z = Rotation.from_quat(placed.orientations).apply([0.0, 0.0, 1.0])
    assert np.allclose(placed_z, tool_z @ ELSEWHERE.matrix.T, atol=1e-9)
    back = Placement(tuple(-ELSEWHERE.matrix.T @ np.asarray(ELSEWHERE.translation)), -ELSEWHERE.yaw)
    restored = place_canal(placed, back)
    assert np.allclose(restored.centers, relocation.centers, atol=1e-12)
    assert restored.provenance["placement"]["translation"] == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)
    loaded = type(placed).load(placed.save(tmp_path / "placed.npz"))
    assert loaded.provenance["placement"]["yaw"] == pytest.approx(ELSEWHERE.yaw)


# --- reach -------------------------------------------------------------------------------------


def test_the_bundled_canal_is_within_the_pandas_reach_and_a_far_one_is_not(relocation, solver):
    from canalsa.robots.sim.reach import check_reach

    report = check_reach(relocation, solver, step=0.05)
    assert report.all_reachable and report.share == 1.0 and report.unreachable_ranges() == []
    far = check_reach(place_canal(relocation, Placement((1.5, 0.0, 0.0))), solver, step=0.05)
    assert far.share < 0.5
    (start, end, worst), *_ = far.unreachable_ranges()
    assert start == 0.0 and worst > 0.3
    assert "out of reach: s = 0.000" in far.describe()


def test_find_placement_brings_a_canal_from_another_arm_into_reach(relocation, solver):
    from canalsa.robots.sim.place import find_placement
    from canalsa.robots.sim.reach import check_reach

    elsewhere = place_canal(relocation, ELSEWHERE)
    assert not check_reach(elsewhere, solver, step=0.05).all_reachable
    placement, report = find_placement(elsewhere, solver)
    assert report.all_reachable
    assert check_reach(place_canal(elsewhere, placement), solver, step=0.05).all_reachable


# --- the command line --------------------------------------------------------------------------


def test_run_refuses_an_unreachable_canal_before_the_arm_moves(relocation, tmp_path, capsys):
    from canalsa.cli import main

    far = place_canal(relocation, ELSEWHERE).save(tmp_path / "far.npz")
    out = tmp_path / "out"
    status = main(["run", str(far), "--headless", "--input", "autopilot", "--output", str(out)])
    assert status == 1
    err = capsys.readouterr().err
    assert "out of the arm's reach" in err and "canalsa place" in err
    assert not list(out.rglob("session.jsonl"))


def test_place_then_run_tracks_within_a_centimetre(relocation, tmp_path, capsys):
    from canalsa.cli import main

    far = place_canal(relocation, ELSEWHERE).save(tmp_path / "far.npz")
    placed = tmp_path / "placed.npz"
    assert main(["place", str(far), "--robot", "sim", "-o", str(placed)]) == 0
    assert "placement:" in capsys.readouterr().out
    assert main(["place", str(far), "-o", str(placed)]) == 1  # no overwrite without --force
    assert main(["info", str(placed), "--robot", "sim"]) == 0
    assert "100.0 % of" in capsys.readouterr().out
    out = tmp_path / "out"
    assert main(["run", str(placed), "--headless", "--input", "autopilot", "--output", str(out)]) == 0
    (summary_path,) = out.rglob("summary.json")
    summary = json.loads(summary_path.read_text())
    assert summary["max_tracking_error_m"] < 0.01


def test_build_places_the_canal_it_writes(tmp_path):
    from canalsa.core.canal import Canal
    from canalsa.cli import main
    from canalsa.tasks import bundled_demonstration_paths

    paths = [str(p) for p in bundled_demonstration_paths("painting")]
    output = tmp_path / "placed.npz"
    assert main(["build", *paths, "-o", str(output), "--place", "0.1 0 0 90deg"]) == 0
    canal = Canal.load(output)
    assert canal.provenance["placement"]["yaw"] == pytest.approx(math.pi / 2)
