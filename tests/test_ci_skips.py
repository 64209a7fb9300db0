"""On CI, a skipped test fails the run unless it is marked ``allowed_skip`` (tests/conftest.py)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

pytest_plugins = ["pytester"]

CONFTEST = Path(__file__).with_name("conftest.py")

SKIPPING = '''
import pytest

def test_skipped():
    pytest.skip("no gamepad library")

@pytest.mark.allowed_skip("needs a real pad")
def test_allowed():
    pytest.skip("no pad plugged in")

@pytest.mark.xfail(reason="known")
def test_expected_failure():
    assert False

def test_passes():
    pass
'''


def run(pytester, monkeypatch, ci: str | None, **files):
    shutil.copy(CONFTEST, pytester.path / "conftest.py")
    pytester.makepyfile(**files)
    if ci is None:
        monkeypatch.delenv("CI", raising=False)
    else:
        monkeypatch.setenv("CI", ci)
    return pytester.runpytest_inprocess("-p", "no:cacheprovider", "-p", "no:randomly", "-p", "no:xdist")


@pytest.mark.parametrize("ci", ["true", "1"])
def test_a_skip_fails_on_ci_unless_it_is_marked_allowed(pytester, monkeypatch, ci):
    result = run(pytester, monkeypatch, ci, test_some=SKIPPING)
    result.assert_outcomes(passed=1, failed=1, skipped=1, xfailed=1)
    result.stdout.fnmatch_lines(["*test_skipped was skipped on CI (Skipped: no gamepad library)*allowed_skip*"])


@pytest.mark.parametrize("ci", [None, "false"])
def test_off_ci_skips_stay_skips(pytester, monkeypatch, ci):
    result = run(pytester, monkeypatch, ci, test_some=SKIPPING)
    result.assert_outcomes(passed=1, skipped=2, xfailed=1)


def test_a_file_skipped_at_import_fails_on_ci(pytester, monkeypatch):
    module = 'import pytest\npytest.importorskip("canalsa_renamed_module")\n\ndef test_a():\n    pass\n'
    result = run(pytester, monkeypatch, "true", test_module=module)
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines(["*every test of test_module.py was skipped on CI*canalsa_renamed_module*"])
