"""The build's own splines and rotations against scipy's, which the build path no longer imports.

The not-a-knot cubic spline and the rotation helpers must equal scipy's to the last bit; the
rotation spline (a dense solve where scipy's is banded) to 1e-12.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation
from scipy.spatial.transform import RotationSpline as ScipyRotationSpline

from canalsa.core import rotations
from canalsa.core.align.cubic_spline import not_a_knot_spline
from canalsa.core.align.rotation_spline import RotationSpline

seeds = st.integers(0, 2**32 - 1)


def _knots(rng: np.random.Generator, n: int) -> np.ndarray:
    """Strictly increasing knots from 0 to 1, uneven (like chord-length parameters) or uniform."""
    if rng.random() < 0.3:
        return np.linspace(0.0, 1.0, n)
    gaps = rng.uniform(0.05, 1.0, n - 1)
    knots = np.concatenate(([0.0], np.cumsum(gaps) / gaps.sum()))
    knots[-1] = 1.0
    return knots


@settings(max_examples=200, deadline=None)
@given(seed=seeds, n=st.integers(2, 16), columns=st.integers(0, 4), scale=st.integers(-3, 3))
def test_not_a_knot_spline_equals_scipy_to_the_last_bit(seed, n, columns, scale):
    rng = np.random.default_rng(seed)
    x = _knots(rng, n)
    y = rng.normal(size=(n, columns) if columns else n) * 10.0**scale
    u = np.concatenate([rng.uniform(-0.2, 1.2, 64), x])  # also at the knots and outside
    expected = CubicSpline(x, y, axis=0, bc_type="not-a-knot")(u)
    actual = not_a_knot_spline(x, y)(u)
    assert actual.shape == expected.shape
    assert actual.tobytes() == expected.tobytes()


def test_not_a_knot_spline_is_exact_on_a_cubic_and_passes_through_its_knots():
    x = np.linspace(0.0, 1.0, 11) ** 1.5
    cubic = np.column_stack([1 - 2 * x + 3 * x**3, x**2])
    spline = not_a_knot_spline(x, cubic)
    u = np.linspace(0.0, 1.0, 101)
    np.testing.assert_allclose(spline(u), np.column_stack([1 - 2 * u + 3 * u**3, u**2]), atol=1e-12)
    np.testing.assert_allclose(spline(x), cubic, rtol=0.0, atol=1e-15)
    assert spline(0.5).shape == (2,)


def _rotation_track(rng: np.random.Generator, n: int) -> np.ndarray:
    """Scalar-last quaternions (n, 4): a random walk, with random signs and norms."""
    steps = rng.normal(scale=10.0 ** rng.uniform(-5, 0), size=(n, 3))
    quaternions = Rotation.from_rotvec(np.cumsum(steps, axis=0)).as_quat()
    return quaternions * rng.choice([-1.0, 1.0], size=(n, 1)) * rng.uniform(0.5, 2.0)


@settings(max_examples=100, deadline=None)
@given(seed=seeds, n=st.integers(2, 14))
def test_rotation_spline_matches_scipy(seed, n):
    rng = np.random.default_rng(seed)
    times = _knots(rng, n)
    quaternions = _rotation_track(rng, n)
    u = np.concatenate([rng.uniform(0.0, 1.0, 40), times])
    expected = ScipyRotationSpline(times, Rotation.from_quat(quaternions))(u).as_quat()
    actual = RotationSpline(times, quaternions)(u)
    assert np.abs(actual - expected).max() <= 1e-12


@settings(max_examples=100, deadline=None)
@given(seed=seeds, count=st.integers(1, 40))
def test_rotation_helpers_equal_scipy_to_the_last_bit(seed, count):
    rng = np.random.default_rng(seed)
    rotvecs = rng.normal(size=(count, 3)) * 10.0 ** rng.uniform(-6, 0.5, size=(count, 1))  # small angles too
    p, q = Rotation.from_quat(rng.normal(size=(count, 4))), Rotation.from_quat(rng.normal(size=(count, 4)))
    vectors = rng.normal(size=(count, 3))

    def same(actual, expected):
        assert actual.tobytes() == np.asarray(expected).tobytes()

    same(rotations.quaternions_from_rotvecs(rotvecs), Rotation.from_rotvec(rotvecs).as_quat())
    same(rotations.normalise_quaternions(q.as_quat() * 3.0), Rotation.from_quat(q.as_quat() * 3.0).as_quat())
    same(rotations.rotvecs_from_quaternions(q.as_quat()), q.as_rotvec())
    product = rotations.normalise_quaternions(rotations.compose_quaternions(p.as_quat(), q.as_quat()))
    same(product, (p * q).as_quat())
    same(rotations.invert_quaternions(q.as_quat()), q.inv().as_quat())
    same(rotations.rotation_matrices(q.as_quat()), q.as_matrix())
    same(rotations.rotate_vectors(q.as_quat(), vectors), q.apply(vectors))
    same(rotations.rotate_vectors(q.as_quat()[:1], vectors), q[:1].apply(vectors))


class _ScipyRotationSpline:
    """scipy's RotationSpline behind this package's interface (quaternions in and out)."""

    def __init__(self, times, quaternions):
        self._spline = ScipyRotationSpline(times, Rotation.from_quat(quaternions))

    def __call__(self, times):
        return self._spline(np.atleast_1d(times)).as_quat()


def test_bundled_canals_equal_those_built_with_scipys_splines(monkeypatch):
    """What changed when the build stopped importing scipy: positions, tangents, radii and axes
    not at all; orientations and their spread by round-off only (the rotation spline's solve)."""
    from canalsa.core.align import step_filter
    from canalsa.core.build import build_canal
    from canalsa.core.smoothing import smooth_canal
    from canalsa.tasks import bundled_demonstrations

    for task in ("relocation", "painting", "laundry"):
        demos = bundled_demonstrations(task)
        ours = smooth_canal(build_canal(demos)).canal
        with monkeypatch.context() as patch:
            patch.setattr(step_filter, "not_a_knot_spline", lambda x, y: CubicSpline(x, y, axis=0, bc_type="not-a-knot"))
            patch.setattr(step_filter, "RotationSpline", _ScipyRotationSpline)
            scipys = smooth_canal(build_canal(demos)).canal
        for name in ("s", "centers", "tangents", "radii", "x_axes", "y_axes", "handedness", "gripper", "demonstrations"):
            assert getattr(ours, name).tobytes() == getattr(scipys, name).tobytes(), (task, name)
        assert np.abs(ours.orientations - scipys.orientations).max() <= 1e-12
        assert np.abs(ours.orientation_spread - scipys.orientation_spread).max() <= 1e-12
