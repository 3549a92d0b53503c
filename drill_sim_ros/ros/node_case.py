"""The case the node runs: the case file, the msg_config's telemetry points, the ``dt_s``
parameter, the threads of the ``step_worker`` parameter — every override through the one
case validator (no ROS import)."""

from __future__ import annotations

from drill_sim_ros.core.case import Case, load_case, override_case, parse_overrides
from drill_sim_ros.ros.msg_config import MsgConfig

__all__ = ["CASE_SET_SEPARATOR", "build_case"]


CASE_SET_SEPARATOR = ";"
"""Between the ``KEY=VALUE`` items of the ``case_set`` parameter."""


def build_case(
    case_path: str,
    msg_config: MsgConfig,
    dt_s: float = 0.0,
    step_worker: bool = False,
    case_set: str = "",
) -> Case:
    """The case the node runs: the file (or embedded default) with the ``case_set``
    overrides, the msg_config's telemetry points and the ``dt_s`` parameter, through the one
    case validator (``override_case``).

    Args:
        case_path: case YAML; ``""`` = the embedded default case.
        msg_config: the validated msg_config.
        dt_s: time step override (s); 0 keeps the case's.
        step_worker: the ``step_worker`` parameter: ``solver.threads`` 2 if true, else 1.
        case_set: the ``case_set`` parameter: ``KEY=VALUE`` items separated by ``;``, each
            a case key as ``drill-sim --set`` takes it.

    Raises:
        CaseError: bad case, a bad override (naming its key, or ``case_set``), a telemetry
            point outside the string, a dt that is not a whole number of ns, or a rate above
            1/dt.
    """
    case = load_case(case_path or None)
    items = [item for item in case_set.split(CASE_SET_SEPARATOR) if item.strip()]
    if items:
        case = override_case(
            case, parse_overrides(items, "<parameters>", "case_set"), "<parameters> case_set"
        )
    if msg_config.telemetry_points is not None:
        points = [
            {"name": p.name, "md_m": p.md_m}
            if p.md_m is not None
            else {"name": p.name, "above_bit_m": p.above_bit_m}
            for p in msg_config.telemetry_points
        ]
        # The case may have no point list to replace: then the section is given whole.
        has_list = "points" in (case.mapping.get("telemetry") or {})
        key, value = ("telemetry.points", points) if has_list else ("telemetry", {"points": points})
        case = override_case(case, {key: value}, msg_config.source)
    if dt_s > 0.0:
        case = override_case(case, {"solver.dt_s": dt_s}, "<parameters>")
    # The node decides the threads: at RTF 1 it idles half the time already, and a worker
    # spinning through its ticks would double its CPU for a few per cent (docs/node.md).
    case = override_case(case, {"solver.threads": 2 if step_worker else 1}, "<parameters>")
    msg_config.check_rates(float(case.solver.dt_s))
    msg_config.check_points([p.name for p in case.telemetry_points])
    return case
