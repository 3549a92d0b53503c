"""Telemetry → rosbag2 bag (``metadata.yaml`` + ``.mcap``), written with rosbags, no DDS.

The bag is rosbag2 version 9 with the MCAP storage plugin and the Jazzy message definitions
embedded, so ``ros2 bag info/play``, Foxglove, rosbags and the ``mcap`` libraries all read it.
Every topic is recorded with its offered QoS (reliable, keep last 10, volatile; the well path
transient local), which ``ros2 bag play`` reuses.

Compression, when asked for, is zstd per MCAP chunk (``CompressionMode.STORAGE``), the only mode
Jazzy's MCAP plugin accepts; per-message compression would not play back there.
"""

from __future__ import annotations

import re
import struct
from binascii import crc32
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import MappingProxyType, TracebackType
from typing import Literal, Self

import numpy as np
from rosbags.interfaces import (
    Connection,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import Writer, WriterError
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode, StoragePlugin
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.typesys import TypesysError

from drill_sim_ros.bag.messages import (
    TOPIC_DIAGNOSTICS,
    TOPIC_WELL_PATH,
    DiagnosticStatusTuple,
    TelemetryMessages,
    TopicSpec,
)
from drill_sim_ros.core.errors import BagError
from drill_sim_ros.core.telemetry import TelemetrySample

__all__ = [
    "DEFAULT_CHUNK_MAX_SPAN_NS",
    "DEFAULT_CHUNK_SIZE_BYTES",
    "ROSBAG2_VERSION",
    "ROS_DISTRO",
    "TelemetryBagWriter",
    "qos_profile",
]

ROSBAG2_VERSION: Literal[9] = 9
"""rosbag2 metadata version written (Jazzy's)."""

ROS_DISTRO = "jazzy"
"""``ros_distro`` of the bag metadata, as rosbag2 writes it (rosbags writes ``rosbags``)."""

_ROS_DISTRO_LINE = re.compile(r"^(\s*ros_distro:) rosbags$", re.MULTILINE)


def _as_rosbag2_writes_it(metadata: str) -> str:
    """The metadata YAML with rosbag2's ``ros_distro`` instead of rosbags' own."""
    return _ROS_DISTRO_LINE.sub(rf"\1 {ROS_DISTRO}", metadata)


DEFAULT_CHUNK_SIZE_BYTES = 512 << 10
"""Uncompressed MCAP chunk size (bytes) at which a chunk is closed and written out.

A writer killed before ``close()`` loses its open chunk (``drill-sim recover`` rebuilds the
rest). The default paper case at the default 200 Hz telemetry writes ≈ 0.72 MB per second of
sim time, so 512 KiB holds ≈ 0.7 s; :data:`DEFAULT_CHUNK_MAX_SPAN_NS` bounds it at any rate.
"""

DEFAULT_CHUNK_MAX_SPAN_NS = 1_000_000_000
"""Log-time span (ns) after which a chunk is closed whatever its size: at most 1 s of sim time
is ever held in memory (and lost if the process is killed)."""

_MESSAGE_HEADER = struct.Struct("<BQHIQQ")
_UNSPECIFIED = QosTime(0, 0)  # RMW_DURATION_UNSPECIFIED: the rmw default (infinite)


def qos_profile(*, transient_local: bool = False, depth: int = 10) -> Qos:
    """The offered QoS recorded for a topic.

    Args:
        transient_local: durability transient local (late joiners get the last message) instead
            of volatile.
        depth: keep-last history depth.

    Returns:
        Reliable, keep-last ``depth``, volatile or transient local, automatic liveliness,
        deadline / lifespan / lease unspecified (the rmw defaults, infinite).
    """
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=depth,
        reliability=QosReliability.RELIABLE,
        durability=QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
        deadline=_UNSPECIFIED,
        lifespan=_UNSPECIFIED,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_UNSPECIFIED,
        avoid_ros_namespace_conventions=False,
    )


_CHUNK_CRC_OFFSET = 1 + 8 + 8 + 8 + 8
"""Bytes from a Chunk record's start to its uncompressed_crc: opcode, record length, message
start and end time, uncompressed size (MCAP spec)."""
_UINT32 = struct.Struct("<I")


class _ChunkedMcapWriter(McapWriter):
    """rosbags' MCAP storage with a configurable chunk size (rosbags fixes it at 1 MiB).

    Smaller chunks lose less when a writer is killed before ``close()`` (the open chunk is
    lost); larger ones compress better. A chunk is also closed before a message whose log time
    is ``chunk_max_span_ns`` or more after the chunk's first one, and every closed chunk is
    flushed to the OS at once, so a killed process loses at most the open chunk.
    """

    chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES
    chunk_max_span_ns: int = DEFAULT_CHUNK_MAX_SPAN_NS

    def close(self, version: int, metadata: str) -> None:
        # The MCAP file's own copy of the metadata (its ``rosbag2`` metadata record).
        super().close(version, _as_rosbag2_writes_it(metadata))

    def close_chunk(self) -> None:
        # rosbags writes 0 ("not computed") as the chunk's CRC of its uncompressed records;
        # rosbag2 writes it, and ``drill-sim recover`` needs it to tell a damaged chunk that
        # still decompresses from a good one: patched in after the record is written.
        crc = crc32(self.chunk.bio.getvalue())
        start = self.bio.tell()
        super().close_chunk()
        end = self.bio.tell()
        self.bio.seek(start + _CHUNK_CRC_OFFSET)
        self.bio.write(_UINT32.pack(crc))
        self.bio.seek(end)
        # Out of Python's buffer into the page cache: survives SIGKILL of this process.
        self.bio.flush()

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        # Same records as McapWriter.write; only the chunk-closing tests differ.
        pending = self.chunk
        if pending.msgs and timestamp - pending.message_start_time >= self.chunk_max_span_ns:
            self.close_chunk()
        self.message_start_time = min(timestamp, self.message_start_time)
        self.message_end_time = max(timestamp, self.message_end_time)
        self.channel_stats[connection.id] += 1
        chunk = self.chunk
        chunk.message_start_time = min(timestamp, chunk.message_start_time)
        chunk.message_end_time = max(timestamp, chunk.message_end_time)
        chunk.msgs[connection.id].append((timestamp, chunk.bio.tell()))

        # Message record: opcode, record length, channel id, sequence (unused), log time,
        # publish time, data (MCAP spec, as rosbags writes it).
        chunk.bio.write(
            _MESSAGE_HEADER.pack(0x05, 22 + len(data), connection.id, 0, timestamp, timestamp)
        )
        chunk.bio.write(data)

        if chunk.bio.tell() > self.chunk_size_bytes:
            self.close_chunk()


class _Rosbag2Writer(Writer):
    """rosbags' Writer with the chunk-size-aware MCAP storage."""

    STORAGE_PLUGINS = MappingProxyType(
        {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _ChunkedMcapWriter}
    )

    def close(self) -> None:
        """Close the bag; ``metadata.yaml`` then says ``ros_distro: jazzy`` as rosbag2's does."""
        super().close()
        meta = self.metapath
        if meta.is_file():
            text = meta.read_text("utf8")
            fixed = _as_rosbag2_writes_it(text)
            if fixed != text:
                tmp = meta.with_suffix(".yaml.tmp")
                tmp.write_text(fixed, "utf8")
                tmp.replace(meta)


class TelemetryBagWriter:
    """Writes telemetry samples, the well path and diagnostics to a new rosbag2 MCAP bag.

    The bag directory is created when the writer is constructed; use it in a ``with`` block,
    which closes the bag (``metadata.yaml`` written, MCAP summary complete) on leaving, also
    when the block raises (a diverged solver, Ctrl-C), so what was recorded stays readable.

    Topics are registered on their first message, each with its offered QoS; see
    ``docs/topics.md`` for the message mapping. Log time of every message = its stamp
    (simulation time, ns).

    Args:
        path: bag directory to create; it must not exist (never overwritten).
        point_names: telemetry point names, in the order of :attr:`TelemetrySample.points`.
        blade_count: per-blade depths of cut in each sample (0 for none).
        compression: zstd-compress each MCAP chunk.
        chunk_size_bytes: uncompressed chunk size (bytes) at which a chunk is written out.
        custom_data: string key → value pairs stored in ``metadata.yaml``'s ``custom_data``
            (e.g. the command that produced the bag).
        chunk_max_span_ns: log-time span (ns) after which a chunk is closed whatever its size.

    Raises:
        BagError: the path exists, cannot be created, a point name cannot be a topic name, or
            the chunk size is not positive.
    """

    def __init__(
        self,
        path: str | Path,
        point_names: Sequence[str],
        blade_count: int,
        compression: bool = False,
        *,
        chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
        custom_data: Mapping[str, str] | None = None,
        chunk_max_span_ns: int = DEFAULT_CHUNK_MAX_SPAN_NS,
    ) -> None:
        self.path = Path(path)
        if self.path.exists():
            msg = f"{self.path} exists already, not overwriting."
            raise BagError(msg)
        if chunk_size_bytes <= 0:
            msg = f"chunk_size_bytes must be positive, got {chunk_size_bytes}"
            raise BagError(msg)
        if chunk_max_span_ns <= 0:
            msg = f"chunk_max_span_ns must be positive, got {chunk_max_span_ns}"
            raise BagError(msg)
        self.messages = TelemetryMessages(point_names, blade_count)
        self._last_burst = 0
        self.tap: Callable[[str, str, bytes, int], None] | None = None
        """Called with (topic, msgtype, bytes, time ns) of every message written (the live
        view of a headless run), or None."""
        self._specs: dict[str, TopicSpec] = {s.topic: s for s in self.messages.topic_specs()}
        self._connections: dict[str, Connection] = {}
        self._counts: dict[str, int] = {}
        self._serialize = self.messages.typestore.serialize_cdr

        writer = _Rosbag2Writer(
            self.path, version=ROSBAG2_VERSION, storage_plugin=StoragePlugin.MCAP
        )
        if compression:
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for key, value in (custom_data or {}).items():
            writer.set_custom_data(str(key), str(value))
        try:
            writer.open()
        except (WriterError, OSError) as exc:
            msg = f"cannot create bag {self.path}: {exc}"
            raise BagError(msg) from exc
        assert isinstance(writer.storage, _ChunkedMcapWriter)
        writer.storage.chunk_size_bytes = chunk_size_bytes
        writer.storage.chunk_max_span_ns = chunk_max_span_ns
        self._writer: _Rosbag2Writer | None = writer

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc_val: BaseException | None,
        exc_tb: TracebackType | None,
    ) -> None:
        # Close also on an exception: a run that ended badly keeps a readable bag.
        self.close()

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has run."""
        return self._writer is None

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far, per topic."""
        return dict(self._counts)

    def write_sample(self, sample: TelemetrySample) -> None:
        """Write every telemetry topic of one sample, log time = ``sample.time_ns``.

        Args:
            sample: the telemetry sample (points and blades as given to the constructor).

        Raises:
            BagError: the bag is closed, or the sample does not match the points / blades.
        """
        time_ns = sample.time_ns
        # A point's vibration burst is written once, by the first sample that carries it.
        new_burst = sample.burst_index > 0 and sample.burst_index != self._last_burst
        for topic, (msgtype, raw) in self.messages.encode(sample, bursts=new_burst).items():
            self.write_raw(topic, msgtype, time_ns, raw)
        if new_burst:
            self._last_burst = sample.burst_index

    def write_well_path(self, time_ns: int, positions_ned_m: np.ndarray) -> None:
        """Write the well path (``nav_msgs/msg/Path`` on ``/drill/well_path``, transient local).

        Args:
            time_ns: stamp and log time (ns).
            positions_ned_m: (n, 3) hole-axis positions in frame ``well``: x = north, y = east,
                z = down (m).

        Raises:
            BagError: the bag is closed or the positions are not a finite (n, 3) array.
        """
        message = self.messages.well_path(time_ns, positions_ned_m)
        msgtype = self._specs[TOPIC_WELL_PATH].msgtype
        self.write_raw(TOPIC_WELL_PATH, msgtype, time_ns, self._serialize(message, msgtype))

    def write_diagnostics(self, time_ns: int, status: Sequence[DiagnosticStatusTuple]) -> None:
        """Write a ``diagnostic_msgs/msg/DiagnosticArray`` on ``/diagnostics``.

        Args:
            time_ns: stamp and log time (ns).
            status: (name, level, message, values) per status; level 0 OK, 1 WARN, 2 ERROR,
                3 STALE; values: key → value strings.

        Raises:
            BagError: the bag is closed or a level is out of range.
        """
        message = self.messages.diagnostics(time_ns, status)
        msgtype = self._specs[TOPIC_DIAGNOSTICS].msgtype
        self.write_raw(TOPIC_DIAGNOSTICS, msgtype, time_ns, self._serialize(message, msgtype))

    def write_raw(
        self,
        topic: str,
        msgtype: str,
        time_ns: int,
        rawdata: bytes | memoryview,
        *,
        transient_local: bool | None = None,
    ) -> None:
        """Write one already CDR-serialised message (as rclpy publishes it).

        Args:
            topic: topic name.
            msgtype: ROS 2 message type, e.g. ``sensor_msgs/msg/Imu``; must be in the Jazzy
                typestore (its definition is embedded in the bag).
            time_ns: log time (ns).
            rawdata: CDR bytes including the 4-byte encapsulation header.
            transient_local: offered durability when this message registers the topic; ``None``
                uses the telemetry table's (transient local for the well path only).

        Raises:
            BagError: the bag is closed, the topic was registered with another type, or the
                type is unknown.
        """
        connection = self._connections.get(topic)
        if connection is None:
            connection = self._add_connection(topic, msgtype, transient_local)
        elif connection.msgtype != msgtype:
            msg = f"topic {topic} is recorded as {connection.msgtype}, cannot write {msgtype}"
            raise BagError(msg)
        writer = self._writer
        if writer is None:
            msg = f"bag {self.path} is closed"
            raise BagError(msg)
        writer.write(connection, int(time_ns), rawdata)
        self._counts[topic] += 1
        if self.tap is not None:
            self.tap(topic, msgtype, bytes(rawdata), int(time_ns))

    def register_topic(
        self,
        topic: str,
        msgtype: str,
        *,
        offered_qos_profiles: Sequence[Qos] | None = None,
        transient_local: bool | None = None,
    ) -> None:
        """Register a topic before its first message, with the QoS its publishers offered.

        Used by recorders that subscribe to a graph (``drill-sim record``); :meth:`write_raw`
        registers unknown topics by itself with the telemetry table's QoS.

        Args:
            topic: topic name.
            msgtype: ROS 2 message type; must be in the Jazzy typestore.
            offered_qos_profiles: the publishers' offered QoS, recorded in ``metadata.yaml`` and
                the MCAP channel; ``None`` uses :func:`qos_profile` (with ``transient_local``).
            transient_local: durability when ``offered_qos_profiles`` is ``None``; ``None``
                uses the telemetry table's.

        Raises:
            BagError: the bag is closed, the topic is registered already, the type conflicts
                with the telemetry table or is not in the typestore.
        """
        if topic in self._connections:
            msg = f"topic {topic} is registered already"
            raise BagError(msg)
        self._add_connection(topic, msgtype, transient_local, offered_qos_profiles)

    def close(self) -> None:
        """Finish the MCAP file and write ``metadata.yaml``; idempotent."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        try:
            writer.close()
        except Exception as exc:
            writer.abort()
            msg = f"cannot close bag {self.path}: {exc}"
            raise BagError(msg) from exc

    def _add_connection(
        self,
        topic: str,
        msgtype: str,
        transient_local: bool | None,
        offered_qos_profiles: Sequence[Qos] | None = None,
    ) -> Connection:
        writer = self._writer
        if writer is None:
            msg = f"bag {self.path} is closed"
            raise BagError(msg)
        spec = self._specs.get(topic)
        if spec is not None and spec.msgtype != msgtype:
            msg = f"topic {topic} carries {spec.msgtype}, not {msgtype}"
            raise BagError(msg)
        if transient_local is None:
            transient_local = spec.transient_local if spec is not None else False
        try:
            connection = writer.add_connection(
                topic,
                msgtype,
                typestore=self.messages.typestore,
                offered_qos_profiles=(
                    [qos_profile(transient_local=transient_local)]
                    if offered_qos_profiles is None
                    else list(offered_qos_profiles)
                ),
            )
        except (KeyError, TypesysError) as exc:
            msg = f"message type {msgtype} of topic {topic} is not in the ROS 2 Jazzy typestore"
            raise BagError(msg) from exc
        self._connections[topic] = connection
        self._counts[topic] = 0
        return connection
