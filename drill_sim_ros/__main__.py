"""``python -m drill_sim_ros``: the ``drill-sim`` command line."""

import sys

from drill_sim_ros.cli import main

if __name__ == "__main__":
    sys.exit(main())
