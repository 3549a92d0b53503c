"""Cases with a longer or shorter string (benchmarks of the cost per DOF, quick warm-ups).

The BHA and the build are kept; only the drill pipe and the vertical section change.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .case import Case, apply_overrides, case_from_mapping, load_case_mapping
from .errors import CaseError

__all__ = ["scale_case_mapping", "scale_string_length"]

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
    source = str(case.source)
    mapping = load_case_mapping(source)
    scaled = scale_case_mapping(mapping, factor)
    return case_from_mapping(
        scaled, f"{source} [length x{factor:g}]", base_dir=Path(source).resolve().parent
    )
