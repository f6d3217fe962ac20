"""
Wire format: a raw cyclonedds participant exchanges Odometry with a runtime node.

Wire format: a raw cyclonedds participant written here (not through rov_msgs_py), with ROS 2's
topic and type names and its own definition of nav_msgs/Odometry, exchanges Odometry with a
runtime node in both directions, every field checked.
"""

import json
import os
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
from rov_msgs_py import msg, qos, ros

pytestmark = pytest.mark.skipif(ros.BACKEND != 'dds', reason='embedded runtime test')

RAW_PEER = textwrap.dedent("""
    import json, os, sys, time
    from dataclasses import dataclass, field
    from cyclonedds.core import Policy, Qos
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl import types as t
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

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
    class TwistWithCovariance(IdlStruct,
                              typename='geometry_msgs::msg::dds_::TwistWithCovariance_'):
        twist: Twist = field(default_factory=Twist)
        covariance: t.array[t.float64, 36] = field(default_factory=lambda: [0.0] * 36)
    @dataclass
    class Odometry(IdlStruct, typename='nav_msgs::msg::dds_::Odometry_'):
        header: Header = field(default_factory=Header)
        child_frame_id: str = ''
        pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
        twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)

    domain = int(os.environ['ROS_DOMAIN_ID'])
    # loopback-only discovery, as ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (keep the Domain object
    # alive: a collected Domain is deleted and the participant would get Cyclone's defaults)
    the_domain = Domain(domain, '<CycloneDDS><Domain Id="any"><General><Interfaces>'
                   '<NetworkInterface address="127.0.0.1"/>'
                   '</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>'
                   '<ParticipantIndex>auto</ParticipantIndex>'
                   '<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>'
                   '<Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>')
    dp = DomainParticipant(domain)
    qos = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.Durability.Volatile,
              Policy.History.KeepLast(10))
    reader = DataReader(dp, Topic(dp, 'rt/wire/to_raw', Odometry), qos)
    writer = DataWriter(dp, Topic(dp, 'rt/wire/from_raw', Odometry), qos)
    print('ready', flush=True)
    end = time.monotonic() + 30
    reported = False
    while time.monotonic() < end:
        for s in reader.take(N=10):
            if not reported:
                print(json.dumps({'frame_id': s.header.frame_id, 'child': s.child_frame_id,
                                  'sec': s.header.stamp.sec, 'nanosec': s.header.stamp.nanosec,
                                  'pos': [s.pose.pose.position.x, s.pose.pose.position.y,
                                          s.pose.pose.position.z],
                                  'quat': [s.pose.pose.orientation.x, s.pose.pose.orientation.y,
                                           s.pose.pose.orientation.z, s.pose.pose.orientation.w],
                                  'pcov': list(s.pose.covariance),
                                  'tcov': list(s.twist.covariance),
                                  'lin': [s.twist.twist.linear.x, s.twist.twist.linear.y,
                                          s.twist.twist.linear.z],
                                  'ang': [s.twist.twist.angular.x, s.twist.twist.angular.y,
                                          s.twist.twist.angular.z]}), flush=True)
                reported = True
            if writer.get_publication_matched_status().current_count == 0:
                continue
            reply = Odometry(child_frame_id='raw_child')
            reply.header.stamp.sec = 1700000000
            reply.header.stamp.nanosec = 999999999
            reply.header.frame_id = 'raw_world'
            reply.pose.pose.position = Point(x=-1.25, y=2.5e-300, z=1e300)
            reply.pose.pose.orientation = Quaternion(x=0.0, y=0.0, z=0.6, w=0.8)
            reply.pose.covariance = [float(i) / 7.0 for i in range(36)]
            reply.twist.twist.linear = Vector3(x=0.1, y=-0.2, z=0.3)
            reply.twist.twist.angular = Vector3(x=-0.0, y=float('inf'), z=-3.5)
            reply.twist.covariance = [-float(i) for i in range(36)]
            writer.write(reply)
        time.sleep(0.01)
""")


def _sent():
    m = msg.Odometry()
    m.header.stamp.sec = 42
    m.header.stamp.nanosec = 123456789
    m.header.frame_id = 'world'
    m.child_frame_id = 'base_link'
    m.pose.pose.position.x = 1.0 / 3.0
    m.pose.pose.position.y = -2.0
    m.pose.pose.position.z = 5e-324
    m.pose.pose.orientation.z = 0.38268343236508984
    m.pose.pose.orientation.w = 0.9238795325112867
    m.pose.covariance = np.arange(36, dtype=float) * 0.5
    m.twist.twist.linear.x = 0.75
    m.twist.twist.angular.z = -0.125
    m.twist.covariance = np.linspace(-1.0, 1.0, 36)
    return m


def test_raw_cyclonedds_peer_exchanges_odometry_both_ways(context, spin_until):
    proc = subprocess.Popen(
        [sys.executable, '-c', RAW_PEER],
        env=dict(os.environ),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == 'ready'
        node = ros.create_node('wire', context=context)
        got = []
        sub = node.create_subscription(msg.Odometry, '/wire/from_raw', got.append, qos.COMMAND_QOS)
        pub = node.create_publisher(msg.Odometry, '/wire/to_raw', qos.COMMAND_QOS)
        ex = ros.executors.SingleThreadedExecutor(context=context)
        ex.add_node(node)
        sent = _sent()
        deadline = time.monotonic() + 20
        while not got and time.monotonic() < deadline:
            if pub.get_subscription_count():
                pub.publish(sent)
            spin_until(ex, lambda: got, timeout=0.1)
        assert got, 'no reply from the raw cyclonedds peer'
        assert sub.get_publisher_count() == 1
        # raw -> runtime: every field
        r = got[0]
        assert isinstance(r, msg.Odometry)
        assert (r.header.stamp.sec, r.header.stamp.nanosec, r.header.frame_id) == (
            1700000000,
            999999999,
            'raw_world',
        )
        assert r.child_frame_id == 'raw_child'
        p, q = r.pose.pose.position, r.pose.pose.orientation
        assert (p.x, p.y, p.z) == (-1.25, 2.5e-300, 1e300)
        assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.6, 0.8)
        assert r.pose.covariance.tolist() == [float(i) / 7.0 for i in range(36)]
        lin, ang = r.twist.twist.linear, r.twist.twist.angular
        assert (lin.x, lin.y, lin.z) == (0.1, -0.2, 0.3)
        assert (ang.y, ang.z) == (float('inf'), -3.5) and str(ang.x) == '-0.0'
        assert r.twist.covariance.tolist() == [-float(i) for i in range(36)]
        # runtime -> raw: every field, as the raw peer decoded it
        seen = json.loads(proc.stdout.readline())
        assert seen['frame_id'] == 'world' and seen['child'] == 'base_link'
        assert (seen['sec'], seen['nanosec']) == (42, 123456789)
        assert seen['pos'] == [1.0 / 3.0, -2.0, 5e-324]
        assert seen['quat'] == [0.0, 0.0, 0.38268343236508984, 0.9238795325112867]
        assert seen['pcov'] == sent.pose.covariance.tolist()
        assert seen['tcov'] == sent.twist.covariance.tolist()
        assert seen['lin'] == [0.75, 0.0, 0.0] and seen['ang'] == [0.0, 0.0, -0.125]
    finally:
        proc.kill()
        _out, err = proc.communicate(timeout=10)
    assert 'Traceback' not in err, err


def test_inprocess_raw_participant_reads_runtime_bytes(context, spin_until, ros_domain):
    """Same exchange with a raw participant in this process (its cyclonedds codec decodes ours)."""
    from dataclasses import dataclass

    from cyclonedds.core import Policy, Qos
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.idl import IdlStruct
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    @dataclass
    class String(IdlStruct, typename='std_msgs::msg::dds_::String_'):
        data: str = ''

    node = ros.create_node('wire2', context=context)
    got = []
    node.create_subscription(msg.String, '/chatter', got.append, 10)
    pub = node.create_publisher(msg.String, '/chatter_back', 10)
    dp = DomainParticipant(ros_domain)
    q = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)), Policy.History.KeepLast(10))
    w = DataWriter(dp, Topic(dp, 'rt/chatter', String), q)
    r = DataReader(dp, Topic(dp, 'rt/chatter_back', String), q)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(node)
    assert spin_until(
        ex,
        lambda: (
            w.get_publication_matched_status().current_count == 1
            and pub.get_subscription_count() == 1
        ),
    )
    w.write(String(data='raw → ros ✓'))
    assert spin_until(ex, lambda: got)
    assert got[0].data == 'raw → ros ✓'
    pub.publish(msg.String(data='ros → raw'))
    end = time.monotonic() + 5
    back = []
    while not back and time.monotonic() < end:
        back = r.take(N=1)
        time.sleep(0.005)
    assert back and back[0].data == 'ros → raw'
