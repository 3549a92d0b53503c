"""The rules a surface setpoint (top-drive speed, weight on bit) must meet, in one place.

Every source of setpoints — the node's topics and parameters, schedules, the command line, the
run loop — goes through :func:`check_setpoint`, so a value is refused for the same reason
wherever it comes from.
"""

from __future__ import annotations

import math

from .errors import SetpointError

__all__ = ["check_setpoint", "setpoint_refusal"]


def setpoint_refusal(value: object, limit: float) -> str | None:
    """Why a setpoint would be refused, or None when it is acceptable.

    Args:
        value: the value (rev/min or N).
        limit: the rig limit in the same unit (``top_drive.max_rpm`` / ``hoist.max_wob_n``).
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        return "not a number"
    if not math.isfinite(value):
        return "not finite"
    if value < 0.0:
        return "negative"
    if value > limit:
        return f"beyond the rig limit {limit:g}"
    return None


def check_setpoint(name: str, value: object, limit: float) -> float:
    """The setpoint as a float, if acceptable.

    Args:
        name: ``rpm`` or ``wob_n`` (for the error).
        value: the value (rev/min or N).
        limit: the rig limit in the same unit.

    Raises:
        SetpointError: NaN, ±inf, negative, not a number, or beyond the limit.
    """
    reason = setpoint_refusal(value, limit)
    if reason is not None:
        raise SetpointError(name, value, reason)
    assert isinstance(value, int | float)
    return float(value)
