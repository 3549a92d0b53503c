"""Read a rosbag2 bag back as (topic, msgtype, time, message), with errors a user can act on."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader

from drill_sim_ros.bag.messages import jazzy_typestore
from drill_sim_ros.core.errors import BagError

__all__ = ["BagMessage", "check_bag_dir", "damaged_message", "open_raw", "read_bag"]

BagMessage = tuple[str, str, int, Any]
"""(topic, msgtype, log time (ns), deserialised message object)."""


def read_bag(path: str | Path, topics: Callable[[str], bool] | None = None) -> Iterator[BagMessage]:
    """Iterate over every message of a rosbag2 bag in log-time order.

    The bag is checked and opened when this is called (so a bad path fails here, not at the
    first ``next``); it is closed when the iteration ends or the iterator is dropped.
    Messages are decoded with the definitions embedded in the bag (the Jazzy typestore for
    bags that carry none).

    Args:
        path: bag directory (holding ``metadata.yaml`` and the storage file).
        topics: read only the topics this predicate accepts (``None``: all); the others are
            not decoded, so a topic of an unknown type does not stop the reading of the rest.

    Returns:
        Iterator of (topic, msgtype, log time (ns), message object).

    Raises:
        BagError: not a directory, no ``metadata.yaml`` (with a ``drill-sim recover`` hint when
            an ``.mcap`` is there, i.e. a writer that was killed before closing), or the
            storage cannot be read.
    """
    path = check_bag_dir(path)
    reader = AnyReader([path], default_typestore=jazzy_typestore())
    try:
        reader.open()
    except Exception as exc:
        raise BagError(damaged_message(path, exc)) from exc
    return _iterate(reader, path, topics)


def _iterate(
    reader: AnyReader, path: Path, topics: Callable[[str], bool] | None
) -> Iterator[BagMessage]:
    try:
        connections = [c for c in reader.connections if topics is None or topics(c.topic)]
        for connection, time_ns, rawdata in reader.messages(connections=connections):
            try:
                message = reader.deserialize(rawdata, connection.msgtype)
            except Exception as exc:
                msg = (
                    f"cannot decode a message of {connection.topic} [{connection.msgtype}] in "
                    f"bag {path}: {exc} (a message type without definition in the bag and not "
                    "in ROS 2 Jazzy, or a damaged message)"
                )
                raise BagError(msg) from exc
            yield connection.topic, connection.msgtype, time_ns, message
    except BagError:
        raise
    except Exception as exc:
        raise BagError(damaged_message(path, exc)) from exc
    finally:
        reader.close()


def check_bag_dir(path: str | Path) -> Path:
    """Check that ``path`` is a rosbag2 directory with a ``metadata.yaml``.

    Args:
        path: bag directory.

    Returns:
        The path as a :class:`Path`.

    Raises:
        BagError: as :func:`read_bag` (does not exist, not a directory, no ``metadata.yaml``
            with the ``drill-sim recover`` hint when an ``.mcap`` is there).
    """
    path = Path(path)
    if not path.exists():
        msg = f"bag {path} does not exist"
        raise BagError(msg)
    if not path.is_dir():
        msg = f"bag {path} is not a directory (a rosbag2 bag is a directory with metadata.yaml)"
        raise BagError(msg)
    if not (path / "metadata.yaml").is_file():
        mcaps = sorted(path.glob("*.mcap"))
        msg = f"bag {path} has no metadata.yaml"
        if mcaps:
            msg += (
                f"; {mcaps[0].name} is there, probably from a writer that did not close: "
                f"run `drill-sim recover {path}` to rebuild a readable bag"
            )
        raise BagError(msg)
    return path


def open_raw(path: str | Path) -> Reader:
    """Open a bag for raw reading (serialised bytes, no decoding): rosbags' rosbag2 Reader.

    The caller closes it (``reader.close()``). Connections carry ``msgtype``, ``msgdef`` and
    ``ext.offered_qos_profiles``; ``reader.messages(connections)`` yields
    (connection, log time, raw CDR bytes).

    Raises:
        BagError: as :func:`check_bag_dir`, or the metadata / storage cannot be read (with the
            ``drill-sim recover`` hint for a storage file without summary).
    """
    path = check_bag_dir(path)
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:
        raise BagError(damaged_message(path, exc)) from exc
    return reader


def damaged_message(path: Path, exc: BaseException) -> str:
    """The error text for a bag whose metadata or storage cannot be read."""
    text = str(exc)
    if text.startswith("Message type") or "hash mismatch" in text:
        return f"cannot read bag {path}: {text} (message definitions in the bag do not parse)"
    return (
        f"cannot read bag {path}: {exc}; if it was written by a process that was killed, "
        f"`drill-sim recover {path}` may rebuild a readable bag"
    )
