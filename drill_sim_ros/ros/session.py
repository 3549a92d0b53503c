"""A :class:`~drill_sim_ros.ros.sim_node.DrillSimNode` in its own context and executor."""

from __future__ import annotations

import signal
import time
from collections.abc import Callable, Mapping, Sequence
from types import FrameType
from typing import Any

import rclpy
from rclpy.context import Context
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from drill_sim_ros.ros.sim_node import DrillSimNode
from drill_sim_ros.run.summary import StopReason

__all__ = ["NodeSession"]


class NodeSession:
    """A :class:`DrillSimNode` in its own context and executor (in-process use and ``main``).

    Args:
        parameters: parameter values (name → value), or None.
        args: command-line arguments for ``rclpy.init`` (``--ros-args ...``), or None.

    Raises:
        as :class:`DrillSimNode`.
    """

    def __init__(
        self, parameters: Mapping[str, Any] | None = None, args: Sequence[str] | None = None
    ) -> None:
        self.context = Context()
        rclpy.init(
            args=None if args is None else list(args),
            context=self.context,
            signal_handler_options=SignalHandlerOptions.NO,
        )
        try:
            self.node = DrillSimNode(context=self.context, parameter_overrides=parameters)
        except BaseException:
            rclpy.try_shutdown(context=self.context)
            raise
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._closed = False

    def spin(self, until: Callable[[], bool] | None = None, timeout_s: float | None = None) -> None:
        """Spin until the node is done, ``until()`` is true or ``timeout_s`` (wall) passed."""
        end = None if timeout_s is None else time.monotonic() + timeout_s
        node = self.node
        try:
            while not node.done and self.context.ok():
                if until is not None and until():
                    return
                if end is not None and time.monotonic() >= end:
                    return
                self.executor.spin_once(timeout_sec=0.0 if node.keeps_core_warm else 0.05)
        except ExternalShutdownException:
            node.request_stop(StopReason.INTERRUPTED, "context shut down")

    def install_signal_handlers(self) -> None:
        """SIGINT / SIGTERM request a clean stop (bag closed, exit 0)."""

        def handler(signum: int, frame: FrameType | None) -> None:
            self.node.request_stop(
                StopReason.INTERRUPTED, f"{signal.Signals(signum).name} received"
            )

        signal.signal(signal.SIGINT, handler)
        signal.signal(signal.SIGTERM, handler)

    def close(self) -> None:
        """Close the bag, destroy the node, shut the context down; idempotent."""
        if self._closed:
            return
        self._closed = True
        try:
            self.node.close_outputs()
        finally:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
            rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> NodeSession:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
