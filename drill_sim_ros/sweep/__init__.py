"""Parameter sweeps: many headless runs of one base case, locally or on a Dask cluster.

A sweep file (YAML, see ``docs/sweeps.md``) names a base case, the run settings and either a
``grid`` (cartesian product of dotted case keys) or an explicit list of ``points``. It is
validated completely — every point's case through the case validator — before any point runs
(:func:`load_spec`, :class:`SweepError`).

Each point runs in a worker (:func:`run_point`): headless, its bag under
``OUT/points/<point_id>/bag`` and a one-line ``result.json`` written atomically. :func:`run_sweep`
skips points whose result already exists and parses (resumable), records diverged points as
failed and goes on, and finally writes ``OUT/results.csv`` (+ ``results.parquet``) and
``OUT/report.md`` with PNG plots (:mod:`drill_sim_ros.analysis.sweep_report`).

Heavy modules (the simulator, matplotlib, dask) are imported only where they are used.
"""

from __future__ import annotations

from drill_sim_ros.sweep.spec import (
    PAPER_STUDIES_RESOURCE,
    RunSettings,
    SweepError,
    SweepPoint,
    SweepSpec,
    load_spec,
    paper_studies_path,
    point_id,
    spec_from_mapping,
)

__all__ = [
    "PAPER_STUDIES_RESOURCE",
    "RunSettings",
    "SweepError",
    "SweepPoint",
    "SweepSpec",
    "load_spec",
    "paper_studies_path",
    "point_id",
    "spec_from_mapping",
]
