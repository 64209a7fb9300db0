"""``canalsa build`` of the bundled demonstrations stays fast: it imports neither scipy nor numba.

``import scipy.interpolate`` / ``scipy.spatial.transform`` and ``import numba`` (with its kernels)
each cost a fresh process more than the whole build; the build path has its own splines,
rotations and numpy recursions instead (issue 12). The canal it writes must equal the one built
in this process, whose code may take the numba kernels (numba is often loaded here by then).
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from canalsa import Canal
from canalsa.core.build import build_canal
from canalsa.core.smoothing import smooth_canal
from canalsa.tasks import bundled_demonstration_paths, bundled_demonstrations

#: Packages that must stay off the build path.
HEAVY = ("scipy", "numba", "llvmlite", "matplotlib", "pandas")

_BUILD_AND_LIST_MODULES = """
import json, sys
from canalsa.cli import main
status = main(sys.argv[1:])
print(json.dumps({"status": status, "modules": sorted({name.split(".")[0] for name in sys.modules})}))
"""


def test_build_of_the_bundled_demonstrations_imports_neither_scipy_nor_numba(tmp_path):
    output = tmp_path / "canal.npz"
    for task in ("relocation", "painting"):
        demos = [str(p) for p in bundled_demonstration_paths(task)]
        command = [sys.executable, "-c", _BUILD_AND_LIST_MODULES, "build", *demos, "-o", str(output), "--force"]
        done = subprocess.run(command, capture_output=True, text=True, timeout=600)  # a hang guard only
        assert done.returncode == 0, done.stderr
        report = json.loads(done.stdout.strip().splitlines()[-1])
        assert report["status"] == 0
        assert [name for name in HEAVY if name in report["modules"]] == [], task
        written = Canal.load(output)
        expected = smooth_canal(build_canal(bundled_demonstrations(task))).canal
        for name in ("s", "centers", "tangents", "radii", "x_axes", "y_axes", "handedness", "orientations"):
            assert getattr(written, name).tobytes() == np.asarray(getattr(expected, name)).tobytes(), (task, name)
