"""Where to put the labels of a drawing's parts so that no leader line crosses another part.

The cheat sheet labels each bound button at the left or right edge of the page, with a straight
leader line to the button. :func:`place_labels` chooses, for every button, a side and a slot
(evenly spaced heights on that side) that minimise, in this order: leader lines passing over
other buttons, leader lines crossing each other, and total line length. The search is a greedy
assignment followed by pairwise swaps and moves until nothing improves — a dozen buttons and
slots, so it is instant.

Coordinates are the drawing's (any unit); buttons are approximated by circles.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Part", "LabelSlot", "leader_conflicts", "place_labels"]

#: Costs: a leader over another part is far worse than two leaders crossing, which is far worse
#: than a longer line.
_OVER_PART = 100.0
_CROSSING = 10.0


@dataclass(frozen=True)
class Part:
    """A labelled thing in the drawing.

    Parameters
    ----------
    name : str
    circles : tuple of (x, y, r)
        Its outline as circles (a wide button is several); the first circle's centre is where
        its leader line ends.
    text_width : float
        Width of its label, drawing units (the leader starts at the label's inner end).
    """

    name: str
    circles: tuple[tuple[float, float, float], ...]
    text_width: float

    @property
    def anchor(self) -> np.ndarray:
        return np.array(self.circles[0][:2])


@dataclass(frozen=True)
class LabelSlot:
    """Where a label goes: ``side`` -1 (left edge) or +1 (right edge), text anchor ``(x, y)``."""

    side: int
    x: float
    y: float


Point = tuple[float, float]


def _segment_hits_circle(a: Point, b: Point, circle: tuple[float, float, float]) -> bool:
    cx, cy, radius = circle
    dx, dy = b[0] - a[0], b[1] - a[1]
    t = ((cx - a[0]) * dx + (cy - a[1]) * dy) / max(dx * dx + dy * dy, 1e-12)
    t = min(1.0, max(0.0, t))
    return math.hypot(a[0] + t * dx - cx, a[1] + t * dy - cy) < radius


def _segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool:
    def orient(p: Point, q: Point, r: Point) -> float:
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    return orient(a, b, c) * orient(a, b, d) < 0 and orient(c, d, a) * orient(c, d, b) < 0


class _Layout:
    """Costs of every (part, slot) pair, precomputed; the cost of a whole assignment."""

    def __init__(self, parts: list[Part], slots: list[LabelSlot], labelled: list[str]):
        self.slots = slots
        self.segments: dict[str, list[tuple[Point, Point]]] = {}
        self.single: dict[str, list[float]] = {}
        for part in (p for p in parts if p.name in labelled):
            anchor = (part.circles[0][0], part.circles[0][1])
            lines = [((slot.x - slot.side * (part.text_width + 0.1), slot.y), anchor) for slot in slots]
            self.segments[part.name] = lines
            self.single[part.name] = [self._alone(part, parts, a, b) for a, b in lines]

    @staticmethod
    def _alone(part: Part, parts: list[Part], a: Point, b: Point) -> float:
        """Length of a leader, plus the penalty for each other part it passes over."""
        over = sum(any(_segment_hits_circle(a, b, c) for c in p.circles) for p in parts if p.name != part.name)
        return math.dist(a, b) + _OVER_PART * over

    def cost(self, chosen: dict[str, int]) -> float:
        total = sum(self.single[name][k] for name, k in chosen.items())
        lines = [self.segments[name][k] for name, k in chosen.items()]
        for (a, b), (c, d) in itertools.combinations(lines, 2):
            if _segments_cross(a, b, c, d):
                total += _CROSSING
        return total


def place_labels(
    parts: list[Part], labelled: list[str], left_x: float, right_x: float, top: float, bottom: float
) -> dict[str, LabelSlot]:
    """A slot for each labelled part.

    Parameters
    ----------
    parts : list of Part
        Every part of the drawing (the unlabelled ones are obstacles only).
    labelled : list of str
        Names of the parts that get a label.
    left_x, right_x : float
        Text anchors of the left and right columns.
    top, bottom : float
        Heights of the first and last slot of each column.

    Returns
    -------
    dict of str to LabelSlot
    """
    per_side = max(1, (len(labelled) + 1) // 2 + 3)  # spare slots leave room to avoid crossings
    heights = np.linspace(top, bottom, per_side) if per_side > 1 else np.array([0.5 * (top + bottom)])
    slots = [LabelSlot(side, x, float(y)) for side, x in ((-1, left_x), (1, right_x)) for y in heights]
    by_name = {p.name: p for p in parts}
    layout = _Layout(parts, slots, labelled)
    orders = (
        lambda n: abs(by_name[n].anchor[0]),  # the parts nearest the middle (hardest to reach) first
        lambda n: -abs(by_name[n].anchor[0]),
        lambda n: -by_name[n].anchor[1],
        lambda n: by_name[n].anchor[1],
    )
    results = [_improved(layout, labelled, _greedy(layout, sorted(labelled, key=order))) for order in orders]
    chosen, _ = min(results, key=lambda result: result[1])
    return {name: slots[k] for name, k in chosen.items()}


def _greedy(layout: _Layout, order: list[str]) -> dict[str, int]:
    """Each part in turn takes the free slot that costs least with those already placed."""
    chosen: dict[str, int] = {}
    for name in order:
        free = [k for k in range(len(layout.slots)) if k not in chosen.values()]
        chosen[name] = min(free, key=lambda k: layout.cost({**chosen, name: k}))
    return chosen


def _improved(layout: _Layout, labelled: list[str], chosen: dict[str, int]) -> tuple[dict[str, int], float]:
    """Moves to free slots and swaps of two labels, while any lowers the cost."""
    best = layout.cost(chosen)
    improved = True
    while improved:
        improved = False
        for name in labelled:
            for k in range(len(layout.slots)):
                holder = next((n for n, s in chosen.items() if s == k), None)
                trial = dict(chosen)
                trial[name] = k
                if holder is not None:
                    trial[holder] = chosen[name]
                cost = layout.cost(trial)
                if cost < best - 1e-9:
                    chosen, best, improved = trial, cost, True
    return chosen, best


def leader_conflicts(parts: list[Part], slots: dict[str, LabelSlot]) -> tuple[int, int]:
    """How many leader lines pass over another part, and how many pairs of leaders cross.

    Parameters
    ----------
    parts : list of Part
    slots : dict of str to LabelSlot
        As :func:`place_labels` returns.
    """
    layout = _Layout(parts, list(slots.values()), list(slots))
    index = {name: k for k, name in enumerate(slots)}
    over = sum(int(layout.single[name][index[name]] // _OVER_PART) for name in slots)
    lines = [layout.segments[name][index[name]] for name in slots]
    crossings = sum(_segments_cross(a, b, c, d) for (a, b), (c, d) in itertools.combinations(lines, 2))
    return over, crossings
