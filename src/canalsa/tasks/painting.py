"""The simulated painting task: three brushes in paint pots, a paper sheet on the board.

Three short brushes (pink, blue, yellow) stand bristles down in three paint pots in a row along
x on the brush holder, the middle pot at the demonstrations' grasp point; a palette plate lies
beside them on the table; a paper sheet covers the board face around the demonstrations' touch
point. The brush in the gripper leaves paint of its colour on a raster :class:`PaintCanvas` of
the sheet wherever its tip is within :data:`PAINT_BAND` of the sheet's plane. Score: the number of
colours on the sheet (0-3); the painting itself is saved as a PNG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import ConfigError
from ..core.geometry import WORLD_X, WORLD_Z
from .movables import Movable, Part
from .scenes import Rectangle, scene
from .score import TaskScore

__all__ = [
    "PAINT_COLOURS",
    "BRUSHES",
    "POT_SLOTS",
    "POT_SPACING",
    "SHEET",
    "PLATE_CENTER",
    "PAINT_BAND",
    "STROKE_WIDTH",
    "PaintCanvas",
    "PaintingRules",
]

SCENE = scene("painting")

#: Paint colours by name, RGB in [0, 1].
PAINT_COLOURS = {
    "pink": (1.00, 0.41, 0.71),
    "blue": (0.12, 0.35, 0.85),
    "yellow": (1.00, 0.84, 0.10),
}

#: Lengths of a brush, metres: bristles (the tip is their free end) and handle.
BRISTLE_LENGTH, HANDLE_LENGTH = 0.025, 0.040

#: How far the bristle tip is beyond the tool centre point when the brush is grasped at the
#: demonstrations' grasp point, metres (the demonstrations stop 2 cm before the board).
TIP_BEYOND_GRASP = 0.022

#: Distance between neighbouring pots' centres, metres.
POT_SPACING = 0.03

#: Random shift of a brush inside its pot at reset, at most, metres (per horizontal axis).
JITTER = 0.002

#: A brush paints where its tip is at most this far from the sheet's plane (either side), metres.
PAINT_BAND = 0.005

#: Width of a painted stroke, metres.
STROKE_WIDTH = 0.004

#: Pixels a colour needs on the sheet to count in the score (a dab about 4 mm across).
MIN_PIXELS = 20

#: Width of the canvas raster, pixels.
CANVAS_PIXELS = 400


def _brush(name: str, rgb: tuple[float, float, float]) -> Movable:
    """A brush whose body origin is the bristle tip and whose z axis runs up the handle."""
    bristles = Part("cylinder", (0.010, 0.010, BRISTLE_LENGTH), (0.0, 0.0, BRISTLE_LENGTH / 2), (*rgb, 1.0))
    handle = Part("cylinder", (0.012, 0.012, HANDLE_LENGTH), (0.0, 0.0, BRISTLE_LENGTH + HANDLE_LENGTH / 2), (*rgb, 1.0))
    return Movable(f"{name}_brush", (bristles, handle), mass=0.015, label=f"{name} brush")


#: The three brushes, in the order of :data:`PAINT_COLOURS` (15 g each).
BRUSHES = tuple(_brush(name, rgb) for name, rgb in PAINT_COLOURS.items())

#: Height of the pots' floors, where the brush tips rest, metres.
POT_FLOOR = SCENE.start.position[2] - TIP_BEYOND_GRASP

#: Centres of the pots' floors, shape (3, 3), metres: a row along x through the grasp point.
POT_SLOTS = np.array([SCENE.start.position[0], SCENE.start.position[1], POT_FLOOR]) + np.outer(
    np.arange(-1, 2) * POT_SPACING, WORLD_X
)

#: The paper sheet on the board face, 0.30 m square, centred at the demonstrations' touch height.
SHEET = Rectangle(
    "paper",
    center=(SCENE.surface("board_face").center[0], 0.0, SCENE.goal.position[2]),
    normal=(-1.0, 0.0, 0.0),
    size=(0.0, 0.30, 0.30),
)

#: Where the palette plate lies on the brush table (centre of its bottom), metres.
PLATE_CENTER = (0.29, -0.46, SCENE.box("brush_table").top)


class PaintCanvas:
    """A raster image of a flat sheet that a brush tip paints on.

    Parameters
    ----------
    sheet : Rectangle
        The sheet; its ``normal`` points to the painted side. The image shows that side as seen
        from the front, with world z (or x, for a horizontal sheet) up.
    colours : sequence of RGB triples
        Paint colours in [0, 1]; :meth:`paint` takes an index into them.
    width_pixels : int
        Pixels across the sheet; the other side gets as many as keep the pixels square.
    stroke_width : float
        Width of a stroke, metres.
    band : float
        The tip paints when it is at most this far from the sheet's plane, metres.

    Attributes
    ----------
    labels : ndarray of int8, shape (H, W)
        Colour index of each pixel, -1 where the paper is blank (read only).
    """

    def __init__(
        self,
        sheet: Rectangle,
        colours,
        width_pixels: int = CANVAS_PIXELS,
        stroke_width: float = STROKE_WIDTH,
        band: float = PAINT_BAND,
    ):
        normal = np.asarray(sheet.normal, dtype=float)
        up = WORLD_X if abs(normal[2]) > 0.5 else WORLD_Z
        self._right = np.cross(-normal, up)
        self._up = up
        self._normal = normal
        self._center = np.asarray(sheet.center, dtype=float)
        size = np.asarray(sheet.size, dtype=float)
        self._half = np.array([abs(size @ self._right), abs(size @ self._up)]) / 2
        if width_pixels < 2 or stroke_width <= 0.0 or band < 0.0:
            raise ConfigError(
                f"width_pixels={width_pixels}, stroke_width={stroke_width}, band={band}",
                "PaintCanvas",
                "Use at least 2 pixels, a positive stroke width and a band >= 0",
            )
        self.pixel_size = 2 * self._half[0] / width_pixels
        height_pixels = max(1, int(round(2 * self._half[1] / self.pixel_size)))
        self._colours = (np.clip(np.asarray(colours, dtype=float), 0.0, 1.0) * 255).round().astype(np.uint8)
        self._radius = stroke_width / 2
        self._band = band
        self.labels = np.full((height_pixels, width_pixels), -1, dtype=np.int8)
        self._previous: tuple[np.ndarray, int] | None = None

    def clear(self) -> None:
        """Blank paper again; the next paint starts a new stroke."""
        self.labels[:] = -1
        self._previous = None

    def lift(self) -> None:
        """End the current stroke (the next touch starts a new one)."""
        self._previous = None

    def paint(self, tip: np.ndarray, colour: int) -> bool:
        """Paint where the tip touches the sheet, joining it to the previous touch.

        Parameters
        ----------
        tip : ndarray, shape (3,)
            Brush tip, world frame, metres.
        colour : int
            Index into the canvas colours.

        Returns
        -------
        bool
            Whether the tip was within the band of the sheet's plane (and over the sheet): a
            disk of the stroke width, or a stroke from the previous touch of the same colour, was
            painted.
        """
        offset = np.asarray(tip, dtype=float) - self._center
        point = np.array([offset @ self._right, offset @ self._up])
        touching = abs(offset @ self._normal) <= self._band and bool(np.all(np.abs(point) <= self._half + self._radius))
        if not touching:
            self._previous = None
            return False
        start = self._previous[0] if self._previous is not None and self._previous[1] == colour else point
        self._stroke(start, point, colour)
        self._previous = (point, colour)
        return True

    def pixel_counts(self) -> np.ndarray:
        """Painted pixels per colour, shape (n_colours,)."""
        painted = self.labels[self.labels >= 0]
        return np.bincount(painted.astype(np.intp), minlength=len(self._colours))

    @property
    def image(self) -> np.ndarray:
        """The painting, shape (H, W, 3), uint8 RGB: white paper and the paint on it."""
        image = np.full((*self.labels.shape, 3), 255, dtype=np.uint8)
        painted = self.labels >= 0
        image[painted] = self._colours[self.labels[painted]]
        return image

    def save_png(self, path: str | Path) -> Path:
        """Write :attr:`image` as a PNG file, atomically (folders are created); returns the path."""
        import matplotlib.image

        from ..files import atomic_open

        path = Path(path)
        with atomic_open(path, "wb") as handle:
            matplotlib.image.imsave(handle, self.image, format="png")
        return path

    def _stroke(self, a: np.ndarray, b: np.ndarray, colour: int) -> None:
        """Set the pixels within the stroke radius of segment a-b (sheet coordinates, metres)."""
        low = np.minimum(a, b) - self._radius
        high = np.maximum(a, b) + self._radius
        columns = self._pixel_range(low[0], high[0], self.labels.shape[1], self._half[0])
        rows_up = self._pixel_range(low[1], high[1], self.labels.shape[0], self._half[1])
        if columns is None or rows_up is None:
            return
        u = (np.arange(*columns) + 0.5) * self.pixel_size - self._half[0]
        v = (np.arange(*rows_up) + 0.5) * self.pixel_size - self._half[1]
        points = np.stack(np.meshgrid(u, v), axis=-1)
        segment = b - a
        length2 = float(segment @ segment)
        t = np.clip(((points - a) @ segment) / length2, 0.0, 1.0) if length2 > 0.0 else np.zeros(points.shape[:2])
        near = np.linalg.norm(points - (a + t[..., None] * segment), axis=-1) <= self._radius
        # Rows counted from the bottom of the sheet; image rows run from the top.
        height = self.labels.shape[0]
        region = self.labels[height - rows_up[1] : height - rows_up[0], columns[0] : columns[1]]
        region[near[::-1]] = colour

    def _pixel_range(self, low: float, high: float, count: int, half: float) -> tuple[int, int] | None:
        first = max(0, int(np.floor((low + half) / self.pixel_size)))
        last = min(count, int(np.ceil((high + half) / self.pixel_size)))
        return (first, last) if first < last else None


class PaintingRules:
    """Start layout, painting and score of the painting task (see the module docstring).

    Attributes
    ----------
    canvas : PaintCanvas
        The sheet's painting, cleared by :meth:`reset`.
    """

    task = "painting"
    scene = SCENE
    movables = BRUSHES
    observes = True

    def __init__(self) -> None:
        self.canvas = PaintCanvas(SHEET, list(PAINT_COLOURS.values()))

    def start_poses(self, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
        """Brushes in random pots, upright, shifted a little and spun about their axis.

        Parameters
        ----------
        rng : numpy.random.Generator

        Returns
        -------
        positions : ndarray, shape (3, 3)
            Bristle tips, metres, on the pots' floors.
        orientations : ndarray, shape (3, 4)
            Scalar-last quaternions (turns about the vertical).
        """
        order = rng.permutation(len(BRUSHES))
        shift = rng.uniform(-JITTER, JITTER, (len(BRUSHES), 2))
        positions = POT_SLOTS[order] + np.c_[shift, np.zeros(len(BRUSHES))]
        spin = rng.uniform(-np.pi, np.pi, len(BRUSHES))
        return positions, Rotation.from_euler("z", spin[:, None]).as_quat()

    def reset(self) -> None:
        """Blank sheet."""
        self.canvas.clear()

    def observe(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> None:
        """Paint with the held brush's tip (its body origin); lift the stroke otherwise.

        Parameters
        ----------
        positions : ndarray, shape (3, 3)
            Bristle tips, metres.
        orientations : ndarray, shape (3, 4)
            Scalar-last quaternions (unused: the tip is the body origin).
        held : int or None
            Index of the brush in the gripper.
        """
        if held is None:
            self.canvas.lift()
        else:
            self.canvas.paint(positions[held], held)

    def score(self, positions: np.ndarray, orientations: np.ndarray, held: int | None) -> TaskScore:
        """Colours with at least :data:`MIN_PIXELS` pixels on the sheet.

        Returns
        -------
        TaskScore
            ``value`` 0-3; ``details``: painted pixels per brush name.
        """
        counts = self.canvas.pixel_counts()
        details = {brush.name: float(n) for brush, n in zip(BRUSHES, counts)}
        return TaskScore(value=float(np.sum(counts >= MIN_PIXELS)), maximum=float(len(BRUSHES)), details=details)
