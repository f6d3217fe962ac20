"""
The embedded message and service definitions (the .msg/.srv files of ROS 2 Jazzy the graph uses).

Field order, names, types and defaults follow the ROS 2 Jazzy interface definitions
(builtin_interfaces, std_msgs, geometry_msgs, nav_msgs, rosgraph_msgs, diagnostic_msgs,
rcl_interfaces; services of std_srvs and rcl_interfaces). Each package is a namespace object
here, e.g. ``std_msgs.Float64MultiArray``; services are in ``SRV_PACKAGES`` (``std_srvs.Trigger``
with ``Trigger.Request`` / ``Trigger.Response``, message classes ``std_srvs/srv/Trigger_Request``
... as rosidl makes them). REGISTRY maps 'pkg/T' to the class (and ``rosidl_name -> class`` via
``by_rosidl_name``).

A request or response without fields has rosidl's placeholder field
``structure_needs_at_least_one_member`` (uint8), as on the wire and in its type hash.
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
rcl_interfaces = _pkg('rcl_interfaces')
PACKAGES = {
    p.__name__.split('.')[0]: p
    for p in (
        builtin_interfaces,
        std_msgs,
        geometry_msgs,
        nav_msgs,
        rosgraph_msgs,
        diagnostic_msgs,
        rcl_interfaces,
    )
}
SRV_PACKAGES = {
    name: _types.SimpleNamespace(__name__=f'{name}.srv') for name in ('std_srvs', 'rcl_interfaces')
}
_EMPTY = [('structure_needs_at_least_one_member', 'uint8')]


def _def(rosidl_name, fields, constants=None):
    cls = define(rosidl_name, fields, REGISTRY, constants)
    setattr(PACKAGES[rosidl_name.split('/')[0]], cls.__name__, cls)
    return cls


class ServiceType:
    """A service type as rosidl makes it: ``Request`` and ``Response`` message classes."""

    Request = Response = None
    _ROSIDL_NAME = ''


def _srv(rosidl_name, request, response, request_constants=None):
    """Define ``pkg/srv/T``: its messages ``pkg/srv/T_Request`` and ``pkg/srv/T_Response``."""
    pkg, _, name = rosidl_name.split('/')
    req = define(f'{rosidl_name}_Request', request or _EMPTY, REGISTRY, request_constants)
    resp = define(f'{rosidl_name}_Response', response or _EMPTY, REGISTRY)
    cls = type(
        name,
        (ServiceType,),
        {
            'Request': req,
            'Response': resp,
            '_ROSIDL_NAME': rosidl_name,
            '__module__': f'{pkg}.srv',
            '__qualname__': name,
        },
    )
    setattr(SRV_PACKAGES[pkg], name, cls)
    return cls


# builtin_interfaces
_def('builtin_interfaces/msg/Time', [('sec', 'int32'), ('nanosec', 'uint32')])
_def('builtin_interfaces/msg/Duration', [('sec', 'int32'), ('nanosec', 'uint32')])

# std_msgs
_def('std_msgs/msg/Header', [('stamp', 'builtin_interfaces/Time'), ('frame_id', 'string')])
_def('std_msgs/msg/Bool', [('data', 'bool')])
_def('std_msgs/msg/String', [('data', 'string')])
_def('std_msgs/msg/Float64', [('data', 'float64')])
_def(
    'std_msgs/msg/MultiArrayDimension',
    [('label', 'string'), ('size', 'uint32'), ('stride', 'uint32')],
)
_def(
    'std_msgs/msg/MultiArrayLayout',
    [('dim', 'sequence<std_msgs/MultiArrayDimension>'), ('data_offset', 'uint32')],
)
_def(
    'std_msgs/msg/Float64MultiArray',
    [('layout', 'std_msgs/MultiArrayLayout'), ('data', 'sequence<float64>')],
)

# geometry_msgs
_def('geometry_msgs/msg/Point', [('x', 'float64'), ('y', 'float64'), ('z', 'float64')])
_def(
    'geometry_msgs/msg/Quaternion',
    [('x', 'float64'), ('y', 'float64'), ('z', 'float64'), ('w', 'float64', 1.0)],
)
_def('geometry_msgs/msg/Vector3', [('x', 'float64'), ('y', 'float64'), ('z', 'float64')])
_def(
    'geometry_msgs/msg/Pose',
    [('position', 'geometry_msgs/Point'), ('orientation', 'geometry_msgs/Quaternion')],
)
_def(
    'geometry_msgs/msg/PoseStamped',
    [('header', 'std_msgs/Header'), ('pose', 'geometry_msgs/Pose')],
)
_def(
    'geometry_msgs/msg/PoseWithCovariance',
    [('pose', 'geometry_msgs/Pose'), ('covariance', 'float64[36]')],
)
_def(
    'geometry_msgs/msg/Twist',
    [('linear', 'geometry_msgs/Vector3'), ('angular', 'geometry_msgs/Vector3')],
)
_def(
    'geometry_msgs/msg/TwistWithCovariance',
    [('twist', 'geometry_msgs/Twist'), ('covariance', 'float64[36]')],
)
_def(
    'geometry_msgs/msg/Wrench',
    [('force', 'geometry_msgs/Vector3'), ('torque', 'geometry_msgs/Vector3')],
)
_def(
    'geometry_msgs/msg/WrenchStamped',
    [('header', 'std_msgs/Header'), ('wrench', 'geometry_msgs/Wrench')],
)

# nav_msgs
_def(
    'nav_msgs/msg/Odometry',
    [
        ('header', 'std_msgs/Header'),
        ('child_frame_id', 'string'),
        ('pose', 'geometry_msgs/PoseWithCovariance'),
        ('twist', 'geometry_msgs/TwistWithCovariance'),
    ],
)
_def(
    'nav_msgs/msg/Path',
    [('header', 'std_msgs/Header'), ('poses', 'sequence<geometry_msgs/PoseStamped>')],
)

# rosgraph_msgs
_def('rosgraph_msgs/msg/Clock', [('clock', 'builtin_interfaces/Time')])

# diagnostic_msgs
_def('diagnostic_msgs/msg/KeyValue', [('key', 'string'), ('value', 'string')])
_def(
    'diagnostic_msgs/msg/DiagnosticStatus',
    [
        ('level', 'byte'),
        ('name', 'string'),
        ('message', 'string'),
        ('hardware_id', 'string'),
        ('values', 'sequence<diagnostic_msgs/KeyValue>'),
    ],
    constants={
        'OK': ('byte', b'\x00'),
        'WARN': ('byte', b'\x01'),
        'ERROR': ('byte', b'\x02'),
        'STALE': ('byte', b'\x03'),
    },
)
_def(
    'diagnostic_msgs/msg/DiagnosticArray',
    [('header', 'std_msgs/Header'), ('status', 'sequence<diagnostic_msgs/DiagnosticStatus>')],
)

# rcl_interfaces (the parameter API and its services)
_def(
    'rcl_interfaces/msg/FloatingPointRange',
    [('from_value', 'float64'), ('to_value', 'float64'), ('step', 'float64')],
)
_def(
    'rcl_interfaces/msg/IntegerRange',
    [('from_value', 'int64'), ('to_value', 'int64'), ('step', 'uint64')],
)
_def(
    'rcl_interfaces/msg/ParameterDescriptor',
    [
        ('name', 'string'),
        ('type', 'uint8'),
        ('description', 'string'),
        ('additional_constraints', 'string'),
        ('read_only', 'bool', False),
        ('dynamic_typing', 'bool', False),
        ('floating_point_range', 'sequence<rcl_interfaces/FloatingPointRange, 1>'),
        ('integer_range', 'sequence<rcl_interfaces/IntegerRange, 1>'),
    ],
)
_def(
    'rcl_interfaces/msg/ParameterValue',
    [
        ('type', 'uint8'),
        ('bool_value', 'bool'),
        ('integer_value', 'int64'),
        ('double_value', 'float64'),
        ('string_value', 'string'),
        ('byte_array_value', 'sequence<byte>'),
        ('bool_array_value', 'sequence<bool>'),
        ('integer_array_value', 'sequence<int64>'),
        ('double_array_value', 'sequence<float64>'),
        ('string_array_value', 'sequence<string>'),
    ],
)
_def(
    'rcl_interfaces/msg/Parameter',
    [('name', 'string'), ('value', 'rcl_interfaces/ParameterValue')],
)
_def('rcl_interfaces/msg/SetParametersResult', [('successful', 'bool'), ('reason', 'string')])
_def(
    'rcl_interfaces/msg/ListParametersResult',
    [('names', 'sequence<string>'), ('prefixes', 'sequence<string>')],
)
_def(
    'rcl_interfaces/msg/ParameterEvent',
    [
        ('stamp', 'builtin_interfaces/Time'),
        ('node', 'string'),
        ('new_parameters', 'sequence<rcl_interfaces/Parameter>'),
        ('changed_parameters', 'sequence<rcl_interfaces/Parameter>'),
        ('deleted_parameters', 'sequence<rcl_interfaces/Parameter>'),
    ],
)
_srv(
    'rcl_interfaces/srv/DescribeParameters',
    [('names', 'sequence<string>')],
    [('descriptors', 'sequence<rcl_interfaces/ParameterDescriptor>')],
)
_srv(
    'rcl_interfaces/srv/GetParameterTypes',
    [('names', 'sequence<string>')],
    [('types', 'sequence<uint8>')],
)
_srv(
    'rcl_interfaces/srv/GetParameters',
    [('names', 'sequence<string>')],
    [('values', 'sequence<rcl_interfaces/ParameterValue>')],
)
_srv(
    'rcl_interfaces/srv/ListParameters',
    [('prefixes', 'sequence<string>'), ('depth', 'uint64')],
    [('result', 'rcl_interfaces/ListParametersResult')],
    request_constants={'DEPTH_RECURSIVE': ('uint64', 0)},
)
_srv(
    'rcl_interfaces/srv/SetParameters',
    [('parameters', 'sequence<rcl_interfaces/Parameter>')],
    [('results', 'sequence<rcl_interfaces/SetParametersResult>')],
)
_srv(
    'rcl_interfaces/srv/SetParametersAtomically',
    [('parameters', 'sequence<rcl_interfaces/Parameter>')],
    [('result', 'rcl_interfaces/SetParametersResult')],
)

# std_srvs
_srv('std_srvs/srv/Empty', None, None)
_srv('std_srvs/srv/Trigger', None, [('success', 'bool'), ('message', 'string')])
_srv('std_srvs/srv/SetBool', [('data', 'bool')], [('success', 'bool'), ('message', 'string')])


def by_rosidl_name(name):
    """'std_msgs/msg/String' (or 'std_msgs/String') -> class."""
    pkg, *_, t = name.split('/')
    return REGISTRY[f'{pkg}/{t}']
