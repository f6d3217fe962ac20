"""
RIHS01 interface type hashes (ROS REP 2011), computed the way ROS 2 Jazzy computes them.

ROS 2 Jazzy tools and rmw_cyclonedds_cpp read a message type's hash from the
``typehash=RIHS01_<hex>;`` entry of each endpoint's DDS USER_DATA. The hash is defined by
``rosidl_generator_type_description`` (package version 4.6, the Jazzy release): the SHA-256 of a
canonical JSON text of the type's ``type_description_interfaces/msg/TypeDescription`` (the type
itself plus every type it references, transitively, sorted by name), each field reduced to name,
field type id, capacity, string capacity and nested type name (default values are removed before
hashing). This module reproduces that algorithm on a structural description of the type.

It is hand-written because no maintained PyPI package computes REP 2011 hashes without a ROS 2
installation (``rosidl_generator_type_description`` needs ``rosidl_parser`` and ``.idl`` files).

Descriptions can be built three ways:

- by hand, from :class:`FieldDescription` / :class:`IndividualTypeDescription`;
- from Cyclone DDS ``IdlStruct`` classes named as ROS 2 maps them (``pkg::msg::dds_::T_``), by
  reading their field annotations (:func:`describe_idl_struct`);
- from rosidl-style Python message classes exposing ``get_fields_and_field_types()``
  (:func:`describe_rosidl_class`), which is what real rosidl classes do.

There is no middleware import in the hashing itself; only :func:`describe_idl_struct` inspects
Cyclone DDS type annotations.
"""

from dataclasses import dataclass
import hashlib
import json
import re
import typing
from typing import Dict, Iterable, List, Mapping, Tuple

RIHS01_PREFIX = 'RIHS01_'
RIHS01_PATTERN = re.compile(r'^RIHS01_([0-9a-f]{64})$')

# Field type ids of type_description_interfaces/msg/FieldType.msg (Jazzy).
FIELD_TYPE_NOT_SET = 0
FIELD_TYPE_NESTED_TYPE = 1
FIELD_TYPE_INT8 = 2
FIELD_TYPE_UINT8 = 3
FIELD_TYPE_INT16 = 4
FIELD_TYPE_UINT16 = 5
FIELD_TYPE_INT32 = 6
FIELD_TYPE_UINT32 = 7
FIELD_TYPE_INT64 = 8
FIELD_TYPE_UINT64 = 9
FIELD_TYPE_FLOAT = 10
FIELD_TYPE_DOUBLE = 11
FIELD_TYPE_LONG_DOUBLE = 12
FIELD_TYPE_CHAR = 13
FIELD_TYPE_WCHAR = 14
FIELD_TYPE_BOOLEAN = 15
FIELD_TYPE_BYTE = 16
FIELD_TYPE_STRING = 17
FIELD_TYPE_WSTRING = 18
FIELD_TYPE_FIXED_STRING = 19
FIELD_TYPE_FIXED_WSTRING = 20
FIELD_TYPE_BOUNDED_STRING = 21
FIELD_TYPE_BOUNDED_WSTRING = 22
# A container of value type v has id v + offset (FieldType.msg: *_ARRAY = 48 + v, ...).
# Capacity: the array size, or the bound of a bounded sequence, as the Jazzy generator (4.6)
# writes it (its field_type_capacity uses maximum_size when the type has one).
ARRAY_OFFSET = 48
BOUNDED_SEQUENCE_OFFSET = 96
UNBOUNDED_SEQUENCE_OFFSET = 144

# rosidl basic type names (as in IDL and in rosidl's get_fields_and_field_types()).
_ROSIDL_BASIC_TYPE_IDS = {
    'int8': FIELD_TYPE_INT8,
    'uint8': FIELD_TYPE_UINT8,
    'int16': FIELD_TYPE_INT16,
    'uint16': FIELD_TYPE_UINT16,
    'int32': FIELD_TYPE_INT32,
    'uint32': FIELD_TYPE_UINT32,
    'int64': FIELD_TYPE_INT64,
    'uint64': FIELD_TYPE_UINT64,
    'float': FIELD_TYPE_FLOAT,
    'double': FIELD_TYPE_DOUBLE,
    'long double': FIELD_TYPE_LONG_DOUBLE,
    'char': FIELD_TYPE_CHAR,
    'wchar': FIELD_TYPE_WCHAR,
    'boolean': FIELD_TYPE_BOOLEAN,
    'octet': FIELD_TYPE_BYTE,
    # .msg spellings, accepted for convenience; .msg 'char' is uint8 and 'byte' is octet in rosidl.
    'float32': FIELD_TYPE_FLOAT,
    'float64': FIELD_TYPE_DOUBLE,
    'bool': FIELD_TYPE_BOOLEAN,
    'byte': FIELD_TYPE_BYTE,
}

# Cyclone DDS Python annotation tags (cyclonedds.idl.types) -> field type id.
_IDL_BASIC_TYPE_IDS = {
    'int8': FIELD_TYPE_INT8,
    'uint8': FIELD_TYPE_UINT8,
    'int16': FIELD_TYPE_INT16,
    'uint16': FIELD_TYPE_UINT16,
    'int32': FIELD_TYPE_INT32,
    'uint32': FIELD_TYPE_UINT32,
    'int64': FIELD_TYPE_INT64,
    'uint64': FIELD_TYPE_UINT64,
    'float32': FIELD_TYPE_FLOAT,
    'float64': FIELD_TYPE_DOUBLE,
    'char': FIELD_TYPE_CHAR,
    'wchar': FIELD_TYPE_WCHAR,
    'byte': FIELD_TYPE_BYTE,
}
# Plain Python annotations as Cyclone DDS maps them (int is int64, float is float64).
_PY_BASIC_TYPE_IDS = {
    bool: FIELD_TYPE_BOOLEAN,
    int: FIELD_TYPE_INT64,
    float: FIELD_TYPE_DOUBLE,
    str: FIELD_TYPE_STRING,
}

_DDS_TYPENAME = re.compile(r'^(\w+)::(msg|srv|action)::dds_::(\w+)_$')


@dataclass(frozen=True)
class FieldDescription:
    """
    One field of a type description (type_description_interfaces/msg/Field + FieldType).

    ``capacity`` is the array size or sequence bound (0 if none); ``string_capacity`` the bound of
    a bounded string or of the strings in a container (0 if none); ``nested_type_name`` the rosidl
    name (``pkg/msg/T``) of a nested message type, else ''.
    """

    name: str
    type_id: int
    capacity: int = 0
    string_capacity: int = 0
    nested_type_name: str = ''

    def to_dict(self) -> dict:
        """Return the field as rosidl_generator_type_description serializes it for hashing."""
        return {
            'name': self.name,
            'type': {
                'type_id': self.type_id,
                'capacity': self.capacity,
                'string_capacity': self.string_capacity,
                'nested_type_name': self.nested_type_name,
            },
        }


@dataclass(frozen=True)
class IndividualTypeDescription:
    """A type name (``pkg/msg/T``) and its ordered fields."""

    type_name: str
    fields: Tuple[FieldDescription, ...]

    def to_dict(self) -> dict:
        return {'type_name': self.type_name, 'fields': [f.to_dict() for f in self.fields]}


TypeMap = Mapping[str, IndividualTypeDescription]


def full_type_description(type_name: str, type_map: TypeMap) -> dict:
    """
    Return the TypeDescription of ``type_name``.

    The type and all types it references, sorted by name.

    Mirrors ``extract_full_type_description`` of rosidl_generator_type_description. Raises KeyError
    naming the type when a referenced type is missing from ``type_map``.
    """
    top = _lookup(type_name, type_map, type_name)
    references = set()
    queue = [f.nested_type_name for f in top.fields if f.nested_type_name]
    while queue:
        name = queue.pop()
        if name not in references:
            references.add(name)
            queue.extend(
                f.nested_type_name
                for f in _lookup(name, type_map, type_name).fields
                if f.nested_type_name
            )
    return {
        'type_description': top.to_dict(),
        'referenced_type_descriptions': [type_map[n].to_dict() for n in sorted(references)],
    }


def hash_full_description(description: dict) -> str:
    """
    RIHS01 string of a full TypeDescription dict (as returned by :func:`full_type_description`).

    Same JSON settings as ``calculate_type_hash``: no indentation, ', ' and ': ' separators, keys
    in insertion order, ASCII only. ``default_value`` entries, if present, are not part of the
    hash.
    """
    stripped = {
        'type_description': _strip_defaults(description['type_description']),
        'referenced_type_descriptions': [
            _strip_defaults(d) for d in description['referenced_type_descriptions']
        ],
    }
    text = json.dumps(
        stripped,
        skipkeys=False,
        ensure_ascii=True,
        check_circular=True,
        allow_nan=False,
        indent=None,
        separators=(', ', ': '),
        sort_keys=False,
    )
    return RIHS01_PREFIX + hashlib.sha256(text.encode('utf-8')).hexdigest()


def type_hash(type_name: str, type_map: TypeMap) -> str:
    """RIHS01 hash string of ``type_name`` given descriptions of it and all types it references."""
    return hash_full_description(full_type_description(type_name, type_map))


def parse_type_hash(rihs: str) -> bytes:
    """Return the 32 hash bytes of a ``RIHS01_<64 hex>`` string; ValueError for anything else."""
    match = RIHS01_PATTERN.match(rihs)
    if match is None:
        raise ValueError(f'not a RIHS01 type hash string: {rihs!r}')
    return bytes.fromhex(match.group(1))


def user_data_entry(rihs: str) -> bytes:
    """USER_DATA entry for an endpoint: ``typehash=<rihs>;`` (rmw_dds_common's encoding)."""
    parse_type_hash(rihs)
    return f'typehash={rihs};'.encode('ascii')


def parse_user_data(data: bytes) -> Dict[str, str]:
    """
    Parse ``key=value;key=value;`` USER_DATA (rmw's key/value encoding) into a dict.

    Entries without '=' are ignored, as rmw::impl::cpp::parse_key_value does.
    """
    result = {}
    for item in data.decode('utf-8', errors='replace').split(';'):
        key, sep, value = item.partition('=')
        if sep and key:
            result[key] = value
    return result


def rosidl_name_from_dds_typename(typename: str) -> str:
    """``pkg::msg::dds_::T_`` -> ``pkg/msg/T`` (ROS 2's DDS type name mapping, inverted)."""
    match = _DDS_TYPENAME.match(typename)
    if match is None:
        raise ValueError(
            f"DDS type name {typename!r} does not follow ROS 2's 'pkg::msg::dds_::T_' mapping"
        )
    return f'{match.group(1)}/{match.group(2)}/{match.group(3)}'


def describe_idl_struct(cls: type) -> Dict[str, IndividualTypeDescription]:
    """
    Type descriptions of a Cyclone DDS IdlStruct class and every struct it nests, by rosidl name.

    The class must carry a ROS 2 DDS type name (``typename='pkg::msg::dds_::T_'``). Field types
    come from the class annotations (cyclonedds.idl.types): basic types,
    ``str``/``bounded_str[N]``, ``array[T, N]``, ``sequence[T]``, ``sequence[T, N]``, typedefs and
    nested IdlStructs.
    """
    out: Dict[str, IndividualTypeDescription] = {}
    _describe_idl_into(cls, out)
    return out


def idl_type_hash(cls: type) -> str:
    """RIHS01 hash of a Cyclone DDS IdlStruct class named ``pkg::msg::dds_::T_``."""
    found = _IDL_HASH_CACHE.get(cls)
    if found is None:
        found = type_hash(_idl_rosidl_name(cls), describe_idl_struct(cls))
        _IDL_HASH_CACHE[cls] = found
    return found


def clear_hash_cache() -> None:
    """Forget the cached hashes of :func:`idl_type_hash` (for benchmarks)."""
    _IDL_HASH_CACHE.clear()


def describe_rosidl_fields(
    type_name: str, fields_and_types: Iterable[Tuple[str, str]]
) -> IndividualTypeDescription:
    """
    Describe one type from rosidl-style (field name, type string) pairs.

    Type strings as rosidl's generated Python ``get_fields_and_field_types()`` gives them:
    ``int32``, ``double``, ``octet``, ``boolean``, ``string``, ``string<256>`` (or the .msg
    spelling ``string<=256``), ``double[36]``,
    ``sequence<double>``, ``sequence<double, 5>``, ``geometry_msgs/Pose``,
    ``sequence<diagnostic_msgs/KeyValue>``.
    """
    return IndividualTypeDescription(
        type_name, tuple(_rosidl_field(name, spec) for name, spec in fields_and_types)
    )


def describe_rosidl_class(cls: type, resolve=None) -> Dict[str, IndividualTypeDescription]:
    """
    Descriptions of a rosidl-style message class and the message classes it references.

    ``cls`` must provide ``get_fields_and_field_types()`` (ordered). Its rosidl name is read from
    ``cls._ROSIDL_NAME`` (or ``cls._rosidl_type_name``) if present, else derived from a rosidl
    module path (``nav_msgs.msg._odometry`` -> ``nav_msgs/msg/Odometry``). ``resolve(type_name)``
    returns the class of a nested ``pkg/msg/T``; by default it imports ``pkg.msg`` and takes
    attribute ``T``.
    """
    resolve = resolve or _import_rosidl_class
    out: Dict[str, IndividualTypeDescription] = {}
    pending: List[type] = [cls]
    while pending:
        current = pending.pop()
        name = rosidl_class_type_name(current)
        if name in out:
            continue
        description = describe_rosidl_fields(name, current.get_fields_and_field_types().items())
        out[name] = description
        for field in description.fields:
            if field.nested_type_name and field.nested_type_name not in out:
                pending.append(resolve(field.nested_type_name))
    return out


def rosidl_class_type_name(cls: type) -> str:
    """``pkg/msg/T`` of a rosidl-style message class."""
    explicit = getattr(cls, '_ROSIDL_NAME', None) or getattr(cls, '_rosidl_type_name', None)
    if explicit:
        return explicit
    parts = cls.__module__.split('.')
    if len(parts) >= 2 and parts[1] in ('msg', 'srv', 'action'):
        return f'{parts[0]}/{parts[1]}/{cls.__name__}'
    raise ValueError(f'cannot tell the rosidl type name of {cls.__module__}.{cls.__qualname__}')


def rosidl_type_hash(cls: type, resolve=None) -> str:
    """RIHS01 hash of a rosidl-style message class (see :func:`describe_rosidl_class`)."""
    return type_hash(rosidl_class_type_name(cls), describe_rosidl_class(cls, resolve))


def message_type_hash(cls: type) -> str:
    """
    RIHS01 hash of a message class, embedded (``rclpy_cyclonedds.msgs``) or rosidl.

    Embedded classes (Cyclone DDS IdlStructs) are described from their DDS field annotations, so
    the hash describes what goes on the wire; rosidl-style classes from
    ``get_fields_and_field_types()``, nested classes looked up in ``rclpy_cyclonedds.msgs``'s
    package namespaces (``msgs.std_msgs.Header``) or else imported (``std_msgs.msg``).
    """
    if isinstance(getattr(cls, '__idl_typename__', None), str):
        return idl_type_hash(cls)
    return rosidl_type_hash(cls, resolve_message_class)


def resolve_message_class(type_name: str) -> type:
    """Return the class of ``pkg/msg/T`` in ``rclpy_cyclonedds.msgs``, else imported."""
    from . import msgs

    package, _, name = type_name.split('/')
    namespace = getattr(msgs, package, None)
    found = getattr(namespace, name, None) if namespace is not None else None
    return found if found is not None else _import_rosidl_class(type_name)


_IDL_HASH_CACHE: Dict[type, str] = {}

_SEQUENCE_SPEC = re.compile(r'^sequence<\s*(.+?)\s*(?:,\s*(\d+)\s*)?>$')
_ARRAY_SPEC = re.compile(r'^(.+?)\[(\d+)\]$')
_BOUNDED_STRING_SPEC = re.compile(r'^(w?string)(?:<=(\d+)|<(\d+)>)$')


def _lookup(name: str, type_map: TypeMap, top: str) -> IndividualTypeDescription:
    try:
        return type_map[name]
    except KeyError:
        raise KeyError(
            f'type description of {name!r} (referenced by {top!r}) is missing'
        ) from None


def _strip_defaults(individual: dict) -> dict:
    return {
        'type_name': individual['type_name'],
        'fields': [
            {k: v for k, v in f.items() if k != 'default_value'} for f in individual['fields']
        ],
    }


def _rosidl_value_type(spec: str) -> Tuple[int, int, str]:
    """(value type id, string capacity, nested type name) of a non-container rosidl type string."""
    spec = spec.strip()
    if spec in _ROSIDL_BASIC_TYPE_IDS:
        return _ROSIDL_BASIC_TYPE_IDS[spec], 0, ''
    if spec == 'string':
        return FIELD_TYPE_STRING, 0, ''
    if spec == 'wstring':
        return FIELD_TYPE_WSTRING, 0, ''
    bounded = _BOUNDED_STRING_SPEC.match(spec)
    if bounded:
        kind = (
            FIELD_TYPE_BOUNDED_STRING
            if bounded.group(1) == 'string'
            else FIELD_TYPE_BOUNDED_WSTRING
        )
        return kind, int(bounded.group(2) or bounded.group(3)), ''
    parts = spec.split('/')
    if len(parts) == 2 and all(parts):
        return FIELD_TYPE_NESTED_TYPE, 0, f'{parts[0]}/msg/{parts[1]}'
    if len(parts) == 3 and all(parts):
        return FIELD_TYPE_NESTED_TYPE, 0, spec
    raise ValueError(f'unsupported rosidl field type {spec!r}')


def _rosidl_field(name: str, spec: str) -> FieldDescription:
    spec = spec.strip()
    sequence = _SEQUENCE_SPEC.match(spec)
    if sequence:
        value_id, string_capacity, nested = _rosidl_value_type(sequence.group(1))
        if sequence.group(2) is not None:
            return FieldDescription(
                name,
                value_id + BOUNDED_SEQUENCE_OFFSET,
                int(sequence.group(2)),
                string_capacity,
                nested,
            )
        return FieldDescription(
            name, value_id + UNBOUNDED_SEQUENCE_OFFSET, 0, string_capacity, nested
        )
    array = _ARRAY_SPEC.match(spec)
    if array:
        value_id, string_capacity, nested = _rosidl_value_type(array.group(1))
        return FieldDescription(
            name, value_id + ARRAY_OFFSET, int(array.group(2)), string_capacity, nested
        )
    value_id, string_capacity, nested = _rosidl_value_type(spec)
    return FieldDescription(name, value_id, 0, string_capacity, nested)


def _import_rosidl_class(type_name: str) -> type:
    import importlib

    package, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def _idl_rosidl_name(cls: type) -> str:
    typename = getattr(cls, '__idl_typename__', None)
    if not isinstance(typename, str):
        raise TypeError(f'{cls!r} is not a Cyclone DDS IdlStruct class')
    return rosidl_name_from_dds_typename(typename)


def _is_idl_struct(annotation) -> bool:
    from cyclonedds.idl import IdlStruct

    return isinstance(annotation, type) and issubclass(annotation, IdlStruct)


def _describe_idl_into(cls: type, out: Dict[str, IndividualTypeDescription]) -> str:
    name = _idl_rosidl_name(cls)
    if name in out:
        return name
    hints = typing.get_type_hints(cls, include_extras=True)
    fields = []
    for field_name, annotation in hints.items():
        fields.append(_idl_field(field_name, annotation, out, cls))
    out[name] = IndividualTypeDescription(name, tuple(fields))
    return name


def _idl_value_type(annotation, out, owner) -> Tuple[int, int, str]:
    """(value type id, string capacity, nested type name) of a non-container IDL annotation."""
    from cyclonedds.idl import types as idl_types

    if _is_idl_struct(annotation):
        return FIELD_TYPE_NESTED_TYPE, 0, _describe_idl_into(annotation, out)
    if annotation in _PY_BASIC_TYPE_IDS:
        return _PY_BASIC_TYPE_IDS[annotation], 0, ''
    if typing.get_origin(annotation) is typing.Annotated:
        base, *meta = typing.get_args(annotation)
        for tag in meta:
            if isinstance(tag, str) and tag in _IDL_BASIC_TYPE_IDS:
                return _IDL_BASIC_TYPE_IDS[tag], 0, ''
            if isinstance(tag, idl_types.bounded_str):
                return FIELD_TYPE_BOUNDED_STRING, tag.max_length, ''
            if isinstance(tag, idl_types.typedef):
                return _idl_value_type(tag.subtype, out, owner)
    raise TypeError(
        f'{owner.__qualname__}: unsupported field annotation {annotation!r} for a ROS type'
    )


def _idl_field(name: str, annotation, out, owner) -> FieldDescription:
    from cyclonedds.idl import types as idl_types

    if typing.get_origin(annotation) is typing.Annotated:
        for tag in typing.get_args(annotation)[1:]:
            if isinstance(tag, idl_types.typedef):
                return _idl_field(name, tag.subtype, out, owner)
            if isinstance(tag, idl_types.array):
                value_id, string_capacity, nested = _idl_value_type(tag.subtype, out, owner)
                return FieldDescription(
                    name, value_id + ARRAY_OFFSET, tag.length, string_capacity, nested
                )
            if isinstance(tag, idl_types.sequence):
                value_id, string_capacity, nested = _idl_value_type(tag.subtype, out, owner)
                if tag.max_length:
                    return FieldDescription(
                        name,
                        value_id + BOUNDED_SEQUENCE_OFFSET,
                        tag.max_length,
                        string_capacity,
                        nested,
                    )
                return FieldDescription(
                    name, value_id + UNBOUNDED_SEQUENCE_OFFSET, 0, string_capacity, nested
                )
    value_id, string_capacity, nested = _idl_value_type(annotation, out, owner)
    return FieldDescription(name, value_id, 0, string_capacity, nested)
