"""Crash safety: ``drill-sim recover`` after SIGKILL, and never a write into a valid bag.

Reference for "what was flushed": the MCAP chunk records complete on disk, found here by a
small independent parser of the record framing (opcode, length, chunk header fields, MCAP
spec), not by the recover code. Every message of those chunks must come back, byte for byte,
in write order, and the loss (the open chunk) must stay under 1 s of log time.
"""

from __future__ import annotations

import hashlib
import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from drill_sim_ros.bag.reader import read_bag
from drill_sim_ros.bag.recover import bag_is_complete, mcap_is_complete, recover
from drill_sim_ros.bag.writer import DEFAULT_CHUNK_MAX_SPAN_NS
from drill_sim_ros.cli import main

ROOT = Path(__file__).resolve().parents[1]
DRILL_SIM = [sys.executable, "-m", "drill_sim_ros"]

# A child that writes a deterministic telemetry stream (200 Hz, 3 points) and SIGKILLs itself.
WRITER_CHILD = r"""
import dataclasses, os, signal, sys
sys.path.insert(0, sys.argv[3])
from test_bag_roundtrip import BLADES, POINT_NAMES, WELL_PATH, make_sample
from drill_sim_ros.bag.writer import TelemetryBagWriter
bag = TelemetryBagWriter(sys.argv[1], POINT_NAMES, BLADES, compression=sys.argv[4] == "1")
bag.write_well_path(0, WELL_PATH)
for step in range(1, int(sys.argv[2]) + 1):
    bag.write_sample(dataclasses.replace(make_sample(step), time_ns=step * 5_000_000))
os.kill(os.getpid(), signal.SIGKILL)
"""
RATE_NS = 5_000_000


def sha(path: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(path.iterdir())}


def flushed_chunks(path: Path) -> list[tuple[int, int]]:
    """(message_start_time, message_end_time) of every complete chunk record in the file."""
    data = path.read_bytes()
    pos, out = 8, []
    while pos + 9 <= len(data):
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if pos + 9 + length > len(data):
            break
        if opcode == 0x06:
            out.append(struct.unpack_from("<QQ", data, pos + 9))
        pos += 9 + length
    return out


def expected_stream(steps: int) -> list[tuple[str, int, bytes]]:
    """The (topic, log time, CDR bytes) the writer child wrote, in order."""
    import dataclasses

    from test_bag_roundtrip import BLADES, POINT_NAMES, WELL_PATH, make_sample

    from drill_sim_ros.bag.messages import TelemetryMessages

    messages = TelemetryMessages(POINT_NAMES, BLADES)
    out = [
        (
            "/drill/well_path",
            0,
            messages.serialize("nav_msgs/msg/Path", messages.well_path(0, WELL_PATH)),
        )
    ]
    for step in range(1, steps + 1):
        sample = dataclasses.replace(make_sample(step), time_ns=step * RATE_NS)
        for topic, (msgtype, msg) in messages.build(sample).items():
            out.append((topic, sample.time_ns, messages.serialize(msgtype, msg)))
    return out


def raw_messages(bag: Path) -> list[tuple[str, int, bytes]]:
    mcaps = sorted(bag.glob("*.mcap"))
    assert len(mcaps) == 1
    with mcaps[0].open("rb") as stream:
        reader = make_reader(stream)
        return [
            (ch.topic, msg.log_time, msg.data)
            for _s, ch, msg in reader.iter_messages(log_time_order=False)
        ]


def run_killed_writer(tmp_path: Path, steps: int, compressed: bool) -> Path:
    bag = tmp_path / "killed"
    proc = subprocess.run(
        [
            sys.executable,
            "-c",
            WRITER_CHILD,
            str(bag),
            str(steps),
            str(ROOT / "tests"),
            "1" if compressed else "0",
        ],
        cwd=ROOT,
        capture_output=True,
        timeout=120,
    )
    assert proc.returncode == -signal.SIGKILL, proc.stderr.decode()
    assert not (bag / "metadata.yaml").exists()
    return bag


@pytest.mark.parametrize("compressed", [False, True])
def test_recover_after_sigkill_keeps_every_flushed_message(
    tmp_path: Path, compressed: bool
) -> None:
    steps = 800  # 4 s at 200 Hz: several chunks, the last one open at the kill
    bag = run_killed_writer(tmp_path, steps, compressed)
    (damaged,) = bag.glob("*.mcap")
    assert not mcap_is_complete(damaged)
    chunks = flushed_chunks(damaged)
    assert len(chunks) >= 4
    before = damaged.read_bytes()

    out = tmp_path / "recovered"
    assert main(["recover", str(bag), "-o", str(out)]) == 0
    assert damaged.read_bytes() == before, "-o must not touch the source"
    assert bag_is_complete(out)

    written = expected_stream(steps)
    got = raw_messages(out)
    flushed_end = chunks[-1][1]
    # A chunk may close between two messages of one sample (same log time): what it holds of
    # its last stamp is kept, the rest of that sample is in the open chunk.
    n_flushed = sum(1 for _t, t, _b in written if t < flushed_end)
    # Exactly the messages written before the open chunk, in order, bytes unchanged.
    assert got == written[: len(got)]
    assert len(got) >= n_flushed
    assert got[-1][1] >= flushed_end
    last = got[-1][1]
    assert steps * RATE_NS - last < DEFAULT_CHUNK_MAX_SPAN_NS, "at most the open chunk is lost"

    info = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["message_count"] == len(got)
    assert info["custom_data"]["recovered_by"] == "drill-sim recover"
    assert info["ros_distro"] == "jazzy"
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    well = topics["/drill/well_path"]["topic_metadata"]
    assert well["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert well["type_description_hash"].startswith("RIHS01_")
    # Every message decodes, with rosbags and with mcap_ros2 (embedded definitions).
    assert sum(1 for _ in read_bag(out)) == len(got)
    with next(out.glob("*.mcap")).open("rb") as stream:
        decoded = sum(
            1
            for _ in make_reader(
                stream, decoder_factories=[DecoderFactory()]
            ).iter_decoded_messages()
        )
    assert decoded == len(got)


def test_recover_in_place_keeps_the_damaged_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = run_killed_writer(tmp_path, 300, compressed=False)
    (damaged,) = bag.glob("*.mcap")
    before = damaged.read_bytes()
    # The reader refuses it and names the fix.
    assert main(["report", str(bag), "-o", str(tmp_path / "rep")]) == 2
    assert f"drill-sim recover {bag}" in capsys.readouterr().err
    assert main(["recover", str(bag)]) == 0
    assert (bag / f"{damaged.name}.orig").read_bytes() == before
    assert bag_is_complete(bag)
    n = sum(1 for _ in read_bag(bag))
    assert n > 0
    # A complete bag is never rewritten: a second recover is a no-op.
    state = sha(bag)
    assert main(["recover", str(bag)]) == 0
    assert "nothing to do" in capsys.readouterr().out
    assert sha(bag) == state


def test_recover_skips_a_damaged_chunk_and_keeps_the_rest(tmp_path: Path) -> None:
    bag = run_killed_writer(tmp_path, 800, compressed=True)
    (damaged,) = bag.glob("*.mcap")
    data = bytearray(damaged.read_bytes())
    # Scribble over the compressed data of the second chunk (framing left intact).
    pos, seen = 8, 0
    while True:
        opcode, length = struct.unpack_from("<BQ", data, pos)
        if opcode == 0x06:
            seen += 1
            if seen == 2:
                middle = pos + 9 + length // 2
                data[middle : middle + 64] = bytes(64)
                break
        pos += 9 + length
    damaged.write_bytes(bytes(data))
    result = recover(bag, output=tmp_path / "out")
    assert any("chunk of log time" in s for s in result.skipped)
    got = raw_messages(tmp_path / "out")
    written = expected_stream(800)
    assert set(got) < set(written)
    assert got[0] == written[0] and len(got) > len(written) // 3


def test_recover_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["recover", str(tmp_path / "missing")]) == 2
    assert "does not exist" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    assert main(["recover", str(tmp_path / "file")]) == 2
    assert "is not a directory" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["recover", str(tmp_path / "empty")]) == 2
    assert "no .mcap file" in capsys.readouterr().err
    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "junk.mcap").write_bytes(os.urandom(5000))
    before = sha(junk)
    assert main(["recover", str(junk)]) == 2
    err = capsys.readouterr().err
    assert "nothing readable" in err and "Traceback" not in err
    assert sha(junk) == before, "a failed recover leaves the source as it was"
    bag = run_killed_writer(tmp_path, 300, compressed=False)
    (tmp_path / "taken").mkdir()
    assert main(["recover", str(bag), "-o", str(tmp_path / "taken")]) == 2
    assert "exists already" in capsys.readouterr().err


@pytest.mark.slow
def test_kill_a_headless_simulate_and_recover(tmp_path: Path) -> None:
    """kill -9 a real ``drill-sim simulate`` mid-run (default 200 Hz telemetry)."""
    bag = tmp_path / "sim"
    proc = subprocess.Popen(
        [*DRILL_SIM, "simulate", "--duration", "60", "--bag", str(bag), "--no-progress"],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 120
        mcap = bag / "sim.mcap"
        while time.monotonic() < deadline:
            if mcap.exists() and len(flushed_chunks(mcap)) >= 3:
                break
            assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
            time.sleep(0.1)
        else:
            pytest.fail("the simulation wrote no chunks in time")
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    chunks = flushed_chunks(mcap)
    assert main(["recover", str(bag)]) == 0
    stamps: dict[str, list[int]] = {}
    for topic, _type, t_ns, message in read_bag(bag):
        stamps.setdefault(topic, []).append(t_ns)
        if topic.startswith("/drill/") and topic != "/drill/well_path":
            assert message.header.stamp.sec * 10**9 + message.header.stamp.nanosec == t_ns
    flushed_end = chunks[-1][1]
    imu = stamps["/drill/points/md1000/imu"]
    # 200 Hz: a sample every 5 ms from the first, none missing up to the last flushed chunk.
    assert imu == list(range(imu[0], imu[-1] + 1, RATE_NS))
    assert imu[-1] >= flushed_end - RATE_NS
    for topic, times in stamps.items():
        if topic.endswith("/vibration"):  # one burst a second, logged at its end
            assert times == [k * 10**9 for k in range(1, len(times) + 1)], topic
        elif topic.startswith(("/drill/points", "/drill/bit", "/drill/surface")):
            # The size rule may split the last sample's messages across the lost chunk.
            assert times == imu[: len(times)] and len(times) >= len(imu) - 1, topic
