"""The expectation user: believes the view-frame convention, and finds its way by trial and error.

**Belief** (:func:`belief_axes`): stick right moves the tool to the participant's right; stick
forward moves it away from them on a near-horizontal disk and up on a near-vertical one. The tool
can only move on the disk, so the participant expects these directions projected on the disk
plane. When one of them is (almost) along the disk normal, the participant has no expectation for
that stick axis and guesses: the other expected direction turned by 90 degrees in the plane, with
the sign of their :attr:`~canalsa.users.Participant.guess_sign`.

**Trial and error** (:class:`ExpectationModel`): the participant pushes the stick that their
current hypothesis says moves the tool where they want. A hypothesis is one of the eight
:data:`STICK_HYPOTHESES` (the stick's axes as they are, turned by 90, 180 or 270 degrees, or
mirrored), applied to the belief; the first is the belief itself. When the participant notices
the robot going the wrong way, they stop and try the next untried hypothesis, in an order of
their own. A hypothesis that worked is remembered for that kind of disk (horizontal or vertical)
for :attr:`~canalsa.users.Participant.memory_time` after it last worked; then the participant
falls back on their belief.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.geometry import normalize
from ..core.disk_kinds import MIN_PROJECTION
from .participant import Participant
from .perception import VERTICAL

__all__ = ["STICK_HYPOTHESES", "belief_axes", "stick_for", "ExpectationModel"]

#: The eight ways the two stick axes can be swapped and flipped: the identity (the belief),
#: turns by 90, 180 and 270 degrees, and the four mirrors. Each maps the stick the belief asks
#: for to the stick to push.
STICK_HYPOTHESES = (
    np.array([[1.0, 0.0], [0.0, 1.0]]),
    np.array([[0.0, -1.0], [1.0, 0.0]]),
    np.array([[-1.0, 0.0], [0.0, -1.0]]),
    np.array([[0.0, 1.0], [-1.0, 0.0]]),
    np.array([[-1.0, 0.0], [0.0, 1.0]]),
    np.array([[1.0, 0.0], [0.0, -1.0]]),
    np.array([[0.0, 1.0], [1.0, 0.0]]),
    np.array([[0.0, -1.0], [-1.0, 0.0]]),
)

#: Smallest angle between the two expected directions on a disk before one is replaced.
_MIN_SEPARATION = math.sin(math.radians(15.0))

_RIGHT = np.array([1.0, 0.0, 0.0])
_FORWARD = np.array([0.0, 1.0, 0.0])
_UP = np.array([0.0, 0.0, 1.0])


def belief_axes(normal: np.ndarray, context: str, guess_sign: float = 1.0) -> np.ndarray:
    """Where the participant expects stick right and stick forward to move the tool on a disk.

    Parameters
    ----------
    normal : ndarray, shape (3,)
        Unit disk normal in the participant's view frame (right, forward, up).
    context : {"horizontal", "vertical"}
        The kind of disk (:func:`canalsa.users.perception.disk_context`).
    guess_sign : float
        +1 or -1: the sign guessed for an expected direction that lies along the normal.

    Returns
    -------
    ndarray, shape (3, 2)
        Columns: unit directions of full stick right and full stick forward, in the disk plane,
        view frame.
    """
    normal = np.asarray(normal, dtype=float)
    wanted = (_RIGHT, _UP if context == VERTICAL else _FORWARD)
    projected = [w - (w @ normal) * normal for w in wanted]
    lengths = [float(np.linalg.norm(p)) for p in projected]
    units = [p / n if n > MIN_PROJECTION else np.zeros(3) for p, n in zip(projected, lengths)]
    if min(lengths) > MIN_PROJECTION and np.linalg.norm(np.cross(units[0], units[1])) >= _MIN_SEPARATION:
        return np.column_stack(units)
    keep = int(np.argmax(lengths))
    other = 1 - keep
    turned = normalize(np.cross(normal, units[keep]))
    along = float(turned @ projected[other])
    sign = (1.0 if along > 0.0 else -1.0) if lengths[other] > MIN_PROJECTION else guess_sign
    units[other] = sign * turned
    return np.column_stack(units)


def stick_for(axes: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """The stick direction that moves along ``wanted`` if the stick drives ``axes``.

    Parameters
    ----------
    axes : ndarray, shape (3, 2)
        Motion of full stick right and full stick forward (view frame).
    wanted : ndarray, shape (3,)
        Desired direction of motion.

    Returns
    -------
    ndarray, shape (2,)
        Unit stick direction (least squares), or zeros if no stick direction helps.
    """
    stick, *_ = np.linalg.lstsq(axes, np.asarray(wanted, dtype=float), rcond=None)
    return normalize(stick)


class ExpectationModel:
    """Belief plus trial and error over :data:`STICK_HYPOTHESES`, with a short memory per disk kind.

    Parameters
    ----------
    participant : Participant
        Gives the guess sign, the memory time and the order in which hypotheses are tried.
    """

    name = "expectation"

    def __init__(self, participant: Participant):
        self.participant = participant
        rng = participant.rng(2)
        self._order = (0, *(1 + rng.permutation(len(STICK_HYPOTHESES) - 1)).tolist())
        self._position: dict[str, int] = {}
        self._tried: dict[str, set[int]] = {}
        self._worked_at: dict[str, float] = {}

    def hypothesis(self, context: str, now: float) -> int:
        """Index into :data:`STICK_HYPOTHESES` the participant uses on this kind of disk now."""
        position = self._position.get(context, 0)
        if position != 0 and context in self._worked_at and now - self._worked_at[context] > self.participant.memory_time:
            self._forget(context)
            position = 0
        return self._order[position]

    def stick_direction(self, context: str, wanted: np.ndarray, normal: np.ndarray, now: float) -> np.ndarray:
        """Unit stick direction (2,) the participant pushes to move along ``wanted`` (view frame)."""
        belief = stick_for(belief_axes(normal, context, self.participant.guess_sign), wanted)
        return STICK_HYPOTHESES[self.hypothesis(context, now)] @ belief

    def learn(self, context: str, stick: np.ndarray, velocity: np.ndarray) -> None:
        """The expectation user does not fit a model: what it learns comes from :meth:`noticed_wrong`."""

    def noticed_wrong(self, context: str, now: float) -> None:
        """The robot went the wrong way: switch to the next untried hypothesis for this disk kind."""
        tried = self._tried.setdefault(context, set())
        tried.add(self._position.get(context, 0))
        if len(tried) == len(self._order):
            tried.clear()
        position = self._position.get(context, 0)
        while True:
            position = (position + 1) % len(self._order)
            if position not in tried:
                break
        self._position[context] = position
        self._worked_at.pop(context, None)

    def confirmed(self, context: str, now: float) -> None:
        """The current hypothesis moved the robot where wanted: remember it from ``now``."""
        self._worked_at[context] = now
        self._tried.pop(context, None)

    def _forget(self, context: str) -> None:
        self._position.pop(context, None)
        self._tried.pop(context, None)
        self._worked_at.pop(context, None)
