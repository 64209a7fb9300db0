"""STOP latency of the browser viewer while other pages flood it (budget: 50 ms).

A viewer runs on 127.0.0.1 with the bundled relocation canal. One raw WebSocket page holds
control; in another process (as a hostile page in the browser would be), ``FLOODERS`` watcher
pages send held-button messages, hostile updates and garbage as fast as their sockets take them. The page in control clicks STOP ``TRIALS`` times; the
latency is from just before its STOP frame is sent to the moment the web input has it (the
next ``web_intent()``, i.e. the next control tick, then carries ``stop``). The guard throws a
flooding page out (:data:`canalsa.viewer.channel.FLOOD_DROPS`), so the flooders reconnect at
once, as a hostile page would. The same is measured with no flood. Run
``python benchmarks/bench_viewer_stop.py``; prints one JSON object.
"""

from __future__ import annotations

import asyncio
import json
import multiprocessing
import socket
import statistics
import threading
import time

import msgspec.msgpack
import viser
import websockets.asyncio.client

from canalsa.core.build import build_canal
from canalsa.tasks import bundled_demonstrations
from canalsa.viewer import Viewer, WebInput

TRIALS = 30
FLOODERS = 3
BUDGET_MS = 50.0
CAMERA = {
    "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [0.0, -1.0, 1.0], "fov": 1.0,
    "near": 0.01, "far": 100.0, "image_height": 480, "image_width": 640, "look_at": [0.4, 0.0, 0.3],
    "up_direction": [0.0, 0.0, 1.0],
}  # fmt: skip


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


async def _page(port: int):
    ws = await websockets.asyncio.client.connect(
        f"ws://127.0.0.1:{port}", origin=f"http://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None
    )

    async def drain():
        try:
            async for _ in ws:
                pass
        except websockets.ConnectionClosed:
            pass

    asyncio.get_running_loop().create_task(drain())
    await ws.send(msgspec.msgpack.encode(CAMERA))
    return ws


def _flood(port: int, hold_uuid: str, stop_uuid: str, started, done) -> None:
    """The flooding pages (run in a child process until ``done`` is set)."""
    hold = msgspec.msgpack.encode({"type": "GuiButtonHoldMessage", "uuid": hold_uuid, "frequency": 20.0})
    hostile = msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": stop_uuid, "updates": {"update_cb": []}})

    async def one() -> None:
        while not done.is_set():
            try:
                ws = await _page(port)
                started.set()
                while not done.is_set():
                    for _ in range(50):
                        await ws.send(hold)
                        await ws.send(hostile)
                        await ws.send(b"\xc1 garbage")
                await ws.close()
            except (websockets.ConnectionClosed, OSError):
                continue  # thrown out: come back

    async def main() -> None:
        await asyncio.gather(*(one() for _ in range(FLOODERS)))

    asyncio.run(main())


def _stats(latencies_ms: list[float]) -> dict:
    ordered = sorted(latencies_ms)
    return {
        "median_ms": round(statistics.median(ordered), 2),
        "p95_ms": round(ordered[int(0.95 * (len(ordered) - 1))], 2),
        "max_ms": round(ordered[-1], 2),
        "trials": len(ordered),
        "within_budget": ordered[-1] <= BUDGET_MS,
    }


async def _stops(viewer: Viewer, operator, registered: list, arrived: threading.Event) -> list[float]:
    stop = msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": viewer.controls.buttons["stop"]._impl.uuid, "updates": {"value": True}})
    latencies = []
    for _ in range(TRIALS):
        arrived.clear()
        sent = time.perf_counter()
        await operator.send(stop)
        if not await asyncio.get_running_loop().run_in_executor(None, arrived.wait, 10.0):  # no spinning: no GIL taken
            raise RuntimeError("STOP never arrived")
        latencies.append(1000.0 * (registered[-1] - sent))
        viewer.web_intent()  # the tick takes the STOP
        await asyncio.sleep(0.02)
    return latencies


def run() -> dict:
    """Measure the STOP latency; returns a JSON-ready dictionary."""
    registered: list[float] = []
    arrived = threading.Event()
    original = WebInput.stop

    def timed_stop(self, client_id=None):
        original(self, client_id)
        registered.append(time.perf_counter())
        arrived.set()

    WebInput.stop = timed_stop
    viewer = Viewer(build_canal(bundled_demonstrations("relocation")), port=_free_port(), show_robot=False)
    viewer.start()
    try:

        async def measure() -> dict:
            operator = await _page(viewer.server.get_port())
            while viewer.seat.holder is None:
                await asyncio.sleep(0.01)
            quiet = await _stops(viewer, operator, registered, arrived)
            context = multiprocessing.get_context("spawn")
            started, done = context.Event(), context.Event()
            uuids = (viewer.controls.pad["right"]._impl.uuid, viewer.controls.buttons["stop"]._impl.uuid)
            flooder = context.Process(target=_flood, args=(viewer.server.get_port(), *uuids, started, done), daemon=True)
            flooder.start()
            started.wait(timeout=120.0)
            while sum(viewer.guard.screened.values()) < 10_000:  # the flood is under way
                await asyncio.sleep(0.01)
            screened_before = sum(viewer.guard.screened.values())
            began = time.perf_counter()
            flooded = await _stops(viewer, operator, registered, arrived)
            seconds = time.perf_counter() - began
            rate = (sum(viewer.guard.screened.values()) - screened_before) / seconds
            done.set()
            flooder.join(timeout=30.0)
            if flooder.is_alive():
                flooder.terminate()
            await operator.close()
            return {
                "no_flood": _stats(quiet),
                f"{FLOODERS}_watchers_flooding": {
                    **_stats(flooded),
                    "flood_messages_per_s_screened": round(rate),
                    "flooders_thrown_out": viewer.guard.disconnected,
                },
            }

        results = asyncio.run(measure())
        results["dropped"] = {k: v for k, v in viewer.guard.drops.items() if ":" not in k}
        results["budget_ms"] = BUDGET_MS
        return results
    finally:
        viewer.stop()
        WebInput.stop = original


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
