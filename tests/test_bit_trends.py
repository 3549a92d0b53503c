"""The paper's qualitative findings (§5.1.2, §5.2, §6) on shortened runs of the default case.

The default case (paper Table 1 string in the docs/model.md §1 horizontal well, PDC bit) is run
for 40 s of simulated time — start-up (spin-up, zeroing, tag, WOB ramp) and a statistics window
from 10 s to 40 s — at every point of the paper's two studies: 30, 60, 90 and 120 rpm at
40 kN, 10, 20, 40 and 60 kN at 60 rpm (seven runs: 60 rpm / 40 kN is in both). The runs share
one module fixture and run in parallel.

Findings tested (paper):

* §5.1.2 / Fig. 8–9: RMS lateral acceleration rises with RPM and with WOB — every step of each
  study, at the points nearest the paper's nodes 200 / 250 / 280 (md1530, md1840, md2140) —
  and is highest near the bit against the vertical section (node 100 ≈ md1000); amplitudes
  of 30 g at 120 rpm or 60 kN near the bit;
* §5.2.1 / Fig. 10: torsional stick-slip at 30 rpm that disappears by 90–120 rpm;
* §5.2.1–5.2.2 / Fig. 10–11, §6 (2): ROP rises with RPM and with WOB.

Where our model does not reproduce a finding the assertion is an ``xfail(strict=True)``
whose reason carries the numbers measured when it was written.

The runs are chaotic (wall impacts, stick–slip), so a last-bit difference grows to O(1)
within seconds, and the compiled kernels' last bits depend on the CPU they were compiled for
(vector width, fused multiply-adds; bags/README.md): a 30 s window's statistic may then land
in another regime on another machine (md1840 at 20 kN: 0.15 g on one CPU, within the
noise of 40 kN's on another). The runs therefore compile the kernels for numba's ``generic``
x86-64 target (:data:`CODEGEN_ENV`), the same code on every machine, so that a verdict —
a pass or a strict xfail — does not depend on where the suite runs.
"""

from __future__ import annotations

import itertools
import math
import multiprocessing
import os
import statistics
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import pytest

from drill_sim_ros.core.case import apply_overrides, case_from_mapping, load_case_mapping
from drill_sim_ros.core.simulation import Simulation
from drill_sim_ros.core.statistics import G_M_S2

pytestmark = pytest.mark.slow

SETTLE_S = 10.0
PART_S = 5.0
PARTS = 6
"""The statistics window, 10–40 s, in six parts of 5 s: a value's batch-means error is the
spread of its parts' values / √6, and a claimed rise is refuted only by a fall larger than
twice the error of the difference (a change within the window's sampling noise is no
finding either way)."""
RPMS = (30.0, 60.0, 90.0, 120.0)
"""The paper's RPM study, at 40 kN."""
WOBS = (10000.0, 20000.0, 40000.0, 60000.0)
"""The paper's WOB study, at 60 rpm."""
RUNS = {f"rpm{r:g}": (r, 40000.0) for r in RPMS}
RUNS.update({f"wob{w / 1000:g}": (60.0, w) for w in WOBS if w != 40000.0})
RPM_RUNS = [f"rpm{r:g}" for r in RPMS]
WOB_RUNS = ["wob10", "wob20", "rpm60", "wob60"]  # 40 kN at 60 rpm is the RPM study's rpm60
POINTS = ("md1000", "md1530", "md1840", "md2140")
TREND_POINTS = ("md1530", "md1840", "md2140")
"""The telemetry points nearest the paper's nodes 200, 250 and 280 (docs/model.md §2)."""


CODEGEN_ENV = {"NUMBA_CPU_NAME": "generic"}
"""The workers' numba target: baseline x86-64 code (no CPU-specific features), the same
instructions, and so the same rounding, on every machine (about 1.3× slower, compiled once
into numba's cache beside the native kernels)."""


def _run(rpm: float, wob_n: float) -> dict[str, Any]:
    """One default-case run, the window in parts; plain data back (crosses a process
    boundary)."""
    mapping = apply_overrides(
        load_case_mapping(None), {"operation.rpm": rpm, "operation.wob_n": wob_n}
    )
    sim = Simulation(case_from_mapping(mapping, f"trend-{rpm:g}rpm-{wob_n:g}N"))
    sim.advance(round(SETTLE_S / sim.dt_s))
    parts = []
    for _ in range(PARTS):
        sim.reset_statistics()
        sim.advance(round(PART_S / sim.dt_s))
        parts.append(sim.statistics())
    rms_parts = {p: [math.hypot(*st.points[k].rms_lateral_g) for st in parts]
                 for k, p in enumerate(POINTS)}  # fmt: skip
    omega_min = min(st.bit_speed_min_rad_s for st in parts)
    omega_max = max(st.bit_speed_max_rad_s for st in parts)
    omega_mean = sum(st.bit_speed_mean_rad_s for st in parts) / PARTS
    return {
        "rms_lat_g": {p: math.sqrt(sum(v * v for v in r) / PARTS) for p, r in rms_parts.items()},
        "rms_lat_err_g": {p: statistics.stdev(r) / math.sqrt(PARTS) for p, r in rms_parts.items()},
        "peak_lat_g": {
            p: max(st.points[k].peak_lateral_acceleration_m_s2 for st in parts) / G_M_S2
            for k, p in enumerate(POINTS)
        },
        "ssi": (omega_max - omega_min) / (2.0 * omega_mean),
        "stuck": sum(st.stuck_fraction for st in parts) / PARTS,
        "rop_m_h": sum(st.mean_rop_m_s for st in parts) / PARTS * 3600.0,
        "contact_fraction": {
            p: sum(st.points[k].contact_fraction for st in parts) / PARTS
            for k, p in enumerate(POINTS)
        },
        "wob_n": sum(st.mean_wob_n for st in parts) / PARTS,
        "omega": (omega_min, omega_mean, omega_max),
        "nonconverged": sum(st.nonconverged_steps for st in parts),
        "steps": sum(st.steps for st in parts),
    }


@pytest.fixture(scope="module")
def runs() -> dict[str, dict[str, Any]]:
    """The seven runs, in parallel on the local cores, compiled for :data:`CODEGEN_ENV`."""
    workers = max(1, min(len(RUNS), os.cpu_count() or 1))
    saved = {key: os.environ.get(key) for key in CODEGEN_ENV}
    os.environ.update(CODEGEN_ENV)  # read by the spawned workers' numba at its import
    try:
        spawn = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=spawn) as pool:
            futures = {name: pool.submit(_run, *args) for name, args in RUNS.items()}
            results = {name: f.result() for name, f in futures.items()}
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    for name, r in results.items():  # shown with -s / on failure: the numbers to report
        print(name, r)
    return results


def _numbers(runs: dict[str, dict[str, Any]], key: str, *names: str) -> str:
    return ", ".join(f"{n}: {runs[n][key]}" for n in names)


def _falls(runs: dict[str, dict[str, Any]], names: list[str], point: str) -> list[str]:
    """The steps of a claimed rise of RMS lateral acceleration at ``point`` that fall by more
    than twice the batch-means error of the difference."""
    out = []
    for lo, hi in itertools.pairwise(names):
        a, b = runs[lo]["rms_lat_g"][point], runs[hi]["rms_lat_g"][point]
        noise = 2.0 * math.hypot(runs[lo]["rms_lat_err_g"][point], runs[hi]["rms_lat_err_g"][point])
        if b - a < -noise:
            out.append(f"{lo} {a:.4g} g > {hi} {b:.4g} g (noise ±{noise:.2g})")
    return out


def test_runs_are_sane(runs: dict[str, dict[str, Any]]) -> None:
    """Every run drilled with the WOB it was asked for (±25 %), finite statistics."""
    for name, (_rpm, wob) in RUNS.items():
        r = runs[name]
        assert r["steps"] > 0 and math.isfinite(r["ssi"])
        assert r["wob_n"] == pytest.approx(wob, rel=0.25), name
        assert r["rop_m_h"] > 0.0, name


def _not_reproduced(reason: str) -> Any:
    return pytest.mark.xfail(strict=True, reason=f"not reproduced ({reason})")


# Where the model does not show the paper's rise (docs/paper_comparison.md), with the numbers
# of the 10–40 s windows measured when it was written. Before the tool joints (docs/model.md
# §2) the build's drill pipe (md1530) fell with RPM (0.295 / 0.308 / 0.235 / 0.191 g) and at
# 60 kN, its body sticking and slipping on the wall; on its joints it rises in both studies,
# and both entries went (their strict xfails passed).
_RPM_FALLS: dict[str, str] = {}
_WOB_FALLS: dict[str, str] = {}
# With the spans bending onto the wall (docs/model.md §4) the HWDP joint (md1840) no longer
# falls beyond the noise: 0.078 / 0.123 / 0.088 / 0.073 g (±0.01–0.02) at 10 / 20 / 40 /
# 60 kN when written (it had fallen from 20 kN: 0.076 / 0.140 / 0.072 / 0.062 g).


# Near the bit the RPM study is tested from 60 rpm up: at 30 rpm the torsional stick-slip
# (SSI 1.9, the bit stuck a quarter of the time) shakes the BHA in its slip phases, which the
# paper's rise does not know about — tested on its own below, where the sign is clear
# (md2140: 0.034 g at 30 rpm against 0.024 g at 60 rpm, 2.3 standard errors apart); at md1840
# the 30 → 60 rpm step is within the window's noise (0.041 against 0.035 g, ±0.015).
def _trend_points(falls: dict[str, str]) -> list[Any]:
    """The trend points, each not reproduced one marked with its strict xfail."""
    return [pytest.param(p, marks=_not_reproduced(falls[p])) if p in falls else p
            for p in TREND_POINTS]  # fmt: skip


_RPM_STUDY = {"md1530": RPM_RUNS, "md1840": RPM_RUNS[1:], "md2140": RPM_RUNS[1:]}


@pytest.mark.parametrize("point", _trend_points(_RPM_FALLS))
def test_rms_lateral_acceleration_rises_with_rpm(
    runs: dict[str, dict[str, Any]], point: str
) -> None:
    """§5.1.2, Fig. 8: RMS lateral acceleration rises with RPM (40 kN) at the points nearest
    the paper's nodes 200, 250, 280 — no step falling by more than the window's sampling
    noise: 30 → 60 → 90 → 120 rpm in the build, 60 → 90 → 120 rpm near the bit."""
    falls = _falls(runs, _RPM_STUDY[point], point)
    assert not falls, f"{point}: " + "; ".join(falls)


@_not_reproduced(
    "the torsional stick-slip at 30 rpm shakes the BHA laterally in its slip phases: md2140 "
    "RMS 0.034 g (±0.002) at 30 rpm against 0.024 g (±0.004) at 60 rpm"
)
def test_near_bit_rms_lateral_acceleration_rises_from_30_to_60_rpm(
    runs: dict[str, dict[str, Any]],
) -> None:
    """§5.1.2, Fig. 8: near the bit (md2140) the RMS lateral acceleration is higher at 60 rpm
    than at 30 rpm (40 kN)."""
    lo, hi = runs["rpm30"]["rms_lat_g"]["md2140"], runs["rpm60"]["rms_lat_g"]["md2140"]
    assert hi > lo, f"md2140: 30 rpm {lo:.4g} g, 60 rpm {hi:.4g} g"


@pytest.mark.parametrize("point", _trend_points(_WOB_FALLS))
def test_rms_lateral_acceleration_rises_with_wob(
    runs: dict[str, dict[str, Any]], point: str
) -> None:
    """§5.1.2, Fig. 9: RMS lateral acceleration rises with WOB (10 → 20 → 40 → 60 kN at 60
    rpm) at the points nearest the paper's nodes 200, 250, 280."""
    falls = _falls(runs, WOB_RUNS, point)
    assert not falls, f"{point}: " + "; ".join(falls)


@pytest.mark.parametrize("name", list(RUNS))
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
        "(and < 5 g at 30 rpm); measured peak lateral at md2140 well below 1 g at every speed "
        "— two orders of magnitude below (docs/paper_comparison.md)"
    ),
)
def test_near_bit_lateral_shocks_reach_the_papers_level(runs: dict[str, dict[str, Any]]) -> None:
    """§5.1.2: at 120 rpm the near-bit lateral acceleration exceeds 5 g (paper: up to 30 g)."""
    assert runs["rpm120"]["peak_lat_g"]["md2140"] > 5.0, _numbers(runs, "peak_lat_g", "rpm120")


def test_the_near_bit_point_reaches_the_wall(runs: dict[str, dict[str, Any]]) -> None:
    """The collars lie on the wall along their length (their spans bend onto it,
    docs/model.md §4): at 60 rpm / 40 kN the near-bit point md2140 is in wall contact — its
    orbit reaches the clearance — for most of the window (> 50 %; with the spans as rigid pads
    7 mm proud of their chords it never touched: 0 %)."""
    assert runs["rpm60"]["contact_fraction"]["md2140"] > 0.5, _numbers(
        runs, "contact_fraction", "rpm60"
    )


def test_torsional_stick_slip_at_30_rpm_fades_by_120_rpm(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.1, Fig. 10: stick-slip at 30 rpm (SSI > 1, the bit stops); at 90 and 120 rpm the
    bit never sticks and SSI is below 1 and below the 30 rpm value."""
    slow = runs["rpm30"]
    info = _numbers(runs, "ssi", *RPM_RUNS) + "; " + _numbers(runs, "stuck", *RPM_RUNS)
    assert slow["ssi"] > 1.0, info
    assert slow["stuck"] > 0.0, info
    for fast in (runs["rpm90"], runs["rpm120"]):
        assert fast["stuck"] == 0.0, info
        assert fast["ssi"] < min(1.0, slow["ssi"]), info


@pytest.mark.xfail(
    strict=True,
    reason=(
        "partly reproduced: the paper says torsional stick-slip 'completely disappears' at "
        "90–120 rpm; at 120 rpm / 40 kN our bit never sticks but still oscillates strongly "
        "(SSI 0.84 in the 10–40 s window, with bit bounce), against SSI 1.85 at 30 rpm"
    ),
)
def test_torsional_oscillation_is_small_at_120_rpm(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.1: at 120 rpm the torsional stick-slip has disappeared (SSI < 0.5)."""
    assert runs["rpm120"]["ssi"] < 0.5, _numbers(runs, "omega", "rpm120")


def test_rop_rises_with_rpm(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.1, §6 (2): ROP rises with RPM, 30 → 60 → 90 → 120 rpm (40 kN)."""
    rop = [runs[n]["rop_m_h"] for n in RPM_RUNS]
    assert rop == sorted(rop) and len(set(rop)) == len(rop), _numbers(runs, "rop_m_h", *RPM_RUNS)


def test_rop_rises_with_wob(runs: dict[str, dict[str, Any]]) -> None:
    """§5.2.2, §6 (2): ROP rises with WOB, 10 → 20 → 40 → 60 kN (60 rpm)."""
    rop = [runs[n]["rop_m_h"] for n in WOB_RUNS]
    assert rop == sorted(rop) and len(set(rop)) == len(rop), _numbers(runs, "rop_m_h", *WOB_RUNS)
