"""The version of canalsa, in one place (read by ``pyproject.toml`` and stored in every canal file)."""

__version__ = "0.1.0"


def version_line() -> str:
    """What ``canalsa --version`` prints."""
    return f"canalsa {__version__}"
