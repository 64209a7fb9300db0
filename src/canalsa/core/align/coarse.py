"""Coarse-to-fine DTW: the window of cells near the alignment of the sequences' block means.

Sequences longer than :data:`COARSE_SAMPLES` samples are replaced by the means of consecutive
blocks, those are aligned exactly, and the fine DTW visits only the cells within
:data:`COARSE_RADIUS` blocks (and at least :data:`COARSE_MIN_HALF_WIDTH` samples) of that coarse
path (FastDTW with one level), so memory and time grow linearly with the recording rate instead
of with its square.
"""

from __future__ import annotations

import numpy as np

from ..canal_config import CanalConfig
from .band import band_limits, overflow_error
from .wavefront import dtw_cells

__all__ = ["COARSE_SAMPLES", "COARSE_RADIUS", "COARSE_MIN_HALF_WIDTH", "coarse_to_fine_limits"]

#: Sequences longer than this many samples are aligned coarse to fine: first their block means,
#: at most this many, then the samples themselves inside a window around the coarse path
#: (:attr:`CanalConfig.dtw_coarse_samples` is the build's setting).
COARSE_SAMPLES = CanalConfig.dtw_coarse_samples

#: Half-width of that window, in blocks of the coarse alignment.
COARSE_RADIUS = 2

#: Least half-width of the window, in samples. Just above the coarse threshold the blocks are 2
#: or 3 samples long and 2 blocks are only 4 to 6 samples: too narrow where a demonstration slows
#: down (the bundled laundry pair, forced to blocks of 2 to 5 samples, lost the exact path with
#: 2 blocks and keeps it from 12 samples on).
COARSE_MIN_HALF_WIDTH = 16


def block_means(values: np.ndarray, size: int) -> np.ndarray:
    """Means (ceil(N / size), D) of consecutive blocks of ``size`` rows of ``values`` (N, D)."""
    starts = np.arange(0, len(values), size)
    counts = np.diff(np.append(starts, len(values)))
    return np.add.reduceat(values, starts, axis=0) / counts[:, None]


def window_limits(
    n: int, m: int, blocks: tuple[int, int], coarse_path: np.ndarray, radius: int
) -> tuple[np.ndarray, np.ndarray]:
    """First and last column of every row of the N x M cost matrix near a coarse path.

    Coarse cell ``(I, J)`` stands for rows ``[I b_a, (I + 1) b_a)`` and columns
    ``[J b_b, (J + 1) b_b)``; the window is the union of the blocks of every coarse cell within
    ``radius`` cells of the coarse path (in both directions). The path's cells are ordered, so
    the blocks covering row r are a run of them, found by binary search; the limits never
    decrease and neighbouring rows overlap, so a path to the corner always exists.
    """
    rows, cols = coarse_path[:, 0], coarse_path[:, 1]
    block_a, block_b = blocks
    first_row = np.maximum(rows - radius, 0) * block_a
    last_row = np.minimum((rows + radius + 1) * block_a, n) - 1
    first_col = np.maximum(cols - radius, 0) * block_b
    last_col = np.minimum((cols + radius + 1) * block_b, m) - 1
    row = np.arange(n)
    lo = first_col[np.searchsorted(last_row, row, side="left")]
    hi = last_col[np.searchsorted(first_row, row, side="right") - 1]
    return lo.astype(np.int64), hi.astype(np.int64)


def coarse_to_fine_limits(
    a: np.ndarray, b: np.ndarray, squared: bool, coarse_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """Row limits of the fine DTW of ``a`` (N, D) and ``b`` (M, D) around their coarse path.

    Each sequence is replaced by the means of blocks of ``ceil(T / coarse_samples)`` samples
    (its own block size, so recordings at different rates both keep their shape), those are
    aligned exactly, and the fine DTW searches :data:`COARSE_RADIUS` blocks, and at least
    :data:`COARSE_MIN_HALF_WIDTH` samples, around that path.
    Its cells, hence memory and time, grow linearly with the number of samples.

    Parameters
    ----------
    a : ndarray, shape (N, D)
    b : ndarray, shape (M, D)
        The two checked sequences.
    squared : bool
        Squared Euclidean local cost, as in the fine DTW.
    coarse_samples : int
        At most this many blocks per sequence (>= 2).

    Returns
    -------
    lo, hi : ndarray of int64, shape (N,)
        First and last column of each row for :func:`~canalsa.core.align.wavefront.dtw_cells`.

    Raises
    ------
    DemonstrationError
        When the coarse DTW's cost overflows (positions not in metres).
    """
    blocks = (-(-len(a) // coarse_samples), -(-len(b) // coarse_samples))  # ceil
    coarse_a, coarse_b = block_means(a, blocks[0]), block_means(b, blocks[1])
    full = band_limits(len(coarse_a), len(coarse_b), None)
    cost, path = dtw_cells(coarse_a, coarse_b, full[0], full[1], squared)
    if not np.isfinite(cost):
        raise overflow_error(cost)
    radius = max(COARSE_RADIUS, -(-COARSE_MIN_HALF_WIDTH // min(blocks)))  # in blocks, ceil
    return window_limits(len(a), len(b), blocks, path, radius)
