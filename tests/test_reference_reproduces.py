"""The reference bags in ``bags/`` are what HEAD computes: a refactor changes no physics.

Each bag is regenerated with its command from ``bags/README.md`` (the same ``drill-sim
simulate`` call, in process) and compared with the stored one: every telemetry message
(everything but ``/diagnostics``, whose achieved real-time factor is a wall-clock measurement)
must be byte-identical, and so the statistics the bag report derives from them — checked too,
indicator by indicator. When the physics changes on purpose, the bags are regenerated with the
README's commands and committed with the change (bags/README.md says how).
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from drill_sim_ros import cli
from drill_sim_ros.analysis.bag_report import write_report
from drill_sim_ros.bag.reader import open_raw

BAGS = Path(__file__).resolve().parents[1] / "bags"
COMMAND = re.compile(r"`drill-sim (simulate [^`]*--bag bags/(ref_[a-z0-9_]+) [^`]*)`")


def _commands() -> dict[str, list[str]]:
    """Bag name → its ``drill-sim`` arguments, from the table in bags/README.md."""
    text = (BAGS / "README.md").read_text(encoding="utf-8")
    return {m.group(2): shlex.split(m.group(1)) for m in COMMAND.finditer(text)}


def _messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Topic → [(log time ns, raw CDR bytes)] of every message but /diagnostics."""
    reader = open_raw(bag)
    out: dict[str, list[tuple[int, bytes]]] = {}
    try:
        for connection, t_ns, raw in reader.messages():
            if connection.topic != "/diagnostics":
                out.setdefault(connection.topic, []).append((t_ns, bytes(raw)))
    finally:
        reader.close()
    return out


def test_every_reference_bag_has_a_command() -> None:
    stored = sorted(p.name for p in BAGS.glob("ref_*") if p.is_dir())
    assert stored and sorted(_commands()) == stored


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(_commands()))
def test_reference_bag_reproduces_at_head(name: str, tmp_path: Path) -> None:
    args = _commands()[name]
    fresh = tmp_path / name
    args[args.index("--bag") + 1] = str(fresh)
    assert cli.main([*args, "--no-progress"]) == 0
    stored_messages = _messages(BAGS / name)
    fresh_messages = _messages(fresh)
    assert sorted(fresh_messages) == sorted(stored_messages)
    for topic, stored in stored_messages.items():
        got = fresh_messages[topic]
        assert len(got) == len(stored), topic
        changed = sum(a != b for a, b in zip(got, stored, strict=True))
        assert changed == 0, f"{topic}: {changed} of {len(stored)} messages differ"
    # The same statistics, indicator by indicator (reference: the stored bag's own report).
    fresh_report = write_report(fresh, tmp_path / "fresh_report").indicators
    stored_report = write_report(BAGS / name, tmp_path / "stored_report").indicators
    fresh_report.pop("bag", None)
    stored_report.pop("bag", None)
    assert fresh_report == stored_report
