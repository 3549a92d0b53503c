"""The sweep report: ``OUT/report.md`` with PNG plots under ``OUT/plots`` (matplotlib, Agg).

Plots, from the ``ok`` points only:

* **RPM × WOB plane** (when both ``operation.rpm`` and ``operation.wob_n`` vary and at least
  half of the plane's cells are filled): heatmaps of stick-slip severity (SSI), RMS lateral
  acceleration at the near-bit telemetry point and ROP;
* **one-factor lines** for every swept factor (keys that always change together, such as
  rock ε and σ, form one factor): SSI, RMS lateral g at every telemetry point, ROP and torque
  (TOB, surface) against the factor, one line per combination of the other factors.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from drill_sim_ros.analysis.plotting import PLOT_EXTRA, plotting_available, pyplot
from drill_sim_ros.sweep.results import lookup

if TYPE_CHECKING:
    from drill_sim_ros.sweep.results import SweepOutcome
    from drill_sim_ros.sweep.spec import SweepSpec

__all__ = ["axis_label", "factors", "write_report"]

_RPM = "operation.rpm"
_WOB = "operation.wob_n"
_LABELS: dict[str, tuple[str, float]] = {
    _RPM: ("surface speed setpoint (rpm)", 1.0),
    _WOB: ("WOB setpoint (kN)", 1e-3),
    "bit.intrinsic_specific_energy_pa": ("rock intrinsic specific energy ε (MPa)", 1e-6),
    "bit.contact_strength_pa": ("rock contact strength σ (MPa)", 1e-6),
    "well.survey.build_rate_deg_per_30m": ("build rate (°/30 m)", 1.0),
}
_MAX_LINES = 8


def axis_label(key: str) -> tuple[str, float]:
    """Axis label and scale factor for a case key (N → kN, Pa → MPa)."""
    if key in _LABELS:
        return _LABELS[key]
    if key.endswith("_pa"):
        return (f"{key} (MPa)", 1e-6)
    if key.endswith("_n"):
        return (f"{key} (kN)", 1e-3)
    return (key, 1.0)


def _num(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    v = float(value)
    return v if math.isfinite(v) else None


def _values(results: Sequence[Mapping[str, Any]], key: str, base: Mapping[str, Any]) -> list[Any]:
    out = []
    for r in results:
        ovr = r.get("overrides") or {}
        out.append(ovr[key] if key in ovr else lookup(base, key))
    return out


def factors(
    results: Sequence[Mapping[str, Any]], keys: Sequence[str], base: Mapping[str, Any]
) -> list[tuple[str, ...]]:
    """Group swept keys into factors: keys whose values vary together form one factor.

    Only keys with at least two distinct numeric values over ``results`` count. Two keys are
    merged when each one's value determines the other's across all points.
    """
    columns: dict[str, list[Any]] = {}
    for key in keys:
        vals = _values(results, key, base)
        nums = [_num(v) for v in vals]
        if any(n is None for n in nums) or len(set(nums)) < 2:
            continue
        columns[key] = nums
    groups: list[list[str]] = []
    for key, col in columns.items():
        for g in groups:
            ref = columns[g[0]]
            pairs = set(zip(ref, col, strict=True))
            if len(pairs) == len(set(ref)) == len(set(col)):
                g.append(key)
                break
        else:
            groups.append([key])
    return [tuple(g) for g in groups]


def _indicator(r: Mapping[str, Any], name: str) -> float:
    v = (r.get("indicators") or {}).get(name)
    n = _num(v)
    return math.nan if n is None else n


def _point_names(results: Sequence[Mapping[str, Any]]) -> list[str]:
    names: list[tuple[float, str]] = []
    for r in results:
        for k, v in (r.get("indicators") or {}).items():
            if k.startswith("md_m@"):
                name = k.split("@", 1)[1]
                if name not in [n for _, n in names]:
                    names.append((float(v) if v is not None else math.nan, name))
    return [n for _, n in sorted(names)]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")[:60]


def _heatmaps(
    plt: Any,
    results: Sequence[Mapping[str, Any]],
    base: Mapping[str, Any],
    others: Sequence[tuple[str, ...]],
    plots: Path,
) -> list[tuple[str, str]]:
    """RPM × WOB heatmaps of SSI, near-bit RMS lateral g and ROP (largest filled slice)."""
    rpm = [_num(v) for v in _values(results, _RPM, base)]
    wob = [_num(v) for v in _values(results, _WOB, base)]
    other_keys = [g[0] for g in others]
    slices: dict[tuple[Any, ...], list[int]] = {}
    for i, r in enumerate(results):
        tag = tuple(_values([r], k, base)[0] for k in other_keys)
        slices.setdefault(tag, []).append(i)
    tag, idx = max(slices.items(), key=lambda kv: len(kv[1]))
    idx = [i for i in idx if rpm[i] is not None and wob[i] is not None]
    xs = sorted({float(rpm[i] or 0.0) for i in idx})
    ys = sorted({float(wob[i] or 0.0) for i in idx})
    if len(xs) < 2 or len(ys) < 2 or len(idx) < 0.5 * len(xs) * len(ys):
        return []
    near = results[idx[0]].get("indicators", {}).get("near_bit_point", "near bit")
    panels = [
        ("ssi", "stick-slip severity SSI (–)"),
        ("near_bit_rms_lat_g", f"RMS lateral acceleration at {near} (g)"),
        ("rop_m_h", "ROP (m/h)"),
    ]
    out = []
    for ind, title in panels:
        import numpy as np

        grid = np.full((len(ys), len(xs)), np.nan)
        for i in idx:
            grid[ys.index(float(wob[i] or 0.0)), xs.index(float(rpm[i] or 0.0))] = _indicator(
                results[i], ind
            )
        fig, ax = plt.subplots(figsize=(6.0, 4.5))
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(xs)), [f"{x:g}" for x in xs])
        ax.set_yticks(range(len(ys)), [f"{y / 1e3:g}" for y in ys])
        ax.set_xlabel(axis_label(_RPM)[0])
        ax.set_ylabel(axis_label(_WOB)[0])
        for (yi, xi), v in np.ndenumerate(grid):
            if math.isfinite(v):
                ax.text(xi, yi, f"{v:.3g}", ha="center", va="center", color="w", fontsize=8)
        fig.colorbar(im, ax=ax, label=title)
        suffix = (
            ""
            if not other_keys
            else " (" + ", ".join(f"{k}={v}" for k, v in zip(other_keys, tag, strict=True)) + ")"
        )
        ax.set_title(f"{title}{suffix}", fontsize=9)
        fig.tight_layout()
        path = plots / f"map_{ind}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        out.append((f"{title} over the RPM × WOB plane", path.name))
    return out


def _lines(
    plt: Any,
    results: Sequence[Mapping[str, Any]],
    base: Mapping[str, Any],
    factor: tuple[str, ...],
    others: Sequence[tuple[str, ...]],
    plots: Path,
) -> tuple[str, str] | None:
    """Indicators against one factor, a line per combination of the other factors."""
    key = factor[0]
    label, scale = axis_label(key)
    if len(factor) > 1:
        label += " (with " + ", ".join(axis_label(k)[0] for k in factor[1:]) + ")"
    other_keys = [g[0] for g in others]
    groups: dict[tuple[Any, ...], list[int]] = {}
    for i, r in enumerate(results):
        tag = tuple(_values([r], k, base)[0] for k in other_keys)
        groups.setdefault(tag, []).append(i)
    xvals = [_num(v) for v in _values(results, key, base)]
    lines = [
        (tag, sorted(idx, key=lambda i: xvals[i] or 0.0))
        for tag, idx in groups.items()
        if len({xvals[i] for i in idx}) >= 2
    ]
    if not lines:
        return None
    lines.sort(key=lambda kv: -len(kv[1]))
    lines = lines[:_MAX_LINES]
    names = _point_names(results)
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.0))
    ax_ssi, ax_rms, ax_rop, ax_tq = axes.ravel()
    for tag, idx in lines:
        xs = [(xvals[i] or 0.0) * scale for i in idx]
        lab = ", ".join(_legend(k, v) for k, v in zip(other_keys, tag, strict=True)) or None
        if len(lines) == 1:
            if lab:
                fig.suptitle(f"at {lab}", fontsize=9)
            lab = None
        ax_ssi.plot(xs, [_indicator(results[i], "ssi") for i in idx], "o-", label=lab)
        ax_rop.plot(xs, [_indicator(results[i], "rop_m_h") for i in idx], "o-", label=lab)
        ax_tq.plot(
            xs,
            [_indicator(results[i], "tob_kn_m") for i in idx],
            "o-",
            label=f"TOB{'; ' + lab if lab else ''}",
        )
        ax_tq.plot(
            xs,
            [_indicator(results[i], "surface_torque_kn_m") for i in idx],
            "s--",
            label=f"surface{'; ' + lab if lab else ''}",
        )
        if len(lines) == 1:
            for name in names:
                ax_rms.plot(
                    xs, [_indicator(results[i], f"rms_lat_g@{name}") for i in idx], "o-", label=name
                )
        else:
            ax_rms.plot(
                xs, [_indicator(results[i], "near_bit_rms_lat_g") for i in idx], "o-", label=lab
            )
    ax_ssi.set_ylabel("stick-slip severity SSI (–)")
    ax_rms.set_ylabel(
        "RMS lateral acceleration (g)"
        if len(lines) == 1
        else "near-bit RMS lateral acceleration (g)"
    )
    ax_rop.set_ylabel("ROP (m/h)")
    ax_tq.set_ylabel("mean torque (kN·m)")
    for ax in axes.ravel():
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.set_xlabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    fig.tight_layout()
    path = plots / f"lines_{_slug(key)}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return (f"indicators against {label}", path.name)


_SHORT = {
    _RPM: "RPM",
    _WOB: "WOB",
    "bit.intrinsic_specific_energy_pa": "ε",
    "bit.contact_strength_pa": "σ",
    "well.survey.build_rate_deg_per_30m": "build",
}


def _legend(key: str, value: Any) -> str:
    """``WOB 40 kN`` from a key's axis label and a value."""
    label = axis_label(key)[0]
    name, _, unit = label.partition(" (")
    name = _SHORT.get(key, name)
    unit = unit.rstrip(")")
    return f"{name} {_fmt(value, key)}{' ' + unit if unit else ''}"


def _fmt(value: Any, key: str | None = None) -> str:
    n = _num(value)
    if n is None:
        return "" if value is None else str(value)
    if key is not None:
        n *= axis_label(key)[1]
    return f"{n:.4g}"


def _cell(r: Mapping[str, Any], name: str, spec: str = ".3g") -> str:
    v = _indicator(r, name)
    return "–" if not math.isfinite(v) else format(v, spec)


def write_report(
    spec: SweepSpec,
    out_dir: str | Path,
    results: Sequence[Mapping[str, Any]],
    outcome: SweepOutcome | None = None,
) -> Path:
    """Write ``OUT/report.md`` and its plots; returns the report path.

    Without matplotlib (the ``drill_sim_ros[plot]`` extra) the report has its tables and a
    note instead of the plots: a sweep's results never depend on the plotting.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plots = out / "plots"
    ok = [r for r in results if r.get("status") == "ok"]
    failed = [r for r in results if r.get("status") != "ok"]
    base = spec.base_mapping
    figs: list[tuple[str, str]] = []
    can_plot = plotting_available()
    if can_plot:
        plt = pyplot("the sweep report draws its plots with it")
        plots.mkdir(parents=True, exist_ok=True)
    if can_plot and len(ok) >= 2:
        facs = factors(ok, spec.swept_keys, base)
        keys0 = [f[0] for f in facs]
        if _RPM in keys0 and _WOB in keys0:
            others = [f for f in facs if f[0] not in (_RPM, _WOB)]
            figs.extend(_heatmaps(plt, ok, base, others, plots))
        for fac in facs:
            others = [f for f in facs if f != fac]
            fig = _lines(plt, ok, base, fac, others, plots)
            if fig is not None:
                figs.append(fig)

    lines = [f"# Sweep report: {spec.name}", ""]
    if spec.description:
        lines += [spec.description, ""]
    run = spec.run
    total = len(spec.points)
    lines += [
        f"- sweep file: `{spec.source}`; base case: `{spec.base_case}`",
        f"- run: {run.duration_s:g} s simulated per point, statistics from "
        f"{'the case default' if run.settle_s is None else f'{run.settle_s:g} s'}, "
        f"telemetry {run.telemetry_rate_hz:g} Hz, bags {'on' if run.record_bags else 'off'}",
        f"- points: {total} in the sweep, {len(ok)} ok, {len(failed)} failed, "
        f"{total - len(results)} without a result",
        "- table: `results.csv`"
        + (" and `results.parquet`" if (out / "results.parquet").exists() else ""),
        "",
        "## Results",
        "",
    ]
    keys = list(spec.swept_keys)
    head = [
        "point",
        "id",
        *[axis_label(k)[0] for k in keys],
        "status",
        "SSI",
        "RMS lat g (near bit)",
        "peak lat g (near bit)",
        "ROP m/h",
        "WOB dh kN",
        "TOB kN·m",
        "surface torque kN·m",
        "bounces",
        "stuck frac.",
        "RTF",
    ]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for r in results:
        ovr = r.get("overrides") or {}
        vals = [_fmt(ovr[k] if k in ovr else lookup(base, k), k) for k in keys]
        lines.append(
            "| "
            + " | ".join(
                [
                    str(r.get("name")),
                    f"`{r.get('point_id')}`",
                    *vals,
                    str(r.get("status")),
                    _cell(r, "ssi"),
                    _cell(r, "near_bit_rms_lat_g"),
                    _cell(r, "near_bit_peak_lat_g"),
                    _cell(r, "rop_m_h"),
                    _cell(r, "wob_downhole_kn"),
                    _cell(r, "tob_kn_m"),
                    _cell(r, "surface_torque_kn_m"),
                    _cell(r, "bounce_count", ".0f"),
                    _cell(r, "stuck_fraction"),
                    _cell(r, "real_time_factor", ".2f"),
                ]
            )
            + " |"
        )
    if failed:
        lines += ["", "## Failed points", ""]
        lines += [f"- {r.get('name')} (`{r.get('point_id')}`): {r.get('reason')}" for r in failed]
    if figs:
        lines += ["", "## Plots", ""]
        for title, name in figs:
            lines += [f"### {title}", "", f"![{title}](plots/{name})", ""]
    elif not can_plot:
        lines += [
            "",
            "## Plots",
            "",
            "Not drawn: matplotlib is not installed "
            f"(`pip install 'drill_sim_ros[{PLOT_EXTRA}]'`).",
        ]
    path = out / "report.md"
    tmp = out / ".report.md.tmp"
    tmp.write_text("\n".join(lines).rstrip() + "\n", encoding="utf-8")
    tmp.replace(path)
    return path
