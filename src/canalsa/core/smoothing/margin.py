"""The smoothing margin: how far apart the disks of a canal stay, pair by pair.

A pair of disks ``i < j`` is kept apart by a separating plane: disk ``j`` entirely in front of
the plane of disk ``i``, with clearance ``G_a = D . n_i - r_j S``, or disk ``i`` entirely behind
the plane of ``j``, with ``G_b = D . n_j - r_i S`` (``D = c_j - c_i``, ``S = |n_i x n_j|``). The
pair's clearance is ``max(G_a, G_b)``, metres; smoothing requires it to be at least
``crossing_margin`` times the pair's distance along the canal for every pair within reach
(:func:`~canalsa.core.smoothing.crossings.reach_pairs`). ``docs/smoothing.md`` explains why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MarginCheck", "pair_clearances", "margin_check"]


def pair_clearances(centers: np.ndarray, tangents: np.ndarray, radii: np.ndarray, pairs: np.ndarray):
    """Both separating-plane clearances of each pair: ``G_a``, ``G_b`` (P,) metres, and ``S`` (P,).

    Parameters
    ----------
    centers : ndarray, shape (N, 3)
        Disk centres, metres.
    tangents : ndarray, shape (N, 3)
        Unit disk normals.
    radii : ndarray, shape (N,)
        Disk radii, metres.
    pairs : ndarray of int, shape (P, 2)
        Index pairs ``(i, j)``, ``i < j``.
    """
    i, j = pairs[:, 0], pairs[:, 1]
    chords = centers[j] - centers[i]
    sine = np.linalg.norm(np.cross(tangents[i], tangents[j]), axis=1)
    g_a = np.einsum("ij,ij->i", chords, tangents[i]) - radii[j] * sine
    g_b = np.einsum("ij,ij->i", chords, tangents[j]) - radii[i] * sine
    return g_a, g_b, sine


@dataclass(frozen=True)
class MarginCheck:
    """How well a canal keeps the margin.

    Attributes
    ----------
    margin : float
        The required clearance, as a fraction of each pair's distance along the canal.
    pairs : int
        Pairs of disks within reach that were checked.
    short : int
        Pairs whose clearance is below the margin (0 when it is honoured).
    smallest_ratio : float
        Smallest clearance of any pair divided by its distance along the canal (``inf`` without
        pairs); at least ``margin`` when the margin is honoured.
    """

    margin: float
    pairs: int
    short: int
    smallest_ratio: float

    @property
    def honoured(self) -> bool:
        """Whether every pair within reach clears by at least the margin."""
        return self.short == 0

    def as_record(self) -> dict[str, float | int]:
        """Plain values for a canal's provenance."""
        return {"margin": self.margin, "pairs": self.pairs, "short": self.short,
                "smallest_ratio": self.smallest_ratio}  # fmt: skip


def margin_check(s, centers, tangents, radii, pairs: np.ndarray, margin: float) -> MarginCheck:
    """:class:`MarginCheck` of the disks at arc lengths ``s`` (N,) over index ``pairs`` (P, 2)."""
    if len(pairs) == 0:
        return MarginCheck(margin, 0, 0, float("inf"))
    g_a, g_b, _ = pair_clearances(centers, tangents, radii, pairs)
    ratio = np.maximum(g_a, g_b) / (s[pairs[:, 1]] - s[pairs[:, 0]])
    short = int(np.count_nonzero(ratio < margin))
    return MarginCheck(margin, len(pairs), short, float(ratio.min()))
