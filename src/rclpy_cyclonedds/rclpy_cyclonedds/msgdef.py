"""
Message classes of the embedded runtime.

rosidl-compatible Python classes that are also Cyclone DDS ``IdlStruct`` types, plus a generated
XCDR1 codec.

Each class is made by :func:`define` from a field table and is

* an ``IdlStruct`` named ``pkg::msg::dds_::T_`` (final extensibility), so that a
  ``cyclonedds.topic.Topic`` made from it announces the same type (and XTypes type
  information) as rmw_cyclonedds_cpp does for ``pkg/msg/T``;
* a rosidl-like message: keyword constructor with rosidl's defaults (nested messages
  default-constructed, ``double[N]`` as a zeroed ``numpy.ndarray``, ``sequence<double>``
  as ``array.array('d')``, ``byte`` as a length-1 ``bytes``), field assignment checked as
  rosidl's setters check it (an ``AssertionError``), unknown constructor keywords and
  unknown attributes rejected, ``__eq__``/``__repr__``, ``get_fields_and_field_types()``.

Introspection for later tooling (type hashes, ``ros_discovery_info``):
``cls._ROSIDL_NAME`` ('std_msgs/msg/Float64MultiArray'), ``cls._DDS_TYPENAME``
('std_msgs::msg::dds_::Float64MultiArray_'), ``cls._FIELDS`` (a tuple of :class:`Field`),
``cls._CONSTANTS`` ({name: (rosidl type, value)}).

The wire codec (``cls._cdr_encode(msg) -> bytes`` with the 4-byte encapsulation header,
``cls._cdr_decode(data) -> msg``) is generated Python source per type: consecutive
primitive fields are packed with one ``struct.Struct`` and alignment follows XCDR1
(primitives aligned to their size, 8 for 8-byte types, relative to the payload start),
as rmw_cyclonedds_cpp writes it. It is an order of magnitude faster than the generic
cyclonedds Python serializer, which matters for in-process dispatch.
"""

import array
from collections import UserList, UserString
from collections.abc import Sequence, Set
import math
import struct
import sys

from cyclonedds.idl import IdlMeta, IdlStruct
from cyclonedds.idl import types as _t
import numpy as np

__all__ = ['Field', 'RosMessage', 'copy_message', 'define', 'PRIMITIVES']

# rosidl primitive name -> (struct char, size, cyclonedds annotation, python kind, default)
PRIMITIVES = {
    'bool': ('?', 1, bool, 'bool', False),
    'byte': ('c', 1, _t.byte, 'byte', b'\x00'),
    'char': ('B', 1, _t.uint8, 'int', 0),
    'int8': ('b', 1, _t.int8, 'int', 0),
    'uint8': ('B', 1, _t.uint8, 'int', 0),
    'int16': ('h', 2, _t.int16, 'int', 0),
    'uint16': ('H', 2, _t.uint16, 'int', 0),
    'int32': ('i', 4, _t.int32, 'int', 0),
    'uint32': ('I', 4, _t.uint32, 'int', 0),
    'int64': ('q', 8, _t.int64, 'int', 0),
    'uint64': ('Q', 8, _t.uint64, 'int', 0),
    'float32': ('f', 4, _t.float32, 'float', 0.0),
    'float64': ('d', 8, _t.float64, 'float', 0.0),
}
_INT_RANGE = {
    'char': (0, 255),
    'int8': (-128, 127),
    'uint8': (0, 255),
    'int16': (-32768, 32767),
    'uint16': (0, 65535),
    'int32': (-(2**31), 2**31 - 1),
    'uint32': (0, 2**32 - 1),
    'int64': (-(2**63), 2**63 - 1),
    'uint64': (0, 2**64 - 1),
}
_FLOAT_MAX = {'float32': 3.402823466e38, 'float64': 1.7976931348623157e308}
# rosidl's names in get_fields_and_field_types()
_ROSIDL_TYPE_NAME = {'float64': 'double', 'float32': 'float', 'byte': 'octet', 'bool': 'boolean'}
_NP_DTYPE = {
    'float64': np.float64,
    'float32': np.float32,
    'int32': np.int32,
    'uint32': np.uint32,
    'int64': np.int64,
    'uint64': np.uint64,
    'int16': np.int16,
    'uint16': np.uint16,
    'int8': np.int8,
    'uint8': np.uint8,
    'bool': np.bool_,
}
_ARRAY_TYPECODE = {
    'float64': 'd',
    'float32': 'f',
    'int32': 'i',
    'uint32': 'I',
    'int64': 'q',
    'uint64': 'Q',
    'int16': 'h',
    'uint16': 'H',
    'int8': 'b',
    'uint8': 'B',
}
_LITTLE = sys.byteorder == 'little'


class Field:
    """
    One field of a message.

    ``name``; ``kind`` 'prim' | 'string' | 'msg'; ``type`` the rosidl primitive name, 'string',
    or the message class; ``container`` None | 'array' | 'sequence'; ``size`` the array length
    (or the sequence bound, 0 = unbounded).
    """

    __slots__ = ('name', 'kind', 'type', 'container', 'size', 'default')

    def __init__(self, name, kind, type_, container=None, size=0, default=None):
        self.name, self.kind, self.type, self.container, self.size = (
            name,
            kind,
            type_,
            container,
            size,
        )
        self.default = default

    @property
    def type_name(self):
        """Rosidl's spelling, as in get_fields_and_field_types()."""
        if self.kind == 'msg':
            base = self.type._ROSIDL_NAME.replace('/msg/', '/')
        elif self.kind == 'string':
            base = 'string'
        else:
            base = _ROSIDL_TYPE_NAME.get(self.type, self.type)
        if self.container == 'array':
            return f'{base}[{self.size}]'
        if self.container == 'sequence':
            return f'sequence<{base}, {self.size}>' if self.size else f'sequence<{base}>'
        return base

    def __repr__(self):
        return f'Field({self.name!r}, {self.type_name!r})'


_new = object.__new__


class RosMessage:
    """
    Mixin of the embedded message classes (see the module docstring).

    Deliberately not an IdlStruct itself: an IdlStruct base would become an XTypes base type
    and change the type information, and peers with the plain ROS 2 definition would not match.
    """

    _ROSIDL_NAME = ''
    _DDS_TYPENAME = ''
    _FIELDS = ()
    _CONSTANTS = {}
    _CHECKS = {}

    def __init__(self, **kwargs):
        fields = self._FIELD_NAMES
        if kwargs:
            assert all(k in fields for k in kwargs), (
                'Invalid arguments passed to constructor: %s'
                % ', '.join(sorted(k for k in kwargs if k not in fields))
            )
        for f in self._FIELDS:
            if f.name in kwargs:
                setattr(self, f.name, kwargs[f.name])
            else:
                self.__dict__[f.name] = _default(f)

    def __setattr__(self, name, value):
        check = self._CHECKS.get(name)
        if check is None:
            raise AttributeError(f"'{type(self).__name__}' object has no attribute '{name}'")
        self.__dict__[name] = check(value)

    def __eq__(self, other):
        if not isinstance(other, self.__class__):
            return False
        for f in self._FIELDS:
            a, b = self.__dict__[f.name], other.__dict__[f.name]
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if not np.array_equal(np.asarray(a), np.asarray(b)):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None

    def __repr__(self):
        args = ', '.join(f'{f.name}={self.__dict__[f.name]!r}' for f in self._FIELDS)
        pkg, kind, _ = self._ROSIDL_NAME.split('/')
        return f'{pkg}.{kind}.{type(self).__name__}({args})'

    def __copy__(self):
        c = _new(type(self))
        c.__dict__.update(self.__dict__)
        return c

    def __deepcopy__(self, memo):
        return copy_message(self)

    @classmethod
    def get_fields_and_field_types(cls):
        return {f.name: f.type_name for f in cls._FIELDS}

    # cyclonedds' own (generic) serializer is replaced by the generated codec
    def serialize(self, buffer=None, endianness=None, use_version_2=None):
        return type(self)._cdr_encode(self)

    @classmethod
    def deserialize(cls, data, has_header=True, use_version_2=None):
        return cls._cdr_decode(bytes(data))


def copy_message(msg):
    """
    Return a deep copy of a message, without a CDR round trip and without setter checks.

    Every mutable value is copied (nested messages, ``numpy`` arrays, ``array.array`` and list
    sequences); strings and bytes are shared, as they cannot change. The values were checked
    when they were set, so the copy skips the checks. The copy holds what a CDR round trip would
    give: a float64 field set to a float subclass (a ``numpy.float64``) becomes a plain float, a
    float32 field is rounded to single precision, so a subscriber computes with the same numbers
    whether its publisher is in its process or not. The copier of each type is
    generated straight-line source with nested messages inlined (one call per message, not per
    nested message). Intra-process delivery gives each subscription its own copy made this way
    (intraprocess.py).
    """
    cls = type(msg)
    copier = _COPIERS.get(cls)
    if copier is None:
        copier = _COPIERS[cls] = _make_copier(cls)
    return copier(msg)


_COPIERS = {}
_IMMUTABLE = (bytes, str, tuple, int, float, bool)


def _copy_values(v):
    """Copy a primitive array or sequence as stored (ndarray, array.array, list...)."""
    t = type(v)
    if t is np.ndarray:
        return v.copy()
    if t is array.array or t is list:
        return v[:]
    return v if t in _IMMUTABLE else list(v)


def _copy_messages(v):
    return [copy_message(x) for x in v]


_F32 = struct.Struct('<f')


def _float32(v):
    """Round a float to single precision, as CDR float32 carries it."""
    return _F32.unpack(_F32.pack(v))[0]


def _make_copier(cls):
    """Generate the copier of ``cls`` (see copy_message)."""
    env = {
        '_new': _new,
        '_copy_values': _copy_values,
        '_copy_messages': _copy_messages,
        '_float': float,
        '_float32': _float32,
    }
    lines = []
    counter = [0]

    def emit(typ, src):
        """Lines that copy message ``src`` (an expression) of ``typ``; the copy's name."""
        i = counter[0]
        counter[0] += 1
        env[f'T{i}'] = typ
        lines.append(f'    s{i} = {src}.__dict__')
        lines.append(f'    c{i} = _new(T{i})')
        lines.append(f'    d{i} = c{i}.__dict__')
        lines.append(f'    d{i}.update(s{i})')
        for f in typ._FIELDS:
            key = repr(f.name)
            if f.container is None and f.kind == 'msg':
                sub = emit(f.type, f's{i}[{key}]')
                lines.append(f'    d{i}[{key}] = {sub}')
            elif f.container is not None:
                how = '_copy_messages' if f.kind == 'msg' else '_copy_values'
                lines.append(f'    d{i}[{key}] = {how}(s{i}[{key}])')
            elif f.kind == 'prim' and f.type in ('float64', 'float32'):
                how = '_float' if f.type == 'float64' else '_float32'
                lines.append(f'    d{i}[{key}] = {how}(s{i}[{key}])')
        return f'c{i}'

    result = emit(cls, 'm')
    source = 'def copier(m):\n' + '\n'.join(lines) + f'\n    return {result}\n'
    exec(compile(source, f'<copier {cls._ROSIDL_NAME}>', 'exec'), env)
    return env['copier']


def _default(f):
    d = f.default
    if f.container == 'array':
        if f.kind == 'prim':
            arr = (
                np.zeros(f.size, dtype=_NP_DTYPE[f.type])
                if f.type in _NP_DTYPE
                else [PRIMITIVES[f.type][4]] * f.size
            )
            if d is not None:
                arr[:] = d
            return arr
        if f.kind == 'string':
            return [''] * f.size
        return [f.type() for _ in range(f.size)]
    if f.container == 'sequence':
        if f.kind == 'prim' and f.type in _ARRAY_TYPECODE:
            return array.array(_ARRAY_TYPECODE[f.type], d or ())
        return list(d or ())
    if f.kind == 'msg':
        return f.type()
    if d is not None:
        return d
    if f.kind == 'string':
        return ''
    return PRIMITIVES[f.type][4]


# --- rosidl-like setter checks ------------------------------------------------------

_LIST_TUPLE = (list, tuple)


def _seq_like(value):
    if type(value) in _LIST_TUPLE:  # the common case, without the slower ABC checks
        return True
    return (isinstance(value, (Sequence, Set, UserList))) and not isinstance(
        value, (str, UserString)
    )


def _make_check(f, cls_name):
    name = f.name
    msg_prefix = f"The '{name}' field must be "

    def scalar_check(prim):
        kind = PRIMITIVES[prim][3]
        if kind == 'float':
            lim = _FLOAT_MAX[prim]
            if prim == 'float64':
                # every Python float is in [-max, max], inf or nan: the range test is the type test
                def ok(v):
                    return isinstance(v, float)
            else:

                def ok(v):
                    return isinstance(v, float) and (
                        -lim <= v <= lim or math.isinf(v) or math.isnan(v)
                    )

            desc = f"of type 'float' and in [{-lim}, {lim}]"
        elif kind == 'int':
            lo, hi = _INT_RANGE[prim]

            def ok(v):
                return isinstance(v, int) and lo <= v <= hi

            desc = f"of type 'int' and an integer in [{lo}, {hi}]"
        elif kind == 'bool':

            def ok(v):
                return isinstance(v, bool)

            desc = "of type 'bool'"
        else:  # byte

            def ok(v):
                return isinstance(v, bytes) and len(v) == 1

            desc = "of type 'bytes' of length 1"
        return ok, desc

    if f.container is None:
        if f.kind == 'msg':
            typ = f.type

            def check(v):
                assert isinstance(v, typ), msg_prefix + f"a sub message of type '{typ.__name__}'"
                return v
        elif f.kind == 'string':

            def check(v):
                assert isinstance(v, str), msg_prefix + "of type 'str'"
                return v
        else:
            ok, desc = scalar_check(f.type)

            def check(v):
                assert ok(v), msg_prefix + desc
                return v

        return check

    if f.kind == 'prim':
        ok, desc = scalar_check(f.type)
        if f.container == 'array':
            n = f.size
            dtype = _NP_DTYPE.get(f.type)

            def check(v):
                if isinstance(v, np.ndarray):
                    assert v.dtype == dtype and v.size == n, (
                        msg_prefix
                        + f"a numpy array with dtype '{np.dtype(dtype).name}' and size {n}"
                    )
                    return v
                assert _seq_like(v) and len(v) == n and all(ok(x) for x in v), (
                    msg_prefix + f'a set or sequence with length {n} and each value {desc}'
                )
                return np.array(v, dtype=dtype)

            return check
        typecode = _ARRAY_TYPECODE.get(f.type)
        bound = f.size
        plain = {float} if f.type == 'float64' else None

        def check(v):
            if (
                plain is not None
                and type(v) in _LIST_TUPLE
                and (not bound or len(v) <= bound)
                and set(map(type, v)) <= plain
            ):
                return array.array(typecode, v)  # fast path, same result as the general one
            if typecode is not None and isinstance(v, array.array):
                assert v.typecode == typecode, (
                    msg_prefix + f"an array.array with typecode '{typecode}'"
                )
                return v
            assert _seq_like(v) and (not bound or len(v) <= bound) and all(ok(x) for x in v), (
                msg_prefix + f'a set or sequence and each value {desc}'
            )
            return array.array(typecode, v) if typecode is not None else list(v)

        return check

    # arrays / sequences of strings or messages
    if f.kind == 'string':

        def elem_ok(x):
            return isinstance(x, str)

        desc = "of type 'str'"
    else:
        typ = f.type

        def elem_ok(x):
            return isinstance(x, typ)

        desc = f"of type '{typ.__name__}'"
    n = f.size
    fixed = f.container == 'array'

    def check(v):
        assert (
            _seq_like(v)
            and all(elem_ok(x) for x in v)
            and (len(v) == n if fixed else (not n or len(v) <= n))
        ), (
            msg_prefix
            + (
                f'a set or sequence with length {n} and each value '
                if fixed
                else 'a set or sequence and each value '
            )
            + desc
        )
        return v  # stored as given, as rosidl does

    return check


# --- XCDR1 codec generation -----------------------------------------------------------


class _Gen:
    """Emits straight-line encode/decode source for one message type."""

    def __init__(self, endian):
        self.e = endian  # '<' or '>'
        self.lines = []
        self.consts = {}
        self.n = 0
        self.run = []  # pending primitive run: [(fmtchars, expr_or_target)]
        self.A, self.r = 8, 0  # offset == r (mod A), relative to the payload start

    _serial = iter(range(1, 1 << 62))

    def const(self, value, prefix='_C'):
        name = f'{prefix}{next(_Gen._serial)}'
        self.consts[name] = value
        return name

    def tmp(self):
        return f'_v{next(_Gen._serial)}'

    # alignment bookkeeping: returns static pad or None if runtime alignment needed
    def _static_pad(self, a):
        if a <= self.A:
            return (-self.r) % a
        return None

    def _advance(self, size):
        self.r = (self.r + size) % self.A

    def _unknown(self):
        self.A, self.r = 1, 0


def _leaf_size(f):
    return PRIMITIVES[f.type][1]


def _gen_encoder(cls, endian):
    g = _Gen(endian)
    body = []
    run = []  # list of (fmt, expr)

    def flush(ind):
        if not run:
            return
        fmt = ''.join(x[0] for x in run)
        exprs = [x[1] for x in run if x[1] is not None]
        s = g.const(struct.Struct(endian + fmt), '_S')
        if exprs:
            body.append(f'{ind}b += {s}.pack({", ".join(exprs)})')
        else:
            body.append(
                f'{ind}b += _Z[{g.consts[s].size}]'
                if g.consts[s].size < 8
                else f'{ind}b += bytes({g.consts[s].size})'
            )
        run.clear()

    def align(a, ind):
        pad = g._static_pad(a)
        if pad is None:
            flush(ind)
            body.append(f'{ind}b += _Z[(4 - len(b)) & {a - 1}]')
            g.A, g.r = a, 0
        elif pad:
            run.append(('x' * pad, None))
            g._advance(pad)

    def emit_struct(c, expr, ind):
        for f in c._FIELDS:
            fe = f'{expr}.{f.name}'
            emit_field(f, fe, ind)

    def emit_field(f, fe, ind):
        if f.container is None:
            if f.kind == 'prim':
                ch, size = PRIMITIVES[f.type][0], PRIMITIVES[f.type][1]
                align(size, ind)
                run.append((ch, fe))
                g._advance(size)
            elif f.kind == 'string':
                align(4, ind)
                flush(ind)
                tv = g.tmp()
                body.append(f'{ind}{tv} = {fe}.encode()')
                body.append(
                    f'{ind}b += _U32{endian == "<" and "L" or "B"}(len({tv}) + 1); b += {tv}; b '
                    "+= b'\\x00'"
                )
                g._unknown()
            else:
                if len(f.type._FIELDS) > 0 and _flat_ok(f.type):
                    tv = g.tmp()
                    flush(ind)
                    body.append(f'{ind}{tv} = {fe}')
                    emit_struct(f.type, tv, ind)
                else:
                    flush(ind)
                    fn = g.const(f.type, '_T')
                    body.append(f'{ind}{fn}._cdr_enc_into{endian == "<" and "L" or "B"}(b, {fe})')
                    g._unknown()
            return
        if f.container == 'array':
            n = f.size
            if f.kind == 'prim':
                ch, size = PRIMITIVES[f.type][0], PRIMITIVES[f.type][1]
                align(size, ind)
                flush(ind)
                conv = g.const(
                    (
                        np.dtype(_NP_DTYPE[f.type]).newbyteorder(endian),
                        n,
                        struct.Struct(endian + ch * n),
                    ),
                    '_A',
                )
                body.append(f'{ind}b += _arr_bytes({fe}, {conv})')
                g._advance(size * n)
                return
            flush(ind)
            tv = g.tmp()
            body.append(f'{ind}for {tv} in {fe}:')
            _emit_elem(f, tv, ind + '    ')
            g._unknown()
            return
        # sequence
        align(4, ind)
        flush(ind)
        tv = g.tmp()
        body.append(f'{ind}{tv} = {fe}')
        body.append(f'{ind}b += _U32{endian == "<" and "L" or "B"}(len({tv}))')
        if f.kind == 'prim':
            ch, size = PRIMITIVES[f.type][0], PRIMITIVES[f.type][1]
            if size > 1:
                body.append(f'{ind}if {tv}: b += _Z[(4 - len(b)) & {size - 1}]')
            conv = g.const((_ARRAY_TYPECODE.get(f.type), endian, ch), '_Q')
            body.append(f'{ind}b += _seq_bytes({tv}, {conv})')
        else:
            ev = g.tmp()
            body.append(f'{ind}for {ev} in {tv}:')
            _emit_elem(f, ev, ind + '    ')
        g._unknown()

    def _emit_elem(f, ev, ind):
        if f.kind == 'string':
            tv = g.tmp()
            body.append(f'{ind}b += _Z[(4 - len(b)) & 3]')
            body.append(f'{ind}{tv} = {ev}.encode()')
            body.append(
                f'{ind}b += _U32{endian == "<" and "L" or "B"}(len({tv}) + 1); b += {tv}; b += '
                "b'\\x00'"
            )
        else:
            fn = g.const(f.type, '_T')
            body.append(f'{ind}{fn}._cdr_enc_into{endian == "<" and "L" or "B"}(b, {ev})')

    return g, body, emit_struct, flush


def _flat_ok(c):
    return True


def _compile_encoder(cls, endian, entry_unknown):
    g, body, emit_struct, flush = _gen_encoder(cls, endian)
    if entry_unknown:
        g._unknown()
    emit_struct(cls, 'm', '    ')
    flush('    ')
    return g, body


def _compile_decoder(cls, endian, entry_unknown):
    g = _Gen(endian)
    body = []
    run = []  # list of (fmt, target or None)
    pending = []  # object builds waiting for the run that fills their leaves
    E = endian == '<' and 'L' or 'B'

    def flush(ind):
        if not run:
            body.extend(pending)
            pending.clear()
            return
        fmt = ''.join(x[0] for x in run)
        targets = [x[1] for x in run if x[1] is not None]
        s = g.const(struct.Struct(endian + fmt), '_S')
        if targets:
            body.append(
                f'{ind}({", ".join(targets)},) = {s}.unpack_from(d, o); o += {g.consts[s].size}'
            )
        else:
            body.append(f'{ind}o += {g.consts[s].size}')
        run.clear()
        body.extend(pending)
        pending.clear()

    def align(a, ind):
        pad = g._static_pad(a)
        if pad is None:
            flush(ind)
            body.append(f'{ind}o += (4 - o) & {a - 1}')
            g.A, g.r = a, 0
        elif pad:
            run.append(('x' * pad, None))
            g._advance(pad)

    def emit_struct(c, ind):
        """Emit code leaving the new object in a variable; returns its name."""
        names = []
        for f in c._FIELDS:
            names.append((f.name, emit_field(f, ind)))
        ov = g.tmp()
        # objects are built after the run that filled their leaves is unpacked
        cn = g.const(c, '_T')
        items = ', '.join(f"'{n}': {v}" for n, v in names)
        line = f'{ind}{ov} = _new({cn}); {ov}.__dict__.update({{{items}}})'
        (pending if run else body).append(line)
        return ov

    def emit_field(f, ind):
        if f.container is None:
            if f.kind == 'prim':
                ch, size = PRIMITIVES[f.type][0], PRIMITIVES[f.type][1]
                align(size, ind)
                tv = g.tmp()
                run.append((ch, tv))
                g._advance(size)
                return tv
            if f.kind == 'string':
                align(4, ind)
                flush(ind)
                tv = g.tmp()
                body.append(f'{ind}{tv}, o = _rd_str{E}(d, o)')
                g._unknown()
                return tv
            return emit_struct(f.type, ind)
        if f.container == 'array':
            n = f.size
            if f.kind == 'prim':
                ch, size = PRIMITIVES[f.type][0], PRIMITIVES[f.type][1]
                align(size, ind)
                flush(ind)
                tv = g.tmp()
                dt = g.const(np.dtype(_NP_DTYPE[f.type]).newbyteorder(endian), '_D')
                body.append(
                    f'{ind}{tv} = _np_from(d, {dt}, {n}, '
                    f'o).astype({g.const(np.dtype(_NP_DTYPE[f.type]), "_D")}); o += {size * n}'
                )
                g._advance(size * n)
                return tv
            flush(ind)
            tv = g.tmp()
            body.append(f'{ind}{tv} = []')
            body.append(f'{ind}for _ in range({n}):')
            _emit_elem(f, tv, ind + '    ')
            g._unknown()
            return tv
        align(4, ind)
        flush(ind)
        nv, tv = g.tmp(), g.tmp()
        body.append(f'{ind}{nv}, = _U32{E}_unpack(d, o); o += 4')
        if f.kind == 'prim':
            ch, size = PRIMITIVES[f.type][0], PRIMITIVES[f.type][1]
            if size > 1:
                body.append(f'{ind}if {nv}: o += (4 - o) & {size - 1}')
            conv = g.const((_ARRAY_TYPECODE.get(f.type), endian, ch, size), '_Q')
            body.append(f'{ind}{tv} = _seq_from(d, o, {nv}, {conv}); o += {nv} * {size}')
        else:
            body.append(f'{ind}{tv} = []')
            body.append(f'{ind}for _ in range({nv}):')
            _emit_elem(f, tv, ind + '    ')
        g._unknown()
        return tv

    def _emit_elem(f, tv, ind):
        if f.kind == 'string':
            ev = g.tmp()
            body.append(f'{ind}o += (4 - o) & 3')
            body.append(f'{ind}{ev}, o = _rd_str{E}(d, o)')
            body.append(f'{ind}{tv}.append({ev})')
        else:
            fn = g.const(f.type, '_T')
            ev = g.tmp()
            body.append(f'{ind}{ev}, o = {fn}._cdr_dec_from{E}(d, o)')
            body.append(f'{ind}{tv}.append({ev})')

    if entry_unknown:
        g._unknown()
    ov = emit_struct(cls, '    ')
    flush('    ')
    return g, body, ov


_U32L = struct.Struct('<I').pack
_U32B = struct.Struct('>I').pack
_U32L_unpack = struct.Struct('<I').unpack_from
_U32B_unpack = struct.Struct('>I').unpack_from
_Z = tuple(b'\x00' * i for i in range(8))


def _rd_strL(d, o):
    (n,) = _U32L_unpack(d, o)
    o += 4
    return d[o:o + n - 1].decode(), o + n


def _rd_strB(d, o):
    (n,) = _U32B_unpack(d, o)
    o += 4
    return d[o:o + n - 1].decode(), o + n


def _arr_bytes(x, conv):
    dtype, n, st = conv
    if isinstance(x, np.ndarray):
        if x.size != n:
            raise ValueError(f'array field has {x.size} elements, expected {n}')
        return x.astype(dtype, copy=False).tobytes()
    if len(x) != n:
        raise ValueError(f'array field has {len(x)} elements, expected {n}')
    return st.pack(*x)


def _seq_bytes(x, conv):
    typecode, endian, ch = conv
    if typecode is not None and isinstance(x, array.array) and x.typecode == typecode:
        if (endian == '<') == _LITTLE:
            return x.tobytes()
        y = array.array(typecode, x)
        y.byteswap()
        return y.tobytes()
    if isinstance(x, np.ndarray):
        return x.astype(np.dtype(ch).newbyteorder(endian), copy=False).tobytes()
    return struct.pack(f'{endian}{len(x)}{ch}', *x)


def _seq_from(d, o, n, conv):
    typecode, endian, ch, size = conv
    if typecode is not None:
        a = array.array(typecode)
        a.frombytes(d[o:o + n * size])
        if (endian == '<') != _LITTLE:
            a.byteswap()
        return a
    return list(struct.unpack_from(f'{endian}{n}{ch}', d, o))


def _np_from(d, dtype, n, o):
    return np.frombuffer(d, dtype, n, o)


_CODEC_GLOBALS = {
    '_U32L': _U32L,
    '_U32B': _U32B,
    '_U32L_unpack': _U32L_unpack,
    '_U32B_unpack': _U32B_unpack,
    '_Z': _Z,
    '_rd_strL': _rd_strL,
    '_rd_strB': _rd_strB,
    '_arr_bytes': _arr_bytes,
    '_seq_bytes': _seq_bytes,
    '_seq_from': _seq_from,
    '_np_from': _np_from,
    '_new': _new,
}


def _build_codec(cls):
    ns = dict(_CODEC_GLOBALS)
    src = []
    for endian, E in (('<', 'L'), ('>', 'B')):
        # top level: payload offset known (0 mod 8)
        g, body = _compile_encoder(cls, endian, entry_unknown=False)
        ns.update(g.consts)
        hdr = b'\x00\x01\x00\x00' if endian == '<' else b'\x00\x00\x00\x00'
        src.append(
            f'def _enc{E}(m):\n    b = bytearray({hdr!r})\n'
            + '\n'.join(body)
            + '\n    if len(b) & 3: b += _Z[4 - (len(b) & 3)]\n    return bytes(b)\n'
        )
        # element form (inside a sequence): alignment unknown on entry
        g, body = _compile_encoder(cls, endian, entry_unknown=True)
        ns.update(g.consts)
        src.append(f'def _enc_into{E}(b, m):\n' + ('\n'.join(body) or '    pass') + '\n')
        g, body, ov = _compile_decoder(cls, endian, entry_unknown=False)
        ns.update(g.consts)
        src.append(f'def _dec{E}(d):\n    o = 4\n' + '\n'.join(body) + f'\n    return {ov}\n')
        g, body, ov = _compile_decoder(cls, endian, entry_unknown=True)
        ns.update(g.consts)
        src.append(f'def _dec_from{E}(d, o):\n' + '\n'.join(body) + f'\n    return {ov}, o\n')
    code = '\n'.join(src)
    exec(compile(code, f'<cdr codec {cls._ROSIDL_NAME}>', 'exec'), ns)
    encL = ns['_encL']
    decL, decB = ns['_decL'], ns['_decB']

    def decode(data):
        if data[1] == 1:
            return decL(data)
        if data[1] == 0:
            return decB(data)
        raise ValueError(
            f'{cls._ROSIDL_NAME}: unsupported CDR encapsulation {bytes(data[:2]).hex()} '
            '(only XCDR1 plain CDR, as ROS 2 uses)'
        )

    cls._cdr_encode = staticmethod(encL)
    cls._cdr_encode_be = staticmethod(ns['_encB'])
    cls._cdr_decode = staticmethod(decode)
    cls._cdr_enc_intoL = staticmethod(ns['_enc_intoL'])
    cls._cdr_enc_intoB = staticmethod(ns['_enc_intoB'])
    cls._cdr_dec_fromL = staticmethod(ns['_dec_fromL'])
    cls._cdr_dec_fromB = staticmethod(ns['_dec_fromB'])
    cls._cdr_source = code


def _default_expr(f, consts):
    """Source of an expression making a fresh default of field ``f`` (as ``_default``)."""

    def const(value):
        name = f'_I{len(consts)}'
        consts[name] = value
        return name

    d = f.default
    if f.container == 'array':
        if f.kind == 'prim' and f.type in _NP_DTYPE:
            return f'{const(_default(f))}.copy()'
        if f.kind == 'msg':
            return f'[{const(f.type)}() for _ in range({f.size})]'
        return f'list({const(_default(f))})'
    if f.container == 'sequence':
        if f.kind == 'prim' and f.type in _ARRAY_TYPECODE:
            return f'{const(_default(f))}[:]'
        return f'list({const(tuple(d or ()))})'
    if f.kind == 'msg':
        return f'{const(f.type)}()'
    return const(_default(f))  # immutable scalar or string


def _build_init(cls):
    """
    Return a straight-line ``__init__`` for ``cls`` with RosMessage.__init__'s semantics.

    Return a straight-line ``__init__`` for ``cls`` with RosMessage.__init__'s semantics (keyword
    values checked by the field setters, rosidl defaults for the others), generated because the
    generic loop dominated message construction in the node callbacks.
    """
    consts = {'_CHECKS': cls._CHECKS, '_NAMES': cls._FIELD_NAMES}
    plain, keyed = [], []
    for f in cls._FIELDS:
        expr = _default_expr(f, consts)
        plain.append(f'{f.name!r}: {expr}')
        keyed.append(
            f'    d[{f.name!r}] = _CHECKS[{f.name!r}](kw[{f.name!r}]) if {f.name!r} in kw else '
            f'{expr}'
        )
    src = (
        'def __init__(self, **kw):\n'
        '    if not kw:\n'
        f'        self.__dict__.update({{{", ".join(plain)}}})\n'
        '        return\n'
        "    assert _NAMES.issuperset(kw), 'Invalid arguments passed to constructor: %s' % ', "
        "'.join(\n"
        '        sorted(k for k in kw if k not in _NAMES))\n'
        '    d = self.__dict__\n' + '\n'.join(keyed) + '\n'
    )
    exec(compile(src, f'<init {cls._ROSIDL_NAME}>', 'exec'), consts)
    return consts['__init__']


def _annotation(f):
    if f.kind == 'msg':
        base = f.type
    elif f.kind == 'string':
        base = str if not (f.size and f.container is None) else _t.bounded_str[f.size]
    else:
        base = PRIMITIVES[f.type][2]
    if f.container == 'array':
        return _t.array[base, f.size]
    if f.container == 'sequence':
        return _t.sequence[base, f.size] if f.size else _t.sequence[base]
    return base


def parse_type(spec, registry):
    """'float64' | 'string' | 'float64[36]' | 'sequence<float64>' | 'std_msgs/Header' ..."""
    container, size = None, 0
    s = spec.strip()
    if s.startswith('sequence<'):
        inner = s[len('sequence<'):-1]
        if ',' in inner:
            inner, b = inner.split(',')
            size = int(b)
        container, s = 'sequence', inner.strip()
    elif s.endswith(']'):
        s, n = s[:-1].split('[')
        container, size = 'array', int(n)
    if s in PRIMITIVES:
        return 'prim', s, container, size
    if s == 'string':
        return 'string', 'string', container, size
    return 'msg', registry[s], container, size


def define(rosidl_name, fields, registry, constants=None):
    """
    Make the class for ``pkg/msg/T`` (or a service's request / response) from ``fields``.

    Make the class for ``pkg/msg/T`` (or a service's ``pkg/srv/T_Request`` / ``T_Response``,
    DDS type ``pkg::srv::dds_::T_Request_``) from ``fields`` = [(name, type spec[, default])].

    ``registry`` maps 'pkg/T' to already defined classes (for nested types) and gets the new one.
    """
    pkg, iface, name = rosidl_name.split('/')
    specs = []
    for item in fields:
        fname, tspec = item[0], item[1]
        default = item[2] if len(item) > 2 else None
        kind, typ, container, size = parse_type(tspec, registry)
        specs.append(Field(fname, kind, typ, container, size, default))
    dds_name = f'{pkg}::{iface}::dds_::{name}_'
    # IdlStruct must be the first base: cyclonedds takes cls.__base__ as the XTypes base type
    bases = (IdlStruct, RosMessage)
    namespace = IdlMeta.__prepare__(name, bases, typename=dds_name)
    for f in specs:
        namespace['__annotations__'][f.name] = _annotation(f)
    for attr in ('serialize', 'deserialize', '__init__', '__setattr__', '__eq__', '__repr__'):
        namespace[attr] = RosMessage.__dict__[attr]
    namespace['__hash__'] = None
    cls = IdlMeta(name, bases, namespace)
    cls.__module__ = f'{pkg}.{iface}'
    cls.__qualname__ = name
    cls._ROSIDL_NAME = rosidl_name
    cls._DDS_TYPENAME = dds_name
    cls._FIELDS = tuple(specs)
    cls._FIELD_NAMES = frozenset(f.name for f in specs)
    cls._CHECKS = {f.name: _make_check(f, name) for f in specs}
    cls._CONSTANTS = dict(constants or {})
    for cname, (_ctype, value) in cls._CONSTANTS.items():
        type.__setattr__(cls, cname, value)
    type.__setattr__(cls, '__init__', _build_init(cls))
    _build_codec(cls)
    registry[f'{pkg}/{name}'] = cls
    return cls


_WIRE_TYPES = {}


def service_wire_type(cls):
    """
    Return the DDS type of a service request/reply topic carrying ``cls``.

    Return the DDS type of a service request/reply topic carrying ``cls`` (``pkg/srv/T_Request``
    ...): rmw_cyclonedds_cpp's request header ``uint64 guid; int64 seq`` and then ``cls``'s fields,
    under ``cls``'s DDS type name. The samples are encoded by hand (service.py), but Cyclone DDS
    checks written data against the topic type, so the type has to describe the header too.
    ``_ROS_MESSAGE`` is ``cls``: the endpoints' type hash is the message's, as in Jazzy.
    """
    wire = _WIRE_TYPES.get(cls)
    if wire is None:
        name = cls.__name__
        namespace = IdlMeta.__prepare__(name, (IdlStruct,), typename=cls._DDS_TYPENAME)
        namespace['__annotations__'].update({'guid': _t.uint64, 'seq': _t.int64})
        for f in cls._FIELDS:
            namespace['__annotations__'][f.name] = _annotation(f)
        wire = _WIRE_TYPES[cls] = IdlMeta(name, (IdlStruct,), namespace)
        wire._ROS_MESSAGE, wire._ROSIDL_NAME, wire._DDS_TYPENAME = (
            cls,
            cls._ROSIDL_NAME,
            cls._DDS_TYPENAME,
        )
    return wire
