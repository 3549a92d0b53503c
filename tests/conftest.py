"""Shared helpers for the physics tests (tests/test_physics_*.py); the kernel cache check."""

# ruff: noqa: I001 (the package is imported before numpy, below)

from __future__ import annotations

# First: the package fixes numba's, numpy's and OpenBLAS's instruction-set baseline before
# numpy loads (drill_sim_ros/core/instruction_set.py), as every command of it does.
import drill_sim_ros  # noqa: F401

import os
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from drill_sim_ros.core.case import Case, apply_overrides, case_from_mapping, load_case_mapping
from drill_sim_ros.core.kernel_cache import refresh_kernel_cache


def xdist_worker() -> int:
    """This pytest-xdist worker's number (``gw1`` → 1); 0 in a run without workers."""
    name = os.environ.get("PYTEST_XDIST_WORKER", "")
    return int(name[2:]) if name.startswith("gw") and name[2:].isdigit() else 0


ROS_DOMAINS_PER_WORKER = 30
"""Each test worker draws its tests' ROS domains from a block of its own (100 + 30 w …), so
tests running side by side on the workers never share a DDS domain."""


def worker_ros_domain(k: int) -> int:
    """The ``k``-th ROS domain of this worker's block (k wraps within the block; ≤ 219)."""
    return 100 + ROS_DOMAINS_PER_WORKER * (xdist_worker() % 4) + k % ROS_DOMAINS_PER_WORKER


TIMING_ENV = "DRILL_SIM_TESTS_TIMING"
"""``skip``: leave out the tests marked ``timing``; ``only``: run just those. The test command
(scripts/test.sh) runs the rest on two workers, then these alone: a test that measures wall
or CPU time must not share the cores with another test."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Keep or leave out the ``timing`` tests as :data:`TIMING_ENV` says."""
    mode = os.environ.get(TIMING_ENV, "")
    if mode not in ("skip", "only"):
        return
    timed = [item.get_closest_marker("timing") is not None for item in items]
    keep = [item for item, t in zip(items, timed, strict=True) if t == (mode == "only")]
    dropped = [item for item, t in zip(items, timed, strict=True) if t != (mode == "only")]
    if dropped:
        config.hook.pytest_deselected(items=dropped)
        items[:] = keep


if "PYTEST_XDIST_WORKER" in os.environ:
    # a context a test opens without a domain fixture is on its worker's own domain too
    os.environ["ROS_DOMAIN_ID"] = str(60 + xdist_worker() % 4)

# Tests call kernels directly, not only through a Simulation (which refreshes the cache itself):
# drop compiled kernels whose sources changed before any test runs them.
refresh_kernel_cache()

ROOT = Path(__file__).resolve().parents[1]
PACKAGE_FILES = (
    "setup.py", "setup.cfg", "package.xml", "resource", "drill_sim_ros", "msg_configs", "launch",
)  # fmt: skip
"""What a build of the package reads (the packaging tests build a copy, never the checkout)."""


def _copy_package(dest: Path, extra: Sequence[str] = ()) -> Path:
    """Copy the package's build inputs (and ``extra`` ones) into ``dest``, caches left out."""
    dest.mkdir(parents=True, exist_ok=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for name in (*PACKAGE_FILES, *extra):
        path = ROOT / name
        if path.is_dir():
            shutil.copytree(path, dest / name, ignore=ignore)
        else:
            shutil.copy2(path, dest / name)
    return dest


@pytest.fixture(scope="session")
def copy_package() -> Callable[..., Path]:
    """Factory: ``copy_package(dest, extra=())`` copies the package's build inputs."""
    return _copy_package


def _stations(*rows: tuple[float, float, float]) -> dict[str, Any]:
    """An inline ``type: stations`` survey from (MD m, inclination deg, azimuth deg) rows."""
    return {
        "type": "stations",
        "stations": [
            {"md_m": md, "inclination_deg": inc, "azimuth_deg": azi} for md, inc, azi in rows
        ],
    }


def _physics_case(
    length_m: float = 500.0,
    element_length_m: float = 5.0,
    *,
    outer_diameter_m: float = 0.127,
    inner_diameter_m: float = 0.1086,
    sections: list[dict[str, Any]] | None = None,
    survey: dict[str, Any] | None = None,
    fluid_density_kg_m3: float = 0.0,
    added_mass_coefficient: float = 0.0,
    overrides: dict[str, Any] | None = None,
) -> Case:
    """A small case from the default mapping: one uniform section (or ``sections``), a
    vertical well of the string's length (or ``survey``), no telemetry, bit off bottom, and a
    bare beam (no fluid) unless fluid values are given."""
    if sections is None:
        sections = [
            {
                "name": "pipe",
                "length_m": length_m,
                "outer_diameter_m": outer_diameter_m,
                "inner_diameter_m": inner_diameter_m,
                "element_length_m": element_length_m,
            }
        ]
    total = sum(float(s["length_m"]) for s in sections)
    values: dict[str, Any] = {
        "well.survey": survey if survey is not None else _stations((0, 0, 0), (total, 0, 0)),
        "string.sections": sections,
        "fluid.density_kg_m3": fluid_density_kg_m3,
        "fluid.added_mass_coefficient": added_mass_coefficient,
        "telemetry.points": [],
        "bit": {"type": "off_bottom"},
    }
    values.update(overrides or {})
    return case_from_mapping(apply_overrides(load_case_mapping(None), values), "physics-test")


def imbalanced_string_case(**overrides: Any) -> Case:
    """300 m vertical string in mud, off bottom, e = 10 mm, at rest, spun up at 240 rpm/s:
    the unbalance-response case of the whirl tests (``overrides`` added)."""
    return _physics_case(
        300.0,
        5.0,
        fluid_density_kg_m3=1200.0,
        added_mass_coefficient=1.0,
        overrides={
            "string.eccentricity_m": 0.01,
            "top_drive.ramp_rpm_per_s": 240.0,
            "operation.rpm": 0.0,
            **overrides,
        },
    )


def _band_to_dense(ab: NDArray[np.float64]) -> NDArray[np.float64]:
    """Dense symmetric matrix from LAPACK upper band storage ``ab[kd + i - j, j] = A[i, j]``."""
    kd = ab.shape[0] - 1
    n = ab.shape[1]
    a = np.zeros((n, n))
    for k in range(kd + 1):
        idx = np.arange(n - k)
        a[idx, idx + k] = ab[kd - k, k:]
        a[idx + k, idx] = ab[kd - k, k:]
    return a


@pytest.fixture
def stations() -> Callable[..., dict[str, Any]]:
    """Factory: ``stations((md, inc, azi), ...)`` → inline survey mapping."""
    return _stations


@pytest.fixture
def physics_case() -> Callable[..., Case]:
    """Factory for small validated cases, see :func:`_physics_case`."""
    return _physics_case


@pytest.fixture
def band_to_dense() -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """Band (LAPACK upper) → dense converter."""
    return _band_to_dense
