"""Canal smoothing: time, disk crossings and radius lowering on the bundled tasks and TLGC sets.

Run ``python benchmarks/bench_smoothing.py``; prints one JSON object. TLGC sets are read from
``../shared/data/tlgc/*.mat`` next to the repository (or ``$CANALSA_TLGC_DIR``) and skipped
where absent. Each is built twice: with the spacing scaled to its extent (1/200) as the tests do
(``tlgc/``), and as ``canalsa build`` does, with the default 5 mm spacing (``tlgc_5mm/``: the
real recordings are in metres; e.g. needle threading gives 345 disks). The synthetic set, in
arbitrary units beyond an arm's reach, is halved. Both the wall-clock and the process CPU time
are given: on a busy machine the CPU time is the steadier of the two. Budget: 40 ms for ~365
disks (issue 12; 0.37 s before the numba kernels). Numba is imported first, so the optimiser runs
its numba kernels, as in a process that has numba already; ``median_cpu_ms_numpy`` is the CPU
time of the numpy code a fresh ``canalsa build`` runs instead (the same result), for the
bundled canals.
"""

from __future__ import annotations

import json
import os
import statistics
import time
from pathlib import Path

import numpy as np
import scipy.io

from canalsa import Demonstration
from canalsa.core import compiled
from canalsa.core.build import build_canal
from canalsa.core.canal_config import CanalConfig
from canalsa.core.smoothing import smooth_canal
from canalsa.tasks import TASKS, bundled_demonstrations

TLGC_DIR = Path(os.environ.get("CANALSA_TLGC_DIR", Path(__file__).resolve().parents[1].parent / "shared" / "data" / "tlgc"))
#: The synthetic TLGC sets reach 3.0004 units from the origin, beyond an arm: halved into metres.
TLGC_SYNTHETIC_SCALE = 0.5
BUDGET_MS = 40.0


def _tlgc_canals() -> dict:
    canals = {}
    for path in sorted(TLGC_DIR.glob("*.mat")):
        scale = TLGC_SYNTHETIC_SCALE if path.stem.startswith("synthetic") else 1.0
        cells = scipy.io.loadmat(path)["smoothData"][0]
        demos = [Demonstration(scale * np.asarray(c, dtype=float), source=f"{path.name}[{k}]") for k, c in enumerate(cells)]
        extent = max(d.extent for d in demos)
        canals[f"tlgc/{path.stem}"] = build_canal(demos, CanalConfig(spacing=extent / 200, radius_floor=extent / 500))
        canals[f"tlgc_5mm/{path.stem}"] = build_canal(demos)
    return canals


def _cpu_ms_without_numba(canal, repeats: int) -> float:
    """Median CPU milliseconds of smoothing as a process without numba does it."""
    numba_imported = compiled.numba_imported
    compiled.numba_imported = lambda: False
    try:
        smooth_canal(canal)
        cpu_times = []
        for _ in range(repeats):
            cpu_started = time.process_time()
            smooth_canal(canal)
            cpu_times.append(time.process_time() - cpu_started)
    finally:
        compiled.numba_imported = numba_imported
    return round(statistics.median(cpu_times) * 1000, 2)


def _measure(canal, repeats: int) -> dict:
    result = smooth_canal(canal)  # warm-up (numba kernels loaded from their cache)
    times, cpu_times = [], []
    for _ in range(repeats):
        started, cpu_started = time.perf_counter(), time.process_time()
        result = smooth_canal(canal)
        times.append(time.perf_counter() - started)
        cpu_times.append(time.process_time() - cpu_started)
    return {
        "disks": canal.n_disks,
        "radius_over_spacing_max": round(float(canal.radii.max() / canal.spacing), 1),
        "end_kinds": list(result.end_kinds),
        "crossings_before": result.intersections_before,
        "crossings_after": result.intersections_after,
        "radius_reduced_disks": result.radius_reduced,
        "max_radius_reduction_percent": round(100.0 * result.max_radius_reduction, 2),
        "max_tangent_change_deg": round(float(np.degrees(result.max_tangent_change)), 2),
        "optimiser_evaluations": result.evaluations,
        "median_ms": round(statistics.median(times) * 1000, 2),
        "median_cpu_ms": round(statistics.median(cpu_times) * 1000, 2),
    }


def run(repeats: int = 5) -> dict:
    """Smooth every bundled task canal and every TLGC canal; returns a JSON-ready dictionary."""
    import canalsa.core.smoothing.cholesky_kernel  # noqa: F401  (numba loaded: the kernels run)

    canals = {f"task/{task}": build_canal(bundled_demonstrations(task)) for task in TASKS}
    canals.update(_tlgc_canals())
    results = {name: _measure(canal, repeats) for name, canal in canals.items()}
    for task in TASKS:
        results[f"task/{task}"]["median_cpu_ms_numpy"] = _cpu_ms_without_numba(canals[f"task/{task}"], repeats)
    results["budget_ms_per_365_disks"] = BUDGET_MS
    results["all_within_budget"] = all(
        r["median_cpu_ms"] <= BUDGET_MS * max(1.0, r["disks"] / 365) for r in results.values() if isinstance(r, dict)
    )
    results["all_crossing_free"] = all(r["crossings_after"] == 0 for r in results.values() if isinstance(r, dict))
    return results


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
