"""Slow zones along the canal and the exact, rate-independent integration of progress."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from canalsa.core.build import canal_from_directrix
from canalsa.control import ControllerConfig, Intent, ProgressProfile, zone_factors

from conftest import arch_points
from test_controller import ARCH, make, run

NO_RAMP = ControllerConfig(zone_ramp=0.0)
s = ARCH.s
# A canal with a bulge in the middle, where the demonstrations disagreed.
BULGE = canal_from_directrix(arch_points(), 0.03 + 0.03 * np.exp(-(((np.arange(200) - 100) / 15.0) ** 2)))


def test_end_zones_slow_the_ends_and_nothing_else_on_a_uniform_canal():
    factors = zone_factors(ARCH, NO_RAMP)
    near_end = (s <= 0.05) | (s >= ARCH.length - 0.05)
    assert (factors[near_end] == 0.5).all() and (factors[~near_end] == 1.0).all()


def test_wide_and_uncertain_parts_are_slowed():
    factors = zone_factors(BULGE, NO_RAMP)
    wide = BULGE.radii > np.quantile(BULGE.radii, 0.8)
    assert wide.sum() == pytest.approx(0.2 * 200, abs=2)
    assert (factors[wide] == 0.75).all() and factors[100] == 0.75
    middle = (s > 0.05) & (s < ARCH.length - 0.05) & ~wide
    assert (factors[middle] == 1.0).all()
    spread = np.where((s > 0.3) & (s < 0.4), 0.5, 0.1)
    uncertain = dataclasses.replace(ARCH, orientation_spread=spread)
    factors = zone_factors(uncertain, ControllerConfig(zone_ramp=0.0, spread_zone_factor=0.6))
    assert (factors[spread > 0.35] == 0.6).all() and factors[100] == 1.0
    # Overlapping zones: the slowest wins.
    overlapping = dataclasses.replace(ARCH, orientation_spread=np.where(s < 0.2, 0.5, 0.0))
    assert zone_factors(overlapping, ControllerConfig(zone_ramp=0.0, spread_zone_factor=0.6))[0] == 0.5


def test_zone_edges_ramp_smoothly():
    factors = zone_factors(ARCH, ControllerConfig(zone_ramp=0.03))
    assert factors[0] == 0.5 and factors[100] == 1.0
    steps = np.diff(factors)
    assert np.abs(steps).max() <= 0.5 / (0.03 / ARCH.spacing) * 1.2
    assert (steps[:100] >= 0.0).all() and (steps[100:] <= 0.0).all()


PROFILE = ProgressProfile(BULGE, ControllerConfig())


@settings(max_examples=100)
@given(st.floats(0.0, float(BULGE.length)))
def test_nominal_arc_length_and_arc_length_are_inverse(arc):
    assert PROFILE.arc_length_at(PROFILE.nominal_at(arc)) == pytest.approx(arc, abs=1e-12)
    expected = np.interp(arc, BULGE.s, PROFILE.factors)
    assert PROFILE.factor_at(arc) == pytest.approx(expected, abs=1e-12)


def test_nominal_length_is_the_integral_of_the_inverse_factor():
    fine = np.linspace(0.0, BULGE.length, 200001)
    integral = np.trapezoid(1.0 / np.interp(fine, BULGE.s, PROFILE.factors), fine)
    assert PROFILE.nominal_length == pytest.approx(integral, rel=1e-8)
    assert PROFILE.arc_length_at(-1.0) == 0.0 and PROFILE.arc_length_at(1e3) == BULGE.length


@pytest.mark.parametrize("hz", [10, 100, 1000])
def test_traversal_time_with_slow_zones_is_the_same_at_every_rate(hz):
    controller = make(BULGE)
    controller.tick(0.0, Intent(start=True))
    slowest = 1.0
    for _ in range(int(60 * hz)):
        command = controller.tick(1.0 / hz)
        if command.state == "at_end":
            break
        slowest = min(slowest, command.speed / 0.06)
    expected = PROFILE.nominal_length / 0.06
    assert expected - 1e-9 <= controller.time < expected + 1.0 / hz + 1e-9
    assert slowest == pytest.approx(0.5, abs=0.01)


def test_speed_in_a_zone_follows_the_factor_at_s():
    controller = make(BULGE)
    controller.tick(0.01, Intent(start=True))
    for _ in range(8):
        command = run(controller, 1.0, 100)
        assert command.speed == pytest.approx(0.06 * PROFILE.factor_at(command.s), rel=1e-12)
    # The arc length moved in one tick matches the speed there.
    before = controller.tick(0.001)
    after = controller.tick(0.001)
    assert (after.s - before.s) / 0.001 == pytest.approx(after.speed, rel=1e-3)
