"""``drill-sim play``: publish a bag's messages on their topics with their recorded timing.

Works on any rosbag2 MCAP (or SQLite) bag whose message types rclpy can import: the recorded
serialised bytes are published unchanged (rclpy's ``Publisher.publish`` takes ``bytes`` and
hands them to ``publish_raw``), each topic with the QoS its publishers offered when it was
recorded (``offered_qos_profiles`` in ``metadata.yaml``; reliable, keep last 10, volatile when
none is recorded).

Timing: message k is published at ``start + (t_k − t_0 − start_offset) / rate`` on a monotonic
wall clock, where t are log times. ``clock_hz`` > 0 also publishes ``/clock``
(``rosgraph_msgs/msg/Clock``) with the bag time of the playback position, so nodes with
``use_sim_time`` follow the bag (a ``/clock`` topic in the bag is then not replayed).
SIGINT / SIGTERM stop the playback cleanly.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rosbags.interfaces import Qos, QosDurability, QosReliability

from drill_sim_ros.bag.reader import damaged_message, open_raw
from drill_sim_ros.core.errors import BagError
from drill_sim_ros.core.units import NS_PER_S
from drill_sim_ros.ros.recorder import message_class, ros_context, stop_signals

__all__ = [
    "DEFAULT_CLOCK_HZ",
    "DISCOVERY_MAX_S",
    "DISCOVERY_MIN_S",
    "DISCOVERY_SETTLE_S",
    "PlayResult",
    "play",
    "qos_to_rclpy",
]

DEFAULT_CLOCK_HZ = 100.0
"""``/clock`` rate with ``--clock`` (Hz of wall time)."""
CLOCK_TOPIC = "/clock"
_MAX_SLEEP_S = 0.05  # stay responsive to signals while waiting
DISCOVERY_SETTLE_S = 3.0
"""Before the first message, play waits until no publisher's count of matched subscribers has
changed for this long (``--discovery``): subscribers that were already running (a recorder,
a controller) match the new publishers within ≈ 0.1–1 s on an idle loopback graph, and a
message published before they match is lost to them (the player lost the first 0.7–0.9 s
so). With both cores busy the matches of one recorder's 30 topics came more than 1.5 s
apart (the first 1.8 s of one topic lost at 1.5 s): 3 s."""
DISCOVERY_UNEVEN_FACTOR = 2.0
"""While the publishers' matched counts differ (some topics matched by a subscriber that
others are not yet), the settle time is this many times longer: a recorder subscribing to
every topic leaves the counts uneven until its last subscription matches, and on a quiet
2-core VM one topic's match came > 3 s after the one before it (at the time read as a lost
discovery sample repaired at Fast DDS's 3 s heartbeat; :data:`DISCOVERY_MIN_S` names the
3 s participant announcement that was found later to cause the test's failures), so 3 s of
no change lost that topic's first 0.1 s.
A subscriber to some topics only (a controller) costs 6 s of waiting instead of 3."""
DISCOVERY_MIN_S = 4.5
"""The discovery wait lasts at least this long (s, when ``--discovery`` > 0): a participant
that misses the player's first announcements finds it at the next periodic one, 3 s after the
player starts (Fast DDS's default announcement period). Measured on loopback with a recorder
already running: in 5 of 15 playbacks the two found each other 2.98–3.03 s into the wait (in
the rest within 0.15 s), and with a 3 s wait of no change the playback started just before
that, losing every topic's first 0.06–0.2 s. 3 s + 1.5 s for the endpoints to match."""
DISCOVERY_MAX_S = 10.0
"""The discovery wait's cap (s): subscribers that keep appearing do not hold playback back."""


@dataclass
class PlayResult:
    """What a playback published.

    Attributes:
        counts: messages published per topic.
        loops: passes over the bag that were started.
        wall_s: playback time (s).
        stopped_by: ``"end"``, ``"signal"``.
    """

    counts: dict[str, int] = field(default_factory=dict)
    loops: int = 0
    wall_s: float = 0.0
    stopped_by: str = "end"


def _duration(t: Any) -> Any:
    from rclpy.duration import Duration

    sec, nsec = int(t.sec), int(t.nsec)
    if sec >= 2147483647 or (sec == 0 and nsec == 0):
        return Duration(nanoseconds=0)  # infinite / unspecified: the rmw default
    return Duration(seconds=sec, nanoseconds=nsec)


def qos_to_rclpy(profiles: Sequence[Qos]) -> Any:
    """The publisher QoS of a recorded topic.

    One recorded profile (or several equal ones) is used as is; for several different ones the
    publisher offers reliable if any was reliable and transient local if any was (a reliable /
    transient local publisher also serves best-effort / volatile subscribers). Depth: the
    largest recorded. No profile: reliable, keep last 10, volatile.
    """
    from rclpy.qos import (
        DurabilityPolicy,
        HistoryPolicy,
        LivelinessPolicy,
        QoSProfile,
        ReliabilityPolicy,
    )

    if not profiles:
        return QoSProfile(depth=10)
    first = profiles[0]
    reliable = any(p.reliability == QosReliability.RELIABLE for p in profiles)
    latched = any(p.durability == QosDurability.TRANSIENT_LOCAL for p in profiles)
    history = HistoryPolicy(first.history.value)
    if history not in (HistoryPolicy.KEEP_LAST, HistoryPolicy.KEEP_ALL):
        history = HistoryPolicy.KEEP_LAST
    liveliness = LivelinessPolicy(first.liveliness.value)
    if liveliness not in (LivelinessPolicy.AUTOMATIC, LivelinessPolicy.MANUAL_BY_TOPIC):
        liveliness = LivelinessPolicy.AUTOMATIC
    return QoSProfile(
        history=history,
        depth=max(1, *(int(p.depth) for p in profiles)),
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        deadline=_duration(first.deadline),
        lifespan=_duration(first.lifespan),
        liveliness=liveliness,
        liveliness_lease_duration=_duration(first.liveliness_lease_duration),
    )


def play(
    path: str | Path,
    *,
    rate: float = 1.0,
    loop: bool = False,
    clock_hz: float = 0.0,
    topics: Sequence[str] | None = None,
    start_offset_s: float = 0.0,
    delay_s: float = 0.0,
    wait_for_subscribers_s: float = 0.0,
    discovery_s: float = DISCOVERY_SETTLE_S,
    node_name: str = "drill_sim_player",
    log: Callable[[str], None] | None = None,
) -> PlayResult:
    """Publish a bag on its topics with its recorded timing.

    Args:
        path: bag directory.
        rate: playback speed factor (2 = twice as fast).
        loop: start again at the end until stopped.
        clock_hz: publish ``/clock`` at this wall rate (0: no clock).
        topics: play only these topics (``None``: all).
        start_offset_s: skip this much bag time from the start (s).
        delay_s: wait this long after creating the publishers (s), for discovery.
        wait_for_subscribers_s: wait up to this long until every publisher has a subscriber.
        discovery_s: then wait until the publishers' matched-subscriber counts have not
            changed for this long (s; at least :data:`DISCOVERY_MIN_S`, at most
            :data:`DISCOVERY_MAX_S` in all; 0: start at once).
        node_name: name of the player node.
        log: where progress lines go (default: stderr).

    Returns:
        The :class:`PlayResult`.

    Raises:
        BagError: not a readable bag, a chosen topic is not in it, a message type rclpy
            cannot import, bad arguments.
    """
    if not (math.isfinite(rate) and rate > 0.0):
        msg = f"rate must be a positive number, got {rate}"
        raise BagError(msg)
    checks = (
        ("clock rate", clock_hz),
        ("start offset", start_offset_s),
        ("delay", delay_s),
        ("wait for subscribers", wait_for_subscribers_s),
        ("discovery", discovery_s),
    )
    for name, value in checks:
        if not (math.isfinite(value) and value >= 0.0):
            msg = f"{name} must be a non-negative number, got {value}"
            raise BagError(msg)
    say = log or (lambda line: print(line, file=sys.stderr, flush=True))
    bag_path = Path(path)
    reader = open_raw(bag_path)
    try:
        return _play(
            reader,
            bag_path,
            rate=rate,
            loop=loop,
            clock_hz=clock_hz,
            topics=topics,
            start_offset_s=start_offset_s,
            delay_s=delay_s,
            wait_for_subscribers_s=wait_for_subscribers_s,
            discovery_s=discovery_s,
            node_name=node_name,
            say=say,
        )
    finally:
        reader.close()


def _settle_discovery(
    publishers: dict[str, Any], settle_s: float, stopped: Callable[[], bool]
) -> None:
    """Return once no publisher's matched-subscriber count has changed for ``settle_s``
    (× :data:`DISCOVERY_UNEVEN_FACTOR` while the counts differ) and :data:`DISCOVERY_MIN_S`
    have passed, or after :data:`DISCOVERY_MAX_S`."""
    t0 = time.monotonic()
    last = [p.get_subscription_count() for p in publishers.values()]
    since = t0
    while not stopped():
        now = time.monotonic()
        need = settle_s * (DISCOVERY_UNEVEN_FACTOR if len(set(last)) > 1 else 1.0)
        if (now - since >= need and now - t0 >= DISCOVERY_MIN_S) or now - t0 >= DISCOVERY_MAX_S:
            return
        time.sleep(0.02)
        counts = [p.get_subscription_count() for p in publishers.values()]
        if counts != last:
            last = counts
            since = time.monotonic()


def _play(
    reader: Any,
    bag_path: Path,
    *,
    rate: float,
    loop: bool,
    clock_hz: float,
    topics: Sequence[str] | None,
    start_offset_s: float,
    delay_s: float,
    wait_for_subscribers_s: float,
    discovery_s: float,
    node_name: str,
    say: Callable[[str], None],
) -> PlayResult:
    connections = list(reader.connections)
    in_bag = {c.topic for c in connections}
    if topics:
        missing = [t for t in topics if t not in in_bag]
        if missing:
            msg = f"topics not in bag {bag_path}: {missing}; it has {sorted(in_bag)}"
            raise BagError(msg)
        connections = [c for c in connections if c.topic in topics]
    if clock_hz > 0.0:
        connections = [c for c in connections if c.topic != CLOCK_TOPIC]
    if not connections:
        msg = f"bag {bag_path} has no messages to play"
        raise BagError(msg)
    classes: dict[str, Any] = {}
    unknown: list[str] = []
    for c in connections:
        try:
            classes[c.msgtype] = message_class(c.msgtype)
        except BagError:
            unknown.append(f"{c.topic} [{c.msgtype}]")
    if unknown:
        msg = (
            f"cannot play bag {bag_path}: message types that rclpy cannot import: "
            f"{', '.join(unknown)}; choose other topics with --topics"
        )
        raise BagError(msg)
    topic_types: dict[str, set[str]] = {}
    for c in connections:
        topic_types.setdefault(c.topic, set()).add(c.msgtype)
    clashing = [t for t, types in topic_types.items() if len(types) > 1]
    if clashing:
        msg = f"cannot play bag {bag_path}: topics with several types: {clashing}"
        raise BagError(msg)

    result = PlayResult()
    with stop_signals() as stopped, ros_context(node_name) as (_context, node, _executor):
        publishers: dict[str, Any] = {}
        for topic in topic_types:
            conns = [c for c in connections if c.topic == topic]
            profiles = [q for c in conns for q in getattr(c.ext, "offered_qos_profiles", [])]
            publishers[topic] = node.create_publisher(
                classes[conns[0].msgtype], topic, qos_to_rclpy(profiles)
            )
            result.counts[topic] = 0
        clock_pub = None
        clock_cls = None
        if clock_hz > 0.0:
            clock_cls = message_class("rosgraph_msgs/msg/Clock")
            from rclpy.qos import QoSProfile

            clock_pub = node.create_publisher(clock_cls, CLOCK_TOPIC, QoSProfile(depth=10))

        def sleep_until(deadline: float) -> bool:
            """Sleep to a monotonic deadline; False when a stop signal came first."""
            while True:
                if stopped():
                    return False
                left = deadline - time.monotonic()
                if left <= 0.0:
                    return True
                time.sleep(min(left, _MAX_SLEEP_S))

        t_wait = time.monotonic()
        if wait_for_subscribers_s > 0.0:
            deadline = t_wait + wait_for_subscribers_s
            waiting = list(publishers)
            while waiting and time.monotonic() < deadline and not stopped():
                waiting = [t for t in waiting if publishers[t].get_subscription_count() == 0]
                time.sleep(0.02)
            if waiting:
                say(f"play: no subscriber after {wait_for_subscribers_s:g} s on {waiting}")
        if discovery_s > 0.0:
            _settle_discovery(publishers, discovery_s, stopped)
        if delay_s > 0.0:
            sleep_until(time.monotonic() + delay_s)

        t_begin = reader.start_time
        offset_ns = round(start_offset_s * 1e9)
        t_first = t_begin + offset_ns
        clock_period = 1.0 / clock_hz if clock_hz > 0.0 else math.inf
        say(
            f"play: {bag_path}: {sum(c.msgcount for c in connections)} messages on "
            f"{len(publishers)} topics at rate {rate:g}" + (" (looping)" if loop else "")
        )
        t_start = time.monotonic()
        while not stopped():
            result.loops += 1
            wall0 = time.monotonic()
            next_clock = wall0

            def publish_clock(now_wall: float, wall0: float = wall0) -> None:
                assert clock_cls is not None and clock_pub is not None
                bag_ns = t_first + round((now_wall - wall0) * rate * 1e9)
                message = clock_cls()
                message.clock.sec, message.clock.nanosec = divmod(bag_ns, NS_PER_S)
                clock_pub.publish(message)

            try:
                stream = reader.messages(connections=connections, start=t_first)
                for connection, t_ns, raw in stream:
                    due = wall0 + (t_ns - t_first) / (rate * 1e9)
                    while clock_pub is not None and next_clock <= due:
                        if not sleep_until(next_clock):
                            break
                        publish_clock(next_clock)
                        next_clock += clock_period
                    if not sleep_until(due):
                        break
                    publishers[connection.topic].publish(bytes(raw))
                    result.counts[connection.topic] += 1
            except BagError:
                raise
            except Exception as exc:
                raise BagError(damaged_message(bag_path, exc)) from exc
            if stopped() or not loop:
                break
        result.stopped_by = "signal" if stopped() else "end"
        result.wall_s = time.monotonic() - t_start
        # Let reliable subscribers take the last messages before the publishers go away.
        time.sleep(0.2)
    say(
        f"play: published {sum(result.counts.values())} messages in {result.wall_s:.2f} s "
        f"({result.loops} pass{'es' if result.loops != 1 else ''}, stopped by {result.stopped_by})"
    )
    return result
