"""The kept iteration matrix (``jacobian: reuse``) against the full per-step tangent.

Reference: the same case with ``solver.jacobian: per_step`` (docs/model.md §7: the full
tangent — contact, current axial forces and torques — formed and factorised at the first
iteration of every step, as the paper does), run on the Python path. Both iterate to the same
convergence test, so the statistics users read must agree within the 5 % the time-step study
uses (``drill_sim_ros.app.convergence.TOLERANCE_PCT``).
"""

from __future__ import annotations

import math

import pytest

from drill_sim_ros.app.convergence import TOLERANCE_PCT
from drill_sim_ros.core.case import Case, case_from_mapping, load_case_mapping, override_case
from drill_sim_ros.core.case_scaling import scale_case_mapping
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.statistics import RunStatistics

SETTLE_S = 3.0
"""Start-up (120 rpm/s ramp, 0.1 m/s tag) ends ≈ 1.9 s on this case: a second of drilling."""

WINDOW_S = 6.0
"""Statistics window after settling (24 000 steps at the default dt): the wall impacts and
stick-slip make the lateral motion chaotic, so two converged solvers part ways and only
statistics over a long enough window compare."""


def _hard_case() -> Case:
    """The default case at 0.35 × its length, 120 rpm / 40 kN: stick-slip (SSI ≈ 1.2), bit
    bounces (≈ 2.6 % of the window off bottom), wall impacts up to ≈ 44 kN."""
    base = case_from_mapping(scale_case_mapping(load_case_mapping(None), 0.35), "short")
    return override_case(
        base,
        {
            "top_drive.ramp_rpm_per_s": 120.0,
            "hoist.tag_speed_m_s": 0.1,
            "operation.rpm": 120.0,
            "operation.wob_n": 40e3,
        },
        "<hard case>",
    )


def _window(case: Case, *, compiled: bool) -> RunStatistics:
    sim = Simulation(case)
    assert sim.compiled == compiled  # reuse: the node's compiled loop; per_step: Python
    sim.advance(round(SETTLE_S / sim.dt_s))
    assert sim.sample().bit.on_bottom
    sim.reset_statistics()
    sim.advance(round(WINDOW_S / sim.dt_s))
    return sim.statistics()


def _indicators(st: RunStatistics) -> dict[str, float]:
    out = {f"rms_lat_m_s2@{p.name}": math.hypot(*p.rms_acceleration_m_s2[1:]) for p in st.points}
    out.update(
        bit_speed_mean_rad_s=st.bit_speed_mean_rad_s,
        bit_speed_min_rad_s=st.bit_speed_min_rad_s,
        bit_speed_max_rad_s=st.bit_speed_max_rad_s,
        stick_slip_severity=st.stick_slip_severity,
        mean_wob_n=st.mean_wob_n,
        mean_tob_n_m=st.mean_tob_n_m,
        mean_rop_m_s=st.mean_rop_m_s,
        max_contact_force_n=st.max_contact_force_n,
    )
    return out


@pytest.mark.slow  # per_step runs on the Python path: ≈ 15 s of stepping
def test_kept_matrix_gives_the_statistics_of_the_per_step_tangent() -> None:
    """Measured when written (before the bit's real stick): every indicator within 1.4 %; the
    largest changes the resultant RMS lateral acceleration at md1840 (1.36 %), the wall
    contact peak (1.26 %) and the minimum bit speed (0.82 %); means, SSI, WOB, TOB and ROP
    within 0.03 %. With the real stick the lowest bit speed is ≈ −0.03 rad/s in both runs and
    is compared on the bit speed's range."""
    reuse_case = _hard_case()
    per_step_case = override_case(reuse_case, {"solver.jacobian": "per_step"}, "<per_step>")
    reuse = _window(reuse_case, compiled=True)
    per_step = _window(per_step_case, compiled=False)
    assert per_step.refactorizations >= per_step.steps  # the tangent was formed every step
    assert reuse.stick_slip_severity > 0.5  # a hard case: the frozen matrix is tested
    a, b = _indicators(reuse), _indicators(per_step)
    # Each indicator against its own size; the lowest bit speed against the bit speed's range:
    # with a real stick it is ≈ 0 (a few mrad/s of back-swing), where a change relative to
    # itself says nothing (the time-step study's floors exist for the same reason).
    scale = {k: abs(v) for k, v in b.items()}
    scale["bit_speed_min_rad_s"] = b["bit_speed_max_rad_s"] - b["bit_speed_min_rad_s"]
    changes = {k: 100.0 * abs(a[k] - b[k]) / scale[k] for k in b}
    failing = {k: (a[k], b[k], round(c, 2)) for k, c in changes.items() if not c < TOLERANCE_PCT}
    assert not failing, f"reuse vs per_step (reuse, per_step, change %): {failing}"
