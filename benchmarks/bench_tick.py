"""Controller tick latency for each input mapping, running and correcting (budget: 50 us median).

The canal is built from the bundled relocation demonstrations; the controller ticks at 1 kHz.
"Running" ticks advance along the canal (disk interpolation, mapping, ratio rule, safety);
"correcting" ticks move the target on the disk with a stick that circles, so the target goes in
and out of the canal through the elastic boundary. Each tick also passes its command through the
motion envelope (speed, acceleration, jump, turn and workspace limits) and the tracking watchdog
(``MotionEnvelope.limit`` and ``watch``, with the command as the measured pose: a perfect arm),
as every command does on its way to a robot; ``envelope_only`` is their share. Run
``python benchmarks/bench_tick.py``; prints one JSON object.
"""

from __future__ import annotations

import json
import math
import statistics
import time

from canalsa.core.build import build_canal
from canalsa.control import ControllerConfig, Intent, SharedController
from canalsa.control.envelope import PANDA_WORKSPACE, EnvelopeCounts, MotionEnvelope
from canalsa.core.mapping import MAPPING_NAMES, ViewFrame, mapping_from_name
from canalsa.tasks import bundled_demonstrations

DT = 0.001
TICKS = 5000


def _envelope(controller: SharedController) -> MotionEnvelope:
    command = controller.current_command()
    return MotionEnvelope(controller.config, PANDA_WORKSPACE, command.position, command.orientation)


def _latencies_us(controller: SharedController, envelope: MotionEnvelope, intents: list[Intent]) -> list[float]:
    """Tick, then limit and watch the command, as the run loop and the guarded robot do."""
    tick, limit, watch, clock = controller.tick, envelope.limit, envelope.watch, time.perf_counter_ns
    latencies = []
    for intent in intents:
        started = clock()
        command = tick(DT, intent)
        position, orientation = limit(command.position, command.orientation, DT)
        watch(position, orientation, DT)
        latencies.append((clock() - started) / 1000.0)
    return latencies


def _envelope_only_us(commands: list) -> list[float]:
    envelope = MotionEnvelope(ControllerConfig(), PANDA_WORKSPACE, commands[0].position, commands[0].orientation)
    limit, watch, clock = envelope.limit, envelope.watch, time.perf_counter_ns
    latencies = []
    for command in commands:
        started = clock()
        position, orientation = limit(command.position, command.orientation, DT)
        watch(position, orientation, DT)
        latencies.append((clock() - started) / 1000.0)
    return latencies


def _stats(latencies: list[float]) -> dict:
    ordered = sorted(latencies)
    return {
        "median_us": round(statistics.median(ordered), 2),
        "p99_us": round(ordered[int(0.99 * (len(ordered) - 1))], 2),
        "ticks": len(ordered),
    }


def run() -> dict:
    """Measure the tick latency; returns a JSON-ready dictionary."""
    canal = build_canal(bundled_demonstrations("relocation"))
    nothing = [Intent()] * TICKS
    circling = [
        Intent(stick=(math.cos(2.0 * math.pi * k / 1000), math.sin(2.0 * math.pi * k / 1000))) for k in range(TICKS)
    ]
    results = {"canal": {"disks": canal.n_disks, "length_m": round(canal.length, 3)}, "rate_hz": 1.0 / DT}
    for name in MAPPING_NAMES:
        controller = SharedController(canal, mapping_from_name(name), ViewFrame.front())
        envelope = _envelope(controller)
        _latencies_us(controller, envelope, [Intent(start=True)] + nothing[:500])  # warm-up
        running = _latencies_us(controller, envelope, nothing)
        assert controller.state == "running", "the canal is too short for the benchmark"
        correcting = _latencies_us(controller, envelope, circling)
        assert envelope.counts() == EnvelopeCounts(), "the envelope acted on the controller's commands"
        results[name] = {"running": _stats(running), "correcting": _stats(correcting)}
    controller = SharedController(canal, mapping_from_name("dynamic"), ViewFrame.front())
    commands = [controller.tick(DT, Intent(start=True))] + [controller.tick(DT) for _ in range(TICKS)]
    results["envelope_only"] = _stats(_envelope_only_us(commands))
    return results


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
