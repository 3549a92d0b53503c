"""The reference bags in ``bags/`` still read and decode, every message, with rosbags and with
``mcap`` + ``mcap_ros2``, and each has its regenerating command in ``bags/README.md``."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from drill_sim_ros.bag.reader import read_bag

BAGS = Path(__file__).resolve().parents[1] / "bags"
REFERENCE = sorted(p for p in BAGS.glob("ref_*") if p.is_dir())
EXPECTED = ("ref_30rpm_40kn", "ref_60rpm_40kn", "ref_120rpm_40kn")
MAX_BYTES = 5 * 1024 * 1024


def test_the_reference_bags_are_there() -> None:
    assert sorted(p.name for p in REFERENCE) == sorted(EXPECTED)


@pytest.mark.parametrize("bag", REFERENCE, ids=lambda p: p.name)
def test_reference_bag_reads_and_decodes(bag: Path) -> None:
    assert sum(p.stat().st_size for p in bag.iterdir()) < MAX_BYTES
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    }
    got: dict[str, int] = {}
    for topic, _type, t_ns, message in read_bag(bag):
        got[topic] = got.get(topic, 0) + 1
        if topic.startswith("/drill/points/"):
            assert message.header.stamp.sec * 10**9 + message.header.stamp.nanosec == t_ns
    assert got == counts
    (mcap,) = bag.glob("*.mcap")
    decoded: dict[str, int] = {}
    with mcap.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _schema, channel, _message, _ros in reader.iter_decoded_messages():
            decoded[channel.topic] = decoded.get(channel.topic, 0) + 1
    assert decoded == counts
    readme = (BAGS / "README.md").read_text()
    assert f"--bag bags/{bag.name} " in readme
