"""Read a rosbag2 bag back as (topic, msgtype, time, message), with errors a user can act on."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader

from drill_sim_ros.bag.messages import jazzy_typestore
from drill_sim_ros.core.errors import BagError

__all__ = ["BagMessage", "read_bag"]

BagMessage = tuple[str, str, int, Any]
"""(topic, msgtype, log time (ns), deserialised message object)."""


def read_bag(path: str | Path) -> Iterator[BagMessage]:
    """Iterate over every message of a rosbag2 bag in log-time order.

    The bag is checked and opened when this is called (so a bad path fails here, not at the
    first ``next``); it is closed when the iteration ends or the iterator is dropped.
    Messages are decoded with the definitions embedded in the bag (the Jazzy typestore for
    bags that carry none).

    Args:
        path: bag directory (holding ``metadata.yaml`` and the storage file).

    Returns:
        Iterator of (topic, msgtype, log time (ns), message object).

    Raises:
        BagError: not a directory, no ``metadata.yaml`` (with a ``drill-sim recover`` hint when
            an ``.mcap`` is there, i.e. a writer that was killed before closing), or the
            storage cannot be read.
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
    reader = AnyReader([path], default_typestore=jazzy_typestore())
    try:
        reader.open()
    except Exception as exc:
        msg = f"cannot read bag {path}: {exc}"
        raise BagError(msg) from exc
    return _iterate(reader, path)


def _iterate(reader: AnyReader, path: Path) -> Iterator[BagMessage]:
    try:
        for connection, time_ns, rawdata in reader.messages():
            message = reader.deserialize(rawdata, connection.msgtype)
            yield connection.topic, connection.msgtype, time_ns, message
    except BagError:
        raise
    except Exception as exc:
        msg = f"cannot read bag {path}: {exc}"
        raise BagError(msg) from exc
    finally:
        reader.close()
