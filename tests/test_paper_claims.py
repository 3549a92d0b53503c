"""Tests of the claim-by-claim comparison with the paper: each verdict
follows its stated rule from the numbers, and the page lists every claim, the tally and the
reasons where we differ. Synthetic studies: the numbers below are made up to hit the rules'
edges, they are not physics.
"""

from __future__ import annotations

from typing import Any

from drill_sim_ros.app.paper_claims import (
    CLAIMS,
    NO,
    PARTLY,
    YES,
    StudyData,
    comparison_markdown,
    evaluate_claims,
)
from drill_sim_ros.app.studies import StudyPoint

POINTS = ("md1000", "md1530", "md1840", "md2140")
GEOMETRY = {"md1000": (1000.0, 0.032), "md1530": (1530.0, 0.032),
            "md1840": (1840.0, 0.032), "md2140": (2140.0, 0.022)}  # fmt: skip
LEVELS = {"rpm": (30.0, 60.0, 90.0, 120.0), "wob": (10.0, 20.0, 40.0, 60.0),
          "rock": (0.5, 1.0, 2.0), "build": (3.0, 4.0, 6.0)}  # fmt: skip


def _point(study: str, level: float, **ind: float) -> StudyPoint:
    """A point whose indicators rise with its level (rank r = 1, 2, ...) unless overridden."""
    r = LEVELS[study].index(level) + 1
    base: dict[str, Any] = {
        "rop_m_h": 10.0 * r, "ssi": 0.1 * r, "stuck_fraction": 0.0,
        "axial_stick_fraction": 0.0, "bounce_count": 0, "bit_rpm_min": 10.0,
        "bit_rpm_max": 90.0, "axial_vel_amp_m_s": 0.01 * r, "doc_amp_mm": 3.0 * r,
        "doc_max_mm": 10.0 * r, "doc_zero_fraction": 0.0, "axial_vel_min_m_s": -0.01,
        "axial_vel_std_m_s": 0.01 * r, "bit_rpm_cv": 0.1 * r, "wob_bit_cv": 0.1 * r,
    }  # fmt: skip
    for k, n in enumerate(POINTS):
        base |= {
            f"rms_lat_y_g@{n}": 0.01 * r * (k + 1), f"rms_lat_z_g@{n}": 0.01 * r * (k + 1),
            f"rms_lat_g@{n}": 0.014 * r * (k + 1), f"peak_lat_g@{n}": 0.1 * r,
            f"contact_fraction@{n}": 0.0 if n == "md1000" else 1.0,
            f"max_offset_mm@{n}": 5.0, f"max_high_side_mm@{n}": -20.0,
            f"max_contact_force_kn@{n}": float(r),
        }  # fmt: skip
    base |= ind
    stats = [{"name": n, "whirl_coverage": 0.05 * r, "whirl": {"direction": "forward",
              "frequency_hz": 1.0}} for n in POINTS]  # fmt: skip
    factors = {"rpm": 60.0, "wob": 40.0, "rock": 1.0, "build": 4.0, study: level}
    return StudyPoint(
        result={"name": f"{study}{level:g}", "status": "ok", "indicators": base,
                "summary": {"statistics": {"points": stats}}},
        factors=factors,
    )  # fmt: skip


def _data(changes: dict[tuple[str, float], dict[str, float]]) -> StudyData:
    studies = {
        s: [_point(s, x, **changes.get((s, x), {})) for x in levels] for s, levels in LEVELS.items()
    }
    return StudyData(studies, GEOMETRY)


def _verdicts(data: StudyData) -> dict[str, str]:
    judged, missing = evaluate_claims(data)
    assert not missing
    return {c.paper: v.verdict for c, v in judged}


def _find(verdicts: dict[str, str], start: str) -> str:
    (key,) = [k for k in verdicts if k.startswith(start)]
    return verdicts[key]


def test_verdicts_follow_their_rules() -> None:
    data = _data(
        {
            ("rpm", 30.0): {"stuck_fraction": 0.10, "axial_stick_fraction": 0.30},
            ("rpm", 120.0): {"peak_lat_g@md2140": 20.0, "bounce_count": 5},
            ("rpm", 90.0): {"bounce_count": 2},
            ("wob", 60.0): {"peak_lat_g@md1840": 6.0, "rop_m_h": 25.0},  # below 40 kN's 30
        }
    )
    v = _verdicts(data)
    assert _find(v, "Vertical section") == YES  # md1000 never touches
    assert _find(v, "30 rpm: lateral acceleration amplitudes below 5 g") == YES
    # 20 g is within a factor of two of 30 g; 6 g is above 5 g but not within it
    assert _find(v, "120 rpm: lateral acceleration y") == YES
    assert _find(v, "60 kN: lateral acceleration up to") == PARTLY
    # md2140 has the largest RMS (the synthetic RMS grows with the point's depth)
    assert _find(v, "At the same WOB the node closest") == YES
    assert _find(v, "30 rpm: stick-slip both") == YES
    assert _find(v, "90 / 120 rpm: frequent") == YES
    assert _find(v, "Higher RPM raises ROP") == YES
    assert _find(v, "(2) Higher WOB and RPM raise ROP") == PARTLY  # WOB falls at 60 kN
    assert _find(v, "RMS lateral acceleration y and z rise with RPM") == YES
    # the pipe stays 20 mm below the axis: never the upper wall, the arc grows
    assert _find(v, "60 rpm: the range of upward motion") == PARTLY


def test_a_near_bit_point_that_is_not_the_most_vibrating_is_a_no_with_its_reason() -> None:
    changes = {("wob", x): {"rms_lat_g@md1840": 1.0} for x in LEVELS["wob"]}
    data = _data(changes)
    assert _find(_verdicts(data), "At the same WOB the node closest") == NO
    page = comparison_markdown(data, revision="abc1234", header="# Title")
    assert page.startswith("# Title")
    rows = [line for line in page.splitlines() if line.startswith("| ") and "**" in line]
    assert len(rows) == len(CLAIMS)  # every claim judged, one row each
    n_yes = sum("**yes**" in r for r in rows)
    n_partly = sum("**partly**" in r for r in rows)
    n_no = sum("**no**" in r for r in rows)
    tally = f"of {len(CLAIMS)} findings, {n_yes} yes, {n_partly} partly, {n_no} no."
    assert f"Tally (at `abc1234`): {tally}" in page
    why = page.split("## Where we differ, and why", 1)[1]
    assert "At the same WOB the node closest to the bit vibrates most** (no)" in why
    assert "121 mm collars" in why  # its physical reason
    assert "## How each verdict is decided" in page


def test_a_sweep_without_a_study_says_which_claims_it_cannot_judge() -> None:
    studies = {"rpm": [_point("rpm", x) for x in LEVELS["rpm"]]}
    data = StudyData(studies, GEOMETRY)
    judged, missing = evaluate_claims(data)
    assert judged and missing
    assert all("kN" in c.paper or "WOB" in c.paper or "rock" in c.paper or "curvature" in
               c.paper for c in missing)  # fmt: skip
    page = comparison_markdown(data, revision="r", header="# T")
    assert "Not judged (their studies or levels are not in this sweep)" in page


def test_a_claim_read_from_a_drifting_window_says_so() -> None:
    # The 30 rpm point's window drifts beyond its noise (stationarity verdict "no"): a claim
    # is marked exactly when its rule reads that point, and the WOB-only claims are not.
    data = _data({})
    data.by["rpm"][30.0].result["indicators"]["stationarity_verdict"] = "no"
    judged, _ = evaluate_claims(data)
    marked = {c.paper for c, v in judged if "*transient windows: `rpm30`*" in v.ours}
    reads = {c.paper for c, _ in judged if "rpm30" in {p.name for p in data.trace(c.judge)[1]}}
    assert marked and marked == reads
    assert len(marked) < len(judged)  # the WOB, rock and build claims do not read it
    assert all("transient" not in v.ours for c, v in judged if c.paper not in reads)
