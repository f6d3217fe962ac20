#!/usr/bin/env bash
# Start the whole node graph on a scenario (options: scripts/run_graph.sh --help).
# Uses ros2 run where ROS 2 is sourced, the venv's console scripts otherwise.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  echo "run_graph: no .venv; run scripts/setup.sh first" >&2
  exit 2
fi
exec .venv/bin/python scripts/run_graph.py "$@"
