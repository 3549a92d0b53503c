#!/usr/bin/env bash
# The README's main job: set up .venv (fresh machine ok), then run the virtual rig on the
# embedded default case with a short setpoint schedule, record a bag under bags/ and print
# the summary.
#
# Usage: scripts/main_job.sh [extra drill-sim demo arguments]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup_venv.sh
# The node honours the user's ROS environment; the demo itself stays on the loopback.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-78}"
stamp="$(date -u +%Y%m%dT%H%M%SZ)"
exec .venv/bin/drill-sim demo --bag "bags/run_${stamp}" "$@"
