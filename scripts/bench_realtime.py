#!/usr/bin/env python3
"""Real-time benchmark of the node graph: odometry-to-command latency, deadlines, CPU per node.

Runs `run_graph.py --mode realtime` (every node its own process, the simulator on wall time at
200 Hz) and, in this process, a probe node that takes the arrival time of every /rov/odom sample
and of every /rov/wrench/cmd (the controller publishes it right after the thruster command,
stamped with the odometry stamp it answers). Per stamp: latency = wrench arrival - odometry
arrival (both seen by the probe, so its own delivery cost is on both sides). Reports
  - latency p50 / p99 / max (ms),
  - deadline misses of the 200 Hz loop: odometry samples with no answer within one period
    (5 ms) and samples never answered (missed decisions), and odometry gaps over 1.5 periods,
  - CPU per node process (% of one core, /proc utime + stime over the measured window),
  - the load average before and after (the machine is shared).
`--stress` runs one busy-loop process per CPU (nice 0) during the measurement.
Prints numbers; asserts nothing.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'scripts'))
from bench_graph import descendants  # noqa: E402

NODES = ('sim_node', 'controller_node', 'detector_node', 'isolator_node', 'supervisor_node')
PERIOD_S = 1.0 / 200.0


def cpu_seconds(pid: int) -> float:
    with open(f'/proc/{pid}/stat') as fh:
        fields = fh.read().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def node_pids(runner: int) -> dict[str, int]:
    out = {}
    for pid in descendants(runner):
        try:
            argv = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
        except OSError:
            continue
        for a in argv:
            name = Path(a.decode(errors='replace')).name
            if name in NODES:
                out[name] = pid
    return out


def hog() -> None:
    while True:
        pass


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--duration', type=float, default=30.0, help='measured wall seconds (default 30)')
    ap.add_argument('--warmup', type=float, default=3.0, help='seconds after the first sample not measured')
    ap.add_argument('--scenario', default='nominal')
    ap.add_argument('--stress', action='store_true', help='one CPU hog per core during the measurement')
    ap.add_argument('--domain', type=int, default=77)
    a = ap.parse_args(argv)

    os.environ['ROS_DOMAIN_ID'] = str(a.domain)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    from rov_msgs_py import ros
    from rov_msgs_py.convert import stamp_to_sec
    from rov_msgs_py.msg import Odometry, WrenchStamped
    from rov_msgs_py.qos import COMMAND_QOS, ODOM_QOS
    from rov_msgs_py.topics import ODOM, WRENCH_CMD

    load0 = os.getloadavg()
    total = a.warmup + a.duration + 5.0
    runner = subprocess.Popen([sys.executable, str(ROOT / 'scripts' / 'run_graph.py'), '--mode', 'realtime',
                               '--scenario', a.scenario, '--duration', f'{total:g}', '--no-mcap', '--no-figures',
                               '--quiet', '--out', '/tmp/bench_realtime_out', '--domain', str(a.domain)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    ros.init(args=None)
    node = ros.Node('bench_realtime_probe')
    odom: dict[int, float] = {}
    answer: dict[int, float] = {}
    state = {'measuring': False}

    def on_odom(msg):
        if state['measuring']:
            odom.setdefault(round(stamp_to_sec(msg.header.stamp) * 1e9), time.monotonic())

    def on_wrench(msg):
        if state['measuring']:
            answer.setdefault(round(stamp_to_sec(msg.header.stamp) * 1e9), time.monotonic())

    node.create_subscription(Odometry, ODOM, on_odom, ODOM_QOS)
    node.create_subscription(WrenchStamped, WRENCH_CMD, on_wrench, COMMAND_QOS)
    executor = ros.executors.SingleThreadedExecutor()
    executor.add_node(node)
    hogs = []
    try:
        deadline = time.monotonic() + 120.0
        while len(node_pids(runner.pid)) < len(NODES) and time.monotonic() < deadline and runner.poll() is None:
            executor.spin_once(timeout_sec=0.1)
        pids = node_pids(runner.pid)
        end_warm = time.monotonic() + a.warmup
        while time.monotonic() < end_warm:
            executor.spin_once(timeout_sec=0.05)
        if a.stress:
            import multiprocessing as mp
            hogs = [mp.Process(target=hog, daemon=True) for _ in range(os.cpu_count() or 1)]
            for h in hogs:
                h.start()
        cpu0 = {n: cpu_seconds(p) for n, p in pids.items()}
        t0 = time.monotonic()
        state['measuring'] = True
        while time.monotonic() - t0 < a.duration:
            executor.spin_once(timeout_sec=0.05)
        state['measuring'] = False
        window = time.monotonic() - t0
        cpu = {n: 100.0 * (cpu_seconds(p) - cpu0[n]) / window for n, p in pids.items()}
        end_grace = time.monotonic() + 0.5
        while time.monotonic() < end_grace:
            executor.spin_once(timeout_sec=0.05)
    finally:
        for h in hogs:
            h.terminate()
        runner.terminate()
        try:
            runner.wait(timeout=30)
        except subprocess.TimeoutExpired:
            runner.kill()
        executor.shutdown()
        node.destroy_node()
        ros.try_shutdown()
    load1 = os.getloadavg()
    stamps = sorted(odom)
    lat = np.array([answer[k] - odom[k] for k in stamps if k in answer]) * 1e3
    unanswered = sum(1 for k in stamps[:-10] if k not in answer)
    late = int(np.sum(lat > PERIOD_S * 1e3))
    arrivals = np.array([odom[k] for k in stamps])
    gaps = int(np.sum(np.diff(arrivals) > 1.5 * PERIOD_S)) if len(arrivals) > 1 else 0
    print(f"bench_realtime: {'with' if a.stress else 'without'} a CPU hog on each of {os.cpu_count()} CPUs, "
          f"{window:.1f} s measured, {len(stamps)} odometry samples ({len(stamps) / window:.1f} Hz)")
    if len(lat):
        print(f"  odometry -> command latency: p50 {np.percentile(lat, 50):.3f} ms, p99 {np.percentile(lat, 99):.3f} ms, "
              f"max {lat.max():.3f} ms")
    print(f"  deadline misses: {late} answered later than {PERIOD_S * 1e3:g} ms, {unanswered} never answered "
          f"(missed decisions), {gaps} odometry gaps > {1.5 * PERIOD_S * 1e3:g} ms")
    print('  CPU per node (% of one core): ' + ', '.join(f'{n} {c:.1f}' for n, c in cpu.items()))
    print(f"  load average before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, after {load1[0]:.2f} {load1[1]:.2f} "
          f"{load1[2]:.2f}")
    return 0


if __name__ == '__main__':
    sys.exit(main())
