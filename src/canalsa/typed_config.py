"""Typed configuration: frozen dataclasses filled from plain mappings or TOML files.

Every configuration class of canalsa is a frozen dataclass with defaults that work. This module is
the one reader of configurations: :func:`config_from_mapping` turns a mapping (for example a
table of a TOML file) into such a dataclass, with an error that names the unknown key or the
wrong value; :class:`TomlDocument` reads a TOML file (controller settings, controller profiles,
robot configurations) and points every error at ``file:line``.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import math
import numbers
import re
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, Callable, Mapping, TypeVar

from .errors import ConfigError
from .files import read_user_text

__all__ = [
    "TomlDocument",
    "config_from_mapping",
    "config_from_toml",
    "config_to_dict",
    "is_real",
    "is_number",
    "is_integer",
]

T = TypeVar("T")


def is_real(value: Any) -> bool:
    """Whether ``value`` is a real number (Python or numpy, NaN and infinities included), not a bool."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def is_number(value: Any) -> bool:
    """Whether ``value`` is a finite real number, not a bool; a 400-digit integer is not (no float holds it)."""
    if not is_real(value):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def is_integer(value: Any) -> bool:
    """Whether ``value`` is an integer (Python or numpy), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _coerce(value: Any, annotation: Any, where: str) -> Any:
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        for option in (a for a in args if a is not type(None)):
            try:
                return _coerce(value, option, where)
            except ConfigError:
                continue
        raise ConfigError(f"value {value!r} has the wrong type (expected {annotation})", where)
    if origin is tuple:
        if not isinstance(value, (list, tuple)) or len(value) != len(args):
            raise ConfigError(f"expected a list of {len(args)} values, got {value!r}", where)
        return tuple(_coerce(v, a, where) for v, a in zip(value, args))
    if origin is collections.abc.Sequence and args and isinstance(value, (list, tuple)):
        return tuple(_coerce(v, args[0], where) for v in value)
    if typing.get_origin(annotation) is typing.Literal:
        if value not in args:
            raise ConfigError(f"value {value!r} is not one of {list(args)}", where)
        return value
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"expected a number, got {value!r}", where)
        try:
            return float(value)
        except OverflowError:
            raise ConfigError(f"{value} is too large for a number", where) from None
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"expected an integer, got {value!r}", where)
        if not -(2**63) <= value < 2**63:
            raise ConfigError(f"{value} is outside the 64-bit range of TOML integers", where)
        return value
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"expected true or false, got {value!r}", where)
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f"expected a string, got {value!r}", where)
        return value
    return value


def config_from_mapping(
    cls: type[T],
    mapping: Mapping[str, Any],
    where: str = "configuration",
    locate: Callable[[str], str] | None = None,
) -> T:
    """Build the frozen dataclass ``cls`` from ``mapping``, checking keys and value types.

    Parameters
    ----------
    cls : type
        A dataclass; its type hints say what each value must be.
    mapping : mapping
        Setting name -> value; missing settings keep their defaults.
    where : str
        Where the mapping came from, for error messages.
    locate : callable, optional
        ``locate(key)`` gives a more precise place for one key (``file:line``), when known.

    Raises
    ------
    ConfigError
        For an unknown key (the message lists the known ones) or a value of the wrong type.
        Range checks are the dataclass's own ``__post_init__``; when its message starts with a
        setting's name (``"spacing = 5 is out of range"``), the error points at that setting.
    """
    if not isinstance(mapping, Mapping):
        raise ConfigError(f"expected a table of settings, got {type(mapping).__name__}", where)
    place = locate or (lambda key: where)
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(mapping) - known)
    if unknown:
        raise ConfigError(
            f"unknown setting(s) {unknown}",
            place(unknown[0]),
            f"Known settings of {cls.__name__}: {sorted(known)}",
        )
    values = {key: _coerce(value, hints[key], f"{place(key)}, setting '{key}'") for key, value in mapping.items()}
    try:
        return cls(**values)
    except ConfigError as exc:  # a range check of the dataclass: say which file, table and line too
        named = re.match(r"(\w+) = ", exc.what)
        here = place(named.group(1)) if named and named.group(1) in mapping else where
        raise ConfigError(exc.what, f"{here} ({exc.where})" if exc.where else here, exc.fix) from None


def config_from_toml(cls: type[T], path: str | Path, table: str | None = None) -> T:
    """Read ``cls`` from a TOML file, optionally from one of its tables (``[table]``).

    Raises
    ------
    ConfigError
        For a missing or unreadable file, a TOML syntax error, or a bad setting, each with the
        file and line.
    """
    return TomlDocument.read(path).dataclass(cls, table)


def config_to_dict(config: Any) -> dict[str, Any]:
    """Plain-value dictionary of a configuration dataclass (tuples become lists)."""
    return {
        key: list(value) if isinstance(value, tuple) else value
        for key, value in dataclasses.asdict(config).items()
    }


class TomlDocument:
    """A parsed TOML text that knows where each key is written, so that errors say ``file:line``.

    Parameters
    ----------
    text : str
        The TOML text.
    source : str
        Its file name (or another label), the start of every error's place.

    Raises
    ------
    ConfigError
        If the text is not valid TOML (naming the line of the syntax error).

    Notes
    -----
    Line numbers are found for keys written as ``key = value`` under a ``[table]`` header (or
    before any header); a key written another way gives the file name without a line.
    """

    def __init__(self, text: str, source: str = "<memory>") -> None:
        self.source = source
        self.lines = text.splitlines()
        try:
            self.data: dict[str, Any] = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            line = re.search(r"line (\d+)", str(exc))
            where = f"{source}:{line.group(1)}" if line else source
            raise ConfigError(f"not valid TOML ({exc})", where, "Fix the syntax on that line") from None

    @classmethod
    def read(cls, path: str | Path, what: str = "configuration", fix: str = "Check the path") -> TomlDocument:
        """Read and parse a TOML file.

        Raises
        ------
        ConfigError
            For a missing file, a file that is not UTF-8 text, or a TOML syntax error.
        """
        return cls(read_user_text(path, what, fix), str(path))

    # ------------------------------------------------------------------- places and errors
    def line_of(self, table: str | None, key: str | None = None) -> int | None:
        """1-based line of ``key`` in ``[table]`` (of the table's header when ``key`` is None)."""
        current: str | None = None
        for number, line in enumerate(self.lines, 1):
            header = re.match(r"\s*\[\s*([A-Za-z0-9_\-]+)\s*\]", line)
            if header:
                current = header.group(1)
                if key is None and current == table:
                    return number
                continue
            if key is None or current != table:
                continue
            entry = re.match(r"\s*([\"']?)([^\"'=\s]+)\1\s*=", line)
            if entry and entry.group(2) == key:
                return number
        return None

    def where(self, table: str | None, key: str | None = None) -> str:
        """``source:line`` of ``key`` in ``[table]`` (``source`` alone when the line is unknown)."""
        line = self.line_of(table, key)
        if line is None and key is not None:
            line = self.line_of(table)
        return f"{self.source}:{line}" if line else self.source

    def error(self, table: str | None, key: str, what: str, fix: str | None = None) -> ConfigError:
        """A :class:`ConfigError` about ``[table] key``, placed at its line."""
        setting = f"[{table}] {key}" if table else key
        return ConfigError(f"{setting}: {what}", self.where(table, key), fix)

    # ---------------------------------------------------------------------- typed access
    def table(self, name: str, data: Mapping[str, Any] | None = None) -> Mapping[str, Any]:
        """The table ``name`` of the document (or of ``data``); empty when absent."""
        value = (self.data if data is None else data).get(name, {})
        if not isinstance(value, Mapping):
            raise self.error(None, name, f"expected a table [{name}], got {value!r}")
        return value

    def check_keys(self, table: str | None, data: Mapping[str, Any], known: set[str], key: str | None = None) -> None:
        """Refuse a key of ``data`` (the table ``[table]``, or its entry ``key``) not in ``known``."""
        for name in data:
            if name not in known:
                raise self.error(table, key or name, f"unknown setting {name!r}", f"Known settings here: {sorted(known)}")

    def string(self, table: str | None, data: Mapping[str, Any], key: str, default: str) -> str:
        """The string ``data[key]`` (``default`` when absent)."""
        value = data.get(key, default)
        if not isinstance(value, str):
            raise self.error(table, key, f"expected a string, got {value!r}")
        return value

    def boolean(self, table: str | None, data: Mapping[str, Any], key: str, default: bool) -> bool:
        """The boolean ``data[key]`` (``default`` when absent)."""
        value = data.get(key, default)
        if not isinstance(value, bool):
            raise self.error(table, key, f"expected true or false, got {value!r}")
        return value

    def choice(self, table: str | None, data: Mapping[str, Any], key: str, options: tuple[str, ...], default: str) -> str:
        """``data[key]``, one of ``options`` (``default`` when absent)."""
        value = data.get(key, default)
        if value not in options:
            raise self.error(table, key, f"{value!r} is not one of {list(options)}")
        return value

    def number(
        self,
        table: str | None,
        data: Mapping[str, Any],
        key: str,
        default: float,
        low: float,
        high: float,
        open_low: bool = False,
    ) -> float:
        """The number ``data[key]`` in ``[low, high]`` (``(low, high]`` with ``open_low``)."""
        value = data.get(key, default)
        # Python ints are always finite (math.isfinite overflows on huge ones); the range check follows.
        finite = isinstance(value, int) or (isinstance(value, float) and math.isfinite(value))
        if isinstance(value, bool) or not finite:
            raise self.error(table, key, f"expected a number, got {value!r}")
        if value > high or value < low or (open_low and value == low):
            bracket = "(" if open_low else "["
            raise self.error(table, key, f"{value} is outside {bracket}{low}, {high}]")
        return float(value)

    def dataclass(self, cls: type[T], table: str | None = None, overrides: Mapping[str, Any] | None = None) -> T:
        """The dataclass ``cls`` from the table ``[table]`` (the top level when None).

        ``overrides`` replace settings of the file (for command-line options). Errors name the
        file and the line of the offending setting (see :func:`config_from_mapping`).
        """
        data = self.table(table) if table is not None else self.data
        return config_from_mapping(cls, {**data, **(overrides or {})}, self.label(table), self.locator(table))

    def label(self, table: str | None) -> str:
        """``source [table]``: the place of a whole table."""
        return f"{self.source} [{table}]" if table else self.source

    def locator(self, table: str | None) -> Callable[[str], str]:
        """``locate(key)`` for :func:`config_from_mapping`: ``source:line [table]`` of a key of ``[table]``."""

        def locate(key: str) -> str:
            line = self.line_of(table, key)
            return f"{self.source}:{line}" + (f" [{table}]" if table else "") if line else self.label(table)

        return locate
