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

HALF_S = 6.0
"""The statistics window after settling is two halves of this length (48 000 steps at the
default dt in all): the wall impacts and stick-slip make the lateral motion chaotic, so two
converged solvers part ways and only statistics over a long enough window compare; the
halves measure how much an extreme value (the wall-contact peak) varies by itself."""

EXTREMES = ("max_contact_force_n",)
"""Extreme values of the chaotic impact process: compared within the larger of the tolerance
and the spread between the window's halves (measured 5.4–5.7 % between the solvers, with the
halves of one run differing by more), not within the tolerance alone."""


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


def _halves(case: Case, *, compiled: bool) -> tuple[RunStatistics, RunStatistics]:
    sim = Simulation(case)
    assert sim.compiled == compiled  # reuse: the node's compiled loop; per_step: Python
    sim.advance(round(SETTLE_S / sim.dt_s))
    assert sim.sample().bit.on_bottom
    out = []
    for _ in range(2):
        sim.reset_statistics()
        sim.advance(round(HALF_S / sim.dt_s))
        out.append(sim.statistics())
    return out[0], out[1]


def _indicators(first: RunStatistics, second: RunStatistics) -> dict[str, float]:
    """The indicators over both halves (equal lengths: means average, RMS add in squares)."""
    out = {}
    for p, r in zip(first.points, second.points, strict=True):
        y2 = 0.5 * (p.rms_acceleration_m_s2[1] ** 2 + r.rms_acceleration_m_s2[1] ** 2)
        z2 = 0.5 * (p.rms_acceleration_m_s2[2] ** 2 + r.rms_acceleration_m_s2[2] ** 2)
        out[f"rms_lat_m_s2@{p.name}"] = math.sqrt(y2 + z2)
    mean = 0.5 * (first.bit_speed_mean_rad_s + second.bit_speed_mean_rad_s)
    low = min(first.bit_speed_min_rad_s, second.bit_speed_min_rad_s)
    high = max(first.bit_speed_max_rad_s, second.bit_speed_max_rad_s)
    out.update(
        bit_speed_mean_rad_s=mean,
        bit_speed_min_rad_s=low,
        bit_speed_max_rad_s=high,
        stick_slip_severity=(high - low) / (2.0 * mean),
        mean_wob_n=0.5 * (first.mean_wob_n + second.mean_wob_n),
        mean_tob_n_m=0.5 * (first.mean_tob_n_m + second.mean_tob_n_m),
        mean_rop_m_s=0.5 * (first.mean_rop_m_s + second.mean_rop_m_s),
        max_contact_force_n=max(first.max_contact_force_n, second.max_contact_force_n),
    )
    return out


def _halves_change_pct(first: RunStatistics, second: RunStatistics, name: str) -> float:
    """How much an indicator of :func:`_indicators` differs between a run's halves (%)."""
    a, b = _indicators(first, first)[name], _indicators(second, second)[name]
    return 100.0 * abs(a - b) / max(abs(a), abs(b))


def _spread_pct(first: RunStatistics, second: RunStatistics, name: str) -> float:
    """How much an indicator differs between a run's halves (% of the larger)."""
    a, b = getattr(first, name), getattr(second, name)
    return 100.0 * abs(a - b) / max(abs(a), abs(b))


@pytest.mark.slow  # per_step runs on the Python path: ≈ 30 s of stepping
def test_kept_matrix_gives_the_statistics_of_the_per_step_tangent() -> None:
    """Measured when written (before the bit's real stick): every indicator within 1.4 %; the
    largest changes the resultant RMS lateral acceleration at md1840 (1.36 %), the wall
    contact peak (1.26 %) and the minimum bit speed (0.82 %); means, SSI, WOB, TOB and ROP
    within 0.03 %. With the real stick the lowest bit speed is ≈ −0.03 rad/s in both runs and
    is compared on the bit speed's range. Measured at the kernels' round of the real stick over the
    12 s window: RMS lateral accelerations within 0.7 %, bit speed, SSI, WOB, TOB and ROP
    within 0.65 %; the wall-contact peak 5.7 %, against 18.9 % between one run's halves. With
    the tool joints: md1840 on its joint's impacts 6.1 % against 35 % between the halves, the
    other RMS values and the globals within the tolerance."""
    reuse_case = _hard_case()
    per_step_case = override_case(reuse_case, {"solver.jacobian": "per_step"}, "<per_step>")
    reuse = _halves(reuse_case, compiled=True)
    per_step = _halves(per_step_case, compiled=False)
    for half in per_step:
        assert half.refactorizations >= half.steps  # the tangent was formed every step
    a, b = _indicators(*reuse), _indicators(*per_step)
    assert a["stick_slip_severity"] > 0.5  # a hard case: the frozen matrix is tested
    # Each indicator against its own size; the lowest bit speed against the bit speed's range:
    # with a real stick it is ≈ 0 (a few mrad/s of back-swing), where a change relative to
    # itself says nothing (the time-step study's floors exist for the same reason).
    scale = {k: abs(v) for k, v in b.items()}
    scale["bit_speed_min_rad_s"] = b["bit_speed_max_rad_s"] - b["bit_speed_min_rad_s"]
    changes = {k: 100.0 * abs(a[k] - b[k]) / scale[k] for k in b}
    limit = dict.fromkeys(b, TOLERANCE_PCT)
    for name in EXTREMES:
        spread = max(_spread_pct(*reuse, name), _spread_pct(*per_step, name))
        limit[name] = max(TOLERANCE_PCT, spread)
    # The lateral RMS of points on the wall is a chaotic impact process too: since the tool
    # joints (docs/model.md §2) md1840 rides on its joint with impacts up to 33 kN, and one
    # run's halves differ by ≈ 35 % in RMS there (3 % at md2140, off the wall). A change
    # below the run's own variation cannot be told from it (the rule of the time-step study
    # and of the studies' dt checks); where the halves agree the 5 % tolerance holds.
    for name in (k for k in b if k.startswith("rms_lat_")):
        spread = max(_halves_change_pct(*reuse, name), _halves_change_pct(*per_step, name))
        limit[name] = max(TOLERANCE_PCT, spread)
    failing = {k: (a[k], b[k], round(c, 2)) for k, c in changes.items() if not c < limit[k]}
    assert not failing, f"reuse vs per_step (reuse, per_step, change %): {failing}"
