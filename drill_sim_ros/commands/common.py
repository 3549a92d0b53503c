"""What every ``drill-sim`` subcommand shares: exit codes, argument types, the error line."""

from __future__ import annotations

import argparse
import math
import sys

__all__ = [
    "EXIT_DIVERGED",
    "EXIT_INTERRUPTED",
    "EXIT_NOT_COMPLETED",
    "EXIT_NO_NODE",
    "EXIT_OK",
    "EXIT_POINTS_FAILED",
    "EXIT_USAGE",
    "EXIT_WORKER_DIED",
    "error",
    "nonnegative_float",
    "positive_float",
    "positive_int",
]

EXIT_OK = 0
"""Success."""
EXIT_WORKER_DIED = 1
"""A sweep worker process died (finished points are kept)."""
EXIT_NO_NODE = 1
"""``drill-sim setpoint``: no node subscribed to the setpoint topics in time (nothing sent)."""
EXIT_NOT_COMPLETED = 1
"""``drill-sim node-bench``: the node did not finish its run cleanly."""
EXIT_USAGE = 2
"""Invalid input: argparse errors and any ``DrillSimError`` (one error line, no traceback)."""
EXIT_DIVERGED = 3
"""The solver diverged (a partial bag is closed and readable)."""
EXIT_POINTS_FAILED = 3
"""A sweep finished but some of its points failed (diverged): the same code as a divergence."""
EXIT_INTERRUPTED = 130
"""Interrupted by Ctrl-C (128 + SIGINT, the shell's convention)."""


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def positive_float(text: str) -> float:
    """argparse type: a finite float > 0."""
    value = _number(text)
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def nonnegative_float(text: str) -> float:
    """argparse type: a finite float >= 0."""
    value = _number(text)
    if not (math.isfinite(value) and value >= 0.0):
        raise argparse.ArgumentTypeError(f"must be a non-negative number, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an int >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return value


def error(message: str, prog: str = "drill-sim") -> None:
    """Print the one-line error every command uses: ``<prog>: error: <message>``.

    Args:
        message: what went wrong.
        prog: the program (``drill-sim``; the node's entry point: ``drill_sim_node``).
    """
    print(f"{prog}: error: {message}", file=sys.stderr)
