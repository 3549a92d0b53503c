#!/usr/bin/env bash
# The README's test command: set up .venv (fresh machine ok), then lint, type-check and test.
#
# Usage: scripts/run_tests.sh [PYTEST_ARGS...]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/setup_venv.sh
# Network hygiene: loopback only, a DDS domain of our own (Jazzy would multicast on every
# interface by default).
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-77}"
export PATH="$PWD/.venv/bin:$PATH"
PYTHON="$PWD/.venv/bin/python" bash scripts/test.sh "$@"
