"""Typed exceptions of canalsa.

Every error says *what* is wrong, *where* (file, demonstration, sample index) and *how to fix it*.
User mistakes and problems of the environment raise a subclass of :class:`CanalsaError`; the CLI
prints its message on one line and exits non-zero, without a traceback:

* :class:`DemonstrationError`, :class:`FormatError`, :class:`CanalFileError`: the user's files.
* :class:`ConfigError`: a setting (argument, TOML value, command-line option) out of range.
* :class:`MissingDependencyError` (also an ``ImportError``): an optional extra is not installed.
* :class:`RobotConnectionError` (also a ``ConnectionError``): a robot or its bridge does not answer.

Programming mistakes (an argument of the wrong class, e.g. a path where a :class:`Canal` is
expected) raise the built-in ``TypeError``, with the same what/where/fix message.
"""

from __future__ import annotations

__all__ = [
    "CanalsaError",
    "DemonstrationError",
    "FormatError",
    "CanalFileError",
    "ConfigError",
    "SafetyError",
    "InputError",
    "InputTypeError",
    "OutputError",
    "MissingDependencyError",
    "RobotConnectionError",
    "brief",
    "type_error",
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


class InputError(CanalsaError, ValueError):
    """A value from an input device or an input script is not finite or out of range."""


class InputTypeError(CanalsaError, TypeError):
    """A value from an input device or an input script has the wrong type."""


def brief(value: object) -> str:
    """A short ``repr`` of a bad value for a message (a 400-digit number is not printed)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**30:
        return f"an integer of {len(str(abs(value)))} digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class OutputError(CanalsaError):
    """A file or folder canalsa was asked to write cannot be written (full, read-only, in the way).

    Nothing the user made is lost when it is raised: the previous file, if any, is intact.
    """


class MissingDependencyError(CanalsaError, ImportError):
    """An optional dependency is not installed, or too old; the fix names the extra to install."""


class RobotConnectionError(CanalsaError, ConnectionError):
    """A robot or its bridge does not answer: no server, no pose within the timeout, connection lost."""


def type_error(what: str, where: str | None = None, fix: str | None = None) -> TypeError:
    """A ``TypeError`` for a programming mistake, worded like a :class:`CanalsaError`.

    Parameters
    ----------
    what, where, fix : str
        As for :class:`CanalsaError`, e.g. ``type_error("canal is a str", "SharedController",
        "Pass a Canal")``.
    """
    return TypeError(CanalsaError(what, where, fix).args[0])
