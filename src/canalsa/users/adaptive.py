"""The adaptive user: starts from the expectation and learns the stick-to-motion map online.

The participant models the tool's velocity as linear in the stick, ``v = Theta^T u`` with
``u`` the stick (2,) and ``v`` the velocity (3,) in their view frame, one model per kind of disk
(horizontal, vertical). A model starts as the belief of :func:`canalsa.users.expectation.belief_axes`
times a guessed speed, and is updated from every observed pair ``(u, v)`` by **recursive least
squares** with forgetting factor ``lambda`` (:attr:`~canalsa.users.Participant.forgetting`)::

    k     = P u / (lambda + u^T P u)
    Theta = Theta + k (v - Theta^T u)^T
    P     = (P - k u^T P) / lambda

so a consistent mapping, even rotated or mirrored, is learned within a few pushes, while a
mapping that keeps changing is not. To move along a direction ``w`` the participant pushes the
least-squares stick ``argmin |Theta^T u - w|``; when the model predicts that no stick serves
``w`` (its prediction is more than 60 degrees off), they explore: they push along the stick
direction the model is least sure about (the leading eigenvector of ``P``). When they notice the
robot going the wrong way they reset ``P`` (they stop trusting the model), as a person who is
surprised pays attention again.
"""

from __future__ import annotations

import numpy as np

from ..core.geometry import normalize
from .expectation import belief_axes
from .participant import Participant

__all__ = ["PRIOR_SPEED", "PRIOR_COVARIANCE", "RecursiveLeastSquares", "AdaptiveModel"]

#: The participant's initial guess of the tool speed at full deflection, m/s.
PRIOR_SPEED = 0.03

#: Initial (and reset) covariance ``P = PRIOR_COVARIANCE * I``: the prior weighs about as much
#: as one observation at full deflection.
PRIOR_COVARIANCE = 1.0

#: Largest trace of ``P``: without excitation, forgetting would let it grow without bound.
_MAX_TRACE = 20.0 * PRIOR_COVARIANCE

#: Exploration when the best stick's predicted motion is more than 60 degrees from the wish.
_EXPLORE_COSINE = 0.5


class RecursiveLeastSquares:
    """Recursive least squares for ``y = Theta^T u`` with exponential forgetting.

    Parameters
    ----------
    theta : ndarray, shape (2, 3)
        Initial estimate.
    forgetting : float
        ``lambda`` in (0, 1].
    covariance : float
        Initial covariance scale, ``P = covariance * I``.
    """

    def __init__(self, theta: np.ndarray, forgetting: float, covariance: float = PRIOR_COVARIANCE):
        self.theta = np.array(theta, dtype=float)
        self.forgetting = float(forgetting)
        self.covariance_scale = float(covariance)
        self.P = self.covariance_scale * np.eye(self.theta.shape[0])

    def update(self, u: np.ndarray, y: np.ndarray) -> None:
        """Take one observation: regressor ``u`` (2,), output ``y`` (3,)."""
        u = np.asarray(u, dtype=float)
        Pu = self.P @ u
        gain = Pu / (self.forgetting + u @ Pu)
        self.theta += np.outer(gain, np.asarray(y, dtype=float) - self.theta.T @ u)
        self.P = (self.P - np.outer(gain, Pu)) / self.forgetting
        self.P = 0.5 * (self.P + self.P.T)
        trace = float(np.trace(self.P))
        if trace > _MAX_TRACE:
            self.P *= _MAX_TRACE / trace

    def reset_covariance(self) -> None:
        """Forget the confidence (not the estimate): new observations weigh heavily again."""
        self.P = self.covariance_scale * np.eye(self.theta.shape[0])


class AdaptiveModel:
    """One recursive-least-squares model of the stick per kind of disk, started from the belief.

    Parameters
    ----------
    participant : Participant
        Gives the forgetting factor and the guess sign of the belief.
    """

    name = "adaptive"

    def __init__(self, participant: Participant):
        self.participant = participant
        self._rng = participant.rng(3)
        self.models: dict[str, RecursiveLeastSquares] = {}

    def model(self, context: str, normal: np.ndarray) -> RecursiveLeastSquares:
        """The model of this kind of disk, created from the belief on the first such disk."""
        if context not in self.models:
            belief = belief_axes(normal, context, self.participant.guess_sign)
            self.models[context] = RecursiveLeastSquares(PRIOR_SPEED * belief.T, self.participant.forgetting)
        return self.models[context]

    def stick_direction(self, context: str, wanted: np.ndarray, normal: np.ndarray, now: float) -> np.ndarray:
        """Unit stick direction (2,) the model says moves along ``wanted`` (view frame, in-plane)."""
        rls = self.model(context, normal)
        normal = np.asarray(normal, dtype=float)
        motion = rls.theta.T - np.outer(normal, normal @ rls.theta.T)  # (3, 2): only in-plane motion counts
        stick, *_ = np.linalg.lstsq(motion, np.asarray(wanted, dtype=float), rcond=None)
        stick = normalize(stick)
        predicted = normalize(motion @ stick)
        if float(predicted @ wanted) >= _EXPLORE_COSINE:
            return stick
        values, vectors = np.linalg.eigh(rls.P)
        explore = vectors[:, int(np.argmax(values))]
        along = float(normalize(motion @ explore) @ wanted)
        if abs(along) < 1e-6:
            return explore * (1.0 if self._rng.random() < 0.5 else -1.0)
        return explore if along > 0.0 else -explore

    def learn(self, context: str, stick: np.ndarray, velocity: np.ndarray) -> None:
        """One observed pair: the stick held (2,) and the tool velocity seen (3,, m/s, view frame)."""
        if context in self.models:
            self.models[context].update(stick, velocity)

    def noticed_wrong(self, context: str, now: float) -> None:
        """The robot went the wrong way: stop trusting the model of this disk kind."""
        if context in self.models:
            self.models[context].reset_covariance()

    def confirmed(self, context: str, now: float) -> None:
        """Nothing to do: the model keeps learning from every push."""
