"""Solver benchmark: pure stepping cost of a case, without any bag or telemetry output.

:func:`run_bench` builds the simulation, runs an untimed warm-up of :data:`WARMUP_STEPS` steps
(numba JIT compilation, first factorisation), then times ``duration_s`` of stepping with
``time.perf_counter`` via ``sim.advance`` in chunks of :data:`CHUNK_STEPS`. With ``repeats > 1``
the simulation is reset to its static initial state (untimed), warmed up again and re-timed, so
every repeat covers the same physics; the reported numbers are the median over repeats.

:func:`scale_string_length` builds the half-length / double-length benchmark cases (cost per
step must grow linearly with the number of elements); see :func:`scale_case_mapping` for the
rule.
"""

from __future__ import annotations

import math
import resource
import statistics as _stats
import time
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from drill_sim_ros.core.errors import CaseError
from drill_sim_ros.core.simulation import Simulation

if TYPE_CHECKING:
    from drill_sim_ros.core.case import Case

__all__ = [
    "CHUNK_STEPS",
    "WARMUP_STEPS",
    "peak_rss_mb",
    "run_bench",
    "scale_case_mapping",
    "scale_string_length",
]

WARMUP_STEPS = 200
"""Untimed steps before timing (JIT warm-up)."""

CHUNK_STEPS = 1000
"""Steps per ``sim.advance`` call while timing."""


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far (MiB; Linux ``ru_maxrss`` is in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _time_steps(sim: Simulation, n_steps: int) -> float:
    """Advance ``n_steps`` in chunks and return the wall time (s)."""
    t0 = time.perf_counter()
    left = n_steps
    while left > 0:
        k = min(CHUNK_STEPS, left)
        sim.advance(k)
        left -= k
    return time.perf_counter() - t0


def run_bench(
    case: Case,
    duration_s: float = 2.0,
    rpm: float | None = None,
    wob_n: float | None = None,
    repeats: int = 1,
    settle_s: float = 0.0,
) -> dict[str, Any]:
    """Time pure solver stepping of a case.

    With ``settle_s`` > 0 the run first advances (untimed) to that sim time — past the
    start-up, so the bit is drilling — and the repeats are consecutive windows after it;
    otherwise each repeat restarts from the static state.

    Args:
        case: the case.
        duration_s: simulated time per timed repeat (s), rounded to whole steps.
        rpm: surface speed setpoint (rev/min); ``None`` uses ``case.operation.rpm``.
        wob_n: weight-on-bit setpoint (N); ``None`` uses ``case.operation.wob_n``.
        repeats: timed repeats (≥ 1).
        settle_s: untimed sim time before the first timed window (s).

    Returns:
        ``rtf`` (median real-time factor, sim s per wall s), ``us_per_step`` (median wall µs per
        step), ``dt_s`` (s), ``dofs``, ``nodes``, ``steps`` (timed steps per repeat),
        ``sim_time_s`` (per repeat), ``wall_s`` (median wall time per repeat), ``setup_s``
        (build + static equilibrium, s), ``peak_rss_mb`` (MiB), ``case``, ``rpm``, ``wob_n``,
        ``repeats``, ``rtf_runs`` and ``us_per_step_runs`` (per repeat), ``median_rtf``.

    Raises:
        ValueError: if ``duration_s`` is not positive or ``repeats`` < 1.
        SolverDivergedError: if the solver diverges.
    """
    if not (math.isfinite(duration_s) and duration_s > 0.0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration_s}")
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    rpm_v = float(case.operation.rpm if rpm is None else rpm)
    wob_v = float(case.operation.wob_n if wob_n is None else wob_n)

    t0 = time.perf_counter()
    sim = Simulation(case)
    setup_s = time.perf_counter() - t0
    dt_ns = int(sim.dt_ns)
    n_steps = max(1, (round(duration_s * 1e9) + dt_ns // 2) // dt_ns)

    walls: list[float] = []
    iterations: list[float] = []
    settle_steps = round(settle_s * 1e9) // dt_ns
    if settle_steps > 0:
        sim.set_setpoints(rpm=rpm_v, wob_n=wob_v)
        sim.advance(settle_steps)
    for k in range(repeats):
        if settle_steps <= 0:
            if k > 0:
                sim.reset()
            sim.set_setpoints(rpm=rpm_v, wob_n=wob_v)
            sim.advance(WARMUP_STEPS)
        before = getattr(sim, "total_iterations", 0)
        walls.append(_time_steps(sim, n_steps))
        iterations.append((getattr(sim, "total_iterations", 0) - before) / n_steps)

    sim_time_s = n_steps * dt_ns * 1e-9
    rtf_runs = [sim_time_s / w if w > 0.0 else math.inf for w in walls]
    us_runs = [w / n_steps * 1e6 for w in walls]
    median_rtf = float(_stats.median(rtf_runs))
    return {
        "mean_newton_iterations": float(_stats.mean(iterations)),
        "rtf": median_rtf,
        "us_per_step": float(_stats.median(us_runs)),
        "dt_s": float(sim.dt_s),
        "dofs": int(sim.n_dofs),
        "nodes": int(sim.n_nodes),
        "steps": n_steps,
        "sim_time_s": sim_time_s,
        "wall_s": float(_stats.median(walls)),
        "setup_s": setup_s,
        "peak_rss_mb": peak_rss_mb(),
        "case": str(case.name),
        "rpm": rpm_v,
        "wob_n": wob_v,
        "repeats": repeats,
        "rtf_runs": rtf_runs,
        "us_per_step_runs": us_runs,
        "median_rtf": median_rtf,
    }


_SCALE_SOURCE = "<scale-length>"


def scale_case_mapping(mapping: Mapping[str, Any], factor: float) -> dict[str, Any]:
    """Make the string ``factor`` × as long overall, in a raw case mapping (not validated).

    Rule (the BHA — every section below the first — is kept exactly):

    * total length ``L → L' = factor · L``; the change ``Δ = L' − L`` goes entirely into the
      first section (drill pipe): ``L_dp' = L_dp + Δ`` (must stay > 0, i.e.
      ``factor > BHA / L``);
    * survey (``build_and_turn`` only): ``td_md_m`` and ``kop_md_m`` both shift by ``Δ``, so
      the build (rate, final inclination, turn) and the hold length below it are unchanged and
      only the vertical section grows or shrinks. If ``kop_md_m + Δ`` would be negative
      (a short vertical section and ``factor < 1``) KOP is scaled by ``factor`` instead, which
      shortens the hold (still valid: TD stays beyond KOP);
    * telemetry points: an ``md_m`` inside the drill pipe is scaled with the pipe
      (``md · L_dp' / L_dp``), one inside the BHA shifts by ``Δ`` (same distance to the bit);
      an ``above_bit_m`` inside the BHA is kept, one above it is scaled the same way.

    Args:
        mapping: raw case mapping (see ``load_case_mapping``); not modified.
        factor: overall length factor (> 0).

    Returns:
        The updated copy (validate it with ``case_from_mapping``).

    Raises:
        CaseError: (source ``<scale-length>``) if the factor is not positive, the mapping lacks
            the keys, the survey is not ``build_and_turn``, or the drill pipe would vanish.
    """
    from drill_sim_ros.core.case import apply_overrides

    if not (math.isfinite(factor) and factor > 0.0):
        raise CaseError(_SCALE_SOURCE, "factor", f"must be a positive number, got {factor!r}")
    try:
        sections = mapping["string"]["sections"]
        lengths = [float(sec["length_m"]) for sec in sections]
        survey = mapping["well"]["survey"]
        kind = survey.get("type")
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise CaseError(
            _SCALE_SOURCE, "string.sections", f"cannot read section lengths / survey: {exc}"
        ) from None
    if kind != "build_and_turn":
        raise CaseError(
            _SCALE_SOURCE,
            "well.survey.type",
            f"--scale-length needs a build_and_turn survey, got {kind!r}",
        )
    total = math.fsum(lengths)
    pipe = lengths[0]
    bha = total - pipe
    delta = (factor - 1.0) * total
    new_pipe = pipe + delta
    if not new_pipe > 0.0:
        raise CaseError(
            _SCALE_SOURCE,
            "string.sections[0].length_m",
            f"factor {factor:g} leaves no drill pipe: the BHA alone is {bha:g} m of "
            f"{total:g} m (factor must exceed {bha / total:.3g})",
        )
    kop = float(survey["kop_md_m"])
    td = float(survey["td_md_m"])
    new_kop = kop + delta if kop + delta >= 0.0 else kop * factor
    overrides: dict[str, Any] = {
        "string.sections[0].length_m": new_pipe,
        "well.survey.kop_md_m": new_kop,
        "well.survey.td_md_m": td + delta,
    }
    points = (mapping.get("telemetry") or {}).get("points") or []
    for i, point in enumerate(points):
        if not isinstance(point, Mapping):
            continue
        if "md_m" in point:
            md = float(point["md_m"])
            overrides[f"telemetry.points[{i}].md_m"] = (
                md * new_pipe / pipe if md <= pipe else md + delta
            )
        elif "above_bit_m" in point:
            above = float(point["above_bit_m"])
            if above > bha:
                overrides[f"telemetry.points[{i}].above_bit_m"] = (
                    bha + (above - bha) * new_pipe / pipe
                )
    return apply_overrides(mapping, overrides)


def scale_string_length(case: Case, factor: float) -> Case:
    """The case with its string ``factor`` × as long (see :func:`scale_case_mapping`).

    The case is rebuilt from its source file (``case.source``, the embedded default's path for
    the default case), so edits made to the ``Case`` object after loading are not kept.

    Args:
        case: a case loaded from a file.
        factor: overall length factor (> 0); 0.5 and 2 give the half / double benchmarks.

    Returns:
        The validated scaled case; its source reads ``<source> [length x<factor>]``.

    Raises:
        CaseError: if the source cannot be re-read or the scaled case is invalid.
    """
    from drill_sim_ros.core.case import case_from_mapping, load_case_mapping

    source = str(case.source)
    mapping = load_case_mapping(source)
    scaled = scale_case_mapping(mapping, factor)
    return case_from_mapping(
        scaled, f"{source} [length x{factor:g}]", base_dir=Path(source).resolve().parent
    )


def warm_up_kernels() -> float:
    """Load numba's cached machine code for the step kernels, compiling it if there is none.

    Builds the default case shortened to 30 % and steps it twice: the kernels' argument types
    are the full case's, so every later simulation finds them compiled, at a fraction of the
    full case's model build and static solve. A fresh install compiles for ≈ 25 s once.

    Returns:
        Wall time spent (s).
    """
    from drill_sim_ros.core.case import case_from_mapping, load_case_mapping

    t0 = time.perf_counter()
    small = case_from_mapping(scale_case_mapping(load_case_mapping(None), 0.3), "warm-up")
    sim = Simulation(small)
    sim.set_setpoints(rpm=60.0, wob_n=40000.0)
    sim.advance(2)
    return time.perf_counter() - t0
