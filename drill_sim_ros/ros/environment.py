"""The ROS environment of this package's own processes (demo, benchmarks): loopback only."""

from __future__ import annotations

import os

__all__ = ["isolate_ros_environment"]


def isolate_ros_environment() -> tuple[str, str]:
    """Default ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a domain id of this process's
    own (100–199 from the pid) unless the environment already sets them.

    Returns:
        (discovery range, domain id) in effect.
    """
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(100 + os.getpid() % 100))
    return os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"], os.environ["ROS_DOMAIN_ID"]
