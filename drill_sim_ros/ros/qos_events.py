"""The QoS event handlers of a node's publishers and subscriptions, waited on as one waitable.

rclpy gives every publisher and subscription two event handlers by default (the warnings for
an incompatible QoS and an incompatible type), each a separate waitable of the node. The
executor rebuilds its wait set on every wake-up and walks its waitables one by one (and looks
each ready one up in a list of all of them), so the node's 31 publishers cost 64 waitables and
≈ 1 ms of Python per wake-up: an empty 100 Hz timer beside 31 publishers uses 13–20 % of a
core, 4–7 % without their handlers (``scripts/bench_executor_waitables.py``, Jazzy's rclpy).
:class:`QosEventGroup` creates the same handlers, with rclpy's own default callbacks (the same
warnings), and puts them in the wait set as one waitable, at most every
:data:`POLL_PERIOD_S`: the events are discovery-time warnings that rcl keeps until they are
taken, so one is reported within that period of the executor's next wake-up (the node's timer
wakes it at 100 Hz) instead of at once.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from types import TracebackType
from typing import Any

from rclpy.event_handler import (
    EventHandler,
    PublisherEventCallbacks,
    SubscriptionEventCallbacks,
)
from rclpy.node import Node
from rclpy.waitable import NumberOfEntities, Waitable

__all__ = ["POLL_PERIOD_S", "QosEventGroup"]

POLL_PERIOD_S = 0.1
"""Least time between two wait sets the handlers take part in (s)."""


class QosEventGroup(Waitable):
    """Publishers and subscriptions whose QoS event handlers are waited on together.

    Args:
        node: the node that owns the entities; the group is added to its waitables.
        poll_period_s: least time between two wait sets with the handlers in them (s).
    """

    def __init__(self, node: Node, poll_period_s: float = POLL_PERIOD_S) -> None:
        super().__init__(node.default_callback_group)
        self._node = node
        self._handlers: list[EventHandler] = []
        self._ready: list[EventHandler] = []
        self._period_s = poll_period_s
        self._last_s = -float("inf")
        self._active = False  # the handlers are in the wait set being built
        node.add_waitable(self)

    @property
    def handlers(self) -> int:
        """Event handlers in the group."""
        return len(self._handlers)

    def create_publisher(self, msg_type: Any, topic: str, qos: Any) -> Any:
        """``node.create_publisher`` with the default event handlers in this group."""
        quiet = PublisherEventCallbacks(use_default_callbacks=False)
        publisher = self._node.create_publisher(msg_type, topic, qos, event_callbacks=quiet)
        return self._adopt(publisher, PublisherEventCallbacks())

    def create_subscription(
        self,
        msg_type: Any,
        topic: str,
        callback: Callable[[Any], None],
        qos: Any,
        *,
        raw: bool = False,
    ) -> Any:
        """``node.create_subscription`` with the default event handlers in this group
        (``raw``: the callback gets the serialised bytes)."""
        quiet = SubscriptionEventCallbacks(use_default_callbacks=False)
        subscription = self._node.create_subscription(
            msg_type, topic, callback, qos, event_callbacks=quiet, raw=raw
        )
        return self._adopt(subscription, SubscriptionEventCallbacks())

    def _adopt(self, entity: Any, defaults: Any) -> Any:
        """Add rclpy's default event handlers of ``entity`` (publisher or subscription)."""
        self._handlers += defaults.create_event_handlers(
            self.callback_group, entity.handle, entity.topic_name
        )
        return entity

    def destroy(self) -> None:
        """Leave the node's waitables and destroy the handlers (before the node goes)."""
        if self in self._node.waitables:
            self._node.remove_waitable(self)
        for handler in self._handlers:
            handler.destroy()
        self._handlers = []
        self._ready = []

    # The Waitable protocol, handler by handler. The executor enters each waitable first when
    # it builds a wait set, so that is where this round's membership is decided.

    def __enter__(self) -> None:
        now = time.monotonic()
        self._active = now - self._last_s >= self._period_s
        if not self._active:
            return
        self._last_s = now
        entered: list[EventHandler] = []
        try:
            for handler in self._handlers:
                handler.__enter__()
                entered.append(handler)
        except BaseException:
            for handler in reversed(entered):
                handler.__exit__(None, None, None)
            self._active = False
            raise

    def __exit__(
        self,
        t: type[BaseException] | None,
        v: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if not self._active:
            return
        self._active = False
        for handler in reversed(self._handlers):
            handler.__exit__(t, v, tb)

    def get_num_entities(self) -> NumberOfEntities:
        return NumberOfEntities(num_events=len(self._handlers) if self._active else 0)

    def add_to_wait_set(self, wait_set: Any) -> None:
        if self._active:
            for handler in self._handlers:
                handler.add_to_wait_set(wait_set)

    def is_ready(self, wait_set: Any) -> bool:
        if not self._active:
            return False
        self._ready = [h for h in self._handlers if h.is_ready(wait_set)]
        return bool(self._ready)

    def take_data(self) -> list[tuple[EventHandler, Any]]:
        ready, self._ready = self._ready, []
        return [(handler, handler.take_data()) for handler in ready]

    async def execute(self, taken_data: list[tuple[EventHandler, Any]]) -> None:
        for handler, data in taken_data:
            await handler.execute(data)
