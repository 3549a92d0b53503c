"""Placeholder of the ``drill_sim_node`` entry point; the ROS node arrives with issue 4."""

import sys

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Report that the node is not implemented yet.

    Args:
        argv: command-line arguments (unused).

    Returns:
        Exit code 1.
    """
    _ = argv
    print("the ROS node arrives with issue 4", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
