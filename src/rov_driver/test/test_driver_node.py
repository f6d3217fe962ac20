"""
The vehicle driver node in-process with a peer node standing in for the lab.

The vehicle driver node in-process (one executor) with a peer node standing in for the lab's
navigation, the controller and the ESC interface: odometry conversion and gating, thrust mapping,
bad commands, the watchdog, neutral on shutdown, parameter validation; and the console script in a
subprocess.
"""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from rov_driver.vehicle_driver_node import VehicleDriverNode
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.topics import DIAGNOSTICS, ODOM, THRUSTER_CMD

NAV = '/odometry/filtered'
OUT = '/rov/thrusters/normalized'


def nav_msg(t, position=(0.0, 0.0, 0.0), yaw=0.0, linear=(0.0, 0.0, 0.0), yaw_rate=0.0):
    m = msg.Odometry()
    m.header.stamp = convert.sec_to_stamp(t)
    m.header.frame_id = 'odom'
    m.child_frame_id = 'base_link'
    m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = (
        float(v) for v in position
    )
    m.pose.pose.orientation = convert.yaw_to_quaternion(yaw)
    m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z = (
        float(v) for v in linear
    )
    m.twist.twist.angular.z = float(yaw_rate)
    return m


class Lab:
    """
    The driver plus a peer.

    Navigation publisher (reliable, as robot_localization), controller stand-in publishing
    /rov/thrusters/cmd, and subscribers to /rov/odom and the normalized outputs.
    """

    def __init__(self, context, spin_until, spin_for, *params):
        args = ['--ros-args']
        for p in params:
            args += ['-p', p]
        self.driver = VehicleDriverNode(context=context, cli_args=args)
        self.peer = ros.create_node('lab_peer', context=context)
        self.odom, self.out = [], []
        self.nav = self.peer.create_publisher(msg.Odometry, NAV, qos.COMMAND_QOS)
        self.cmd = self.peer.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
        self.peer.create_subscription(msg.Odometry, ODOM, self.odom.append, qos.ODOM_QOS)
        self.peer.create_subscription(
            msg.Float64MultiArray, OUT, lambda m: self.out.append(list(m.data)), qos.COMMAND_QOS
        )
        self.ex = ros.executors.SingleThreadedExecutor(context=context)
        self.ex.add_node(self.driver)
        self.ex.add_node(self.peer)
        self.spin_until, self.spin_for = spin_until, spin_for
        assert spin_until(
            self.ex,
            lambda: (
                self.nav.get_subscription_count() >= 1
                and self.cmd.get_subscription_count() >= 1
                and len(self.out) >= 1
                and self.driver._odom_pub.get_subscription_count() >= 1
            ),
            timeout=10.0,
        )

    def now(self):
        return self.driver.get_clock().now().nanoseconds * 1e-9

    def send(self, values):
        self.cmd.publish(msg.Float64MultiArray(data=[float(v) for v in values]))

    def wait(self, predicate, timeout=5.0):
        return self.spin_until(self.ex, predicate, timeout=timeout)

    def close(self):
        self.ex.shutdown()
        if self.driver is not None:
            self.driver.destroy_node()
        self.peer.destroy_node()


@pytest.fixture
def make(context, spin_until, spin_for):
    made = []

    def factory(*params):
        lab = Lab(context, spin_until, spin_for, *params)
        made.append(lab)
        return lab

    yield factory
    for lab in made:
        lab.close()


def test_enu_odometry_is_forwarded_with_its_stamp_in_world_and_base_link(make):
    lab = make()
    t = lab.now()
    lab.nav.publish(nav_msg(t, (3.0, -4.0, -2.0), 0.8, (0.5, 0.1, 0.05), 0.02))
    assert lab.wait(lambda: len(lab.odom) >= 1)
    o = lab.odom[0]
    assert (o.header.stamp.sec, o.header.stamp.nanosec) == (
        convert.sec_to_stamp(t).sec,
        convert.sec_to_stamp(t).nanosec,
    )
    assert o.header.frame_id == 'world' and o.child_frame_id == 'base_link'
    assert (o.pose.pose.position.x, o.pose.pose.position.y, o.pose.pose.position.z) == (
        3.0,
        -4.0,
        0.0,
    )
    assert convert.quaternion_to_yaw(o.pose.pose.orientation) == pytest.approx(0.8)
    assert (o.twist.twist.linear.x, o.twist.twist.linear.y, o.twist.twist.angular.z) == (
        0.5,
        0.1,
        0.02,
    )


def test_ned_heading_north_with_starboard_sway_arrives_as_psi_half_pi_moving_east(make):
    lab = make('nav_frame_convention:=ned', 'world_origin.x_m:=1.0')
    t = lab.now()
    lab.nav.publish(
        nav_msg(t, (10.0, 3.0, 5.0), 0.0, (0.0, 0.5, 0.0), 0.1)
    )  # NED: north, starboard, CW turn
    assert lab.wait(lambda: len(lab.odom) >= 1)
    _, x1, x2 = convert.odometry_to_state(lab.odom[0])
    assert x1 == pytest.approx([3.0 - 1.0, 10.0, math.pi / 2])
    assert x2 == pytest.approx([0.5, 0.0, -0.1], abs=1e-12)
    assert lab.odom[0].twist.twist.linear.y == pytest.approx(-0.5)


def test_nan_out_of_order_and_stale_odometry_are_not_forwarded(make, spin_for):
    lab = make()
    t = lab.now()
    lab.nav.publish(nav_msg(t - 10.0, (3.0, 0.0, 0.0)))  # stale (10 s old)
    assert lab.wait(lambda: lab.driver.rejected_odometry == 1)
    lab.nav.publish(nav_msg(t, (1.0, 0.0, 0.0)))
    assert lab.wait(lambda: len(lab.odom) == 1)
    lab.nav.publish(nav_msg(t + 0.01, (math.nan, 0.0, 0.0)))
    lab.nav.publish(nav_msg(t + 0.02, yaw_rate=math.inf))
    lab.nav.publish(nav_msg(t - 0.01, (2.0, 0.0, 0.0)))  # older than the last forwarded
    bad_q = nav_msg(t + 0.04)
    bad_q.pose.pose.orientation.w = 0.0
    lab.nav.publish(bad_q)
    assert lab.wait(lambda: lab.driver.rejected_odometry == 5)
    spin_for(lab.ex, 0.2)
    assert len(lab.odom) == 1
    g = lab.driver.gate
    assert (
        g.rejected_non_finite,
        g.rejected_out_of_order,
        g.rejected_stale,
        lab.driver.rejected_quaternions,
    ) == (2, 1, 1, 1)
    lab.nav.publish(nav_msg(lab.now(), (4.0, 0.0, 0.0)))
    assert lab.wait(lambda: len(lab.odom) == 2)
    assert all(np.isfinite(convert.odometry_to_state(o)[1]).all() for o in lab.odom)
    assert lab.odom[1].pose.pose.position.x == 4.0


def test_thrust_command_is_mapped_through_the_curves_channels_and_signs(make):
    lab = make(
        'channel_count:=6',
        'thrusters.t1.channel:=5',
        'thrusters.t1.direction:=-1',
        'thrusters.t3.channel:=4',
        'command_timeout_s:=5.0',
    )
    lab.send(
        [875.0, -560.0, 35.0, 5.0]
    )  # table points of the bundled sqrt curve; 5 N is in the deadband
    assert lab.wait(lambda: any(v != [0.0] * 6 for v in lab.out))
    got = [v for v in lab.out if v != [0.0] * 6][0]
    np.testing.assert_allclose(got, [0.0, -0.4, 0.0, 0.0, 0.1, -0.5])
    lab.send([4000.0, 0.0, 0.0, 0.0])  # beyond the table: clamped and counted
    assert lab.wait(lambda: lab.out[-1][5] == -1.0)
    assert lab.driver.thruster_map.clamped_commands == 1


def test_bad_command_keeps_the_last_good_output_until_the_watchdog(make, spin_for):
    lab = make('command_timeout_s:=0.8')
    lab.send([875.0, 875.0, 875.0, 875.0])
    assert lab.wait(lambda: lab.out and lab.out[-1] == [0.5] * 4)
    neutral_before = lab.driver.neutral_published
    lab.out.clear()
    for bad in ([1.0, 2.0, 3.0], [1.0] * 5, [math.nan, 0.0, 0.0, 0.0], []):
        lab.send(bad)
    assert lab.wait(lambda: lab.driver.rejected_commands == 4)
    spin_for(lab.ex, 0.3)
    assert (
        lab.out == [] and lab.driver.neutral_published == neutral_before
    )  # no neutral on a bad message
    assert lab.driver.step.last_output.tolist() == [0.5] * 4
    assert lab.wait(
        lambda: lab.out and lab.out[-1] == [0.0] * 4, timeout=3.0
    )  # then the watchdog fires


def test_watchdog_publishes_neutral_after_the_timeout_and_recovers(make, spin_for):
    lab = make()  # command_timeout_s 0.25 s, output_rate_hz 50 Hz
    assert lab.out[0] == [0.0] * 4  # neutral before any command
    lab.send([140.0, 140.0, 140.0, 140.0])
    assert lab.wait(lambda: lab.out[-1] == [0.2] * 4)
    sent = time.monotonic()
    assert lab.wait(lambda: lab.out[-1] == [0.0] * 4, timeout=3.0)
    assert time.monotonic() - sent >= 0.25
    lab.out.clear()
    spin_for(lab.ex, 0.5)
    assert len(lab.out) >= 5 and all(v == [0.0] * 4 for v in lab.out)  # neutral keeps coming
    assert lab.driver.watchdog.expirations == 1
    lab.send([-140.0, 0.0, 0.0, 0.0])
    assert lab.wait(lambda: lab.out[-1] == [-0.2, 0.0, 0.0, 0.0])
    assert not lab.driver.watchdog.expired(time.monotonic())


def test_destroy_node_publishes_neutral(make):
    lab = make('command_timeout_s:=10.0')
    lab.send([560.0, 0.0, 0.0, 0.0])
    assert lab.wait(lambda: lab.out[-1] == [0.4, 0.0, 0.0, 0.0])
    lab.ex.remove_node(lab.driver)
    lab.driver.destroy_node()
    lab.driver = None
    assert lab.wait(lambda: lab.out[-1] == [0.0] * 4)


def test_driver_publishes_neither_clock_nor_truth(make):
    lab = make()
    topics = {p.topic_name for p in lab.driver.publishers}
    assert topics == {ODOM, OUT, DIAGNOSTICS} | (topics & {'/rosout', '/parameter_events'})
    assert (
        lab.peer.count_publishers('/clock') == 0
        and lab.peer.count_publishers('/rov/sim/truth') == 0
    )


@pytest.mark.parametrize(
    'override, text',
    [
        ('nav_frame_convention:=nwu', 'nav_frame_convention'),
        ('thrusters.t2.channel:=3', 'duplicate channels'),
        ('thrusters.t4.channel:=7', 'out of range 0..3'),
        (
            'thrusters.t3.curve_command:=[-1.0, -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, '
            '-0.1, 0.0, '
            '0.1, 0.2, 0.3, 0.4, 0.6, 0.5, 0.7, 0.8, 0.9, 1.0]',
            'thrusters.t3: curve_command is not strictly increasing',
        ),
        ('thruster_output_topic:=/rov/odom', 'contract topic'),
    ],
)
def test_bad_parameters_raise_a_clear_error(context, override, text):
    with pytest.raises(ValueError, match=text):
        VehicleDriverNode(context=context, cli_args=['--ros-args', '-p', override])


@pytest.mark.parametrize(
    'override',
    [
        'thrusters.t1.direction:=2',
        'thrusters.t1.direction:=0',
        'command_timeout_s:=0.0',
        'output_rate_hz:=0.0',
        'max_odom_age_s:=-1.0',
        'channel_count:=0',
        'thrusters.t2.deadband_n:=-5.0',
    ],
)
def test_a_parameter_outside_its_descriptor_range_is_refused(context, override):
    with pytest.raises(ros.InvalidParameterValueException, match=override.split(':=')[0]):
        VehicleDriverNode(context=context, cli_args=['--ros-args', '-p', override])


def driver_process(*params):
    args = [sys.executable, '-m', 'rov_driver.vehicle_driver_node', '--ros-args']
    for p in params:
        args += ['-p', p]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_console_script_reports_bad_parameters_without_traceback():
    proc = driver_process('thrusters.t2.channel:=0')
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert 'duplicate channels' in out + err and 'Traceback' not in out + err


def test_sigterm_sends_neutral_and_exits_zero(context, spin_until):
    peer = ros.create_node('esc_interface', context=context)
    out = []
    peer.create_subscription(
        msg.Float64MultiArray, OUT, lambda m: out.append(list(m.data)), qos.COMMAND_QOS
    )
    cmd = peer.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(peer)
    proc = driver_process('command_timeout_s:=30.0')
    try:
        assert spin_until(ex, lambda: cmd.get_subscription_count() >= 1 and out, timeout=30.0)
        cmd.publish(msg.Float64MultiArray(data=[875.0, 0.0, 0.0, 0.0]))
        assert spin_until(ex, lambda: out[-1] == [0.5, 0.0, 0.0, 0.0], timeout=10.0)
        proc.send_signal(signal.SIGTERM)
        assert spin_until(ex, lambda: out[-1] == [0.0] * 4, timeout=10.0)
        assert proc.wait(timeout=20) == 0
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()
        ex.shutdown()
        peer.destroy_node()
