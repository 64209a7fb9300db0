import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from canalsa.core.axes import correction_axes
from canalsa.core.frames import rotation_minimising_frame
from canalsa.core.geometry import (
    angle_between,
    make_quaternions_continuous,
    normalize,
    project_onto_plane,
    quaternions_wxyz_to_xyzw,
    quaternions_xyzw_to_wxyz,
    slerp_unit_vectors,
)

unit_vectors = arrays(float, 3, elements=st.floats(-1, 1)).filter(lambda v: np.linalg.norm(v) > 0.1).map(normalize)


def random_curve(seed: int, n: int = 300, spacing: float = 0.005) -> tuple[np.ndarray, np.ndarray]:
    """A smooth random space curve (n, 3) with its unit tangents; curvature below 10 /m."""
    rng = np.random.default_rng(seed)
    tangent = normalize(rng.normal(size=3))
    # Smooth angular velocity: low-pass filtered noise, bounded by 10 rad/m.
    omega = np.cumsum(rng.normal(0, 1.0, (n, 3)), axis=0)
    omega = 10.0 * omega / np.abs(omega).max()
    tangents = [tangent]
    for w in omega[1:]:
        w = w - np.dot(w, tangent) * tangent
        tangent = normalize(tangent + spacing * np.cross(w, tangent))
        tangents.append(tangent)
    tangents = np.array(tangents)
    points = np.vstack([np.zeros(3), np.cumsum(spacing * tangents[:-1], axis=0)])
    return points, tangents


@settings(max_examples=50)
@given(unit_vectors, unit_vectors, st.floats(0, 1))
def test_slerp_stays_unit_and_on_the_great_circle(a, b, t):
    v = slerp_unit_vectors(a, b, t)
    assert abs(np.linalg.norm(v) - 1) < 1e-9
    if angle_between(a, b) < np.pi - 1e-3:
        assert abs(angle_between(a, v) - t * angle_between(a, b)) < 1e-7


def test_projection_removes_normal_component():
    v = project_onto_plane(np.array([1.0, 2.0, 3.0]), np.array([0, 0, 1.0]))
    np.testing.assert_allclose(v, [1, 2, 0])


def test_quaternion_order_round_trip():
    wxyz = np.array([[0.5, 0.1, 0.2, 0.3]])
    xyzw = quaternions_wxyz_to_xyzw(wxyz)
    np.testing.assert_array_equal(xyzw, [[0.1, 0.2, 0.3, 0.5]])
    np.testing.assert_array_equal(quaternions_xyzw_to_wxyz(xyzw), wxyz)


def test_continuity_flips_only_where_needed():
    q = np.array([[0, 0, 0, 1.0], [0, 0, 0, -1.0], [0, 0, 0, 1.0]])
    np.testing.assert_array_equal(make_quaternions_continuous(q), np.tile([0, 0, 0, 1.0], (3, 1)))


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000))
def test_rotation_minimising_frame_is_right_handed_and_orthonormal(seed):
    points, tangents = random_curve(seed)
    normals, binormals = rotation_minimising_frame(points, tangents)
    for a, b in ((normals, tangents), (binormals, tangents), (normals, binormals)):
        assert np.abs(np.einsum("ij,ij->i", a, b)).max() < 1e-9
    assert np.abs(np.linalg.norm(normals, axis=1) - 1).max() < 1e-9
    np.testing.assert_allclose(np.cross(normals, binormals), tangents, atol=1e-9)
    # Rotation minimising: the normal turns only towards the tangent, never about it.
    # The double reflection's twist per step is second order in the step's turning angle.
    twist = np.einsum("ij,ij->i", np.diff(normals, axis=0), binormals[:-1])
    turning = np.arccos(np.clip(np.einsum("ij,ij->i", tangents[1:], tangents[:-1]), -1, 1))
    assert (np.abs(twist) <= 0.3 * turning**2 + 1e-12).all()


def test_frame_does_not_flip_through_a_straight_segment_and_an_inflection():
    x = np.linspace(-1, 1, 400)
    points = np.c_[x, 0.2 * x**3, 0.0 * x]  # inflection at 0, nearly straight around it
    tangents = normalize(np.gradient(points, axis=0))
    normals, _ = rotation_minimising_frame(points, tangents)
    assert np.einsum("ij,ij->i", normals[1:], normals[:-1]).min() > 0.999


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000))
def test_correction_axes_are_unit_orthogonal_to_tangent_and_continuous(seed):
    points, tangents = random_curve(seed)
    x_axes, y_axes, handedness = correction_axes(tangents)
    for axes in (x_axes, y_axes):
        assert np.abs(np.linalg.norm(axes, axis=1) - 1).max() < 1e-9
        assert np.abs(np.einsum("ij,ij->i", axes, tangents)).max() < 1e-9
    assert np.abs(np.einsum("ij,ij->i", x_axes, y_axes)).max() < 1e-9
    np.testing.assert_allclose(np.cross(x_axes, y_axes), handedness[:, None] * tangents, atol=1e-9)
    # No jumps between neighbouring disks (the ratio rule relies on it).
    assert np.einsum("ij,ij->i", x_axes[1:], x_axes[:-1]).min() > 0.5
    assert np.einsum("ij,ij->i", y_axes[1:], y_axes[:-1]).min() > 0.5


def test_x_axis_follows_world_x_where_the_disk_contains_it():
    u = np.linspace(0, np.pi, 200)
    points = np.c_[0.45 + 0 * u, -0.4 * np.cos(u), 0.4 + 0.3 * np.sin(u)]  # arch in the y-z plane
    tangents = normalize(np.gradient(points, axis=0))
    x_axes, _, _ = correction_axes(tangents)
    np.testing.assert_allclose(x_axes, np.tile([1.0, 0, 0], (200, 1)), atol=1e-12)


def test_x_axis_is_carried_where_world_x_is_the_tangent():
    x = np.linspace(0, 0.5, 100)
    points = np.c_[x, 0 * x, 0 * x + 0.3]  # straight along world x: projection vanishes
    tangents = normalize(np.gradient(points, axis=0))
    x_axes, y_axes, _ = correction_axes(tangents)
    assert np.isfinite(x_axes).all()
    np.testing.assert_allclose(x_axes, np.tile(x_axes[0], (100, 1)), atol=1e-12)


def test_plain_float_helpers_agree_with_the_array_ones():
    from canalsa.core.geometry import (
        any_perpendicular,
        any_perpendicular3,
        cross3,
        dot3,
        in_plane3,
        read_only,
        slerp3,
        slerp_unit_vectors,
        unit3,
    )

    rng = np.random.default_rng(4)
    for _ in range(50):
        a, b = (normalize(rng.normal(size=3)) for _ in range(2))
        ta, tb = tuple(a.tolist()), tuple(b.tolist())
        assert dot3(ta, tb) == pytest.approx(a @ b)
        np.testing.assert_allclose(cross3(ta, tb), np.cross(a, b), atol=1e-15)
        np.testing.assert_allclose(unit3(tuple((3.0 * a).tolist())), a, atol=1e-15)
        np.testing.assert_allclose(in_plane3(tb, ta), project_onto_plane(b, a), atol=1e-15)
        np.testing.assert_allclose(slerp3(ta, tb, 0.3), slerp_unit_vectors(a, b, 0.3), atol=1e-12)
        np.testing.assert_allclose(any_perpendicular3(ta), any_perpendicular(a), atol=0)
        assert abs(np.dot(any_perpendicular3(ta), a)) < 1e-12
    frozen = read_only([1, 2, 3])
    assert frozen.dtype == float and not frozen.flags.writeable
    with pytest.raises(ValueError, match=r"shape \(4,\)"):
        read_only([1.0, 2.0, 3.0], shape=(4,))
