"""
The controller's capability report in-process: latched at start, a new one on a W_hat change.

The numbers themselves are test_control_capability.py's subject (against LPs); here: the
topic, its QoS (a late joiner gets the report in force, and only that one) and when it changes.
"""

import numpy as np
import pytest
from rov_control.capability import CapabilityReport
from rov_control.controller_node import ControllerNode
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.topics import CAPABILITY, CAPABILITY_STATUS, FDD_COMMAND, FDD_COMMAND_LAYOUT, ODOM


def command(w):
    return convert.array_msg([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, *w], FDD_COMMAND_LAYOUT)


def level(status):
    return bytes(status.level)


def test_the_capability_report_is_latched_at_start_and_follows_w_hat(context, spin_until):
    controller = ControllerNode(context=context, cli_args=['--ros-args', '-p', 'mode:=realtime'])
    stand_in = ros.create_node('supervisor_stand_in', context=context)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(controller)
    ex.add_node(stand_in)
    nodes = [stand_in]

    def late_joiner(name):
        """Return the reports a node subscribing now gets (a mission layer joining late)."""
        got = []
        node = ros.create_node(name, context=context)
        node.create_subscription(msg.DiagnosticArray, CAPABILITY, got.append, qos.CAPABILITY_QOS)
        ex.add_node(node)
        nodes.append(node)
        return got

    commands = stand_in.create_publisher(msg.Float64MultiArray, FDD_COMMAND, qos.FDD_COMMAND_QOS)
    odom = stand_in.create_publisher(msg.Odometry, ODOM, qos.ODOM_QOS)

    def apply(w):
        """Send a command with W_hat w and the odometry sample whose step applies it."""
        commands.publish(command(w))
        assert spin_until(ex, lambda: controller.schedule.in_force is not None, timeout=5.0)
        assert spin_until(ex, lambda: controller.schedule.in_force.w_hat == tuple(w), timeout=5.0)
        s = controller.core.reference.sample(0.0)
        now = controller.get_clock().now().nanoseconds * 1e-9
        odom.publish(convert.state_to_odometry(now, s.pos, s.vel))

    try:
        first = late_joiner('mission_layer')
        assert spin_until(ex, lambda: first, timeout=10.0)
        assert len(first) == 1
        (st,) = first[0].status
        assert st.name == CAPABILITY_STATUS
        healthy = CapabilityReport.from_key_values({kv.key: kv.value for kv in st.values})
        assert healthy.w_hat == (1.0, 1.0, 1.0, 1.0) and healthy.rank == 3
        np.testing.assert_allclose(healthy.ratios, 1.0)
        # holding station takes a few percent; the paper's ellipse (controller.yaml's reference)
        # asks 2.6 % more than even the healthy vehicle has at its peak (t = 45 s: X 8.65 kN,
        # Y 1.51 kN; the allocation leaves 185 N unattained there): WARN, not OK
        assert healthy.compensation.inside and 0.0 < healthy.compensation.utilisation < 0.1
        assert not healthy.peak_demand.inside
        assert healthy.peak_demand.utilisation == pytest.approx(1.026, abs=0.005)
        assert level(st) == bytes(msg.DiagnosticStatus.WARN)

        assert spin_until(ex, lambda: odom.get_subscription_count() >= 1, timeout=10.0)
        apply((1.0, 1.0, 0.7, 1.0))
        assert spin_until(ex, lambda: len(first) == 2, timeout=5.0)
        (st,) = first[1].status
        degraded = CapabilityReport.from_key_values({kv.key: kv.value for kv in st.values})
        assert level(st) == bytes(msg.DiagnosticStatus.WARN)
        assert degraded.w_hat == (1.0, 1.0, 0.7, 1.0)
        np.testing.assert_allclose(degraded.ratios, 0.85, rtol=1e-9)  # (3 + 0.7) / 4 per axis
        assert degraded.peak_demand.utilisation > healthy.peak_demand.utilisation

        apply((0.0, 1.0, 1.0, 0.0))  # two lost: rank 2, the mission cannot go on
        assert spin_until(ex, lambda: len(first) == 3, timeout=5.0)
        (st,) = first[2].status
        lost = CapabilityReport.from_key_values({kv.key: kv.value for kv in st.values})
        assert level(st) == bytes(msg.DiagnosticStatus.ERROR) and lost.rank == 2
        assert not lost.peak_demand.inside and not lost.compensation.inside

        late = late_joiner('late_mission_layer')  # gets the report in force, only that one
        assert spin_until(ex, lambda: late, timeout=10.0)
        ex.spin_once(timeout_sec=0.2)
        assert len(late) == 1
        assert {kv.key: kv.value for kv in late[0].status[0].values}['w_hat'] == (
            '0.0,1.0,1.0,0.0'
        )
        apply((0.0, 1.0, 1.0, 0.0))  # the same W_hat again: no new report
        ex.spin_once(timeout_sec=0.2)
        assert len(first) == 3
    finally:
        ex.shutdown()
        controller.destroy_node()
        for n in nodes:
            n.destroy_node()


@pytest.mark.parametrize(
    'name, value',
    [('capability.membership_tolerance', '-1.0'), ('capability.mission_samples', '0')],
)
def test_capability_parameters_out_of_range_are_refused(context, name, value):
    with pytest.raises(ros.InvalidParameterValueException):
        ControllerNode(context=context, cli_args=['--ros-args', '-p', f'{name}:={value}'])
