"""Dynamic time warping between two point sequences: :func:`dtw` and its checks.

Euclidean or squared Euclidean local cost, optional Sakoe-Chiba band (:mod:`.band`, :mod:`.wavefront`); sequences
longer than :data:`~canalsa.core.align.coarse.COARSE_SAMPLES` are aligned coarse to fine
(:mod:`.coarse`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ConfigError, DemonstrationError
from ...typed_config import is_integer, is_real
from ..demos import check_finite_rows
from ..geometry import read_only
from .coarse import COARSE_SAMPLES, coarse_to_fine_limits
from .band import band_limits, overflow_error
from .wavefront import dtw_cells

__all__ = ["DTWResult", "dtw"]


@dataclass(frozen=True, eq=False)
class DTWResult:
    """Result of :func:`dtw`.

    Parameters
    ----------
    cost : float
        Sum of the local costs along the optimal warping path (metres, or square metres with
        ``squared=True``).
    path : ndarray of int, shape (L, 2)
        Index pairs ``(i, j)`` into the two sequences, from ``(0, 0)`` to ``(N - 1, M - 1)``;
        each step increases ``i``, ``j`` or both by one. Read-only.
    """

    cost: float
    path: np.ndarray



def checked_sequence(values, label: str) -> np.ndarray:
    """Return ``values`` as a C-contiguous float array of shape (N, D), N >= 1, all finite."""
    fix = "Give one row per sample, e.g. x, y, z positions in metres"
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise DemonstrationError(f"samples are not numbers ({exc})", label, fix) from None
    if array.ndim != 2 or array.shape[0] == 0 or array.shape[1] == 0:
        raise DemonstrationError(
            f"samples have shape {array.shape}, expected (N, D) with N, D >= 1", label, fix
        )
    check_finite_rows(array, label, "Remove or interpolate the broken samples before aligning")
    return np.ascontiguousarray(array)


def checked_band(band) -> float | None:
    if band is None:
        return None
    if not is_real(band) or np.isnan(band) or band < 0:
        raise ConfigError(
            f"DTW band {band!r} is not a number >= 0",
            "band",
            "Give the Sakoe-Chiba half-width in samples (e.g. 100), or None for no band",
        )
    return float(band)



def checked_coarse_samples(coarse_samples) -> int | None:
    if coarse_samples is None:
        return None
    if not is_integer(coarse_samples) or coarse_samples < 2:
        raise ConfigError(
            f"coarse DTW size {coarse_samples!r} is not an integer >= 2",
            "coarse_samples",
            f"Give e.g. {COARSE_SAMPLES}, or None for the exact DTW of every cell",
        )
    return int(coarse_samples)


def dtw_checked(
    a: np.ndarray, b: np.ndarray, band: float | None, squared: bool, coarse_samples: int | None = COARSE_SAMPLES
) -> DTWResult:
    if band is None and coarse_samples is not None and max(len(a), len(b)) > coarse_samples:
        lo, hi = coarse_to_fine_limits(a, b, squared, coarse_samples)
    else:
        lo, hi = band_limits(len(a), len(b), band)
    cost, path = dtw_cells(a, b, lo, hi, squared)
    if not np.isfinite(cost):
        raise overflow_error(cost)
    return DTWResult(cost=float(cost), path=read_only(path, np.int64))


def dtw(
    a: np.ndarray,
    b: np.ndarray,
    band: float | None = None,
    squared: bool = False,
    coarse_samples: int | None = COARSE_SAMPLES,
) -> DTWResult:
    """Dynamic time warping between two point sequences.

    Classic symmetric recursion with unit step weights,
    ``D[i, j] = c(i, j) + min(D[i-1, j], D[i, j-1], D[i-1, j-1])``, where ``c`` is the
    Euclidean distance between ``a[i]`` and ``b[j]`` (its square with ``squared=True``).
    Ties prefer the diagonal step, then ``(i-1, j)``, then ``(i, j-1)``.

    Parameters
    ----------
    a : ndarray, shape (N, D)
        First sequence, e.g. positions in metres (D = 3).
    b : ndarray, shape (M, D)
        Second sequence, same D.
    band : float, optional
        Sakoe-Chiba half-width in samples of the longer sequence, around the straight line from
        ``(0, 0)`` to ``(N - 1, M - 1)``. It is widened to at least half the length ratio of the
        sequences (0.5 for equal lengths, where ``band=0`` allows only the diagonal) so that a
        path always exists. None (default) allows every cell.
    squared : bool
        Use the squared Euclidean distance as local cost. ``dtaidistance.dtw_ndim`` does this;
        its ``distance`` is the square root of this cost.
    coarse_samples : int or None
        Without a band, a sequence longer than this is aligned coarse to fine (as FastDTW
        does, with one level): the means of blocks of ``ceil(T / coarse_samples)`` samples are
        aligned first, and the recursion then visits only the cells within
        :data:`~canalsa.core.align.coarse.COARSE_RADIUS` blocks of that coarse path. Memory and time are then about
        ``(N + M) * 5 * T / coarse_samples`` cells instead of ``N * M``; the result is the
        exact one whenever the exact path stays inside the window (it does on every
        demonstration set tested, see ``docs/canal.md``). None always visits every cell.

    Returns
    -------
    DTWResult
        Total cost and the warping path, shape (L, 2), ``max(N, M) <= L <= N + M - 1``.

    Raises
    ------
    DemonstrationError
        When a sequence is not an (N, D) array of finite numbers with N >= 1, or the two D differ.
    ConfigError
        When ``band`` is negative or not a number, or ``coarse_samples`` is not an integer >= 2.
    """
    a = checked_sequence(a, "sequence a")
    b = checked_sequence(b, "sequence b")
    if a.shape[1] != b.shape[1]:
        raise DemonstrationError(
            f"sequence a has {a.shape[1]} columns and sequence b has {b.shape[1]}",
            fix="Give both sequences the same coordinates, e.g. x, y, z",
        )
    return dtw_checked(a, b, checked_band(band), bool(squared), checked_coarse_samples(coarse_samples))
