"""Calibrate, then predict: fit the simulated participants on the paper's GeoSACS column.

The honest test of the simulation is to fit it on one column of the paper's Table I and judge it
on the other. :func:`calibrate` searches the seven knobs of a :class:`~canalsa.users.Population`
(reaction, noise, trial and error, learning, pause, spread, care) so that the ``geosacs`` condition of a small study
matches the paper's GeoSACS column (:data:`~canalsa.evaluation.paper.PAPER_TABLE_I`): means and
SDs of completion and correction time, objects placed and laundry score. :func:`predict` then
runs ``ours`` with the same participants (same seed, same population) and compares it with the
paper's "ours" column, which the fit never saw.

**Loss.** For every ``(task, measure)`` of the paper's table, with ``m, s`` the paper's mean and
SD and ``m', s'`` the simulation's,

    ((m' - m) / s)^2 + SD_WEIGHT ((s' - s) / s)^2,

summed: errors in units of the paper's spread (a measure with SD 0 uses 5 % of its mean, at
least 0.1).

**Search.** Over the logarithms of the knobs, within :data:`KNOB_BOUNDS`, with a budget of loss
evaluations: by default a **surrogate search** (:func:`canalsa.evaluation.surrogate.surrogate_search`:
the start point and a Latin hypercube, then linear models of the twelve statistics the loss is
made of, whose predicted loss is minimised and the minimiser evaluated, for a third of the
budget); or Nelder-Mead
(:func:`scipy.optimize.minimize`); or a given list of candidate populations (a grid). Every
evaluation runs the ``geosacs`` episodes of a small study (few participants, the tasks of the
paper's table) in ``jobs`` processes, with **common random numbers**: the same participants
(the population stretches the same draws), layouts and noise at every candidate, so that the
differences between candidates come from the knobs. The simulation is deterministic for a seed,
so the loss is too, but it is not smooth (a participant finishing a plan or not moves the means
in steps), which is why the surrogate is linear and the best point is an evaluated one.
``docs/evaluation.md`` reports the fitted preset.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..users import KNOB_NAMES, Population
from .paper import PAPER_MEASURES, PAPER_TABLE_I, PaperValue, simulated_value
from .simulated_study import EpisodeResult, StudyConfig, run_study, study_design

__all__ = ["SD_WEIGHT", "KNOBS", "KNOB_BOUNDS", "METHODS", "Evaluation", "Calibration", "calibration_loss",
           "paper_statistics", "statistics_loss", "calibrate", "predict", "prediction_errors"]  # fmt: skip

#: Weight of the SD errors in the loss, relative to the mean errors.
SD_WEIGHT = 0.5

#: The knobs fitted, in order.
KNOBS = KNOB_NAMES

#: The box of the search: ``knob -> (smallest, largest factor)``.
KNOB_BOUNDS: dict[str, tuple[float, float]] = {
    "reaction": (0.5, 3.0),
    "noise": (0.5, 3.0),
    "trial_and_error": (0.25, 4.0),
    "learning": (0.25, 4.0),
    "pause": (0.5, 12.0),
    "spread": (0.5, 2.5),
    "care": (0.5, 6.0),
}

#: Search methods of :func:`calibrate` (a grid is chosen by giving candidates).
METHODS = ("surrogate", "nelder-mead")


def _scale(paper: PaperValue) -> float:
    return paper.sd if paper.sd > 0.0 else max(0.05 * abs(paper.mean), 0.1)


def paper_statistics(results: Sequence[EpisodeResult], condition: str = "geosacs") -> np.ndarray:
    """Mean and SD of every ``(task, measure)`` of the paper's table: shape (2 x 6,), NaN where not simulated.

    In the order of :data:`~canalsa.evaluation.paper.PAPER_MEASURES`, mean then SD of each.
    """
    values = []
    for task, measure in PAPER_MEASURES:
        simulated = simulated_value(results, task, measure, condition)
        values += [math.nan, math.nan] if simulated is None else [simulated.mean, simulated.sd]
    return np.array(values)


def statistics_loss(statistics: np.ndarray, condition: str = "geosacs") -> float:
    """The loss (module docstring) of :func:`paper_statistics` (or predicted ones) against the paper.

    NaN statistics (tasks not simulated) are left out; a predicted SD below 0 counts as 0.

    Raises
    ------
    ConfigError
        If every statistic is NaN (no task of the paper's table was simulated in ``condition``).
    """
    total, terms = 0.0, 0
    for k, (task, measure) in enumerate(PAPER_MEASURES):
        mean, sd = statistics[2 * k], max(float(statistics[2 * k + 1]), 0.0)
        if math.isnan(mean):
            continue
        paper = PAPER_TABLE_I[task, measure][condition]
        scale = _scale(paper)
        total += ((mean - paper.mean) / scale) ** 2 + SD_WEIGHT * ((sd - paper.sd) / scale) ** 2
        terms += 1
    if not terms:
        raise ConfigError(f"no result of {condition!r} on relocation or laundry", "calibration_loss",
                          "Simulate the paper's tasks (relocation, laundry) in that condition")  # fmt: skip
    return total


def calibration_loss(results: Sequence[EpisodeResult], condition: str = "geosacs") -> float:
    """The loss of ``condition``'s results against the paper's column (module docstring).

    Raises
    ------
    ConfigError
        If no task of the paper's table was simulated in ``condition``.
    """
    return statistics_loss(paper_statistics(results, condition), condition)


def prediction_errors(results: Sequence[EpisodeResult], condition: str) -> dict[tuple[str, str], dict[str, float]]:
    """Per ``(task, measure)`` of the paper: simulated and paper mean and SD, and the errors.

    Returns
    -------
    dict
        ``{(task, measure): {"paper_mean", "paper_sd", "mean", "sd", "error", "relative_error",
        "z"}}``: ``error = mean - paper_mean``, ``relative_error = error / paper_mean``, ``z =
        error / paper_sd`` (the loss's scale when the SD is 0).
    """
    rows = {}
    for task, measure in PAPER_MEASURES:
        simulated = simulated_value(results, task, measure, condition)
        if simulated is None:
            continue
        paper = PAPER_TABLE_I[task, measure][condition]
        error = simulated.mean - paper.mean
        rows[task, measure] = {
            "paper_mean": paper.mean, "paper_sd": paper.sd, "mean": simulated.mean, "sd": simulated.sd,
            "error": error, "relative_error": error / paper.mean if paper.mean else math.nan,
            "z": error / _scale(paper),
        }  # fmt: skip
    return rows


@dataclass(frozen=True)
class Evaluation:
    """One loss evaluation of the search: the knobs tried, the loss, the results."""

    population: Population
    loss: float
    results: tuple[EpisodeResult, ...]


@dataclass(frozen=True)
class Calibration:
    """The outcome of :func:`calibrate`.

    Attributes
    ----------
    best : Evaluation
        The evaluation with the lowest loss.
    evaluations : tuple of Evaluation
        Every evaluation, in the order run.
    config : StudyConfig
        The study the loss was evaluated on (``population`` is the default's).
    method : str
        How the evaluations were chosen (Nelder-Mead or a grid).
    """

    best: Evaluation
    evaluations: tuple[Evaluation, ...]
    config: StudyConfig
    method: str = "Nelder–Mead over the log of the knobs"
    """How the evaluations were chosen."""

    @property
    def population(self) -> Population:
        """The fitted population."""
        return self.best.population


_LOWER = np.log([KNOB_BOUNDS[k][0] for k in KNOBS])
_UPPER = np.log([KNOB_BOUNDS[k][1] for k in KNOBS])


def _population(log_knobs: np.ndarray, name: str) -> Population:
    bounded = np.clip(log_knobs, _LOWER, _UPPER)
    return Population(name, **{k: float(round(math.exp(v), 3)) for k, v in zip(KNOBS, bounded)})


def _geosacs_specs(config: StudyConfig, population: Population):
    study = dataclasses.replace(config, population=population)
    return [spec for spec in study_design(study) if spec.condition == "geosacs"]


def calibrate(
    config: StudyConfig,
    evaluations: int = 10,
    jobs: int = 1,
    start: Population | None = None,
    name: str = "calibrated",
    on_evaluation: Callable[[Evaluation], None] | None = None,
    candidates: Sequence[Population] | None = None,
    method: str = "surrogate",
    seed: int = 0,
) -> Calibration:
    """Fit the population's knobs so that ``geosacs`` matches the paper's GeoSACS column.

    Parameters
    ----------
    config : StudyConfig
        The study whose ``geosacs`` episodes are run at each evaluation (it must include
        ``geosacs``; use few participants and the paper's tasks, relocation and laundry).
    evaluations : int
        Budget of loss evaluations (each runs ``participants x tasks`` episodes), >= 1.
    jobs : int
        Processes per evaluation.
    start : Population, optional
        Starting knobs, the first point evaluated (default: all 1).
    name : str
        Name of the fitted population.
    on_evaluation : callable, optional
        Called with each :class:`Evaluation` as it is done.
    candidates : sequence of Population, optional
        Evaluate these (a grid) instead of searching; ``evaluations``, ``start`` and ``method``
        are unused.
    method : str
        ``"surrogate"`` (Latin hypercube, then linear surrogates for a third of the budget, at
        least 2 steps: the module docstring) or
        ``"nelder-mead"`` (:data:`METHODS`).
    seed : int
        Seed of the search's own draws (the Latin hypercube), not of the participants.

    Raises
    ------
    ConfigError
        If ``config`` has no ``geosacs`` condition, the budget is not a positive integer or the
        method is unknown.
    """
    if "geosacs" not in config.conditions:
        raise ConfigError("the study has no geosacs condition", "calibrate", "Calibrate on the paper's conditions")
    if isinstance(evaluations, bool) or not isinstance(evaluations, int) or evaluations < 1:
        raise ConfigError(f"evaluations = {evaluations!r}", "calibrate", "Use a positive budget, e.g. 10")
    if method not in METHODS:
        raise ConfigError(f"unknown search method {method!r}", "calibrate", f"Use one of {list(METHODS)}")
    done: list[Evaluation] = []
    seen: dict[tuple[float, ...], Evaluation] = {}

    def evaluate(log_knobs: np.ndarray) -> Evaluation:
        population = _population(log_knobs, name)
        key = tuple(population.knobs().values())
        if key not in seen:
            results = tuple(run_study(_geosacs_specs(config, population), jobs=jobs))
            seen[key] = evaluation = Evaluation(population, calibration_loss(results), results)
            done.append(evaluation)
            if on_evaluation is not None:
                on_evaluation(evaluation)
        return seen[key]

    def loss(log_knobs: np.ndarray) -> float:
        if len(done) >= evaluations and tuple(_population(log_knobs, name).knobs().values()) not in seen:
            return math.inf  # over budget: Nelder-Mead stops at maxfev anyway
        return evaluate(log_knobs).loss

    if candidates:
        for candidate in candidates:
            evaluate(np.log([getattr(candidate, k) for k in KNOBS]))
        return Calibration(min(done, key=lambda e: e.loss), tuple(done), config, f"a grid of {len(done)} candidates")
    first = start or Population(name)
    x0 = np.clip(np.log([getattr(first, k) for k in KNOBS]), _LOWER, _UPPER)
    if method == "surrogate":
        from .surrogate import refinement_steps, surrogate_search

        steps = refinement_steps(evaluations, max(2, evaluations // 3))
        surrogate_search(lambda x: paper_statistics(evaluate(x).results), statistics_loss, x0, _LOWER, _UPPER,
                         evaluations, refinements=steps, seed=seed)  # fmt: skip
        label = (f"surrogate search: the start point, a Latin hypercube of {evaluations - steps - 1} points, "
                 f"then {steps} steps of a linear surrogate")  # fmt: skip
    else:
        from scipy.optimize import minimize

        simplex = np.vstack([x0] + [x0 + math.log(2.0) * np.eye(len(KNOBS))[k] for k in range(len(KNOBS))])
        if evaluations > 1:
            minimize(loss, x0, method="Nelder-Mead",
                     options={"maxfev": evaluations, "initial_simplex": simplex, "xatol": 0.05, "fatol": 0.05})  # fmt: skip
        else:
            loss(x0)
        label = "Nelder–Mead over the log of the knobs"
    best = min(done, key=lambda e: e.loss)
    return Calibration(best, tuple(done), config, label)


def predict(
    config: StudyConfig, population: Population, jobs: int = 1, fitted: Sequence[EpisodeResult] = ()
) -> list[EpisodeResult]:
    """Run every condition of ``config`` with ``population``'s participants (the prediction).

    The participants, their layouts and their noise are those of the calibration when
    ``config`` has the same seed and participants; the ``ours`` results are the prediction to
    hold against the paper's "ours" column (:func:`prediction_errors`). Episodes whose spec is
    among ``fitted`` (the best evaluation's results) are not run again: they are reused.
    """
    known = {result.spec: result for result in fitted}
    specs = study_design(dataclasses.replace(config, population=population))
    ran = iter(run_study([spec for spec in specs if spec not in known], jobs=jobs))
    return [known[spec] if spec in known else next(ran) for spec in specs]
