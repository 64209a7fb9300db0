"""Tests of canalsa.core.align: DTW, multi-demonstration alignment, step filter, arc-length resampling."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pytest
from dtaidistance import dtw_ndim
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from canalsa.core.align import (
    Alignment,
    align_demonstrations,
    default_step,
    dtw,
    resample_by_arc_length,
    step_filter_indices,
    step_filter_rotations,
    step_filter_spline,
)
from canalsa.errors import ConfigError, DemonstrationError

FAST = settings(max_examples=40, deadline=None)

coordinates = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False)


def sequences(max_size: int, dims: int = 3):
    return st.integers(1, max_size).flatmap(lambda n: arrays(float, (n, dims), elements=coordinates))


# --------------------------------------------------------------------------------------------
# References written independently of the kernel
# --------------------------------------------------------------------------------------------


def local_cost(p, q, squared):
    total = 0.0
    for x, y in zip(p, q):
        total += (x - y) * (x - y)
    return total if squared else math.sqrt(total)


def brute_force_dtw(a, b, squared=False, allowed=lambda i, j: True):
    """Memoised textbook recursion; backtracking prefers diagonal, then (i-1, j), then (i, j-1)."""

    @functools.lru_cache(maxsize=None)
    def accumulated(i, j):
        if i < 0 or j < 0 or not allowed(i, j):
            return math.inf
        cost = local_cost(a[i], b[j], squared)
        if i == 0 and j == 0:
            return cost
        return cost + min(accumulated(i - 1, j - 1), accumulated(i - 1, j), accumulated(i, j - 1))

    i, j = len(a) - 1, len(b) - 1
    path = [(i, j)]
    while (i, j) != (0, 0):
        candidates = [(i - 1, j - 1), (i - 1, j), (i, j - 1)]
        values = [accumulated(*c) for c in candidates]
        i, j = candidates[values.index(min(values))]
        path.append((i, j))
    return accumulated(len(a) - 1, len(b) - 1), np.array(path[::-1])


def all_warping_paths(n, m):
    """Every monotone, continuous path from (0, 0) to (n - 1, m - 1)."""
    if (n, m) == (1, 1):
        yield [(0, 0)]
        return
    for di, dj in ((1, 1), (1, 0), (0, 1)):
        if n - di >= 1 and m - dj >= 1:
            for path in all_warping_paths(n - di, m - dj):
                yield path + [(n - 1, m - 1)]


def path_cost(a, b, path, squared=False):
    return sum(local_cost(a[i], b[j], squared) for i, j in path)


def assert_valid_path(path, n, m):
    assert path.dtype.kind == "i"
    assert path.ndim == 2 and path.shape[1] == 2
    assert tuple(path[0]) == (0, 0)
    assert tuple(path[-1]) == (n - 1, m - 1)
    steps = {tuple(s) for s in np.diff(path, axis=0)}
    assert steps <= {(1, 0), (0, 1), (1, 1)}


def in_band(i, j, n, m, band):
    """The documented band: distance to the corner-to-corner line, in samples of the longer sequence."""
    if n == 1 or m == 1:
        return True
    longer, shorter = max(n, m) - 1, min(n, m) - 1
    half_width = max(band, 0.5 * longer / shorter)
    return abs(i / (n - 1) - j / (m - 1)) * longer <= half_width + 1e-9


# --------------------------------------------------------------------------------------------
# DTW
# --------------------------------------------------------------------------------------------


@FAST
@given(sequences(8), sequences(8), st.booleans())
def test_dtw_equals_brute_force_recursion(a, b, squared):
    result = dtw(a, b, squared=squared)
    expected_cost, expected_path = brute_force_dtw(a, b, squared)
    assert result.cost == pytest.approx(expected_cost, rel=1e-12, abs=1e-12)
    np.testing.assert_array_equal(result.path, expected_path)
    assert_valid_path(result.path, len(a), len(b))
    assert result.cost == pytest.approx(path_cost(a, b, result.path, squared), rel=1e-12, abs=1e-12)


@FAST
@given(sequences(5), sequences(5))
def test_dtw_cost_is_minimum_over_all_paths(a, b):
    best = min(path_cost(a, b, p) for p in all_warping_paths(len(a), len(b)))
    assert dtw(a, b).cost == pytest.approx(best, rel=1e-12, abs=1e-12)


def test_dtw_size_one_edge_cases():
    a = np.array([[0.0, 0.0, 0.0]])
    b = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]])
    single = dtw(a, a)
    assert single.cost == 0.0
    np.testing.assert_array_equal(single.path, [[0, 0]])
    row = dtw(a, b)
    assert row.cost == pytest.approx(6.0)
    np.testing.assert_array_equal(row.path, [[0, 0], [0, 1], [0, 2]])
    column = dtw(b, a, band=0)
    np.testing.assert_array_equal(column.path, [[0, 0], [1, 0], [2, 0]])


def test_dtw_of_identical_sequences_is_the_diagonal():
    a = np.cumsum(np.random.default_rng(1).normal(size=(50, 3)), axis=0)
    result = dtw(a, a)
    assert result.cost == 0.0
    np.testing.assert_array_equal(result.path, np.column_stack([np.arange(50), np.arange(50)]))


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 25), st.integers(1, 25), st.integers(0, 2**32 - 1))
def test_squared_dtw_matches_dtaidistance(n, m, seed):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(n, 3)), rng.normal(size=(m, 3))
    result = dtw(a, b, squared=True)
    np.testing.assert_array_equal(result.path, np.array(dtw_ndim.warping_path(a, b)))
    assert math.sqrt(result.cost) == pytest.approx(dtw_ndim.distance(a, b), rel=1e-12)


def test_dtw_accepts_other_dimensions():
    a, b = np.arange(5.0)[:, None], np.array([[0.0], [4.0]])
    result = dtw(a, b)
    assert result.cost == pytest.approx(brute_force_dtw(a, b)[0])


def test_dtw_path_is_read_only():
    result = dtw(np.zeros((3, 3)), np.ones((4, 3)))
    with pytest.raises(ValueError):
        result.path[0, 0] = 5


@FAST
@given(sequences(8), sequences(8), st.floats(0.0, 8.0))
def test_banded_dtw_equals_brute_force_on_the_band(a, b, band):
    n, m = len(a), len(b)
    result = dtw(a, b, band=band)
    expected_cost, expected_path = brute_force_dtw(a, b, allowed=lambda i, j: in_band(i, j, n, m, band))
    assert result.cost == pytest.approx(expected_cost, rel=1e-12, abs=1e-12)
    np.testing.assert_array_equal(result.path, expected_path)


@FAST
@given(st.integers(1, 80), st.integers(1, 80), st.floats(0.0, 5.0), st.integers(0, 2**32 - 1))
def test_banded_path_stays_in_band_and_reaches_the_corner(n, m, band, seed):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(n, 3)), rng.normal(size=(m, 3))
    banded = dtw(a, b, band=band)
    assert_valid_path(banded.path, n, m)
    assert all(in_band(i, j, n, m, band) for i, j in banded.path)
    assert banded.cost >= dtw(a, b).cost - 1e-9


@FAST
@given(st.integers(1, 40), st.integers(1, 40), st.integers(0, 2**32 - 1))
def test_wide_band_equals_no_band(n, m, seed):
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(n, 3)), rng.normal(size=(m, 3))
    free, wide = dtw(a, b), dtw(a, b, band=max(n, m))
    assert wide.cost == free.cost
    np.testing.assert_array_equal(wide.path, free.path)
    np.testing.assert_array_equal(dtw(a, b, band=math.inf).path, free.path)


def test_zero_band_on_equal_lengths_is_the_diagonal():
    rng = np.random.default_rng(2)
    a, b = rng.normal(size=(30, 3)), rng.normal(size=(30, 3))
    np.testing.assert_array_equal(dtw(a, b, band=0).path, np.column_stack([np.arange(30)] * 2))


@pytest.mark.parametrize(
    "a, b",
    [
        (np.zeros(5), np.zeros((5, 3))),
        (np.zeros((0, 3)), np.zeros((5, 3))),
        (np.zeros((5, 3)), np.zeros((5, 2))),
        ([["a", "b", "c"]], np.zeros((5, 3))),
    ],
)
def test_dtw_rejects_bad_shapes(a, b):
    with pytest.raises(DemonstrationError):
        dtw(a, b)


def test_dtw_reports_the_broken_sample():
    a = np.zeros((5, 3))
    a[2, 1] = np.nan
    with pytest.raises(DemonstrationError, match="sequence a, sample 2"):
        dtw(a, np.zeros((4, 3)))
    b = np.zeros((4, 3))
    b[3, 0] = np.inf
    with pytest.raises(DemonstrationError, match="sequence b, sample 3"):
        dtw(np.zeros((4, 3)), b)


def test_dtw_reports_overflow():
    with pytest.raises(DemonstrationError, match="overflow"):
        dtw(np.full((3, 3), 1e200), np.full((3, 3), -1e200))
    with pytest.raises(DemonstrationError, match="overflow"):
        dtw(np.full((3, 3), 1e200), np.full((7, 3), -1e200), squared=True)


@pytest.mark.parametrize("band", [-1, -0.5, math.nan, "10", True])
def test_dtw_rejects_bad_band(band):
    with pytest.raises(ConfigError, match="band"):
        dtw(np.zeros((4, 3)), np.zeros((4, 3)), band=band)


# --------------------------------------------------------------------------------------------
# Coarse-to-fine DTW of long sequences
# --------------------------------------------------------------------------------------------


def bundled_position_pairs():
    from canalsa.core.demos import trim_still_ends
    from canalsa.tasks import TASKS, bundled_demonstrations

    for task in TASKS:
        first, second = (trim_still_ends(d, 0.004).positions for d in bundled_demonstrations(task))
        yield task, first, second


@pytest.mark.parametrize("coarse_samples", [40, 150, 400])
def test_coarse_to_fine_dtw_finds_the_exact_path_of_the_bundled_demonstrations(coarse_samples):
    for task, a, b in bundled_position_pairs():
        exact, fast = dtw(a, b, coarse_samples=None), dtw(a, b, coarse_samples=coarse_samples)
        np.testing.assert_array_equal(fast.path, exact.path, err_msg=task)
        assert fast.cost == exact.cost, task


def test_coarse_to_fine_window_is_at_least_its_least_half_width_with_small_blocks():
    from canalsa.core.align.coarse import COARSE_MIN_HALF_WIDTH, coarse_to_fine_limits

    line = np.linspace(0.0, 1.0, 300)[:, None] * np.array([1.0, 0.5, 0.2])
    lo, hi = coarse_to_fine_limits(line, line, squared=False, coarse_samples=150)  # blocks of 2
    rows = np.arange(COARSE_MIN_HALF_WIDTH, 300 - COARSE_MIN_HALF_WIDTH)
    assert np.all(lo[rows] <= rows - COARSE_MIN_HALF_WIDTH)
    assert np.all(hi[rows] >= rows + COARSE_MIN_HALF_WIDTH)
    assert np.all(hi - lo < 300)  # still a window, not the whole matrix


@FAST
@given(st.integers(2, 400), st.integers(2, 400), st.integers(2, 30), st.integers(0, 2**32 - 1))
def test_coarse_to_fine_path_is_valid_and_never_cheaper_than_the_exact_one(n, m, coarse_samples, seed):
    rng = np.random.default_rng(seed)
    a = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    b = np.cumsum(rng.normal(size=(m, 3)), axis=0)
    fast = dtw(a, b, coarse_samples=coarse_samples)
    assert_valid_path(fast.path, n, m)
    local = np.linalg.norm(a[fast.path[:, 0]] - b[fast.path[:, 1]], axis=1).sum()
    assert fast.cost == pytest.approx(local, rel=1e-12)
    assert fast.cost >= dtw(a, b, coarse_samples=None).cost - 1e-9


def test_sequences_no_longer_than_the_coarse_size_are_aligned_exactly():
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=(60, 3)), rng.normal(size=(45, 3))
    exact = dtw(a, b, coarse_samples=None)
    np.testing.assert_array_equal(dtw(a, b, coarse_samples=60).path, exact.path)


def test_recordings_at_very_different_rates_align_coarse_to_fine():
    # The same motion at 50x the rate: each sequence gets its own block size.
    slow, fast = smooth_curve(np.linspace(0.0, 1.0, 300)), smooth_curve(np.linspace(0.0, 1.0, 15_000))
    result = dtw(slow, fast, coarse_samples=200)
    assert_valid_path(result.path, 300, 15_000)
    offsets = np.linalg.norm(slow[result.path[:, 0]] - fast[result.path[:, 1]], axis=1)
    assert offsets.max() < 0.003  # 1.5 samples of the slow recording


@pytest.mark.parametrize("coarse_samples", [1, 0, 2.5, "100", True])
def test_dtw_rejects_bad_coarse_size(coarse_samples):
    with pytest.raises(ConfigError, match="coarse"):
        dtw(np.zeros((4, 3)), np.zeros((4, 3)), coarse_samples=coarse_samples)


# --------------------------------------------------------------------------------------------
# Alignment of several demonstrations
# --------------------------------------------------------------------------------------------


def smooth_curve(t):
    """A 3-D curve in metres for parameters t in [0, 1]."""
    return np.column_stack([0.4 * t, 0.2 * np.sin(2.5 * t), 0.1 * np.cos(4.0 * t) + 0.3 * t**2])


def test_alignment_of_time_warped_copy_recovers_the_warp():
    t_reference = np.linspace(0.0, 1.0, 150)
    x = np.linspace(0.0, 1.0, 240)
    warp = x**1.7
    alignment = align_demonstrations([smooth_curve(t_reference), smooth_curve(warp)])
    assert alignment.reference == 0
    assert alignment.n_samples == (150, 240)
    reference_index, demo_index = alignment.indices
    assert len(reference_index) == len(demo_index) == alignment.length
    assert np.all(reference_index == np.round(reference_index))
    assert np.all(demo_index == np.round(demo_index))
    # Each matched pair is at the same time of the underlying motion, to the reference's sampling step.
    step = t_reference[1]
    errors = np.abs(t_reference[reference_index.astype(int)] - warp[demo_index.astype(int)])
    assert errors.max() <= step
    aligned = [alignment.apply(smooth_curve(t_reference), 0), alignment.apply(smooth_curve(warp), 1)]
    assert np.linalg.norm(aligned[0] - aligned[1], axis=1).max() < 0.01


def test_two_demonstrations_use_the_warping_path_as_common_axis():
    rng = np.random.default_rng(3)
    a, b = np.cumsum(rng.normal(size=(40, 3)), 0), np.cumsum(rng.normal(size=(55, 3)), 0)
    alignment = align_demonstrations([a, b])
    path = dtw(a, b).path
    np.testing.assert_array_equal(alignment.indices[0], path[:, 0])
    np.testing.assert_array_equal(alignment.indices[1], path[:, 1])
    np.testing.assert_array_equal(alignment.costs, [0.0, dtw(a, b).cost])
    np.testing.assert_array_equal(alignment.total_costs, [dtw(a, b).cost] * 2)


def test_three_demonstrations_use_the_reference_samples_as_common_axis():
    x = np.linspace(0.0, 1.0, 120)
    demos = [smooth_curve(x**1.3), smooth_curve(np.linspace(0.0, 1.0, 100)), smooth_curve(x**0.8) + 0.001]
    alignment = align_demonstrations(demos)
    ref = alignment.reference
    assert alignment.length == len(demos[ref])
    np.testing.assert_array_equal(alignment.indices[ref], np.arange(len(demos[ref])))
    for k, demo in enumerate(demos):
        path = dtw(demos[ref], demo).path
        for r in (1, len(demos[ref]) // 3, len(demos[ref]) - 2):
            assert alignment.indices[k][r] == pytest.approx(path[path[:, 0] == r, 1].mean())
        assert alignment.indices[k][0] == 0 and alignment.indices[k][-1] == len(demo) - 1
        aligned = alignment.apply(demo, k)
        assert np.linalg.norm(aligned - demos[ref], axis=1).max() < 0.02


@settings(max_examples=15, deadline=None)
@given(st.integers(2, 4), st.integers(0, 2**32 - 1))
def test_reference_has_least_total_cost(count, seed):
    rng = np.random.default_rng(seed)
    demos = [np.cumsum(rng.normal(size=(int(rng.integers(8, 40)), 3)), 0) for _ in range(count)]
    alignment = align_demonstrations(demos)
    pair = np.array([[dtw(p, q).cost for q in demos] for p in demos])
    np.testing.assert_allclose(alignment.total_costs, pair.sum(axis=1), rtol=1e-12)
    assert alignment.reference == int(np.argmin(pair.sum(axis=1)))
    np.testing.assert_allclose(alignment.costs, pair[alignment.reference], rtol=1e-12)
    for k, index in enumerate(alignment.indices):
        assert len(index) == alignment.length
        assert index[0] == 0 and index[-1] == len(demos[k]) - 1
        assert np.all(np.diff(index) >= 0)


def test_reference_is_the_middle_demonstration():
    t = np.linspace(0.0, 1.0, 60)
    offsets = [0.05, -0.05, 0.0, 0.03]
    demos = [smooth_curve(t) + [0.0, offset, 0.0] for offset in offsets]
    assert align_demonstrations(demos).reference == 2


def test_apply_interpolates_fractional_indices_linearly():
    alignment = Alignment(
        reference=0,
        indices=(np.array([0.0, 1.0, 2.0]), np.array([0.0, 0.25, 3.0])),
        costs=np.zeros(2),
        total_costs=np.zeros(2),
        n_samples=(3, 4),
    )
    ramp = np.column_stack([np.arange(4.0), 10.0 * np.arange(4.0)])
    np.testing.assert_allclose(alignment.apply(ramp, 1), [[0.0, 0.0], [0.25, 2.5], [3.0, 30.0]])
    np.testing.assert_allclose(alignment.apply(np.array([1.0, 0.0, 0.0, 0.0]), 1), [1.0, 0.75, 0.0])


def test_apply_rejects_bad_input():
    t = np.linspace(0.0, 1.0, 20)
    alignment = align_demonstrations([smooth_curve(t), smooth_curve(t**2)])
    with pytest.raises(ConfigError, match="out of range"):
        alignment.apply(smooth_curve(t), 2)
    with pytest.raises(DemonstrationError, match="20 rows"):
        alignment.apply(np.zeros((19, 3)), 1)
    broken = smooth_curve(t)
    broken[7, 2] = np.nan
    with pytest.raises(DemonstrationError, match="demonstration 1, sample 7"):
        alignment.apply(broken, 1)


def test_align_rejects_bad_input():
    with pytest.raises(DemonstrationError, match="at least 2"):
        align_demonstrations([np.zeros((10, 3))])
    with pytest.raises(DemonstrationError, match="columns"):
        align_demonstrations([np.zeros((10, 3)), np.zeros((10, 2))])
    broken = np.zeros((10, 3))
    broken[4] = np.inf
    with pytest.raises(DemonstrationError, match="demonstration 1, sample 4"):
        align_demonstrations([np.zeros((10, 3)), broken])
    with pytest.raises(ConfigError):
        align_demonstrations([np.zeros((10, 3)), np.ones((10, 3))], band=-3)


# --------------------------------------------------------------------------------------------
# Step filter + splines
# --------------------------------------------------------------------------------------------


def test_default_step_is_a_tenth():
    assert [default_step(n) for n in (2, 9, 10, 19, 20, 1000, 1009)] == [1, 1, 1, 1, 2, 100, 100]


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 3000), st.one_of(st.none(), st.integers(1, 60)))
def test_step_filter_keeps_every_kth_sample_and_the_end(n, step):
    kept = step_filter_indices(n, step)
    k = default_step(n) if step is None else step
    assert kept[0] == 0 and kept[-1] == n - 1
    assert np.all(np.diff(kept) > 0)
    np.testing.assert_array_equal(kept[:-1], np.arange(len(kept) - 1) * k)
    if len(kept) > 2:
        assert k / 2 <= kept[-1] - kept[-2] < 3 * k / 2


def test_step_filter_merges_a_short_last_interval():
    np.testing.assert_array_equal(step_filter_indices(1099), np.r_[np.arange(0, 1000, 109), 1098])
    np.testing.assert_array_equal(step_filter_indices(1005), np.r_[np.arange(0, 1000, 100), 1004])
    np.testing.assert_array_equal(step_filter_indices(1050), np.r_[np.arange(0, 1050, 105), 1049])
    np.testing.assert_array_equal(step_filter_indices(1001), np.arange(0, 1001, 100))


def test_spline_reproduces_a_cubic_and_passes_through_kept_samples():
    n = 237
    u = np.linspace(0.0, 1.0, n)
    values = np.column_stack([1 - 2 * u + 3 * u**3, u**2, -u**3 + 0.5])
    spline = step_filter_spline(values)
    fine = np.linspace(0.0, 1.0, 1001)
    expected = np.column_stack([1 - 2 * fine + 3 * fine**3, fine**2, -fine**3 + 0.5])
    np.testing.assert_allclose(spline(fine), expected, atol=1e-12)
    noisy = values + np.random.default_rng(4).normal(scale=0.01, size=values.shape)
    kept = step_filter_indices(n)
    noisy_spline = step_filter_spline(noisy)
    np.testing.assert_allclose(noisy_spline(kept / (n - 1)), noisy[kept], atol=1e-12)
    np.testing.assert_allclose(noisy_spline([0.0, 1.0]), noisy[[0, -1]], atol=1e-12)


def test_spline_of_one_dimensional_values_and_two_samples():
    spline = step_filter_spline(np.array([0.0, 2.0]))
    np.testing.assert_allclose(spline([0.0, 0.5, 1.0]), [0.0, 1.0, 2.0])


def test_spline_rejects_bad_input():
    with pytest.raises(DemonstrationError, match="at least 2"):
        step_filter_spline(np.zeros((1, 3)))
    with pytest.raises(DemonstrationError, match="shape"):
        step_filter_spline(np.zeros((4, 3, 2)))
    broken = np.zeros((30, 3))
    broken[11, 0] = np.nan
    with pytest.raises(DemonstrationError, match="sample 11"):
        step_filter_spline(broken)
    for step in (0, 2.5, True):
        with pytest.raises(ConfigError, match="step"):
            step_filter_spline(np.zeros((30, 3)), step=step)


def random_quaternion_track(n, seed):
    """A smooth rotation track, scalar-last quaternions (n, 4), with random sign flips."""
    rng = np.random.default_rng(seed)
    rotvecs = np.cumsum(rng.normal(scale=0.03, size=(n, 3)), axis=0)
    quaternions = Rotation.from_rotvec(rotvecs).as_quat()
    return quaternions * rng.choice([-1.0, 1.0], size=(n, 1))


def test_rotation_curve_passes_through_kept_orientations():
    quaternions = random_quaternion_track(143, seed=5)
    curve = step_filter_rotations(quaternions)
    kept = step_filter_indices(143)
    result = curve(kept / 142)
    assert result.shape == (len(kept), 4)
    angles = (Rotation.from_quat(result).inv() * Rotation.from_quat(quaternions[kept])).magnitude()
    assert angles.max() < 1e-9
    fine = curve(np.linspace(0.0, 1.0, 500))
    np.testing.assert_allclose(np.linalg.norm(fine, axis=1), 1.0, atol=1e-12)
    assert np.all(np.sum(fine[1:] * fine[:-1], axis=1) > 0.0)
    end = Rotation.from_quat(curve(1.0)[0]).inv() * Rotation.from_quat(quaternions[-1])
    assert end.magnitude() < 1e-9


def test_rotation_curve_rejects_bad_input():
    with pytest.raises(DemonstrationError, match="shape"):
        step_filter_rotations(np.zeros((10, 3)))
    zero = random_quaternion_track(10, seed=6)
    zero[3] = 0.0
    with pytest.raises(DemonstrationError, match="sample 3"):
        step_filter_rotations(zero)
    curve = step_filter_rotations(random_quaternion_track(10, seed=7))
    for u in (-0.1, 1.1, math.nan):
        with pytest.raises(ConfigError, match="u"):
            curve(u)


# --------------------------------------------------------------------------------------------
# Arc-length resampling
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "progress",
    [lambda u: u**3, lambda u: np.expm1(6.0 * u) / np.expm1(6.0), lambda u: 0.5 - 0.5 * np.cos(np.pi * u)],
)
def test_arc_length_spacing_is_uniform_on_a_helix_with_uneven_speed(progress):
    radius, pitch, turns = 0.1, 0.05, 2.0
    speed = math.hypot(radius, pitch)

    def helix(u):
        angle = 2.0 * math.pi * turns * progress(np.asarray(u))
        return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), pitch * angle])

    length = speed * 2.0 * math.pi * turns
    spacing = 0.005
    u_values, s_values = resample_by_arc_length(helix, spacing)
    exact = speed * 2.0 * math.pi * turns * progress(u_values)
    gaps = np.diff(exact)
    assert len(u_values) == round(length / spacing) + 1
    assert u_values[0] == 0.0 and u_values[-1] == 1.0
    assert gaps.std() / gaps.mean() < 1e-4
    assert s_values[-1] == pytest.approx(length, rel=1e-6)
    np.testing.assert_allclose(s_values, exact, atol=1e-6)


def test_arc_length_spacing_is_uniform_on_a_spline_with_uneven_knots():
    rng = np.random.default_rng(8)
    knots = np.r_[0.0, np.sort(rng.uniform(size=6)) ** 3, 1.0]
    spline = CubicSpline(knots, rng.normal(scale=0.2, size=(8, 3)), axis=0)
    speed = spline.derivative()
    u_values, s_values = resample_by_arc_length(spline, 0.01)
    gaps = np.array(
        [quad(lambda u: np.linalg.norm(speed(u)), lo, hi, limit=200)[0] for lo, hi in itertools.pairwise(u_values)]
    )
    assert gaps.std() / gaps.mean() < 1e-3
    np.testing.assert_allclose(gaps, np.diff(s_values), rtol=1e-3)


def test_spacing_longer_than_the_curve_gives_the_two_ends():
    line = lambda u: np.column_stack([u, 0 * u, 0 * u])  # noqa: E731
    u_values, s_values = resample_by_arc_length(line, 5.0)
    np.testing.assert_allclose(u_values, [0.0, 1.0])
    np.testing.assert_allclose(s_values, [0.0, 1.0])


@pytest.mark.parametrize("spacing", [0.0, -0.01, math.nan, math.inf, True, "0.01"])
def test_resampling_rejects_bad_spacing(spacing):
    with pytest.raises(ConfigError, match="spacing"):
        resample_by_arc_length(lambda u: np.column_stack([u, u, u]), spacing)


def test_resampling_rejects_bad_curves():
    with pytest.raises(DemonstrationError, match="zero length"):
        resample_by_arc_length(lambda u: np.zeros((len(u), 3)), 0.01)
    with pytest.raises(DemonstrationError, match="shape"):
        resample_by_arc_length(lambda u: u, 0.01)
    with pytest.raises(DemonstrationError, match="NaN"):
        resample_by_arc_length(lambda u: np.column_stack([u, np.where(u > 0.5, np.nan, u), u]), 0.01)


def test_resampling_refuses_more_points_than_a_canal_can_have_before_allocating_them():
    from canalsa.core.align import MAX_RESAMPLED_POINTS

    line = CubicSpline([0.0, 1.0], [[0.0, 0.0, 0.0], [1000.0, 0.0, 0.0]])  # a kilometre
    with pytest.raises(DemonstrationError, match=f"more than {MAX_RESAMPLED_POINTS}"):
        resample_by_arc_length(line, 0.005)


# --------------------------------------------------------------------------------------------
# The numpy recursion (anti-diagonals) against the numba kernel
# --------------------------------------------------------------------------------------------


def _both_recursions(a, b, band, squared):
    from canalsa.core.align.band import band_limits
    from canalsa.core.align.kernel import dtw_kernel
    from canalsa.core.align.wavefront import dtw_wavefront

    a, b = np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float)
    lo, hi = band_limits(len(a), len(b), band)
    return dtw_wavefront(a, b, lo, hi, squared), dtw_kernel(a, b, lo, hi, squared)


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 70),
    m=st.integers(1, 70),
    dims=st.integers(1, 4),
    band=st.one_of(st.none(), st.floats(0.0, 20.0)),
    squared=st.booleans(),
    rounded=st.booleans(),
)
def test_numpy_recursion_equals_the_numba_kernel_to_the_last_bit(seed, n, m, dims, band, squared, rounded):
    """Same cost bits and path; rounded walks make many ties, which both break alike."""
    rng = np.random.default_rng(seed)
    a, b = np.cumsum(rng.normal(size=(n, dims)), axis=0), np.cumsum(rng.normal(size=(m, dims)), axis=0)
    if rounded:
        a, b = np.round(a), np.round(b)
    (cost, path), (kernel_cost, kernel_path) = _both_recursions(a, b, band, squared)
    assert np.float64(cost).tobytes() == np.float64(kernel_cost).tobytes()
    np.testing.assert_array_equal(path, kernel_path)


def test_numpy_recursion_equals_the_numba_kernel_on_the_bundled_demonstrations_and_overflow():
    from canalsa.tasks import bundled_demonstrations

    for task in ("relocation", "painting", "laundry"):
        a, b = (d.positions for d in bundled_demonstrations(task))
        (cost, path), (kernel_cost, kernel_path) = _both_recursions(a, b, None, False)
        assert cost == kernel_cost and np.array_equal(path, kernel_path)
    (cost, path), (kernel_cost, kernel_path) = _both_recursions(np.full((3, 3), 1e300), np.zeros((4, 3)), None, True)
    assert math.isinf(cost) and math.isinf(kernel_cost) and path.shape == kernel_path.shape == (0, 2)


def test_dtw_uses_numpy_up_to_its_cell_limit_and_numba_beyond(monkeypatch):
    from canalsa.core import compiled
    from canalsa.core.align import wavefront

    calls = []
    monkeypatch.setattr(compiled, "numba_imported", lambda: False)
    monkeypatch.setattr(wavefront, "dtw_wavefront", lambda *args: calls.append("numpy") or (0.0, np.zeros((1, 2), int)))
    a = np.zeros((30, 3))
    wavefront.dtw_cells(a, a, *np.zeros((2, 30), np.int64), False)
    monkeypatch.setattr(wavefront, "WAVEFRONT_CELLS", 899)
    cost, path = wavefront.dtw_cells(a, a, np.zeros(30, np.int64), np.full(30, 29, np.int64), False)
    assert calls == ["numpy"] and cost == 0.0 and len(path) == 30  # the kernel's diagonal
