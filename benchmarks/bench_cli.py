"""CLI latency: ``canalsa --help``, ``--version``, ``build`` end to end, and each subcommand's imports.

A newcomer's first impression is how fast the command answers. Goals (issue 12): ``--help`` and
``--version`` in at most 0.3 s, ``build`` of the bundled demonstrations in at most 1 s, end to
end, in a fresh process.

Reported, each the median of fresh processes:

* ``python_startup_s``, ``help_s``, ``version_s``, ``build_s``: wall and CPU;
* ``build_cold_cache_s``: ``build`` with an empty numba cache (``NUMBA_CACHE_DIR``): the very
  first build after installing. The build of the bundled demonstrations imports neither numba
  nor scipy (``tests/test_build_imports.py``), so it costs what a later build does;
* ``numba_first_load_s``: in one process, the first call of the cached numba DTW kernel (numba's
  import, its target set-up and loading the cached machine code), against a later call: what
  an alignment beyond ``WAVEFRONT_CELLS`` cells, or a long smoothing, pays once;
* ``subcommand_help_s``: ``canalsa SUBCOMMAND --help`` for each subcommand (must stay light);
* ``subcommand_import_s``: the import of the modules each subcommand loads when it runs.

The child processes run with bytecode caching on (``PYTHONDONTWRITEBYTECODE`` removed), as an
installed package has its ``.pyc`` files: otherwise every run compiles canalsa's modules again
(about 0.07 s of CPU time).

Run ``python benchmarks/bench_cli.py`` (``--repeats N``); prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from canalsa.tasks import bundled_demonstration_paths

#: What each subcommand imports when it runs (its ``--help`` imports none of it).
SUBCOMMAND_MODULES = {
    "cli (--help)": ["canalsa.cli"],
    "build": ["canalsa.formats", "canalsa.core.build", "canalsa.core.smoothing"],
    "info": ["canalsa.core.canal"],
    "plot": ["canalsa.core.canal", "canalsa.plotting"],
    "controls": ["canalsa.devices.cheatsheet"],
    "demo / run": ["canalsa.launch", "canalsa.robots.sim"],
    "record": ["canalsa.recording.session", "canalsa.recording.partial"],
    "eval": ["canalsa.evaluation.simulated_study", "canalsa.evaluation.report"],
    "calibrate": ["canalsa.evaluation.calibration", "canalsa.evaluation.calibration_report"],
    "place": ["canalsa.robots.sim.place", "canalsa.robots.sim.reach"],
    "study": ["canalsa.study.statistics", "canalsa.study.plots"],
    "viewer": ["canalsa.viewer"],
}

#: Subcommands whose ``--help`` is timed.
SUBCOMMANDS = ["build", "demo", "run", "record", "eval", "study compare", "study alignment"]


def _seconds(command: list[str], repeats: int, env: dict | None = None, before=None) -> float:
    """Median wall time of ``command`` in fresh processes."""
    return _timed(command, repeats, env, before)["wall"]


#: The children's environment: this one with bytecode caching on.
CHILD_ENV = {name: value for name, value in os.environ.items() if name != "PYTHONDONTWRITEBYTECODE"}


def _timed(command: list[str], repeats: int, env: dict | None = None, before=None) -> dict[str, float]:
    """Median wall and CPU (user + system) seconds of ``command``; CPU time is what a busy machine
    inflates least (on 2 shared cores the wall time can be several times the CPU time)."""
    env = CHILD_ENV if env is None else env
    walls, cpus = [], []
    for _ in range(repeats):
        if before is not None:
            before()
        usage = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True, env=env)
        walls.append(time.perf_counter() - started)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - usage.ru_utime + after.ru_stime - usage.ru_stime)
    return {"wall": statistics.median(walls), "cpu": statistics.median(cpus)}


def _import_seconds(modules: list[str], repeats: int) -> float:
    code = f"import time; t = time.perf_counter(); import {', '.join(modules)}; print(time.perf_counter() - t)"
    values = []
    for _ in range(repeats):
        output = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True, env=CHILD_ENV)
        values.append(float(output.stdout.strip()))
    return statistics.median(values)


_FIRST_LOAD = """
import time
import numpy as np
from canalsa.tasks import bundled_demonstrations
from canalsa.core.align.band import band_limits
a, b = (np.ascontiguousarray(d.positions) for d in bundled_demonstrations("relocation"))
lo, hi = band_limits(len(a), len(b), None)
t = time.perf_counter()
from canalsa.core.align.kernel import dtw_kernel
dtw_kernel(a, b, lo, hi, False); first = time.perf_counter() - t
t = time.perf_counter(); dtw_kernel(a, b, lo, hi, False); later = time.perf_counter() - t
print(first, later)
"""


def _numba_first_load(repeats: int) -> dict:
    firsts, laters = [], []
    for _ in range(repeats):
        output = subprocess.run([sys.executable, "-c", _FIRST_LOAD], check=True, capture_output=True, text=True, env=CHILD_ENV)
        first, later = map(float, output.stdout.split())
        firsts.append(first)
        laters.append(later)
    return {"first_call_s": statistics.median(firsts), "later_call_s": statistics.median(laters)}


def run(repeats: int = 5) -> dict:
    canalsa = [sys.executable, "-m", "canalsa"]
    demos = [str(p) for p in bundled_demonstration_paths("relocation")]
    with tempfile.TemporaryDirectory() as folder:
        output = str(Path(folder) / "canal.npz")
        build = [*canalsa, "build", *demos, "-o", output, "--force"]
        subprocess.run(build, check=True, capture_output=True, env=CHILD_ENV)  # writes the bytecode caches
        results = {
            "python_startup_s": _timed([sys.executable, "-c", "pass"], repeats),
            "help_s": _timed([*canalsa, "--help"], repeats),
            "version_s": _timed([*canalsa, "--version"], repeats),
            "build_s": _timed(build, repeats),
        }
        cold = Path(folder) / "numba-cache"

        def empty_cache() -> None:
            subprocess.run(["rm", "-rf", str(cold)], check=True)

        env = dict(CHILD_ENV, NUMBA_CACHE_DIR=str(cold))
        results["build_cold_cache_s"] = _timed(build, max(1, repeats // 2), env=env, before=empty_cache)
    results["numba_first_load_s"] = _numba_first_load(3)
    results["subcommand_help_s"] = {name: _seconds([*canalsa, *name.split(), "--help"], 3) for name in SUBCOMMANDS}
    results["subcommand_import_s"] = {name: _import_seconds(modules, 3) for name, modules in SUBCOMMAND_MODULES.items()}
    return results


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    print(json.dumps(run(parser.parse_args().repeats), indent=2))
