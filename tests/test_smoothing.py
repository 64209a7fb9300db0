import itertools
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from canalsa.core.build import build_canal, canal_from_directrix
from canalsa.core.canal_config import CanalConfig
from canalsa.core.canal import Canal
from canalsa.errors import ConfigError
from canalsa.core.geometry import WORLD_Z, angle_between, normalize
from canalsa.core.smoothing import (
    SmoothingConfig,
    classify_end,
    crossing_pairs,
    disk_intersections,
    disks_intersect,
    reach_pairs,
    smooth_canal,
)
from canalsa.tasks import TASKS, bundled_demonstrations

from conftest import arch_points, tlgc_demonstrations

SPACING = 0.005


# ------------------------------------------------------------------------------ test curves
def polyline(corners: np.ndarray, spacing: float = SPACING) -> np.ndarray:
    """Points (N, 3) every ``spacing`` metres along a polyline through ``corners`` (K, 3)."""
    corners = np.asarray(corners, dtype=float)
    lengths = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(corners, axis=0), axis=1))]
    s = np.arange(0.0, lengths[-1], spacing)
    return np.stack([np.interp(s, lengths, corners[:, k]) for k in range(3)], axis=1)


def rounded_corner(radius: float, leg: float, spacing: float = SPACING) -> np.ndarray:
    """Along +x for ``leg``, a 90 degree turn of ``radius`` towards +y, then ``leg`` along +y,
    in a plane tilted 30 degrees about x; shape (N, 3)."""
    s = np.arange(0.0, 2 * leg + 0.5 * np.pi * radius, spacing)
    first = s < leg
    turn = (s >= leg) & (s < leg + 0.5 * np.pi * radius)
    last = s >= leg + 0.5 * np.pi * radius
    angle = (s[turn] - leg) / radius
    planar = np.zeros((len(s), 2))
    planar[first] = np.c_[s[first], 0.0 * s[first]]
    planar[turn] = np.c_[leg + radius * np.sin(angle), radius * (1.0 - np.cos(angle))]
    planar[last] = np.c_[leg + radius + 0.0 * s[last], radius + s[last] - leg - 0.5 * np.pi * radius]
    tilt = np.radians(30.0)
    return np.c_[0.3 + planar[:, 0], planar[:, 1] * np.cos(tilt), 0.4 + planar[:, 1] * np.sin(tilt)]


def rise_then_reach(radius: float = 0.1, spacing: float = SPACING) -> np.ndarray:
    """Straight up from a table for 15 cm, a quarter turn, then 25 cm straight along +x (into
    a wall): a vertical tangent at the start, a horizontal one (along world x) at the end."""
    up = np.arange(0.0, 0.15, spacing)
    angle = np.arange(0.0, 0.5 * np.pi, spacing / radius)
    along = np.arange(0.0, 0.25, spacing)
    return np.vstack(
        [
            np.c_[0.4 + 0.0 * up, 0.1 + 0.0 * up, 0.2 + up],
            np.c_[0.4 + radius * (1.0 - np.cos(angle)), 0.1 + 0.0 * angle, 0.35 + radius * np.sin(angle)],
            np.c_[0.4 + radius + along, 0.1 + 0.0 * along, 0.35 + radius + 0.0 * along],
        ]
    )


def u_turn_end(radius: float = 0.03, leg: float = 0.5, back: float = 0.06, spacing: float = SPACING) -> np.ndarray:
    """``leg`` metres along +x, a horizontal half turn of ``radius`` towards +y, then ``back``
    metres along -x; shape (N, 3). The last 20 % of the length turns back by 136 degrees."""
    s = np.arange(0.0, leg + np.pi * radius + back, spacing)
    angle = np.clip((s - leg) / radius, 0.0, np.pi)
    x = np.where(s < leg, s, leg + radius * np.sin(angle)) - np.maximum(s - leg - np.pi * radius, 0.0)
    return np.c_[0.2 + x, -0.2 + radius * (1.0 - np.cos(angle)), 0.4 + 0.0 * s]


def random_smooth_curve(seed: int, n: int, max_curvature: float) -> np.ndarray:
    """A smooth random space curve (n, 3), ``SPACING`` apart, curvature below ``max_curvature``."""
    rng = np.random.default_rng(seed)
    tangent = normalize(rng.normal(size=3))
    omega = np.cumsum(rng.normal(0.0, 1.0, (n, 3)), axis=0)
    omega = max_curvature * omega / np.abs(omega).max()
    tangents = [tangent]
    for w in omega[1:]:
        w = w - np.dot(w, tangent) * tangent
        tangent = normalize(tangent + SPACING * np.cross(w, tangent))
        tangents.append(tangent)
    return np.vstack([np.zeros(3), np.cumsum(SPACING * np.array(tangents)[:-1], axis=0)])


# ------------------------------------------------------------------------------ assertions
def end_parts(canal: Canal, config: SmoothingConfig) -> tuple[np.ndarray, np.ndarray]:
    """Masks (N,) of the outer ``end_fraction`` of the length at the start and at the end."""
    return canal.s <= config.end_fraction * canal.length, canal.s >= (1.0 - config.end_fraction) * canal.length


def assert_ends_exactly_aligned(result, config: SmoothingConfig | None = None) -> None:
    config = config or SmoothingConfig()
    canal = result.canal
    index = np.arange(canal.n_disks)
    start, end = index < result.aligned_disks[0], index >= canal.n_disks - result.aligned_disks[1]
    assert result.canal.provenance["smoothing"]["aligned_disks"] == list(result.aligned_disks)
    for mask, part in zip((start, end), end_parts(canal, config)):
        # Never beyond end_fraction, never short of the classified window.
        assert not (mask & ~part).any()
        assert np.count_nonzero(mask) >= min(config.end_window, np.count_nonzero(part))
    for mask, kind in zip((start, end), result.end_kinds):
        along_z = canal.tangents[mask] @ WORLD_Z
        x_up, y_up = np.abs(canal.x_axes[mask, 2]), np.abs(canal.y_axes[mask, 2])
        if kind == "horizontal-disk":
            assert np.all(np.abs(np.abs(along_z) - 1.0) <= 1e-12)
            assert len(np.unique(np.sign(along_z))) == 1
            assert x_up.max() <= 1e-12 and y_up.max() <= 1e-12  # both axes horizontal
        else:
            assert np.abs(along_z).max() <= 1e-12
            # One axis exactly world up (or down), the other horizontal.
            assert np.all(np.abs(np.maximum(x_up, y_up) - 1.0) <= 1e-12)
            assert np.minimum(x_up, y_up).max() <= 1e-12


def assert_aligned_parts_follow_the_rule(result, canal: Canal, config: SmoothingConfig | None = None) -> None:
    """Each aligned part is all of end_fraction, or stops right before the first disk beyond the
    classification window whose input tangent deviates more than max_end_deviation."""
    config = config or SmoothingConfig()
    aligned_tangents = result.canal.provenance["smoothing"]["aligned_tangents"]
    from_each_end = (np.arange(canal.n_disks), np.arange(canal.n_disks)[::-1])
    ends = zip(result.aligned_disks, end_parts(canal, config), aligned_tangents, from_each_end)
    for count, part, aligned, inward in ends:
        deviation = angle_between(canal.tangents[inward], np.array(aligned))
        assert (deviation[config.end_window : count] <= config.max_end_deviation).all()
        if count < np.count_nonzero(part):
            assert deviation[count] > config.max_end_deviation


def largest_step(tangents: np.ndarray) -> float:
    """Largest angle between neighbouring tangents (N, 3), radians."""
    return float(angle_between(tangents[1:], tangents[:-1]).max())


def assert_axes_valid(canal: Canal, continuity: float = 0.9) -> None:
    t, x, y = canal.tangents, canal.x_axes, canal.y_axes
    for axes in (x, y, t):
        assert np.abs(np.linalg.norm(axes, axis=1) - 1.0).max() < 1e-9
    for a, b in ((x, t), (y, t), (x, y)):
        assert np.abs(np.einsum("ij,ij->i", a, b)).max() < 1e-9
    np.testing.assert_allclose(np.cross(x, y), canal.handedness[:, None] * t, atol=1e-9)
    assert np.einsum("ij,ij->i", x[1:], x[:-1]).min() > continuity
    assert np.einsum("ij,ij->i", y[1:], y[:-1]).min() > continuity


def assert_finite(canal: Canal) -> None:
    for name in ("tangents", "x_axes", "y_axes", "radii", "centers"):
        assert np.isfinite(getattr(canal, name)).all(), name


# --------------------------------------------------------------------- the crossing counter
def brute_force_intersect(ca, na, ra, cb, nb, rb, rays: int = 1440) -> bool:
    """Whether disk b has a point in the plane of disk a within ``ra`` of ``ca``, by sampling.

    Along each of ``rays`` radial lines of disk b the signed distance to plane a is linear, so
    its zero (if inside disk b) is a sampled point of disk b lying in plane a.
    """
    e1 = normalize(np.cross(nb, [1.0, 0.0, 0.0] if abs(nb[0]) < 0.9 else [0.0, 1.0, 0.0]))
    e2 = np.cross(nb, e1)
    angles = np.linspace(0.0, 2.0 * np.pi, rays, endpoint=False)
    directions = np.cos(angles)[:, None] * e1 + np.sin(angles)[:, None] * e2
    offset = float((cb - ca) @ na)
    slope = directions @ na
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -offset / slope
    ok = np.isfinite(t) & (t >= 0.0) & (t <= rb)
    points = cb + t[ok, None] * directions[ok]
    return bool(np.any(np.linalg.norm(points - ca, axis=1) <= ra))


def exact(ca, na, ra, cb, nb, rb) -> bool:
    return bool(disks_intersect(ca[None], na[None], np.array([ra]), cb[None], nb[None], np.array([rb]))[0])


def test_parallel_disks_never_cross_unless_coplanar():
    n = np.array([0.0, 0.0, 1.0])
    c = np.array([0.1, 0.2, 0.3])
    assert not exact(c, n, 0.05, c + [0.01, 0.0, 0.001], n, 0.05)
    assert exact(c, n, 0.05, c + [0.06, 0.0, 0.0], n, 0.05)  # coplanar, overlapping
    assert not exact(c, n, 0.05, c + [0.11, 0.0, 0.0], n, 0.05)  # coplanar, apart


def test_neighbouring_disks_on_an_arc_cross_exactly_when_the_radius_exceeds_the_curvature_radius():
    # Two disks on a circle of radius R, d apart along their chord: they cross iff
    # sin(theta / 2) >= d / (2 r), with theta the angle between their normals.
    big_r = 0.2
    for r in (0.19, 0.199, 0.201, 0.21):
        theta = 0.03
        c1 = big_r * np.array([np.cos(0.0), np.sin(0.0), 0.0])
        c2 = big_r * np.array([np.cos(theta), np.sin(theta), 0.0])
        n1 = np.array([0.0, 1.0, 0.0])
        n2 = np.array([-np.sin(theta), np.cos(theta), 0.0])
        chord = np.linalg.norm(c2 - c1)
        expected = math.sin(theta / 2) >= chord / (2 * r)
        assert expected == (r >= big_r)
        assert exact(c1, n1, r, c2, n2, r) == expected


def test_disks_whose_planes_meet_inside_both_but_at_different_places_do_not_cross():
    # Both disks reach the line where their planes meet (the x axis), on disjoint chords.
    ca, na = np.array([0.0, 0.0, 0.02]), np.array([0.0, 1.0, 0.0])  # plane y = 0
    cb, nb = np.array([0.2, 0.02, 0.0]), np.array([0.0, 0.0, 1.0])  # plane z = 0
    assert not exact(ca, na, 0.05, cb, nb, 0.05)
    assert not brute_force_intersect(ca, na, 0.05, cb, nb, 0.05)
    cb[0] = 0.05  # chords [-0.046, 0.046] and [0.004, 0.096] now overlap
    assert exact(ca, na, 0.05, cb, nb, 0.05)
    assert brute_force_intersect(ca, na, 0.05, cb, nb, 0.05)


def test_crossing_test_is_symmetric_and_matches_brute_force_sampling():
    rng = np.random.default_rng(7)
    checked = {True: 0, False: 0}
    for _ in range(400):
        ca, cb = rng.normal(0.0, 0.03, (2, 3))
        na, nb = normalize(rng.normal(size=(2, 3)))
        ra, rb = rng.uniform(0.01, 0.06, 2)
        answers = {exact(ca, na, f * ra, cb, nb, f * rb) for f in (0.97, 1.0, 1.03)}
        if len(answers) > 1:
            continue  # too close to touching for sampling to decide
        expected = answers.pop()
        assert exact(cb, nb, rb, ca, na, ra) == expected
        assert brute_force_intersect(ca, na, ra, cb, nb, rb) == expected
        assert brute_force_intersect(cb, nb, rb, ca, na, ra) == expected
        checked[expected] += 1
    assert min(checked.values()) > 50  # both outcomes well represented


def test_reach_pairs_are_every_pair_closer_along_the_canal_than_their_radii():
    rng = np.random.default_rng(3)
    s = np.cumsum(rng.uniform(0.002, 0.008, 120)) - 0.002
    radii = rng.uniform(0.005, 0.04, 120)
    expected = [(i, j) for i in range(120) for j in range(i + 1, 120) if s[j] - s[i] <= radii[i] + radii[j]]
    assert [tuple(p) for p in reach_pairs(s, radii)] == expected


def test_disk_intersections_counts_every_crossing_pair_within_reach():
    canal = canal_from_directrix(rounded_corner(radius=0.01, leg=0.15), 0.04)
    pairs = crossing_pairs(canal)
    assert disk_intersections(canal) == len(pairs) > 0
    brute = []
    for i, j in reach_pairs(canal.s, canal.radii):
        disk_i = (canal.centers[i], canal.tangents[i], canal.radii[i])
        disk_j = (canal.centers[j], canal.tangents[j], canal.radii[j])
        if brute_force_intersect(*disk_i, *disk_j) or brute_force_intersect(*disk_j, *disk_i):
            brute.append((i, j))
    found = {tuple(p) for p in pairs}
    # Sampling can miss only pairs that barely touch; it never finds a crossing the test misses.
    assert set(brute) <= found
    assert len(found - set(brute)) <= 0.05 * len(found)
    # Non-adjacent pairs cross too on this tight corner (the radius is 8 spacings).
    assert (pairs[:, 1] - pairs[:, 0]).max() > 1


def test_a_gentle_canal_has_no_crossings():
    assert disk_intersections(canal_from_directrix(arch_points(), 0.03)) == 0


# -------------------------------------------------------------------------- classification
def test_end_classification_against_world_z():
    down = np.tile(normalize([0.1, 0.0, -1.0]), (10, 1))
    end = classify_end(down, np.zeros((10, 3)))
    assert end.kind == "horizontal-disk" and end.tangent == (0.0, 0.0, -1.0)
    wall = np.tile(normalize([0.6, 0.8, 0.5]), (10, 1))
    end = classify_end(wall, np.zeros((10, 3)))
    assert end.kind == "vertical-disk"
    assert end.tangent[2] == 0.0
    np.testing.assert_allclose(end.tangent, [0.6, 0.8, 0.0], atol=1e-15)
    # 45 degrees is the default threshold between the two.
    steep, shallow = normalize([1.0, 0.0, 1.01]), normalize([1.0, 0.0, 0.99])
    assert classify_end(np.tile(steep, (10, 1)), np.zeros((10, 3))).kind == "horizontal-disk"
    assert classify_end(np.tile(shallow, (10, 1)), np.zeros((10, 3))).kind == "vertical-disk"
    assert classify_end(np.tile(shallow, (10, 1)), np.zeros((10, 3)), math.radians(50)).kind == "horizontal-disk"


def test_end_that_doubles_back_is_classified_by_its_chord():
    tangents = np.vstack([np.tile([0.0, 0.0, 1.0], (5, 1)), np.tile([0.0, 0.0, -1.0], (5, 1))])
    centers = np.c_[np.linspace(0.0, 0.05, 10), np.zeros(10), np.zeros(10)]
    end = classify_end(tangents, centers)
    assert end.kind == "vertical-disk" and end.tangent == (1.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "field, value",
    [("end_fraction", 0.0), ("end_fraction", 0.6), ("transition_fraction", 0.4), ("end_window", 0),
     ("vertical_threshold", 2.0), ("max_end_deviation", 0.0), ("max_end_deviation", 1.6),
     ("max_transition_turn", 0.0), ("max_transition_turn", 1.0), ("crossing_weight", 0.0),
     ("crossing_margin", 0.0), ("max_iterations", 0)],
)
def test_bad_smoothing_config_is_rejected(field, value):
    with pytest.raises(ConfigError, match=field):
        SmoothingConfig(**{field: value})


@pytest.mark.parametrize(
    "field, value",
    [("end_fraction", 10**400), ("end_fraction", float("nan")), ("crossing_weight", math.inf),
     ("smoothness_length", "0.3"), ("end_window", 2.5), ("max_iterations", True), ("reduce_radius", 1)],
)
def test_smoothing_config_of_the_wrong_kind_is_a_config_error(field, value):
    with pytest.raises(ConfigError, match=f"{field} = .* is not"):
        SmoothingConfig(**{field: value})


# ------------------------------------------------------------------------------ smoothing
ARCH = canal_from_directrix(arch_points(), 0.03)


def test_arch_ends_are_aligned_with_the_table_and_the_interior_barely_moves():
    result = smooth_canal(ARCH)
    assert result.end_kinds == ("horizontal-disk", "horizontal-disk")
    assert_ends_exactly_aligned(result)
    assert result.canal.tangents[0] @ WORLD_Z == 1.0 and result.canal.tangents[-1] @ WORLD_Z == -1.0
    assert_axes_valid(result.canal)
    assert result.intersections_before == result.intersections_after == 0
    assert result.radius_reduced == 0
    middle = (ARCH.s > 0.35 * ARCH.length) & (ARCH.s < 0.65 * ARCH.length)
    change = np.arccos(np.clip(np.einsum("ij,ij->i", result.canal.tangents, ARCH.tangents), -1.0, 1.0))
    assert change[middle].max() < 1e-3
    np.testing.assert_array_equal(result.canal.centers, ARCH.centers)
    np.testing.assert_array_equal(result.canal.radii, ARCH.radii)


def test_straight_canal_is_unchanged_in_its_middle():
    direction = normalize([1.0, 0.4, 0.3])
    canal = canal_from_directrix(np.array([0.2, -0.3, 0.3]) + np.arange(0.0, 0.8, SPACING)[:, None] * direction, 0.03)
    result = smooth_canal(canal)
    assert result.end_kinds == ("vertical-disk", "vertical-disk")
    assert_ends_exactly_aligned(result)
    middle = (canal.s > 0.35 * canal.length) & (canal.s < 0.65 * canal.length)
    change = np.arccos(np.clip(np.einsum("ij,ij->i", result.canal.tangents, canal.tangents), -1.0, 1.0))
    assert change[middle].max() < 1e-3  # the optimiser stops within about 1e-4 rad of its optimum
    assert_axes_valid(result.canal)


@pytest.mark.parametrize("reverse", [False, True])
def test_vertical_start_and_horizontal_end_give_no_nan(reverse):
    points = rise_then_reach()
    if reverse:  # start moving horizontally (along -x, a vertical disk), end coming down
        points = points[::-1]
    canal = canal_from_directrix(points, 0.04)
    result = smooth_canal(canal)
    expected = ("horizontal-disk", "vertical-disk")
    assert result.end_kinds == (expected[::-1] if reverse else expected)
    assert_finite(result.canal)
    assert_ends_exactly_aligned(result)
    assert_axes_valid(result.canal)
    assert result.intersections_after == 0 and result.radius_reduced == 0
    # The vertical end runs exactly along world x, where world x projects to nothing on the disk.
    wall_end = 0 if reverse else -1
    np.testing.assert_allclose(np.abs(result.canal.tangents[wall_end]), [1.0, 0.0, 0.0], atol=1e-12)


def test_a_bend_sharper_than_the_canal_is_wide_is_fanned_out_without_crossings():
    canal = canal_from_directrix(rounded_corner(radius=0.01, leg=0.3), 0.04)
    result = smooth_canal(canal)
    assert result.intersections_before > 20
    assert result.intersections_after == 0 == disk_intersections(result.canal)
    assert result.radius_reduced == 0
    assert_ends_exactly_aligned(result)
    assert_axes_valid(result.canal)
    # The disks near the corner tilt in advance: the turn is spread over about a radius or more.
    assert largest_step(result.canal.tangents) < 0.15 < largest_step(canal.tangents)


def test_an_end_that_turns_back_is_aligned_only_where_it_faces_its_aligned_tangent():
    # The last 20 % turns back by 136 degrees; the last 11 cm (the straight 6 cm and the last
    # 60 degrees of the half turn) stay within 60 degrees of the aligned -x.
    canal = canal_from_directrix(u_turn_end(), 0.01)
    config = SmoothingConfig()
    result = smooth_canal(canal)
    assert result.end_kinds == ("vertical-disk", "vertical-disk")
    np.testing.assert_allclose(result.canal.tangents[-1], [-1.0, 0.0, 0.0], atol=1e-12)
    full = np.count_nonzero(end_parts(canal, config)[1])
    assert result.aligned_disks[0] == np.count_nonzero(end_parts(canal, config)[0])  # the straight start
    assert result.aligned_disks[1] == 18 < full
    assert_aligned_parts_follow_the_rule(result, canal)
    assert_ends_exactly_aligned(result)
    assert result.intersections_after == 0 and result.radius_reduced == 0
    assert_axes_valid(result.canal, continuity=0.95)
    # The transition adds at most max_transition_turn per disk to the directrix's own turn
    # in its reference; the optimiser's smoothing and separation margins add well under 0.5°.
    slack = math.radians(0.5)
    assert largest_step(result.canal.tangents) <= largest_step(canal.tangents) + config.max_transition_turn + slack
    assert result.canal.provenance["smoothing"]["transition_lengths_m"][1] > config.transition_fraction * canal.length


def test_a_transition_never_reaches_past_half_the_free_interior():
    # At 0.5 degrees per disk the 60 degree turn back at the end would need a band of 180
    # spacings, far more than the canal has; the straight start needs no turn at all.
    canal = canal_from_directrix(u_turn_end(), 0.01)
    config = SmoothingConfig(max_transition_turn=math.radians(0.5))
    result = smooth_canal(canal, config)
    bands = result.canal.provenance["smoothing"]["transition_lengths_m"]
    first_free, last_free = result.aligned_disks[0], canal.n_disks - result.aligned_disks[1] - 1
    gap = canal.s[last_free + 1] - canal.s[first_free - 1]
    assert bands[0] == pytest.approx(config.transition_fraction * canal.length)
    assert bands[1] == pytest.approx(0.5 * gap)
    assert_ends_exactly_aligned(result, config)
    assert result.intersections_after == 0 and result.radius_reduced == 0
    assert_axes_valid(result.canal, continuity=0.95)


def test_radius_is_lowered_only_as_a_last_resort_and_is_reported():
    # Straight down onto the table, then a 1.5 cm slide along it within the last 10 disks (the
    # classification window, always aligned): the sliding disks, held horizontal, are coplanar,
    # which no choice of the free tangents can fix.
    canal = canal_from_directrix(polyline([[0.2, -0.3, 0.6], [0.2, -0.3, 0.3], [0.215, -0.3, 0.3]]), 0.03)
    kept = smooth_canal(canal, SmoothingConfig(reduce_radius=False))
    assert kept.intersections_after > 0 and kept.radius_reduced == 0
    np.testing.assert_array_equal(kept.canal.radii, canal.radii)
    lowered = smooth_canal(canal)
    assert lowered.intersections_after == 0 == disk_intersections(lowered.canal)
    assert lowered.radius_reduced == np.count_nonzero(lowered.canal.radii < canal.radii) > 0
    assert (lowered.canal.radii <= canal.radii).all() and (lowered.canal.radii > 0).all()
    slope = np.abs(np.diff(lowered.canal.radii)) / np.diff(canal.s)
    assert slope.max() <= 0.5 + 1e-9
    assert lowered.canal.provenance["smoothing"]["radius_reduced_disks"] == lowered.radius_reduced
    assert_ends_exactly_aligned(lowered)


def test_provenance_records_the_counts_and_survives_a_file(tmp_path):
    canal = canal_from_directrix(rounded_corner(radius=0.01, leg=0.3), 0.04)
    result = smooth_canal(canal)
    provenance = result.canal.provenance
    assert provenance["disk_intersections"] == [result.intersections_before, 0]
    assert provenance["smoothing"]["end_kinds"] == list(result.end_kinds)
    assert provenance["smoothing"]["config"]["end_fraction"] == 0.2
    loaded = Canal.load(result.canal.save(tmp_path / "smoothed.npz"))
    assert loaded.provenance["disk_intersections"] == [result.intersections_before, 0]
    np.testing.assert_array_equal(loaded.tangents, result.canal.tangents)
    assert "disk_intersections" not in canal.provenance  # the input is left alone


def test_end_fraction_is_configurable():
    config = SmoothingConfig(end_fraction=0.1, transition_fraction=0.05)
    result = smooth_canal(ARCH, config)
    assert_ends_exactly_aligned(result, config)
    # Disks just inward of the shorter aligned ends keep a tilted tangent.
    inside = (ARCH.s > 0.16 * ARCH.length) & (ARCH.s < 0.2 * ARCH.length)
    assert np.abs(result.canal.tangents[inside, 2]).max() < 0.999


def _pressed_corner_problem(seed: int = 1):
    """A tangent problem on a tight corner, and unknowns (drawn with ``seed``) at which many
    separations are active."""
    from canalsa.core.smoothing import tangent_problem
    from canalsa.core.smoothing.ends import reference_tangents

    points = rounded_corner(radius=0.01, leg=0.08)
    canal = canal_from_directrix(points, np.linspace(0.03, 0.05, len(points)))
    config = SmoothingConfig()
    window = config.end_window
    ends = tuple(classify_end(canal.tangents[k], canal.centers[k]) for k in (slice(window), slice(-window, None)))
    reference, fixed, _, _ = reference_tangents(canal.tangents, canal.s, canal.spacing, ends, config)
    rng = np.random.default_rng(seed)
    start = normalize(reference + 0.2 * rng.normal(size=reference.shape))
    start[fixed] = reference[fixed]
    problem = tangent_problem.make_problem(canal, canal.radii, reference, start, fixed, config, 30.0, np.empty((0, 2), int))
    return problem, 0.2 * rng.normal(size=2 * len(problem.free))


def test_optimiser_normal_equations_match_finite_differences():
    from canalsa.core.smoothing import tangent_problem

    problem, x = _pressed_corner_problem(seed=0)
    _, derivative, residuals, separation = tangent_problem.evaluate(problem, x)
    assert np.count_nonzero(residuals[-len(problem.pairs):]) > 10  # separation terms are active
    band, gradient = tangent_problem.normal_equations(problem, derivative, residuals, separation)
    numeric = np.empty((len(residuals), len(x)))
    for k in range(len(x)):
        step = np.zeros_like(x)
        step[k] = 1e-7
        moved = tangent_problem.evaluate(problem, x + step)[2]
        numeric[:, k] = (moved - residuals) / 1e-7
    normal = np.zeros((len(x), len(x)))
    width = band.shape[1] - 1
    for r, c in itertools.product(range(len(x)), repeat=2):  # row band storage: band[r, W - r + c]
        if 0 <= r - c <= width:
            normal[r, c] = normal[c, r] = band[r, width - r + c]
    expected = numeric.T @ numeric
    assert np.abs(normal - expected).max() < 1e-5 * np.abs(expected).max()
    assert np.abs(gradient - numeric.T @ residuals).max() < 1e-5 * np.abs(gradient).max()


def test_numpy_residuals_and_normal_equations_equal_the_numba_kernels_to_the_last_bit():
    from canalsa.core.smoothing import tangent_problem

    problem, x = _pressed_corner_problem()
    arrays = tangent_problem.evaluate(problem, x, compiled=False)
    kernels = tangent_problem.evaluate(problem, x, compiled=True)
    assert np.count_nonzero(arrays[3][0] > 0.0) > 10  # active separations
    for mine, theirs in zip((*arrays[:3], *arrays[3]), (*kernels[:3], *kernels[3])):
        assert mine.tobytes() == theirs.tobytes()
    normal = tangent_problem.normal_equations(problem, arrays[1], arrays[2], arrays[3], compiled=False)
    kernel_normal = tangent_problem.normal_equations(problem, arrays[1], arrays[2], arrays[3], compiled=True)
    assert normal[0].shape == kernel_normal[0].shape and normal[0].shape[1] > 3
    assert normal[0].tobytes() == kernel_normal[0].tobytes() and normal[1].tobytes() == kernel_normal[1].tobytes()


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 60), width=st.integers(0, 12), reach=st.integers(0, 4))
def test_python_banded_cholesky_equals_the_numba_kernel_to_the_last_bit(seed, n, width, reach):
    """Random profiles: a band of ``width`` with a few rows reaching ``reach`` times further."""
    from canalsa.core.smoothing.banded_cholesky import solve_banded_cholesky

    rng = np.random.default_rng(seed)
    full = width * (1 + reach)
    lower = np.tril(np.triu(rng.normal(size=(n, n)), -width))
    for row in rng.choice(n, size=min(n, 3), replace=False):
        lower[row, max(0, row - full) : row + 1] = rng.normal(size=row + 1 - max(0, row - full))
    matrix = lower @ lower.T + (n if rng.random() < 0.9 else -n) * np.eye(n)  # sometimes not positive definite
    band = np.array([[matrix[i, k] if k >= 0 else 0.0 for k in range(i - 2 * full, i + 1)] for i in range(n)])
    rhs = rng.normal(size=n)
    x, solved = solve_banded_cholesky(band, rhs)
    kernel_x, kernel_solved = solve_banded_cholesky(band, rhs, compiled=True)
    assert solved == kernel_solved and x.tobytes() == kernel_x.tobytes()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), parallel=st.booleans())
def test_numpy_crossing_test_equals_the_numba_kernel(seed, parallel):
    from canalsa.core.smoothing import crossing_kernel, crossings

    rng = np.random.default_rng(seed)
    n = 300
    centers = rng.normal(scale=0.04, size=(n, 3))
    normals = normalize(rng.normal(size=(n, 3)))
    if parallel:  # every other disk parallel to the previous one, some of them coplanar
        normals[1::2] = normals[::2]
        centers[1::4] = centers[::4] + 0.01 * np.cross(normals[::4], [0.0, 0.0, 1.0])
    radii = rng.uniform(0.005, 0.05, n)
    pairs = np.column_stack([np.arange(n - 1), np.arange(1, n)])
    pairs = np.vstack([pairs, rng.integers(0, n, size=(2000, 2))])
    from canalsa.core import compiled

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(compiled, "numba_imported", lambda: False)  # the numpy test, even with numba loaded
        verdicts = crossings._pairs_intersect(pairs, centers, normals, radii)
    assert 0 < verdicts.sum() < len(pairs)
    np.testing.assert_array_equal(verdicts, crossing_kernel.pairs_intersect_kernel(pairs, centers, normals, radii))


@pytest.mark.parametrize("task", ["relocation", "painting"])
def test_smoothing_in_numpy_equals_smoothing_with_the_numba_kernels(task, monkeypatch):
    """Bit for bit, whichever code the optimiser runs (painting's canal has crossings to remove)."""
    from canalsa.core import compiled
    from canalsa.core.smoothing import tangent_problem

    canal = build_canal(bundled_demonstrations(task))
    results = {}
    for use_numba in (False, True):
        monkeypatch.setattr(compiled, "numba_imported", lambda: use_numba)
        monkeypatch.setattr(tangent_problem, "NUMPY_EVALUATIONS", 0 if use_numba else 10**9)
        results[use_numba] = smooth_canal(canal)
    assert results[False].evaluations == results[True].evaluations > 0
    for name in ("tangents", "radii", "x_axes", "y_axes", "handedness"):
        assert getattr(results[False].canal, name).tobytes() == getattr(results[True].canal, name).tobytes(), name


def test_banded_cholesky_solves_like_a_dense_solver():
    from canalsa.core.smoothing.banded_cholesky import solve_banded_cholesky

    rng = np.random.default_rng(3)
    n, width = 40, 6
    lower = np.tril(np.triu(rng.normal(size=(n, n)), -width))
    matrix = lower @ lower.T + n * np.eye(n)  # banded (2 * width), positive definite
    band = np.array([[matrix[i, k] if k >= 0 else 0.0 for k in range(i - 2 * width, i + 1)] for i in range(n)])
    rhs = rng.normal(size=n)
    x, solved = solve_banded_cholesky(band, rhs)
    assert solved
    np.testing.assert_allclose(x, np.linalg.solve(matrix, rhs), rtol=1e-10)
    _, solved = solve_banded_cholesky(np.array([[0.0, 1.0], [1.0, 0.0]]), np.ones(2))
    assert not solved


# ------------------------------------------------------------------ bundled and real canals
@pytest.mark.parametrize("task", TASKS)
def test_bundled_task_canals_have_no_crossings_and_keep_the_margin_after_smoothing(task):
    canal = build_canal(bundled_demonstrations(task))
    result = smooth_canal(canal)
    assert result.intersections_after == 0 == disk_intersections(result.canal)
    assert result.radius_reduced == 0
    assert_margin_honoured(result, canal)
    assert_finite(result.canal)
    assert_ends_exactly_aligned(result)
    assert_aligned_parts_follow_the_rule(result, canal)
    assert_axes_valid(result.canal)


def assert_margin_honoured(result, canal):
    """Every pair within reach of the input radii clears by the margin, recomputed from the canal."""
    from canalsa.core.smoothing.margin import pair_clearances

    smoothed, margin = result.canal, SmoothingConfig().crossing_margin
    pairs = reach_pairs(canal.s, canal.radii)
    g_a, g_b, _ = pair_clearances(smoothed.centers, smoothed.tangents, smoothed.radii, pairs)
    distance = smoothed.s[pairs[:, 1]] - smoothed.s[pairs[:, 0]]
    assert (np.maximum(g_a, g_b) >= margin * distance).all()
    assert result.margin.honoured and result.margin.pairs == len(pairs)
    assert result.margin.smallest_ratio >= margin
    assert smoothed.provenance["smoothing"]["margin"]["short"] == 0


def test_tlgc_canals_have_no_crossings_after_smoothing(tlgc_dir):
    paths = sorted(tlgc_dir.glob("*.mat"))
    assert paths
    crossed = 0
    for path in paths:
        demos = tlgc_demonstrations(path)
        extent = max(d.extent for d in demos)
        canal = build_canal(demos, CanalConfig(spacing=extent / 200, radius_floor=extent / 500))
        result = smooth_canal(canal)
        crossed += result.intersections_before > 0
        assert result.intersections_after == 0, path.name
        assert_margin_honoured(result, canal)
        # The margin costs pick and place (radii 28 spacings wide round a bend) a few % of some
        # radii; the other canals keep theirs.
        assert result.max_radius_reduction < 0.1, path.name
        assert (result.radius_reduced == 0) == (path.stem != "pick_place"), path.name
        assert_finite(result.canal)
        assert_ends_exactly_aligned(result)
        assert_aligned_parts_follow_the_rule(result, canal)
        assert_axes_valid(result.canal)
    assert crossed >= 2  # the wide TLGC canals do cross before smoothing


@settings(max_examples=12, deadline=None)
@given(st.integers(0, 10_000), st.integers(40, 180), st.floats(1.0, 25.0), st.floats(0.005, 0.05), st.floats(0.0, 0.5))
# Ends that turn back by 130-150 degrees within their last 20 % (once a 90 degree jump of the
# tangents at the inner boundary of the aligned end).
@example(seed=1644, n=166, max_curvature=21.0, radius=0.005859375, variation=0.5)
@example(seed=1, n=147, max_curvature=25.0, radius=0.0078125, variation=0.0)
def test_random_canals_end_aligned_without_crossings_or_nan(seed, n, max_curvature, radius, variation):
    points = random_smooth_curve(seed, n, max_curvature)
    u = np.linspace(0.0, 1.0, n)
    radii = radius * (1.0 + variation * np.sin(2.0 * np.pi * (u + seed % 7 / 7.0)))
    canal = canal_from_directrix(points, radii)
    result = smooth_canal(canal)
    assert result.intersections_after == 0 == disk_intersections(result.canal)
    assert_finite(result.canal)
    assert_ends_exactly_aligned(result)
    assert_aligned_parts_follow_the_rule(result, canal)
    assert_axes_valid(result.canal, continuity=-1.0)
    # Continuous tangents: the directrix turns by up to 7.2 degrees per disk here; the
    # transitions and the fanning out of crossings add a little, never a jump.
    assert largest_step(result.canal.tangents) < math.radians(30.0)
    # Continuous axes; only where correction_axes' window rule flips y_s (recorded as a change of
    # handedness, GeoSACS's local alignment) may y_s turn over.
    smoothed = result.canal
    same_hand = smoothed.handedness[1:] == smoothed.handedness[:-1]
    assert np.einsum("ij,ij->i", smoothed.x_axes[1:], smoothed.x_axes[:-1]).min() > 0.7
    assert np.einsum("ij,ij->i", smoothed.y_axes[1:], smoothed.y_axes[:-1])[same_hand].min() > 0.7
    assert (result.canal.radii <= canal.radii).all()
    assert result.radius_reduced == np.count_nonzero(result.canal.radii < canal.radii)
    assert_margin_honoured(result, canal)
