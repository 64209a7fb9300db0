"""The version of canalsa, in one place (read by ``pyproject.toml`` and stored in every canal file)."""

__version__ = "0.1.0"
