#!/usr/bin/env python3
"""Benchmark: wall time of the paper scenario through the whole graph.

Runs the multi-process lockstep graph and the in-process graph (one executor) on the `paper`
scenario, each --repeat times, with and without the MCAP recording (multi-process also with
`--cpu-affinity off`: the kernel places the processes), and prints per run: the
graph's wall time (summary.json `wall_time_s`: first sample to scenario end), the whole command
(start-up, report, MCAP finalisation included), the real-time factor, and for multi-process runs
the CPU seconds of every process (read from /proc while it runs) and the CPU per simulated step.
Where rclpy is importable (ROS 2 Jazzy sourced) every variant runs on both backends side by side
(ROV_ROS_BACKEND=dds, then rclpy) and the rclpy/embedded ratio of the graph wall time is printed;
--backend picks one. With --profile, also a cProfile summary of one in-process run (where the
time goes) on the first backend.

    .venv/bin/python scripts/bench_graph.py [--scenario paper] [--repeat 2] [--backend both] [--profile]
"""
import argparse
import cProfile
import importlib.util
import json
import os
import pstats
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TICK = os.sysconf('SC_CLK_TCK')


def descendants(pid: int) -> list[int]:
    """pid's child processes, recursively (parent ids from /proc/<pid>/stat)."""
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
    name = next((Path(a.decode()).name for a in argv if a.endswith((b'_node', b'run_graph.py'))), 'other')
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
                    name = self.seen.get(pid, got)[0]      # an exited (zombie) process has no cmdline
                    self.seen[pid] = (got[0] if name == 'other' else name, got[1])
            self.done.wait(0.2)


def cpu_times() -> list[int]:
    """The machine's CPU time counters (/proc/stat 'cpu' line: user, nice, system, idle, iowait,
    irq, softirq, steal, ...), in clock ticks."""
    with open('/proc/stat') as fh:
        return [int(v) for v in fh.readline().split()[1:]]


def run(extra, domain, backend):
    with tempfile.TemporaryDirectory() as out:
        cmd = [sys.executable, str(ROOT / 'scripts/run_graph.py'), '--out', out, '--domain', str(domain),
               '--quiet', '--no-figures', *extra]
        t0, ticks0 = time.monotonic(), cpu_times()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                env=dict(os.environ, ROV_ROS_BACKEND=backend))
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
    cpu = {}
    for name, seconds in sampler.seen.values():
        cpu[name] = cpu.get(name, 0.0) + seconds
    return wall, summary, cpu, busy, steal


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--scenario', default='paper')
    p.add_argument('--repeat', type=int, default=1)
    p.add_argument('--profile', action='store_true')
    have_rclpy = importlib.util.find_spec('rclpy') is not None
    p.add_argument('--backend', choices=('dds', 'rclpy', 'both'), default='both' if have_rclpy else 'dds',
                   help='embedded runtime, rclpy or both side by side (default: both where rclpy is importable)')
    a = p.parse_args()
    if a.backend != 'dds' and not have_rclpy:
        p.error('rclpy is not importable: source ROS 2 Jazzy (source /opt/ros/jazzy/setup.bash)')
    backends = ('dds', 'rclpy') if a.backend == 'both' else (a.backend,)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    variants = (('multi-process lockstep', []), ('multi-process, no MCAP', ['--no-mcap']),
                ('multi-process, kernel CPUs', ['--cpu-affinity', 'off']),
                ('in-process (one executor)', ['--in-process']), ('in-process, no MCAP', ['--in-process', '--no-mcap']))
    domain = 150
    for _ in range(a.repeat):
        for label, extra in variants:
            graph_wall = {}
            for backend in backends:
                domain += 1
                wall, s, cpu, busy, steal = run(['--scenario', a.scenario, *extra], domain, backend)
                graph_wall[backend] = s['wall_time_s']
                steps = s['sim_time_s'] * 200.0
                print(f'{label:27s} {backend:5s} graph {s["wall_time_s"]:6.2f} s  '
                      f'x{s["sim_time_s"] / s["wall_time_s"]:5.1f}  (whole command {wall:6.2f} s)  '
                      f'AFD phases {len(s["afd_phases"])}  machine busy {busy:4.0%}, '
                      f'stolen by the host {steal:4.1%}', flush=True)
                if '--in-process' not in extra:
                    total = sum(cpu.values())
                    print('    CPU s: ' + ', '.join(f'{k} {v:.1f}' for k, v in sorted(cpu.items())) +
                          f'; total {total:.1f} s = {total / steps * 1e6:.0f} us per step', flush=True)
            if len(graph_wall) == 2:
                print(f'{label:27s} rclpy / embedded graph wall time: {graph_wall["rclpy"] / graph_wall["dds"]:.2f}',
                      flush=True)
    if a.profile:
        sys.path.insert(0, str(ROOT / 'scripts'))
        import run_graph
        with tempfile.TemporaryDirectory() as out:
            os.environ['ROS_DOMAIN_ID'] = str(domain + 1)
            os.environ['ROV_ROS_BACKEND'] = backends[0]
            prof = cProfile.Profile()
            prof.enable()
            run_graph.main(['--scenario', a.scenario, '--in-process', '--out', out, '--quiet', '--no-figures'])
            prof.disable()
        pstats.Stats(prof).sort_stats('tottime').print_stats(25)


if __name__ == '__main__':
    main()
