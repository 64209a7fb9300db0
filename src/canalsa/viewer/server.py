"""The browser viewer: a viser server showing the canal, the robot and the controls.

:class:`Viewer` owns the server. The run loop calls :meth:`Viewer.update` with every command
(it throttles itself: the 3-D scene at ``scene_rate``, the status text at ``panel_rate``, the
camera image at ``camera_rate``) and, for users without a gamepad, reads the page's on-screen
joystick, buttons and keyboard with :meth:`Viewer.web_intent`.

The server binds to 127.0.0.1 by default, so only this computer can open the page, and every
page may control the robot. Binding to another address (``host="0.0.0.0"``, the CLI's
``--host``) is a deliberate choice and warns: anyone on the network can then open the page, so
the viewer makes an access token (:attr:`Viewer.token`, printed by the launcher) and a page must
enter it before its controls count (:mod:`~canalsa.viewer.access`). Of the pages that may
control, one at a time does (:mod:`~canalsa.viewer.handover`); STOP works from every page.
Every connection passes the :class:`~canalsa.viewer.channel.ChannelGuard`: only this server's
own page (its ``Host`` and ``Origin``) may open the WebSocket, and a page may only set the
values of its own widgets, at a bounded rate. The page works offline: viser ships its web
client in its wheel and the viewer loads nothing from elsewhere.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np
import viser

from ..core.canal import Canal
from ..control.command import Command, ControllerState
from ..control.intent import Intent
from ..devices.profile import Profile, load_profile
from ..errors import ConfigError, type_error
from ..core.mapping import ViewFrame
from ..tasks.scenes import Scene
from .access import LOCAL_HOSTS, ControlAccess, add_access_prompt, needs_token
from .channel import ChannelGuard, WidgetRule
from .event_feed import EventFeed, sound_script_html
from .handover import ControlSeat, HandoverWidgets, add_handover_widgets
from .panel import StatusPanel
from .scene import SceneDrawing, default_urdf_path, load_urdf
from .web_input import WebControls, WebInput, add_web_controls

__all__ = ["LOCAL_HOSTS", "Viewer"]

#: Eye height of a user in a wheelchair, metres: where the initial camera looks from.
_EYE_HEIGHT = 1.15


class Viewer:
    """A browser page showing the canal, the robot, the controls and an on-screen joystick.

    Parameters
    ----------
    canal : Canal
        The canal being run.
    host : str
        Address to bind to; 127.0.0.1 (this computer only) by default. Any other address
        exposes the page to the network, warns, and needs an access token to control.
    port : int
        TCP port; if it is taken, viser uses the next free one (see :attr:`url`).
    urdf : str or Path, optional
        Robot model to draw; by default the Franka Panda of ``pybullet_data`` if ``pybullet``
        is installed, else only the end-effector markers.
    show_robot : bool
        Draw the robot model; False shows only the end-effector markers.
    profile : Profile or str, optional
        Gamepad profile (or a bundled profile's name or a ``.toml`` path) for the cheat sheet.
    scene : Scene, optional
        The task set-up (:func:`canalsa.tasks.scene`) to draw.
    view : ViewFrame, optional
        Where the user sits; the page's camera starts there (default: in front of the robot).
    disk_every : int, optional
        Draw every k-th disk (default: about 40 disks).
    reach : float
        How far past the edge a reach may go, m (the controller's ``reach``): drawn as a ring
        around the current disk while the user reaches.
    shadows : bool
        Cast shadows (they show how high the tool is above a table). Software-rendered browsers
        (no GPU) draw the robot several times faster without them.
    scene_rate, panel_rate, camera_rate : float
        Largest update rates of the 3-D scene, the status text and the camera image, Hz.
    clock : callable() -> float
        Wall clock for the throttling, the on-screen buttons and the pages' rate limits,
        seconds (default :func:`time.monotonic`); :meth:`web_intent` expects ``now`` from the
        same clock.
    token : str, optional
        The access token pages must enter to control the robot (8 or more printable ASCII
        characters, no spaces). Giving one requires it, whatever the host; by default a host
        other than 127.0.0.1, ``localhost`` and ::1 gets a random one (see :attr:`token`).
    require_token : bool
        Require a (random) token on this computer's addresses too.
    allowed_hosts : sequence of str
        More names of this computer that pages may use in the address bar (e.g. its DNS
        name when exposed with ``host="0.0.0.0"``); see
        :func:`~canalsa.viewer.channel.served_host_names` for the ones always accepted.

    Raises
    ------
    ConfigError
        For a bad rate, port, profile or token.
    FormatError
        If the URDF cannot be read.
    """

    def __init__(
        self,
        canal: Canal,
        host: str = "127.0.0.1",
        port: int = 8080,
        urdf: str | Path | None = None,
        profile: Profile | str | None = None,
        *,
        show_robot: bool = True,
        scene: Scene | None = None,
        view: ViewFrame | None = None,
        disk_every: int | None = None,
        reach: float = 0.15,
        shadows: bool = True,
        scene_rate: float = 30.0,
        panel_rate: float = 5.0,
        camera_rate: float = 4.0,
        clock: Callable[[], float] = time.monotonic,
        token: str | None = None,
        require_token: bool = False,
        allowed_hosts: tuple[str, ...] | list[str] = (),
    ):
        if not isinstance(canal, Canal):
            raise type_error(f"canal is a {type(canal).__name__}", "Viewer", "Pass a Canal")
        if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
            raise ConfigError(f"port {port!r} is not a TCP port", "Viewer", "Use a number from 1024 to 65535, e.g. 8080")
        self._periods = {}
        for name, rate in (("scene", scene_rate), ("panel", panel_rate), ("camera", camera_rate)):
            if not (isinstance(rate, (int, float)) and 0.0 < rate < float("inf")):
                raise ConfigError(f"{name}_rate = {rate!r} is not a positive rate", "Viewer", "Use e.g. 30 (Hz)")
            self._periods[name] = 1.0 / rate
        self.canal = canal
        self.host = host
        self.port = port
        self.profile = load_profile(profile) if isinstance(profile, (str, Path)) else profile
        self.task_scene = scene
        self.view = view or ViewFrame.front()
        self.disk_every = disk_every
        if isinstance(reach, bool) or not isinstance(reach, (int, float)) or not 0.0 <= reach < float("inf"):
            raise ConfigError(f"reach = {reach!r} is not a distance", "Viewer", "Pass the controller's reach in m, e.g. 0.15")
        self.reach = float(reach)
        self.shadows = bool(shadows)
        self.urdf_path = None if not show_robot else Path(urdf) if urdf is not None else default_urdf_path()
        self._urdf = load_urdf(self.urdf_path) if self.urdf_path is not None else None
        self._clock = clock
        self.access = ControlAccess.for_host(host, token, require_token)
        """ControlAccess: which pages may control the robot."""
        self.seat = ControlSeat(self.access)
        """ControlSeat: the one page in control."""
        self.web_input = WebInput(clock=clock, seat=self.seat)
        """WebInput: the page's joystick, buttons and keys (fed by the server's threads)."""
        self.guard = ChannelGuard(host, self.seat.allows, allowed_hosts, clock=clock)
        """ChannelGuard: who may open the WebSocket and what a page may send."""
        self._handover: dict[int, HandoverWidgets] = {}
        self.events = EventFeed(None if self.profile is None else self.profile.speech.phrases)
        """EventFeed: the run's events shown on the pages, with a sound each (:meth:`show_event`)."""
        self._event_order = 0.0
        self.seat.on_change(self._control_changed)
        self._server: viser.ViserServer | None = None
        self.drawing: SceneDrawing | None = None
        self.panel: StatusPanel | None = None
        self.controls: WebControls | None = None
        self._last = {"scene": -np.inf, "panel": -np.inf, "camera": -np.inf}
        self._started_at: float | None = None

    # -- life cycle ----------------------------------------------------------------------------

    @property
    def running(self) -> bool:
        """Whether the server is started (and not stopped)."""
        return self._server is not None

    @property
    def server(self) -> viser.ViserServer:
        """The viser server (after :meth:`start`)."""
        return self._checked_server()

    @property
    def token(self) -> str | None:
        """The access token a page must enter to control the robot; None when every page may."""
        return self.access.token

    @property
    def url(self) -> str:
        """Address of the page, e.g. ``http://127.0.0.1:8080`` (the actual port once started).

        It never contains the :attr:`token`: the page asks for it."""
        port = self._server.get_port() if self._server is not None else self.port
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{port}"

    def start(self) -> "Viewer":
        """Start the server and build the page; returns the viewer. Starting twice does nothing."""
        if self._server is not None:
            return self
        if needs_token(self.host):
            warnings.warn(
                f"the viewer listens on {self.host}:{self.port}, reachable from other computers: "
                "anyone there can watch the robot, and anyone with the access token can move it. "
                "The connection is not encrypted: use it on a trusted network or through an SSH "
                "tunnel to the default host 127.0.0.1",
                UserWarning,
                stacklevel=2,
            )
        server = viser.ViserServer(host=self.host, port=self.port, label="canalsa", verbose=False)
        try:
            self.guard.install(server)
            self._build(server)
        except BaseException:
            server.stop()
            raise
        self._server = server
        self._last = {"scene": -np.inf, "panel": -np.inf, "camera": -np.inf}
        return self

    def _build(self, server: viser.ViserServer) -> None:
        server.gui.configure_theme(control_width="large", show_share_button=False, show_logo=False)
        server.scene.set_up_direction("+z")
        server.scene.configure_default_lights(cast_shadow=self.shadows)
        server.scene.add_grid("/floor", width=2.0, height=2.0, cell_size=0.1, position=(0.4, 0.0, 0.0))
        self._place_camera(server)
        self.drawing = SceneDrawing(server, self.canal, self.task_scene, self._urdf, self.disk_every, self.reach)
        self.panel = StatusPanel(server, self.canal.length, self.profile)
        self._event_order = self.panel.status.order + 0.25  # each page's event line, below the status
        muted = self.profile is not None and not self.profile.speech.sounds
        server.gui.add_html(sound_script_html(muted), order=self.panel.status.order + 0.5)
        self.controls = add_web_controls(server, self.web_input, self.guard)
        server.on_client_connect(self._page_opened)
        server.on_client_disconnect(self._page_closed)
        server.gui.main_panel.dock_right()

    def _page_opened(self, client: viser.ClientHandle) -> None:
        widgets = add_handover_widgets(client, self.seat)
        self.guard.allow(widgets.button, WidgetRule("click", owner=client.client_id))
        self._handover[client.client_id] = widgets
        if self.access.required:
            add_access_prompt(client, self.access, self.guard, on_granted=self.seat.offer)
        self.events.page_opened(client, self._event_order)
        self.web_input.page_opened(client.client_id)

    def _page_closed(self, client: viser.ClientHandle) -> None:
        self._handover.pop(client.client_id, None)
        self.events.page_closed(client.client_id)
        self.web_input.page_closed(client.client_id)
        self.access.forget(client.client_id)
        self.guard.forget_page(client.client_id)

    def _control_changed(self, previous: int | None, holder: int | None) -> None:
        """Show the page in control on every page: its note, and a notification for a handover
        or a departure (not when the first page takes the free seat)."""
        if holder is None:
            notice = ("Nobody controls the robot", f"Page {previous} closed; another page may take control.")
        elif previous is None:
            notice = None
        else:
            notice = ("Control handed over", f"Page {holder} took control from page {previous}.")
        for widgets in tuple(self._handover.values()):
            widgets.show(self.seat)
            if notice is not None:
                widgets.client.add_notification(*notice, auto_close_seconds=6.0, with_close_button=True)

    def _place_camera(self, server: viser.ViserServer) -> None:
        """Initial camera: from the user's eyes, a little behind them, looking at the canal."""
        target = self.canal.centers.mean(axis=0)
        eye = np.asarray(self.view.origin, dtype=float) - 0.5 * np.asarray(self.view.forward, dtype=float)
        eye[2] = _EYE_HEIGHT
        server.initial_camera.position = tuple(eye)
        server.initial_camera.look_at = tuple(target)
        server.initial_camera.up = (0.0, 0.0, 1.0)

    def stop(self) -> None:
        """Stop the server (idempotent)."""
        server, self._server = self._server, None
        if server is not None:
            server.stop()
        self.web_input.release_all()

    def __enter__(self) -> "Viewer":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    def _checked_server(self) -> viser.ViserServer:
        if self._server is None:
            raise RuntimeError("Viewer: the viewer is not running. Call start() first (or use it as a context manager)")
        return self._server

    # -- per tick ------------------------------------------------------------------------------

    def _due(self, what: str, now: float) -> bool:
        if now - self._last[what] < self._periods[what]:
            return False
        self._last[what] = now
        return True

    def update(
        self,
        command: Command,
        robot_state=None,
        scene_objects: Mapping | None = None,
        score=None,
        timer: float | None = None,
        camera_image: np.ndarray | Callable[[], np.ndarray] | None = None,
    ) -> None:
        """Show the latest command, robot state, objects, score, timer and camera image.

        Cheap to call on every tick: each part is sent at most at its own rate, the rest of the
        calls return at once.

        Parameters
        ----------
        command : Command
            The controller's latest command.
        robot_state : RobotState, optional
            The robot's measured state (:class:`canalsa.robots.RobotState`).
        scene_objects : mapping, optional
            Object name to ``(position, orientation[, size])``, see :meth:`SceneDrawing.update`.
        score : TaskScore, number or str, optional
            The task's score so far (a TaskScore is shown as ``value / maximum``).
        timer : float, optional
            The controller's time, seconds; the page shows it counted from Start (the first
            command that is not IDLE), 00:00 before.
        camera_image : ndarray, shape (H, W, 3), uint8, or callable() -> ndarray, optional
            The front camera's image, or a function rendering it: the viewer calls it only
            when an image is due (at most ``camera_rate`` times a second), so the caller
            need not render on every tick.

        Raises
        ------
        ConfigError
            If the viewer is not running, or for a malformed camera image or object.
        """
        self._checked_server()
        now = self._clock()
        timer = self._task_time(command, timer)
        if self._due("scene", now):
            self.drawing.update(command, robot_state, scene_objects)
        if self._due("panel", now):
            alert = None if robot_state is None or robot_state.ok else robot_state.error
            self.panel.show_status(command, score, timer, alert)
            self.controls.show_mode(command.mode)
        if camera_image is not None and self._due("camera", now):
            self.panel.show_camera(camera_image() if callable(camera_image) else camera_image)

    def show_event(self, kind: str) -> None:
        """Show the run's event ``kind`` (one of :data:`canalsa.feedback.events.EVENTS`) on every
        page, with its sound; :attr:`events` keeps the latest ones.

        Raises
        ------
        ValueError
            For an unknown kind.
        """
        self.events.show(kind, self._clock())

    def _task_time(self, command: Command, timer: float | None) -> float | None:
        """``timer`` counted from the first command after Start (0 before it; a controller
        back to IDLE, e.g. reset for the next trial, starts the count again)."""
        if timer is None:
            return None
        if command.state == ControllerState.IDLE:
            self._started_at = None
            return 0.0
        if self._started_at is None:
            self._started_at = float(timer)
        return float(timer) - self._started_at

    def web_intent(self, now: float | None = None) -> Intent:
        """The on-screen joystick, buttons and keys as an Intent (press actions are taken).

        ``connected`` is False while no page is in control: a controller fed by the page pauses
        when the page in control closes. The other pages only watch: their joystick, buttons
        and keys are ignored, but their STOP counts.

        Parameters
        ----------
        now : float, optional
            Time on the viewer's ``clock`` (default: read it now), seconds.
        """
        return self.web_input.intent(self._clock() if now is None else now)
