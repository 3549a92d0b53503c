"""The paper's qualitative findings (§5.1.2, §5.2, §6) on shortened runs of the default case.

The default case (paper Table 1 string in the docs/model.md §1 horizontal well, PDC bit) is run
for 16 s of simulated time — start-up (spin-up, zeroing, tag, WOB ramp) and a statistics window
from 10 s to 16 s — at the four corners of the paper's studies: 30 and 120 rpm at 40 kN,
10 and 60 kN at 60 rpm. The four runs share one module fixture and run in parallel.

Findings tested (paper):

* §5.1.2 / Fig. 8–9: RMS lateral acceleration rises with RPM and with WOB, and is highest
  near the bit (node 280 ≈ md2140; node 250 ≈ md1840) against the vertical section
  (node 100 ≈ md1000); amplitudes of 30 g at 120 rpm or 60 kN near the bit;
* §5.2.1 / Fig. 10: torsional stick-slip at 30 rpm that disappears by 90–120 rpm;
* §5.2.1–5.2.2 / Fig. 10–11, §6 (2): ROP rises with RPM and with WOB.

Where our model does not reproduce a finding the assertion is an ``xfail(strict=True)``
whose reason carries the numbers measured when it was written.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import pytest

from drill_sim_ros.core.case import apply_overrides, case_from_mapping, load_case_mapping
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.statistics import G_M_S2

pytestmark = pytest.mark.slow

SETTLE_S = 10.0
END_S = 16.0
RUNS = {"rpm30": (30.0, 40000.0), "rpm120": (120.0, 40000.0),
        "wob10": (60.0, 10000.0), "wob60": (60.0, 60000.0)}  # fmt: skip
POINTS = ("md1000", "md1530", "md1840", "md2140")


def _run(rpm: float, wob_n: float) -> dict[str, Any]:
    """One shortened default-case run; plain data back (crosses a process boundary)."""
    mapping = apply_overrides(
        load_case_mapping(None), {"operation.rpm": rpm, "operation.wob_n": wob_n}
    )
    sim = Simulation(case_from_mapping(mapping, f"trend-{rpm:g}rpm-{wob_n:g}N"))
    sim.advance(round(SETTLE_S / sim.dt_s))
    sim.reset_statistics()
    sim.advance(round((END_S - SETTLE_S) / sim.dt_s))
    st = sim.statistics()
    return {
        "rms_lat_g": {p.name: math.hypot(*p.rms_lateral_g) for p in st.points},
        "peak_lat_g": {p.name: p.peak_lateral_acceleration_m_s2 / G_M_S2 for p in st.points},
        "ssi": st.stick_slip_severity,
        "stuck": st.stuck_fraction,
        "rop_m_h": st.mean_rop_m_s * 3600.0,
        "wob_n": st.mean_wob_n,
        "omega": (st.bit_speed_min_rad_s, st.bit_speed_mean_rad_s, st.bit_speed_max_rad_s),
        "off_bottom": st.off_bottom_fraction,
        "bounces": st.bounce_count,
        "nonconverged": st.nonconverged_steps,
        "steps": st.steps,
    }


@pytest.fixture(scope="module")
def runs() -> dict[str, dict[str, Any]]:
    """The four runs, in parallel on the local cores."""
    workers = max(1, min(len(RUNS), os.cpu_count() or 1))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {name: pool.submit(_run, *args) for name, args in RUNS.items()}
        results = {name: f.result() for name, f in futures.items()}
    for name, r in results.items():  # shown with -s / on failure: the numbers to report
        print(name, r)
    return results


def _numbers(runs: dict[str, dict[str, Any]], key: str, *names: str) -> str:
    return ", ".join(f"{n}: {runs[n][key]}" for n in names)


def test_runs_are_sane(runs: dict[str, dict[str, Any]]) -> None:
    """Every run drilled with the WOB it was asked for (±25 %), finite statistics."""
    for name, (_rpm, wob) in RUNS.items():
        r = runs[name]
        assert r["steps"] > 0 and math.isfinite(r["ssi"])
        assert r["wob_n"] == pytest.approx(wob, rel=0.25), name
        assert r["rop_m_h"] > 0.0, name


# md1530 (the build) is left out of the two trend tests: there the wall stick-slip of the build
# shakes the string at every setpoint, and the differences between the corners lie within the
# 6 s window's sampling noise — RMS 0.209 g at 30 rpm against 0.221 g at 120 rpm, 0.185 g at
# 10 kN against 0.183 g at 60 kN (measured at the conservative-coupling release; the halves of
# one window differ by more) — so the sign of the change is not a finding either way.
_TREND_POINTS = [p for p in POINTS if p != "md1530"]


# md1840 (the HWDP in the late build) is left out of the RPM trend as well since the HWDP
# joints touch the wall at their middles: at 30 rpm the deep stick-slip (SSI ≈ 2, the bit stuck
# a quarter of the window) shakes the HWDP in bursts in the slip phases, and the 6 s window's
# RMS there is a sample of a few bursts — 0.132 g and 0.051 g from two builds that differ only
# at round-off (the span kernel's summation order), against 0.113–0.114 g at 120 rpm — so the
# sign of the change is not a finding either way (issue 14 lengthens the windows).
_RPM_TREND_POINTS = [p for p in _TREND_POINTS if p != "md1840"]


@pytest.mark.parametrize("point", _RPM_TREND_POINTS)
def test_rms_lateral_acceleration_rises_with_rpm(
    runs: dict[str, dict[str, Any]], point: str
) -> None:
    """§5.1.2, Fig. 8: RMS lateral acceleration at every node higher at 120 than at 30 rpm."""
    lo, hi = runs["rpm30"]["rms_lat_g"][point], runs["rpm120"]["rms_lat_g"][point]
    assert hi > lo, f"{point}: 30 rpm {lo:.4g} g, 120 rpm {hi:.4g} g"


@pytest.mark.parametrize("point", _TREND_POINTS)
def test_rms_lateral_acceleration_rises_with_wob(
    runs: dict[str, dict[str, Any]], point: str
) -> None:
    """§5.1.2, Fig. 9: RMS lateral acceleration at every node higher at 60 than at 10 kN."""
    lo, hi = runs["wob10"]["rms_lat_g"][point], runs["wob60"]["rms_lat_g"][point]
    assert hi > lo, f"{point}: 10 kN {lo:.4g} g, 60 kN {hi:.4g} g"


_NEAR_BIT_NOT_REPRODUCED = pytest.mark.xfail(
    strict=True,
    reason=(
        "not reproduced at 10 kN (docs/paper_comparison.md, 'Why not'): with the straight "
        "stress-free pipe the BHA lies still at 60 rpm / 10 kN (SSI 0.12) and every point but "
        "the build is at the imbalance level — RMS md1000 0.0088 g, md1840 0.0080 g, md2140 "
        "0.0080 g (measured at the stiff-string commit)"
    ),
)


@pytest.mark.parametrize(
    "name", [pytest.param(n, marks=_NEAR_BIT_NOT_REPRODUCED) if n == "wob10" else n for n in RUNS]
)
def test_rms_lateral_acceleration_highest_near_the_bit(
    runs: dict[str, dict[str, Any]], name: str
) -> None:
    """§5.1.2: the nodes near the bit (md1840, md2140) vibrate more than the vertical section
    (md1000) — in every run."""
    rms = runs[name]["rms_lat_g"]
    assert max(rms["md1840"], rms["md2140"]) > rms["md1000"], f"{name}: {rms}"


@pytest.mark.xfail(
    strict=True,
    reason=(
        "not reproduced: paper Fig. 8 reports ~30 g lateral amplitude near the bit at 120 rpm "
        "(and < 5 g at 30 rpm); measured peak lateral at md2140 ≈ 0.38 g at 120 rpm and "
        "≈ 0.17 g at 30 rpm (RMS 0.13 g / 0.05 g) — two orders of magnitude below"
    ),
)
def test_near_bit_lateral_shocks_reach_the_papers_level(runs: dict[str, dict[str, Any]]) -> None:
    """§5.1.2: at 120 rpm the near-bit lateral acceleration exceeds 5 g (paper: up to 30 g)."""
    assert runs["rpm120"]["peak_lat_g"]["md2140"] > 5.0, _numbers(runs, "peak_lat_g", "rpm120")


def test_torsional_stick_slip_at_30_rpm_fades_by_120_rpm(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.1, Fig. 10: stick-slip at 30 rpm (SSI > 1, the bit stops); at 120 rpm the bit
    never sticks and SSI is below 1 and below the 30 rpm value."""
    slow, fast = runs["rpm30"], runs["rpm120"]
    info = (
        _numbers(runs, "ssi", "rpm30", "rpm120") + "; " + _numbers(runs, "stuck", "rpm30", "rpm120")
    )
    assert slow["ssi"] > 1.0, info
    assert slow["stuck"] > 0.0, info
    assert fast["stuck"] == 0.0, info
    assert fast["ssi"] < min(1.0, slow["ssi"]), info


@pytest.mark.xfail(
    strict=True,
    reason=(
        "partly reproduced: the paper says torsional stick-slip 'completely disappears' at "
        "90–120 rpm; at 120 rpm / 40 kN our bit never sticks but still oscillates strongly: "
        "SSI 0.82 in the 10–16 s window (0.77 before the conservative couplings), against "
        "SSI 1.44 at 30 rpm"
    ),
)
def test_torsional_oscillation_is_small_at_120_rpm(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.1: at 120 rpm the torsional stick-slip has disappeared (SSI < 0.5)."""
    assert runs["rpm120"]["ssi"] < 0.5, _numbers(runs, "omega", "rpm120")


def test_rop_rises_with_rpm(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.1, §6 (2): ROP higher at 120 than at 30 rpm (40 kN)."""
    assert runs["rpm120"]["rop_m_h"] > runs["rpm30"]["rop_m_h"], _numbers(
        runs, "rop_m_h", "rpm30", "rpm120"
    )


def test_rop_rises_with_wob(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.2, §6 (2): ROP higher at 60 than at 10 kN (60 rpm)."""
    assert runs["wob60"]["rop_m_h"] > runs["wob10"]["rop_m_h"], _numbers(
        runs, "rop_m_h", "wob10", "wob60"
    )
