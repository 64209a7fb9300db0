"""Two or more demonstrations lined up on one axis: :class:`Alignment`, :func:`align_demonstrations`.

The reference is the demonstration with the least total DTW cost (:func:`~canalsa.core.align.dtw.dtw`)
to the others; every demonstration gets the sample indices that line it up with the reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...errors import ConfigError, DemonstrationError
from ...typed_config import is_integer
from ..demos import check_finite_rows
from ..geometry import read_only
from .coarse import COARSE_SAMPLES
from .dtw import checked_band, checked_coarse_samples, checked_sequence, dtw_checked

__all__ = ["Alignment", "align_demonstrations"]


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
        if not is_integer(k) or not 0 <= k < len(self.indices):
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
        check_finite_rows(values, f"demonstration {k}", "Remove or interpolate the broken samples before aligning")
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
    sequences = [checked_sequence(p, f"demonstration {k}") for k, p in enumerate(position_list)]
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
    band = checked_band(band)
    coarse_samples = checked_coarse_samples(coarse_samples)
    count = len(sequences)
    pair_costs = np.zeros((count, count))
    paths = {}
    for k in range(count):
        for other in range(k + 1, count):
            result = dtw_checked(sequences[k], sequences[other], band, False, coarse_samples)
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

