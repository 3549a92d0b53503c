"""The rclpy executor's cost per wake-up with and without per-publisher QoS event handlers.

One node, 31 ``sensor_msgs/Imu`` publishers (the node's telemetry topic count) and an empty
100 Hz timer, spun for 8 s with ``spin_once(timeout_sec=0.1)``; prints the process CPU as a
share of one core and per tick, for rclpy's default handlers (two waitables per publisher)
and for the publishers without them (:mod:`drill_sim_ros.ros.qos_events` groups them into
one waitable). Loopback discovery on its own domain (``ROS_DOMAIN_ID`` 87 unless set).

Run: ``.venv/bin/python scripts/bench_executor_waitables.py``
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

SPIN_S = 8.0
PUBLISHERS = 31


def one(mode: str) -> None:
    import rclpy
    from rclpy.clock import Clock, ClockType
    from rclpy.event_handler import PublisherEventCallbacks
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import Imu

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("executor_bench", context=context)
    kw = (
        {}
        if mode == "default"
        else {"event_callbacks": PublisherEventCallbacks(use_default_callbacks=False)}
    )
    for i in range(PUBLISHERS):
        node.create_publisher(Imu, f"/executor_bench/t{i}", 10, **kw)
    ticks = [0]

    def tick() -> None:
        ticks[0] += 1

    node.create_timer(0.01, tick, clock=Clock(clock_type=ClockType.STEADY_TIME))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    c0, w0 = time.process_time(), time.perf_counter()
    while time.perf_counter() - w0 < SPIN_S:
        executor.spin_once(timeout_sec=0.1)
    cpu_s, wall_s = time.process_time() - c0, time.perf_counter() - w0
    print(
        f"{mode:>8}: {len(list(node.waitables))} waitables, {ticks[0]} ticks, "
        f"{cpu_s / wall_s * 100:.1f} % of a core, {cpu_s / max(ticks[0], 1) * 1e6:.0f} us a tick"
    )
    executor.shutdown()
    node.destroy_node()
    context.try_shutdown()


def main() -> int:
    if len(sys.argv) > 1:
        one(sys.argv[1])
        return 0
    env = dict(os.environ)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.setdefault("ROS_DOMAIN_ID", "87")
    for mode in ("default", "none", "default", "none"):  # each in a fresh process
        subprocess.run([sys.executable, __file__, mode], env=env, check=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
