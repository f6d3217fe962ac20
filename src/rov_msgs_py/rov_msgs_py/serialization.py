"""Serialized (CDR) messages and ROS 2 message-definition text, on either backend.

Used by recorders (MCAP, profile ros2): the bytes are what `ros2 bag` stores (CDR with the
4-byte encapsulation header), the schema is the .msg text with its dependencies as
`ros2 bag` and Foxglove expect (`====...` separator lines and `MSG: pkg/Type` headers).
"""
import importlib
import re

from . import ros

_SEPARATOR = '=' * 80
_IDL_TO_MSG = {'double': 'float64', 'float': 'float32', 'long double': 'float64', 'octet': 'byte',
               'boolean': 'bool', 'uint8': 'uint8', 'int8': 'int8', 'char': 'char', 'string': 'string',
               'wstring': 'wstring'}

if ros.BACKEND == 'rclpy':
    from rclpy.serialization import deserialize_message as _rclpy_deserialize
    from rclpy.serialization import serialize_message as _rclpy_serialize

    def serialize_message(msg) -> bytes:
        """CDR bytes of a message (rclpy.serialization.serialize_message)."""
        return _rclpy_serialize(msg)

    def deserialize_message(data: bytes, msg_type: type):
        """The message of CDR bytes, e.g. from a raw subscription (rclpy.serialization.deserialize_message)."""
        return _rclpy_deserialize(data, msg_type)
else:
    def serialize_message(msg) -> bytes:
        """CDR bytes of a message (the embedded XCDR1 codec, as rmw_cyclonedds writes it)."""
        return type(msg)._cdr_encode(msg)

    def deserialize_message(data: bytes, msg_type: type):
        """The message of CDR bytes, e.g. from a raw subscription (the embedded codec)."""
        return msg_type._cdr_decode(data)


def type_name(msg_type: type) -> str:
    """'pkg/msg/Type' of a message class."""
    name = getattr(msg_type, '_ROSIDL_NAME', None)
    if name:
        return name
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


def _resolve(name: str) -> type:
    pkg, _, typ = name.replace('/msg/', '/').partition('/')
    return getattr(importlib.import_module(f'{pkg}.msg') if ros.BACKEND == 'rclpy'
                   else getattr(importlib.import_module('rov_msgs_py.msg'), pkg), typ)


def _field_line(idl_type: str, name: str, deps: list) -> str:
    """One .msg line from rosidl's get_fields_and_field_types() spelling."""
    m = re.fullmatch(r'sequence<(.+?)(?:, (\d+))?>', idl_type)
    suffix = ''
    if m:
        idl_type, suffix = m.group(1), f'[<={m.group(2)}]' if m.group(2) else '[]'
    else:
        m = re.fullmatch(r'(.+)\[(\d+)\]', idl_type)
        if m:
            idl_type, suffix = m.group(1), f'[{m.group(2)}]'
    if '/' in idl_type:
        deps.append(idl_type)
        base = idl_type
    else:
        s = re.fullmatch(r'(w?string)<(\d+)>', idl_type)
        base = f'{s.group(1)}<={s.group(2)}' if s else _IDL_TO_MSG.get(idl_type, idl_type)
    return f'{base}{suffix} {name}'


def _constant_lines(msg_type: type) -> list:
    consts = getattr(msg_type, '_CONSTANTS', None)
    if consts is None:
        consts = {}
        meta = type(msg_type)
        for key in dir(meta):
            if key.isupper() and not key.startswith('_'):
                consts[key] = (None, getattr(msg_type, key))
    lines = []
    for key, (rosidl_type, value) in consts.items():
        if isinstance(value, bytes):
            lines.append(f'byte {key}={value[0]}')
        else:
            lines.append(f'{rosidl_type or "int32"} {key}={value}')
    return lines


def _body(msg_type: type, deps: list) -> str:
    lines = _constant_lines(msg_type)
    lines += [_field_line(t, n, deps) for n, t in msg_type.get_fields_and_field_types().items()]
    return '\n'.join(lines)


def message_definition(msg_type: type) -> str:
    """The full ros2msg schema text of a message class, dependencies appended once each."""
    deps: list = []
    parts = [_body(msg_type, deps)]
    seen = {type_name(msg_type)}
    while deps:
        dep = deps.pop(0)
        full = dep if '/msg/' in dep else dep.replace('/', '/msg/', 1)
        if full in seen:
            continue
        seen.add(full)
        parts.append(f'{_SEPARATOR}\nMSG: {dep.replace("/msg/", "/")}\n{_body(_resolve(full), deps)}')
    return '\n'.join(parts) + '\n'
