"""A ROS 2 node that plays a robot arm, for canalsa's ROS 2 tests (run as its own process).

It subscribes to commanded ``geometry_msgs/PoseStamped`` (best effort, or reliable with
``--reliable-commands``), follows them with a first-order lag of time constant ``--lag``
seconds, and publishes its measured pose at ``--rate`` Hz. Commands on standard input:

``freeze``  stop moving and stop publishing (a stuck, silent driver);
``stall``   keep publishing but stop moving (an arm that does not follow);
``go``      back to normal;
``teach D`` be moved by hand along an arch (0.3 m along y, 0.1 m up and down) offset by D metres
            in x, then hold still: a kinesthetic demonstration to record;
``exit``    quit.

It prints ``ready`` once its publisher and subscriber exist and ``commanded x y z`` the first
time a command arrives, so tests wait on lines, not on time.
"""

from __future__ import annotations

import argparse
import math
import sys
import threading

import rclpy
from geometry_msgs.msg import PoseStamped
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--domain", type=int, required=True)
    parser.add_argument("--pose-topic", default="/lio_1c/pose")
    parser.add_argument("--command-topic", default="/commanded_pose")
    parser.add_argument("--start", type=float, nargs=3, default=(0.45, 0.0, 0.35))
    parser.add_argument("--orientation", type=float, nargs=4, default=(1.0, 0.0, 0.0, 0.0))
    parser.add_argument("--rate", type=float, default=200.0)
    parser.add_argument("--lag", type=float, default=0.02)
    parser.add_argument("--reliable-commands", action="store_true")
    args = parser.parse_args()

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=args.domain)
    node = rclpy.create_node("fake_arm", context=context)
    reliability = ReliabilityPolicy.RELIABLE if args.reliable_commands else ReliabilityPolicy.BEST_EFFORT
    command_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=reliability)
    state = {"position": list(args.start), "orientation": list(args.orientation), "target": None, "mode": "go"}
    state["taught"] = 0.0
    lock = threading.Lock()

    def on_command(message: PoseStamped) -> None:
        p, q = message.pose.position, message.pose.orientation
        with lock:
            first = state["target"] is None
            state["target"] = ([p.x, p.y, p.z], [q.x, q.y, q.z, q.w])
        if first:
            print(f"commanded {p.x:.4f} {p.y:.4f} {p.z:.4f}", flush=True)

    node.create_subscription(PoseStamped, args.command_topic, on_command, command_qos)
    publisher = node.create_publisher(PoseStamped, args.pose_topic, 10)
    period = 1.0 / args.rate
    alpha = 1.0 - math.exp(-period / args.lag)

    def step() -> None:
        with lock:
            mode, target = state["mode"], state["target"]
            if mode == "freeze":
                return
            if mode.startswith("teach"):
                offset = float(mode.split()[1])
                state["taught"] = u = min(1.0, state["taught"] + period / 3.0)  # 3 s along the arch
                x0, y0, z0 = args.start
                state["position"] = [x0 + offset, y0 - 0.15 + 0.3 * u, z0 + 0.1 * math.sin(math.pi * u)]
            if mode == "go" and target is not None:
                state["position"] = [c + alpha * (t - c) for c, t in zip(state["position"], target[0])]
                state["orientation"] = list(target[1])
            position, orientation = list(state["position"]), list(state["orientation"])
        message = PoseStamped()
        message.header.frame_id = "LIO_base_link"
        message.header.stamp = node.get_clock().now().to_msg()
        message.pose.position.x, message.pose.position.y, message.pose.position.z = position
        o = message.pose.orientation
        o.x, o.y, o.z, o.w = orientation
        publisher.publish(message)

    node.create_timer(period, step)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=lambda: _spin(executor, context), daemon=True)
    spinner.start()
    print("ready", flush=True)
    while line := sys.stdin.readline():  # one line at a time: no read-ahead on the pipe
        command = line.strip()
        if command == "exit":
            break
        if command in ("freeze", "stall", "go") or command.startswith("teach "):
            with lock:
                state["mode"] = command
                state["taught"] = 0.0
            print(f"mode {command}", flush=True)
    context.try_shutdown()
    spinner.join(timeout=2.0)


def _spin(executor, context) -> None:
    try:
        while context.ok():
            executor.spin_once(timeout_sec=0.05)
    except (ExternalShutdownException, Exception):
        pass


if __name__ == "__main__":
    main()
