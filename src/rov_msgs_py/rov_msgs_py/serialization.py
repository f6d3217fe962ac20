"""
Serialized (CDR) messages and ROS 2 message-definition text, on either backend.

Used by recorders (MCAP, profile ros2): the bytes are what `ros2 bag` stores (CDR with the
4-byte encapsulation header), the schema is the .msg text with its dependencies as
`ros2 bag` and Foxglove expect (`====...` separator lines and `MSG: pkg/Type` headers).
"""

import importlib
from pathlib import Path
import re

from . import ros

_SEPARATOR = '=' * 80

if ros.BACKEND == 'rclpy':
    from rclpy.serialization import deserialize_message as _rclpy_deserialize
    from rclpy.serialization import serialize_message as _rclpy_serialize

    def serialize_message(msg) -> bytes:
        """CDR bytes of a message (rclpy.serialization.serialize_message)."""
        return _rclpy_serialize(msg)

    def deserialize_message(data: bytes, msg_type: type):
        """
        Return the message of CDR bytes, e.g. from a raw subscription.

        rclpy.serialization.deserialize_message.
        """
        return _rclpy_deserialize(data, msg_type)
else:

    def serialize_message(msg) -> bytes:
        """CDR bytes of a message (the embedded XCDR1 codec, as rmw_cyclonedds writes it)."""
        return type(msg)._cdr_encode(msg)

    def deserialize_message(data: bytes, msg_type: type):
        """Return the message of CDR bytes, e.g. from a raw subscription (the embedded codec)."""
        return msg_type._cdr_decode(data)


def type_name(msg_type: type) -> str:
    """'pkg/msg/Type' of a message class."""
    name = getattr(msg_type, '_ROSIDL_NAME', None)
    if name:
        return name
    return f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'


def _resolve(name: str) -> type:
    """Return the embedded class of 'pkg/Type'."""
    pkg, _, typ = name.partition('/')
    return getattr(getattr(importlib.import_module('rov_msgs_py.msg'), pkg), typ)


# rosbag2_cpp LocalMessageDefinitionSource (Jazzy): the field types a .msg text depends on
_MSG_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_PRIMITIVE_TYPES = frozenset(
    (
        'bool',
        'byte',
        'char',
        'float32',
        'float64',
        'int8',
        'uint8',
        'int16',
        'uint16',
        'int32',
        'uint32',
        'int64',
        'uint64',
        'string',
    )
)


def _installed_msg_spec(name: str) -> tuple[str, set]:
    """rclpy: the text of share/<pkg>/msg/<Type>.msg (what rosbag2 reads) and its dependencies."""
    from ament_index_python.packages import get_package_share_directory, PackageNotFoundError

    pkg, _, typ = name.partition('/')
    try:
        text = (Path(get_package_share_directory(pkg)) / 'msg' / f'{typ}.msg').read_text()
    except (PackageNotFoundError, OSError) as exc:
        raise LookupError(f'no .msg definition installed for {name}: {exc}') from None
    deps = set()
    for found in _MSG_FIELD_TYPE.findall(text):
        if found not in _PRIMITIVE_TYPES:
            deps.add(found if '/' in found else f'{pkg}/{found}')
    return text, deps


def _number(value) -> str:
    return str(int(value)) if isinstance(value, float) and value.is_integer() else repr(value)


def _embedded_msg_spec(name: str) -> tuple[str, set]:
    """Embedded: the .msg text made from the class's constants and field table (no comments)."""
    cls = _resolve(name)
    lines = [
        f'{t} {key}={value[0] if isinstance(value, bytes) else value}'
        for key, (t, value) in cls._CONSTANTS.items()
    ]
    deps = set()
    for f in cls._FIELDS:
        if f.kind == 'msg':
            base = f.type._ROSIDL_NAME.replace('/msg/', '/')
            deps.add(base)
        else:
            base = f.type
        if f.container == 'array':
            base += f'[{f.size}]'
        elif f.container == 'sequence':
            base += f'[<={f.size}]' if f.size else '[]'
        default = '' if f.default is None else f' {_number(f.default)}'
        lines.append(f'{base} {f.name}{default}')
    return '\n'.join(lines) + '\n', deps


def message_definition(msg_type: type) -> str:
    """
    Return the complete ros2msg schema text of a message class as rosbag2 writes it.

    Return the complete ros2msg schema text of a message class as rosbag2 writes it (rosbag2_cpp
    LocalMessageDefinitionSource::get_full_text): the type's .msg text, then every dependency
    once, depth first and in sorted order within a text, each after a newline, 80 '=' and
    'MSG: pkg/Type'. rclpy: the installed .msg files, byte for byte what `ros2 bag record`
    stores; embedded: the same structure with texts made from the field tables (no comments).
    """
    spec = _installed_msg_spec if ros.BACKEND == 'rclpy' else _embedded_msg_spec
    seen = set()

    def text_with_dependencies(name: str) -> str:
        text, deps = spec(name)
        for dep in sorted(deps):
            if dep not in seen:
                seen.add(dep)
                text += f'\n{_SEPARATOR}\nMSG: {dep}\n' + text_with_dependencies(dep)
        return text

    return text_with_dependencies(type_name(msg_type).replace('/msg/', '/'))
