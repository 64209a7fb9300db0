"""Input mappings: which world direction each stick axis drives on the current disk.

While the user pushes the 2-D stick, the controller moves the robot on the disk of the canal at
the current arc length. A disk is given by its centre ``d_s``, unit tangent ``e_T`` and two unit
correction axes ``x_s``, ``y_s`` orthogonal to ``e_T`` and to each other. A mapping turns the disk
and the user's :class:`ViewFrame` into :class:`MappedAxes`: the world direction of "stick right"
(``jx``) and of "stick forward" (``jy``).

* :class:`FixedAxesMapping`: stick x along ``x_s`` and stick y along ``y_s``.
* :class:`GeoSACSAxesMapping`: the GeoSACS authors' baseline, stick right along ``-y_s`` and stick
  forward along ``-x_s`` (their teleoperation node's assignment).
* :class:`DynamicMapping`: Algorithm 1 (*Dynamic Input Mapping*) of the paper, with the
  near-vertical labelling taken from the paper's text, the two stick axes always given two distinct
  correction axes, and hysteresis so that neighbouring disks do not flip the mapping.
* :class:`ViewAlignedMapping`: continuous, the user's right and forward-or-up projected on the disk
  plane, without snapping to the correction axes.

:func:`carry_mapping` re-expresses a mapping latched at the start of a correction on another disk.
``docs/mapping.md`` explains the rules and the fixes made to the paper's pseudo-code.

The hot path works on plain floats: numpy calls on (3,) arrays cost about a microsecond each and
the whole controller tick has a 50 microsecond budget. Disks may be given as numpy arrays or as
tuples of floats (as :class:`canalsa.core.canal.Disk` holds them).

Modules: :mod:`.view_frame` (:class:`ViewFrame`), :mod:`.mapped_axes` (:class:`MappedAxes`,
:class:`InputMapping`), :mod:`.checks` (the input checks), one module per mapping
(:mod:`.fixed`, :mod:`.dynamic`, :mod:`.view_aligned`), :mod:`.carry` and :mod:`.factory`
(:func:`mapping_from_name`). Every name below is importable from ``canalsa.core.mapping``.
"""

from __future__ import annotations

from .checks import UNIT_TOLERANCE
from .view_frame import VIEW_NAMES, ViewFrame
from .mapped_axes import InputMapping, MAPPING_CASES, MappedAxes, VIEW_ALIGNED_MIN_ANGLE
from .carry import carry_mapping
from .fixed import FixedAxesMapping
from .geosacs_axes import GeoSACSAxesMapping
from .dynamic import DynamicMapping, DynamicMappingConfig
from .view_aligned import ViewAlignedMapping
from .factory import MAPPING_NAMES, mapping_from_name

__all__ = [
    "MAPPING_NAMES",
    "MAPPING_CASES",
    "VIEW_NAMES",
    "UNIT_TOLERANCE",
    "VIEW_ALIGNED_MIN_ANGLE",
    "ViewFrame",
    "MappedAxes",
    "InputMapping",
    "FixedAxesMapping",
    "GeoSACSAxesMapping",
    "DynamicMappingConfig",
    "DynamicMapping",
    "ViewAlignedMapping",
    "carry_mapping",
    "mapping_from_name",
]
