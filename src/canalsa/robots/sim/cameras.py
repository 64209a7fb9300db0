"""Offscreen cameras of the simulation: where they are and how their images are rendered.

Two cameras are built into every simulated scene (:mod:`canalsa.robots.sim.model`):

- ``"front"``: fixed, where the user sits, about (1.2, 0, 0.9) m, looking back at the robot's
  workspace; the image's right is world +y, the user's right.
- ``"wrist"``: on the hand, looking along the approach axis past the fingers.

Rendering is headless through ``mujoco.Renderer``; the OpenGL backend is chosen by
:mod:`canalsa.robots.sim.gl_backend` (``MUJOCO_GL=egl``, or ``osmesa``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import ConfigError
from ...core.geometry import WORLD_Z, normalize

__all__ = ["CameraView", "FRONT_VIEW", "look_at_orientation", "Cameras"]


@dataclass(frozen=True)
class CameraView:
    """A fixed camera: position, the point it looks at, vertical field of view.

    Parameters
    ----------
    position : tuple of 3 floats
        Camera position, metres, world frame.
    target : tuple of 3 floats
        Point the optical axis passes through, metres.
    fovy : float
        Vertical field of view, degrees.
    """

    position: tuple[float, float, float]
    target: tuple[float, float, float]
    fovy: float = 60.0


#: The user's view: seated in front of the robot, eyes at 0.9 m, looking at the workspace.
FRONT_VIEW = CameraView(position=(1.2, 0.0, 0.9), target=(0.35, 0.0, 0.42), fovy=60.0)


def look_at_orientation(position: np.ndarray, target: np.ndarray, up: np.ndarray = WORLD_Z) -> np.ndarray:
    """Orientation of a MuJoCo camera at ``position`` looking at ``target``.

    A MuJoCo camera looks along its local -z with local +y up in the image.

    Parameters
    ----------
    position, target : ndarray, shape (3,)
        Metres, in the frame the camera is attached to (world or a body); they must differ.
    up : ndarray, shape (3,)
        Direction shown as "up" in the image; not parallel to the viewing direction.

    Returns
    -------
    ndarray, shape (4,)
        Scalar-last quaternion ``(x, y, z, w)`` of the camera in that frame.
    """
    forward = normalize(np.asarray(target, float) - np.asarray(position, float))
    right = normalize(np.cross(forward, up))
    if not forward.any() or not right.any():
        raise ConfigError(
            f"camera at {tuple(position)} cannot look at {tuple(target)} with up {tuple(up)}",
            "camera view",
            "Choose a target different from the position and not straight above or below it",
        )
    image_up = np.cross(right, forward)
    return Rotation.from_matrix(np.column_stack([right, image_up, -forward])).as_quat()


class Cameras:
    """Renders the named cameras of a compiled model into RGB arrays.

    Parameters
    ----------
    model : mujoco.MjModel
        The compiled scene; its ``vis.global_.offwidth`` / ``offheight`` bound the image size.
    data : mujoco.MjData
        The simulation state rendered (read only).

    Notes
    -----
    One OpenGL context per image size is created on first use and kept. Render from one thread
    (the one stepping the simulation): OpenGL contexts are bound to a thread.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self._model = model
        self._data = data
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the cameras in the model."""
        return tuple(self._model.camera(i).name for i in range(self._model.ncam))

    def render(self, camera: str = "front", width: int = 640, height: int = 480) -> np.ndarray:
        """Render one camera image of the current simulation state.

        Parameters
        ----------
        camera : str
            A camera name of the model, e.g. ``"front"`` or ``"wrist"``.
        width, height : int
            Image size in pixels, at most the model's offscreen buffer (1280 x 960 by default).

        Returns
        -------
        ndarray, shape (height, width, 3), dtype uint8
            RGB image, a fresh array.

        Raises
        ------
        ConfigError
            For an unknown camera, an image size out of range, or no working OpenGL backend.
        """
        if camera not in self.names:
            raise ConfigError(f"no camera named {camera!r}", "Cameras.render", f"Use one of {', '.join(self.names)}")
        limit = (self._model.vis.global_.offwidth, self._model.vis.global_.offheight)
        if not (0 < width <= limit[0] and 0 < height <= limit[1]):
            raise ConfigError(
                f"image size {width}x{height} is outside 1x1..{limit[0]}x{limit[1]}",
                "Cameras.render",
                "Ask for a smaller image, or raise offscreen_size when building the scene",
            )
        renderer = self._renderer(width, height)
        renderer.update_scene(self._data, camera=camera)
        return renderer.render().copy()

    def close(self) -> None:
        """Free the OpenGL contexts."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        key = (width, height)
        if key not in self._renderers:
            try:
                self._renderers[key] = mujoco.Renderer(self._model, height=height, width=width)
            except Exception as exc:  # the OpenGL backends raise ImportError, RuntimeError, GLError...
                backend = os.environ.get("MUJOCO_GL", "")
                raise ConfigError(
                    f"offscreen rendering failed with MUJOCO_GL={backend!r} ({type(exc).__name__}: {exc})",
                    "Cameras.render",
                    "Import canalsa.robots.sim before anything imports mujoco (it sets MUJOCO_GL), or set "
                    "MUJOCO_GL=egl yourself; EGL needs the Debian packages libegl1 libegl-mesa0 libgl1-mesa-dri "
                    "(or use libosmesa6 with MUJOCO_GL=osmesa)",
                ) from exc
        return self._renderers[key]
