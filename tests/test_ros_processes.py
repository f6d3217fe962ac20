"""
Two processes exchange messages through the embedded runtime.

Two processes exchange messages through the embedded runtime (real DDS over loopback), and
backend selection from the environment.
"""

import os
import subprocess
import sys
import textwrap
import time

import pytest
from rov_msgs_py import convert, msg, qos, ros

dds_only = pytest.mark.skipif(ros.BACKEND != 'dds', reason='embedded runtime test')

ECHO = textwrap.dedent("""
    import sys
    from rov_msgs_py import ros, msg, qos
    ros.init(args=sys.argv)
    node = ros.create_node('echo')
    count = node.declare_parameter('count', 3).value
    pub = node.create_publisher(msg.Odometry, 'pong', qos.COMMAND_QOS)
    seen = []
    def on_ping(m):
        # DDS discovery is asymmetric: answer only once our pong writer has matched the caller's
        # reader
        if pub.get_subscription_count() == 0:
            return
        m.child_frame_id = 'echoed'
        pub.publish(m)
        seen.append(1)
    node.create_subscription(msg.Odometry, 'ping', on_ping, qos.COMMAND_QOS)
    print('ready', flush=True)
    try:
        while ros.ok() and len(seen) < count:
            ros.spin_once(node, timeout_sec=0.5)
        # let the last reply be acknowledged before leaving
        pub.wait_for_all_acked(ros.Duration(seconds=2))
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        ros.try_shutdown()
""")


def _env():
    env = dict(os.environ)
    env['PYTHONUNBUFFERED'] = '1'
    return env


@dds_only
def test_two_processes_exchange_odometry(context, spin_until):
    proc = subprocess.Popen(
        [sys.executable, '-c', ECHO, '--ros-args', '-p', 'count:=3', '-r', '__ns:=/peer'],
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == 'ready'
        node = ros.create_node('caller', context=context)
        got = []
        sub = node.create_subscription(msg.Odometry, '/peer/pong', got.append, qos.COMMAND_QOS)
        pub = node.create_publisher(msg.Odometry, '/peer/ping', qos.COMMAND_QOS)
        ex = ros.executors.SingleThreadedExecutor(context=context)
        ex.add_node(node)
        # discovery both ways: the peer reads our pings, and its pong writer has matched our reader
        assert spin_until(
            ex,
            lambda: pub.get_subscription_count() == 1 and sub.get_publisher_count() == 1,
            timeout=20,
        ), 'no discovery'
        sent = 0
        deadline = time.monotonic() + 20
        while len(got) < 3 and time.monotonic() < deadline:  # ping until three answers came back
            pub.publish(
                convert.state_to_odometry(0.5 * sent, [float(sent), -1.0, 0.25], [0.5, 0.0, -0.1])
            )
            sent += 1
            spin_until(ex, lambda: len(got) >= 3, timeout=0.1)
        assert len(got) == 3
        for m in got:
            t, x1, x2 = convert.odometry_to_state(m)
            i = round(t / 0.5)
            assert m.child_frame_id == 'echoed' and t == 0.5 * i and x1[0] == float(i)
            assert abs(x1[2] - 0.25) < 1e-12 and abs(x2[0] - 0.5) < 1e-12
        assert proc.wait(timeout=20) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        out, err = proc.communicate(timeout=10)
    assert 'Traceback' not in err, err


@dds_only
def test_sigint_stops_a_spinning_node_cleanly():
    code = textwrap.dedent("""
        from rov_msgs_py import ros
        ros.init()
        node = ros.create_node('sleeper')
        def started():
            print('spinning', flush=True)
            timer.cancel()
        timer = node.create_timer(0.01, started)
        try:
            ros.spin(node)
            print('stopped spin returned', flush=True)   # shut down between two waits
        except (KeyboardInterrupt, ros.ExternalShutdownException) as e:
            print('stopped', type(e).__name__, flush=True)
        finally:
            node.destroy_node()
            ros.try_shutdown()
    """)
    import signal

    proc = subprocess.Popen(
        [sys.executable, '-c', code],
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == 'spinning'
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=15)
        assert proc.returncode == 0, err
        assert 'stopped KeyboardInterrupt' in out
        proc2 = subprocess.Popen(
            [sys.executable, '-c', code],
            env=_env(),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert proc2.stdout.readline().strip() == 'spinning'
        proc2.send_signal(signal.SIGTERM)
        out, err = proc2.communicate(timeout=15)
        assert proc2.returncode == 0, err
        # the context is shut down: spin raises ExternalShutdownException if it was waiting, or
        # returns when it next checks ok() (rclpy behaves the same)
        assert 'stopped ExternalShutdownException' in out or 'stopped spin returned' in out, out
    finally:
        if proc.poll() is None:
            proc.kill()


def test_backend_selection():
    code = 'from rov_msgs_py import ros, msg; print(ros.BACKEND, msg.Odometry.__name__)'
    env = _env()
    env['ROV_ROS_BACKEND'] = 'dds'
    out = subprocess.run(
        [sys.executable, '-c', code], env=env, capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0 and out.stdout.split() == ['dds', 'Odometry'], out.stderr
    try:
        import rclpy  # noqa: F401

        have_rclpy = True
    except ImportError:
        have_rclpy = False
    env['ROV_ROS_BACKEND'] = 'rclpy'
    out = subprocess.run(
        [sys.executable, '-c', code], env=env, capture_output=True, text=True, timeout=60
    )
    if have_rclpy:
        assert out.stdout.split() == ['rclpy', 'Odometry']
    else:
        assert out.returncode != 0
        last = out.stderr.strip().splitlines()[-1]
        assert 'ROV_ROS_BACKEND=rclpy' in last and 'rclpy cannot be imported' in last
    env['ROV_ROS_BACKEND'] = 'bogus'
    out = subprocess.run(
        [sys.executable, '-c', code], env=env, capture_output=True, text=True, timeout=60
    )
    assert out.returncode != 0 and 'expected auto, rclpy or dds' in out.stderr


def test_discovery_range_configuration():
    from rclpy_cyclonedds import dds

    pytest.importorskip('cyclonedds')
    assert dds.discovery_settings({}) == ('SUBNET', [])
    assert dds.discovery_settings({'ROS_LOCALHOST_ONLY': '1'}) == ('LOCALHOST', [])
    assert (
        dds.discovery_settings(
            {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'off', 'ROS_LOCALHOST_ONLY': '1'}
        )[0]
        == 'OFF'
    )
    assert dds.discovery_settings({'ROS_STATIC_PEERS': 'peer-a.example; peer-b.example'}) == (
        'SUBNET',
        ['peer-a.example', 'peer-b.example'],
    )
    with pytest.raises(ValueError, match='LOCALHOST, SUBNET, OFF'):
        dds.discovery_settings({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'galaxy'})
    assert dds.cyclone_config('SUBNET', []) is None  # Cyclone's defaults (multicast)
    local = dds.cyclone_config('LOCALHOST', [])
    assert (
        '127.0.0.1' in local
        and '<AllowMulticast>false</AllowMulticast>' in local
        and '<Peer ' in local
    )
    off = dds.cyclone_config('OFF', [])
    assert '<AllowMulticast>false</AllowMulticast>' in off and '<Peer ' not in off
    assert dds.ros_topic_to_dds('/rov/odom') == 'rt/rov/odom'


def test_transient_local_late_joiner_in_another_context_gets_the_publishers_depth(
    context, make_context, spin_until, spin_for
):
    """
    As rmw_cyclonedds_cpp (durability service history = the history QoS).

    a late-joining transient-local subscription gets the publisher's last `depth` samples
    through DDS.
    """
    latched = ros.QoSProfile(
        depth=3,
        reliability=ros.ReliabilityPolicy.RELIABLE,
        durability=ros.DurabilityPolicy.TRANSIENT_LOCAL,
    )
    a = ros.create_node('latched_pub', context=context)
    pub = a.create_publisher(msg.String, '/latched_remote', latched)
    for i in range(5):
        pub.publish(msg.String(data=str(i)))
    other = make_context()
    b = ros.create_node('late_sub', context=other)
    got = []
    b.create_subscription(msg.String, '/latched_remote', got.append, latched)
    ex = ros.executors.SingleThreadedExecutor(context=other)
    ex.add_node(b)
    assert spin_until(ex, lambda: len(got) == 3, timeout=10.0)
    spin_for(ex, 0.2)
    assert [m.data for m in got] == ['2', '3', '4']
