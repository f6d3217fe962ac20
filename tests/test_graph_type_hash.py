"""RIHS01 type hashes (REP 2011) of rclpy_cyclonedds.type_hash against ROS 2 Jazzy's."""

from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
import pytest
from rclpy_cyclonedds import type_hash as th

# Read from a ROS 2 Jazzy installation (issue 7); facts, not results of this code.
JAZZY_HASHES = {
    'builtin_interfaces/msg/Time': (
        'RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197'
    ),
    'builtin_interfaces/msg/Duration': (
        'RIHS01_e8d009f659816f758b75334ee1a9ca5b5c0b859843261f14c7f937349599d93b'
    ),
    'std_msgs/msg/Header': (
        'RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01'
    ),
    'std_msgs/msg/Bool': 'RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9',
    'std_msgs/msg/String': (
        'RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18'
    ),
    'std_msgs/msg/Float64MultiArray': (
        'RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f'
    ),
    'std_msgs/msg/MultiArrayLayout': (
        'RIHS01_4c66e6f78e740ac103a94cf63259f968e48c617e7699e829b63c21a5cb50dac6'
    ),
    'std_msgs/msg/MultiArrayDimension': (
        'RIHS01_5e773a60a4c7fc8a54985f307c7837aa2994252a126c301957a24e31282c9cbe'
    ),
    'geometry_msgs/msg/Point': (
        'RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881'
    ),
    'geometry_msgs/msg/Quaternion': (
        'RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684'
    ),
    'geometry_msgs/msg/Pose': (
        'RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa'
    ),
    'geometry_msgs/msg/PoseStamped': (
        'RIHS01_10f3786d7d40fd2b54367835614bff85d4ad3b5dab62bf8bca0cc232d73b4cd8'
    ),
    'geometry_msgs/msg/PoseWithCovariance': (
        'RIHS01_9a7c0fd234b7f45c6098745ecccd773ca1085670e64107135397aee31c02e1bb'
    ),
    'geometry_msgs/msg/Vector3': (
        'RIHS01_cc12fe83e4c02719f1ce8070bfd14aecd40f75a96696a67a2a1f37f7dbb0765d'
    ),
    'geometry_msgs/msg/Twist': (
        'RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a'
    ),
    'geometry_msgs/msg/TwistWithCovariance': (
        'RIHS01_49f574f033f095d8b6cd1beaca5ca7925e296e84af1716d16c89d38b059c8c18'
    ),
    'geometry_msgs/msg/Wrench': (
        'RIHS01_018e8519d57c16adbe97c9fe1460ef21fec7e31bc541de3d653a35895677ce52'
    ),
    'geometry_msgs/msg/WrenchStamped': (
        'RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77'
    ),
    'nav_msgs/msg/Odometry': (
        'RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0'
    ),
    'nav_msgs/msg/Path': 'RIHS01_1957a5bb3cee5da65c4e52e52b65a93df227efce4c20f8458b36e73066ca334b',
    'rosgraph_msgs/msg/Clock': (
        'RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564'
    ),
    'diagnostic_msgs/msg/DiagnosticArray': (
        'RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e'
    ),
    'diagnostic_msgs/msg/DiagnosticStatus': (
        'RIHS01_b0e3e692ea2d54a8af2f4ef1930e81556a2db55216b771f8a7d2724ed47bf0e4'
    ),
    'diagnostic_msgs/msg/KeyValue': (
        'RIHS01_d68081eaa540288c5440753baecef0c4e16e81a5f78ad68902ded5100413bb42'
    ),
}


def _stamp_fields():
    return (
        th.FieldDescription('sec', th.FIELD_TYPE_INT32),
        th.FieldDescription('nanosec', th.FIELD_TYPE_UINT32),
    )


@pytest.mark.parametrize(
    'name', ['builtin_interfaces/msg/Time', 'builtin_interfaces/msg/Duration']
)
def test_hand_built_description_matches_jazzy(name):
    type_map = {name: th.IndividualTypeDescription(name, _stamp_fields())}
    assert th.type_hash(name, type_map) == JAZZY_HASHES[name]


def test_hash_depends_on_field_order_name_and_type():
    name = 'builtin_interfaces/msg/Time'
    sec, nanosec = _stamp_fields()
    reference = JAZZY_HASHES[name]
    variants = [
        (nanosec, sec),
        (th.FieldDescription('secs', th.FIELD_TYPE_INT32), nanosec),
        (th.FieldDescription('sec', th.FIELD_TYPE_INT64), nanosec),
    ]
    for fields in variants:
        assert th.type_hash(name, {name: th.IndividualTypeDescription(name, fields)}) != reference


def test_default_values_do_not_change_the_hash():
    name = 'builtin_interfaces/msg/Time'
    description = th.full_type_description(
        name, {name: th.IndividualTypeDescription(name, _stamp_fields())}
    )
    for field in description['type_description']['fields']:
        field['default_value'] = '7'
    assert th.hash_full_description(description) == JAZZY_HASHES[name]


def test_header_references_time_through_the_type_map():
    time_name, header_name = 'builtin_interfaces/msg/Time', 'std_msgs/msg/Header'
    type_map = {
        time_name: th.IndividualTypeDescription(time_name, _stamp_fields()),
        header_name: th.IndividualTypeDescription(
            header_name,
            (
                th.FieldDescription(
                    'stamp', th.FIELD_TYPE_NESTED_TYPE, nested_type_name=time_name
                ),
                th.FieldDescription('frame_id', th.FIELD_TYPE_STRING),
            ),
        ),
    }
    assert th.type_hash(header_name, type_map) == JAZZY_HASHES[header_name]
    with pytest.raises(KeyError, match='builtin_interfaces/msg/Time'):
        th.type_hash(header_name, {header_name: type_map[header_name]})


def test_rosidl_field_strings():
    f = th.describe_rosidl_fields(
        'a/msg/B',
        [
            ('a', 'double[36]'),
            ('b', 'sequence<double>'),
            ('c', 'sequence<int32, 5>'),
            ('d', 'string<256>'),
            ('e', 'sequence<geometry_msgs/Pose>'),
            ('g', 'octet'),
            ('h', 'sequence<string<8>, 3>'),
            ('i', 'string<=256'),
        ],
    ).fields
    assert (f[0].type_id, f[0].capacity) == (th.FIELD_TYPE_DOUBLE + th.ARRAY_OFFSET, 36)
    assert (f[1].type_id, f[1].capacity) == (
        th.FIELD_TYPE_DOUBLE + th.UNBOUNDED_SEQUENCE_OFFSET,
        0,
    )
    assert (f[2].type_id, f[2].capacity) == (th.FIELD_TYPE_INT32 + th.BOUNDED_SEQUENCE_OFFSET, 5)
    assert (f[3].type_id, f[3].string_capacity) == (th.FIELD_TYPE_BOUNDED_STRING, 256)
    assert (f[4].type_id, f[4].nested_type_name) == (
        th.FIELD_TYPE_NESTED_TYPE + th.UNBOUNDED_SEQUENCE_OFFSET,
        'geometry_msgs/msg/Pose',
    )
    assert f[5].type_id == th.FIELD_TYPE_BYTE
    assert (f[6].type_id, f[6].capacity, f[6].string_capacity) == (
        th.FIELD_TYPE_BOUNDED_STRING + th.BOUNDED_SEQUENCE_OFFSET,
        3,
        8,
    )
    assert (f[7].type_id, f[7].string_capacity) == (th.FIELD_TYPE_BOUNDED_STRING, 256)
    with pytest.raises(ValueError, match='unsupported rosidl field type'):
        th.describe_rosidl_fields('a/msg/B', [('x', 'float128')])


@dataclass
class _Time(IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
    sec: t.int32
    nanosec: t.uint32


@dataclass
class _Header(IdlStruct, typename='std_msgs::msg::dds_::Header_'):
    stamp: _Time
    frame_id: str


@dataclass
class _NotRos(IdlStruct, typename='Plain'):
    x: t.int32


def test_idl_struct_introspection():
    assert th.idl_type_hash(_Time) == JAZZY_HASHES['builtin_interfaces/msg/Time']
    assert th.idl_type_hash(_Header) == JAZZY_HASHES['std_msgs/msg/Header']
    assert set(th.describe_idl_struct(_Header)) == {
        'std_msgs/msg/Header',
        'builtin_interfaces/msg/Time',
    }
    with pytest.raises(ValueError, match='pkg::msg::dds_::T_'):
        th.idl_type_hash(_NotRos)


def test_user_data_encoding_round_trip():
    rihs = JAZZY_HASHES['std_msgs/msg/Bool']
    entry = th.user_data_entry(rihs)
    assert entry == f'typehash={rihs};'.encode()
    assert th.parse_user_data(b'enclave=/;' + entry) == {'enclave': '/', 'typehash': rihs}
    assert len(th.parse_type_hash(rihs)) == 32
    for bad in ('RIHS02_' + rihs[7:], rihs[:-1], rihs.upper()):
        with pytest.raises(ValueError):
            th.parse_type_hash(bad)


@pytest.mark.parametrize('rosidl_name', sorted(JAZZY_HASHES))
def test_message_classes_of_rov_msgs_py_hash_as_jazzy(rosidl_name):
    from rov_msgs_py import msg

    package, _, name = rosidl_name.split('/')
    cls = getattr(getattr(msg, package), name)
    assert th.message_type_hash(cls) == JAZZY_HASHES[rosidl_name]
    # the rosidl view of the same class (get_fields_and_field_types) must describe the same type
    assert th.rosidl_type_hash(cls, th.resolve_message_class) == JAZZY_HASHES[rosidl_name]
