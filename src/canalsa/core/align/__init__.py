"""Alignment of demonstrations: DTW, step filter + cubic spline, arc-length resampling.

A canal is built from demonstrations recorded at different speeds. This package brings them onto
one time axis and turns the aligned samples into smooth curves:

1. :func:`dtw` warps one point sequence onto another with dynamic time warping (numpy by
   anti-diagonals, a numba kernel for large alignments, both exact and equal; Euclidean or
   squared Euclidean local cost, optional Sakoe-Chiba band). Sequences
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

Modules, in that order: :mod:`.band` (the Sakoe-Chiba band), :mod:`.wavefront` (the DTW
recursion in numpy, and the choice of it or :mod:`.kernel`, the numba one),
:mod:`.coarse` (the coarse-to-fine window), :mod:`.dtw` (:func:`dtw`), :mod:`.alignment`
(:class:`Alignment`), :mod:`.step_filter` (step filter and splines) and :mod:`.resampling`
(arc length). Every name below is importable from ``canalsa.core.align``.

Everything is pure: numpy in, numpy out. Quaternions are scalar-last ``(x, y, z, w)``.
"""

from __future__ import annotations

from .alignment import Alignment, align_demonstrations
from .coarse import COARSE_SAMPLES
from .dtw import DTWResult, dtw
from .resampling import MAX_RESAMPLED_POINTS, resample_by_arc_length
from .step_filter import (
    RotationCurve,
    chord_length_parameters,
    default_step,
    step_filter_indices,
    step_filter_rotations,
    step_filter_spline,
)

__all__ = [
    "COARSE_SAMPLES",
    "DTWResult",
    "dtw",
    "Alignment",
    "align_demonstrations",
    "default_step",
    "step_filter_indices",
    "chord_length_parameters",
    "step_filter_spline",
    "RotationCurve",
    "step_filter_rotations",
    "MAX_RESAMPLED_POINTS",
    "resample_by_arc_length",
]
