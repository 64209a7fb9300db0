"""Canal smoothing: time and disk crossings before/after on the bundled tasks and the TLGC sets.

Run ``python benchmarks/bench_smoothing.py``; prints one JSON object. TLGC sets are read from
``../shared/data/tlgc/*.mat`` next to the repository and skipped where absent; their units are
not metres, so the build spacing is scaled to each set's extent (1/200) as the tests do.
"""

from __future__ import annotations

import json
import statistics
import time
from pathlib import Path

import numpy as np
import scipy.io

from canalsa import Demonstration
from canalsa.core.build import build_canal
from canalsa.core.canal_config import CanalConfig
from canalsa.core.smoothing import smooth_canal
from canalsa.tasks import TASKS, bundled_demonstrations

TLGC_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "tlgc"


def _tlgc_canals() -> dict:
    canals = {}
    for path in sorted(TLGC_DIR.glob("*.mat")):
        cells = scipy.io.loadmat(path)["smoothData"][0]
        demos = [Demonstration(np.asarray(c, dtype=float), source=f"{path.name}[{k}]") for k, c in enumerate(cells)]
        extent = max(d.extent for d in demos)
        canals[f"tlgc/{path.stem}"] = build_canal(demos, CanalConfig(spacing=extent / 200, radius_floor=extent / 500))
    return canals


def _measure(canal, repeats: int) -> dict:
    result = smooth_canal(canal)  # warm-up (numba caches of the correction axes)
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        result = smooth_canal(canal)
        times.append(time.perf_counter() - started)
    return {
        "disks": canal.n_disks,
        "radius_over_spacing_max": round(float(canal.radii.max() / canal.spacing), 1),
        "end_kinds": list(result.end_kinds),
        "crossings_before": result.intersections_before,
        "crossings_after": result.intersections_after,
        "radius_reduced_disks": result.radius_reduced,
        "max_tangent_change_deg": round(float(np.degrees(result.max_tangent_change)), 2),
        "optimiser_evaluations": result.evaluations,
        "median_ms": round(statistics.median(times) * 1000, 2),
    }


def run(repeats: int = 5) -> dict:
    """Smooth every bundled task canal and every TLGC canal; returns a JSON-ready dictionary."""
    canals = {f"task/{task}": build_canal(bundled_demonstrations(task)) for task in TASKS}
    canals.update(_tlgc_canals())
    results = {name: _measure(canal, repeats) for name, canal in canals.items()}
    results["budget_ms"] = 500.0
    results["all_within_budget"] = all(r["median_ms"] <= 500.0 for r in results.values() if isinstance(r, dict))
    results["all_crossing_free"] = all(r["crossings_after"] == 0 for r in results.values() if isinstance(r, dict))
    return results


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
