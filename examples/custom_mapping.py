"""Write your own input mapping: a flight-style stick, where pulling back moves the tool up.

An input mapping (:class:`canalsa.core.mapping.InputMapping`) has a ``name``, a ``reset()`` and a
``map(center, tangent, x_axis, y_axis, view)`` that returns a :class:`~canalsa.MappedAxes`: the
world directions driven by full stick right and full stick forward on one disk. This one wraps
any mapping (the paper's dynamic mapping by default) and inverts the forward axis, as some users
prefer. The controller accepts it like a built-in one::

    python examples/custom_mapping.py
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from canalsa import (
    InputMapping,
    Intent,
    MappedAxes,
    SharedController,
    ViewFrame,
    build_canal,
    bundled_demonstrations,
    mapping_from_name,
)


class FlightStickMapping:
    """Another mapping with stick forward inverted: pull back to go up (or away)."""

    name: ClassVar[str] = "flight-stick"

    def __init__(self, inner: InputMapping | None = None) -> None:
        self.inner = inner or mapping_from_name("dynamic")

    def map(self, center, tangent, x_axis, y_axis, view: ViewFrame) -> MappedAxes:
        axes = self.inner.map(center, tangent, x_axis, y_axis, view)
        return MappedAxes(axes.a_x, axes.d_x, axes.a_y, -axes.d_y, axes.case)

    def reset(self) -> None:
        self.inner.reset()


def push_forward(canal, mapping: InputMapping) -> np.ndarray:
    """Where half a second of full stick forward moves the tool, starting at the canal's start."""
    controller = SharedController(canal, mapping, ViewFrame.front())
    start = np.asarray(controller.tick(0.01, Intent(start=True)).position)
    for _ in range(50):
        command = controller.tick(0.01, Intent(stick=(0.0, 1.0)))
    return np.asarray(command.position) - start


def main() -> None:
    canal = build_canal(bundled_demonstrations("relocation"))
    for mapping in (mapping_from_name("dynamic"), FlightStickMapping()):
        moved = push_forward(canal, mapping)
        print(f"{mapping.name:13s} stick forward moved the tool by {np.round(moved * 1000, 1)} mm (x, y, z)")


if __name__ == "__main__":
    main()
