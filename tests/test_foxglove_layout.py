"""The Foxglove layout (docs/foxglove/drill_sim_layout.json) reads what the bags and the node
carry: every plotted message path resolves to a number on a reference bag's messages, every 3-D
topic is one the node publishes, and the panel tree names exactly the configured panels."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import yaml

from drill_sim_ros.bag.reader import read_bag

ROOT = Path(__file__).resolve().parents[1]
LAYOUT = ROOT / "docs" / "foxglove" / "drill_sim_layout.json"
BAG = ROOT / "bags" / "ref_60rpm_40kn"
_STEP = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def _layout() -> dict[str, Any]:
    return json.loads(LAYOUT.read_text())


def _panel_ids(node: Any) -> list[str]:
    if isinstance(node, str):
        return [node]
    return [*_panel_ids(node["first"]), *_panel_ids(node["second"])]


def _plot_paths(layout: dict[str, Any]) -> list[str]:
    paths = []
    for key, config in layout["configById"].items():
        if key.startswith("Plot!"):
            paths += [p["value"] for p in config["paths"]]
            if config.get("xAxisVal") == "custom":
                paths.append(config["xAxisPath"]["value"])
    return paths


def _resolve(message: Any, fields: str) -> Any:
    """A Foxglove message path's field part (``a.b[0].c``) on a decoded message."""
    value = message
    for step in fields.split("."):
        match = _STEP.fullmatch(step)
        assert match, step
        value = getattr(value, match.group(1))
        for index in re.findall(r"\[(\d+)\]", match.group(2)):
            value = value[int(index)]
    return value


def test_layout_tree_names_exactly_the_configured_panels() -> None:
    layout = _layout()
    ids = _panel_ids(layout["layout"])
    assert sorted(ids) == sorted(layout["configById"])
    assert {i.split("!")[0] for i in ids} <= {"Plot", "3D"}


def test_every_plotted_path_resolves_on_a_reference_bag() -> None:
    paths = _plot_paths(_layout())
    topics = {p[: p.index(".", p.rindex("/"))] for p in paths}
    first: dict[str, Any] = {}
    for topic, _type, _t, message in read_bag(BAG, lambda t: t in topics):
        first.setdefault(topic, message)
        if len(first) == len(topics):
            break
    assert set(first) == topics  # every plotted topic is in the bag
    for path in paths:
        cut = path.index(".", path.rindex("/"))
        value = _resolve(first[path[:cut]], path[cut + 1 :])
        assert isinstance(value, float) and math.isfinite(value), path


def test_every_3d_topic_is_published_by_the_node() -> None:
    config = yaml.safe_load((ROOT / "msg_configs" / "default.yaml").read_text())
    # the root namespace's names (the config's relative names resolve under the node's)
    published = {
        c["topic"] if c["topic"].startswith("/") else "/" + c["topic"]
        for c in config["channels"].values()
        if "topic" in c
    }
    for key, panel in _layout()["configById"].items():
        if key.startswith("3D!"):
            assert set(panel["topics"]) <= published, key
