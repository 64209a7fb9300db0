"""Where the target is along the canal, ``s``, and how progress moves it.

Progress runs at the selected speed level times the zone factor of
:class:`~canalsa.control.progress.ProgressProfile`, integrated exactly in the nominal arc length
``u``, in the current direction (+1 towards the far end, -1 towards the start), and stops at the
end it heads to.
"""

from __future__ import annotations

from ..core.canal import Canal
from .controller_config import ControllerConfig
from .progress import ProgressProfile

__all__ = ["CanalProgress"]


class CanalProgress:
    """The target's arc length ``s`` (m), the direction and the speed level.

    Parameters
    ----------
    canal : Canal
        The canal run.
    profile : ProgressProfile
        Its speed factors.
    config : ControllerConfig
        Gives the speed levels (m/s) and the level to start at.
    """

    def __init__(self, canal: Canal, profile: ProgressProfile, config: ControllerConfig) -> None:
        self._profile = profile
        self._levels = config.speed_levels
        self._length = canal.length
        self._nominal_length = profile.nominal_length
        self._u = 0.0
        #: Arc length of the target, m, in ``[0, length]``.
        self.s = 0.0
        #: +1 towards the far end, -1 towards the start.
        self.direction = 1
        #: Index of the speed level.
        self.level = config.initial_speed_level

    @property
    def level_speed(self) -> float:
        """Speed of the current level, m/s (before the zone factor)."""
        return self._levels[self.level]

    def speed(self) -> float:
        """Speed of progress at ``s``, m/s: the level's times the zone factor."""
        return self._levels[self.level] * self._profile.factor_at(self.s)

    def change_level(self, steps: int) -> bool:
        """Move the speed level by ``steps`` (bounded by the levels); whether it changed."""
        level = min(max(self.level + steps, 0), len(self._levels) - 1)
        changed = level != self.level
        self.level = level
        return changed

    def at_end(self) -> bool:
        """Whether ``s`` is at the end the progress heads to."""
        return self.s >= self._length if self.direction > 0 else self.s <= 0.0

    def end_name(self) -> str:
        """``"far"`` at the far end, else ``"start"``."""
        return "far" if self.s >= self._length else "start"

    def advance(self, dt: float) -> float:
        """Progress for ``dt`` seconds; returns the arc length travelled, m (``>= 0``)."""
        u = self._u + self.direction * self._levels[self.level] * dt
        if u <= 0.0:
            u, s = 0.0, 0.0
        elif u >= self._nominal_length:
            u, s = self._nominal_length, self._length
        else:
            s = self._profile.arc_length_at(u)
        travelled = abs(s - self.s)
        self._u, self.s = u, s
        return travelled
