"""Node internals that need no ROS: msg_config loading, real-time pacing, schedules."""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from drill_sim_ros.core.case import apply_overrides, case_from_mapping, load_case_mapping
from drill_sim_ros.core.errors import CaseError
from drill_sim_ros.ros.msg_config import (
    CHANNELS,
    default_msg_config_path,
    load_msg_config,
    msg_config_from_mapping,
)
from drill_sim_ros.ros.pacing import RateMeter, RealTimePacer
from drill_sim_ros.run.schedule import load_schedule, parse_schedule_csv

DEFAULT = yaml.safe_load(default_msg_config_path().read_text())


def _with(change: dict[str, Any]) -> dict[str, Any]:
    mapping = copy.deepcopy(DEFAULT)
    for dotted, value in change.items():
        parts = dotted.split(".")
        target = mapping
        for p in parts[:-1]:
            target = target[p]
        if value is _DELETE:
            del target[parts[-1]]
        else:
            target[parts[-1]] = value
    return mapping


_DELETE = object()


def test_default_config_reproduces_the_paper_points_and_every_channel() -> None:
    config = load_msg_config(None)
    assert config.telemetry_points is not None
    assert [(p.name, p.md_m) for p in config.telemetry_points] == [
        ("md1000", 1000.0),
        ("md1530", 1530.0),
        ("md1840", 1840.0),
        ("md2140", 2140.0),
    ]
    assert {c.name for c in config.channels} == set(CHANNELS)
    well_path = config.channel("well_path")
    assert well_path is not None and well_path.qos.transient_local and well_path.rate_hz is None
    imu = config.channel("point_imu")
    # relative names: they resolve under the node's namespace (/drill/... in the root one)
    assert imu is not None and imu.topic_for("md1000") == "drill/points/md1000/imu"
    assert imu.decimation(2e-4) == 25
    assert config.input("rpm").topic == "drill/setpoint/rpm"
    assert config.channel("clock").topic == "/clock"  # global, as ROS expects
    assert config.channel("diagnostics").topic == "/diagnostics"
    config.check_rates(2e-4)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"colour": 1}, "colour"),
        ({"channels.bit_warp": {"rate_hz": 1.0}}, "channels.bit_warp"),
        ({"channels.bit_twist.rate": 5.0}, "channels.bit_twist.rate"),
        ({"channels.bit_twist.rate_hz": 0.0}, "channels.bit_twist.rate_hz"),
        ({"channels.bit_twist.rate_hz": -3.0}, "channels.bit_twist.rate_hz"),
        ({"channels.bit_twist.rate_hz": "fast"}, "channels.bit_twist.rate_hz"),
        ({"channels.bit_twist.rate_hz": _DELETE}, "channels.bit_twist.rate_hz"),
        ({"channels.bit_twist.qos.reliability": "sometimes"}, "channels.bit_twist.qos.reliability"),
        ({"channels.bit_twist.qos.durability": "forever"}, "channels.bit_twist.qos.durability"),
        ({"channels.bit_twist.qos.depth": 0}, "channels.bit_twist.qos.depth"),
        ({"channels.bit_twist.qos.history": "keep_all"}, "channels.bit_twist.qos.history"),
        ({"channels.bit_twist.type": "std_msgs/msg/Float64"}, "channels.bit_twist.type"),
        ({"channels.bit_twist.topic": "/drill/bit twist"}, "channels.bit_twist.topic"),
        ({"channels.bit_wrench.topic": "drill/bit/twist"}, "channels.bit_wrench.topic"),
        ({"channels.well_path.rate_hz": 1.0}, "channels.well_path.rate_hz"),
        ({"telemetry_points": [{"name": "1x", "md_m": 3.0}]}, "telemetry_points[0].name"),
        ({"telemetry_points": [{"name": "a", "md_m": -3.0}]}, "telemetry_points[0].md_m"),
        ({"telemetry_points": [{"name": "a"}]}, "telemetry_points[0]"),
        ({"inputs.rpm.topic": "drill/bit/twist"}, "inputs.rpm.topic"),
        ({"inputs.torque": {}}, "inputs.torque"),
    ],
)
def test_bad_config_is_refused_with_the_key_named(change: dict[str, Any], key: str) -> None:
    with pytest.raises(CaseError) as info:
        msg_config_from_mapping(_with(change), "cfg.yaml")
    assert info.value.source == "cfg.yaml"
    assert info.value.key == key, info.value


# The names tests/test_case.py refuses in a case file (a ROS topic token is letters, digits and
# _, starting with a letter; docs/topics.md): both files go through one parser.
BAD_POINT_NAMES: list[Any] = ["1x", "_a", "", "md 1000", "md-1000", "md1000\n", "mdä", 12]


@pytest.mark.parametrize("name", BAD_POINT_NAMES)
def test_msg_config_refuses_the_bad_point_names_a_case_refuses(name: Any) -> None:
    mapping = _with(
        {"telemetry_points": [{"name": "ok", "md_m": 3.0}, {"name": name, "md_m": 4.0}]}
    )
    with pytest.raises(CaseError) as info:
        msg_config_from_mapping(mapping, "cfg.yaml")
    assert (info.value.source, info.value.key) == ("cfg.yaml", "telemetry_points[1].name")
    case_mapping = apply_overrides(load_case_mapping(None), {"telemetry.points[1].name": name})
    with pytest.raises(CaseError) as in_case:
        case_from_mapping(case_mapping, "case.yaml")
    assert in_case.value.key == "telemetry.points[1].name"
    assert info.value.message == in_case.value.message


def test_rate_above_the_solver_rate_is_refused() -> None:
    config = msg_config_from_mapping(_with({"channels.bit_twist.rate_hz": 6000.0}), "cfg.yaml")
    with pytest.raises(CaseError) as info:
        config.check_rates(2e-4)
    assert info.value.key == "channels.bit_twist.rate_hz"
    config.check_rates(1e-4)  # 10 kHz solver: fine


def test_channel_left_out_or_disabled_is_not_published() -> None:
    mapping = _with({"channels.string_shape": _DELETE, "channels.clock.enabled": False})
    config = msg_config_from_mapping(mapping)
    assert config.channel("string_shape") is None
    assert config.channel("clock") is None
    assert config.channel("bit_twist") is not None


def test_unreadable_or_non_mapping_file(tmp_path: Path) -> None:
    with pytest.raises(CaseError) as info:
        load_msg_config(tmp_path / "missing.yaml")
    assert info.value.key == "<file>"
    bad = tmp_path / "list.yaml"
    bad.write_text("- 1\n- 2\n")
    with pytest.raises(CaseError) as info:
        load_msg_config(bad)
    assert info.value.key == "<file>"


def test_pacer_integer_step_accounting() -> None:
    dt_ns = 200_000
    pacer = RealTimePacer(dt_ns, 1.0, max_lag_s=10.0)
    pacer.anchor(0, 0)
    assert pacer.due_steps(0, 0) == 0
    assert pacer.due_steps(10_000_000, 0) == 50  # 10 ms wall → 50 steps of 0.2 ms
    assert pacer.due_steps(10_100_000, 50) == 0  # 10.1 ms: still 50 whole steps
    assert pacer.due_steps(1_000_000_000, 50) == 4950
    half = RealTimePacer(dt_ns, 0.5, max_lag_s=10.0)
    half.anchor(0, 0)
    assert half.due_steps(10_000_000, 0) == 25
    fast = RealTimePacer(dt_ns, 0.0)
    assert fast.due_steps(123, 0) is None


def test_pacer_due_wall_time_inverts_the_step_accounting() -> None:
    # closed form: step k is due at anchor_wall + (k − anchor_steps) · dt / rtf
    pacer = RealTimePacer(250_000, 0.5, max_lag_s=10.0)
    pacer.anchor(1_000, 10)
    assert pacer.due_wall_ns(10) == 1_000
    assert pacer.due_wall_ns(50) == 1_000 + 40 * 500_000
    assert pacer.due_steps(pacer.due_wall_ns(50) or 0, 10) == 40
    assert RealTimePacer(250_000, 0.0).due_wall_ns(5) is None


def test_pacer_gives_up_backlog_beyond_max_lag() -> None:
    pacer = RealTimePacer(200_000, 1.0, max_lag_s=0.1)
    pacer.anchor(0, 0)
    # 1 s wall passed with nothing done: only 0.1 s worth is kept, the rest is given up.
    assert pacer.due_steps(1_000_000_000, 0) == 500
    assert pacer.lag_resets == 1
    assert pacer.due_steps(1_000_000_000, 500) == 0


def test_rate_meter_excludes_paused_time() -> None:
    meter = RateMeter(0)
    meter.add_sim(500_000_000)
    assert meter.window(1_000_000_000) == pytest.approx(0.5)
    meter.pause(1_000_000_000)
    assert math.isclose(meter.total(5_000_000_000), 0.5)
    meter.resume(5_000_000_000)
    meter.add_sim(1_000_000_000)
    assert meter.total(6_000_000_000) == pytest.approx(0.75)


def test_schedule_csv_and_yaml(tmp_path: Path) -> None:
    rows = parse_schedule_csv("# demo\ntime_s,rpm,wob_n\n12,120,\n0,60,40000\n")
    assert [(r.time_s, r.rpm, r.wob_n) for r in rows] == [(0.0, 60.0, 40000.0), (12.0, 120.0, None)]
    path = tmp_path / "s.yaml"
    path.write_text("- {time_s: 0, rpm: 60}\n- {time_s: 2.5, wob_n: 30000}\n")
    assert [(r.time_s, r.rpm, r.wob_n) for r in load_schedule(path)] == [
        (0.0, 60.0, None),
        (2.5, None, 30000.0),
    ]
    with pytest.raises(CaseError) as info:
        parse_schedule_csv("time_s,rpm\n0,nan\n", "s.csv")
    assert info.value.key == "rows[0].rpm"
    with pytest.raises(CaseError):
        parse_schedule_csv("time,rpm\n0,1\n", "s.csv")


# ------------------------------------------------------------------------------ parameters

REPO = Path(__file__).resolve().parents[1]


def test_node_help_lists_the_parameter_table(capsys: pytest.CaptureFixture[str]) -> None:
    from drill_sim_ros import node
    from drill_sim_ros.ros.parameters import PARAMETERS

    assert node.main(["--help"]) == 0
    out = capsys.readouterr().out
    part = out.split("parameters (-p NAME:=VALUE):\n", 1)[1].split("services:", 1)[0]
    blocks = [b for b in re.split(r"\n(?=  \S)", part) if b.strip()]  # one per parameter
    assert [b.strip().split(":=", 1)[0] for b in blocks] == [p.name for p in PARAMETERS]
    for p, block in zip(PARAMETERS, blocks, strict=True):
        head, *rest = block.strip().splitlines()
        assert head.startswith(f"{p.name}:={p.kind.upper()}  (default {p.default_text};")
        assert ("settable at run time" if p.settable else "read-only") in head
        assert (f"range {p.range_text}" in head) == bool(p.range_text)
        assert " ".join(line.strip() for line in rest) == p.description


class _Recorded:
    """Stand-in for a launch class: keeps its arguments."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


class _Configuration:
    """Stand-in for LaunchConfiguration: ``perform`` reads the fake context."""

    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: dict[str, str]) -> str:
        return context[self.name]


def _load_launch_file(monkeypatch: pytest.MonkeyPatch) -> Any:
    """Import launch/drill_sim.launch.py against stand-ins of ``launch`` / ``launch_ros``
    (not installed here): what it declares is then visible."""
    import importlib.util
    import sys
    import types

    fakes = {
        "launch": {"LaunchDescription": _Recorded},
        "launch.actions": {"DeclareLaunchArgument": _Recorded, "OpaqueFunction": _Recorded},
        "launch.substitutions": {"LaunchConfiguration": _Configuration},
        "launch_ros": {},
        "launch_ros.actions": {"Node": _Recorded},
    }
    for name, attrs in fakes.items():
        module = types.ModuleType(name)
        for key, value in attrs.items():
            setattr(module, key, value)
        monkeypatch.setitem(sys.modules, name, module)
    path = REPO / "launch" / "drill_sim.launch.py"
    spec = importlib.util.spec_from_file_location("drill_sim_launch_under_test", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_launch_arguments_are_the_parameter_table(monkeypatch: pytest.MonkeyPatch) -> None:
    from drill_sim_ros.ros.parameters import NODE_NAME, PARAMETERS, launch_default

    description = _load_launch_file(monkeypatch).generate_launch_description()
    (actions,) = description.args
    *declared, opaque = actions
    assert [d.args[0] for d in declared] == [p.name for p in PARAMETERS]
    for d, p in zip(declared, PARAMETERS, strict=True):
        assert d.kwargs == {"default_value": launch_default(p), "description": p.description}
    # The node gets every argument at its default, typed; rpm / wob_n left '' are not passed
    # (the node keeps the case's values).
    context = {d.args[0]: d.kwargs["default_value"] for d in declared}
    (node,) = opaque.kwargs["function"](context)
    assert node.kwargs["name"] == NODE_NAME and node.kwargs["executable"] == "drill_sim_node"
    (parameters,) = node.kwargs["parameters"]
    assert parameters == {p.name: p.default for p in PARAMETERS if p.default is not None}
    context.update({"rpm": "90", "record": "true", "real_time_factor": "0.5"})
    (node,) = opaque.kwargs["function"](context)
    (parameters,) = node.kwargs["parameters"]
    assert (parameters["rpm"], parameters["record"], parameters["real_time_factor"]) == (
        90.0,
        True,
        0.5,
    )
    context["record"] = "yes"
    with pytest.raises(ValueError, match="record"):
        opaque.kwargs["function"](context)


def test_docs_list_every_parameter_with_its_default() -> None:
    from drill_sim_ros.ros.parameters import PARAMETERS

    text = (REPO / "docs" / "node.md").read_text(encoding="utf-8")
    rows = {
        line.split("|")[1].strip().strip("`"): line
        for line in text.splitlines()
        if line.startswith("| `")
    }
    for p in PARAMETERS:
        assert p.name in rows, p.name
        row = rows[p.name]
        assert f"| {p.kind} |" in row
        assert ("| yes |" if p.settable else "| read-only |") in row
        if p.default is not None:
            assert f"`{p.default_text}`" in row


def test_tick_clock_stops_counting_wall_time_where_the_last_step_was_due() -> None:
    """A run that ends stops the achieved factor at its last step's due time (at most one
    tick before that tick's start): time spent closing afterwards does not read as falling
    behind in the final /diagnostics (the hour-long soak's last message said 0.93 of 1)."""
    from drill_sim_ros.ros.pacing import TickClock

    dt_ns, ms = 250_000, 1_000_000
    clock = TickClock(dt_ns, 1.0, 100.0, 1.0, 100, 0)
    clock.begin(0, 0, paused=False)  # anchor: step k due at k · 0.25 ms
    clock.account(3920, 1, 1, late=False)  # the steps due by 980 ms
    clock.begin(990 * ms, 3920, paused=False)  # this tick's 40 steps are due by 990 ms...
    clock.account(30, 1, 1, late=False)  # ...and the run ends 30 steps in, at step 3950
    clock.stop(3950, 995 * ms)
    # closed form: step 3950 was due at 987.5 ms: 0.9875 s of sim over 0.9875 s of wall
    status = clock.real_time_status(2_000 * ms, paused=False)  # closed a second later
    assert status.achieved_real_time_factor == pytest.approx(1.0)
    assert status.achieved_real_time_factor_total == pytest.approx(1.0)
    assert clock.bench(3950, True, 2_000 * ms)["wall_time_s"] == pytest.approx(0.9875)
    clock.resume(2_500 * ms, 3950)  # a resume after the end does not count again
    assert clock.meter.total(3_000 * ms) == pytest.approx(1.0)


def test_the_node_sends_the_well_path_again_when_the_hole_or_the_string_changes() -> None:
    """``/drill/well_path`` (transient local) is sent at start and again at the first sample
    after ``Simulation.well_path_key`` changes (a connection, a metre of new hole); its
    message ends at the hole bottom. Publishers are stand-ins: no ROS context."""
    from drill_sim_ros.core.case import load_case
    from drill_sim_ros.core.simulation import Simulation
    from drill_sim_ros.ros.publishers import TelemetryOutput

    sent: list[str] = []

    class _Publisher:
        def __init__(self, topic: str) -> None:
            self.topic_name = "/" + topic

        def publish(self, raw: bytes) -> None:
            sent.append(self.topic_name)

    class _Node:
        def create_publisher(self, _cls: Any, topic: str, _qos: Any) -> _Publisher:
            return _Publisher(topic)

    sim = Simulation(load_case())
    output = TelemetryOutput(_Node(), load_msg_config(None), sim, publish_clock=False)
    output.publish_well_path(sim)
    output.after_step(sim)  # step 0: a sample is due, the key is unchanged
    assert sent.count("/drill/well_path") == 1
    sim.connections += 1  # what a stand added does to the key
    output.after_step(sim)
    assert sent.count("/drill/well_path") == 2
    path = sim.well_path_ned_m()
    survey = sim.case.well.survey
    assert path[-1] == pytest.approx(survey.position_ned_m(sim.bit_state.hole_depth_m))


def test_case_set_overrides_case_keys_through_the_case_rules() -> None:
    """The node's ``case_set`` parameter: ``KEY=VALUE`` items separated by ``;``, read as
    ``drill-sim --set`` reads them and checked by the case's own rules (no ROS context)."""
    from drill_sim_ros.ros.node_case import build_case

    config = load_msg_config(None)
    case = build_case("", config, case_set="contact.mu_static=0.4; contact.mu_kinetic=0.3;")
    assert (case.contact.mu_static, case.contact.mu_kinetic) == (0.4, 0.3)
    assert build_case("", config).contact.mu_static == 0.3  # the field case's
    for bad, key in (
        ("contact.mu_static=5", "contact.mu_static"),
        ("contact.mu_statik=0.2", "contact.mu_statik"),
        ("mu", "case_set"),
    ):
        with pytest.raises(CaseError) as info:
            build_case("", config, case_set=bad)
        assert info.value.key == key
