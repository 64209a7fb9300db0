"""How well a simulated task was done: :class:`TaskScore`."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["TaskScore"]


@dataclass(frozen=True)
class TaskScore:
    """A task's success measure at one instant.

    Parameters
    ----------
    value : float
        Points scored (relocation: objects in the target zones; painting: colours on the sheet;
        laundry: 2 per piece fully in the drum, 1 per piece hanging at the door).
    maximum : float
        Best possible ``value``.
    details : dict of str to float
        The parts of ``value`` (points per object, or pixels per colour), by name.
    """

    value: float
    maximum: float
    details: dict[str, float] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        """Whether the task is fully done (``value == maximum``)."""
        return self.value >= self.maximum
