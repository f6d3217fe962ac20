"""
rov_msgs_py.serialization.message_definition.

The ros2msg text rosbag2 writes, readable by mcap_ros2, on the backend of this run
(ROV_ROS_BACKEND).
"""

import pytest
from rov_msgs_py import convert, ros
from rov_msgs_py.msg import (
    Clock,
    DiagnosticArray,
    DiagnosticStatus,
    Float64MultiArray,
    KeyValue,
    Odometry,
    Path,
    PoseStamped,
    WrenchStamped,
)
from rov_msgs_py.serialization import message_definition, serialize_message, type_name

SEPARATOR = '\n' + '=' * 80 + '\n'


def odometry():
    return convert.state_to_odometry(12.345, [1.0, -2.0, 0.5], [0.1, 0.2, -0.03])


def diagnostics():
    status = DiagnosticStatus(
        level=DiagnosticStatus.WARN,
        name='sup',
        message='m',
        values=[KeyValue(key='phase', value='deciding')],
    )
    return DiagnosticArray(status=[status])


SAMPLES = [
    odometry,
    diagnostics,
    lambda: convert.array_msg([1.5, -2.0], ('a', 'b')),
    lambda: Path(),
    lambda: Clock(clock=convert.sec_to_stamp(3.25)),
    lambda: PoseStamped(),
    lambda: WrenchStamped(),
]


@pytest.mark.parametrize('make', SAMPLES)
def test_mcap_ros2_decodes_a_message_with_the_schema(make):
    from mcap_ros2._dynamic import generate_dynamic

    msg = make()
    name = type_name(type(msg))
    decoders = generate_dynamic(name, message_definition(type(msg)))
    decoded = decoders[name](serialize_message(msg))
    if isinstance(msg, Odometry):
        assert decoded.header.stamp.sec == 12 and decoded.header.stamp.nanosec == 345_000_000
        assert (
            decoded.pose.pose.position.y == -2.0
            and decoded.twist.twist.angular.z == msg.twist.twist.angular.z
        )
        assert decoded.pose.pose.orientation.w == msg.pose.pose.orientation.w
    elif isinstance(msg, DiagnosticArray):
        assert decoded.status[0].level == 1 and decoded.status[0].values[0].value == 'deciding'
    elif isinstance(msg, Float64MultiArray):
        assert list(decoded.data) == [1.5, -2.0] and decoded.layout.dim[0].label == 'a,b'


def test_dependencies_once_each_depth_first_in_sorted_order_as_rosbag2():
    text = message_definition(Odometry)
    blocks = text.split(SEPARATOR)
    names = [b.split('\n', 1)[0] for b in blocks[1:]]
    assert all(n.startswith('MSG: ') for n in names)
    # rosbag2_cpp LocalMessageDefinitionSource: std::set order within a text, recursion before the
    # next one
    assert [n[5:] for n in names] == [
        'geometry_msgs/PoseWithCovariance',
        'geometry_msgs/Pose',
        'geometry_msgs/Point',
        'geometry_msgs/Quaternion',
        'geometry_msgs/TwistWithCovariance',
        'geometry_msgs/Twist',
        'geometry_msgs/Vector3',
        'std_msgs/Header',
        'builtin_interfaces/Time',
    ]
    quaternion = blocks[names.index('MSG: geometry_msgs/Quaternion') + 1]
    assert '__DEFAULT' not in text and any(
        line.startswith('float64 w 1') for line in quaternion.splitlines()
    )


def test_constants_keep_their_type():
    status = (
        message_definition(DiagnosticArray)
        .split('MSG: diagnostic_msgs/DiagnosticStatus\n')[1]
        .split(SEPARATOR)[0]
    )
    assert [line for line in status.splitlines() if '=' in line] == [
        'byte OK=0',
        'byte WARN=1',
        'byte ERROR=2',
        'byte STALE=3',
    ]


@pytest.mark.skipif(ros.BACKEND != 'rclpy', reason='rclpy backend: the installed .msg files')
def test_rclpy_texts_are_the_installed_msg_files():
    from pathlib import Path as FsPath

    from ament_index_python.packages import get_package_share_directory

    share = FsPath(get_package_share_directory('std_msgs')) / 'msg'
    text = message_definition(Float64MultiArray)
    assert text.split(SEPARATOR)[0] == (share / 'Float64MultiArray.msg').read_text()
    assert (
        SEPARATOR
        + 'MSG: std_msgs/MultiArrayLayout\n'
        + (share / 'MultiArrayLayout.msg').read_text()
        in text
    )
