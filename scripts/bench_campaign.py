#!/usr/bin/env python3
"""
Campaign throughput.

closed-loop runs of the 150 s paper scenario per minute per core, 1 and 2 workers.

Prints numbers (no timed asserts). Target (issue 15): >= 20 runs per minute per core. Each
configuration runs --runs scenarios (different noise seeds, no cache: a fresh folder) through the
campaign's execution layer (rov_eval.campaign.execute_all: this process for 1 worker, spawned
worker processes for more). The machine may be shared: the load average is printed alongside,
and the CPU time the runs took (this process for 1 worker, the reaped worker processes for more):
60 / (CPU s per run) is the rate one core would give the campaign with nothing else running on it.

    .venv/bin/python scripts/bench_campaign.py --runs 6
"""

import argparse
import os
from pathlib import Path
import resource
import sys
import tempfile
import time

from rov_eval.campaign import Cache, execute_all, run_key
from rov_scenario.scenario import SCENARIO_DIR
import yaml


def _cpu_s() -> float:
    """CPU seconds (user + system) of this process and of its reaped children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--runs', type=int, default=6, help='runs per configuration (default 6)')
    ap.add_argument(
        '--workers', type=int, nargs='+', default=[1, 2], help='worker counts (default 1 2)'
    )
    a = ap.parse_args(argv)
    if a.runs < 1 or any(w < 1 for w in a.workers):
        ap.error('--runs and --workers must be >= 1')
    paper = yaml.safe_load(
        (SCENARIO_DIR / 'paper.yaml').read_text()
    )  # as rov_scenario.scenario reads it
    rates = {}
    for workers in a.workers:
        runs = {
            run_key(r, f'bench-{workers}'): r
            for r in (
                {'scenario': paper, 'seed': seed, 'runner': 'closed_loop'}
                for seed in range(a.runs)
            )
        }
        with tempfile.TemporaryDirectory(prefix='bench-campaign-') as tmp:
            cache = Cache(Path(tmp))
            load0 = os.getloadavg()[0]
            cpu0 = _cpu_s()
            t0 = time.perf_counter()
            execute_all(runs, cache, workers, None, None, progress=False)
            wall = time.perf_counter() - t0
            cpu = _cpu_s() - cpu0
            failed = sum(1 for k in runs if 'error' in cache.get(k))
        per_min = a.runs / wall * 60.0
        rates[workers] = per_min
        print(
            f'{workers} worker(s): {a.runs} paper runs in {wall:.1f} s wall = {per_min:.1f} '
            'runs/min, '
            f'{per_min / workers:.1f} runs/min/core{f", {failed} FAILED" if failed else ""}; '
            f'CPU {cpu / a.runs:.2f} s per run = {60.0 * a.runs / cpu:.1f} runs per CPU minute; '
            f'load average {load0:.1f} before, {os.getloadavg()[0]:.1f} after',
            flush=True,
        )
    if 1 in rates:
        for workers, rate in rates.items():
            if workers != 1:
                print(f'speed-up 1 -> {workers} workers: {rate / rates[1]:.2f}x')
    return 0


if __name__ == '__main__':
    sys.exit(main())
