#!/usr/bin/env python3
"""
Benchmark: the paper scenario through the whole graph in every process layout.

Runs scripts/run_graph.py on the `paper` scenario in each layout of rov_bringup.graph.LAYOUTS
(per-node, composed, single), --repeat times each (default 3), on both backends where rclpy is
importable (ROS 2 Jazzy sourced; --backend picks one), layouts interleaved so that a change in
the machine's load spreads over all of them. Per run: the graph's wall time (summary.json
`wall_time_s`: first sample to scenario end) and real-time factor, the whole command, the
machine's busy share and the share stolen by the host (/proc/stat over the run: the other
helpers' load counts too), the CPU seconds of every process (from /proc while it runs) and
their sum per simulated step, and on the embedded runtime the deliveries per step (samples
taken by subscriptions, from the same process and through DDS:
rclpy_cyclonedds.executors.DELIVERIES). Then the median per layout and backend.
With --profile, a cProfile (CPU time) summary of one `--layout single` run.

    .venv/bin/python scripts/bench_graph.py [--scenario paper] [--repeat 3] [--backend both]
        [--layouts per-node,composed,single] [--no-mcap] [--profile]
"""

import argparse
import cProfile
import importlib.util
import json
import os
from pathlib import Path
import pstats
import subprocess
import sys
import tempfile
import threading
import time

ROOT = Path(__file__).resolve().parent.parent
TICK = os.sysconf('SC_CLK_TCK')


def descendants(pid: int) -> list[int]:
    """Pid's child processes, recursively (parent ids from /proc/<pid>/stat)."""
    parent = {}
    for entry in os.listdir('/proc'):
        if entry.isdigit():
            try:
                with open(f'/proc/{entry}/stat') as fh:
                    parent[int(entry)] = int(fh.read().rsplit(')', 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        kids = [c for c, pp in parent.items() if pp == p]
        out += kids
        todo += kids
    return out


def cpu_seconds(pid: int):
    """(name, utime + stime in s) of a live process, or None."""
    try:
        with open(f'/proc/{pid}/stat') as fh:
            stat = fh.read()
        with open(f'/proc/{pid}/cmdline', 'rb') as fh:
            argv = fh.read().split(b'\0')
    except OSError:
        return None
    fields = stat.rsplit(')', 1)[1].split()
    if any(a.endswith(b'rov_container') for a in argv):  # a container: the nodes it holds
        name = '+'.join(argv[i + 1].decode() for i, a in enumerate(argv[:-1]) if a == b'--node')
    else:
        name = next(
            (Path(a.decode()).name for a in argv if a.endswith((b'_node', b'run_graph.py'))),
            'other',
        )
    return name, (int(fields[11]) + int(fields[12])) / TICK


class CpuSampler(threading.Thread):
    """Polls the CPU time of a process tree every 0.2 s; keeps the last value per pid."""

    def __init__(self, root: int):
        super().__init__(daemon=True)
        self.root, self.seen, self.done = root, {}, threading.Event()

    def run(self):
        while not self.done.is_set():
            for pid in [self.root, *descendants(self.root)]:
                got = cpu_seconds(pid)
                if got is not None:
                    name = self.seen.get(pid, got)[0]  # an exited (zombie) process has no cmdline
                    self.seen[pid] = (got[0] if name == 'other' else name, got[1])
            self.done.wait(0.2)


def cpu_times() -> list[int]:
    """
    Return the machine's CPU time counters, in clock ticks.

    The /proc/stat 'cpu' line: user, nice, system, idle, iowait, irq, softirq, steal, ...
    """
    with open('/proc/stat') as fh:
        return [int(v) for v in fh.readline().split()[1:]]


def run(extra, domain, backend):
    with tempfile.TemporaryDirectory() as out, tempfile.TemporaryDirectory() as stats:
        cmd = [
            sys.executable,
            str(ROOT / 'scripts/run_graph.py'),
            '--out',
            out,
            '--domain',
            str(domain),
            '--quiet',
            '--no-figures',
            *extra,
        ]
        t0, ticks0 = time.monotonic(), cpu_times()
        proc = subprocess.Popen(
            cmd,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
            env=dict(os.environ, ROV_ROS_BACKEND=backend, ROV_RUNTIME_STATS=stats),
        )
        sampler = CpuSampler(proc.pid)
        sampler.start()
        _, err = proc.communicate()
        wall = time.monotonic() - t0
        delta = [b - a for a, b in zip(ticks0, cpu_times())]
        busy = 1.0 - (delta[3] + delta[4]) / max(sum(delta[:8]), 1)
        steal = delta[7] / max(sum(delta[:8]), 1)
        sampler.done.set()
        sampler.join()
        if proc.returncode != 0:
            sys.exit(f'failed: {cmd}\n{err[-3000:]}')
        summary = json.loads((Path(out) / 'summary.json').read_text())
        deliveries = {'local': 0, 'dds': 0}
        for f in Path(stats).glob('*.json'):
            for k, v in json.loads(f.read_text()).items():
                deliveries[k] += v
    cpu = {}
    for name, seconds in sampler.seen.values():
        cpu[name] = cpu.get(name, 0.0) + seconds
    return wall, summary, cpu, busy, steal, deliveries


def median(values):
    v = sorted(values)
    return v[len(v) // 2] if len(v) % 2 else 0.5 * (v[len(v) // 2 - 1] + v[len(v) // 2])


def main():
    sys.path.insert(0, str(ROOT / 'src' / 'rov_bringup'))
    from rov_bringup.graph import LAYOUTS

    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument('--scenario', default='paper')
    p.add_argument('--repeat', type=int, default=3)
    p.add_argument('--layouts', default=','.join(LAYOUTS))
    p.add_argument('--no-mcap', action='store_true')
    p.add_argument('--profile', action='store_true')
    have_rclpy = importlib.util.find_spec('rclpy') is not None
    p.add_argument(
        '--backend',
        choices=('dds', 'rclpy', 'both'),
        default='both' if have_rclpy else 'dds',
        help='embedded runtime, rclpy or both (default: both where rclpy is importable)',
    )
    a = p.parse_args()
    if a.backend != 'dds' and not have_rclpy:
        p.error('rclpy is not importable: source ROS 2 Jazzy (source /opt/ros/jazzy/setup.bash)')
    backends = ('dds', 'rclpy') if a.backend == 'both' else (a.backend,)
    layouts = a.layouts.split(',')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    print(f'load before: {open("/proc/loadavg").read().split()[:3]}, CPUs {os.cpu_count()}')
    # a domain id no other process on this host has claimed (the tests' flock claims,
    # rov_msgs_py.pytest_fixtures): a fixed id met another bench run's graph on the same domain,
    # and the two mixed their samples
    from rov_msgs_py.pytest_fixtures import next_domain_id, release_domain_id

    results = {}
    for i in range(a.repeat):
        for backend in backends:
            for layout in layouts:
                row = one_run(i, backend, layout, a, next_domain_id, release_domain_id)
                results.setdefault((backend, layout), []).append(row)
    print(f'load after: {open("/proc/loadavg").read().split()[:3]}')
    print_medians(results, a)
    if a.profile:
        profile(a.scenario, backends[0], next_domain_id)


def one_run(i, backend, layout, a, next_domain_id, release_domain_id):
    """Run the graph once in ``layout`` on ``backend``; print and return its numbers."""
    domain = next_domain_id()
    extra = ['--scenario', a.scenario, '--layout', layout]
    extra += ['--no-mcap'] if a.no_mcap else []
    wall, s, cpu, busy, steal, dl = run(extra, domain, backend)
    release_domain_id(domain)
    steps = s['sim_time_s'] * 200.0
    total = sum(cpu.values())
    row = {
        'graph': s['wall_time_s'],
        'x': s['sim_time_s'] / s['wall_time_s'],
        'cmd': wall,
        'busy': busy,
        'steal': steal,
        'cpu_us_step': total / steps * 1e6,
        'local': dl['local'] / steps,
        'dds': dl['dds'] / steps,
        'phases': len(s['afd_phases']),
    }
    deliveries = (
        f'deliveries/step {row["local"]:.1f} in-process + {row["dds"]:.1f} DDS'
        if backend == 'dds'
        else 'deliveries n/a (rclpy)'
    )
    print(
        f'run {i + 1} {backend:5s} {layout:9s} graph {row["graph"]:6.2f} s '
        f'x{row["x"]:5.1f} (command {wall:6.2f} s) AFD phases {row["phases"]}  '
        f'busy {busy:4.0%} stolen {steal:4.1%}  CPU {total:5.1f} s = '
        f'{row["cpu_us_step"]:4.0f} us/step  {deliveries}',
        flush=True,
    )
    print(
        '    CPU s: ' + ', '.join(f'{k} {v:.1f}' for k, v in sorted(cpu.items())),
        flush=True,
    )
    return row


def print_medians(results, a):
    """Print the median of each (backend, layout)'s runs."""
    print(f'median of {a.repeat} ({a.scenario}{", no MCAP" if a.no_mcap else ""}):')
    for (backend, layout), rows in results.items():
        m = {k: median([r[k] for r in rows]) for k in rows[0]}
        print(
            f'  {backend:5s} {layout:9s} graph {m["graph"]:6.2f} s  x{m["x"]:5.1f}  '
            f'busy {m["busy"]:4.0%}  CPU {m["cpu_us_step"]:4.0f} us/step  '
            + (
                f'deliveries/step {m["local"]:.1f} + {m["dds"]:.1f} DDS'
                if backend == 'dds'
                else ''
            ),
            flush=True,
        )


def profile(scenario, backend, next_domain_id):
    """Profile one single-process run of run_graph (--profile)."""
    sys.path.insert(0, str(ROOT / 'scripts'))
    import run_graph

    with tempfile.TemporaryDirectory() as out:
        os.environ['ROS_DOMAIN_ID'] = str(next_domain_id())
        os.environ['ROV_ROS_BACKEND'] = backend
        prof = cProfile.Profile(time.process_time)
        prof.enable()
        run_graph.main(
            [
                '--scenario',
                scenario,
                '--layout',
                'single',
                '--out',
                out,
                '--quiet',
                '--no-figures',
            ]
        )
        prof.disable()
    pstats.Stats(prof).sort_stats('tottime').print_stats(25)


if __name__ == '__main__':
    main()
