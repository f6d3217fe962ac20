"""rov_msgs_py.msg: rosidl-compatible fields, defaults, constructors, checks and the CDR codec."""

import array
import copy
from dataclasses import dataclass, field

import numpy as np
import pytest
from rov_msgs_py import msg
from rov_msgs_py.ros import BACKEND

embedded = pytest.mark.skipif(BACKEND != 'dds', reason='embedded message classes only')


def test_flat_names_and_package_namespaces():
    assert msg.std_msgs.Float64MultiArray is msg.Float64MultiArray
    assert msg.builtin_interfaces.Time is msg.Time
    assert msg.nav_msgs.Odometry is msg.Odometry
    assert msg.rosgraph_msgs.Clock is msg.Clock
    assert msg.diagnostic_msgs.KeyValue is msg.KeyValue
    for name in msg.__all__:
        assert getattr(msg, name) is not None


def test_defaults_are_rosidl_defaults():
    o = msg.Odometry()
    assert o.header.stamp.sec == 0 and o.header.stamp.nanosec == 0 and o.header.frame_id == ''
    assert o.child_frame_id == ''
    assert o.pose.pose.orientation.w == 1.0 and o.pose.pose.orientation.z == 0.0
    assert isinstance(o.pose.covariance, np.ndarray) and o.pose.covariance.shape == (36,)
    assert o.pose.covariance.dtype == np.float64 and not o.pose.covariance.any()
    a = msg.Float64MultiArray()
    assert isinstance(a.data, array.array) and a.data.typecode == 'd' and len(a.data) == 0
    assert a.layout.dim == [] and a.layout.data_offset == 0
    assert msg.Bool().data is False and msg.String().data == ''
    assert msg.Path().poses == [] and msg.DiagnosticArray().status == []
    assert msg.DiagnosticStatus().level == b'\x00'


def test_diagnostic_levels_are_bytes_like_rosidl():
    S = msg.DiagnosticStatus
    assert (S.OK, S.WARN, S.ERROR, S.STALE) == (b'\x00', b'\x01', b'\x02', b'\x03')
    s = S(
        level=S.ERROR,
        name='fdd',
        message='fault',
        values=[msg.KeyValue(key='thruster', value='2')],
    )
    assert s.level == S.ERROR and s.values[0].value == '2'


def test_keyword_constructor_and_nested_defaults():
    p = msg.PoseStamped(pose=msg.Pose(position=msg.Point(x=1.0, y=2.0)))
    assert p.pose.position.y == 2.0 and p.pose.orientation.w == 1.0
    d = msg.MultiArrayDimension(label='a,b', size=2, stride=2)
    assert (d.label, d.size, d.stride) == ('a,b', 2, 2)
    w = msg.WrenchStamped()
    w.wrench.force.x = 3.0
    assert w.wrench.torque.z == 0.0


@embedded
def test_non_portable_usage_fails_as_rosidl_does():
    with pytest.raises(AssertionError, match='Invalid arguments passed to constructor: bogus'):
        msg.Point(bogus=1.0)
    with pytest.raises(TypeError):
        msg.Point(1.0, 2.0, 3.0)
    p = msg.Point()
    with pytest.raises(AssertionError, match="'x' field must be of type 'float'"):
        p.x = 1  # an int for a float64 field
    with pytest.raises(AssertionError):
        msg.Time(sec=1.5)
    with pytest.raises(AssertionError):
        msg.Time(nanosec=-1)
    with pytest.raises(AssertionError):
        msg.Float64MultiArray(data=np.zeros(3))  # rosidl wants a sequence of floats
    with pytest.raises(AssertionError):
        msg.Float64MultiArray(data=[1, 2])  # ints are not floats
    with pytest.raises(AssertionError):
        msg.Odometry(header=msg.PoseStamped())
    with pytest.raises(AssertionError):
        msg.DiagnosticStatus(level=1)  # byte fields take bytes
    with pytest.raises(AssertionError):
        msg.PoseWithCovariance(covariance=[0.0] * 35)
    with pytest.raises(AttributeError):
        p.w = 1.0  # no such field


def test_portable_assignments():
    a = msg.Float64MultiArray(data=[1.0, 2.5])
    assert list(a.data) == [1.0, 2.5]
    a.data = array.array('d', [3.0])
    assert list(a.data) == [3.0]
    c = msg.PoseWithCovariance(covariance=[0.5] * 36)
    assert isinstance(c.covariance, np.ndarray) and c.covariance[35] == 0.5
    c.covariance = np.eye(6).ravel()
    assert c.covariance[7] == 1.0
    p = msg.Point(x=np.float64(1.25))  # numpy float64 is a float
    assert p.x == 1.25


def test_equality_and_copy():
    a = msg.Odometry()
    a.pose.covariance[0] = 1.0
    b = copy.deepcopy(a)
    assert a == b and a is not b and a.pose is not b.pose
    b.pose.pose.position.x = 2.0
    assert a != b
    b = copy.deepcopy(a)
    # every element changed: rosidl's generated __eq__ compares fixed-size numpy arrays with
    # all(a != b), so a change of one element is not a difference on rclpy
    b.pose.covariance[:] = 3.0
    assert a != b
    c = msg.Float64MultiArray(data=[1.0, 2.0])
    assert c == msg.Float64MultiArray(data=[1.0, 2.0]) != msg.Float64MultiArray(data=[1.0, 3.0])
    assert msg.String(data='x') == msg.String(data='x') != msg.String(data='y')


@embedded
def test_rosidl_introspection():
    odom = msg.Odometry
    assert odom._ROSIDL_NAME == 'nav_msgs/msg/Odometry'
    assert odom._DDS_TYPENAME == 'nav_msgs::msg::dds_::Odometry_'
    assert odom.get_fields_and_field_types() == {
        'header': 'std_msgs/Header',
        'child_frame_id': 'string',
        'pose': 'geometry_msgs/PoseWithCovariance',
        'twist': 'geometry_msgs/TwistWithCovariance',
    }
    assert msg.PoseWithCovariance.get_fields_and_field_types()['covariance'] == 'double[36]'
    assert msg.Float64MultiArray.get_fields_and_field_types()['data'] == 'sequence<double>'
    assert [f.name for f in msg.DiagnosticStatus._FIELDS] == [
        'level',
        'name',
        'message',
        'hardware_id',
        'values',
    ]
    assert msg.DiagnosticStatus._CONSTANTS['WARN'] == ('byte', b'\x01')


# --- codec: bit-exact against cyclonedds' own (generic) serializer ---------------------------


def _reference_types():
    """Independent cyclonedds definitions of a few ROS 2 types (as a ROS peer declares them)."""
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
    class Dim(IdlStruct, typename='std_msgs::msg::dds_::MultiArrayDimension_'):
        label: str = ''
        size: t.uint32 = 0
        stride: t.uint32 = 0

    @dataclass
    class Layout(IdlStruct, typename='std_msgs::msg::dds_::MultiArrayLayout_'):
        dim: t.sequence[Dim] = field(default_factory=list)
        data_offset: t.uint32 = 0

    @dataclass
    class F64A(IdlStruct, typename='std_msgs::msg::dds_::Float64MultiArray_'):
        layout: Layout = field(default_factory=Layout)
        data: t.sequence[t.float64] = field(default_factory=list)

    @dataclass
    class KeyValue(IdlStruct, typename='diagnostic_msgs::msg::dds_::KeyValue_'):
        key: str = ''
        value: str = ''

    @dataclass
    class Status(IdlStruct, typename='diagnostic_msgs::msg::dds_::DiagnosticStatus_'):
        level: t.byte = 0
        name: str = ''
        message: str = ''
        hardware_id: str = ''
        values: t.sequence[KeyValue] = field(default_factory=list)

    @dataclass
    class DArray(IdlStruct, typename='diagnostic_msgs::msg::dds_::DiagnosticArray_'):
        header: Header = field(default_factory=Header)
        status: t.sequence[Status] = field(default_factory=list)

    @dataclass
    class Boolean(IdlStruct, typename='std_msgs::msg::dds_::Bool_'):
        data: bool = False

    return {
        'Header': Header,
        'Dim': Dim,
        'Layout': Layout,
        'F64A': F64A,
        'KeyValue': KeyValue,
        'Status': Status,
        'DArray': DArray,
        'Bool': Boolean,
        'Time': Time,
    }


def _wire(sample):
    ser = sample.serialize()
    return ser.ljust((len(ser) + 3) & ~3, b'\0')


@embedded
def test_codec_bit_exact_float64multiarray_and_diagnostics():
    R = _reference_types()
    ours = msg.Float64MultiArray(data=[1.0, -2.5, 3e-9])
    ours.layout.dim = [msg.MultiArrayDimension(label='x,y,z', size=3, stride=3)]
    ref = R['F64A'](
        layout=R['Layout'](dim=[R['Dim'](label='x,y,z', size=3, stride=3)]), data=[1.0, -2.5, 3e-9]
    )
    assert msg.Float64MultiArray._cdr_encode(ours) == _wire(ref)
    back = msg.Float64MultiArray._cdr_decode(ref.serialize())
    assert back == ours

    S = msg.DiagnosticStatus
    ours = msg.DiagnosticArray(
        status=[
            S(
                level=S.WARN,
                name='a',
                message='m',
                hardware_id='h',
                values=[msg.KeyValue(key='k', value='v'), msg.KeyValue()],
            ),
            S(level=S.STALE),
        ]
    )
    ours.header.frame_id = 'world'
    ours.header.stamp.sec = 7
    ref = R['DArray'](
        header=R['Header'](stamp=R['Time'](sec=7), frame_id='world'),
        status=[
            R['Status'](
                level=1,
                name='a',
                message='m',
                hardware_id='h',
                values=[R['KeyValue'](key='k', value='v'), R['KeyValue']()],
            ),
            R['Status'](level=3),
        ],
    )
    assert msg.DiagnosticArray._cdr_encode(ours) == _wire(ref)
    assert msg.DiagnosticArray._cdr_decode(ref.serialize()) == ours
    # what a cyclonedds DataWriter puts on the wire: the payload padded to a multiple of 4
    assert msg.Bool._cdr_encode(msg.Bool(data=True)) == _wire(R['Bool'](data=True))


@embedded
@pytest.mark.parametrize(
    'name',
    [
        'Odometry',
        'Path',
        'WrenchStamped',
        'Clock',
        'PoseStamped',
        'String',
        'Float64MultiArray',
        'DiagnosticArray',
        'Duration',
    ],
)
def test_codec_round_trip(name):
    cls = getattr(msg, name)
    m = cls()
    if name == 'Odometry':
        m.header.frame_id = 'world'
        m.child_frame_id = 'base_link'
        m.pose.pose.position.x = 1.5
        m.pose.covariance[5] = 0.25
        m.twist.twist.angular.z = -0.5
    elif name == 'Path':
        m.poses = [msg.PoseStamped(), msg.PoseStamped(pose=msg.Pose(position=msg.Point(x=2.0)))]
        m.poses[1].header.frame_id = 'odd'
    elif name == 'String':
        m.data = 'héllo'
    elif name == 'Float64MultiArray':
        m.data = [float(i) for i in range(100)]
    data = cls._cdr_encode(m)
    assert data[:4] == b'\x00\x01\x00\x00' and len(data) % 4 == 0
    assert cls._cdr_decode(data) == m
    # big-endian input (a peer on a BE host) decodes to the same message
    assert cls._cdr_decode(cls._cdr_encode_be(m)) == m


@embedded
def test_codec_rejects_xcdr2():
    data = bytearray(msg.String._cdr_encode(msg.String(data='x')))
    data[1] = 7
    with pytest.raises(ValueError, match='XCDR1'):
        msg.String._cdr_decode(bytes(data))
