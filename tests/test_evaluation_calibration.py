"""Calibrate, then predict: the loss against the paper, the search and the report."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from canalsa.errors import ConfigError
from canalsa.evaluation import StudyConfig
from canalsa.evaluation.calibration import SD_WEIGHT, calibrate, calibration_loss, predict, prediction_errors
from canalsa.evaluation.calibration_report import write_calibration
from canalsa.users import POPULATIONS, Population


def _result(task, condition, **measures):
    return SimpleNamespace(spec=SimpleNamespace(task=task, condition=condition), measures=SimpleNamespace(**measures))


def test_loss_is_zero_on_the_papers_numbers_and_counts_in_paper_sds():
    # two participants whose mean and SD (ddof 1) are the paper's relocation GeoSACS numbers
    half = 71.05 / 2**0.5  # the SD (ddof 1) of (m - h, m + h) is h sqrt(2)
    exact = [
        _result("relocation", "geosacs", completion_time=259.02 - half, polled_correction_time=69.29 - 52.94 / 2**0.5,
                success=2.55 - 0.58 / 2**0.5),
        _result("relocation", "geosacs", completion_time=259.02 + half, polled_correction_time=69.29 + 52.94 / 2**0.5,
                success=2.55 + 0.58 / 2**0.5),
    ]  # fmt: skip
    assert calibration_loss(exact) == pytest.approx(0.0, abs=1e-18)
    shifted = [_result("relocation", "geosacs", completion_time=r.measures.completion_time + 71.05,
                       polled_correction_time=r.measures.polled_correction_time, success=r.measures.success) for r in exact]  # fmt: skip
    assert calibration_loss(shifted) == pytest.approx(1.0)  # one paper SD off on one measure
    errors = prediction_errors(shifted, "geosacs")
    assert errors["relocation", "completion_time"]["z"] == pytest.approx(1.0)
    assert errors["relocation", "completion_time"]["relative_error"] == pytest.approx(71.05 / 259.02)
    constant = [_result("relocation", "ours", completion_time=220.45, polled_correction_time=54.70, success=3.0)] * 2
    assert calibration_loss(constant, "ours") == pytest.approx(SD_WEIGHT * ((36.60 / 36.60) ** 2 + 1.0))
    with pytest.raises(ConfigError, match="relocation or laundry"):
        calibration_loss([_result("painting", "geosacs", completion_time=1.0)])


def test_calibrate_searches_within_its_budget_and_predicts_with_the_same_participants(tmp_path):
    config = StudyConfig(tasks=("relocation",), participants=1, time_limit=6.0)
    seen = []
    fit = calibrate(config, evaluations=2, on_evaluation=seen.append, name="tiny")
    assert len(fit.evaluations) == 2 == len(seen)
    assert fit.best.loss == min(e.loss for e in fit.evaluations)
    assert fit.evaluations[0].population.knobs() == Population("x").knobs()  # starts at the default ranges
    assert fit.evaluations[1].population.knobs() != fit.evaluations[0].population.knobs()
    assert {r.spec.condition for e in fit.evaluations for r in e.results} == {"geosacs"}
    # common random numbers: the same people (stretched), layouts and noise at every candidate
    first, second = ([(r.spec.participant.number, r.spec.participant.seed, r.spec.participant.guess_sign,
                       r.spec.layout_seed, r.spec.task) for r in e.results] for e in fit.evaluations)  # fmt: skip
    assert first == second
    assert "Latin hypercube" in fit.method
    prediction = predict(config, fit.population)
    assert {r.spec.condition for r in prediction} == {"geosacs", "ours"}
    fitted = next(r for r in prediction if r.spec.condition == "geosacs")
    assert fitted.spec.participant == fit.best.results[0].spec.participant  # the same person
    path = write_calibration(fit, prediction, tmp_path, 1.0)
    text = path.read_text()
    assert "## Predicted: `ours` against the paper's \"ours\" column (not fitted)" in text
    assert "| relocation | completion time (s) | 220.45 ± 36.60 |" in text
    assert (tmp_path / "prediction_results.csv").is_file()
    with pytest.raises(ConfigError, match="no geosacs"):
        calibrate(StudyConfig(conditions=("ours", "view-aligned")), evaluations=1)
    with pytest.raises(ConfigError, match="search method"):
        calibrate(config, evaluations=1, method="annealing")


def test_statistics_loss_matches_the_loss_of_the_results_and_skips_tasks_not_simulated():
    from canalsa.evaluation.calibration import paper_statistics, statistics_loss

    results = [_result("relocation", "geosacs", completion_time=t, polled_correction_time=c, success=s)
               for t, c, s in ((200.0, 50.0, 2.0), (300.0, 90.0, 3.0))]  # fmt: skip
    statistics = paper_statistics(results)
    assert statistics.shape == (12,) and np.isnan(statistics[6:]).all()
    assert statistics[0] == pytest.approx(250.0) and statistics[1] == pytest.approx(np.std([200.0, 300.0], ddof=1))
    assert statistics_loss(statistics) == pytest.approx(calibration_loss(results))
    negative = statistics.copy()
    negative[1] = -5.0  # a surrogate may predict a negative SD: it counts as 0
    zero = statistics.copy()
    zero[1] = 0.0
    assert statistics_loss(negative) == pytest.approx(statistics_loss(zero))


def test_the_fitted_preset_is_named():
    assert "paper-geosacs-fit" in POPULATIONS
    assert StudyConfig(population="paper-geosacs-fit").population == "paper-geosacs-fit"


def test_the_search_can_start_at_a_preset_or_at_given_knobs():
    from canalsa.evaluation.cli import _start_of

    assert _start_of("paper-geosacs-fit") is POPULATIONS["paper-geosacs-fit"]
    knobs = _start_of("1/2/1/1/1/1/3").knobs()
    assert knobs["noise"] == 2.0 and knobs["care"] == 3.0
    with pytest.raises(ConfigError, match="--start"):
        _start_of("1/1/1/1/1/1")  # six knobs: care is missing
