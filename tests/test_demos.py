import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from canalsa import Demonstration, DemonstrationError, check_demonstration_set
from canalsa.core.demos import MIN_SAMPLES


def line(n=50, scale=1.0):
    t = np.linspace(0, 1, n)
    return scale * np.c_[t, 0.5 * t, 0.2 * np.sin(3 * t)]


def test_valid_demonstration_is_immutable_and_defaults_orientation():
    demo = Demonstration(line(), source="a.csv")
    assert demo.n_samples == 50
    assert not demo.orientation_given
    np.testing.assert_array_equal(demo.orientations, np.tile([0, 0, 0, 1.0], (50, 1)))
    with pytest.raises(ValueError):
        demo.positions[0, 0] = 5.0
    with pytest.raises(AttributeError):
        demo.positions = line()


def test_input_array_is_copied():
    positions = line()
    demo = Demonstration(positions)
    positions[0] = 99.0
    assert demo.positions[0, 0] == 0.0


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        (dict(positions=np.zeros((50, 2))), "shape (50, 2)"),
        (dict(positions=line(MIN_SAMPLES - 1)), "only 7 samples"),
        (dict(positions=np.zeros((50, 3))), "does not move"),
        (dict(positions=line(), orientations=np.ones((49, 4))), "orientations have shape"),
        (dict(positions=line(), gripper=np.full(50, 2.0)), "outside [0, 1]"),
        (dict(positions=line(), times=np.zeros(50)), "do not increase"),
    ],
)
def test_bad_demonstrations_raise_clear_errors(kwargs, fragment):
    with pytest.raises(DemonstrationError, match=None) as info:
        Demonstration(source="bad.csv", **kwargs)
    assert fragment in str(info.value)
    assert "bad.csv" in str(info.value)


def test_nan_position_names_sample_index():
    positions = line()
    positions[17, 1] = np.nan
    with pytest.raises(DemonstrationError, match=r"bad\.csv, sample 17: position is NaN"):
        Demonstration(positions, source="bad.csv")


def test_infinite_orientation_and_zero_quaternion_are_rejected_with_index():
    q = np.tile([0, 0, 0, 1.0], (50, 1))
    q[3] = np.inf
    with pytest.raises(DemonstrationError, match="sample 3"):
        Demonstration(line(), q)
    q[3] = 0.0
    with pytest.raises(DemonstrationError, match="sample 3: orientation quaternion has zero norm"):
        Demonstration(line(), q)


@settings(max_examples=40)
@given(st.integers(0, 2**31 - 1))
def test_quaternions_are_normalised_and_made_continuous(seed):
    rng = np.random.default_rng(seed)
    rotations = Rotation.from_rotvec(np.cumsum(rng.normal(0, 0.05, (50, 3)), axis=0))
    q = rotations.as_quat() * rng.choice([-1.0, 1.0], size=(50, 1)) * rng.uniform(0.5, 3.0, size=(50, 1))
    demo = Demonstration(line(), q)
    np.testing.assert_allclose(np.linalg.norm(demo.orientations, axis=1), 1.0)
    assert (np.sum(demo.orientations[1:] * demo.orientations[:-1], axis=1) >= 0).all()
    np.testing.assert_allclose(Rotation.from_quat(demo.orientations).as_matrix(), rotations.as_matrix(), atol=1e-12)


def test_set_needs_two_demonstrations():
    with pytest.raises(DemonstrationError, match="at least 2"):
        check_demonstration_set([Demonstration(line(), source="only.csv")])


def test_set_detects_millimetres_mixed_with_metres():
    with pytest.raises(DemonstrationError, match="millimetres"):
        check_demonstration_set([Demonstration(line(), source="m.csv"), Demonstration(line(scale=1000.0), source="mm.csv")])


def test_set_accepts_similar_demonstrations():
    demos = check_demonstration_set([Demonstration(line()), Demonstration(line(scale=1.3))])
    assert len(demos) == 2


def test_trim_still_ends_drops_the_dwell_but_keeps_the_motion():
    from canalsa.core.demos import trim_still_ends

    rng = np.random.default_rng(0)
    dwell = rng.normal(0.0, 0.0005, (40, 3))
    motion = np.c_[np.linspace(0, 0.3, 100), np.zeros(100), np.zeros(100)]
    positions = np.vstack([dwell, motion, motion[-1] + dwell])
    demo = Demonstration(positions, gripper=np.linspace(0, 1, 180), source="dwell.csv")
    trimmed = trim_still_ends(demo, 0.004)
    assert 95 <= trimmed.n_samples < 110
    assert np.linalg.norm(trimmed.positions[0] - positions[0]) <= 0.004
    assert np.linalg.norm(trimmed.positions[-1] - positions[-1]) <= 0.004
    assert trimmed.source == "dwell.csv" and trimmed.gripper is not None
    assert trim_still_ends(demo, 0.0) is demo
