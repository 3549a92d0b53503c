"""The damping weighed: what each dissipation the paper does not state does to the telemetry.

The field case carries four dissipations the paper does not state — the wall impacts'
restitution, stiffness-proportional damping on the whole stiffness, the mud's lateral drag and
the wall's stick spring (its stiffness sets how fast a stuck contact rings down) — and the
paper case none. This study runs the field case with each of them varied alone, and the paper
case, at two operating points of the paper's studies (120 rpm / 40 kN: fast, whirl-prone;
60 rpm / 60 kN: heavy, stick–slip-prone), each as an ensemble of members whose gravity differs
by 1×10⁻¹⁰ (the chaotic motion grows it into distinct trajectories, as ``drill-sim convergence
--members``), and tabulates the near-bit and build points' lateral vibration, wall contact and
whirl, the shocks, the stick–slip severity and the ROP, each as the members' mean and spread.

It is a sweep (two: one per base case) run by the sweep runner, so it runs on the local cores
or a Dask cluster, and resumes. ``drill-sim damping-study`` writes the table
(``docs/damping_sensitivity.md``), naming the commit it was made at.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from drill_sim_ros.app.convergence import ENSEMBLE_PERTURBATION
from drill_sim_ros.app.provenance import source_revision
from drill_sim_ros.core.contact import tangential_stiffness_ratio
from drill_sim_ros.sweep.spec import SweepSpec, spec_from_mapping

__all__ = [
    "DURATION_S",
    "MEMBERS",
    "OPERATING_POINTS",
    "ROWS",
    "SETTLE_S",
    "DampingRow",
    "damping_specs",
    "format_damping_table",
    "write_damping_table",
]


@dataclass(frozen=True, slots=True)
class DampingRow:
    """One row of the study: a base case and what it changes.

    Attributes:
        key: short name, in the point names.
        label: the row's text in the table.
        base_case: the shipped case it starts from.
        overrides: dotted case keys it changes.
    """

    key: str
    label: str
    base_case: str
    overrides: Mapping[str, Any]


_MINDLIN = tangential_stiffness_ratio(0.3)

ROWS: tuple[DampingRow, ...] = (
    DampingRow("field", "field (e 0.5, β 1e-4 s, drag 30, k_t ×1)", "field", {}),
    DampingRow("e0.3", "restitution 0.3", "field", {"contact.restitution": 0.3}),
    DampingRow("e0.8", "restitution 0.8", "field", {"contact.restitution": 0.8}),
    DampingRow("e1.0", "restitution 1.0 (elastic)", "field", {"contact.restitution": 1.0}),
    DampingRow("beta0", "β 0", "field", {"damping.stiffness_beta_s": 0.0}),
    DampingRow("beta1e-5", "β 1e-5 s", "field", {"damping.stiffness_beta_s": 1.0e-5}),
    DampingRow("drag0", "fluid drag 0", "field", {"fluid.lateral_damping_n_s_m2": 0.0}),
    DampingRow(
        "kt_quarter",
        "wall stick ×¼",
        "field",
        {"contact.tangential_stiffness_ratio": 0.25 * _MINDLIN},
    ),
    DampingRow(
        "kt_x4", "wall stick ×4", "field", {"contact.tangential_stiffness_ratio": 4.0 * _MINDLIN}
    ),
    DampingRow("paper", "the paper case (no damping)", "paper", {}),
)
"""The rows: the field case, each dissipation varied alone, and the paper case."""

OPERATING_POINTS: tuple[tuple[float, float], ...] = ((120.0, 40000.0), (60.0, 60000.0))
"""(rpm, WOB N) of the study's two operating points."""

MEMBERS = 3
"""Ensemble members per row and operating point."""
DURATION_S = 40.0
"""Simulated time per run (s)."""
SETTLE_S = 10.0
"""The statistics window's start (s): after the start-up (tag at ≈ 6–8 s)."""

_NEAR_BIT = "md2140"
_BUILD = "md1530"
_BIT = "bit"
_SHOCKS = ("shocks_5g", "shocks_10g", "shocks_25g")


def _point_name(row: DampingRow, rpm: float, wob_n: float, member: int) -> str:
    return f"{row.key}_{rpm:g}rpm_{wob_n / 1000:g}kn_m{member}"


def damping_specs(
    duration_s: float = DURATION_S, members: int = MEMBERS, settle_s: float = SETTLE_S
) -> tuple[SweepSpec, ...]:
    """The study's sweeps, one per base case (field, paper), validated.

    Args:
        duration_s: simulated time per run (s).
        members: ensemble members per row and operating point (≥ 1).
        settle_s: the statistics window's start (s), < ``duration_s``.

    Raises:
        SweepError: for a duration, settle or member count the sweep refuses.
    """
    specs = []
    for base in dict.fromkeys(r.base_case for r in ROWS):
        points = []
        for row in (r for r in ROWS if r.base_case == base):
            for rpm, wob_n in OPERATING_POINTS:
                for member in range(max(1, members)):
                    overrides: dict[str, Any] = {
                        **row.overrides,
                        "operation.rpm": rpm,
                        "operation.wob_n": wob_n,
                    }
                    if member:
                        factor = 1.0 + member * ENSEMBLE_PERTURBATION
                        overrides["gravity_m_s2"] = {"times": factor}
                    points.append(
                        {"name": _point_name(row, rpm, wob_n, member), "overrides": overrides}
                    )
        mapping = {
            "name": f"damping_{base}",
            "description": f"The damping weighed: {base} rows (drill-sim damping-study).",
            "base_case": base,
            "run": {
                "duration_s": duration_s,
                "settle_s": settle_s,
                "telemetry_rate_hz": 200.0,
                "record_bags": False,
                "compression": False,
            },
            "points": points,
        }
        specs.append(spec_from_mapping(mapping, f"<damping study: {base}>"))
    return tuple(specs)


def _mean_sd(values: Sequence[float]) -> tuple[float, float]:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return math.nan, math.nan
    sd = statistics.stdev(finite) if len(finite) > 1 else 0.0
    return statistics.fmean(finite), sd


def _cell(values: Sequence[float], fmt: str) -> str:
    mean, sd = _mean_sd(values)
    if not math.isfinite(mean):
        return "–"
    return f"{mean:{fmt}} ± {sd:{fmt}}"


def _whirl(indicators: Sequence[Mapping[str, Any]], point: str) -> str:
    directions = [str(i.get(f"whirl@{point}", "none")) for i in indicators]
    top = max(set(directions), key=directions.count)
    freqs = [
        float(i.get(f"whirl_frequency_hz@{point}", math.nan))
        for i in indicators
        if i.get(f"whirl@{point}") == top
    ]
    mean, _ = _mean_sd(freqs)
    hz = f" {mean:.2f} Hz" if top != "none" and math.isfinite(mean) else ""
    return f"{top} {directions.count(top)}/{len(directions)}{hz}"


def _shocks(indicator: Mapping[str, Any], key: str) -> float:
    return float(sum(v for k, v in indicator.items() if k.startswith(f"{key}@")))


COLUMNS: tuple[str, ...] = (
    "row",
    "near-bit RMS g",
    "near-bit peak g",
    "near-bit contact %",
    "near-bit whirl",
    "build RMS g",
    "build peak g",
    "bit RMS g",
    "bit contact %",
    "bit whirl",
    "shocks > 5 / 10 / 25 g",
    "SSI",
    "ROP m/h",
    "unconverged %",
)
"""The table's columns (the near-bit point md2140, the build point md1530, the bit's sensor;
shocks summed over the points and the bit)."""


def _row_cells(label: str, ind: Sequence[Mapping[str, Any]]) -> list[str]:
    def get(key: str, scale: float = 1.0) -> list[float]:
        return [float(i.get(key, math.nan)) * scale for i in ind]

    shocks = " / ".join(_cell([_shocks(i, s) for i in ind], ".0f") for s in _SHOCKS)
    return [
        label,
        _cell(get(f"rms_lat_g@{_NEAR_BIT}"), ".3f"),
        _cell(get(f"peak_lat_g@{_NEAR_BIT}"), ".2f"),
        _cell(get(f"contact_fraction@{_NEAR_BIT}", 100.0), ".1f"),
        _whirl(ind, _NEAR_BIT),
        _cell(get(f"rms_lat_g@{_BUILD}"), ".3f"),
        _cell(get(f"peak_lat_g@{_BUILD}"), ".2f"),
        _cell(get(f"rms_lat_g@{_BIT}"), ".3f"),
        _cell(get(f"contact_fraction@{_BIT}", 100.0), ".1f"),
        _whirl(ind, _BIT),
        shocks,
        _cell(get("ssi"), ".3f"),
        _cell(get("rop_m_h"), ".1f"),
        _cell(get("nonconverged_fraction", 100.0), ".3f"),
    ]


def format_damping_table(
    results: Sequence[Mapping[str, Any]],
    made_by: str,
    duration_s: float = DURATION_S,
    settle_s: float = SETTLE_S,
    members: int = MEMBERS,
) -> str:
    """The study's page (Markdown): one table per operating point, a row per study row.

    Args:
        results: the sweeps' point results (``name``, ``status``, ``indicators``).
        made_by: how the runs ran (points, wall time, machine), for the page's header.
        duration_s: simulated time per run (s).
        settle_s: the statistics window's start (s).
        members: ensemble members per row and operating point.

    Returns:
        The page's text.
    """
    by_name = {r["name"]: r for r in results}
    lines = [
        "# The damping weighed",
        "",
        f"Made by `drill-sim damping-study` at commit `{source_revision()}`. {made_by}",
        "",
        "Each row is the field case with one dissipation the paper does not state varied "
        'alone, or the paper case (none of them; docs/model.md, "The two shipped cases"). '
        f"Each cell is the mean ± the standard deviation of an ensemble (members whose gravity "
        f"differs by 1e-10), each run {duration_s:g} s with statistics from {settle_s:g} s. "
        f"Near-bit: `{_NEAR_BIT}` (35 m above the bit, in the collars); build: `{_BUILD}`; bit: "
        "the bit's own sensor (its motion within its gauge clearance). Whirl: the members' "
        "most common direction (of the orbit of y + i z) with its count and mean frequency. "
        "Shocks: rises of the resultant lateral acceleration through 5 / 10 / 25 g, summed "
        "over the points and the bit. Why the field defaults are what they are: docs/model.md "
        '§3 "Damping".',
        "",
    ]
    for rpm, wob_n in OPERATING_POINTS:
        lines += [f"## {rpm:g} rpm / {wob_n / 1000:g} kN", ""]
        lines.append("| " + " | ".join(COLUMNS) + " |")
        lines.append("|" + "---|" * len(COLUMNS))
        for row in ROWS:
            names = [_point_name(row, rpm, wob_n, m) for m in range(max(1, members))]
            done = [
                by_name[n]["indicators"]
                for n in names
                if n in by_name and by_name[n].get("status") == "ok"
            ]
            failed = sum(1 for n in names if n in by_name and by_name[n].get("status") != "ok")
            label = f"{row.label} (n = {len(done)}" + (f", {failed} failed)" if failed else ")")
            if not done:
                lines.append("| " + " | ".join([label] + ["–"] * (len(COLUMNS) - 1)) + " |")
                continue
            lines.append("| " + " | ".join(_row_cells(label, done)) + " |")
        lines.append("")
    return "\n".join(lines)


def write_damping_table(
    results: Sequence[Mapping[str, Any]],
    out: Path,
    made_by: str,
    duration_s: float = DURATION_S,
    settle_s: float = SETTLE_S,
    members: int = MEMBERS,
) -> Path:
    """Write :func:`format_damping_table` to ``out`` (its directory created).

    Raises:
        OSError: the file cannot be written.
    """
    out.parent.mkdir(parents=True, exist_ok=True)
    text = format_damping_table(results, made_by, duration_s, settle_s, members)
    out.write_text(text + "\n", encoding="utf-8")
    return out
