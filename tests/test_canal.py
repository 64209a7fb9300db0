import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.core.build import canal_from_directrix
from canalsa.core.canal import Canal
from canalsa.core.geometry import slerp3, slerp_quaternion
from canalsa.errors import CanalFileError
from canalsa.core.ratio import carry_point

from conftest import arch_points

ARCH = canal_from_directrix(arch_points(), np.linspace(0.02, 0.06, 200))
s_values = st.floats(0.0, ARCH.length)
rhos = st.floats(0.0, 1.5)
phis = st.floats(-np.pi + 1e-6, np.pi)


@settings(max_examples=100)
@given(s_values, rhos, phis)
def test_point_and_coordinates_are_inverse(s, rho, phi):
    p = ARCH.point(s, rho, phi)
    rho2, phi2 = ARCH.coordinates(p, s)
    assert rho2 == pytest.approx(rho, abs=1e-9)
    if rho > 1e-6:
        assert np.angle(np.exp(1j * (phi2 - phi))) == pytest.approx(0.0, abs=1e-7)


@settings(max_examples=100)
@given(s_values, rhos, phis)
def test_points_lie_in_the_disk_plane_at_the_right_distance(s, rho, phi):
    disk = ARCH.disk_at(s)
    p = ARCH.point(s, rho, phi)
    offset = p - np.array(disk.center)
    assert abs(offset @ np.array(disk.tangent)) < 1e-12
    assert np.linalg.norm(offset) == pytest.approx(rho * disk.radius, abs=1e-12)


@settings(max_examples=100)
@given(s_values)
def test_interpolated_disk_frame_is_orthonormal(s):
    disk = ARCH.disk_at(s)
    frame = np.array([disk.x_axis, disk.y_axis, disk.tangent])
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-9)
    assert abs(np.linalg.norm(disk.orientation) - 1) < 1e-12
    assert ARCH.radii.min() - 1e-12 <= disk.radius <= ARCH.radii.max() + 1e-12


@settings(max_examples=100)
@given(s_values)
def test_interpolation_with_the_stored_arcs_is_the_plain_slerp(s):
    """The per-interval slerp arcs computed once give each disk to the bit (``slerp3`` on the pair)."""
    disk = ARCH.disk_at(s)
    i = min(max(int(np.searchsorted(ARCH.s, disk.s, side="right")) - 1, 0), ARCH.n_disks - 2)
    t = (disk.s - ARCH.s[i]) / (ARCH.s[i + 1] - ARCH.s[i])
    tangents = [tuple(v) for v in ARCH.tangents[i : i + 2].tolist()]
    orientations = [tuple(v) for v in ARCH.orientations[i : i + 2].tolist()]
    assert disk.tangent == slerp3(tangents[0], tangents[1], t)
    assert disk.orientation == slerp_quaternion(orientations[0], orientations[1], t)


def test_disk_at_stored_arc_length_returns_the_stored_disk():
    i = 57
    disk = ARCH.disk_at(ARCH.s[i])
    np.testing.assert_allclose(disk.center, ARCH.centers[i], atol=1e-12)
    np.testing.assert_allclose(disk.x_axis, ARCH.x_axes[i], atol=1e-12)
    assert disk.index == i
    assert ARCH.index_at(ARCH.s[i] + 0.4 * ARCH.spacing) == i


def test_queries_clip_to_the_canal():
    assert ARCH.disk_at(-5.0).s == 0.0
    assert ARCH.disk_at(1e9).s == ARCH.length
    assert ARCH.clip_s(float("nan")) == 0.0


@settings(max_examples=100)
@given(s_values, s_values, st.floats(0.0, 1.0), phis)
def test_ratio_rule_keeps_rho_and_phi(s_from, s_to, rho, phi):
    p = ARCH.point(s_from, rho, phi)
    q = carry_point(ARCH, p, s_from, s_to)
    rho2, phi2 = ARCH.coordinates(q, s_to)
    assert rho2 == pytest.approx(rho, abs=1e-9)
    if rho > 1e-6:
        assert np.angle(np.exp(1j * (phi2 - phi))) == pytest.approx(0.0, abs=1e-7)
    # Relative position scales with the radius: same ratio on a wider disk is further out.
    assert np.linalg.norm(q - ARCH.disk_at(s_to).center) == pytest.approx(rho * ARCH.disk_at(s_to).radius, abs=1e-9)


def test_save_load_round_trips_exactly(tmp_path):
    path = ARCH.save(tmp_path / "arch.npz")
    loaded = Canal.load(path)
    for name in ("s", "centers", "tangents", "radii", "x_axes", "y_axes", "handedness", "orientations"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(ARCH, name))
    assert loaded.provenance == ARCH.provenance


def test_load_missing_file(tmp_path):
    with pytest.raises(CanalFileError, match="no such file"):
        Canal.load(tmp_path / "nope.npz")


def test_load_corrupt_file(tmp_path):
    path = ARCH.save(tmp_path / "arch.npz")
    path.write_bytes(path.read_bytes()[:200])
    with pytest.raises(CanalFileError, match="not a readable .npz"):
        Canal.load(path)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(CanalFileError, match=r"is not a canal \(an .npz archive\)"):
        Canal.load(text)


def test_load_foreign_npz(tmp_path):
    path = tmp_path / "demo.npz"
    np.savez(path, position=np.zeros((5, 3)))
    with pytest.raises(CanalFileError, match="not a canalsa canal"):
        Canal.load(path)


def test_load_other_schema_version(tmp_path):
    path = ARCH.save(tmp_path / "arch.npz")
    with np.load(path) as data:
        contents = {k: data[k] for k in data.files}
    contents["schema_version"] = np.array(99)
    np.savez(path, **contents)
    with pytest.raises(CanalFileError, match="schema version 99"):
        Canal.load(path)


def test_load_inconsistent_fields(tmp_path):
    path = ARCH.save(tmp_path / "arch.npz")
    with np.load(path) as data:
        contents = {k: data[k] for k in data.files}
    contents["radii"] = contents["radii"][:-3]
    np.savez(path, **contents)
    with pytest.raises(CanalFileError, match="radii"):
        Canal.load(path)
    contents = dict(contents, radii=np.full(ARCH.n_disks, np.nan))
    np.savez(path, **contents)
    with pytest.raises(CanalFileError, match="NaN"):
        Canal.load(path)
    assert zipfile.is_zipfile(path)
