"""Safety of the controller: broken input, stale and disconnected devices, motion limits."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.control import Intent
from canalsa.control.safety import MotionLimiter, clamp_to_disk

from test_controller import ARCH, PLAIN, make, run
from conftest import raw_intent


def running(**settings_):
    controller = make(**PLAIN, **settings_)
    controller.tick(0.01, Intent(start=True))
    run(controller, 1.0, 100)
    return controller


@pytest.mark.parametrize(
    "stick, age",
    [((math.nan, 0.5), 0.0), ((0.2, math.inf), 0.0), ((0.5, 0.5), math.nan), (("left", 0.0), 0.0), ((1.0,), 0.0), (None, 0.0)],
)
def test_broken_stick_input_is_rejected_and_counted(stick, age):
    controller = running()
    before = controller.tick(0.01)
    command = run(controller, 0.5, 100, raw_intent(stick=stick, stick_age=age))
    assert command.state == "running" and command.rho == before.rho == 0.0
    assert command.s == pytest.approx(before.s + 0.06 * 0.5)
    assert controller.safety_counts().nonfinite_inputs == 50
    assert [e["what"] for e in controller.log.of_kind("safety")] == ["nonfinite_stick"]  # once per episode


def test_stick_beyond_full_deflection_is_clipped():
    controller = running(max_acceleration=math.inf)
    before = controller.tick(0.01)
    command = run(controller, 0.2, 100, raw_intent(stick=(5.0, -3.0)))
    offset = np.subtract(command.target, before.target)
    axes = command.mapped_axes
    np.testing.assert_allclose(offset, 0.033 * 0.2 * (axes.right_direction - axes.forward_direction), atol=1e-12)


def test_stale_stick_counts_as_released():
    controller = running()
    before = controller.tick(0.01)
    stale = run(controller, 0.5, 100, Intent(stick=(1.0, 0.0), stick_age=0.3))
    assert stale.state == "running" and stale.rho == 0.0 and stale.s > before.s
    fresh = controller.tick(0.01, Intent(stick=(1.0, 0.0), stick_age=0.2))
    assert fresh.state == "correcting" and fresh.rho > 0.0
    run(controller, 0.1, 100, Intent(stick=(1.0, 0.0), stick_age=0.26))
    assert controller.safety_counts().stale_stick == 2
    assert [e["what"] for e in controller.log.of_kind("safety")] == ["stale_stick", "stale_stick"]
    assert controller.tick(0.01).state == "running"


def test_disconnection_pauses_until_the_user_resumes():
    controller = running()
    controller.tick(0.01, Intent(stick=(0.0, 1.0)))
    lost = controller.tick(0.01, Intent(stick=(0.0, 1.0), connected=False, start=True, reverse=True))
    assert lost.state == "paused" and lost.direction == 1
    assert controller.log.of_kind("correction")  # the correction in progress ended
    back = run(controller, 0.5, 100, Intent(stick=(1.0, 0.0)))
    assert back.state == "paused" and back.s == lost.s and back.rho == lost.rho
    assert controller.tick(0.01, Intent(pause_toggle=True)).state == "running"
    assert controller.safety_counts().disconnections == 1
    (pause,) = controller.log.of_kind("pause")
    assert pause["reason"] == "disconnected"
    assert [e["event"] for e in controller.log.events if "connected" in e["event"]] == ["disconnected", "reconnected"]


def test_stop_works_while_disconnected_and_with_a_broken_dt():
    controller = running()
    assert controller.tick(math.nan, Intent(stop=True, connected=False)).state == "stopped"


@pytest.mark.parametrize("dt, counter", [(0.0, "nonpositive_dt"), (-0.01, "nonpositive_dt"), (math.nan, "nonfinite_inputs"),
                                         (math.inf, "nonfinite_inputs"), (None, "nonfinite_inputs")])
def test_broken_dt_moves_nothing_but_actions_still_apply(dt, counter):
    controller = running()
    before = controller.tick(0.01)
    for _ in range(5):
        command = controller.tick(dt, Intent(stick=(1.0, 0.0)))
    assert command.s == before.s and command.rho == before.rho and command.position == before.position
    assert command.state == "correcting" and controller.time == before.time
    assert getattr(controller.safety_counts(), counter) == 5
    assert controller.tick(dt, Intent(gripper_toggle=True)).gripper == 1.0
    assert controller.tick(dt, Intent(stop=True)).state == "stopped"


def test_huge_dt_is_clamped_and_counted():
    controller = running()
    before = controller.tick(0.01)
    command = controller.tick(5.0)
    assert command.s == pytest.approx(before.s + 0.06 * 0.1, rel=1e-9)
    assert controller.time == pytest.approx(before.time + 0.1)
    assert controller.safety_counts().clamped_dt == 1


def test_command_speed_and_acceleration_stay_within_the_limits_at_top_speed():
    # Top speed exactly at the limit: the command can never catch up the lag of the start ramp.
    controller = make(speed_levels=(0.25,), initial_speed_level=0, max_speed=0.25, max_acceleration=2.0, **PLAIN)
    controller.tick(0.001, Intent(start=True))
    positions = [controller.tick(0.001).position for _ in range(3000)]
    velocities = np.diff(positions, axis=0) / 0.001
    assert (np.linalg.norm(velocities, axis=1) <= 0.25 * (1 + 1e-9)).all()
    assert (np.linalg.norm(np.diff(velocities, axis=0), axis=1) <= 2.0 * 0.001 * (1 + 1e-6)).all()
    assert controller.safety_counts().speed_limited > 0


def test_default_limits_do_not_clip_steady_progress_or_corrections():
    controller = running()
    run(controller, 0.5, 1000)
    command = controller.tick(0.001)
    assert command.position == command.target
    run(controller, 0.5, 1000, Intent(stick=(0.5, 0.5)))
    command = controller.tick(0.001, Intent(stick=(0.5, 0.5)))
    assert command.position == command.target
    assert controller.safety_counts().speed_limited == 0


targets = st.lists(
    st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.floats(-0.3, 0.3), st.integers(1, 200)),
    min_size=1,
    max_size=8,
)


@settings(max_examples=60, deadline=None)
@given(targets=targets, hz=st.sampled_from([10, 100, 1000]))
def test_limiter_respects_its_limits_and_settles_on_held_targets(targets, hz):
    dt, v_max, a_max = 1.0 / hz, 0.25, 2.0
    limiter = MotionLimiter((0.0, 0.0, 0.0), v_max, a_max)
    position, velocity = np.zeros(3), np.zeros(3)
    for x, y, z, ticks in targets:
        for _ in range(ticks):
            new = np.array(limiter.step((x, y, z), dt))
            new_velocity = (new - position) / dt
            assert np.linalg.norm(new_velocity) <= v_max * (1 + 1e-9)
            assert np.linalg.norm(new_velocity - velocity) <= a_max * dt * (1 + 1e-9) + 1e-12
            position, velocity = new, new_velocity
    target = targets[-1][:3]
    for _ in range(int(6.0 * hz)):  # 0.6 m at 0.25 m/s, plus braking
        limiter.step(target, dt)
    assert limiter.position == target


def test_limiter_without_limits_is_the_identity():
    limiter = MotionLimiter((0.0, 0.0, 0.0), math.inf, math.inf)
    assert limiter.step((1.0, 2.0, 3.0), 0.001) == (1.0, 2.0, 3.0)
    assert limiter.step((1.0, 2.0, 3.0), 0.0) == (1.0, 2.0, 3.0)


def test_clamp_to_disk_keeps_the_offset_along_the_tangent():
    center, tangent = (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    assert clamp_to_disk((0.01, 0.0, 0.5), center, tangent, 0.05) == ((0.01, 0.0, 0.5), False)
    point, clamped = clamp_to_disk((0.3, 0.4, 0.2), center, tangent, 0.05)
    assert clamped
    np.testing.assert_allclose(point, (0.03, 0.04, 0.2), atol=1e-15)


def test_distance_clamp_counts_when_the_command_cannot_follow():
    # A tiny acceleration limit leaves the command behind on a bend of the canal: it is still
    # kept within radius + overshoot of the disk centre at s.
    controller = make(max_acceleration=1e-6, **PLAIN)
    controller.tick(0.01, Intent(start=True))
    for _ in range(600):
        command = controller.tick(0.01)
        disk = ARCH.disk_at(command.s)
        d = np.subtract(command.position, disk.center)
        t = np.asarray(disk.tangent)
        assert np.linalg.norm(d - (d @ t) * t) <= (disk.radius + 0.03) * (1 + 1e-9)
    assert controller.safety_counts().distance_clamped > 0


@pytest.mark.parametrize("dt", [10**400, -(10**400), "0.01", b"0.01", True, None, np.array([0.01, 0.02]), [0.01]])
def test_a_time_step_that_is_no_float_moves_nothing_and_is_counted(dt):
    controller = running()
    before = controller.tick(0.01, Intent(stick=(1.0, 0.0)))
    command = controller.tick(dt, Intent(stick=(1.0, 0.0)))  # never an exception inside tick
    assert command.position == before.position and controller.time == before.time
    assert controller.safety_counts().nonfinite_inputs == 1
