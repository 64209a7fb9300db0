"""A surrogate search for expensive, noisy losses: a Latin hypercube, then a fitted linear model.

The calibration's loss (:mod:`canalsa.evaluation.calibration`) is a sum of squared errors of a
few simulated statistics (means and SDs of the paper's measures), each costing minutes of
simulation per point and none of them smooth. :func:`surrogate_search` spends a small budget
well:

1. **Design.** The start point, then a Latin hypercube (:class:`scipy.stats.qmc.LatinHypercube`,
   seeded) over the box of the (logarithms of the) parameters.
2. **Surrogate.** Every statistic the loss is made of is fitted, over all points evaluated so
   far, by a linear model in the parameters (ridge-regularised least squares, so that it is
   defined with fewer points than parameters);
   the loss of the predicted statistics is minimised over the box (L-BFGS-B from the best point
   evaluated and from the box's centre).
3. **Refine.** The minimiser is evaluated, added, the models refitted; ``refinements`` times.

The best point is the one with the lowest *evaluated* loss, never a prediction. The search is
deterministic for its seed; it knows nothing about canalsa (plain arrays in, plain arrays out).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError

__all__ = ["LinearSurrogate", "design_points", "refinement_steps", "surrogate_search"]

#: Ridge penalty of the linear models, relative to the number of points (on standardised inputs).
RIDGE = 1e-3


@dataclass(frozen=True)
class LinearSurrogate:
    """Linear models ``y_j ≈ a_j + b_jᵀ x`` of several statistics, fitted together.

    Attributes
    ----------
    center, scale : ndarray, shape (D,)
        Standardisation of the inputs.
    coefficients : ndarray, shape (D + 1, M)
        Intercepts (first row) and slopes of the M statistics.
    """

    center: np.ndarray
    scale: np.ndarray
    coefficients: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray, y: np.ndarray, ridge: float = RIDGE) -> "LinearSurrogate":
        """Fit on points ``x`` (N, D) and statistics ``y`` (N, M); the intercepts are not penalised.

        Raises
        ------
        ConfigError
            With fewer than two points, or shapes that do not match.
        """
        x, y = np.atleast_2d(np.asarray(x, dtype=float)), np.asarray(y, dtype=float)
        if y.ndim == 1:
            y = y[:, None]
        if len(x) < 2 or len(x) != len(y) or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ConfigError(f"{len(x)} points for {len(y)} rows of statistics", "LinearSurrogate.fit",
                              "Fit on two or more finite points, one row of statistics each")  # fmt: skip
        center = x.mean(axis=0)
        scale = np.where(x.std(axis=0) > 0.0, x.std(axis=0), 1.0)
        design = np.column_stack([np.ones(len(x)), (x - center) / scale])
        penalty = ridge * len(x) * np.eye(design.shape[1])
        penalty[0, 0] = 0.0
        coefficients = np.linalg.solve(design.T @ design + penalty, design.T @ y)
        return cls(center, scale, coefficients)

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Predicted statistics at points ``x`` (N, D) or (D,): shape (N, M) or (M,)."""
        x = np.asarray(x, dtype=float)
        rows = np.atleast_2d(x)
        values = np.column_stack([np.ones(len(rows)), (rows - self.center) / self.scale]) @ self.coefficients
        return values[0] if x.ndim == 1 else values


def refinement_steps(evaluations: int, refinements: int = 2) -> int:
    """Surrogate steps of a budget of ``evaluations``: ``refinements``, once the design has 3 points."""
    return max(0, min(refinements, evaluations - 3))


def design_points(start: np.ndarray, lower: np.ndarray, upper: np.ndarray, count: int, seed: int) -> np.ndarray:
    """The start point, then ``count - 1`` points of a seeded Latin hypercube in the box, (count, D)."""
    from scipy.stats import qmc

    start = np.asarray(start, dtype=float)
    if count <= 1:
        return start[None]
    cube = qmc.LatinHypercube(d=len(start), seed=seed).random(count - 1)
    return np.vstack([start, qmc.scale(cube, lower, upper)])


def surrogate_search(
    evaluate: Callable[[np.ndarray], np.ndarray],
    loss: Callable[[np.ndarray], float],
    start: Sequence[float],
    lower: Sequence[float],
    upper: Sequence[float],
    evaluations: int,
    refinements: int = 2,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Minimise ``loss(evaluate(x))`` over the box ``lower <= x <= upper`` with a small budget.

    Parameters
    ----------
    evaluate : callable
        ``x`` (D,) -> the statistics the loss is made of, (M,) (the expensive part).
    loss : callable
        Statistics (M,) -> loss (cheap; also applied to predicted statistics).
    start, lower, upper : sequence of float, length D
        The first point and the box.
    evaluations : int
        Points evaluated in all, >= 1: ``evaluations - refinements`` in the design, the rest at
        the surrogate's minima (fewer refinements when the budget is small).
    refinements : int
        Surrogate steps after the design.
    seed : int
        Seed of the Latin hypercube.

    Returns
    -------
    points : ndarray, shape (N, D)
        Every point evaluated, in order.
    statistics : ndarray, shape (N, M)
    losses : ndarray, shape (N,)
    """
    from scipy.optimize import minimize

    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    start = np.clip(np.asarray(start, dtype=float), lower, upper)
    if isinstance(evaluations, bool) or not isinstance(evaluations, int) or evaluations < 1:
        raise ConfigError(f"evaluations = {evaluations!r}", "surrogate_search", "Use a positive budget, e.g. 10")
    steps = refinement_steps(evaluations, refinements)
    points = list(design_points(start, lower, upper, evaluations - steps, seed))
    statistics = [np.asarray(evaluate(x), dtype=float) for x in points]
    for _ in range(steps):
        surrogate = LinearSurrogate.fit(np.array(points), np.array(statistics))
        best = points[int(np.argmin([loss(s) for s in statistics]))]
        candidates = []
        for x0 in (best, 0.5 * (lower + upper)):
            found = minimize(lambda x: loss(surrogate.predict(x)), x0, method="L-BFGS-B", bounds=list(zip(lower, upper)))
            candidates.append((float(found.fun), np.clip(found.x, lower, upper)))
        proposal = min(candidates, key=lambda c: c[0])[1]
        if min(np.abs(proposal - p).max() for p in points) < 1e-3:  # nothing new: look elsewhere
            proposal = design_points(start, lower, upper, 2, seed + len(points))[1]
        points.append(proposal)
        statistics.append(np.asarray(evaluate(proposal), dtype=float))
    losses = np.array([loss(s) for s in statistics])
    return np.array(points), np.array(statistics), losses
