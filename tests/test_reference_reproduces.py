"""The reference bags in ``bags/`` are what HEAD computes: a refactor changes no physics.

Each bag is regenerated with its command from ``bags/README.md`` (the same ``drill-sim
simulate`` call, in process) and compared with the stored one: every telemetry message
(everything but ``/diagnostics``, whose achieved real-time factor is a wall-clock measurement)
must be byte-identical, and so the statistics the bag report derives from them — checked too,
indicator by indicator. When the physics changes on purpose, the bags are regenerated with the
README's commands and committed with the change (bags/README.md says how).

Byte identity holds on the code-generation target that made the bags (``bags/codegen.txt``:
the instruction-set baseline numba, numpy and OpenBLAS run on, numba / llvmlite, libc —
:func:`codegen_target`), on any machine of it whatever its CPU model. On another
target the fastmath kernels round differently in the last bits, and the run's contact and
stick events amplify that to O(1) within about two seconds (measured between two CPUs: 1e-15
at the start, 1e-9 of the signal at 1 s, 3 % at 2 s). There the test checks what still
holds: the same topics, message counts and stamps over the whole bag, and every number of
every message within 1e-6 of its field's scale over the first :data:`PREFIX_S` seconds.
"""

from __future__ import annotations

import dataclasses
import re
import shlex
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from drill_sim_ros import cli
from drill_sim_ros.analysis.bag_report import write_report
from drill_sim_ros.bag.reader import open_raw, read_bag
from drill_sim_ros.core.kernel_cache import codegen_target

BAGS = Path(__file__).resolve().parents[1] / "bags"
COMMAND = re.compile(r"`drill-sim (simulate [^`]*--bag bags/(ref_[a-z0-9_]+) [^`]*)`")
PREFIX_S = 1.0
"""Seconds from the start within which another code-generation target must agree to 1e-6."""
RELATIVE_TOLERANCE = 1e-6
SAME_TARGET = (BAGS / "codegen.txt").read_text(encoding="utf-8").strip() == codegen_target()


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


def _numbers(value: Any, out: list[float]) -> None:
    """Append every number of a deserialised message (fields in order) to ``out``."""
    if isinstance(value, bool | int | float | np.number):
        out.append(float(value))
    elif isinstance(value, np.ndarray):
        out.extend(float(x) for x in value.ravel())
    elif isinstance(value, list | tuple):
        for item in value:
            _numbers(item, out)
    elif dataclasses.is_dataclass(value):
        for field in dataclasses.fields(value):
            _numbers(getattr(value, field.name), out)


def _bag_numbers(bag: Path) -> dict[str, list[tuple[int, list[float]]]]:
    """Topic → (log time ns, the numbers of the message) of every message but /diagnostics."""
    out: dict[str, list[tuple[int, list[float]]]] = {}
    for topic, _type, t_ns, msg in read_bag(bag, lambda t: t != "/diagnostics"):
        numbers: list[float] = []
        _numbers(msg, numbers)
        out.setdefault(topic, []).append((t_ns, numbers))
    return out


def test_numbers_walk_every_field() -> None:
    @dataclasses.dataclass
    class Inner:
        x: float
        v: Any

    @dataclasses.dataclass
    class Outer:
        n: int
        name: str
        inner: list[Inner]

    got: list[float] = []
    _numbers(Outer(3, "skip", [Inner(1.5, np.array([2.0, 4.0])), Inner(-1.0, np.zeros(0))]), got)
    assert got == [3.0, 1.5, 2.0, 4.0, -1.0]


def test_the_bags_record_their_codegen_target() -> None:
    line = (BAGS / "codegen.txt").read_text(encoding="utf-8").strip()
    # machine, numba's CPU, numpy's dispatch, OpenBLAS's core, numba / llvmlite / libc versions
    pattern = r"\S+ numba \S+ numpy \S+ openblas \S+ numba \S+ llvmlite \S+ \S+ \S+"
    assert re.fullmatch(pattern, line), line
    assert "host:" not in line  # made on a baseline, so any machine of it reproduces them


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
    if not SAME_TARGET:
        _check_prefix(fresh, BAGS / name, stored_messages, fresh_messages)
        return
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


def _check_prefix(
    fresh: Path,
    stored_bag: Path,
    stored_messages: dict[str, list[tuple[int, bytes]]],
    fresh_messages: dict[str, list[tuple[int, bytes]]],
) -> None:
    """Another code-generation target: same stamps everywhere, the same numbers at the start."""
    for topic, stored in stored_messages.items():
        got = fresh_messages[topic]
        assert [t for t, _ in got] == [t for t, _ in stored], f"{topic}: stamps differ"
    start_ns = min(t for msgs in stored_messages.values() for t, _ in msgs)
    until_ns = start_ns + int(PREFIX_S * 1e9)
    a = _bag_numbers(fresh)
    b = _bag_numbers(stored_bag)
    assert sorted(a) == sorted(b)
    for topic, stored_rows in b.items():
        rows = a[topic]
        assert [len(r) for _, r in rows] == [len(r) for _, r in stored_rows], topic
        if len({len(r) for _, r in stored_rows}) != 1 or not stored_rows[0][1]:
            continue  # variable-length messages (the string shape): their lengths matched
        # Each field against its largest magnitude over the whole bag (a field that starts
        # at zero, a twist at the static start, is judged on the scale it reaches).
        scale = np.max(np.abs(np.array([r for _, r in stored_rows])), axis=0)
        x = np.array([r for t, r in rows if t < until_ns])
        y = np.array([r for t, r in stored_rows if t < until_ns])
        if y.size == 0:
            continue  # nothing on this topic within the first second
        excess = np.abs(x - y) - RELATIVE_TOLERANCE * scale
        assert np.all(excess <= 0.0), (
            f"{topic}: differs by more than {RELATIVE_TOLERANCE:g} of its scale within the first "
            f"{PREFIX_S:g} s (field {int(np.argmax(np.max(excess, axis=0)))})"
        )
