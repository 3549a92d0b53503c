"""Bad input to ``report`` / ``play`` / ``recover``: one clear line, exit 2, no traceback, and
the source bag is never written."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from drill_sim_ros.bag.writer import TelemetryBagWriter
from drill_sim_ros.cli import main


def tree(path: Path) -> dict[str, str]:
    return {
        str(p.relative_to(path)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(path.rglob("*"))
        if p.is_file()
    }


def good_bag(path: Path) -> Path:
    from test_bag_roundtrip import BLADES, POINT_NAMES, SAMPLES, WELL_PATH

    with TelemetryBagWriter(path, POINT_NAMES, BLADES) as bag:
        bag.write_well_path(0, WELL_PATH)
        for sample in SAMPLES:
            bag.write_sample(sample)
    return path


def custom_type_bag(path: Path) -> Path:
    """A bag whose only topic has a type neither rclpy nor the Jazzy store knows (defined in
    the bag)."""
    msgtype, msgdef = "nope_msgs/msg/Thing", "int32 a\n"
    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(msgdef, msgtype))
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    conn = writer.add_connection(
        "/thing", msgtype, msgdef=msgdef, rihs01=store.hash_rihs01(msgtype)
    )
    writer.write(conn, 1, b"\x00\x01\x00\x00\x07\x00\x00\x00")
    writer.close()
    return path


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


@pytest.mark.parametrize("command", ["report", "play"])
def test_not_a_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str) -> None:
    code, err = run([command, str(tmp_path / "missing")], capsys)
    assert code == 2 and "does not exist" in err
    (tmp_path / "notes.txt").write_text("x")
    code, err = run([command, str(tmp_path / "notes.txt")], capsys)
    assert code == 2 and "is not a directory" in err
    (tmp_path / "empty").mkdir()
    code, err = run([command, str(tmp_path / "empty")], capsys)
    assert code == 2 and "no metadata.yaml" in err


@pytest.mark.parametrize("command", ["report", "play"])
def test_missing_metadata_hints_recover(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], command: str
) -> None:
    bag = good_bag(tmp_path / "bag")
    (bag / "metadata.yaml").unlink()
    before = tree(bag)
    code, err = run(
        [command, str(bag), *(["-o", str(tmp_path / "o")] if command == "report" else [])], capsys
    )
    assert code == 2 and f"drill-sim recover {bag}" in err
    assert tree(bag) == before


@pytest.mark.parametrize("damage", ["truncate", "corrupt"])
def test_damaged_mcap_hints_recover(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], damage: str
) -> None:
    bag = good_bag(tmp_path / "bag")
    (mcap,) = bag.glob("*.mcap")
    data = mcap.read_bytes()
    if damage == "truncate":
        mcap.write_bytes(data[: len(data) // 2])
    else:
        mcap.write_bytes(data[:100] + bytes(len(data) - 200) + data[-100:])
    before = tree(bag)
    code, err = run(["report", str(bag), "-o", str(tmp_path / "out")], capsys)
    assert code == 2 and "cannot read bag" in err and "drill-sim recover" in err
    code, err = run(["play", str(bag)], capsys)
    assert code == 2 and "drill-sim recover" in err
    assert tree(bag) == before


def test_unknown_message_types(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = custom_type_bag(tmp_path / "custom")
    before = tree(bag)
    code, err = run(["play", str(bag)], capsys)
    assert code == 2 and "rclpy cannot import" in err and "nope_msgs/msg/Thing" in err
    code, err = run(["report", str(bag), "-o", str(tmp_path / "out")], capsys)
    assert code == 2 and "holds no drill telemetry" in err
    assert tree(bag) == before


def test_play_bad_topic_choice(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bag = good_bag(tmp_path / "bag")
    code, err = run(["play", str(bag), "--topics", "/nope"], capsys)
    assert code == 2 and "topics not in bag" in err
    code, err = run(["play", str(bag), "--rate", "0"], capsys)
    assert code == 2


def test_recover_leaves_a_valid_bag_alone(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = good_bag(tmp_path / "bag")
    before = tree(bag)
    assert main(["recover", str(bag)]) == 0
    assert "nothing to do" in capsys.readouterr().out
    assert main(["recover", str(bag), "-o", str(tmp_path / "copy")]) == 0
    assert not (tmp_path / "copy").exists()
    assert tree(bag) == before
