"""The study's conditions as data: which mapping, which canal, which controller features.

A condition of the simulated study is more than an input mapping: the paper compared the
GeoSACS system as its authors ran it with the whole of "ours". :class:`StudyCondition` names
every switch, and :data:`CONDITIONS` holds the named ones:

================  ==============  =========================  ========  ==========  =========
condition         mapping         canal                      move out  slow zones  speed
================  ==============  =========================  ========  ==========  =========
``geosacs``       geosacs-axes    as GeoSACS builds it;      no        no          0.06 m/s
                                  painting: the board end
                                  made vertical by hand
``ours``          dynamic         smoothed (ends aligned,    yes       no          0.06 m/s
                                  no crossing disks)
``view-aligned``  view-aligned    smoothed                   yes       no          0.06 m/s
================  ==============  =========================  ========  ==========  =========

*Move out* is the elastic boundary (``ControllerConfig.overshoot``, 3 cm) with the shrink-back
after an excursion; without it the correction is clamped at the disk's radius, as in GeoSACS.
*Slow zones* (progress slowed near the ends, where the canal is wide, and where the
demonstrations disagree in orientation) are canalsa's addition, in neither of the paper's
conditions, so they are off in all three: the paper's comparison is mapping + smoothing +
moving out. ``docs/evaluation.md`` explains the choices.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

from ..control import ControllerConfig
from ..core.canal import Canal
from ..core.mapping import MAPPING_NAMES
from ..errors import ConfigError
from ..tasks.scenes import TASKS
from ..vocabulary import CONDITION_NAMES, PAPER_CONDITIONS

__all__ = ["StudyCondition", "CONDITIONS", "CONDITION_NAMES", "PAPER_CONDITIONS", "condition_named", "condition_canal"]

_ENDS = ("start", "far")


@dataclass(frozen=True)
class StudyCondition:
    """One condition of the study.

    Attributes
    ----------
    name : str
        The condition's name in the results.
    mapping : str
        Input mapping (:data:`canalsa.core.mapping.MAPPING_NAMES`).
    smoothing : bool
        Smooth the canal (:func:`canalsa.core.smoothing.smooth_canal`: ends aligned, crossing disks
        removed).
    hand_aligned : tuple of (str, str)
        Without smoothing: ``(task, end)`` pairs whose end (``"start"`` or ``"far"``) is aligned
        as by hand (:func:`canalsa.core.smoothing.align_ends`), the rest of the canal as built.
    move_out : bool
        Corrections may leave the canal (elastic boundary and shrink-back); otherwise they
        are clamped at the disk's radius.
    slow_zones : bool
        Progress slows in the end, wide and spread zones (``ControllerConfig``).
    speed : float
        Progress speed along the canal, m/s.
    description : str
        One line for the report.
    """

    name: str
    mapping: str
    smoothing: bool
    move_out: bool
    slow_zones: bool
    speed: float = 0.06
    hand_aligned: tuple[tuple[str, str], ...] = ()
    description: str = ""

    def __post_init__(self) -> None:
        where = f"study condition {self.name!r}"
        if self.mapping not in MAPPING_NAMES:
            raise ConfigError(f"unknown mapping {self.mapping!r}", where, f"Use one of {list(MAPPING_NAMES)}")
        for name in ("smoothing", "move_out", "slow_zones"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name} = {getattr(self, name)!r} is not true or false", where)
        if isinstance(self.speed, bool) or not isinstance(self.speed, (int, float)) or not 0.0 < self.speed <= 0.2:
            raise ConfigError(f"speed = {self.speed!r} m/s", where, "Use a progress speed in (0, 0.2] m/s, e.g. 0.06")
        pairs = tuple(tuple(pair) for pair in self.hand_aligned)
        for pair in pairs:
            if len(pair) != 2 or pair[0] not in TASKS or pair[1] not in _ENDS:
                raise ConfigError(f"hand_aligned entry {pair!r}", where, f"Use (task, end) with end one of {list(_ENDS)}")
        if pairs and self.smoothing:
            raise ConfigError("hand_aligned ends on a smoothed canal", where, "Smoothing aligns both ends already")
        object.__setattr__(self, "hand_aligned", pairs)
        object.__setattr__(self, "speed", float(self.speed))

    @property
    def clamped_at_radius(self) -> bool:
        """True when corrections stop at the disk's boundary (no moving out)."""
        return not self.move_out

    def controller_config(self, base: ControllerConfig | None = None) -> ControllerConfig:
        """The controller settings of this condition, from ``base`` (default settings if None).

        The progress speed becomes the initial speed level (added to the levels if needed);
        without moving out the overshoot is 0 (a hard wall at the radius); without slow zones
        every zone factor is 1.
        """
        base = base or ControllerConfig()
        levels = tuple(sorted(set(base.speed_levels) | {self.speed}))
        changes: dict[str, object] = {"speed_levels": levels, "initial_speed_level": levels.index(self.speed)}
        if not self.move_out:
            changes["overshoot"] = 0.0
        if not self.slow_zones:
            changes.update(end_zone_factor=1.0, wide_zone_factor=1.0, spread_zone_factor=1.0)
        return dataclasses.replace(base, **changes)

    def ends_aligned_by_hand(self, task: str) -> tuple[str, ...]:
        """The ends of ``task``'s canal this condition aligns by hand."""
        return tuple(end for name, end in self.hand_aligned if name == task)

    def canal(self, task: str) -> Canal:
        """The canal of ``task`` in this condition (:func:`condition_canal`)."""
        return condition_canal(task, self.smoothing, self.ends_aligned_by_hand(task))


_GEOSACS = StudyCondition(
    name="geosacs",
    mapping="geosacs-axes",
    smoothing=False,
    move_out=False,
    slow_zones=False,
    hand_aligned=(("painting", "far"),),
    description="GeoSACS as its authors ran it: their fixed axes, the canal as built "
    "(painting: board end made vertical by hand), corrections clamped at the radius",
)
_OURS = StudyCondition(
    name="ours",
    mapping="dynamic",
    smoothing=True,
    move_out=True,
    slow_zones=False,
    description="the paper's system: dynamic mapping, smoothed canal, moving out of the canal",
)

#: The named conditions.
CONDITIONS: dict[str, StudyCondition] = {
    c.name: c
    for c in (
        _GEOSACS,
        _OURS,
        dataclasses.replace(
            _OURS, name="view-aligned", mapping="view-aligned",
            description="ours with canalsa's continuous view-aligned mapping",
        ),  # fmt: skip
    )
}



def condition_named(name: str) -> StudyCondition:
    """The condition called ``name``.

    Raises
    ------
    ConfigError
        For an unknown name.
    """
    if name not in CONDITIONS:
        raise ConfigError(f"unknown condition {name!r}", "study conditions", f"Use some of {list(CONDITION_NAMES)}")
    return CONDITIONS[name]


@functools.lru_cache(maxsize=None)
def condition_canal(task: str, smoothing: bool, hand_aligned: tuple[str, ...] = ()) -> Canal:
    """The canal of ``task`` as a condition uses it (built once per process and kind).

    Parameters
    ----------
    task : str
    smoothing : bool
        Smooth it (:func:`canalsa.core.smoothing.smooth_canal`).
    hand_aligned : tuple of str
        Without smoothing, the ends to align as by hand (:func:`canalsa.core.smoothing.align_ends`).
    """
    from ..core.smoothing import align_ends, smooth_canal
    from .simulated_study import task_canal

    canal = task_canal(task)
    if smoothing:
        return smooth_canal(canal).canal
    if hand_aligned:
        return align_ends(canal, hand_aligned)
    return canal
