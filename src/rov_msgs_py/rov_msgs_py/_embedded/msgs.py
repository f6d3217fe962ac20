"""The embedded message definitions (the .msg files of ROS 2 Jazzy the graph uses).

Field order, names, types and defaults follow the ROS 2 Jazzy interface definitions
(builtin_interfaces, std_msgs, geometry_msgs, nav_msgs, rosgraph_msgs, diagnostic_msgs).
Each package is a namespace object here, e.g. ``std_msgs.Float64MultiArray``; REGISTRY maps
'pkg/T' to the class (and ``rosidl_name -> class`` via ``by_rosidl_name``).
"""
import types as _types

from .msgdef import define

REGISTRY = {}


def _pkg(name):
    return _types.SimpleNamespace(__name__=f'{name}.msg')


builtin_interfaces = _pkg('builtin_interfaces')
std_msgs = _pkg('std_msgs')
geometry_msgs = _pkg('geometry_msgs')
nav_msgs = _pkg('nav_msgs')
rosgraph_msgs = _pkg('rosgraph_msgs')
diagnostic_msgs = _pkg('diagnostic_msgs')
PACKAGES = {p.__name__.split('.')[0]: p for p in
            (builtin_interfaces, std_msgs, geometry_msgs, nav_msgs, rosgraph_msgs, diagnostic_msgs)}


def _def(rosidl_name, fields, constants=None):
    cls = define(rosidl_name, fields, REGISTRY, constants)
    setattr(PACKAGES[rosidl_name.split('/')[0]], cls.__name__, cls)
    return cls


# builtin_interfaces
_def('builtin_interfaces/msg/Time', [('sec', 'int32'), ('nanosec', 'uint32')])
_def('builtin_interfaces/msg/Duration', [('sec', 'int32'), ('nanosec', 'uint32')])

# std_msgs
_def('std_msgs/msg/Header', [('stamp', 'builtin_interfaces/Time'), ('frame_id', 'string')])
_def('std_msgs/msg/Bool', [('data', 'bool')])
_def('std_msgs/msg/String', [('data', 'string')])
_def('std_msgs/msg/Float64', [('data', 'float64')])
_def('std_msgs/msg/MultiArrayDimension', [('label', 'string'), ('size', 'uint32'), ('stride', 'uint32')])
_def('std_msgs/msg/MultiArrayLayout', [('dim', 'sequence<std_msgs/MultiArrayDimension>'),
                                       ('data_offset', 'uint32')])
_def('std_msgs/msg/Float64MultiArray', [('layout', 'std_msgs/MultiArrayLayout'),
                                        ('data', 'sequence<float64>')])

# geometry_msgs
_def('geometry_msgs/msg/Point', [('x', 'float64'), ('y', 'float64'), ('z', 'float64')])
_def('geometry_msgs/msg/Quaternion', [('x', 'float64'), ('y', 'float64'), ('z', 'float64'),
                                      ('w', 'float64', 1.0)])
_def('geometry_msgs/msg/Vector3', [('x', 'float64'), ('y', 'float64'), ('z', 'float64')])
_def('geometry_msgs/msg/Pose', [('position', 'geometry_msgs/Point'),
                                ('orientation', 'geometry_msgs/Quaternion')])
_def('geometry_msgs/msg/PoseStamped', [('header', 'std_msgs/Header'), ('pose', 'geometry_msgs/Pose')])
_def('geometry_msgs/msg/PoseWithCovariance', [('pose', 'geometry_msgs/Pose'),
                                              ('covariance', 'float64[36]')])
_def('geometry_msgs/msg/Twist', [('linear', 'geometry_msgs/Vector3'), ('angular', 'geometry_msgs/Vector3')])
_def('geometry_msgs/msg/TwistWithCovariance', [('twist', 'geometry_msgs/Twist'),
                                               ('covariance', 'float64[36]')])
_def('geometry_msgs/msg/Wrench', [('force', 'geometry_msgs/Vector3'), ('torque', 'geometry_msgs/Vector3')])
_def('geometry_msgs/msg/WrenchStamped', [('header', 'std_msgs/Header'), ('wrench', 'geometry_msgs/Wrench')])

# nav_msgs
_def('nav_msgs/msg/Odometry', [('header', 'std_msgs/Header'), ('child_frame_id', 'string'),
                               ('pose', 'geometry_msgs/PoseWithCovariance'),
                               ('twist', 'geometry_msgs/TwistWithCovariance')])
_def('nav_msgs/msg/Path', [('header', 'std_msgs/Header'), ('poses', 'sequence<geometry_msgs/PoseStamped>')])

# rosgraph_msgs
_def('rosgraph_msgs/msg/Clock', [('clock', 'builtin_interfaces/Time')])

# diagnostic_msgs
_def('diagnostic_msgs/msg/KeyValue', [('key', 'string'), ('value', 'string')])
_def('diagnostic_msgs/msg/DiagnosticStatus',
     [('level', 'byte'), ('name', 'string'), ('message', 'string'), ('hardware_id', 'string'),
      ('values', 'sequence<diagnostic_msgs/KeyValue>')],
     constants={'OK': ('byte', b'\x00'), 'WARN': ('byte', b'\x01'), 'ERROR': ('byte', b'\x02'),
                'STALE': ('byte', b'\x03')})
_def('diagnostic_msgs/msg/DiagnosticArray', [('header', 'std_msgs/Header'),
                                             ('status', 'sequence<diagnostic_msgs/DiagnosticStatus>')])


def by_rosidl_name(name):
    """'std_msgs/msg/String' (or 'std_msgs/String') -> class."""
    pkg, *_, t = name.split('/')
    return REGISTRY[f'{pkg}/{t}']
