"""The calibration's report: the search, the fitted GeoSACS column, the predicted "ours" column.

:func:`write_calibration` writes into one folder ``calibration.md`` (the evaluations of the
search, the fitted population, the paper's GeoSACS column beside the fit, and the paper's "ours"
column beside the prediction with the prediction errors), ``fit_results.csv`` (the best
evaluation's episodes) and ``prediction_results.csv`` (every episode of the prediction run).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .calibration import KNOBS, Calibration, calibration_loss, prediction_errors
from .report import write_results_csv
from .simulated_study import EpisodeResult

__all__ = ["errors_markdown", "write_calibration"]

_NAMES = {"completion_time": "completion time (s)", "correction_time": "correction time (s, polled as GeoSACS)"}
_SUCCESS = {"relocation": "objects placed (of 3)", "laundry": "laundry score (of 10)"}


def errors_markdown(results: Sequence[EpisodeResult], condition: str) -> str:
    """Paper vs simulation for ``condition``: mean ± SD of both, error, relative error, z."""
    lines = [
        "| task | measure | paper | simulated | error | relative | error / paper SD |",
        "|---|---|---|---|---|---|---|",
    ]
    for (task, measure), row in prediction_errors(results, condition).items():
        label = _SUCCESS[task] if measure == "success" else _NAMES[measure]
        lines.append(
            f"| {task} | {label} | {row['paper_mean']:.2f} ± {row['paper_sd']:.2f} | {row['mean']:.2f} ± {row['sd']:.2f} "
            f"| {row['error']:+.2f} | {100 * row['relative_error']:+.0f} % | {row['z']:+.2f} |"
        )
    return "\n".join(lines)


def write_calibration(fit: Calibration, prediction: Sequence[EpisodeResult], out: str | Path, seconds: float) -> Path:
    """Write the calibration's files into ``out``; returns the path of ``calibration.md``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_results_csv(fit.best.results, out / "fit_results.csv")
    write_results_csv(prediction, out / "prediction_results.csv")
    config = fit.config
    search = ["| # | " + " | ".join(KNOBS) + " | loss |", "|---|" + "---|" * (len(KNOBS) + 1)]
    for k, evaluation in enumerate(fit.evaluations, start=1):
        knobs = evaluation.population.knobs()
        search.append(f"| {k} | " + " | ".join(f"{knobs[name]:.3g}" for name in KNOBS) + f" | {evaluation.loss:.3f} |")
    best = fit.population.knobs()
    ours_loss = calibration_loss(prediction, "ours")
    text = [
        "# Calibration of the simulated participants on the paper",
        "",
        f"{config.participants} simulated participants ({config.user_model} user model, seed {config.seed}), "
        f"tasks {', '.join(config.tasks)}, the paper's seats and 480 s limit; {len(fit.evaluations)} loss "
        f"evaluations of the `geosacs` condition ({fit.method}), {seconds:.0f} s in all.",
        "",
        "## Search",
        "",
        *search,
        "",
        "Fitted knobs: " + ", ".join(f"`{k}` = {v:.3g}" for k, v in best.items()) + f" (loss {fit.best.loss:.3f}).",
        "",
        "## Fitted: `geosacs` against the paper's GeoSACS column",
        "",
        errors_markdown(fit.best.results, "geosacs"),
        "",
        "## Predicted: `ours` against the paper's \"ours\" column (not fitted)",
        "",
        errors_markdown(prediction, "ours"),
        "",
        f"Loss of the prediction on the paper's \"ours\" column: {ours_loss:.3f} (same formula as the fit's).",
        "",
    ]
    path = out / "calibration.md"
    path.write_text("\n".join(text), encoding="utf-8")
    return path
