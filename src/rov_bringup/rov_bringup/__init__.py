"""
Bring-up of the node graph.

The node table, the process layouts, run_graph with its recorder and report, the launch file.
"""
