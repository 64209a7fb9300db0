"""Benchmark of canalsa's DTW on 3-D random walks: the numba kernel, and the numpy recursion.

Run ``python benchmarks/bench_dtw.py``; it prints one JSON object. Times are medians after a
warm-up call (which loads or compiles the numba kernel). Numba is imported first, so :func:`dtw`
takes the kernel in every case, as in a process that has numba already (the simulator); the
``_numpy`` case times the anti-diagonal recursion a fresh ``canalsa build`` runs instead, up to
``WAVEFRONT_CELLS`` cells (the same result). Memory is the process's peak resident set size
after each case, in MiB; the kernel needs about N * M bytes for its step matrix, the numpy
recursion about 40 bytes per cell.
"""

from __future__ import annotations

import json
import resource
import statistics
import time

import numpy as np

from canalsa.core.align import dtw
from canalsa.core.align.band import band_limits
from canalsa.core.align.kernel import dtw_kernel  # noqa: F401  (numba loaded: dtw() takes the kernel)
from canalsa.core.align.wavefront import dtw_wavefront

#: (name, N, M, band, repeats)
CASES = [
    ("dtw_1000x1000", 1000, 1000, None, 9),
    ("dtw_5000x5000", 5000, 5000, None, 3),
    ("dtw_5000x5000_band250", 5000, 5000, 250, 5),
]


def _random_walk(rng: np.random.Generator, n: int) -> np.ndarray:
    """A 3-D random walk of ``n`` samples with 1 mm steps, metres."""
    return np.cumsum(rng.normal(scale=0.001, size=(n, 3)), axis=0)


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _median_seconds(a: np.ndarray, b: np.ndarray, band: int | None, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        dtw(a, b, band=band)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run() -> dict:
    """Time every case.

    Returns
    -------
    dict
        ``{case: {"median_ms", "repeats", "peak_rss_mib"}}`` plus ``warmup_ms`` and
        ``baseline_rss_mib`` (peak RSS after the warm-up, before the first case).
    """
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    dtw(_random_walk(rng, 10), _random_walk(rng, 10))
    results = {
        "warmup_ms": round(1000.0 * (time.perf_counter() - start), 3),
        "baseline_rss_mib": round(_peak_rss_mib(), 1),
    }
    for name, n, m, band, repeats in CASES:
        a, b = _random_walk(rng, n), _random_walk(rng, m)
        seconds = _median_seconds(a, b, band, repeats)
        results[name] = {
            "median_ms": round(1000.0 * seconds, 3),
            "repeats": repeats,
            "peak_rss_mib": round(_peak_rss_mib(), 1),
        }
    a, b = _random_walk(rng, 1000), _random_walk(rng, 1000)
    lo, hi = band_limits(1000, 1000, None)
    times = []
    for _ in range(9):
        start = time.perf_counter()
        dtw_wavefront(a, b, lo, hi, False)
        times.append(time.perf_counter() - start)
    results["dtw_1000x1000_numpy"] = {
        "median_ms": round(1000.0 * statistics.median(times), 3),
        "repeats": 9,
        "peak_rss_mib": round(_peak_rss_mib(), 1),
    }
    return results


if __name__ == "__main__":
    print(json.dumps(run()))
