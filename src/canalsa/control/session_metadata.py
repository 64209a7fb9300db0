"""What a session log's header says about the session: the mapping, the view, the settings, the canal."""

from __future__ import annotations

import math

from ..core.canal import Canal
from ..core.mapping import InputMapping, ViewFrame
from ..typed_config import config_to_dict
from .controller_config import ControllerConfig

__all__ = ["session_metadata", "view_record"]


def _json_number(value: object) -> object:
    """``value``, with an infinite float written as the string ``"inf"`` (strict JSON has no infinity)."""
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return value


def view_record(view: ViewFrame) -> dict:
    """The view frame as JSON-ready lists: ``origin`` (m), ``right`` and ``forward`` (unit vectors)."""
    return {"origin": view.origin.tolist(), "right": view.right.tolist(), "forward": view.forward.tolist()}


def session_metadata(canal: Canal, mapping: InputMapping, view: ViewFrame, config: ControllerConfig) -> dict:
    """The header of a controller's session log (JSON-ready).

    Parameters
    ----------
    canal : Canal
        The canal run (its length in m, its number of disks and its sources are kept).
    mapping : InputMapping
        The input mapping (its ``name``, else its class name).
    view : ViewFrame
        Where the user sits at the start.
    config : ControllerConfig
        The controller's settings (infinite values written as ``"inf"``).
    """
    return {
        "mapping": getattr(mapping, "name", type(mapping).__name__),
        "view": view_record(view),
        "config": {key: _json_number(value) for key, value in config_to_dict(config).items()},
        "canal": {
            "length": canal.length,
            "n_disks": canal.n_disks,
            "sources": [str(source) for source in canal.provenance.get("sources", [])],
        },
    }
