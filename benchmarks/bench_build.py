"""Canal build time and memory against the number of samples (budget: 10 ms for ~1000).

Two demonstrations of the same motion recorded with 1k, 10k and 100k samples (100 s at 1 kHz)
each: median build time, and the peak resident memory of a fresh process that builds once
(issue budget: 2 x 100k in <= 5 s and <= 500 MB). The 1k pair is also timed in this process
after warm-up, with numba loaded (the 10 ms budget: the compiled DTW, as in a process that has
numba already), and as a fresh ``canalsa build`` runs it, in numpy without importing numba
(``build_1000_samples_numpy_ms``; the same canal).

Run ``python benchmarks/bench_build.py``; prints one JSON object.
"""

from __future__ import annotations

import json
import resource
import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from canalsa import Demonstration
from canalsa.core.build import build_canal


def human_like_pair(n: int, seed: int = 0) -> list[Demonstration]:
    """Two relocation-like demonstrations of about ``n`` samples with tremor and orientations."""
    rng = np.random.default_rng(seed)
    demos = []
    for k, (count, lift, lateral) in enumerate(((n, 0.30, 0.0), (int(n * 0.8), 0.36, 0.04))):
        t = np.linspace(0.0, 1.0, count)
        phase = t**3 * (10 - 15 * t + 6 * t**2)
        positions = np.c_[
            0.45 + lateral * np.sin(np.pi * phase), -0.4 * np.cos(np.pi * phase), 0.4 + lift * np.sin(np.pi * phase)
        ] + rng.normal(0.0, 0.0008, (count, 3))
        orientations = Rotation.from_euler("xyz", np.c_[np.pi + 0 * t, 0.2 * phase, 0.5 * phase]).as_quat()
        demos.append(Demonstration(positions, orientations, gripper=(phase > 0.05).astype(float), source=f"bench[{k}]"))
    return demos


def _median_seconds(function, repeats: int) -> float:
    function()  # warm-up (numba compilation, caches)
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


#: Samples of the first demonstration of each measured pair (the second has 80 % of them).
SAMPLE_COUNTS = (1000, 10_000, 100_000)


def _peak_rss_mb() -> float:
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)


def measure_in_this_process(n: int, repeats: int) -> dict:
    """Build the ``n``-sample pair: median seconds after a warm-up, disks, this process's peak RSS."""
    demos = human_like_pair(n)
    rss_before = _peak_rss_mb()
    seconds = _median_seconds(lambda: build_canal(demos), repeats)
    return {
        "samples": [d.n_samples for d in demos],
        "disks": build_canal(demos).n_disks,
        "median_s": round(seconds, 4),
        "peak_rss_mb": _peak_rss_mb(),
        "peak_rss_before_build_mb": rss_before,
    }


def _measure_in_fresh_process(n: int, repeats: int) -> dict:
    command = [sys.executable, str(Path(__file__).resolve()), "--samples", str(n), "--repeats", str(repeats)]
    return json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def run() -> dict:
    """Measure the canal build; returns a JSON-ready dictionary."""
    results = {f"build_2x{n}_samples": _measure_in_fresh_process(n, 3 if n > 10_000 else 5) for n in SAMPLE_COUNTS}
    demos = human_like_pair(1000)
    import canalsa.core.align.kernel  # noqa: F401  (numba loaded: the core takes its kernels)
    from canalsa.core import compiled

    numba_imported = compiled.numba_imported
    compiled.numba_imported = lambda: False
    try:
        numpy_seconds = _median_seconds(lambda: build_canal(demos), 30)
    finally:
        compiled.numba_imported = numba_imported
    seconds = _median_seconds(lambda: build_canal(demos), 30)
    tracemalloc.start()
    build_canal(demos)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    results["build_1000_samples_median_ms"] = round(seconds * 1000, 3)
    results["build_1000_samples_numpy_ms"] = round(numpy_seconds * 1000, 3)
    results["build_1000_samples_python_allocations_mb"] = round(peak / 2**20, 2)
    results["build_budget_ms"] = 10.0
    results["build_within_budget"] = seconds * 1000 <= 10.0
    largest = results[f"build_2x{SAMPLE_COUNTS[-1]}_samples"]
    results["build_100k_within_budget"] = largest["median_s"] <= 5.0 and largest["peak_rss_mb"] <= 500.0
    return results


if __name__ == "__main__":
    if "--samples" in sys.argv:
        arguments = dict(zip(sys.argv[1::2], sys.argv[2::2]))
        print(json.dumps(measure_in_this_process(int(arguments["--samples"]), int(arguments["--repeats"]))))
    else:
        print(json.dumps(run(), indent=2))
