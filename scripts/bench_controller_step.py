#!/usr/bin/env python3
"""
Per-call cost of ControllerCore.step and of its allocation on the paper scenario's states.

Prints numbers, asserts nothing.

The paper scenario is run once through rov_eval.closed_loop.run with the controller's calls
recorded (the step inputs, the commands it follows, each allocation's arguments); the recorded
calls are then replayed --repeat times on copies of the controller and of its allocator as they
were before their first call, timing every ControllerCore.step and every allocate. The table
gives the median over the passes of each pass's min and median, in us.

Usage: .venv/bin/python scripts/bench_controller_step.py [--scenario paper] [--repeat 5]
"""

import argparse
import copy
import statistics
import sys
import time

import numpy as np
from rov_control.core import ControllerCore
from rov_eval.closed_loop import run

RECORDED = ('set_time_origin', 'set_start_pose', 'set_path', 'follow', 'step')
"""The ControllerCore methods the closed loop's controller step calls (replayed in order)."""


def _frozen(x):
    return x.copy() if isinstance(x, np.ndarray) else x


def record(scenario: str) -> tuple[ControllerCore, list, object, list, np.ndarray]:
    """Run the scenario; return (core, calls, allocator, allocations, the steps' u)."""
    calls: list = []
    allocations: list = []
    u: list = []
    first: dict = {}
    depth = [0]
    originals = {name: getattr(ControllerCore, name) for name in RECORDED}

    def wrap(name):
        method = originals[name]

        def recorded(self, *args):
            if depth[0] == 0:
                calls.append((name, tuple(_frozen(a) for a in args)))
                if not first:
                    first['core'] = copy.deepcopy(self)
                    first['allocator'] = copy.deepcopy(self.allocator)
                    allocate = type(self.allocator).allocate

                    def allocate_recorded(*a):
                        allocations.append(tuple(_frozen(x) for x in a))
                        return allocate(self.allocator, *a)

                    self.allocator.allocate = allocate_recorded
            depth[0] += 1
            try:
                out = method(self, *args)
            finally:
                depth[0] -= 1
            if name == 'step' and depth[0] == 0:
                u.append(out.u.copy())
            return out

        return recorded

    try:
        for name in RECORDED:
            setattr(ControllerCore, name, wrap(name))
        run(scenario)
    finally:
        for name, method in originals.items():
            setattr(ControllerCore, name, method)
    return first['core'], calls, first['allocator'], allocations, np.array(u)


def replay_steps(core: ControllerCore, calls: list) -> tuple[list[float], np.ndarray]:
    """Replay the calls on a copy of core; return (step times, s; the steps' u)."""
    core = copy.deepcopy(core)
    clock = time.perf_counter
    times, u = [], []
    step = core.step
    for name, args in calls:
        if name == 'step':
            t0 = clock()
            out = step(*args)
            times.append(clock() - t0)
            u.append(out.u)
        else:
            getattr(core, name)(*args)
    return times, np.array(u)


def replay_allocations(allocator, allocations: list) -> list[float]:
    """Replay the allocations on a copy of allocator; return their times, s."""
    allocate = copy.deepcopy(allocator).allocate
    clock = time.perf_counter
    times = []
    for args in allocations:
        t0 = clock()
        allocate(*args)
        times.append(clock() - t0)
    return times


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument('--scenario', default='paper')
    ap.add_argument('--repeat', type=int, default=5, help='replay passes')
    args = ap.parse_args(argv)
    if args.repeat < 1:
        ap.error('--repeat must be >= 1')
    core, calls, allocator, allocations, u_recorded = record(args.scenario)
    stats: dict[str, tuple[list, list]] = {'step': ([], []), 'allocate': ([], [])}
    same = True
    for _ in range(args.repeat):
        times, u = replay_steps(core, calls)
        same = same and u.shape == u_recorded.shape and bool(np.array_equal(u, u_recorded))
        alloc_times = replay_allocations(allocator, allocations)
        for name, ts in (('step', times), ('allocate', alloc_times)):
            stats[name][0].append(min(ts) * 1e6)
            stats[name][1].append(statistics.median(ts) * 1e6)
    print(
        f"scenario '{args.scenario}': {len(u_recorded)} steps, {len(allocations)} allocations "
        f'({type(allocator).__name__}), {args.repeat} passes; replayed u as recorded: {same}'
    )
    print(f'  {"call":24s} {"min":>8s} {"median":>8s}  (us, median over passes)')
    for name, label in (('step', 'ControllerCore.step'), ('allocate', 'allocate')):
        mins, medians = stats[name]
        print(f'  {label:24s} {statistics.median(mins):8.2f} {statistics.median(medians):8.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
