"""Tool joints as contact diameters (docs/model.md §2, §4).

A jointed section (``tool_joint_diameter_m``, ``joint_length_m``) has a node at every tool
joint, which touches the wall with the joint's radius; the body between the joints touches
with its own. Closed form: a pipe lying in a horizontal hole on its tool joints is a
continuous beam on equally spaced supports under its uniform weight w: every interior support
carries one joint's weight, w L (by symmetry of the infinite beam; Timoshenko & Gere,
*Mechanics of Materials*, continuous beams), and the body between two joints sags
w L⁴ / (384 EI) — 6 mm for a 30 ft joint of 4 in. pipe, less than the 16 mm the joint holds it
off the wall, so the body never touches.
"""

from __future__ import annotations

import numpy as np
import pytest

from drill_sim_ros.core.case import CaseError, load_case, override_case
from drill_sim_ros.core.mesh import build_mesh
from drill_sim_ros.core.model import DOF_PER_NODE, HALF_BANDWIDTH, build_model
from drill_sim_ros.core.static_equilibrium import solve_static

U = 0
API_NC40_OD_M = 0.1334  # 5-1/4 in. NC40 tool joint of 4 in. drill pipe and HWDP (API RP 7G)
RANGE_2_JOINT_M = 9.144  # 30 ft (API Spec 5DP range 2: 27-30 ft)


def test_default_drill_pipe_and_hwdp_have_api_tool_joints_at_their_nodes() -> None:
    case = load_case()
    by_name = {s.name: s for s in case.string.sections}
    for name in ("drill_pipe", "hwdp"):
        assert by_name[name].tool_joint_diameter_m == pytest.approx(API_NC40_OD_M)
        assert by_name[name].joint_length_m == pytest.approx(RANGE_2_JOINT_M)
    assert by_name["drill_collar"].tool_joint_diameter_m is None  # collars: flush joints
    mesh = build_mesh(case)
    model = build_model(case, mesh=mesh)
    md = mesh.node_md_m
    hole_r = 0.5 * case.well.hole_diameter_m
    # every tool joint of the drill pipe is a node with the joint's radius and clearance
    joints = np.arange(0.0, by_name["drill_pipe"].length_m, RANGE_2_JOINT_M)
    for md_j in joints:
        node = int(np.argmin(np.abs(md - md_j)))
        assert md[node] == pytest.approx(md_j, abs=1e-6)
        assert mesh.node_tool_joint[node]
        assert model.contact_radius_m[node] == pytest.approx(0.5 * API_NC40_OD_M)
        assert model.clearance_m[node] == pytest.approx(hole_r - 0.5 * API_NC40_OD_M)
    # the drill pipe's other nodes touch with the body; its joints are 1 element vertical
    # (10 m target) and 2 deviated (4 m target: 4.572 m elements)
    in_dp = md < by_name["drill_pipe"].length_m - 1e-6
    body = in_dp & ~mesh.node_tool_joint
    assert body.sum() > 40
    assert np.allclose(model.contact_radius_m[body], 0.0505)
    lengths = np.round(np.diff(md[in_dp]), 3)
    assert set(lengths) == {RANGE_2_JOINT_M, RANGE_2_JOINT_M / 2}


@pytest.mark.parametrize(
    ("changes", "key", "message"),
    [
        ({"tool_joint_diameter_m": 0.13}, "joint_length_m", "is required with"),
        ({"joint_length_m": 9.0}, "tool_joint_diameter_m", "is required with"),
        ({"tool_joint_diameter_m": 0.1, "joint_length_m": 9.0}, "tool_joint_diameter_m", "> 0.101"),
        ({"tool_joint_diameter_m": 0.17, "joint_length_m": 9.0}, "tool_joint_diameter_m", "<"),
        ({"tool_joint_diameter_m": 0.13, "joint_length_m": 0.0}, "joint_length_m", ">"),
    ],
)  # fmt: skip
def test_tool_joint_keys_are_validated_naming_the_key(
    changes: dict[str, float], key: str, message: str
) -> None:
    case = load_case()
    sections = [dict(s) for s in case.mapping["string"]["sections"]]
    for k in ("tool_joint_diameter_m", "joint_length_m"):
        sections[0].pop(k)
    sections[0].update(changes)
    with pytest.raises(CaseError) as err:
        override_case(case, {"string.sections": sections}, "<test>")
    assert f"string.sections[0].{key}" in str(err.value)
    assert message in str(err.value)


def test_pipe_on_its_tool_joints_in_a_horizontal_hole_carries_one_joint_weight_each(
    physics_case, stations
) -> None:
    """Ten 30 ft joints of 4 in. pipe (no fluid) in a horizontal hole: every interior tool
    joint carries w L within 2 %, the body nodes between them carry nothing."""
    joint = RANGE_2_JOINT_M
    sections = [
        {
            "name": "pipe", "length_m": 10 * joint, "outer_diameter_m": 0.101,
            "inner_diameter_m": 0.082, "tool_joint_diameter_m": API_NC40_OD_M,
            "joint_length_m": joint, "element_length_m": joint / 2,
        }
    ]  # fmt: skip
    case = physics_case(sections=sections, survey=stations((0, 90, 0), (10 * joint, 90, 0)))
    model = build_model(case)
    stiffness = model.stiffness_band.copy()
    stiffness[HALF_BANDWIDTH, U] += case.hoist.hook_stiffness_n_m
    sol = solve_static(model, stiffness, model.steady_load, case.contact.stiffness_n_m,
                       model.mass_band)  # fmt: skip
    sec = model.mesh.sections[0]
    w = sec.buoyed_weight_per_length_n_m
    md = model.node_md_m
    tj = model.mesh.node_tool_joint
    interior = (md > 2.5 * joint) & (md < 7.5 * joint)
    assert (tj & interior).sum() == 5
    for node in np.nonzero(tj & interior)[0]:
        assert sol.contact_force_n[node] == pytest.approx(w * joint, rel=0.02), node
    assert np.all(sol.contact_force_n[~tj] == 0.0)
    # the body hangs between the joints: off the wall by about the joint's step less the sag
    sag = w * joint**4 / (384.0 * sec.ei_n_m2)
    step = 0.5 * (API_NC40_OD_M - 0.101)
    mid = np.nonzero(~tj & interior)[0]
    lateral = np.hypot(sol.q[DOF_PER_NODE * mid + 1], sol.q[DOF_PER_NODE * mid + 2])
    body_gap = model.clearance_m[mid] - lateral
    assert np.all(body_gap == pytest.approx(step - sag, rel=0.05))
