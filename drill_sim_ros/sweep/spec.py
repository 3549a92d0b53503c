"""Sweep files: loading, validation and expansion into points.

A sweep file is a YAML mapping::

    name: rpm_wob_map                 # optional (default: the file's stem)
    description: ...                  # optional
    base_case: default                # "default" (field), a shipped case (paper) or a case file,
                                      # relative to the sweep file
    scale_length: 1.0                 # optional: string length factor (core.case_scaling)
    base_overrides:                   # optional: dotted case key -> value, applied to every point
      operation.statistics_start_s: 5.0
    run:
      duration_s: 20.0                # simulated time per point (s)
      settle_s: 10.0                  # statistics window start (s); null: the case default
      telemetry_rate_hz: 200.0        # bag telemetry rate (Hz)
      record_bags: true               # write OUT/points/<id>/bag
      compression: false              # zstd bag chunks
    grid:                             # EITHER a grid: cartesian product, first key slowest
      operation.rpm: [30, 60, 90]
      operation.wob_n: [20000, 40000]
    points:                           # OR explicit points
      - name: soft_rock               # optional
        overrides: {bit.intrinsic_specific_energy_pa: 30.0e+6}
      - name: dt_half                 # {times: F}: F × the base case's value there
        overrides: {solver.dt_s: {times: 0.5}}

Everything is checked by :func:`load_spec` before any point runs: unknown keys, an empty grid
or value list, duplicate points, bad run settings, and every point's case through
:func:`~drill_sim_ros.core.case.case_from_mapping`. Problems raise :class:`SweepError` naming
the sweep file, the key (``grid.operation.rpm``, ``points[2].overrides.bit.radius_m``) and,
for a case problem, the point.

A point's id (:func:`point_id`) is a stable hash of its overrides only (canonical JSON, numbers
as floats), so reruns of an edited sweep map unchanged points to the same directory.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from drill_sim_ros.core.errors import CaseError, SweepError
from drill_sim_ros.sweep.results import lookup

__all__ = [
    "PAPER_STUDIES_RESOURCE",
    "RunSettings",
    "SweepError",
    "SweepPoint",
    "SweepSpec",
    "canonical_json",
    "load_spec",
    "paper_studies_path",
    "point_id",
    "spec_from_mapping",
]

PAPER_STUDIES_RESOURCE = "sweeps/paper_studies.yaml"
"""The paper-studies sweep, package data of ``drill_sim_ros`` (``drill_sim_ros/sweeps/``)."""

_TOP_KEYS = (
    "name",
    "description",
    "base_case",
    "scale_length",
    "base_overrides",
    "run",
    "grid",
    "points",
)
_RUN_KEYS = ("duration_s", "settle_s", "telemetry_rate_hz", "record_bags", "compression")
_POINT_KEYS = ("name", "overrides")
_ID_LENGTH = 12


@dataclass(frozen=True, slots=True)
class RunSettings:
    """How every point of a sweep is run.

    Attributes:
        duration_s: simulated time per point (s).
        settle_s: start of the statistics window (s); ``None`` uses the case default
            (``min(operation.statistics_start_s, duration / 2)``).
        telemetry_rate_hz: bag telemetry rate (Hz).
        record_bags: whether each point writes its bag.
        compression: zstd-compress bag chunks.
    """

    duration_s: float = 20.0
    settle_s: float | None = None
    telemetry_rate_hz: float = 200.0
    record_bags: bool = True
    compression: bool = False


@dataclass(frozen=True, slots=True)
class SweepPoint:
    """One operating point of a sweep.

    Attributes:
        index: position in the sweep (0-based).
        point_id: stable hash of ``overrides`` (directory name under ``OUT/points``).
        name: readable name (given, or built from the grid values).
        overrides: dotted case key → value, in the order given.
        case_mapping: the full raw case mapping of the point (base + base overrides + point
            overrides), already validated.
    """

    index: int
    point_id: str
    name: str
    overrides: dict[str, Any]
    case_mapping: dict[str, Any] = field(repr=False)


@dataclass(frozen=True, slots=True)
class SweepSpec:
    """A validated sweep.

    Attributes:
        name: sweep name.
        description: free text.
        source: the sweep file path (or label).
        base_case: ``"default"``, a shipped case's name or the resolved case file path.
        base_dir: directory that a relative CSV survey in the base case is relative to.
        base_mapping: the raw base case mapping after ``scale_length`` and ``base_overrides``.
        run: run settings.
        swept_keys: the keys that vary (grid keys, or the union of point override keys), in
            order of first appearance.
        points: the points, in run order.
        kind: ``"grid"`` or ``"points"``.
    """

    name: str
    description: str
    source: str
    base_case: str
    base_dir: str | None
    base_mapping: dict[str, Any] = field(repr=False)
    run: RunSettings
    swept_keys: tuple[str, ...]
    points: tuple[SweepPoint, ...]
    kind: str

    def fingerprint(self) -> str:
        """Hash of what a point's result depends on besides its overrides (base case, run
        settings). A stored result with another fingerprint is stale and is rerun."""
        payload = {
            "base": self.base_mapping,
            "run": {
                "duration_s": self.run.duration_s,
                "settle_s": self.run.settle_s,
                "telemetry_rate_hz": self.run.telemetry_rate_hz,
                "record_bags": self.run.record_bags,
                "compression": self.run.compression,
            },
        }
        return hashlib.sha256(canonical_json(payload).encode()).hexdigest()[:16]

    def with_run(self, **changes: Any) -> SweepSpec:
        """A copy with run settings changed (``duration_s=…``, ``record_bags=…``), revalidated.

        Raises:
            SweepError: if the new settings are invalid.
        """
        run = replace(self.run, **changes)
        _check_run(run, self.source)
        return replace(self, run=run)


# ------------------------------------------------------------------------------------ ids


def _normalise(value: Any) -> Any:
    """Numbers as floats (so 60 and 60.0 hash alike), mappings with sorted string keys."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, Mapping):
        return {str(k): _normalise(v) for k, v in sorted(value.items(), key=lambda kv: str(kv[0]))}
    if isinstance(value, (list, tuple)):
        return [_normalise(v) for v in value]
    return str(value)


def canonical_json(value: Any) -> str:
    """Canonical JSON text of a value (sorted keys, numbers as floats, no spaces)."""
    return json.dumps(_normalise(value), sort_keys=True, separators=(",", ":"), allow_nan=True)


def point_id(overrides: Mapping[str, Any]) -> str:
    """Stable id of a point: the first 12 hex digits of the SHA-256 of its canonical overrides.

    Args:
        overrides: dotted case key → value.

    Returns:
        12 lowercase hex digits; independent of key order and of ``60`` vs ``60.0``.
    """
    return hashlib.sha256(canonical_json(dict(overrides)).encode()).hexdigest()[:_ID_LENGTH]


# ------------------------------------------------------------------------------- loading


def paper_studies_path() -> Path:
    """Path of the shipped paper-studies sweep (``drill_sim_ros/sweeps/paper_studies.yaml``)."""
    return Path(str(resources.files("drill_sim_ros").joinpath(PAPER_STUDIES_RESOURCE)))


def load_spec(
    path: str | Path,
    base_case: str | None = None,
    base_overrides: Mapping[str, Any] | None = None,
) -> SweepSpec:
    """Read and validate a sweep file.

    Args:
        path: the sweep YAML file.
        base_case: replaces the file's ``base_case`` (a shipped case's name, ``default`` or a
            case file, relative to the current directory); None keeps the file's.
        base_overrides: dotted case key → value applied to every point after the file's own
            ``base_overrides`` (``drill-sim studies --set``); None adds none.

    Returns:
        The validated :class:`SweepSpec`.

    Raises:
        SweepError: the file is missing / not YAML / invalid, naming the key.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SweepError(source, "<file>", "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(source, "<file>", f"cannot read: {exc}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise SweepError(source, "<file>", f"not valid YAML: {exc}") from None
    if not isinstance(data, dict):
        raise SweepError(source, "<file>", f"must be a YAML mapping, got {type(data).__name__}")
    base_dir = Path(path).resolve().parent
    if base_case is not None:
        data["base_case"] = base_case
        base_dir = Path.cwd()
    if base_overrides:
        data["base_overrides"] = {**(data.get("base_overrides") or {}), **base_overrides}
    return spec_from_mapping(data, source, base_dir=base_dir, default_name=Path(path).stem)


def _number(
    value: Any, source: str, key: str, *, gt: float | None = None, ge: float | None = None
) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SweepError(source, key, f"must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise SweepError(source, key, f"must be finite, got {value!r}")
    if gt is not None and not v > gt:
        raise SweepError(source, key, f"must be > {gt:g}, got {value!r}")
    if ge is not None and not v >= ge:
        raise SweepError(source, key, f"must be >= {ge:g}, got {value!r}")
    return v


def _check_unknown(data: Mapping[str, Any], known: Sequence[str], source: str, prefix: str) -> None:
    for key in data:
        if key not in known:
            where = f"{prefix}{key}" if prefix else str(key)
            raise SweepError(source, where, f"unknown key (known: {', '.join(known)})")


def _check_run(run: RunSettings, source: str) -> None:
    _number(run.duration_s, source, "run.duration_s", gt=0.0)
    _number(run.telemetry_rate_hz, source, "run.telemetry_rate_hz", gt=0.0)
    if run.settle_s is not None:
        _number(run.settle_s, source, "run.settle_s", ge=0.0)
        if run.settle_s >= run.duration_s:
            raise SweepError(
                source,
                "run.settle_s",
                f"must be < run.duration_s {run.duration_s:g} (the statistics window would be "
                f"empty), got {run.settle_s:g}",
            )


def _run_settings(value: Any, source: str) -> RunSettings:
    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise SweepError(source, "run", f"must be a mapping, got {type(value).__name__}")
    _check_unknown(value, _RUN_KEYS, source, "run.")
    defaults = RunSettings()
    for flag in ("record_bags", "compression"):
        if flag in value and not isinstance(value[flag], bool):
            raise SweepError(source, f"run.{flag}", f"must be true or false, got {value[flag]!r}")
    settle = value.get("settle_s", defaults.settle_s)
    run = RunSettings(
        duration_s=_number(
            value.get("duration_s", defaults.duration_s), source, "run.duration_s", gt=0.0
        ),
        settle_s=None if settle is None else _number(settle, source, "run.settle_s", ge=0.0),
        telemetry_rate_hz=_number(
            value.get("telemetry_rate_hz", defaults.telemetry_rate_hz),
            source,
            "run.telemetry_rate_hz",
            gt=0.0,
        ),
        record_bags=bool(value.get("record_bags", defaults.record_bags)),
        compression=bool(value.get("compression", defaults.compression)),
    )
    _check_run(run, source)
    return run


def _overrides_mapping(value: Any, source: str, key: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise SweepError(
            source, key, f"must be a mapping of dotted case keys, got {type(value).__name__}"
        )
    for k in value:
        if not isinstance(k, str) or not k:
            raise SweepError(source, key, f"case keys must be non-empty strings, got {k!r}")
    return dict(value)


def _resolve_relative(
    mapping: Mapping[str, Any], overrides: Mapping[str, Any], source: str, prefix: str
) -> dict[str, Any]:
    """Overrides with every ``{times: F}`` value replaced by F × the base case's number there
    (``solver.dt_s: {times: 0.5}``: half the base case's step, whichever case it is)."""
    out = dict(overrides)
    for key, value in overrides.items():
        if not (isinstance(value, Mapping) and set(value) == {"times"}):
            continue
        factor = value["times"]
        base = lookup(mapping, key)
        if isinstance(factor, bool) or not isinstance(factor, int | float) or not factor > 0:
            raise SweepError(
                source, f"{prefix}{key}.times", f"must be a number > 0, got {factor!r}"
            )
        if isinstance(base, bool) or not isinstance(base, int | float):
            msg = f"{{times: F}} needs a number in the base case there, found {base!r}"
            raise SweepError(source, f"{prefix}{key}", msg)
        out[key] = float(factor) * float(base)
    return out


def _apply(
    mapping: Mapping[str, Any], overrides: Mapping[str, Any], source: str, prefix: str, what: str
) -> dict[str, Any]:
    """apply_overrides (``{times: F}`` values resolved against ``mapping``), with a CaseError
    re-raised as SweepError naming the sweep key."""
    from drill_sim_ros.core.case import apply_overrides

    resolved = _resolve_relative(mapping, overrides, source, prefix)
    try:
        return apply_overrides(mapping, resolved)
    except CaseError as exc:
        raise SweepError(source, f"{prefix}{exc.key}", f"{what}: {exc.message}") from None


def _grid_name(values: Mapping[str, Any]) -> str:
    parts = []
    for key, value in values.items():
        short = key.rsplit(".", 1)[-1]
        text = f"{value:g}" if isinstance(value, float) else str(value)
        parts.append(f"{short}={text}")
    return ",".join(parts)


def _expand_grid(value: Any, source: str) -> list[tuple[str, dict[str, Any]]]:
    if not isinstance(value, dict):
        raise SweepError(
            source,
            "grid",
            f"must be a mapping of case key -> list of values, got {type(value).__name__}",
        )
    if not value:
        raise SweepError(source, "grid", "is empty: give at least one case key with values")
    keys: list[str] = []
    lists: list[list[Any]] = []
    for key, values in value.items():
        if not isinstance(key, str) or not key:
            raise SweepError(source, "grid", f"case keys must be non-empty strings, got {key!r}")
        if not isinstance(values, list):
            values = [values]
        if not values:
            raise SweepError(source, f"grid.{key}", "has no values (an empty list)")
        seen: set[str] = set()
        for v in values:
            c = canonical_json(v)
            if c in seen:
                raise SweepError(source, f"grid.{key}", f"value {v!r} is listed twice")
            seen.add(c)
        keys.append(key)
        lists.append(list(values))
    out = []
    for combo in itertools.product(*lists):
        overrides = dict(zip(keys, combo, strict=True))
        out.append((_grid_name(overrides), overrides))
    return out


def _explicit_points(value: Any, source: str) -> list[tuple[str | None, dict[str, Any]]]:
    if not isinstance(value, list):
        raise SweepError(source, "points", f"must be a list, got {type(value).__name__}")
    if not value:
        raise SweepError(source, "points", "is empty: give at least one point")
    out: list[tuple[str | None, dict[str, Any]]] = []
    for i, item in enumerate(value):
        key = f"points[{i}]"
        if not isinstance(item, dict):
            raise SweepError(
                source,
                key,
                f"must be a mapping with 'overrides' (and optional "
                f"'name'), got {type(item).__name__}",
            )
        _check_unknown(item, _POINT_KEYS, source, f"{key}.")
        name = item.get("name")
        if name is not None and (not isinstance(name, str) or not name.strip()):
            raise SweepError(source, f"{key}.name", f"must be a non-empty string, got {name!r}")
        overrides = _overrides_mapping(item.get("overrides", {}), source, f"{key}.overrides")
        out.append((name, overrides))
    return out


def spec_from_mapping(
    data: Mapping[str, Any],
    source: str = "<sweep>",
    *,
    base_dir: Path | None = None,
    default_name: str = "sweep",
) -> SweepSpec:
    """Validate a sweep mapping (see the module docstring for the format).

    Args:
        data: the parsed sweep file.
        source: file or label used in messages.
        base_dir: directory that a relative ``base_case`` path is relative to (default: cwd).
        default_name: the sweep name when ``name`` is absent.

    Returns:
        The validated :class:`SweepSpec` with every point's case mapping checked.

    Raises:
        SweepError: naming the first problem's key.
    """
    from drill_sim_ros.core.case import SHIPPED_CASES, case_from_mapping, load_case_mapping
    from drill_sim_ros.core.case_scaling import scale_case_mapping

    _check_unknown(data, _TOP_KEYS, source, "")
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name.strip():
        raise SweepError(source, "name", f"must be a non-empty string, got {name!r}")
    description = data.get("description", "") or ""
    if not isinstance(description, str):
        raise SweepError(source, "description", "must be a string")

    # --- base case
    base = data.get("base_case", "default")
    if not isinstance(base, str) or not base.strip():
        raise SweepError(
            source,
            "base_case",
            f"must be 'default', a shipped case ({', '.join(SHIPPED_CASES)}) or a case file "
            f"path, got {base!r}",
        )
    root = base_dir if base_dir is not None else Path.cwd()
    try:
        if base == "default" or base in SHIPPED_CASES:
            mapping = load_case_mapping(None if base == "default" else base)
            case_dir: Path | None = None
            base_case = base
        else:
            path = Path(base)
            if not path.is_absolute():
                path = root / path
            mapping = load_case_mapping(path)
            case_dir = path.resolve().parent
            base_case = str(path)
    except CaseError as exc:
        raise SweepError(
            source, "base_case", exc.message if exc.key == "<file>" else str(exc)
        ) from None
    if "scale_length" in data:
        factor = _number(data["scale_length"], source, "scale_length", gt=0.0)
        try:
            mapping = scale_case_mapping(mapping, factor)
        except CaseError as exc:
            raise SweepError(source, "scale_length", f"{exc.key}: {exc.message}") from None
    if data.get("base_overrides") is not None:
        base_ovr = _overrides_mapping(data["base_overrides"], source, "base_overrides")
        mapping = _apply(mapping, base_ovr, source, "base_overrides.", "base overrides")

    run = _run_settings(data.get("run"), source)

    # --- points
    has_grid = "grid" in data
    has_points = "points" in data
    if has_grid and has_points:
        raise SweepError(source, "grid", "give either 'grid' or 'points', not both")
    if not (has_grid or has_points):
        raise SweepError(source, "<file>", "needs a 'grid' or a 'points' list")
    raw: list[tuple[str | None, dict[str, Any]]]
    if has_grid:
        raw = list(_expand_grid(data["grid"], source))
        kind = "grid"
    else:
        raw = _explicit_points(data["points"], source)
        kind = "points"

    swept: list[str] = []
    points: list[SweepPoint] = []
    by_id: dict[str, str] = {}
    by_case: dict[str, str] = {}
    by_name: dict[str, int] = {}
    for i, (given_name, overrides) in enumerate(raw):
        for key in overrides:
            if key not in swept:
                swept.append(key)
        pid = point_id(overrides)
        pname = (
            given_name
            if given_name is not None
            else (_grid_name(overrides) if overrides else f"point{i}")
        )
        prefix = "grid." if kind == "grid" else f"points[{i}].overrides."
        what = f"point {pname!r}"
        case_mapping = _apply(mapping, overrides, source, prefix, what)
        label = f"{source} [point {pname}]"
        try:
            case_from_mapping(case_mapping, label, base_dir=case_dir)
        except CaseError as exc:
            where_case = "grid" if kind == "grid" else f"points[{i}]"
            key = f"{prefix}{exc.key}" if exc.key in overrides else f"{where_case} ({exc.key})"
            raise SweepError(source, key, f"{what}: {exc.key}: {exc.message}") from None
        where = "grid" if kind == "grid" else f"points[{i}]"
        if pid in by_id:
            raise SweepError(
                source, where, f"point {pname!r} repeats the overrides of point {by_id[pid]!r}"
            )
        case_key = canonical_json(case_mapping)
        if case_key in by_case:
            raise SweepError(
                source, where, f"point {pname!r} gives the same case as point {by_case[case_key]!r}"
            )
        if pname in by_name:
            raise SweepError(source, f"{where}.name", f"name {pname!r} is used twice")
        by_id[pid] = pname
        by_case[case_key] = pname
        by_name[pname] = i
        points.append(SweepPoint(i, pid, pname, copy.deepcopy(overrides), case_mapping))

    return SweepSpec(
        name=name,
        description=description.strip(),
        source=source,
        base_case=base_case,
        base_dir=None if case_dir is None else str(case_dir),
        base_mapping=mapping,
        run=run,
        swept_keys=tuple(swept),
        points=tuple(points),
        kind=kind,
    )
