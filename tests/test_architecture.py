"""The layout's rules (docs/architecture.md): a pure core, edges around it, lazy root exports."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import canalsa

PACKAGE = Path(canalsa.__file__).parent

#: What each pure layer may import from canalsa (module-name prefixes).
ALLOWED = {
    "core": ("canalsa.core", "canalsa.errors", "canalsa.typed_config", "canalsa.files", "canalsa._version",
             "canalsa.vocabulary"),
    "control": ("canalsa.control", "canalsa.core", "canalsa.errors", "canalsa.typed_config", "canalsa.files",
                "canalsa.vocabulary"),
}


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported_modules(path: Path) -> set[str]:
    """Absolute names of the canalsa modules ``path`` imports (relative imports resolved)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            found.add(module)
            found.update(f"{module}.{alias.name}" for alias in node.names if not node.module)
    return {module for module in found if module == "canalsa" or module.startswith("canalsa.")}


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_pure_layers_import_only_inward(layer):
    offences = []
    for path in sorted((PACKAGE / layer).rglob("*.py")):
        for module in sorted(_imported_modules(path)):
            if not module.startswith(ALLOWED[layer]):
                offences.append(f"{path.relative_to(PACKAGE)} imports {module}")
    assert offences == []


def test_importing_a_core_module_loads_no_edge():
    code = (
        "import sys, canalsa.core.canal, canalsa.core.build, canalsa.core.mapping, canalsa.control\n"
        "edges = ('canalsa.formats', 'canalsa.tasks', 'canalsa.robots', 'canalsa.devices', "
        "'canalsa.viewer', 'canalsa.users', 'canalsa.study', 'canalsa.cli', 'mujoco', 'typer')\n"
        "print(sorted(m for m in sys.modules if m.startswith(edges)))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_root_exports_load_on_first_use():
    for name in canalsa.__all__:
        assert getattr(canalsa, name) is not None, name
    assert set(canalsa.__all__) <= set(dir(canalsa))
    assert canalsa.Canal.__module__ == "canalsa.core.canal"


def test_unknown_root_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'Canall'"):
        canalsa.Canall  # noqa: B018


def test_package_is_typed():
    assert (PACKAGE / "py.typed").is_file()


def test_environment_errors_are_canalsa_errors_and_builtin_ones():
    from canalsa.errors import CanalsaError, MissingDependencyError, RobotConnectionError, type_error

    missing = MissingDependencyError("gamepad support needs PySDL2", "--input gamepad", "pip install 'canalsa[gamepad]'")
    lost = RobotConnectionError("no rosbridge server answered", "ws://lio:9090", "Start it")
    assert isinstance(missing, CanalsaError) and isinstance(missing, ImportError)
    assert isinstance(lost, CanalsaError) and isinstance(lost, ConnectionError)
    assert str(lost) == "ws://lio:9090: no rosbridge server answered. Start it"
    mistake = type_error("canal is a str", "SharedController", "Pass a Canal")
    assert type(mistake) is TypeError and str(mistake) == "SharedController: canal is a str. Pass a Canal"


def test_the_api_reference_lists_every_core_module_and_root_name():
    import importlib.util

    path = PACKAGE.parent.parent / "tools" / "api_reference.py"
    spec = importlib.util.spec_from_file_location("api_reference", path)
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    text = tool.render()
    for module in sorted((PACKAGE / "core").glob("[!_]*.py")):
        assert f"## `canalsa.core.{module.stem}`" in text
    for name in canalsa.__all__:
        assert f"- `{name}`" in text


def test_session_measures_load_without_the_statistics():
    code = (
        "import sys, canalsa.study.session_measures, canalsa.runner\n"
        "print(sorted(m for m in sys.modules if m in ('canalsa.study.statistics', 'scipy.stats')))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"
