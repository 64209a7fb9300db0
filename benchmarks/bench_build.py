"""Canal build time: two ~1000-sample and two 5000-sample demonstrations (budget: 10 ms for ~1000).

Run ``python benchmarks/bench_build.py``; prints one JSON object.
"""

from __future__ import annotations

import json
import resource
import statistics
import time
import tracemalloc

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


def run() -> dict:
    """Measure the canal build; returns a JSON-ready dictionary."""
    results = {}
    for n, repeats in ((1000, 30), (5000, 5)):
        demos = human_like_pair(n)
        seconds = _median_seconds(lambda: build_canal(demos), repeats)
        tracemalloc.start()
        canal = build_canal(demos)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        results[f"build_{n}_samples"] = {
            "samples": [d.n_samples for d in demos],
            "disks": canal.n_disks,
            "median_ms": round(seconds * 1000, 3),
            "peak_python_allocations_mb": round(peak / 2**20, 2),
        }
    results["process_peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
    results["build_budget_ms"] = 10.0
    results["build_within_budget"] = results["build_1000_samples"]["median_ms"] <= 10.0
    return results


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
