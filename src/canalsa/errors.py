"""Typed exceptions of canalsa.

Every error says *what* is wrong, *where* (file, demonstration, sample index) and *how to fix it*.
User mistakes raise a subclass of :class:`CanalsaError`; the CLI prints its message on one line
and exits non-zero, without a traceback.
"""

from __future__ import annotations

__all__ = [
    "CanalsaError",
    "DemonstrationError",
    "FormatError",
    "CanalFileError",
    "ConfigError",
    "SafetyError",
]


class CanalsaError(Exception):
    """Base class of every error canalsa raises on purpose.

    Parameters
    ----------
    what : str
        What is wrong, e.g. ``"orientation quaternion has zero norm"``.
    where : str, optional
        Where it is: a file, a demonstration, a sample index.
    fix : str, optional
        What the user can do about it.
    """

    def __init__(self, what: str, where: str | None = None, fix: str | None = None):
        self.what = what
        self.where = where
        self.fix = fix
        super().__init__(self._compose())

    def _compose(self) -> str:
        text = self.what
        if self.where:
            text = f"{self.where}: {text}"
        if self.fix:
            text = f"{text}. {self.fix}"
        return text


class DemonstrationError(CanalsaError):
    """A demonstration's content cannot be used (too short, NaN, not moving, wrong units...)."""


class FormatError(CanalsaError):
    """A file cannot be read as the format it claims or was asked to be."""


class CanalFileError(CanalsaError):
    """A saved canal file is corrupt, foreign or of an unsupported schema version."""


class ConfigError(CanalsaError):
    """A configuration value is out of range or of the wrong type."""


class SafetyError(CanalsaError):
    """A motion the safety envelope refuses: a canal outside the robot's workspace, a start too
    far from the arm, or an arm that stopped following its commands."""
