"""ROS 2 messages (rclpy objects) to and from the plain dictionaries canalsa's ROS code reads.

canalsa's message readers and writers (:mod:`canalsa.robots.rosbridge.messages`) work on the
JSON objects rosbridge sends: nested dicts with the fields of the ROS type. Over native ROS 2
the same readers are used, so the two transports cannot drift apart: a received rclpy message
becomes such a dict (:func:`message_to_dict`) and a dict to publish becomes an rclpy message
(:func:`message_from_dict`). Quaternions are ``(x, y, z, w)`` in both, as in canalsa.
"""

from __future__ import annotations

import array
import importlib
from typing import Any

import numpy as np

from ...errors import ConfigError, FormatError, MissingDependencyError

__all__ = ["message_class", "message_to_dict", "message_from_dict"]


def message_class(msg_type: str) -> type:
    """The rclpy message class of a type name such as ``"geometry_msgs/PoseStamped"``.

    Raises
    ------
    ConfigError
        If the name is not ``package/Type``.
    MissingDependencyError
        If the message package is not installed.
    """
    package, _, name = msg_type.partition("/")
    name = name.removeprefix("msg/")
    if not package or not name:
        raise ConfigError(f"{msg_type!r} is not a message type name", "ROS 2", "Write it as package/Type")
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError):
        raise MissingDependencyError(
            f"the ROS 2 message type {msg_type} is not installed",
            "ROS 2",
            f"pip install ros-jazzy-{package.replace('_', '-')} (or pip install 'canalsa[ros2]')",
        ) from None


def _is_message(value: Any) -> bool:
    return hasattr(value, "get_fields_and_field_types")


def message_to_dict(message: Any) -> dict:
    """A received rclpy message as nested dicts; ``uint8`` sequences become ``bytes``."""
    result = {}
    for name, kind in message.get_fields_and_field_types().items():
        value = getattr(message, name)
        if _is_message(value):
            result[name] = message_to_dict(value)
        elif isinstance(value, (array.array, np.ndarray)):
            result[name] = bytes(value) if "uint8" in kind or "octet" in kind else value.tolist()
        elif isinstance(value, (list, tuple)):
            result[name] = [message_to_dict(v) if _is_message(v) else v for v in value]
        else:
            result[name] = value
    return result


def message_from_dict(msg_type: str, values: dict) -> Any:
    """An rclpy message of ``msg_type`` with the fields in ``values`` (others left at defaults).

    Raises
    ------
    FormatError
        If a field does not exist in the type or has a value of the wrong type.
    """
    message = message_class(msg_type)()
    _fill(message, values, msg_type)
    return message


def _fill(message: Any, values: dict, where: str) -> None:
    fields = message.get_fields_and_field_types()
    for name, value in values.items():
        if name not in fields:
            raise FormatError(f"{where} has no field {name!r}")
        current = getattr(message, name)
        if _is_message(current) and isinstance(value, dict):
            _fill(current, value, f"{where}.{name}")
            continue
        if not _fits(value, fields[name]):
            raise FormatError(f"{where}.{name} = {value!r} does not fit {fields[name]}")
        try:
            setattr(message, name, value)
        except (AssertionError, TypeError, ValueError) as exc:
            raise FormatError(f"{where}.{name} = {value!r} does not fit {fields[name]} ({exc})") from None


_FLOATS = ("double", "float")
_INTEGERS = ("int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "octet", "byte", "char")


def _fits(value: Any, kind: str) -> bool:
    """Whether a scalar ``value`` suits a field of ROS type ``kind`` (rclpy checks only on request)."""
    if kind in _FLOATS:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind in _INTEGERS:
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "boolean":
        return isinstance(value, bool)
    if kind == "string":
        return isinstance(value, str)
    return True  # sequences and arrays: rclpy converts them
