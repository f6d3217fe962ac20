"""
The message classes of the graph.

The real rosidl classes where ROS 2 is sourced (rclpy backend, see rov_msgs_py.ros), else the
embedded ones (cyclonedds IdlStruct types with rosidl's field names, types, defaults and keyword
constructors).

Flat names: Time, Duration (builtin_interfaces); Header, Bool, String, Float64,
Float64MultiArray, MultiArrayLayout, MultiArrayDimension (std_msgs); Point, Quaternion, Pose,
PoseStamped, PoseWithCovariance, Vector3, Twist, TwistWithCovariance, Wrench, WrenchStamped
(geometry_msgs); Odometry, Path (nav_msgs); Clock (rosgraph_msgs); DiagnosticArray,
DiagnosticStatus, KeyValue (diagnostic_msgs). Per-package namespaces: ``msg.std_msgs.String``,
``msg.builtin_interfaces.Time`` ...

Portable usage only (it must also run on rclpy): float fields take floats (``1.0`` not ``1``),
``sequence<double>`` takes a list of floats (not a numpy array), ``byte`` fields take
``bytes`` of length 1 (DiagnosticStatus.OK ...).
"""

from .ros import BACKEND

if BACKEND == 'rclpy':
    import builtin_interfaces.msg as builtin_interfaces
    import diagnostic_msgs.msg as diagnostic_msgs
    import geometry_msgs.msg as geometry_msgs
    import nav_msgs.msg as nav_msgs
    import rosgraph_msgs.msg as rosgraph_msgs
    import std_msgs.msg as std_msgs
else:
    from rclpy_cyclonedds.msgs import (
        builtin_interfaces,
        diagnostic_msgs,
        geometry_msgs,
        nav_msgs,  # noqa: F401
        rosgraph_msgs,
        std_msgs,
    )

Time = builtin_interfaces.Time
Duration = builtin_interfaces.Duration
Header = std_msgs.Header
Bool = std_msgs.Bool
String = std_msgs.String
Float64 = std_msgs.Float64
Float64MultiArray = std_msgs.Float64MultiArray
MultiArrayLayout = std_msgs.MultiArrayLayout
MultiArrayDimension = std_msgs.MultiArrayDimension
Point = geometry_msgs.Point
Quaternion = geometry_msgs.Quaternion
Pose = geometry_msgs.Pose
PoseStamped = geometry_msgs.PoseStamped
PoseWithCovariance = geometry_msgs.PoseWithCovariance
Vector3 = geometry_msgs.Vector3
Twist = geometry_msgs.Twist
TwistWithCovariance = geometry_msgs.TwistWithCovariance
Wrench = geometry_msgs.Wrench
WrenchStamped = geometry_msgs.WrenchStamped
Odometry = nav_msgs.Odometry
Path = nav_msgs.Path
Clock = rosgraph_msgs.Clock
DiagnosticArray = diagnostic_msgs.DiagnosticArray
DiagnosticStatus = diagnostic_msgs.DiagnosticStatus
KeyValue = diagnostic_msgs.KeyValue

__all__ = [
    'BACKEND',
    'builtin_interfaces',
    'std_msgs',
    'geometry_msgs',
    'nav_msgs',
    'rosgraph_msgs',
    'diagnostic_msgs',
    'Time',
    'Duration',
    'Header',
    'Bool',
    'String',
    'Float64',
    'Float64MultiArray',
    'MultiArrayLayout',
    'MultiArrayDimension',
    'Point',
    'Quaternion',
    'Pose',
    'PoseStamped',
    'PoseWithCovariance',
    'Vector3',
    'Twist',
    'TwistWithCovariance',
    'Wrench',
    'WrenchStamped',
    'Odometry',
    'Path',
    'Clock',
    'DiagnosticArray',
    'DiagnosticStatus',
    'KeyValue',
]
