"""Shared fixtures and helpers of the test suite."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

# CI runs the property tests on a fixed, reproducible set of examples (a fresh clone has no
# example database, and a red CI must be reproducible); locally they explore new examples.
#: Whether this is a CI run (``CI`` set to anything but empty, 0, false or no).
ON_CI = os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")

settings.register_profile("ci", derandomize=True, print_blob=True)
if ON_CI:
    settings.load_profile("ci")

os.environ.setdefault("MPLBACKEND", "Agg")

#: The marker of a test that CI may skip; every other skip fails a CI run (docs/testing.md).
ALLOWED_SKIP = "allowed_skip"

REPO_ROOT = Path(__file__).resolve().parents[1]
# The TLGC reference data: next to the repository, or where CANALSA_TLGC_DIR says (a worktree).
TLGC_DIR = Path(os.environ.get("CANALSA_TLGC_DIR", REPO_ROOT.parent / "shared" / "data" / "tlgc"))
# The synthetic TLGC sets are in arbitrary units and reach 3.0004 from the origin, beyond an arm
# (canalsa.core.demos.MAX_DISTANCE_FROM_BASE); they are scaled by this factor into metres.
TLGC_SYNTHETIC_SCALE = 0.5


def tlgc_demonstrations(path: Path) -> list:
    """The demonstrations of one TLGC ``.mat`` file, in metres (synthetic sets scaled)."""
    import scipy.io

    from canalsa import Demonstration

    scale = TLGC_SYNTHETIC_SCALE if path.stem.startswith("synthetic") else 1.0
    cells = scipy.io.loadmat(path)["smoothData"][0]
    return [Demonstration(scale * np.asarray(c, dtype=float), source=f"{path.name}[{k}]") for k, c in enumerate(cells)]


def arch_points(n: int = 200, radius: float = 0.4, height: float = 0.3) -> np.ndarray:
    """An arch from the robot's right to its left over a table, shape (n, 3), metres."""
    u = np.linspace(0.0, np.pi, n)
    return np.c_[0.45 + 0.0 * u, -radius * np.cos(u), 0.4 + height * np.sin(u)]


def raw_intent(**values):
    """An Intent whose values skip its checks: what a broken device could hand the controller
    by another way (the controller must still never command NaN)."""
    import dataclasses

    from canalsa.control import Intent

    intent = object.__new__(Intent)
    for field in dataclasses.fields(Intent):
        object.__setattr__(intent, field.name, values.pop(field.name, field.default))
    assert not values, f"unknown fields {values}"
    return intent


@pytest.fixture
def arch_canal():
    """A canal of constant radius 3 cm around :func:`arch_points`."""
    from canalsa.core.build import canal_from_directrix

    return canal_from_directrix(arch_points(), 0.03)


@pytest.fixture
def tlgc_dir() -> Path:
    """The TLGC reference data folder; skips the test where the shared data is absent."""
    if not TLGC_DIR.is_dir():
        pytest.skip(f"TLGC reference data not found at {TLGC_DIR} (a fresh clone has no ../shared)")
    return TLGC_DIR

# MuJoCo reads MUJOCO_GL once, at its first import, and some test modules import libraries that
# import mujoco (mink) before canalsa.robots.sim would choose a headless backend.
try:
    from canalsa.robots.sim.gl_backend import choose_gl_backend

    choose_gl_backend()
except ImportError:  # the sim extra is not installed; those tests skip themselves
    pass

# Wide terminal for rich tables printed by the CLI under test.
os.environ.setdefault("COLUMNS", "200")


def only_run_folder(out: Path) -> Path:
    """The one run folder a single ``canalsa demo`` / ``canalsa run`` made below ``out``."""
    folders = [p for p in Path(out).iterdir() if p.is_dir()]
    assert len(folders) == 1, folders
    return folders[0]


# --- on CI, a skipped test is a failed test -----------------------------------------------------
# A renamed module, a missing extra or a missing system package must not turn tests into skips
# that nobody reads. A test that CI may skip says so with @pytest.mark.allowed_skip("why").


def pytest_configure(config):
    config.addinivalue_line(
        "markers", f"{ALLOWED_SKIP}(reason): CI may skip this test (every other skip fails a CI run)"
    )


def _skip_reason(report) -> str:
    longrepr = report.longrepr
    return longrepr[2] if isinstance(longrepr, tuple) and len(longrepr) == 3 else str(longrepr)


def _fail_skip(report, what: str) -> None:
    report.outcome = "failed"
    report.longrepr = (
        f"{what} was skipped on CI ({_skip_reason(report)}). Make CI install what it needs "
        f"(pyproject.toml's dev extra, .ci/run's apt line), or mark the test "
        f"@pytest.mark.{ALLOWED_SKIP}(\"why CI may skip it\")"
    )


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if ON_CI and report.skipped and not hasattr(report, "wasxfail") and item.get_closest_marker(ALLOWED_SKIP) is None:
        _fail_skip(report, item.nodeid)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    report = outcome.get_result()
    if ON_CI and report.skipped:  # a module-level skip or importorskip: the whole file
        _fail_skip(report, f"every test of {report.nodeid}")
