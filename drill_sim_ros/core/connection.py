"""Connections: a stand added at the top of the string (docs/model.md §7, "Connections").

The string's top hangs from the top drive. As the bit drills, the moving reference
(:mod:`.reanchor`) carries the whole mesh down the hole, the top node with it: the top node's
MD is how far the top drive has come down the derrick since the last connection (the derrick is
modelled as the top of the vertical hole: the same straight, vertical pipe under gravity). Once
it has come down a stand length, a stand of the top section's pipe can be made up on top:

1. **pick up**: the block rises by ``connection.pickup_m`` at ``connection.pickup_speed_m_s``,
   still rotating (the WOB comes off, the bit leaves bottom);
2. **spin down**: the top drive's speed setpoint goes to 0 (its ramp), the string is left
   ``connection.spin_down_s`` to stop and unwind;
3. **slips**: the block holds, the stand is added at the top (:func:`stand_mesh`: its joints
   prepended to the material mesh, the string state carried over unchanged, the stand hanging
   straight and still with its static stretch; the hook takes its weight) and the string stays
   there for ``connection.slips_time_s``;
4. **back to bottom**: the speed setpoint is restored and the autodriller starts again as at
   the start of a run — it zeroes the WOB off bottom (now with the longer string's hook load),
   lowers at the tagging speed until the bit takes weight, then ramps to the WOB setpoint.

Every phase change is a step count known when the connection starts (the pick-up at a constant
block speed takes a whole number of steps), so a connection happens at the same steps in the
node, in a headless run and in a sweep.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from .case import Case, override_case
from .mesh import Mesh

__all__ = [
    "ConnectionPhase",
    "ConnectionPlan",
    "lengthened_case",
    "plan_connection",
    "stand_joints",
    "stand_mesh",
]


class ConnectionPhase(Enum):
    """Where a connection is (value: the name reported in telemetry and diagnostics)."""

    NONE = "none"
    PICKUP = "pickup"
    SPIN_DOWN = "spin_down"
    SLIPS = "slips"
    TO_BOTTOM = "to_bottom"


def stand_joints(case: Case) -> tuple[int, float, int]:
    """(joints in a stand, joint length m, elements per joint) of the case's stand.

    A jointed top section gives its joint length; otherwise the stand is one joint split into
    the mesh's vertical element length. Each joint is split as the mesh splits the top
    section's joints in the vertical hole (the whole number of elements nearest the vertical
    element length).
    """
    top = case.string.sections[0]
    stand = case.connection.stand_length_m
    if top.joint_length_m is not None:
        joint = float(top.joint_length_m)
        count = max(1, round(stand / joint))
    else:
        joint, count = stand, 1
    target = (
        top.element_length_m
        if top.element_length_m is not None
        else case.mesh.vertical_element_length_m
    )
    return count, joint, max(1, round(joint / target))


def stand_mesh(mesh: Mesh, case: Case) -> Mesh:
    """The mesh with a stand of the top section's pipe made up above its top node.

    The stand's nodes take reference MDs 0 … L above the old top, which moves (with every node
    below it) down by the stand length L: the existing nodes keep their order, sections, tool
    joints and contact radii, the new ones are the top section's pipe with a tool joint at
    every joint's top.

    Args:
        mesh: the current base mesh (the string at its start's reference MDs).
        case: the case (its ``connection.stand_length_m`` and top section).

    Returns:
        The longer mesh, top node at MD 0.
    """
    joints, joint_m, per_joint = stand_joints(case)
    length = joints * joint_m
    top = case.string.sections[0]
    new_md = [joint_m * (j + k / per_joint) for j in range(joints) for k in range(per_joint)]
    new_md_m = np.asarray(new_md, dtype=np.float64)
    n_new = new_md_m.size
    props = mesh.sections[0]
    joint_radius = (
        0.5 * float(top.tool_joint_diameter_m)
        if top.tool_joint_diameter_m is not None
        else props.contact_radius_m
    )
    radius = np.full(n_new, props.contact_radius_m)
    tool_joint = np.zeros(n_new, dtype=np.bool_)
    tool_joint[::per_joint] = top.tool_joint_diameter_m is not None
    radius[tool_joint] = joint_radius
    old_radius = mesh.node_contact_radius_m.copy()
    # the old top is now the joint between the stand and the string: a tool joint
    old_tool_joint = mesh.node_tool_joint.copy()
    if top.tool_joint_diameter_m is not None:
        old_tool_joint[0] = True
        old_radius[0] = max(old_radius[0], joint_radius)
    return dataclasses.replace(
        mesh,
        node_md_m=np.concatenate([new_md_m, mesh.node_md_m + length]),
        element_section=np.concatenate([np.zeros(n_new, dtype=np.int64), mesh.element_section]),
        node_contact_radius_m=np.concatenate([radius, old_radius]),
        node_tool_joint=np.concatenate([tool_joint, old_tool_joint]),
    )


def lengthened_case(case: Case) -> Case:
    """The case with a stand more in its top section.

    The telemetry points given by MD from the top and the kicks' MDs move down by the stand
    with the pipe they are on (points given above the bit stay where they are).

    Raises:
        CaseError: the longer string no longer fits the planned well (``well.survey``).
    """
    stand = case.connection.stand_length_m
    overrides: dict[str, object] = {
        "string.sections[0].length_m": case.string.sections[0].length_m + stand
    }
    mapping = case.mapping
    for i, point in enumerate(mapping.get("telemetry", {}).get("points", []) or []):
        if isinstance(point, dict) and "md_m" in point:
            overrides[f"telemetry.points[{i}].md_m"] = float(point["md_m"]) + stand
    for i, kick in enumerate(mapping.get("operation", {}).get("kicks", []) or []):
        if isinstance(kick, dict) and "md_m" in kick:
            overrides[f"operation.kicks[{i}].md_m"] = float(kick["md_m"]) + stand
    return override_case(case, overrides, "connection")


@dataclass(frozen=True, slots=True)
class ConnectionPlan:
    """The steps at which a connection started at ``start_step`` changes phase.

    Attributes:
        start_step: the step it starts after (pick-up from the next step on).
        pickup_steps: steps of block travel at the pick-up speed.
        pickup_speed_m_s: the block's speed while picking up (m/s): exactly ``pickup_m``
            over ``pickup_steps``.
        spin_down_step: step after which the rotation stops (setpoint 0).
        slips_step: step after which the stand is added.
        resume_step: step after which the rotation and the autodriller start again.
    """

    start_step: int
    pickup_steps: int
    pickup_speed_m_s: float
    spin_down_step: int
    slips_step: int
    resume_step: int

    def phase(self, step: int) -> ConnectionPhase:
        """The phase after ``step`` (TO_BOTTOM from the resume on, until the autodriller is
        drilling again: the caller knows when)."""
        if step < self.spin_down_step:
            return ConnectionPhase.PICKUP
        if step < self.slips_step:
            return ConnectionPhase.SPIN_DOWN
        if step < self.resume_step:
            return ConnectionPhase.SLIPS
        return ConnectionPhase.TO_BOTTOM

    def next_event_step(self, step: int) -> int | None:
        """The first phase change after ``step``, or None once resumed."""
        for event in (self.spin_down_step, self.slips_step, self.resume_step):
            if event > step:
                return event
        return None


def plan_connection(case: Case, start_step: int, dt_s: float) -> ConnectionPlan:
    """The timeline of a connection starting after ``start_step``.

    Args:
        case: its ``connection`` keys.
        start_step: the step after which it starts.
        dt_s: the solver step (s).
    """
    cfg = case.connection
    pickup_steps = max(1, math.ceil(cfg.pickup_m / (cfg.pickup_speed_m_s * dt_s) - 1e-9))
    spin_down = start_step + pickup_steps
    slips = spin_down + max(1, round(cfg.spin_down_s / dt_s))
    return ConnectionPlan(
        start_step=start_step,
        pickup_steps=pickup_steps,
        pickup_speed_m_s=cfg.pickup_m / (pickup_steps * dt_s),
        spin_down_step=spin_down,
        slips_step=slips,
        resume_step=slips + max(1, round(cfg.slips_time_s / dt_s)),
    )
