"""matplotlib for the reports and figures: an optional dependency (``drill_sim_ros[plot]``).

The simulator and the node need no plotting, so matplotlib is not a hard dependency. Commands
that draw (``drill-sim report``, ``drill-sim studies``) check for it before doing any work and
stop with one error line naming the extra; the sweep report leaves its plots out instead.
"""

from __future__ import annotations

from typing import Any

from drill_sim_ros.core.errors import MissingDependencyError

__all__ = ["PLOT_EXTRA", "plotting_available", "pyplot", "require_plotting"]

PLOT_EXTRA = "plot"
"""The ``drill_sim_ros`` extra that installs matplotlib."""


def plotting_available() -> bool:
    """Whether matplotlib can be imported."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def require_plotting(purpose: str) -> None:
    """Refuse early when matplotlib is missing.

    Args:
        purpose: what needs it, for the message (``drill-sim report draws its figures``).

    Raises:
        MissingDependencyError: matplotlib is not installed.
    """
    if not plotting_available():
        raise MissingDependencyError("matplotlib", PLOT_EXTRA, purpose)


def pyplot(purpose: str) -> Any:
    """``matplotlib.pyplot`` on the non-interactive Agg backend (files only, no display).

    Args:
        purpose: what needs it, for the message when it is missing.

    Raises:
        MissingDependencyError: matplotlib is not installed.
    """
    require_plotting(purpose)
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt
