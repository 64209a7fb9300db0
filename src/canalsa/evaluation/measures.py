"""The measures of one simulated study episode.

=========================  ====================================================================
measure                    definition
=========================  ====================================================================
``completion_time``        the task time, as the paper measured it: ``start`` to ``stop`` (the
                           participant presses stop when their plan is done), capped at the time
                           limit (:meth:`canalsa.control.SessionLog.summary`); the limit when the
                           task was not stopped in time, s
``completed``              1 when the task was stopped within the time limit, else 0
``correction_time``        total time the stick was held (the session log's corrections), s
``correction_share``       ``correction_time`` over the time from ``start`` to the end, in [0, 1]
``success``                relocation: cubes on target zones (0-3); laundry: the task's score
                           (2 per garment in the drum, 1 hanging at the door, 0-10); painting:
                           Dice similarity of the painting to the participant's intended
                           drawing (:func:`dice_similarity`, 0-1)
``wrong_direction_time``   time the stick moved the robot more than 90 degrees away from where
                           the participant wanted it to go, s (:class:`WrongDirectionMeter`)
``excursions``             times a correction took the tool out of the canal
=========================  ====================================================================

Also recorded: ``polled_correction_time`` (the correction time as the GeoSACS authors' node
counted it, with its 0.2 s correction loop, :mod:`canalsa.study.correction_polling`: what the
paper's Table I reports, and what :mod:`canalsa.evaluation.paper` compares it with), ``first_arrival_s`` (``start`` to the first arrival at the far end of the canal,
the time limit if never), ``task_score`` (the task's own score; painting: colours on the sheet),
``corrections``, ``notices`` (times the participant noticed a wrong direction), ``presses``,
``failed_grasps``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..control import Command, ControllerState, Intent
from ..study.session_measures import SessionSummary
from ..users import SimulatedUser

__all__ = [
    "MEASURES",
    "RECORDED",
    "EpisodeMeasures",
    "WrongDirectionMeter",
    "dice_similarity",
    "episode_measures",
]

#: The study's measures, in the order of the report.
MEASURES = (
    "completion_time",
    "completed",
    "correction_time",
    "correction_share",
    "success",
    "wrong_direction_time",
    "excursions",
)

#: Further per-episode counts written to the results.
RECORDED = ("polled_correction_time", "first_arrival_s", "task_score", "corrections", "notices", "presses", "failed_grasps")


@dataclass(frozen=True)
class EpisodeMeasures:
    """The measures of one episode (see the module docstring for their definitions)."""

    completion_time: float
    completed: int
    correction_time: float
    correction_share: float
    success: float
    wrong_direction_time: float
    excursions: int
    polled_correction_time: float
    first_arrival_s: float
    task_score: float
    corrections: int
    notices: int
    presses: int
    failed_grasps: int

    def as_dict(self) -> dict[str, float]:
        """Measure name to value."""
        return asdict(self)


class WrongDirectionMeter:
    """An input source that passes a simulated user's intents on and times wrong-direction pushes.

    On every tick where the stick is pushed, the robot is correcting and the user wants the
    tool to go somewhere (:attr:`SimulatedUser.wanted`), the direction the stick drives
    (``command.mapped_axes.displacement(jx, jy)``) is compared with the wanted one; the tick's
    ``dt`` counts as wrong when the angle exceeds 90 degrees (negative dot product).

    Parameters
    ----------
    user : SimulatedUser
    dt : float
        Control period, s.

    Attributes
    ----------
    wrong_time : float
        Seconds of wrong-direction pushes so far.
    """

    def __init__(self, user: SimulatedUser, dt: float):
        self.user = user
        self.dt = float(dt)
        self.wrong_time = 0.0
        self._stick = (0.0, 0.0)
        self._wanted: np.ndarray | None = None

    def poll(self, now: float) -> Intent:
        intent = self.user.poll(now)
        self._stick = intent.stick
        self._wanted = self.user.wanted
        return intent

    def observe(self, command: Command) -> None:
        jx, jy = self._stick
        if (jx or jy) and self._wanted is not None and command.state is ControllerState.CORRECTING:
            if float(command.mapped_axes.displacement(jx, jy) @ self._wanted) < 0.0:
                self.wrong_time += self.dt
        self.user.observe(command)


def dice_similarity(painted: np.ndarray, intended: np.ndarray) -> float:
    """Colour-aware Dice similarity of two label rasters (colour index per pixel, -1 blank).

    ``2 * sum_c |P_c & I_c| / (|P| + |I|)``: 1 when the painting is the intended drawing in the
    intended colours, 0 when they share no pixel of the same colour.

    Parameters
    ----------
    painted, intended : ndarray of int, shape (H, W)

    Returns
    -------
    float
        In [0, 1]; 1.0 when both are blank.
    """
    painted = np.asarray(painted)
    intended = np.asarray(intended)
    if painted.shape != intended.shape:
        raise ValueError(f"rasters of shapes {painted.shape} and {intended.shape} cannot be compared")
    total = int(np.count_nonzero(painted >= 0) + np.count_nonzero(intended >= 0))
    if total == 0:
        return 1.0
    common = int(np.count_nonzero((painted >= 0) & (painted == intended)))
    return 2.0 * common / total


def episode_measures(
    summary: SessionSummary,
    user: SimulatedUser,
    meter: WrongDirectionMeter,
    success: float,
    task_score: float,
    time_limit: float,
) -> EpisodeMeasures:
    """Collect an episode's measures.

    Parameters
    ----------
    summary : SessionSummary
        The controller's session log summary, with the time limit.
    user : SimulatedUser
        The participant (plan done? when?).
    meter : WrongDirectionMeter
    success : float
        The task's success measure (see the module docstring).
    task_score : float
        The task's own score.
    time_limit : float
        The episode's limit, s.
    """
    completion = summary.completion_time if summary.completed and summary.completion_time is not None else time_limit
    arrival = time_limit if summary.first_arrival_s is None else summary.first_arrival_s
    return EpisodeMeasures(
        completion_time=float(min(completion, time_limit)),
        completed=int(summary.completed),
        correction_time=float(summary.correction_time),
        correction_share=float(summary.correction_share),
        success=float(success),
        wrong_direction_time=float(meter.wrong_time),
        excursions=int(summary.excursions),
        polled_correction_time=float(summary.polled_correction_time),
        first_arrival_s=float(min(arrival, time_limit)),
        task_score=float(task_score),
        corrections=int(summary.corrections),
        notices=int(user.notices),
        presses=int(user.presses),
        failed_grasps=int(user.failed_grasps),
    )

