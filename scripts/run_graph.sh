#!/usr/bin/env bash
# Starts the whole node graph on a scenario (see README). Filled in by the graph issue.
echo "run_graph: not yet available (the whole-graph run lands with the graph issue)" >&2
exit 2
