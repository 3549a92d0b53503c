"""Live view without ROS: the telemetry on a Foxglove WebSocket (drill_sim_ros/live_view.py).

A WebSocket client speaking the Foxglove protocol (``foxglove.sdk.v1``: JSON ops, binary
message data ``opcode u8, subscription u32, log time u64, payload``) subscribes to every
channel the server advertises, decodes one message of each with the Jazzy typestore, and
publishes setpoints the way Foxglove's publish panel does (client advertise + binary
``opcode u8, channel u32, payload``). Everything on 127.0.0.1, on a free port.
"""

from __future__ import annotations

import asyncio
import json
import math
import struct
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("foxglove")
websockets = pytest.importorskip("websockets")

from test_bag_roundtrip import BLADES, POINT_NAMES, make_sample  # noqa: E402

from drill_sim_ros.bag.messages import TelemetryMessages, jazzy_typestore  # noqa: E402
from drill_sim_ros.live_view import LiveView, decode_setpoint, parse_address  # noqa: E402

SUBPROTOCOL = "foxglove.sdk.v1"


def _float64_cdr(value: float) -> bytes:
    return b"\x00\x01\x00\x00" + struct.pack("<d", value)


class Client:
    """A Foxglove WebSocket client in its own thread: subscribes to every advertised
    channel, keeps the first message of each, publishes setpoints when asked."""

    def __init__(self, port: int) -> None:
        self.port = port
        self.channels: dict[str, dict[str, Any]] = {}
        self.first: dict[str, tuple[int, bytes]] = {}
        self.subscribed = threading.Event()
        self.done = threading.Event()
        self._setpoints: list[tuple[str, str, bytes]] = []
        self._loop = asyncio.new_event_loop()
        self._thread = threading.Thread(target=self._loop.run_until_complete, args=(self._run(),))

    def start(self, setpoints: list[tuple[str, str, bytes]], expected: int) -> None:
        self._setpoints = setpoints
        self._expected = expected
        self._thread.start()

    async def _run(self) -> None:
        uri = f"ws://127.0.0.1:{self.port}"
        async with websockets.connect(uri, subprotocols=[SUBPROTOCOL]) as ws:
            by_sub: dict[int, str] = {}
            while len(self.channels) < self._expected:
                op = json.loads(await asyncio.wait_for(ws.recv(), 10))
                if op["op"] == "advertise":
                    for channel in op["channels"]:
                        self.channels[channel["topic"]] = channel
            subs = [{"id": k, "channelId": c["id"]} for k, c in enumerate(self.channels.values())]
            by_sub = {k: topic for k, topic in enumerate(self.channels)}
            await ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
            advertised = [
                {"id": 100 + k, "topic": topic, "encoding": encoding,
                 "schemaName": "std_msgs/msg/Float64"}
                for k, (topic, encoding, _data) in enumerate(self._setpoints)
            ]  # fmt: skip
            await ws.send(json.dumps({"op": "advertise", "channels": advertised}))
            await asyncio.sleep(0.5)  # both take effect on the server before anything comes
            for k, (_topic, _encoding, data) in enumerate(self._setpoints):
                await ws.send(struct.pack("<BI", 1, 100 + k) + data)
            self.subscribed.set()
            while len(self.first) < len(self.channels):
                message = await asyncio.wait_for(ws.recv(), 10)
                if isinstance(message, bytes) and message[0] == 1:
                    _op, sub, log_time = struct.unpack_from("<BIQ", message)
                    self.first.setdefault(by_sub[sub], (log_time, message[13:]))
        self.done.set()

    def join(self) -> None:
        self._thread.join(timeout=30)


def test_every_channel_is_served_as_cdr_and_decodes_to_the_sample() -> None:
    """Every telemetry topic is advertised with its Jazzy schema (``ros2msg``) and ``cdr``
    encoding; one message of each arrives with its log time and decodes to the sample's
    values (the bytes are the bag's and the node's)."""
    messages = TelemetryMessages(POINT_NAMES, BLADES)
    specs = [s for s in messages.topic_specs() if not s.topic.endswith("/vibration")]
    view = LiveView(specs, port=0)
    try:
        client = Client(view.port)
        client.start([], expected=len(specs))
        assert client.subscribed.wait(20), "the client saw no channels"
        sample = make_sample(3)
        encoded = messages.encode(sample)
        for topic, (msgtype, raw) in encoded.items():
            view.publish(topic, msgtype, raw, sample.time_ns)
        store = jazzy_typestore()
        path = messages.well_path(sample.time_ns, [[0.0, 0.0, 0.0], [0.0, 0.0, 10.0]])
        view.publish("/drill/well_path", "nav_msgs/msg/Path",
                     messages.serialize("nav_msgs/msg/Path", path), sample.time_ns)  # fmt: skip
        status = [("drill_sim: solver", 0, "ok", {"dt_s": "0.00025"})]
        view.publish("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray",
                     messages.serialize("diagnostic_msgs/msg/DiagnosticArray",
                                        messages.diagnostics(sample.time_ns, status)),
                     sample.time_ns)  # fmt: skip
        client.join()
        assert client.done.is_set(), f"missing: {set(client.channels) - set(client.first)}"
    finally:
        view.close()
    for spec in specs:
        channel = client.channels[spec.topic]
        assert channel["encoding"] == "cdr" and channel["schemaName"] == spec.msgtype
        assert channel["schemaEncoding"] == "ros2msg" and channel["schema"]
        log_time, payload = client.first[spec.topic]
        assert log_time == sample.time_ns
        decoded = store.deserialize_cdr(payload, spec.msgtype)
        if spec.topic in encoded:
            assert payload == encoded[spec.topic][1]
    wrench = store.deserialize_cdr(client.first["/drill/bit/wrench"][1],
                                   "geometry_msgs/msg/WrenchStamped")  # fmt: skip
    assert (wrench.wrench.force.x, wrench.wrench.torque.x) == (sample.bit.wob_n, sample.bit.tob_n_m)
    assert decoded is not None


def test_setpoints_from_foxglove_go_through_the_topics_validation(physics_case) -> None:
    """A client's ``/drill/setpoint/rpm`` (CDR Float64) and ``…/wob`` (JSON) are applied by
    the run's thread; a negative rpm is refused (the previous setpoint stays, the refusal is
    the run's last rejection, as for a topic)."""
    from drill_sim_ros.app.headless import _apply_live_setpoints
    from drill_sim_ros.core.simulation import Simulation
    from drill_sim_ros.run.loop import RunLoop

    view = LiveView(port=0)
    sent = [
        ("/drill/setpoint/rpm", "cdr", _float64_cdr(90.0)),
        ("/rig1/drill/setpoint/wob", "json", json.dumps({"data": 2.0e4}).encode()),
        ("/drill/setpoint/rpm", "cdr", _float64_cdr(-5.0)),
    ]
    try:
        client = Client(view.port)
        client.start(sent, expected=0)
        assert client.subscribed.wait(20)
        for _ in range(100):
            if view.pending_setpoints >= 3:
                break
            threading.Event().wait(0.05)
        run = RunLoop(Simulation(physics_case(100.0, 10.0)))
        _apply_live_setpoints(run, view)
    finally:
        view.close()
    assert run.sim.rpm_setpoint == 90.0
    assert run.sim.wob_setpoint_n == 2.0e4
    assert run.rejection is not None and run.rejection.name == "rpm"
    assert run.rejection.source == "live /drill/setpoint/rpm"


def test_setpoint_decoding_and_addresses() -> None:
    assert decode_setpoint("cdr", _float64_cdr(61.5)) == 61.5
    assert decode_setpoint("json", b'{"data": 7}') == 7
    assert isinstance(decode_setpoint("cdr", b"\x00\x01\x00\x00"), str)  # refused downstream
    assert isinstance(decode_setpoint("protobuf", b""), str)
    assert math.isnan(decode_setpoint("cdr", _float64_cdr(math.nan)))  # type: ignore[arg-type]
    assert parse_address("127.0.0.1:9000") == ("127.0.0.1", 9000)
    assert parse_address("8766") == ("127.0.0.1", 8766)
    for bad in ("localhost", "x:70000"):
        with pytest.raises(ValueError, match="live address"):
            parse_address(bad)


def test_simulate_live_serves_and_refuses_a_bad_address(tmp_path: Path) -> None:
    """``drill-sim simulate --live`` starts the server on loopback and completes; a bad
    address exits 2 with one line naming it."""
    cmd = [sys.executable, "-m", "drill_sim_ros", "simulate", "--duration", "0.05", "--no-bag",
           "--no-progress", "--live"]  # fmt: skip
    ok = subprocess.run(
        [*cmd, "--live-address", "127.0.0.1:0"], capture_output=True, text=True, timeout=300
    )
    assert ok.returncode == 0, ok.stderr
    assert "live view on ws://127.0.0.1:" in ok.stderr
    bad = subprocess.run(
        [*cmd, "--live-address", "nowhere"], capture_output=True, text=True, timeout=300
    )
    assert bad.returncode == 2
    assert "--live-address nowhere" in bad.stderr and "Traceback" not in bad.stderr


def test_a_type_the_store_does_not_know_is_skipped_not_fatal() -> None:
    view = LiveView(port=0)
    try:
        view.publish("/odd", "no_pkg/msg/Nothing", b"\x00\x01\x00\x00", 0)
        view.publish("/odd", "no_pkg/msg/Nothing", b"\x00\x01\x00\x00", 1)
    finally:
        view.close()
    assert view.published == 0 and "/odd" not in view.topics
