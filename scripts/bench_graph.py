#!/usr/bin/env python3
"""Benchmark: wall time of the paper scenario through the whole graph.

Runs the multi-process lockstep graph and the in-process graph (one executor) on the
`paper` scenario and prints the wall time and the real-time factor of each; with
--profile, also a cProfile summary of the in-process run (where the time goes).

    .venv/bin/python scripts/bench_graph.py [--scenario paper] [--profile]
"""
import argparse
import cProfile
import json
import os
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(extra, domain):
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, str(ROOT / 'scripts/run_graph.py'), '--out', out, '--domain', str(domain),
               '--quiet', '--no-figures', *extra]
        t0 = time.monotonic()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.monotonic() - t0
        if proc.returncode != 0:
            sys.exit(f'failed: {cmd}\n{proc.stderr[-3000:]}')
        summary = json.loads((Path(out) / 'summary.json').read_text())
    return wall, summary


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--scenario', default='paper')
    p.add_argument('--profile', action='store_true')
    a = p.parse_args()
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    for label, extra, domain in (('multi-process lockstep', [], 150), ('in-process (one executor)', ['--in-process'], 151)):
        wall, s = run(['--scenario', a.scenario, *extra], domain)
        print(f'{label:28s} sim {s["sim_time_s"]:6.1f} s  graph wall {s["wall_time_s"]:6.2f} s  '
              f'(whole command {wall:6.2f} s)  real-time factor x{s["sim_time_s"] / s["wall_time_s"]:.1f}  '
              f'AFD phases {len(s["afd_phases"])}')
    if a.profile:
        sys.path.insert(0, str(ROOT / 'scripts'))
        import run_graph
        with tempfile.TemporaryDirectory() as out:
            os.environ['ROS_DOMAIN_ID'] = '152'
            prof = cProfile.Profile()
            prof.enable()
            run_graph.main(['--scenario', a.scenario, '--in-process', '--out', out, '--quiet', '--no-figures'])
            prof.disable()
        pstats.Stats(prof).sort_stats('tottime').print_stats(25)


if __name__ == '__main__':
    main()
