import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from canalsa import Demonstration, DemonstrationError, check_demonstration_set
from canalsa.core.demos import MAX_DISTANCE_FROM_BASE, MAX_PATH_LENGTH, MIN_SAMPLES, check_plausible_scale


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


def arm_motion(n=400, scale=1.0, offset=(0.0, 0.0, 0.0)):
    """A reach over a table in front of the robot, metres times ``scale``."""
    t = np.linspace(0.0, 1.0, n)
    positions = np.c_[0.45 + 0.0 * t, -0.4 * np.cos(np.pi * t), 0.4 + 0.3 * np.sin(np.pi * t)] + offset
    return positions * scale


@pytest.mark.parametrize("scale, unit, factor", [(1000.0, "millimetres", "1000"), (100.0, "centimetres", "100")])
def test_demonstrations_in_millimetres_or_centimetres_are_refused_naming_the_unit(scale, unit, factor):
    demos = [Demonstration(arm_motion(scale=scale), source="a.csv"), Demonstration(arm_motion(scale=1.02 * scale), source="b.csv")]
    with pytest.raises(DemonstrationError) as info:
        check_demonstration_set(demos)
    message = str(info.value)
    assert "\n" not in message
    assert "a.csv" in message and unit in message and f"divide them by {factor}" in message


def test_a_demonstration_far_from_any_arm_is_refused_without_a_unit_guess():
    demos = [Demonstration(arm_motion(offset=(5e5, 0.0, 0.0)), source="far.csv"), Demonstration(arm_motion())]
    with pytest.raises(DemonstrationError, match="from the robot base") as info:
        check_demonstration_set(demos)
    assert "metres in the robot base frame" in str(info.value)


def test_a_path_longer_than_any_arm_task_is_refused():
    # Within reach everywhere, but back and forth 60 times: 48 m of path.
    t = np.linspace(0.0, 60.0, 6000)
    positions = np.c_[0.5 + 0.2 * np.sin(2 * np.pi * t), 0.2 * np.cos(2 * np.pi * t), 0.4 + 0.0 * t]
    demos = [Demonstration(positions, source="long.csv"), Demonstration(arm_motion())]
    with pytest.raises(DemonstrationError, match=r"long\.csv: the path is .* m long") as info:
        check_demonstration_set(demos)
    assert f"({MAX_PATH_LENGTH:g} m)" in str(info.value)


def test_sensor_noise_of_a_fast_recording_does_not_count_as_path_length():
    # 100 s at 1 kHz with 0.8 mm of noise per sample: 100 m of polyline, but a 1.3 m motion.
    rng = np.random.default_rng(0)
    positions = arm_motion(100_000) + rng.normal(0.0, 0.0008, (100_000, 3))
    assert Demonstration(positions).path_length > MAX_PATH_LENGTH
    check_plausible_scale(Demonstration(positions))


def test_demonstrations_within_reach_are_accepted():
    far = np.array([MAX_DISTANCE_FROM_BASE - 1.0, 0.0, 0.0])
    demos = [Demonstration(arm_motion(offset=far)), Demonstration(arm_motion(offset=far + 0.05))]
    assert check_demonstration_set(demos) == demos
