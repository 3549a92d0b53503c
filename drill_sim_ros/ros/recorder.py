"""``drill-sim record``: a subscribing recorder (like ``ros2 bag record``) writing rosbag2 MCAP.

The recorder joins the ROS graph with its own rclpy context, discovers topics every
:data:`DISCOVERY_PERIOD_S` (so it picks up a node started after it), subscribes to each chosen
topic with ``raw=True`` and writes the serialised bytes unchanged through
:class:`~drill_sim_ros.bag.writer.TelemetryBagWriter` (rosbag2 v9, MCAP, Jazzy message
definitions embedded, the publishers' offered QoS recorded).

Topic choice: by default the node's topics (``/drill/...``, ``/diagnostics``, ``/clock``);
``--topics`` names an exact subset; ``--all`` takes every topic but ``/rosout`` and
``/parameter_events`` (name them with ``--topics`` to get them).

Log time: the message's ``header.stamp`` when its first field is a ``std_msgs/Header``
(or a ``builtin_interfaces/Time``, e.g. ``/clock``), i.e. sim time for the node's topics;
otherwise the receive time on the recorder's clock (wall time, or ``/clock`` with
``use_sim_time``). ``log_time="receive"`` takes the receive time for every message (to check
the timing of a replay).

Subscriptions are reliable / transient local only where every publisher offers it (the
rosbag2 rule), keep last :data:`SUBSCRIPTION_DEPTH`. SIGINT and SIGTERM stop the recording
and close the bag (``metadata.yaml`` written, nothing lost).
"""

from __future__ import annotations

import importlib
import math
import os
import shutil
import signal
import struct
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import FrameType
from typing import Any

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)

from drill_sim_ros.bag.messages import jazzy_typestore
from drill_sim_ros.bag.writer import TelemetryBagWriter
from drill_sim_ros.core.errors import BagError
from drill_sim_ros.core.units import NS_PER_S

__all__ = [
    "DEFAULT_TOPICS",
    "DISCOVERY_PERIOD_S",
    "RecordResult",
    "message_class",
    "prepare_output",
    "qos_from_rclpy",
    "record",
    "ros_context",
    "stamp_offset_ns",
]

DEFAULT_TOPICS_PREFIX = "/drill/"
DEFAULT_TOPICS = ("/diagnostics", "/clock")
"""Recorded by default besides every ``/drill/...`` topic, in any namespace
(``/rig1/drill/...``: the node's topics resolve under its namespace)."""
ALL_EXCLUDED = ("/rosout", "/parameter_events")
"""Left out by ``--all`` (every node has them); name them with ``--topics`` to record them."""

DISCOVERY_PERIOD_S = 0.25
SUBSCRIPTION_DEPTH = 1000
"""Keep-last depth of the recorder's subscriptions: room for bursts while the writer works."""

_BAG_FILES = ("metadata.yaml",)
_BAG_SUFFIXES = (".mcap", ".orig", ".db3")
_INFINITE_NS = 0x7FFFFFFFFFFFFFFF  # RMW_DURATION_INFINITE
_INFINITE = QosTime(2147483647, 4294967295)  # as rosbag2 writes an infinite duration
_STAMP_TYPES = ("std_msgs/Header", "std_msgs/msg/Header", "builtin_interfaces/Time")
_ENCAPSULATION_LE = (0x00, 0x01)


@dataclass
class RecordResult:
    """What a recording wrote.

    Attributes:
        path: bag directory.
        counts: messages per topic.
        skipped: topic → why it was not recorded (unknown or ambiguous type).
        wall_s: recording time (s).
        stopped_by: ``"signal"``, ``"duration"`` or ``"shutdown"``.
    """

    path: Path
    counts: dict[str, int] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    wall_s: float = 0.0
    stopped_by: str = ""


def message_class(msgtype: str) -> Any:
    """The rclpy message class of a ROS 2 type name (``sensor_msgs/msg/Imu``).

    Raises:
        BagError: the name is not ``pkg/msg/Name`` or the package is not importable.
    """
    parts = msgtype.split("/")
    if len(parts) == 2:  # "pkg/Name" as some tools write it
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or parts[1] != "msg" or not all(parts):
        msg = f"{msgtype!r} is not a ROS 2 message type name (pkg/msg/Name)"
        raise BagError(msg)
    pkg, _, name = parts
    try:
        module = importlib.import_module(f"{pkg}.msg")
        return getattr(module, name)
    except (ImportError, AttributeError) as exc:
        msg = f"message type {msgtype} is not available to rclpy ({exc})"
        raise BagError(msg) from None


def stamp_offset_ns(cls: Any) -> bool:
    """Whether messages of this class start with a stamp (a Header or a Time field)."""
    fields = list(cls.get_fields_and_field_types().items())
    return bool(fields) and fields[0][1] in _STAMP_TYPES


def stamp_of(raw: bytes) -> int | None:
    """The leading ``builtin_interfaces/Time`` of a CDR message (ns), or None if too short."""
    if len(raw) < 12:
        return None
    fmt = "<iI" if (raw[0], raw[1]) == _ENCAPSULATION_LE else ">iI"
    sec, nanosec = struct.unpack_from(fmt, raw, 4)
    return sec * NS_PER_S + nanosec


def _qos_time(duration: Any) -> QosTime:
    ns = int(duration.nanoseconds)
    if ns >= _INFINITE_NS:
        return _INFINITE
    return QosTime(ns // NS_PER_S, ns % NS_PER_S)


def qos_from_rclpy(profile: Any) -> Qos:
    """rosbags :class:`Qos` of an rclpy ``QoSProfile`` (the enums share the rmw values)."""
    return Qos(
        history=QosHistory(int(profile.history)),
        depth=int(profile.depth),
        reliability=QosReliability(int(profile.reliability)),
        durability=QosDurability(int(profile.durability)),
        deadline=_qos_time(profile.deadline),
        lifespan=_qos_time(profile.lifespan),
        liveliness=QosLiveliness(int(profile.liveliness)),
        liveliness_lease_duration=_qos_time(profile.liveliness_lease_duration),
        avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
    )


@contextmanager
def ros_context(node_name: str, *, use_sim_time: bool = False) -> Iterator[tuple[Any, Any, Any]]:
    """A private rclpy context with one node and a single-threaded executor.

    rclpy's own signal handlers are not installed (the caller handles SIGINT / SIGTERM).
    ``ROS_DOMAIN_ID`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE`` come from the environment.

    Yields:
        (context, node, executor).

    Raises:
        BagError: rclpy is not installed or cannot start.
    """
    try:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter
        from rclpy.signals import SignalHandlerOptions
    except ImportError as exc:
        msg = f"rclpy is needed for this command and cannot be imported ({exc})"
        raise BagError(msg) from None
    context = rclpy.Context()
    try:
        rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:
        msg = f"cannot start ROS 2 (rclpy.init failed: {exc})"
        raise BagError(msg) from None
    node = None
    executor = None
    try:
        node = rclpy.create_node(
            node_name,
            context=context,
            parameter_overrides=[Parameter("use_sim_time", Parameter.Type.BOOL, use_sim_time)],
        )
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        yield context, node, executor
    finally:
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        if node is not None:
            node.destroy_node()
        if context.ok():
            context.try_shutdown()


@contextmanager
def stop_signals() -> Iterator[Callable[[], bool]]:
    """Turn SIGINT / SIGTERM into a flag for the duration of the block.

    Yields:
        A function telling whether a stop signal arrived.
    """
    stopped = {"flag": False}

    def handler(signum: int, frame: FrameType | None) -> None:
        stopped["flag"] = True

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield lambda: stopped["flag"]
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def prepare_output(path: Path, overwrite: bool) -> None:
    """Check that a bag may be created at ``path``; with ``overwrite`` remove an old bag there.

    Only a directory that looks like a bag (``metadata.yaml``, ``*.mcap`` and recovery
    leftovers, nothing else) or an empty one is removed: never an arbitrary directory.

    Raises:
        BagError: the path exists and ``overwrite`` is false, or it is not a bag directory.
    """
    if not path.exists() and not path.is_symlink():
        return
    if not overwrite:
        msg = f"{path} exists already; not overwriting it (use --overwrite to replace a bag)"
        raise BagError(msg)
    if not path.is_dir() or path.is_symlink():
        msg = f"{path} exists and is not a bag directory; not removing it"
        raise BagError(msg)
    foreign = [
        p.name
        for p in path.iterdir()
        if not (p.is_file() and (p.name in _BAG_FILES or p.suffix in _BAG_SUFFIXES))
    ]
    if foreign:
        msg = (
            f"{path} holds files that are not part of a bag ({', '.join(sorted(foreign)[:5])}); "
            "not removing it"
        )
        raise BagError(msg)
    shutil.rmtree(path)


def _wanted(topic: str, topics: Sequence[str] | None, all_topics: bool) -> bool:
    if topics:
        return topic in topics
    if all_topics:
        return topic not in ALL_EXCLUDED
    return (
        topic.startswith(DEFAULT_TOPICS_PREFIX)
        or DEFAULT_TOPICS_PREFIX in topic  # a namespaced rig's
        or topic in DEFAULT_TOPICS
    )


def _subscription_qos(profiles: Sequence[Any]) -> Any:
    """Reliable / transient local only where every publisher offers it (rosbag2's rule)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliable = all(p.reliability == ReliabilityPolicy.RELIABLE for p in profiles)
    latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=SUBSCRIPTION_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def record(
    path: str | Path,
    *,
    topics: Sequence[str] | None = None,
    all_topics: bool = False,
    duration_s: float | None = None,
    overwrite: bool = False,
    compression: bool = False,
    log_time: str = "header",
    use_sim_time: bool = False,
    node_name: str = "drill_sim_recorder",
    log: Callable[[str], None] | None = None,
) -> RecordResult:
    """Record topics of the ROS graph to a new bag until a signal, ``duration_s`` or shutdown.

    Args:
        path: bag directory to create.
        topics: exact topic names to record (``None``: the node's topics, see module doc).
        all_topics: every topic but ``/rosout`` and ``/parameter_events``.
        duration_s: stop after this many wall-clock seconds (``None``: until a signal).
        overwrite: replace an existing bag at ``path``.
        compression: zstd chunk compression.
        log_time: ``"header"`` (stamp when the message has one, else receive time) or
            ``"receive"`` (receive time for all).
        use_sim_time: the receive-time clock follows ``/clock``.
        node_name: name of the recorder node.
        log: where progress lines go (default: stderr).

    Returns:
        The :class:`RecordResult`; the bag is closed.

    Raises:
        BagError: the path exists (without ``overwrite``), rclpy is missing, bad arguments.
    """
    if log_time not in ("header", "receive"):
        msg = f"log_time must be 'header' or 'receive', got {log_time!r}"
        raise BagError(msg)
    if duration_s is not None and not (math.isfinite(duration_s) and duration_s > 0):
        msg = f"duration must be a positive number of seconds, got {duration_s}"
        raise BagError(msg)
    say = log or (lambda line: print(line, file=sys.stderr, flush=True))
    bag_path = Path(path)
    prepare_output(bag_path, overwrite)
    typestore = jazzy_typestore()
    result = RecordResult(bag_path)
    with (
        stop_signals() as stopped,
        ros_context(node_name, use_sim_time=use_sim_time) as (context, node, executor),
    ):
        custom = {
            "recorded_by": "drill-sim record",
            "ros_domain_id": os.environ.get("ROS_DOMAIN_ID", "0"),
        }
        writer = TelemetryBagWriter(bag_path, [], 0, compression=compression, custom_data=custom)
        from drill_sim_ros.ros.qos_events import QosEventGroup

        # one waitable for the subscriptions' QoS event handlers (qos_events: the executor
        # walks each waitable at every wake-up, and a recorder wakes for every message burst)
        events = QosEventGroup(node)
        subscriptions: dict[str, Any] = {}
        clock = node.get_clock()
        by_header = log_time == "header"

        def subscribe(topic: str, msgtype: str) -> None:
            infos = node.get_publishers_info_by_topic(topic)
            if not infos:
                return  # publisher gone again: retry at the next discovery
            try:
                cls = message_class(msgtype)
                if msgtype not in typestore.types:
                    raise BagError(f"{msgtype} is not in the ROS 2 Jazzy typestore")
            except BagError as exc:
                result.skipped[topic] = str(exc)
                say(f"record: skipping {topic}: {exc}")
                return
            offered = list(dict.fromkeys(qos_from_rclpy(i.qos_profile) for i in infos))
            writer.register_topic(topic, msgtype, offered_qos_profiles=offered)
            stamped = by_header and stamp_offset_ns(cls)

            def on_message(raw: bytes, topic: str = topic, msgtype: str = msgtype) -> None:
                t_ns = stamp_of(raw) if stamped else None
                if t_ns is None:
                    t_ns = clock.now().nanoseconds
                writer.write_raw(topic, msgtype, t_ns, raw)

            subscriptions[topic] = events.create_subscription(
                cls, topic, on_message, _subscription_qos([i.qos_profile for i in infos]), raw=True
            )
            say(f"record: subscribed to {topic} [{msgtype}]")

        def discover() -> None:
            for topic, types in node.get_topic_names_and_types():
                if topic in subscriptions or topic in result.skipped:
                    continue
                if not _wanted(topic, topics, all_topics):
                    continue
                if len(types) != 1:
                    result.skipped[topic] = f"several types on the topic: {types}"
                    say(f"record: skipping {topic}: several types {types}")
                    continue
                subscribe(topic, types[0])

        with writer:
            say(f"record: recording to {bag_path} (Ctrl-C to stop)")
            t0 = time.monotonic()
            next_discovery = t0
            while True:
                now = time.monotonic()
                if stopped():
                    result.stopped_by = "signal"
                    break
                if duration_s is not None and now - t0 >= duration_s:
                    result.stopped_by = "duration"
                    break
                if not context.ok():
                    result.stopped_by = "shutdown"
                    break
                if now >= next_discovery:
                    discover()
                    next_discovery = now + DISCOVERY_PERIOD_S
                executor.spin_once(timeout_sec=0.05)
            # What is already queued at the stop is still written.
            for _ in range(10_000):
                if not context.ok():
                    break
                before = sum(writer.message_counts.values())
                executor.spin_once(timeout_sec=0.0)
                if sum(writer.message_counts.values()) == before:
                    break
            result.wall_s = time.monotonic() - t0
            events.destroy()
            for sub in subscriptions.values():
                node.destroy_subscription(sub)
        result.counts = writer.message_counts
    total = sum(result.counts.values())
    say(
        f"record: {total} messages on {len(result.counts)} topics in {result.wall_s:.1f} s "
        f"written to {bag_path} (stopped by {result.stopped_by})"
    )
    return result
