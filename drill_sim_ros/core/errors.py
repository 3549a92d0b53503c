"""Every typed error of drill_sim_ros, in one module.

All errors derive from :class:`DrillSimError`, so a caller (the CLI, the ROS node) can catch
the whole family in one place and print the message, which always carries its context: the
file and key for a bad case, the setpoint name and value, the simulated time of a divergence.

The errors keep their constructor arguments as attributes and pickle back to themselves
(sweeps run cases in worker processes and send failures back to the parent).
"""

from __future__ import annotations

import functools
from typing import Any

__all__ = [
    "BagError",
    "CaseError",
    "DrillSimError",
    "MissingDependencyError",
    "NodeParameterError",
    "RigOperationError",
    "SetpointError",
    "SolverDivergedError",
    "SurveyError",
    "SweepError",
    "WorkerDiedError",
]


class DrillSimError(Exception):
    """Base class of every error raised on purpose by drill_sim_ros."""


class _KeyedError(DrillSimError):
    """An input file is invalid at a key: ``source: key: message``.

    Args:
        source: where the input came from: a file path, or a label such as ``<overrides>``.
        key: dotted path of the offending key, or ``<file>`` when the file itself cannot be
            read or is not a YAML mapping.
        message: what is wrong, in words a user can act on.

    Attributes:
        source: as given.
        key: as given.
        message: as given.
    """

    def __init__(self, source: str, key: str, message: str) -> None:
        self.source = source
        self.key = key
        self.message = message
        super().__init__(f"{source}: {key}: {message}")

    def __reduce__(self) -> tuple[Any, ...]:
        # Exception pickles via self.args (the formatted string), which does not match
        # this constructor; rebuild from the parts instead.
        return (type(self), (self.source, self.key, self.message))


class CaseError(_KeyedError):
    """A case file (or a mapping built from one) is invalid.

    Same arguments as :class:`_KeyedError`; ``key`` is e.g. ``string.sections[2].length_m``.
    """


class SweepError(_KeyedError):
    """A sweep file is invalid (not a :class:`CaseError`: a bad override is re-raised as one
    of these naming the sweep key).

    Same arguments as :class:`_KeyedError`; ``key`` is e.g. ``run.duration_s``,
    ``grid.operation.rpm`` or ``points[3].overrides.bit.radius_m``.
    """


class SurveyError(CaseError):
    """A well survey (CSV file, inline stations or generator parameters) is invalid.

    Same arguments as :class:`CaseError`; ``key`` names the station and field
    (``well.survey.stations[3].md_m``) or the CSV row (``row 5: md_m``, the file's
    1-based line number).
    """


class SetpointError(DrillSimError):
    """An operator setpoint (RPM, WOB) was refused.

    Args:
        name: setpoint name with its unit (``rpm``, ``wob_n``).
        value: the refused value, as received.
        message: why it was refused (``must be finite``, ``exceeds top_drive.max_rpm 250``).

    Attributes:
        name: as given.
        value: as given.
        message: as given.
    """

    def __init__(self, name: str, value: object, message: str = "invalid setpoint") -> None:
        self.name = name
        self.value = value
        self.message = message
        super().__init__(f"setpoint {name} = {value!r} refused: {message}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.name, self.value, self.message))


class RigOperationError(DrillSimError):
    """A rig operation (a connection, drilling to a depth) cannot be done now.

    Args:
        operation: what was asked (``connection``, ``drill``).
        reason: why not, in the rig's terms (``the top drive has come down 12.3 m of the
            27.4 m stand``).

    Attributes:
        operation: as given.
        reason: as given.
    """

    def __init__(self, operation: str, reason: str) -> None:
        self.operation = operation
        self.reason = reason
        super().__init__(f"{operation} refused: {reason}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.operation, self.reason))


class SolverDivergedError(DrillSimError):
    """The time integrator could not produce a finite, converged step.

    Args:
        time_s: simulated time at the start of the failed step (s).
        what: what went wrong (``non-finite displacement at node 212``).

    Attributes:
        time_s: as given.
        what: as given.
    """

    def __init__(self, *, time_s: float, what: str) -> None:
        self.time_s = time_s
        self.what = what
        super().__init__(f"solver diverged at t = {time_s:.4f} s: {what}")

    def __reduce__(self) -> tuple[Any, ...]:
        # Keyword-only arguments: pickle a partial that supplies them.
        return (functools.partial(type(self), time_s=self.time_s, what=self.what), ())


class BagError(DrillSimError):
    """A bag could not be written or read (exists already, bad path, bad content)."""


class NodeParameterError(DrillSimError):
    """A node parameter was refused at start (out of range, wrong type, bad combination)."""


class MissingDependencyError(DrillSimError):
    """An optional dependency a command needs is not installed.

    Args:
        package: the missing import (``matplotlib``).
        extra: the ``drill_sim_ros`` extra that installs it (``plot``).
        purpose: what needs it (``drill-sim report draws its figures with it``).

    Attributes:
        package: as given.
        extra: as given.
        purpose: as given.
    """

    def __init__(self, package: str, extra: str, purpose: str) -> None:
        self.package = package
        self.extra = extra
        self.purpose = purpose
        super().__init__(
            f"{package} is not installed ({purpose}): pip install 'drill_sim_ros[{extra}]'"
        )

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.package, self.extra, self.purpose))


class WorkerDiedError(DrillSimError):
    """A local sweep worker process died (killed, out of memory); finished points are kept."""
