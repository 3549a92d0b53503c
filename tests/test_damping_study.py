"""``drill-sim damping-study``: its sweeps and its table (the runs themselves are the study's)."""

from __future__ import annotations

from typing import Any

from drill_sim_ros.app.damping_study import (
    OPERATING_POINTS,
    ROWS,
    damping_specs,
    format_damping_table,
)


def test_the_study_varies_one_dissipation_at_a_time_in_ensembles() -> None:
    """Two sweeps (field rows, the paper row); every row at both operating points with three
    members whose gravity differs by 1e-10; each varied key is the row's own."""
    field, paper = damping_specs(duration_s=40.0, members=3)
    assert field.base_case == "field" and paper.base_case == "paper"
    n_field = sum(r.base_case == "field" for r in ROWS)
    assert len(field.points) == n_field * len(OPERATING_POINTS) * 3
    assert len(paper.points) == len(OPERATING_POINTS) * 3
    gravities = {p.case_mapping["gravity_m_s2"] for p in paper.points}
    assert len(gravities) == 3 and max(gravities) / min(gravities) - 1.0 < 3e-10
    for point in field.points:
        row = next(r for r in ROWS if point.name.startswith(r.key + "_"))
        varied = set(point.overrides) - {"operation.rpm", "operation.wob_n", "gravity_m_s2"}
        assert varied == set(row.overrides)
    ratios = [
        p.case_mapping["contact"]["tangential_stiffness_ratio"]
        for p in field.points
        if "contact.tangential_stiffness_ratio" in p.overrides
    ]
    assert min(ratios) * 16.0 == max(ratios)  # ×¼ and ×4 of the same ratio


def test_the_table_gives_each_row_its_ensemble_mean_and_spread() -> None:
    results: list[dict[str, Any]] = []
    for row in ROWS:
        for rpm, wob_n in OPERATING_POINTS:
            for m in range(3):
                indicators = {
                    "rms_lat_g@md2140": 0.1 * (m + 1),
                    "whirl@md2140": "backward" if m else "forward",
                    "whirl_frequency_hz@md2140": 4.0,
                    "shocks_5g@md2140": 2,
                    "shocks_5g@bit": 1,
                    "ssi": 0.5,
                }
                name = f"{row.key}_{rpm:g}rpm_{wob_n / 1000:g}kn_m{m}"
                results.append({"name": name, "status": "ok", "indicators": indicators})
    results[-1]["status"] = "failed"
    text = format_damping_table(results, "test.", members=3)
    assert "## 120 rpm / 40 kN" in text and "## 60 rpm / 60 kN" in text
    field_row = next(line for line in text.splitlines() if line.startswith("| field"))
    assert "0.200 ± 0.100" in field_row  # mean and standard deviation of 0.1, 0.2, 0.3
    assert "backward 2/3 4.00 Hz" in field_row
    assert "3 ± 0" in field_row  # shocks summed over the points and the bit
    paper_row = [line for line in text.splitlines() if line.startswith("| the paper case")][-1]
    assert "(n = 2, 1 failed)" in paper_row  # the last member at 60 rpm / 60 kN failed
