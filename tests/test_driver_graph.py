"""
The vehicle driver replacing the simulator.

Lab navigation (NED) -> driver -> controller (realtime, wall time) -> driver -> normalized thruster
outputs, in one executor; no /clock anywhere.
"""

import math

import numpy as np
from rov_control.controller_node import ControllerNode
from rov_driver.vehicle_driver_node import VehicleDriverNode
from rov_msgs_py import msg, qos, ros
from rov_msgs_py.topics import THRUSTER_CMD

OUT = '/rov/thrusters/normalized'


def test_driver_and_realtime_controller_close_the_loop_on_wall_time(context, spin_until, spin_for):
    driver = VehicleDriverNode(
        context=context, cli_args=['--ros-args', '-p', 'nav_frame_convention:=ned']
    )
    controller = ControllerNode(
        context=context,
        cli_args=['--ros-args', '-p', 'mode:=realtime', '-p', 'odom_timeout_s:=0.3'],
    )
    lab = ros.create_node('lab_nav', context=context)
    out, cmds = [], []
    nav = lab.create_publisher(msg.Odometry, '/odometry/filtered', qos.COMMAND_QOS)
    lab.create_subscription(
        msg.Float64MultiArray, OUT, lambda m: out.append(list(m.data)), qos.COMMAND_QOS
    )
    lab.create_subscription(
        msg.Float64MultiArray, THRUSTER_CMD, lambda m: cmds.append(list(m.data)), qos.COMMAND_QOS
    )
    publishing = [True]

    def publish_nav():
        if not publishing[0]:
            return
        m = msg.Odometry()
        m.header.stamp = lab.get_clock().now().to_msg()
        m.pose.pose.position.x, m.pose.pose.position.y = 0.0, 27.0  # NED: 27 m east = world x 27 m
        m.pose.pose.orientation.w = 1.0  # heading north = psi pi/2
        nav.publish(m)

    lab.create_timer(0.01, publish_nav)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    for n in (driver, controller, lab):
        ex.add_node(n)
    try:
        # the driver maps each command when its own callback runs: wait for it too, not only the
        # controller
        assert spin_until(
            ex,
            lambda: (
                controller.steps >= 20
                and driver.odom_forwarded >= 20
                and driver.outputs_published >= 20
            ),
            timeout=15.0,
        )
        assert driver.rejected_odometry == 0
        u = np.array(cmds[-1])
        assert np.all(np.isfinite(u)) and np.any(
            np.abs(u) > 50.0
        )  # the vehicle is off the reference
        spin_for(ex, 0.1)
        y = np.array(out[-1])
        assert np.all(np.abs(y) <= 1.0)
        big = np.abs(np.array(cmds[-1])) > 50.0
        assert np.all(
            np.sign(y[big]) == np.sign(np.array(cmds[-1])[big])
        )  # direction +1 on every thruster
        _, x1, _ = controller.step.latest
        assert x1[:2].tolist() == [27.0, 0.0] and math.isclose(x1[2], math.pi / 2)
        # navigation stops: the controller zeroes its command (stale odometry), the driver forwards
        # neutral
        publishing[0] = False
        assert spin_until(
            ex, lambda: controller.zero_thrust_steps >= 3 and out[-1] == [0.0] * 4, timeout=5.0
        )
        assert lab.count_publishers('/clock') == 0
    finally:
        ex.shutdown()
        for n in (driver, controller, lab):
            n.destroy_node()
