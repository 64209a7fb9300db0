"""The cells a DTW visits: the Sakoe-Chiba band's row limits, and the error of an overflowing cost."""

from __future__ import annotations

import numpy as np

from ...errors import DemonstrationError

__all__ = ["band_limits", "overflow_error"]


def band_limits(n: int, m: int, band: float | None) -> tuple[np.ndarray, np.ndarray]:
    """First and last allowed column of every row of the N x M cost matrix.

    Cell ``(i, j)`` is allowed when ``|i / (N - 1) - j / (M - 1)| * max(N - 1, M - 1) <= w``:
    its distance to the straight line from ``(0, 0)`` to ``(N - 1, M - 1)``, counted in
    samples of the longer sequence, is at most the half-width ``w``. ``w`` is raised to at
    least half the length ratio ``max(N - 1, M - 1) / min(N - 1, M - 1)``, which makes the rows'
    column ranges touch, so a path to the corner always exists.

    Parameters
    ----------
    n, m : int
        Lengths of the two sequences.
    band : float or None
        Half-width ``w`` in samples; None allows every cell.

    Returns
    -------
    lo, hi : ndarray of int64, shape (n,)
        First and last allowed column of each row.
    """
    if band is None or n == 1 or m == 1:
        return np.zeros(n, np.int64), np.full(n, m - 1, np.int64)
    longer, shorter = max(n, m) - 1, min(n, m) - 1
    half_width = max(band, 0.5 * longer / shorter)
    centre = np.arange(n) * ((m - 1) / (n - 1))
    reach = half_width * (m - 1) / longer + 1e-9
    lo = np.clip(np.ceil(centre - reach), 0, m - 1).astype(np.int64)
    hi = np.clip(np.floor(centre + reach), 0, m - 1).astype(np.int64)
    return lo, hi


def overflow_error(cost: float) -> DemonstrationError:
    """The error for a DTW whose accumulated cost overflowed (the recursion then returns no path)."""
    return DemonstrationError(
        f"the DTW cost overflowed to {cost}",
        fix="Positions must be in metres; check the units of the input",
    )
