"""Where a run's outputs go by default (relative to the working directory)."""

from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path

__all__ = ["DEFAULT_BAG_DIR", "default_bag_path"]

DEFAULT_BAG_DIR = "bags"
"""Parent directory of bags written without an explicit path."""


def default_bag_path(now: datetime | None = None, prefix: str = "run") -> Path:
    """Default bag directory ``bags/<prefix>_<UTC timestamp>``.

    Args:
        now: the time to stamp (defaults to the current UTC time).
        prefix: what the bag holds (``run``: ``drill-sim simulate`` and the node; ``demo``).

    Returns:
        e.g. ``bags/run_20250101T120000Z``.
    """
    stamp = (now or datetime.now(UTC)).strftime("%Y%m%dT%H%M%SZ")
    return Path(DEFAULT_BAG_DIR) / f"{prefix}_{stamp}"
