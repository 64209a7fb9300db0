"""Browser viewer (viser): the canal, the robot, the controls and an on-screen joystick.

>>> from canalsa.viewer import Viewer
>>> with Viewer(canal, profile="xbox") as viewer:     # http://127.0.0.1:8080
...     command = controller.tick(dt, viewer.web_intent())
...     viewer.update(command, robot.state())

* :class:`Viewer` (:mod:`~canalsa.viewer.server`): the server, ``update`` and ``web_intent``.
* :class:`SceneDrawing` (:mod:`~canalsa.viewer.scene`): canal, robot, arrows, task objects.
* :class:`StatusPanel` (:mod:`~canalsa.viewer.panel`): state, score, timer, camera, cheat sheet.
* :class:`WebInput` (:mod:`~canalsa.viewer.web_input`): on-screen joystick, buttons and keys.

See ``docs/viewer.md``.
"""

from .panel import StatusPanel
from .scene import SceneDrawing
from .server import LOCAL_HOSTS, Viewer
from .web_input import WebInput

__all__ = ["LOCAL_HOSTS", "SceneDrawing", "StatusPanel", "Viewer", "WebInput"]
