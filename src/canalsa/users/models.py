"""The participants' internal models of the stick, by name."""

from __future__ import annotations

from ..errors import ConfigError
from ..vocabulary import MODEL_NAMES
from .adaptive import AdaptiveModel
from .expectation import ExpectationModel
from .participant import Participant
from .simulated_user import StickModel

__all__ = ["MODEL_NAMES", "make_model"]



def make_model(name: str, participant: Participant) -> StickModel:
    """A fresh internal model of ``participant``: "expectation" or "adaptive".

    Raises
    ------
    ConfigError
        For an unknown name.
    """
    if name == "expectation":
        return ExpectationModel(participant)
    if name == "adaptive":
        return AdaptiveModel(participant)
    raise ConfigError(f"unknown user model {name!r}", "make_model", f"Use one of {list(MODEL_NAMES)}")
