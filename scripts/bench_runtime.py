#!/usr/bin/env python3
"""
Benchmark of the embedded ROS 2 runtime (rov_msgs_py.ros on Cyclone DDS).

1. Round trip of nav_msgs/Odometry between two processes through the runtime (a node publishes
   /bench/ping, an echo node in a child process republishes it on /bench/pong), p50/p99;
2. the same exchange with raw ``cyclonedds`` (own IdlStruct Odometry, DataWriter/DataReader,
   WaitSet; no rov_msgs_py at all), in the same run, same domain settings (loopback, unicast);
3. in-process publish-to-callback cost: two nodes in one SingleThreadedExecutor (also with idle
   subscriptions in the executor, as the whole graph in one process has ~30);
4. with --write-cost: the wall time of one reliable Odometry publish() against 0..N reader
   processes (the cost a lockstep step pays per remote subscriber of each topic).

Usage: .venv/bin/python scripts/bench_runtime.py [--n 2000] [--inproc-n 20000] [--write-cost 4]
[--json out.json] Targets (issue 2): runtime RTT <= 1.3 x raw RTT; in-process < 30 us per message.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

LOCALHOST_XML = (
    '<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/>'
    '</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>'
    '<ParticipantIndex>auto</ParticipantIndex>'
    '<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>'
    '<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
)


# --- raw cyclonedds side ----------------------------------------------------------------------


def raw_types():
    from dataclasses import dataclass, field

    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl import types as t

    @dataclass
    class Time(IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
        sec: t.int32 = 0
        nanosec: t.uint32 = 0

    @dataclass
    class Header(IdlStruct, typename='std_msgs::msg::dds_::Header_'):
        stamp: Time = field(default_factory=Time)
        frame_id: str = ''

    @dataclass
    class Point(IdlStruct, typename='geometry_msgs::msg::dds_::Point_'):
        x: t.float64 = 0.0
        y: t.float64 = 0.0
        z: t.float64 = 0.0

    @dataclass
    class Quaternion(IdlStruct, typename='geometry_msgs::msg::dds_::Quaternion_'):
        x: t.float64 = 0.0
        y: t.float64 = 0.0
        z: t.float64 = 0.0
        w: t.float64 = 1.0

    @dataclass
    class Vector3(IdlStruct, typename='geometry_msgs::msg::dds_::Vector3_'):
        x: t.float64 = 0.0
        y: t.float64 = 0.0
        z: t.float64 = 0.0

    @dataclass
    class Pose(IdlStruct, typename='geometry_msgs::msg::dds_::Pose_'):
        position: Point = field(default_factory=Point)
        orientation: Quaternion = field(default_factory=Quaternion)

    @dataclass
    class PoseWithCovariance(IdlStruct, typename='geometry_msgs::msg::dds_::PoseWithCovariance_'):
        pose: Pose = field(default_factory=Pose)
        covariance: t.array[t.float64, 36] = field(default_factory=lambda: [0.0] * 36)

    @dataclass
    class Twist(IdlStruct, typename='geometry_msgs::msg::dds_::Twist_'):
        linear: Vector3 = field(default_factory=Vector3)
        angular: Vector3 = field(default_factory=Vector3)

    @dataclass
    class TwistWithCovariance(
        IdlStruct, typename='geometry_msgs::msg::dds_::TwistWithCovariance_'
    ):
        twist: Twist = field(default_factory=Twist)
        covariance: t.array[t.float64, 36] = field(default_factory=lambda: [0.0] * 36)

    @dataclass
    class Odometry(IdlStruct, typename='nav_msgs::msg::dds_::Odometry_'):
        header: Header = field(default_factory=Header)
        child_frame_id: str = ''
        pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
        twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)

    return Odometry


def raw_endpoints(domain, in_topic, out_topic):
    from cyclonedds.core import (
        InstanceState,
        Policy,
        Qos,
        ReadCondition,
        SampleState,
        ViewState,
        WaitSet,
    )
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    Odometry = raw_types()
    dom = Domain(domain, LOCALHOST_XML)
    dp = DomainParticipant(domain)
    qos = Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.Durability.Volatile,
        Policy.History.KeepLast(10),
    )
    reader = DataReader(dp, Topic(dp, in_topic, Odometry), qos)
    writer = DataWriter(dp, Topic(dp, out_topic, Odometry), qos)
    cond = ReadCondition(reader, SampleState.NotRead | ViewState.Any | InstanceState.Any)
    ws = WaitSet(dp)
    ws.attach(cond)
    return {
        'dom': dom,
        'dp': dp,
        'reader': reader,
        'writer': writer,
        'ws': ws,
        'Odometry': Odometry,
    }


def raw_echo(domain):
    e = raw_endpoints(domain, 'rt/bench/ping', 'rt/bench/pong')
    print('ready', flush=True)
    end = time.monotonic() + 300
    while time.monotonic() < end:
        e['ws'].wait(1_000_000_000)
        for s in e['reader'].take(N=100):
            if s.header.frame_id == 'quit':
                return
            e['writer'].write(s)


def raw_client(domain, n, warmup):
    e = raw_endpoints(domain, 'rt/bench/pong', 'rt/bench/ping')
    w, r, ws = e['writer'], e['reader'], e['ws']
    msg = e['Odometry']()
    msg.header.frame_id = 'world'
    msg.child_frame_id = 'base_link'
    _wait_match(
        lambda: (
            w.get_publication_matched_status().current_count > 0
            and r.get_subscription_matched_status().current_count > 0
        )
    )
    time.sleep(0.5)  # let the echo's writer match our reader too (asymmetric discovery)
    rtts = []
    for i in range(n + warmup):
        msg.header.stamp.sec = i
        t0 = time.perf_counter()
        w.write(msg)
        got = None
        while got is None:
            ws.wait(2_000_000_000)
            for s in r.take(N=10):
                if s.header.stamp.sec == i:
                    got = s
        if i >= warmup:
            rtts.append(time.perf_counter() - t0)
    msg.header.frame_id = 'quit'
    w.write(msg)
    return rtts


# --- runtime side -------------------------------------------------------------------------------


def runtime_echo(domain):
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    from rov_msgs_py import msg, qos, ros

    ros.init(args=[])
    node = ros.create_node('bench_echo')
    pub = node.create_publisher(msg.Odometry, '/bench/pong', qos.COMMAND_QOS)
    done = []

    def on_ping(m):
        if m.header.frame_id == 'quit':
            done.append(1)
            return
        pub.publish(m)

    node.create_subscription(msg.Odometry, '/bench/ping', on_ping, qos.COMMAND_QOS)
    print('ready', flush=True)
    ex = ros.executors.SingleThreadedExecutor()
    ex.add_node(node)
    end = time.monotonic() + 300
    while not done and time.monotonic() < end:
        ex.spin_once(timeout_sec=1.0)
    node.destroy_node()
    ros.try_shutdown()


def runtime_reader(domain):
    """Return a reader process for --write-cost: subscribes /bench/wcost and spins until killed."""
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    from rov_msgs_py import msg, qos, ros

    ros.init(args=[])
    node = ros.create_node(f'bench_reader_{os.getpid()}')
    node.create_subscription(msg.Odometry, '/bench/wcost', lambda m: None, qos.COMMAND_QOS)
    print('ready', flush=True)
    try:
        ros.spin(node)
    except (KeyboardInterrupt, ros.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        ros.try_shutdown()


def write_cost(domain, max_readers, n=3000, period_s=0.0005):
    """{readers: p50 publish() wall time in us}, for 0..max_readers reader processes."""
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    from rov_msgs_py import msg, qos, ros

    ctx = ros.context.Context()
    ros.init(args=[], context=ctx)
    node = ros.create_node('bench_writer', context=ctx)
    pub = node.create_publisher(msg.Odometry, '/bench/wcost', qos.COMMAND_QOS)
    m = msg.Odometry()
    m.header.frame_id = 'world'
    out, children = {}, []
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    try:
        for k in range(max_readers + 1):
            if k:
                child = subprocess.Popen(
                    [
                        sys.executable,
                        os.path.abspath(__file__),
                        '--reader',
                        '--domain',
                        str(domain),
                    ],
                    stdout=subprocess.PIPE,
                    text=True,
                    env=env,
                )
                children.append(child)
                if child.stdout.readline().strip() != 'ready':
                    raise RuntimeError('reader process did not start')
                _wait_match(lambda: pub.get_subscription_count() >= k)
                time.sleep(0.3)
            times = []
            for _ in range(n):
                t0 = time.perf_counter()
                pub.publish(m)
                times.append(time.perf_counter() - t0)
                time.sleep(period_s)
            out[k] = statistics.median(times[n // 5:]) * 1e6
    finally:
        for child in children:
            child.terminate()
        for child in children:
            try:
                child.wait(timeout=10)
            except subprocess.TimeoutExpired:
                child.kill()
        node.destroy_node()
        ros.shutdown(context=ctx)
    return out


def runtime_client(domain, n, warmup):
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    from rov_msgs_py import msg, qos, ros

    ctx = ros.context.Context()
    ros.init(args=[], context=ctx)
    node = ros.create_node('bench_client', context=ctx)
    got = []
    sub = node.create_subscription(msg.Odometry, '/bench/pong', got.append, qos.COMMAND_QOS)
    pub = node.create_publisher(msg.Odometry, '/bench/ping', qos.COMMAND_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    _wait_match(lambda: pub.get_subscription_count() > 0 and sub.get_publisher_count() > 0)
    time.sleep(0.5)
    m = msg.Odometry()
    m.header.frame_id = 'world'
    m.child_frame_id = 'base_link'
    rtts = []
    for i in range(n + warmup):
        m.header.stamp.sec = i
        t0 = time.perf_counter()
        pub.publish(m)
        while not any(x.header.stamp.sec == i for x in got):
            ex.spin_once(timeout_sec=2.0)
        if i >= warmup:
            rtts.append(time.perf_counter() - t0)
        got.clear()
    m.header.frame_id = 'quit'
    pub.publish(m)
    time.sleep(0.2)
    node.destroy_node()
    ros.shutdown(context=ctx)
    return rtts


def inprocess_cost(domain, n, idle_subscriptions=0):
    """
    Best-of-5 mean publish -> callback time in one executor.

    ``idle_subscriptions`` more subscriptions (on topics nobody publishes) measure the
    executor's cost per ready check.
    """
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    from rov_msgs_py import msg, qos, ros

    ctx = ros.context.Context()
    ros.init(args=[], context=ctx)
    a = ros.create_node('bench_pub', context=ctx)
    b = ros.create_node('bench_sub', context=ctx)
    count = [0]

    def cb(m):
        count[0] += 1

    b.create_subscription(msg.Odometry, '/bench/inproc', cb, qos.COMMAND_QOS)
    for i in range(idle_subscriptions):
        b.create_subscription(msg.Float64MultiArray, f'/bench/idle{i}', cb, qos.COMMAND_QOS)
    pub = a.create_publisher(msg.Odometry, '/bench/inproc', qos.COMMAND_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(a)
    ex.add_node(b)
    m = msg.Odometry()
    m.header.frame_id = 'world'
    for _ in range(1000):
        pub.publish(m)
        ex.spin_once(timeout_sec=1.0)
    best = None
    for _rep in range(5):
        count[0] = 0
        t0 = time.perf_counter()
        for _ in range(n):
            pub.publish(m)
            ex.spin_once(timeout_sec=1.0)
        dt = (time.perf_counter() - t0) / n
        if count[0] != n:
            raise RuntimeError(f'in-process: {count[0]} callbacks for {n} messages')
        best = dt if best is None else min(best, dt)
    a.destroy_node()
    b.destroy_node()
    ros.shutdown(context=ctx)
    return best


def _wait_match(pred, timeout=20.0):
    end = time.monotonic() + timeout
    while not pred():
        if time.monotonic() > end:
            raise RuntimeError('endpoints did not match (discovery failed)')
        time.sleep(0.01)


def _pct(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def _run_pair(kind, domain, n, warmup):
    child = subprocess.Popen(
        [sys.executable, os.path.abspath(__file__), '--echo', kind, '--domain', str(domain)],
        stdout=subprocess.PIPE,
        text=True,
        env=dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST'),
    )
    try:
        if child.stdout.readline().strip() != 'ready':
            raise RuntimeError(f'{kind} echo did not start')
        rtts = (raw_client if kind == 'raw' else runtime_client)(domain, n, warmup)
        child.wait(timeout=20)
    finally:
        if child.poll() is None:
            child.kill()
    return rtts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--n', type=int, default=2000, help='round trips per variant')
    ap.add_argument('--warmup', type=int, default=200)
    ap.add_argument('--inproc-n', type=int, default=20000)
    ap.add_argument(
        '--inproc-idle',
        type=int,
        default=30,
        help='idle subscriptions in the second in-process variant (the graph has ~30)',
    )
    ap.add_argument('--domain', type=int, default=None)
    ap.add_argument(
        '--write-cost',
        type=int,
        default=0,
        metavar='N',
        help='also time publish() against 0..N reader processes',
    )
    ap.add_argument('--echo', choices=['raw', 'runtime'], help=argparse.SUPPRESS)
    ap.add_argument('--reader', action='store_true', help=argparse.SUPPRESS)
    ap.add_argument('--json', help='write the numbers to this file')
    args = ap.parse_args(argv)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    domain = args.domain if args.domain is not None else 100 + os.getpid() % 100
    if args.echo == 'raw':
        return raw_echo(domain)
    if args.echo == 'runtime':
        return runtime_echo(domain)
    if args.reader:
        return runtime_reader(domain)
    # raw and runtime alternate in one run, each in its own domain pair, so drift hits both
    results = {}
    for kind, dom in (('raw', domain), ('runtime', domain + 1)):
        rtts = _run_pair(kind, dom, args.n, args.warmup)
        results[kind] = {
            'p50_ms': statistics.median(rtts) * 1e3,
            'p99_ms': _pct(rtts, 0.99) * 1e3,
            'mean_ms': statistics.fmean(rtts) * 1e3,
            'n': len(rtts),
        }
    results['runtime_over_raw_p50'] = results['runtime']['p50_ms'] / results['raw']['p50_ms']
    results['inprocess_us_per_msg'] = inprocess_cost(domain + 2, args.inproc_n) * 1e6
    results['inprocess_idle_subs'] = args.inproc_idle
    results['inprocess_us_per_msg_with_idle'] = (
        inprocess_cost(domain + 3, args.inproc_n, args.inproc_idle) * 1e6
    )
    print(f'Odometry round trip, 2 processes, loopback ({args.n} after {args.warmup} warm-up):')
    for kind in ('raw', 'runtime'):
        r = results[kind]
        print(
            f'  {kind:8s} p50 {r["p50_ms"]:.3f} ms   p99 {r["p99_ms"]:.3f} ms   mean '
            f'{r["mean_ms"]:.3f} ms'
        )
    print(f'  runtime / raw (p50): {results["runtime_over_raw_p50"]:.2f}  (target <= 1.30)')
    print(
        f'in-process publish -> callback: {results["inprocess_us_per_msg"]:.1f} us/message '
        '(target < 30)'
    )
    print(
        f'  with {args.inproc_idle} idle subscriptions in the executor: '
        f'{results["inprocess_us_per_msg_with_idle"]:.1f} us/message'
    )
    if args.write_cost:
        results['publish_us_by_readers'] = write_cost(domain + 4, args.write_cost)
        print('reliable Odometry publish() (p50 wall time, 2 kHz) by number of reader processes:')
        for k, us in results['publish_us_by_readers'].items():
            print(f'  {k} readers: {us:6.1f} us')
    if args.json:
        with open(args.json, 'w') as f:
            json.dump(results, f, indent=2)
    return 0


if __name__ == '__main__':
    sys.exit(main())
