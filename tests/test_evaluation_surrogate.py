"""The surrogate search of the calibration: linear models, the design, and the search itself."""

from __future__ import annotations

import numpy as np
import pytest

from canalsa.errors import ConfigError
from canalsa.evaluation.surrogate import LinearSurrogate, design_points, refinement_steps, surrogate_search


def test_linear_surrogate_recovers_a_linear_map_and_predicts_one_or_many_points():
    rng = np.random.default_rng(0)
    x = rng.uniform(-1.0, 1.0, (12, 3))
    truth = np.array([[2.0, -1.0], [0.5, 0.0], [0.0, 3.0]])
    y = x @ truth + np.array([1.0, -2.0])
    model = LinearSurrogate.fit(x, y, ridge=0.0)
    np.testing.assert_allclose(model.predict(x), y, atol=1e-9)
    np.testing.assert_allclose(model.predict(np.zeros(3)), [1.0, -2.0], atol=1e-9)
    assert model.predict(x[:4]).shape == (4, 2)


def test_linear_surrogate_is_defined_with_fewer_points_than_parameters_and_refuses_one():
    model = LinearSurrogate.fit(np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0]]), np.array([[0.0], [2.0]]))
    assert np.all(np.isfinite(model.predict(np.array([0.5, 0.5, 0.0]))))
    with pytest.raises(ConfigError, match="two or more"):
        LinearSurrogate.fit(np.zeros((1, 2)), np.zeros((1, 1)))


def test_design_starts_at_the_start_point_and_fills_the_box_reproducibly():
    lower, upper = np.array([-1.0, 0.0]), np.array([1.0, 2.0])
    points = design_points(np.array([0.0, 1.0]), lower, upper, 9, seed=3)
    assert points.shape == (9, 2)
    np.testing.assert_array_equal(points[0], [0.0, 1.0])
    assert np.all((points >= lower) & (points <= upper))
    # a Latin hypercube: one point in each eighth of each axis
    for axis in range(2):
        cells = np.floor((points[1:, axis] - lower[axis]) / (upper[axis] - lower[axis]) * 8).astype(int)
        assert sorted(cells) == list(range(8))
    np.testing.assert_array_equal(points, design_points(np.array([0.0, 1.0]), lower, upper, 9, seed=3))
    assert refinement_steps(10) == 2 and refinement_steps(3) == 0 and refinement_steps(4) == 1


def test_search_finds_the_minimum_of_a_loss_of_linear_statistics_within_its_budget():
    # statistics linear in x (as the surrogate assumes), loss quadratic in them: minimum at (0.3, -0.2)
    target = np.array([0.3, -0.2])
    calls = []

    def evaluate(x):
        calls.append(np.array(x))
        return np.array([x[0] - target[0], 2.0 * (x[1] - target[1]), x[0] + x[1]])

    def loss(statistics):
        return float(statistics[0] ** 2 + statistics[1] ** 2)

    points, statistics, losses = surrogate_search(evaluate, loss, [0.9, 0.9], [-1.0, -1.0], [1.0, 1.0], 7, seed=1)
    assert len(calls) == 7 == len(points) == len(losses)
    np.testing.assert_array_equal(points[0], [0.9, 0.9])
    best = points[np.argmin(losses)]
    assert np.linalg.norm(best - target) < 1e-3  # a surrogate step lands on it; the design alone does not
    assert min(losses[:5]) > 1e-4
    with pytest.raises(ConfigError, match="positive budget"):
        surrogate_search(evaluate, loss, [0.0, 0.0], [-1.0, -1.0], [1.0, 1.0], 0)
