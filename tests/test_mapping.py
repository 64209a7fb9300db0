"""Tests of the input mappings: stick directions in the world for every case and view."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.errors import ConfigError
from canalsa.core.mapping import (
    MAPPING_CASES,
    VIEW_ALIGNED_MIN_ANGLE,
    DynamicMapping,
    DynamicMappingConfig,
    FixedAxesMapping,
    GeoSACSAxesMapping,
    MappedAxes,
    ViewAlignedMapping,
    ViewFrame,
    carry_mapping,
    mapping_from_name,
)

X = np.array([1.0, 0.0, 0.0])
Y = np.array([0.0, 1.0, 0.0])
Z = np.array([0.0, 0.0, 1.0])

VIEWS = {
    "front": ViewFrame.front(),
    "left": ViewFrame.left(),
    "right": ViewFrame.right_side(),
    "rear": ViewFrame.rear(),
}


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def disk_with_tangent(tangent, x_axis) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tangent, x axis (made orthogonal to it) and y = tangent x x."""
    t = unit(tangent)
    x = unit(np.asarray(x_axis, dtype=float) - np.dot(x_axis, t) * t)
    return t, x, np.cross(t, x)


def tilted_tangent(theta: float, towards) -> np.ndarray:
    """Unit tangent at angle ``theta`` from world z, leaning towards horizontal ``towards``."""
    return math.cos(theta) * Z + math.sin(theta) * unit(towards)


# ------------------------------------------------------------------------- view frames
@pytest.mark.parametrize(
    ("name", "origin", "forward", "right"),
    [
        ("front", (2, 0, 0), (-1, 0, 0), (0, 1, 0)),
        ("left", (0, 2, 0), (0, -1, 0), (-1, 0, 0)),
        ("right", (0, -2, 0), (0, 1, 0), (1, 0, 0)),
        ("rear", (-2, 0, 0), (1, 0, 0), (0, -1, 0)),
    ],
)
def test_named_views_face_the_robot_with_right_equal_forward_cross_up(name, origin, forward, right):
    view = ViewFrame.from_name(name, distance=2.0)
    np.testing.assert_allclose(view.origin, origin)
    np.testing.assert_allclose(view.forward, forward)
    np.testing.assert_allclose(view.right, right)
    np.testing.assert_allclose(np.cross(view.forward, view.up), view.right)
    np.testing.assert_allclose(view.up, Z)
    preset = {
        "front": ViewFrame.front, "left": ViewFrame.left, "right": ViewFrame.right_side, "rear": ViewFrame.rear
    }[name]
    np.testing.assert_allclose(preset(2.0).right, view.right)
    np.testing.assert_allclose(preset(2.0).origin, view.origin)


def test_view_frame_normalises_and_freezes_its_vectors():
    view = ViewFrame(origin=[0.5, -0.2, 0.0], right=[0.0, 3.0, 0.0], forward=[-2.0, 0.0, 0.0])
    np.testing.assert_allclose(view.right, Y)
    np.testing.assert_allclose(view.forward, -X)
    assert ViewFrame.from_name(" Front ").origin[0] == 1.0
    with pytest.raises(ValueError):
        view.right[0] = 1.0
    diagonal = ViewFrame.from_forward((1, 1, 0), (-1, -1, 0))
    np.testing.assert_allclose(diagonal.right, unit((-1, 1, 0)))


@pytest.mark.parametrize(
    ("right", "forward", "message"),
    [
        ((0, 1, 0.1), (-1, 0, 0), "not horizontal"),
        ((0, 1, 0), (-1, 0, 0.5), "not horizontal"),
        ((0, 0, 0), (-1, 0, 0), "zero vector"),
        ((1, 1, 0), (-1, 0, 0), "not orthogonal"),
        ((0, -1, 0), (-1, 0, 0), "user's left"),
        ((0, np.nan, 0), (-1, 0, 0), "not finite"),
        ((0, 1), (-1, 0, 0), "shape"),
    ],
)
def test_view_frame_rejects_bad_directions(right, forward, message):
    with pytest.raises(ConfigError, match=message):
        ViewFrame(origin=(1, 0, 0), right=right, forward=forward)


@pytest.mark.parametrize(
    ("name", "distance"), [("above", 1.0), ("front", 0.0), ("front", -1.0), ("front", math.inf), (3, 1.0)]
)
def test_named_views_reject_unknown_names_and_bad_distances(name, distance):
    with pytest.raises(ConfigError):
        ViewFrame.from_name(name, distance)


# ------------------------------------------------------- dynamic mapping: table of cases
TILT_50 = tilted_tangent(math.radians(50), X)  # disk leaning away from the front user
TILT_70 = tilted_tangent(math.radians(70), X)

# (view, centre, tangent, x_s, y_s, expected case, world direction of stick right, of stick forward)
DYNAMIC_TABLE = [
    # Front user (at +x, facing -x, right = +y).
    ("front", (0.5, 0, 0.3), Z, X, Y, "horizontal", Y, -X),
    # Axes turned 30 deg: stick right takes y_s (closer to +y), stick forward -x_s (closer to -x).
    ("front", (0.5, 0, 0.3), Z, unit((3**0.5, 1, 0)), unit((-1, 3**0.5, 0)), "horizontal",
     unit((-1, 3**0.5, 0)), unit((-(3**0.5), -1, 0))),
    ("front", (0.5, 0, 0.3), X, Y, Z, "vertical-facing", Y, Z),
    ("front", (0.5, 0, 0.3), -X, Z, -Y, "vertical-facing", Y, Z),
    ("front", (0.5, -0.4, 0.3), Y, X, Z, "vertical-sideways", -X, Z),  # user's left: right = forward
    ("front", (0.5, 0.4, 0.3), Y, X, -Z, "vertical-sideways", X, Z),  # user's right: right = back
    # Left user (at +y, facing -y, right = -x).
    ("left", (0.3, 0.5, 0.3), Z, X, Y, "horizontal", -X, -Y),
    ("left", (0.0, 0.5, 0.3), Y, X, Z, "vertical-facing", -X, Z),
    ("left", (0.4, 0.5, 0.3), X, Y, Z, "vertical-sideways", -Y, Z),
    ("left", (-0.4, 0.5, 0.3), X, Y, Z, "vertical-sideways", Y, Z),
    # Rear user (at -x, facing +x, right = -y).
    ("rear", (0.3, 0, 0.3), Z, X, Y, "horizontal", -Y, X),
    ("rear", (-0.5, 0, 0.3), X, Y, Z, "vertical-facing", -Y, Z),
    ("rear", (-0.5, 0.4, 0.3), Y, X, Z, "vertical-sideways", X, Z),
    ("rear", (-0.5, -0.4, 0.3), Y, X, Z, "vertical-sideways", -X, Z),
    # Right user (at -y, facing +y, right = +x).
    ("right", (0.3, -0.5, 0.3), Z, X, Y, "horizontal", X, Y),
    ("right", (0.0, -0.5, 0.3), Y, Z, X, "vertical-facing", X, Z),
    # Tilted disks: 50 deg from z is still near-horizontal, 70 deg is near-vertical.
    ("front", (0.5, 0, 0.3), TILT_50, Y, np.cross(TILT_50, Y), "horizontal", Y, np.cross(TILT_50, Y)),
    ("front", (0.5, 0, 0.3), TILT_70, Y, np.cross(TILT_70, Y), "vertical-facing", Y, np.cross(TILT_70, Y)),
]


@pytest.mark.parametrize(
    ("view", "center", "tangent", "x_axis", "y_axis", "case", "right", "forward"), DYNAMIC_TABLE
)
def test_dynamic_mapping_moves_the_stick_where_the_user_expects(
    view, center, tangent, x_axis, y_axis, case, right, forward
):
    mapped = DynamicMapping().map(np.array(center, float), tangent, x_axis, y_axis, VIEWS[view])
    assert mapped.case == case
    np.testing.assert_allclose(mapped.right_direction, right, atol=1e-12)
    np.testing.assert_allclose(mapped.forward_direction, forward, atol=1e-12)
    np.testing.assert_allclose(mapped.displacement(1.0, 0.0), right, atol=1e-12)
    np.testing.assert_allclose(mapped.displacement(0.0, -0.5), -0.5 * np.asarray(forward), atol=1e-12)


def test_disk_with_horizontal_tangent_is_near_vertical_not_near_horizontal():
    """The paper's pseudo-code calls pi/3 < theta < 2pi/3 near-horizontal; its text means near-vertical."""
    mapped = DynamicMapping().map((0.5, 0, 0.3), X, Y, Z, VIEWS["front"])
    assert mapped.case.startswith("vertical")
    assert DynamicMapping().map((0.5, 0, 0.3), -Z, X, -Y, VIEWS["front"]).case == "horizontal"


def test_tilted_disk_never_gives_both_stick_axes_the_same_correction_axis():
    # x_s horizontal at 47 deg, y_s tilted 55 deg from horizontal: per-stick-axis argmax picks x_s twice.
    alpha, beta = math.radians(47), math.radians(55)
    x_s = np.array([math.cos(alpha), math.sin(alpha), 0.0])
    tangent = math.cos(beta) * Z + math.sin(beta) * np.cross(Z, x_s)
    y_s = np.cross(tangent, x_s)
    view = VIEWS["front"]
    projected = [np.array([a[0], a[1], 0.0]) for a in (x_s, y_s)]
    naive_x = int(np.argmax([abs(view.right @ p) for p in projected]))
    naive_y = int(np.argmax([abs(view.forward @ p) for p in projected]))
    assert naive_x == naive_y == 0  # the pseudo-code's collision
    mapped = DynamicMapping().map((0.5, 0, 0.3), tangent, x_s, y_s, view)
    assert mapped.case == "horizontal"
    np.testing.assert_allclose(mapped.a_x, x_s)
    np.testing.assert_allclose(mapped.a_y, y_s)
    assert mapped.right_direction @ view.right > 0 and mapped.forward_direction @ view.forward > 0


def test_reference_point_decides_the_side_of_a_sideways_disk():
    view = ViewFrame(origin=(1.0, 0.5, 0.0), right=Y, forward=-X)
    disk = ((0.5, 0.3, 0.3), Y, X, Z)  # right of the base, left of the user
    from_base = DynamicMapping(DynamicMappingConfig(reference="base")).map(*disk, view)
    from_user = DynamicMapping(DynamicMappingConfig(reference="user")).map(*disk, view)
    assert from_base.case == from_user.case == "vertical-sideways"
    np.testing.assert_allclose(from_base.right_direction, X)  # on the right: back towards the user
    np.testing.assert_allclose(from_user.right_direction, -X)  # on the left: forward


# -------------------------------------------------------------------------- hysteresis
def sweep(mapping: DynamicMapping, angles_deg, disk_at):
    """Cases along a sweep, and the angles at which the case changed."""
    cases, switches = [], []
    for angle in angles_deg:
        case = mapping.map(*disk_at(math.radians(angle))).case
        if cases and case != cases[-1]:
            switches.append((round(angle, 6), case))
        cases.append(case)
    return cases, switches


def tilting_disk(theta):
    tangent = tilted_tangent(theta, X)
    return (0.5, 0.0, 0.3), tangent, Y, np.cross(tangent, Y), VIEWS["front"]


def back_and_forth(low, high, step=0.5, times=2):
    """``low, ..., high, ..., low`` repeated; grids avoid landing exactly on a threshold."""
    up = np.arange(low, high + step / 2, step)
    return np.concatenate([np.concatenate([up, up[::-1]]) for _ in range(times)])


def test_tilt_sweep_switches_once_per_crossing_beyond_the_margin():
    cases, switches = sweep(DynamicMapping(), back_and_forth(40.25, 79.75), tilting_disk)
    assert cases[0] == "horizontal"
    assert switches == [
        (65.25, "vertical-facing"), (54.75, "horizontal"), (65.25, "vertical-facing"), (54.75, "horizontal")
    ]
    no_margin = DynamicMapping(DynamicMappingConfig(angle_hysteresis=0.0))
    _, switches = sweep(no_margin, back_and_forth(40.25, 79.75), tilting_disk)
    assert [angle for angle, _ in switches] == [60.25, 59.75, 60.25, 59.75]


def test_small_oscillation_inside_the_band_keeps_the_first_case_until_reset():
    mapping = DynamicMapping()
    cases, _ = sweep(mapping, back_and_forth(56.25, 63.75, times=3), tilting_disk)
    assert set(cases) == {"horizontal"}
    assert mapping.map(*tilting_disk(math.radians(63))).case == "horizontal"
    mapping.reset()
    assert mapping.map(*tilting_disk(math.radians(63))).case == "vertical-facing"


def turning_vertical_disk(yaw):
    """A vertical disk in front of the robot whose plane turns from facing the user to sideways."""
    tangent = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    return (0.5, -0.3, 0.3), tangent, np.array([-math.sin(yaw), math.cos(yaw), 0.0]), Z, VIEWS["front"]


def test_facing_sweep_switches_once_per_crossing_beyond_the_margin():
    cases, switches = sweep(DynamicMapping(), back_and_forth(40.25, 79.75), turning_vertical_disk)
    assert cases[0] == "vertical-facing"
    assert switches == [
        (65.25, "vertical-sideways"), (54.75, "vertical-facing"),
        (65.25, "vertical-sideways"), (54.75, "vertical-facing"),
    ]


def test_side_of_a_sideways_disk_switches_only_past_the_side_margin():
    mapping = DynamicMapping(DynamicMappingConfig(side_hysteresis=0.02))
    positions = back_and_forth(-0.0475, 0.0475, step=0.005)  # metres along the user's right
    sides = []
    for y in positions:
        mapped = mapping.map((0.5, y, 0.3), Y, X, Z, VIEWS["front"])
        assert mapped.case == "vertical-sideways"
        sides.append("left" if mapped.right_direction @ VIEWS["front"].forward > 0 else "right")
    changes = [(round(positions[i], 6), sides[i]) for i in range(1, len(sides)) if sides[i] != sides[i - 1]]
    assert sides[0] == "left"
    assert changes == [(0.0225, "right"), (-0.0225, "left")] * 2


def turning_flat_disk(alpha):
    return (0.5, 0.0, 0.3), Z, np.array([math.cos(alpha), math.sin(alpha), 0.0]), np.array(
        [-math.sin(alpha), math.cos(alpha), 0.0]
    ), VIEWS["front"]


def test_pairing_of_a_turning_flat_disk_switches_past_45_degrees_plus_margin():
    mapping = DynamicMapping()
    pairings = []
    for alpha in back_and_forth(30.25, 59.75, times=1):
        mapped = mapping.map(*turning_flat_disk(math.radians(alpha)))
        x_s = turning_flat_disk(math.radians(alpha))[2]
        pairings.append((round(alpha, 6), bool(abs(mapped.a_x @ x_s) > 0.5)))
    changes = [pairings[i][0] for i in range(1, len(pairings)) if pairings[i][1] != pairings[i - 1][1]]
    assert pairings[0][1] is False  # at 30 deg stick right takes y_s
    assert changes == [50.25, 39.75]


# ------------------------------------------------------------------ fixed and view-aligned
def test_fixed_mapping_follows_the_disk_axes_whatever_the_view():
    for view in [*VIEWS.values(), None]:
        mapped = FixedAxesMapping().map((0.5, 0, 0.3), X, Y, Z, view)
        assert mapped.case == "fixed" and mapped.d_x == mapped.d_y == 1.0
        np.testing.assert_allclose(mapped.right_direction, Y)
        np.testing.assert_allclose(mapped.forward_direction, Z)


@pytest.mark.parametrize(
    ("tangent", "x_axis", "right", "forward"),
    [
        (Z, X, -Y, -X),  # flat disk, x_s = +x, y_s = z x x = +y
        (X, Y, -Z, -Y),  # standing disk facing x, x_s = +y, y_s = +z
        (-Y, Z, X, -Z),  # standing disk facing -y, x_s = +z, y_s = (-y) x z = -x
        (unit((1, 0, 1)), Y, unit((1, 0, -1)), -Y),  # tilted disk
    ],
)
def test_geosacs_axes_map_right_to_minus_y_and_forward_to_minus_x_on_hand_made_disks(tangent, x_axis, right, forward):
    t, x, y = disk_with_tangent(tangent, x_axis)
    for view in [*VIEWS.values(), None]:
        mapped = GeoSACSAxesMapping().map((0.4, 0.1, 0.2), t, x, y, view)
        assert mapped.case == "fixed" and mapped.d_x == mapped.d_y == -1.0
        np.testing.assert_allclose(mapped.right_direction, -y, atol=1e-12)
        np.testing.assert_allclose(mapped.forward_direction, -x, atol=1e-12)
        np.testing.assert_allclose(mapped.right_direction, right, atol=1e-12)
        np.testing.assert_allclose(mapped.forward_direction, forward, atol=1e-12)
        np.testing.assert_allclose(mapped.displacement(0.5, -1.0), -0.5 * y + x, atol=1e-12)
    # differs from the naive fixed assignment on the same disk
    naive = FixedAxesMapping().map((0.4, 0.1, 0.2), t, x, y)
    assert naive.right_direction @ mapped.right_direction == pytest.approx(0.0, abs=1e-12)


def test_geosacs_axes_reject_a_broken_disk_and_are_built_by_name():
    assert isinstance(mapping_from_name("geosacs-axes"), GeoSACSAxesMapping)
    assert isinstance(mapping_from_name("GeoSACS_Axes"), GeoSACSAxesMapping)
    with pytest.raises(ConfigError, match="GeoSACSAxesMapping"):
        GeoSACSAxesMapping().map((0, 0, 0), Z, X, X)
    with pytest.raises(ConfigError, match="takes none"):
        mapping_from_name("geosacs-axes", hysteresis=0.1)


@pytest.mark.parametrize(
    ("view", "tangent", "right", "forward"),
    [
        ("front", Z, Y, -X),
        ("front", X, Y, Z),
        ("left", Z, -X, -Y),
        ("rear", -X, -Y, Z),
        # Disk leaning away from the user at 45 deg: forward is half forward, half up, in its plane.
        ("front", unit((1, 0, 1)), Y, unit((-1, 0, 1))),
    ],
)
def test_view_aligned_mapping_drives_the_users_right_and_forward_or_up(view, tangent, right, forward):
    t, x, y = disk_with_tangent(tangent, np.cross(tangent, X) if abs(tangent @ X) < 0.9 else Y)
    mapped = ViewAlignedMapping().map((0.5, 0, 0.3), t, x, y, VIEWS[view])
    assert mapped.case == "view-aligned" and mapped.d_x == mapped.d_y == 1.0
    np.testing.assert_allclose(mapped.right_direction, right, atol=1e-12)
    np.testing.assert_allclose(mapped.forward_direction, forward, atol=1e-12)


def test_view_aligned_mapping_has_no_dead_direction_on_degenerate_disks():
    view = VIEWS["front"]
    right, forward, up = view.right, view.forward, view.up
    # Sideways disk: view right is the disk normal, its projection vanishes.
    # Leaning disk whose normal lies in the span of right and the intended forward: both
    # projections fall on one line.
    lean = 0.8165 * right + 0.2887 * forward + 0.5 * up
    # Nearly sideways disks: projections of length ~1e-8 (no reliable direction) and ~1e-5.
    for tangent in (right, unit(lean), unit(right + 1e-8 * up), unit(right + 1e-5 * forward)):
        t, x, y = disk_with_tangent(tangent, up if abs(tangent @ up) < 0.9 else forward)
        mapped = ViewAlignedMapping().map((0.5, 0, 0.3), t, x, y, view)
        a_x, a_y = mapped.a_x, mapped.a_y
        assert np.all(np.isfinite(a_x)) and np.all(np.isfinite(a_y))
        assert abs(a_x @ t) < 1e-10 and abs(a_y @ t) < 1e-10
        assert abs(np.cross(a_x, a_y) @ t) > 0.999
        assert a_x @ (right - (right @ t) * t) >= -1e-12


def test_view_aligned_directions_change_smoothly_with_the_disk_tilt():
    """Disks leaning away from the user or sideways: no flip of forward (see the next test)."""
    mapping, view = ViewAlignedMapping(), VIEWS["front"]
    for towards in (X, unit((1.0, 0.5, 0.0)), Y, -Y):
        previous = None
        for theta in np.radians(np.arange(0.0, 75.01, 1.0)):
            t, x, y = disk_with_tangent(tilted_tangent(theta, towards), Y)
            mapped = mapping.map((0.5, 0, 0.3), t, x, y, view)
            if previous is not None:  # one degree of tilt turns the directions by at most ~3 degrees
                assert np.linalg.norm(mapped.forward_direction - previous[1]) < math.radians(3.0)
                assert np.linalg.norm(mapped.right_direction - previous[0]) < math.radians(3.0)
            previous = mapped.right_direction, mapped.forward_direction


def test_view_aligned_forward_flips_from_away_down_to_up_on_a_disk_leaning_towards_the_user():
    """Forward on flat disks and up on vertical ones cannot both hold continuously there."""
    view = VIEWS["front"]
    directions = {}
    for theta_deg in (44.0, 46.0):
        t, x, y = disk_with_tangent(tilted_tangent(math.radians(theta_deg), -X), Y)
        mapped = ViewAlignedMapping().map((0.5, 0, 0.3), t, x, y, view)
        np.testing.assert_allclose(mapped.right_direction, Y, atol=1e-12)
        directions[theta_deg] = mapped.forward_direction
    assert directions[44.0] @ view.forward > 0.7 and directions[44.0][2] < -0.6  # away and down
    assert directions[46.0] @ view.forward < -0.6 and directions[46.0][2] > 0.7  # back and up


# ---------------------------------------------------------------------------- latching
@pytest.mark.parametrize("name", ["dynamic", "view-aligned", "fixed"])
@pytest.mark.parametrize("row", DYNAMIC_TABLE)
def test_carry_mapping_keeps_the_world_directions_on_the_same_disk(name, row):
    view, center, tangent, x_axis, y_axis = row[:5]
    latched = mapping_from_name(name).map(center, tangent, x_axis, y_axis, VIEWS[view])
    carried = carry_mapping(latched, x_axis, y_axis, tangent)
    assert carried.case == latched.case
    np.testing.assert_allclose(carried.right_direction, latched.right_direction, atol=1e-12)
    np.testing.assert_allclose(carried.forward_direction, latched.forward_direction, atol=1e-12)


def test_carry_mapping_keeps_a_horizontal_mapping_across_the_vertical_threshold():
    """A disk leaning towards the user: "forward" is away-and-down while horizontal, up once vertical."""
    view = VIEWS["front"]

    def disk(theta_deg):
        tangent = tilted_tangent(math.radians(theta_deg), -X)
        return (0.5, 0.0, 0.3), tangent, Y, np.cross(tangent, Y)

    latched = DynamicMapping().map(*disk(55), view)
    assert latched.case == "horizontal"
    assert latched.forward_direction @ view.forward > 0.5 and latched.forward_direction[2] < 0.0
    fresh = DynamicMapping().map(*disk(75), view)
    carried = carry_mapping(latched, *disk(75)[2:], disk(75)[1])
    assert carried.case == "horizontal" and fresh.case == "vertical-facing"
    np.testing.assert_allclose(carried.right_direction, Y, atol=1e-12)
    assert fresh.forward_direction[2] > 0.9  # a fresh mapping flips forward to "up" (towards the user)
    np.testing.assert_allclose(carried.forward_direction, -fresh.forward_direction, atol=1e-12)
    assert carried.forward_direction @ view.forward > 0.2  # the latched one keeps going away


def test_carry_mapping_gives_distinct_axes_even_from_a_mapping_with_one_direction_twice():
    twice = MappedAxes(Y, 1.0, Y, 1.0, "fixed")
    carried = carry_mapping(twice, X, Y, Z)
    assert abs(carried.a_x @ carried.a_y) < 1e-12
    twice = MappedAxes(Z, 1.0, Z, -1.0, "view-aligned")
    carried = carry_mapping(twice, X, Y, Z)  # both directions along the new tangent
    assert abs(carried.a_x @ carried.a_y) < 1e-12 and abs(carried.a_x @ Z) < 1e-12


# ------------------------------------------------------------------------ values, errors
def test_displacement_scales_the_two_directions_by_the_stick():
    mapped = MappedAxes(X, -1.0, Z, 1.0, "horizontal")
    np.testing.assert_allclose(mapped.displacement(0.5, -0.25), (-0.5, 0.0, -0.25))
    jx, jy = np.array([1.0, 0.0, -1.0, 0.3]), np.array([0.0, 1.0, 0.0, -0.7])
    expected = np.array([mapped.displacement(a, b) for a, b in zip(jx, jy)])
    np.testing.assert_allclose(mapped.displacements(jx, jy), expected)
    with pytest.raises(ConfigError, match="not finite"):
        mapped.displacement(math.nan, 0.0)
    with pytest.raises(ConfigError, match="NaN"):
        mapped.displacements([0.0, math.inf], [0.0, 0.0])


def test_mappings_give_the_value_the_checked_constructor_gives():
    """The mappings build MappedAxes without checking their checked axes again: the same value."""
    view = ViewFrame.front()
    for mapping in (DynamicMapping(), FixedAxesMapping(), GeoSACSAxesMapping()):
        for tangent, x_axis in ((Z, X), (X, Y), (unit((1, 0, 1)), Y), (-Y, Z)):
            y_axis = np.cross(tangent, x_axis)
            mapped = mapping.map((0.5, 0.0, 0.3), tangent, x_axis, y_axis, view)
            checked = MappedAxes(mapped.a_x, mapped.d_x, mapped.a_y, mapped.d_y, mapped.case)
            for name in ("a_x", "a_y", "right_direction", "forward_direction"):
                np.testing.assert_array_equal(getattr(mapped, name), getattr(checked, name))
            assert (mapped.d_x, mapped.d_y, mapped.case) == (checked.d_x, checked.d_y, checked.case)
            assert not mapped.a_x.flags.writeable and not mapped.a_y.flags.writeable
            assert repr(mapped) == repr(checked)


@pytest.mark.parametrize(
    ("a_x", "d_x", "case", "message"),
    [
        ((2.0, 0.0, 0.0), 1.0, "fixed", "length"),
        ((np.nan, 0.0, 0.0), 1.0, "fixed", "not finite"),
        (X, 0.0, "fixed", r"\+1 or -1"),
        (X, 1.0, "diagonal", "unknown case"),
    ],
)
def test_mapped_axes_rejects_bad_values(a_x, d_x, case, message):
    with pytest.raises(ConfigError, match=message):
        MappedAxes(a_x, d_x, Y, 1.0, case)


@pytest.mark.parametrize("name", ["dynamic", "view-aligned", "fixed"])
@pytest.mark.parametrize(
    ("disk", "message"),
    [
        (((0.5, 0, 0.3), (0, 0, 2.0), X, Y), "tangent has length"),
        (((0.5, 0, 0.3), Z, unit((1, 0, 1)), Y), "tangent and x_axis are not orthogonal"),
        (((0.5, 0, 0.3), Z, X, X), "x_axis and y_axis are not orthogonal"),
        (((0.5, np.inf, 0.3), Z, X, Y), "center .* not finite"),
        (((0.5, 0, 0.3), Z, X, [0.0, 1.0]), "y_axis has shape"),
        (((0.5, 0, 0.3), Z, X, ("a", 1.0, 0.0)), "y_axis .*not a vector"),
    ],
)
def test_mappings_reject_bad_disks(name, disk, message):
    with pytest.raises(ConfigError, match=message):
        mapping_from_name(name).map(*disk, VIEWS["front"])


def test_dynamic_and_view_aligned_mappings_need_a_view_frame():
    for mapping in (DynamicMapping(), ViewAlignedMapping()):
        with pytest.raises(TypeError, match="not a ViewFrame"):
            mapping.map((0.5, 0, 0.3), Z, X, Y, None)


@pytest.mark.parametrize(
    "settings_",
    [
        {"vertical_band": (1.2, 1.0)},
        {"vertical_band": (0.05, 2.0)},
        {"facing_band": (0.5, 3.1)},
        {"facing_band": (0.5,)},
        {"angle_hysteresis": -0.01},
        {"angle_hysteresis": math.radians(50)},
        {"angle_hysteresis": math.nan},
        {"side_hysteresis": -0.01},
        {"reference": "camera"},
    ],
)
def test_dynamic_mapping_config_rejects_values_out_of_range(settings_):
    with pytest.raises(ConfigError):
        DynamicMappingConfig(**settings_)


def test_mapping_from_name_builds_each_mapping_with_its_settings():
    assert isinstance(mapping_from_name("fixed"), FixedAxesMapping)
    assert isinstance(mapping_from_name("View_Aligned"), ViewAlignedMapping)
    dynamic = mapping_from_name("dynamic", vertical_band=[1.0, 2.0], reference="user")
    assert isinstance(dynamic, DynamicMapping)
    assert dynamic.config == DynamicMappingConfig(vertical_band=(1.0, 2.0), reference="user")
    assert {mapping_from_name(n).name for n in ("fixed", "dynamic", "view-aligned")} == {
        "fixed", "dynamic", "view-aligned"
    }
    with pytest.raises(ConfigError, match="unknown input mapping"):
        mapping_from_name("joystick")
    with pytest.raises(ConfigError, match="unknown setting"):
        mapping_from_name("dynamic", vertical_angle=1.0)
    with pytest.raises(ConfigError, match="takes none"):
        mapping_from_name("fixed", reference="user")


# ------------------------------------------------------------------- property tests
angles = st.floats(0.0, 2.0 * math.pi, allow_nan=False)
directions = st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1)
points = st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 3)


@st.composite
def disks(draw):
    """Random disk: centre, unit tangent, unit orthogonal axes of either handedness."""
    tangent = unit(draw(directions))
    helper = Z if abs(tangent[2]) < 0.9 else X
    u = unit(np.cross(tangent, helper))
    v = np.cross(tangent, u)
    psi = draw(angles)
    x_s = math.cos(psi) * u + math.sin(psi) * v
    y_s = np.cross(tangent, x_s) * (1.0 if draw(st.booleans()) else -1.0)
    return np.array(draw(points)), tangent, x_s, y_s


@st.composite
def views(draw):
    yaw = draw(angles)
    origin = np.array([*draw(points)[:2], 0.0]) * 2.0
    return ViewFrame.from_forward(origin, (math.cos(yaw), math.sin(yaw), 0.0))


def assert_two_independent_directions_in_plane(mapped, tangent, min_sine):
    for a in (mapped.a_x, mapped.a_y):
        assert np.all(np.isfinite(a))
        assert abs(np.linalg.norm(a) - 1.0) < 1e-9
        assert abs(a @ tangent) < 1e-9
    assert np.linalg.norm(np.cross(mapped.a_x, mapped.a_y)) >= min_sine - 1e-9
    for jx, jy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        assert np.linalg.norm(mapped.displacement(jx, jy)) > 0.99


def assert_dynamic_rules(mapped, disk, view):
    center, tangent, x_s, y_s = disk
    right_dir, forward_dir = mapped.right_direction, mapped.forward_direction
    assert {abs(round(mapped.a_x @ x_s)), abs(round(mapped.a_x @ y_s))} == {0, 1}
    theta = math.acos(np.clip(tangent[2], -1.0, 1.0))
    if mapped.case == "horizontal":
        assert right_dir @ view.right >= 0.0 and forward_dir @ view.forward >= 0.0
        return theta
    assert forward_dir[2] > 0.0
    assert abs(mapped.a_y[2]) >= abs(mapped.a_x[2]) / math.tan(math.pi / 4 + math.radians(5)) - 1e-12
    if mapped.case == "vertical-facing":
        assert right_dir @ view.right >= 0.0
    else:
        assert mapped.case == "vertical-sideways"
        assert abs(right_dir @ view.forward) > 0.4
    return theta


@settings(max_examples=150, deadline=None)
@given(disks(), views())
def test_dynamic_mapping_on_a_fresh_disk_follows_the_papers_rules(disk, view):
    mapped = DynamicMapping().map(*disk, view)
    assert_two_independent_directions_in_plane(mapped, disk[1], 0.999)
    theta = assert_dynamic_rules(mapped, disk, view)
    assert (mapped.case != "horizontal") == (math.pi / 3 < theta < 2 * math.pi / 3)
    if mapped.case == "horizontal":  # the pairing with the larger total alignment won
        chosen = abs(view.right @ mapped.a_x) + abs(view.forward @ mapped.a_y)
        other = abs(view.right @ mapped.a_y) + abs(view.forward @ mapped.a_x)
        assert chosen >= other - 1e-12
    if mapped.case == "vertical-sideways":
        side = view.right @ disk[0]
        assert (mapped.right_direction @ view.forward > 0.0) == (side < 0.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(disks(), min_size=2, max_size=8), views())
def test_dynamic_mapping_with_hysteresis_never_gives_a_dead_or_duplicated_direction(sequence, view):
    mapping = DynamicMapping()
    for disk in sequence:
        mapped = mapping.map(*disk, view)
        assert_two_independent_directions_in_plane(mapped, disk[1], 0.999)
        assert_dynamic_rules(mapped, disk, view)


@settings(max_examples=150, deadline=None)
@given(disks(), views())
def test_view_aligned_mapping_gives_two_directions_that_agree_with_the_view(disk, view):
    mapped = ViewAlignedMapping().map(*disk, view)
    tangent = disk[1]
    assert mapped.case == "view-aligned" and mapped.d_x == mapped.d_y == 1.0
    assert_two_independent_directions_in_plane(mapped, tangent, math.sin(VIEW_ALIGNED_MIN_ANGLE))
    right_in_plane = view.right - (view.right @ tangent) * tangent
    assert mapped.right_direction @ right_in_plane >= -1e-12


@settings(max_examples=100, deadline=None)
@given(disks(), disks(), views(), st.sampled_from(["dynamic", "view-aligned", "fixed"]))
def test_carried_mapping_lies_on_the_new_disk_with_two_independent_directions(first, second, view, name):
    latched = mapping_from_name(name).map(*first, view)
    carried = carry_mapping(latched, second[2], second[3], second[1])
    assert carried.case == latched.case and carried.case in MAPPING_CASES
    min_sine = math.sin(VIEW_ALIGNED_MIN_ANGLE) if name == "view-aligned" else 0.999
    assert_two_independent_directions_in_plane(carried, second[1], min_sine)


def test_view_aligned_keeps_its_choice_on_disks_the_view_cannot_decide():
    """Disks facing sideways, with a little noise: stick right must not flip from disk to disk."""
    rng = np.random.default_rng(3)
    mapping, view = ViewAlignedMapping(), VIEWS["front"]
    rights = []
    for _ in range(60):
        tangent = unit(Y + rng.normal(0.0, 0.02, 3))
        t, x, y = disk_with_tangent(tangent, X)
        rights.append(mapping.map((0.45, 0.0, 0.6), t, x, y, view).right_direction)
    turns = [float(a @ b) for a, b in zip(rights[1:], rights[:-1])]
    assert min(turns) > 0.9
    mapping.reset()
    assert mapping._turn_sign is None
