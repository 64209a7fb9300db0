"""CLI latency: ``canalsa --help``, ``--version``, ``build`` end to end, and each subcommand's imports.

A newcomer's first impression is how fast the command answers. Goals (issue 12): ``--help`` and
``--version`` in at most 0.3 s, ``build`` of the bundled demonstrations in at most 1 s, end to
end, in a fresh process (numba kernels cached on disk after the first run).

Run ``python benchmarks/bench_cli.py``; prints one JSON object (median of fresh processes).
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from canalsa.tasks import bundled_demonstration_paths

#: Modules whose import a subcommand pays before doing anything.
SUBCOMMAND_MODULES = {
    "cli": "canalsa.cli",
    "build": "canalsa.core.build",
    "smoothing": "canalsa.core.smoothing",
    "plot": "canalsa.plotting",
    "record": "canalsa.recording.cli",
    "eval": "canalsa.evaluation.cli",
    "study": "canalsa.study.cli",
    "sim": "canalsa.robots.sim",
    "viewer": "canalsa.viewer",
}


def _seconds(command: list[str], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def _import_seconds(module: str, repeats: int) -> float:
    code = f"import time; t = time.perf_counter(); import {module}; print(time.perf_counter() - t)"
    values = []
    for _ in range(repeats):
        output = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
        values.append(float(output.stdout.strip()))
    return statistics.median(values)


def run(repeats: int = 5) -> dict:
    canalsa = [sys.executable, "-m", "canalsa"]
    demos = [str(p) for p in bundled_demonstration_paths("relocation")]
    with tempfile.TemporaryDirectory() as folder:
        output = str(Path(folder) / "canal.npz")
        build = [*canalsa, "build", *demos, "-o", output, "--force"]
        subprocess.run(build, check=True, capture_output=True)  # fills the numba cache
        results = {
            "python_startup_s": _seconds([sys.executable, "-c", "pass"], repeats),
            "help_s": _seconds([*canalsa, "--help"], repeats),
            "version_s": _seconds([*canalsa, "--version"], repeats),
            "build_s": _seconds(build, repeats),
        }
    results["import_s"] = {name: _import_seconds(module, 3) for name, module in SUBCOMMAND_MODULES.items()}
    return results


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
