"""Alignment of demonstrations: DTW, step filter + cubic spline, arc-length resampling.

A canal is built from demonstrations recorded at different speeds. This module brings them onto
one time axis and turns the aligned samples into smooth curves:

1. :func:`dtw` warps one point sequence onto another with dynamic time warping (own numba
   kernel, Euclidean or squared Euclidean local cost, optional Sakoe-Chiba band). Sequences
   longer than :data:`COARSE_SAMPLES` are aligned coarse to fine, so that memory and time grow
   linearly with the recording rate instead of with its square.
2. :func:`align_demonstrations` picks the reference demonstration (least total DTW cost to the
   others) and gives, for every demonstration, the sample indices that line it up with the
   reference on a common axis of length L.
3. :func:`step_filter_spline` and :func:`step_filter_rotations` keep every k-th aligned sample
   (k = L // 10, GeoSACS's "step filter") and fit a not-a-knot cubic spline, or a rotation
   spline for quaternions, against the normalised aligned index u in [0, 1].
4. :func:`resample_by_arc_length` finds parameters u of a curve that are equally spaced in arc
   length, where the canal's disks are placed.

Everything is pure: numpy in, numpy out. Quaternions are scalar-last ``(x, y, z, w)``.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from typing import Callable, Sequence

import numba
import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

from ..errors import ConfigError, DemonstrationError
from .canal_config import CanalConfig
from .geometry import arc_length, make_quaternions_continuous, read_only

__all__ = [
    "COARSE_SAMPLES",
    "DTWResult",
    "dtw",
    "Alignment",
    "align_demonstrations",
    "default_step",
    "step_filter_indices",
    "step_filter_spline",
    "RotationCurve",
    "step_filter_rotations",
    "MAX_RESAMPLED_POINTS",
    "resample_by_arc_length",
]

#: Sequences longer than this many samples are aligned coarse to fine: first their block means,
#: at most this many, then the samples themselves inside a window around the coarse path
#: (:attr:`CanalConfig.dtw_coarse_samples` is the build's setting).
COARSE_SAMPLES = CanalConfig.dtw_coarse_samples

#: Half-width of that window, in blocks of the coarse alignment.
COARSE_RADIUS = 2

#: Most points :func:`resample_by_arc_length` gives (a canal of 20 m at 1 mm): more means the
#: curve is not in metres or the spacing is far too fine, and would only exhaust memory.
MAX_RESAMPLED_POINTS = 20_000

#: Arc length is measured on at least this many curve samples ...
_ARC_MIN_SAMPLES = 2049
#: ... and on at least this many samples per output interval.
_ARC_OVERSAMPLE = 20

# Step codes of the DTW kernel: which neighbour a cell's cheapest path came from.
_DIAGONAL = 0  # (i - 1, j - 1)
_UP = 1  # (i - 1, j)
_LEFT = 2  # (i, j - 1)


# --------------------------------------------------------------------------------------------
# DTW
# --------------------------------------------------------------------------------------------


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


@numba.njit(cache=True)
def _dtw_kernel(a, b, lo, hi, squared):
    """Accumulated-cost recursion and backtracking; row ``i`` is computed for ``lo[i] <= j <= hi[i]``.

    Two rows of accumulated cost are kept, shifted by one: entry ``j + 1`` holds column ``j``,
    entry ``lo[i]`` (the column left of the band) is infinite, and so is every entry beyond
    the previous row's band because the band's limits never decrease. The step chosen at
    every cell of the band is stored as one byte: memory is about N * M bytes, less with a band.
    """
    n = a.shape[0]
    m = b.shape[0]
    dims = a.shape[1]
    starts = np.empty(n + 1, np.int64)
    starts[0] = 0
    for i in range(n):
        starts[i + 1] = starts[i] + hi[i] - lo[i] + 1
    steps = np.empty(starts[n], np.uint8)
    previous = np.full(m + 1, np.inf)
    current = np.full(m + 1, np.inf)
    previous[0] = 0.0  # the virtual cell (-1, -1) from which (0, 0) is reached diagonally
    for i in range(n):
        current[lo[i]] = np.inf
        offset = starts[i] - lo[i]
        for j in range(lo[i], hi[i] + 1):
            local = 0.0
            for k in range(dims):
                difference = a[i, k] - b[j, k]
                local += difference * difference
            if not squared:
                local = np.sqrt(local)
            # Ties prefer the diagonal, then (i - 1, j), then (i, j - 1), like dtaidistance.
            best = previous[j]
            step = _DIAGONAL
            if previous[j + 1] < best:
                best = previous[j + 1]
                step = _UP
            if current[j] < best:
                best = current[j]
                step = _LEFT
            current[j + 1] = local + best
            steps[offset + j] = step
        previous, current = current, previous
        current[0] = np.inf
    cost = previous[m]
    if not np.isfinite(cost):  # overflow: no path to follow, the caller reports it
        return cost, np.empty((0, 2), np.int64)

    path = np.empty((n + m - 1, 2), np.int64)
    i = n - 1
    j = m - 1
    length = 0
    while True:
        path[length, 0] = i
        path[length, 1] = j
        length += 1
        if i == 0 and j == 0:
            break
        step = steps[starts[i] + j - lo[i]]
        if step != _LEFT:
            i -= 1
        if step != _UP:
            j -= 1
    return cost, path[:length][::-1].copy()


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_integer(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _checked_sequence(values, label: str) -> np.ndarray:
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
    bad = ~np.isfinite(array).all(axis=1)
    if bad.any():
        raise DemonstrationError(
            "sample is NaN or infinite",
            f"{label}, sample {int(np.flatnonzero(bad)[0])}",
            "Remove or interpolate the broken samples before aligning",
        )
    return np.ascontiguousarray(array)


def _checked_band(band) -> float | None:
    if band is None:
        return None
    if not _is_real(band) or np.isnan(band) or band < 0:
        raise ConfigError(
            f"DTW band {band!r} is not a number >= 0",
            "band",
            "Give the Sakoe-Chiba half-width in samples (e.g. 100), or None for no band",
        )
    return float(band)


def _band_limits(n: int, m: int, band: float | None) -> tuple[np.ndarray, np.ndarray]:
    """First and last allowed column of every row of the N x M cost matrix.

    Cell ``(i, j)`` is allowed when ``|i / (N - 1) - j / (M - 1)| * max(N - 1, M - 1) <= w``:
    its distance to the straight line from ``(0, 0)`` to ``(N - 1, M - 1)``, counted in
    samples of the longer sequence, is at most the half-width ``w``. ``w`` is raised to at
    least half the length ratio ``max(N - 1, M - 1) / min(N - 1, M - 1)``, which makes the rows'
    column ranges touch, so a path to the corner always exists.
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


def _checked_coarse_samples(coarse_samples) -> int | None:
    if coarse_samples is None:
        return None
    if not _is_integer(coarse_samples) or coarse_samples < 2:
        raise ConfigError(
            f"coarse DTW size {coarse_samples!r} is not an integer >= 2",
            "coarse_samples",
            f"Give e.g. {COARSE_SAMPLES}, or None for the exact DTW of every cell",
        )
    return int(coarse_samples)


def _block_means(values: np.ndarray, size: int) -> np.ndarray:
    """Means (ceil(N / size), D) of consecutive blocks of ``size`` rows of ``values`` (N, D)."""
    starts = np.arange(0, len(values), size)
    counts = np.diff(np.append(starts, len(values)))
    return np.add.reduceat(values, starts, axis=0) / counts[:, None]


def _window_limits(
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


def _coarse_to_fine_limits(
    a: np.ndarray, b: np.ndarray, squared: bool, coarse_samples: int
) -> tuple[np.ndarray, np.ndarray]:
    """Row limits of the fine DTW of ``a`` (N, D) and ``b`` (M, D) around their coarse path.

    Each sequence is replaced by the means of blocks of ``ceil(T / coarse_samples)`` samples
    (its own block size, so recordings at different rates both keep their shape), those are
    aligned exactly, and the fine DTW searches :data:`COARSE_RADIUS` blocks around that path.
    Its cells, hence memory and time, grow linearly with the number of samples.
    """
    blocks = (-(-len(a) // coarse_samples), -(-len(b) // coarse_samples))  # ceil
    coarse_a, coarse_b = _block_means(a, blocks[0]), _block_means(b, blocks[1])
    full = _band_limits(len(coarse_a), len(coarse_b), None)
    cost, path = _dtw_kernel(coarse_a, coarse_b, full[0], full[1], squared)
    if not np.isfinite(cost):
        raise _overflow(cost)
    return _window_limits(len(a), len(b), blocks, path, COARSE_RADIUS)


def _overflow(cost: float) -> DemonstrationError:
    return DemonstrationError(
        f"the DTW cost overflowed to {cost}",
        fix="Positions must be in metres; check the units of the input",
    )


def _dtw_checked(
    a: np.ndarray, b: np.ndarray, band: float | None, squared: bool, coarse_samples: int | None = COARSE_SAMPLES
) -> DTWResult:
    if band is None and coarse_samples is not None and max(len(a), len(b)) > coarse_samples:
        lo, hi = _coarse_to_fine_limits(a, b, squared, coarse_samples)
    else:
        lo, hi = _band_limits(len(a), len(b), band)
    cost, path = _dtw_kernel(a, b, lo, hi, squared)
    if not np.isfinite(cost):
        raise _overflow(cost)
    path.flags.writeable = False
    return DTWResult(cost=float(cost), path=path)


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
        :data:`COARSE_RADIUS` blocks of that coarse path. Memory and time are then about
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
    a = _checked_sequence(a, "sequence a")
    b = _checked_sequence(b, "sequence b")
    if a.shape[1] != b.shape[1]:
        raise DemonstrationError(
            f"sequence a has {a.shape[1]} columns and sequence b has {b.shape[1]}",
            fix="Give both sequences the same coordinates, e.g. x, y, z",
        )
    return _dtw_checked(a, b, _checked_band(band), bool(squared), _checked_coarse_samples(coarse_samples))


# --------------------------------------------------------------------------------------------
# Alignment of several demonstrations
# --------------------------------------------------------------------------------------------


def _interpolate_rows(values: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Sample ``values`` (T, ...) at fractional row ``indices`` (L,) by linear interpolation."""
    if len(values) == 1:
        return np.repeat(values, len(indices), axis=0)
    lower = np.minimum(np.floor(indices).astype(np.int64), len(values) - 2)
    weight = (indices - lower).reshape((-1,) + (1,) * (values.ndim - 1))
    return (1.0 - weight) * values[lower] + weight * values[lower + 1]


@dataclass(frozen=True, eq=False)
class Alignment:
    """Demonstrations lined up on a common axis of L aligned samples.

    Parameters
    ----------
    reference : int
        Index of the reference demonstration, the one with the least total DTW cost.
    indices : tuple of ndarray, each shape (L,)
        For demonstration k, the (possibly fractional) sample index of that demonstration at
        every aligned sample; non-decreasing, from 0 to ``T_k - 1``. Read-only.
    costs : ndarray, shape (K,)
        DTW cost of each demonstration to the reference (0 for the reference), metres.
    total_costs : ndarray, shape (K,)
        Sum of the DTW costs of each demonstration to all others, metres.
    n_samples : tuple of int
        Number of samples ``T_k`` of each demonstration.
    """

    reference: int
    indices: tuple[np.ndarray, ...]
    costs: np.ndarray
    total_costs: np.ndarray
    n_samples: tuple[int, ...]

    @property
    def length(self) -> int:
        """Number L of aligned samples."""
        return len(self.indices[0])

    def apply(self, values: np.ndarray, k: int) -> np.ndarray:
        """Sample a per-sample array of demonstration ``k`` on the common axis.

        Fractional indices are linearly interpolated. Interpolated quaternions are not unit:
        make them continuous first (:func:`canalsa.core.geometry.make_quaternions_continuous`) and
        renormalise the result.

        Parameters
        ----------
        values : ndarray, shape (T_k, ...)
            Positions (T_k, 3), gripper (T_k,), quaternions (T_k, 4), ...
        k : int
            Index of the demonstration.

        Returns
        -------
        ndarray, shape (L, ...)

        Raises
        ------
        ConfigError
            When ``k`` is not a demonstration index.
        DemonstrationError
            When ``values`` does not have ``T_k`` rows or holds NaN or inf.
        """
        if not _is_integer(k) or not 0 <= k < len(self.indices):
            raise ConfigError(
                f"demonstration index {k!r} is out of range",
                fix=f"Give an integer from 0 to {len(self.indices) - 1}",
            )
        values = np.asarray(values, dtype=float)
        if values.ndim == 0 or len(values) != self.n_samples[k]:
            raise DemonstrationError(
                f"values have shape {values.shape}, expected {self.n_samples[k]} rows",
                f"demonstration {k}",
                "Give one row per sample of that demonstration",
            )
        bad = ~np.isfinite(values.reshape(len(values), -1)).all(axis=1)
        if bad.any():
            raise DemonstrationError(
                "value is NaN or infinite",
                f"demonstration {k}, sample {int(np.flatnonzero(bad)[0])}",
                "Remove or interpolate the broken samples before aligning",
            )
        return _interpolate_rows(values, self.indices[k])


def _mean_index_per_reference_sample(path: np.ndarray, n_reference: int) -> np.ndarray:
    """Collapse a (reference, demo) warping path (L, 2) to one demo index per reference sample.

    The mean of the demo samples matched to each reference sample, except that the ends map to
    the demo's ends (the path starts at (0, 0) and ends at its last cell), so no aligned
    demonstration loses its start or end. The result stays non-decreasing.
    """
    counts = np.bincount(path[:, 0], minlength=n_reference)
    sums = np.bincount(path[:, 0], weights=path[:, 1], minlength=n_reference)
    indices = sums / counts
    indices[0], indices[-1] = path[0, 1], path[-1, 1]
    return indices


def align_demonstrations(
    position_list: Sequence[np.ndarray], band: float | None = None, coarse_samples: int | None = COARSE_SAMPLES
) -> Alignment:
    """Align two or more demonstrations to a reference with DTW.

    The reference is the demonstration with the least total DTW cost to all others (the first
    one on ties, so with two demonstrations it is demonstration 0). The common axis is:

    - with 2 demonstrations, the warping path itself (L = path length), as GeoSACS does: each
      aligned sample is one path cell, and both index arrays are integers;
    - with 3 or more, the reference's samples (L = T_ref): the index of every other
      demonstration is the mean of its samples that DTW matched to that reference sample
      (fractional, used with linear interpolation by :meth:`Alignment.apply`); the first and
      last reference samples map to the demonstration's first and last samples, so every
      aligned demonstration keeps its start and end.

    Parameters
    ----------
    position_list : sequence of ndarray, each shape (T_k, 3)
        Positions of K >= 2 demonstrations, metres.
    band : float, optional
        Sakoe-Chiba half-width passed to :func:`dtw`.
    coarse_samples : int or None
        Size of the coarse alignment of long demonstrations, passed to :func:`dtw`.

    Returns
    -------
    Alignment

    Raises
    ------
    DemonstrationError
        With fewer than two demonstrations, or one that is not an (T, D) array of finite numbers.
    ConfigError
        When ``band`` or ``coarse_samples`` is invalid.
    """
    sequences = [_checked_sequence(p, f"demonstration {k}") for k, p in enumerate(position_list)]
    if len(sequences) < 2:
        raise DemonstrationError(
            f"{len(sequences)} demonstration(s) given, alignment needs at least 2",
            fix="Record a second demonstration of the same task",
        )
    if len({s.shape[1] for s in sequences}) > 1:
        raise DemonstrationError(
            f"demonstrations have different numbers of columns {[s.shape[1] for s in sequences]}",
            fix="Give every demonstration the same coordinates, e.g. x, y, z",
        )
    band = _checked_band(band)
    coarse_samples = _checked_coarse_samples(coarse_samples)
    count = len(sequences)
    pair_costs = np.zeros((count, count))
    paths = {}
    for k in range(count):
        for other in range(k + 1, count):
            result = _dtw_checked(sequences[k], sequences[other], band, False, coarse_samples)
            pair_costs[k, other] = pair_costs[other, k] = result.cost
            paths[k, other] = result.path
            paths[other, k] = result.path[:, ::-1]
    total_costs = pair_costs.sum(axis=1)
    reference = int(np.argmin(total_costs))
    n_reference = len(sequences[reference])

    indices = []
    for k in range(count):
        if k == reference:
            axis = paths[reference, 1 - reference][:, 0] if count == 2 else np.arange(n_reference)
        elif count == 2:
            axis = paths[reference, k][:, 1]
        else:
            axis = _mean_index_per_reference_sample(paths[reference, k], n_reference)
        indices.append(read_only(axis))
    return Alignment(
        reference=reference,
        indices=tuple(indices),
        costs=read_only(pair_costs[reference]),
        total_costs=read_only(total_costs),
        n_samples=tuple(len(s) for s in sequences),
    )


# --------------------------------------------------------------------------------------------
# Step filter + splines
# --------------------------------------------------------------------------------------------


def default_step(n_samples: int, fraction: float = CanalConfig.step_fraction) -> int:
    """Step of the step filter: ``max(1, floor(fraction * n_samples))``.

    The default fraction, :attr:`CanalConfig.step_fraction` (0.1, GeoSACS's), keeps about 11 knots.
    """
    return max(1, int(fraction * n_samples))


def step_filter_indices(n_samples: int, step: int | None = None) -> np.ndarray:
    """Indices of the samples the step filter keeps.

    Every ``step``-th sample from 0, and always the last one. When the last regular sample is
    closer than ``step / 2`` to the end, it is replaced by the last sample instead of adding a
    very short final interval, which would let noise decide the curve's end tangent.

    Parameters
    ----------
    n_samples : int
        Number L >= 2 of aligned samples.
    step : int, optional
        Keep every ``step``-th sample; default :func:`default_step`.

    Returns
    -------
    ndarray of int, shape (n_kept,)
        Strictly increasing, from 0 to ``n_samples - 1``.

    Raises
    ------
    DemonstrationError
        When ``n_samples < 2``.
    ConfigError
        When ``step`` is not an integer >= 1.
    """
    if n_samples < 2:
        raise DemonstrationError(
            f"{n_samples} aligned sample(s), a spline needs at least 2",
            fix="Give longer demonstrations",
        )
    if step is None:
        step = default_step(n_samples)
    if not _is_integer(step) or step < 1:
        raise ConfigError(
            f"step filter step {step!r} is not an integer >= 1", "step", "Use e.g. 10, or None for L // 10"
        )
    kept = np.arange(0, n_samples, int(step))
    last = n_samples - 1
    if kept[-1] != last:
        if len(kept) > 1 and 2 * (last - kept[-1]) < step:
            kept[-1] = last
        else:
            kept = np.append(kept, last)
    return kept


def _knot_parameters(kept: np.ndarray, n_samples: int, parameters: np.ndarray | None) -> np.ndarray:
    """Curve parameter u of the kept samples: ``parameters[kept]``, or the normalised index."""
    if parameters is None:
        return kept / (n_samples - 1)
    parameters = np.asarray(parameters, dtype=float)
    u = parameters[kept] if parameters.shape == (n_samples,) else None
    if u is None or u[0] != 0.0 or u[-1] != 1.0 or (np.diff(u) <= 0.0).any():
        raise ConfigError(
            "spline parameters must be one value per aligned sample, from 0 to 1, increasing at the kept samples",
            "parameters",
            "Use chord_length_parameters() or leave them out",
        )
    return u


def chord_length_parameters(values: np.ndarray, step: int | None = None, uniform_share: float = 0.1) -> np.ndarray:
    """Curve parameters of aligned samples by the chord length between step-filtered samples.

    Fitting the spline against chord length instead of sample index keeps it from
    overshooting where the demonstrator slowed down (hesitations at the ends): with the index
    parameter, a slow start makes a not-a-knot cubic swing backwards by a few millimetres.

    Parameters
    ----------
    values : ndarray, shape (L, D)
        Aligned samples, e.g. the mean of the aligned demonstrations' positions, metres.
    step : int, optional
        Step of the step filter, as in :func:`step_filter_spline`.
    uniform_share : float
        Share of the normalised index mixed in, so that the parameter increases strictly even
        where the samples do not move.

    Returns
    -------
    ndarray, shape (L,)
        Non-decreasing parameters from 0 to 1, linear in the index between kept samples.
    """
    values = np.asarray(values, dtype=float).reshape(len(values), -1)
    kept = step_filter_indices(len(values), step)
    chords = np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(values[kept], axis=0), axis=1))))
    index_share = kept / kept[-1]
    u_kept = index_share if chords[-1] <= 0.0 else (1 - uniform_share) * chords / chords[-1] + uniform_share * index_share
    u = np.interp(np.arange(len(values)), kept, u_kept)
    u[0], u[-1] = 0.0, 1.0
    return u


def step_filter_spline(values: np.ndarray, step: int | None = None, parameters: np.ndarray | None = None) -> CubicSpline:
    """Step filter plus not-a-knot cubic spline through aligned samples.

    Parameters
    ----------
    values : ndarray, shape (L,) or (L, D)
        Aligned samples, e.g. the mean of the aligned demonstrations' positions (L, 3).
    step : int, optional
        Keep every ``step``-th sample (and the last); default ``max(1, L // 10)``, about 11
        knots, which is the intended smoothing.
    parameters : ndarray, shape (L,), optional
        Curve parameter of every aligned sample, from 0 to 1 (e.g.
        :func:`chord_length_parameters`); default the normalised index ``i / (L - 1)``.

    Returns
    -------
    scipy.interpolate.CubicSpline
        ``spline(u)`` has shape (M,) or (M, D) for u of shape (M,), u in [0, 1], 0 at the first
        sample and 1 at the last. It passes exactly through the kept samples.

    Raises
    ------
    DemonstrationError
        When there are fewer than 2 samples or a value is NaN or infinite.
    ConfigError
        When ``step`` is invalid.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim not in (1, 2):
        raise DemonstrationError(
            f"values have shape {values.shape}, expected (L,) or (L, D)", fix="Give one row per aligned sample"
        )
    _check_finite_rows(values.reshape(len(values), -1), "aligned values")
    kept = step_filter_indices(len(values), step)
    u = _knot_parameters(kept, len(values), parameters)
    return CubicSpline(u, values[kept], axis=0, bc_type="not-a-knot")


def _check_finite_rows(values: np.ndarray, label: str) -> None:
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        raise DemonstrationError(
            "value is NaN or infinite",
            f"{label}, sample {int(np.flatnonzero(bad)[0])}",
            "Remove or interpolate the broken samples",
        )


@dataclass(frozen=True, eq=False)
class RotationCurve:
    """Smooth orientation along the normalised aligned index u in [0, 1].

    Parameters
    ----------
    spline : scipy.spatial.transform.RotationSpline
        Rotation spline through the step-filtered orientations, over u in [0, 1].
    """

    spline: RotationSpline

    def __call__(self, u: np.ndarray | float) -> np.ndarray:
        """Orientations at ``u``.

        Parameters
        ----------
        u : float or ndarray, shape (M,)
            Normalised aligned index, in [0, 1].

        Returns
        -------
        ndarray, shape (M, 4)
            Unit scalar-last quaternions, signs continuous along ``u`` as given.

        Raises
        ------
        ConfigError
            When a ``u`` is outside [0, 1] or not finite.
        """
        u = np.atleast_1d(np.asarray(u, dtype=float))
        if u.ndim != 1 or not ((u >= 0.0) & (u <= 1.0)).all():
            raise ConfigError(
                "orientation curve parameter u must be a 1-D array of values in [0, 1]", fix="Clip u to [0, 1]"
            )
        return make_quaternions_continuous(self.spline(u).as_quat())


def step_filter_rotations(
    quaternions: np.ndarray, step: int | None = None, parameters: np.ndarray | None = None
) -> RotationCurve:
    """Step filter plus rotation spline through aligned orientations.

    The kept samples are the same as :func:`step_filter_spline` keeps for ``L`` samples, and a
    :class:`scipy.spatial.transform.RotationSpline` (C2-continuous angular rate) is fitted
    through them against u = i / (L - 1).

    Parameters
    ----------
    quaternions : ndarray, shape (L, 4)
        Aligned scalar-last quaternions ``(x, y, z, w)``; normalised here.
    step : int, optional
        Keep every ``step``-th sample (and the last); default ``max(1, L // 10)``.
    parameters : ndarray, shape (L,), optional
        Curve parameter of every aligned sample, as in :func:`step_filter_spline`.

    Returns
    -------
    RotationCurve
        Callable ``u -> (M, 4)`` unit quaternions, equal to the kept samples at their u (up to sign).

    Raises
    ------
    DemonstrationError
        When the array is not (L, 4) with L >= 2, holds NaN or inf, or a quaternion has zero norm.
    ConfigError
        When ``step`` is invalid.
    """
    quaternions = np.asarray(quaternions, dtype=float)
    if quaternions.ndim != 2 or quaternions.shape[1] != 4:
        raise DemonstrationError(
            f"quaternions have shape {quaternions.shape}, expected (L, 4)",
            fix="Give one scalar-last quaternion (x, y, z, w) per aligned sample",
        )
    _check_finite_rows(quaternions, "aligned quaternions")
    norms = np.linalg.norm(quaternions, axis=1)
    if (norms < 1e-6).any():
        raise DemonstrationError(
            "quaternion has zero norm",
            f"aligned quaternions, sample {int(np.flatnonzero(norms < 1e-6)[0])}",
            "A quaternion must describe a rotation; check the column order (x, y, z, w)",
        )
    kept = step_filter_indices(len(quaternions), step)
    rotations = Rotation.from_quat(quaternions[kept] / norms[kept, None])
    return RotationCurve(RotationSpline(_knot_parameters(kept, len(quaternions), parameters), rotations))


# --------------------------------------------------------------------------------------------
# Arc-length resampling
# --------------------------------------------------------------------------------------------


def _sampled_arc_length(curve: Callable[[np.ndarray], np.ndarray], u: np.ndarray) -> np.ndarray:
    points = np.asarray(curve(u), dtype=float)
    if points.ndim != 2 or len(points) != len(u):
        raise DemonstrationError(
            f"the curve returned shape {points.shape} for {len(u)} parameters, expected ({len(u)}, D)",
            fix="Give a curve u -> points of shape (M, 3), e.g. a CubicSpline",
        )
    _check_finite_rows(points, "curve")
    return arc_length(points)


def resample_by_arc_length(
    curve: Callable[[np.ndarray], np.ndarray], spacing: float
) -> tuple[np.ndarray, np.ndarray]:
    """Parameters of a curve equally spaced in arc length.

    The number of points is ``n = max(2, round(length / spacing) + 1)`` and they are exactly
    ``length / (n - 1)`` apart along the curve, from u = 0 to u = 1. The arc length is
    measured as the cumulative chord on a dense sampling; a first uniform-in-u sampling is
    inverted to get a second one nearly uniform in arc length (at least 20 samples per output
    interval), which is measured again and inverted by linear interpolation. This stays
    accurate when the parameter speed of the curve varies strongly.

    Parameters
    ----------
    curve : callable
        ``curve(u)`` for u of shape (M,) in [0, 1] returns points of shape (M, D), metres;
        e.g. the :class:`~scipy.interpolate.CubicSpline` of the mean directrix.
    spacing : float
        Wanted distance between consecutive points along the curve, metres, > 0.

    Returns
    -------
    u_values : ndarray, shape (n,)
        Non-decreasing curve parameters, ``u_values[0] = 0`` and ``u_values[-1] = 1``.
    s_values : ndarray, shape (n,)
        Arc length at each parameter, metres: ``linspace(0, length, n)``.

    Raises
    ------
    ConfigError
        When ``spacing`` is not a finite number > 0.
    DemonstrationError
        When the curve returns a wrong shape, NaN or inf, has zero length, or would need more
        than :data:`MAX_RESAMPLED_POINTS` points (checked before they are allocated).
    """
    if not _is_real(spacing) or not np.isfinite(spacing) or spacing <= 0:
        raise ConfigError(
            f"disk spacing {spacing!r} is not a number > 0", "spacing", "Give the spacing in metres, e.g. 0.005"
        )
    u_uniform = np.linspace(0.0, 1.0, _ARC_MIN_SAMPLES)
    s_uniform = _sampled_arc_length(curve, u_uniform)
    if s_uniform[-1] <= 0.0:
        raise DemonstrationError(
            "the curve has zero length",
            fix="The demonstrations do not move; record them again",
        )
    n_points = max(2, round(s_uniform[-1] / spacing) + 1)
    if n_points > MAX_RESAMPLED_POINTS:
        raise DemonstrationError(
            f"the curve is {s_uniform[-1]:.4g} m long: {n_points} points {spacing:g} m apart, more than "
            f"{MAX_RESAMPLED_POINTS}",
            fix=f"Use a spacing of at least {s_uniform[-1] / (MAX_RESAMPLED_POINTS - 1):.2g} m, or check the units",
        )
    n_dense = max(_ARC_MIN_SAMPLES, _ARC_OVERSAMPLE * (n_points - 1) + 1)
    u_dense = np.interp(np.linspace(0.0, s_uniform[-1], n_dense), s_uniform, u_uniform)
    u_dense[0], u_dense[-1] = 0.0, 1.0
    s_dense = _sampled_arc_length(curve, u_dense)
    length = s_dense[-1]
    n_points = max(2, round(length / spacing) + 1)
    s_values = np.linspace(0.0, length, n_points)
    u_values = np.interp(s_values, s_dense, u_dense)
    u_values[0], u_values[-1] = 0.0, 1.0
    return u_values, s_values
