"""Helpers of the tests that run the graph with run_graph (tests/test_graph_layouts.py, ...)."""

import json
import os
from pathlib import Path
import re
import subprocess
import sys

from rov_msgs_py.pytest_fixtures import next_domain_id

RUN_GRAPH = Path(__file__).resolve().parent.parent / 'scripts' / 'run_graph.py'


def run_graph_lockstep(scenario: Path, out: Path, *options: str, expect: str) -> dict[str, int]:
    """
    Run scripts/run_graph.py on a scenario into out, without figures, on a domain of its own.

    Localhost-only discovery; `options` are run_graph's own; see run_graph_recorded.
    """
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    cmd = [sys.executable, str(RUN_GRAPH), '--scenario', str(scenario), '--out', str(out)]
    cmd += ['--no-figures', '--domain', str(next_domain_id()), *options]
    return run_graph_recorded(cmd, env, expect)


def run_graph_recorded(cmd: list[str], env: dict, expect: str) -> dict[str, int]:
    """
    Run a run_graph command to its end; return {topic: samples recorded}.

    It must exit 0 and print `expect` (its backend or layout line).
    """
    proc = subprocess.run(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=540
    )
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert expect in proc.stdout
    line = re.search(r'^run_graph: recorded (.*)$', proc.stdout, re.MULTILINE).group(1)
    return {t: int(n) for t, n in (item.rsplit(' ', 1) for item in line.split(', '))}


def summary_but_wall_time(folder: Path) -> dict:
    """Return a run's summary.json without wall_time_s (the one value that may differ)."""
    s = json.loads((folder / 'summary.json').read_text())
    del s['wall_time_s']
    return s
