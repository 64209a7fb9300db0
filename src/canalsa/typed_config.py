"""Typed configuration: frozen dataclasses filled from plain mappings or TOML files.

Every configuration class of canalsa is a frozen dataclass with defaults that work. This module
turns a mapping (for example a table of a TOML file) into such a dataclass, with an error that
names the unknown key or the wrong value.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, Mapping, TypeVar

from .errors import ConfigError
from .files import read_user_text

__all__ = ["config_from_mapping", "config_from_toml", "config_to_dict"]

T = TypeVar("T")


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


def config_from_mapping(cls: type[T], mapping: Mapping[str, Any], where: str = "configuration") -> T:
    """Build the frozen dataclass ``cls`` from ``mapping``, checking keys and value types.

    Raises
    ------
    ConfigError
        For an unknown key (the message lists the known ones) or a value of the wrong type.
        Range checks are the dataclass's own ``__post_init__``.
    """
    if not isinstance(mapping, Mapping):
        raise ConfigError(f"expected a table of settings, got {type(mapping).__name__}", where)
    hints = typing.get_type_hints(cls)
    known = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(mapping) - known)
    if unknown:
        raise ConfigError(
            f"unknown setting(s) {unknown}",
            where,
            f"Known settings of {cls.__name__}: {sorted(known)}",
        )
    values = {key: _coerce(value, hints[key], f"{where}, setting '{key}'") for key, value in mapping.items()}
    try:
        return cls(**values)
    except ConfigError as exc:  # a range check of the dataclass: say which file and table too
        raise ConfigError(exc.what, f"{where} ({exc.where})" if exc.where else where, exc.fix) from None


def config_from_toml(cls: type[T], path: str | Path, table: str | None = None) -> T:
    """Read ``cls`` from a TOML file, optionally from one of its tables (``[table]``)."""
    path = Path(path)
    try:
        data = tomllib.loads(read_user_text(path, "configuration", "Check the path"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML ({exc})", str(path), "Fix the line it names") from None
    if table is not None:
        data = data.get(table, {})
    return config_from_mapping(cls, data, f"{path}" + (f" [{table}]" if table else ""))


def config_to_dict(config: Any) -> dict[str, Any]:
    """Plain-value dictionary of a configuration dataclass (tuples become lists)."""
    return {
        key: list(value) if isinstance(value, tuple) else value
        for key, value in dataclasses.asdict(config).items()
    }
