#!/usr/bin/env bash
# The project's test command (README and .ci/run both call this): lint, type-check, test.
#
# Usage: scripts/test.sh [PYTEST_ARGS...]   e.g. scripts/test.sh -m "not slow"
# Runs with the `python` on PATH (activate the venv first). Any non-zero exit fails, including
# pytest's 5 ("no tests collected").
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."

# Network hygiene: tests never leave the loopback, and get a DDS domain of their
# own unless the caller picked one.
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-77}"

PYTHON="${PYTHON:-python}"

echo "== ruff"
"$PYTHON" -m ruff check drill_sim_ros tests scripts
echo "== mypy"
"$PYTHON" -m mypy drill_sim_ros
echo "== pytest (ROS_DOMAIN_ID=${ROS_DOMAIN_ID}, discovery ${ROS_AUTOMATIC_DISCOVERY_RANGE})"
"$PYTHON" -m pytest --cov=drill_sim_ros --cov-report=term-missing:skip-covered "$@"
