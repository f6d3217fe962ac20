r"""
Reading ROS 2 parameter files without ROS, by rcl_yaml_param_parser's rules (rcl 9, Jazzy).

A file maps node names to ``ros__parameters``. The keys above ``ros__parameters`` are joined
with '/' into the entry's node name, so all of these are entries::

    /**:                        # every node
      ros__parameters: {a: 1}
    /**:
      controller:               # /**/controller: a node named controller in any namespace
        ros__parameters: {b: 2}
    /rov/controller:            # the same as  rov: {controller: {ros__parameters: ...}}
      ros__parameters:
        gains: {k1: 2.0}        # nested keys flatten to "gains.k1"
    /rov/*:                     # '*' is one name token, '**' any number of them
      ros__parameters: {c: 3}

Values are typed as rcl types them: unquoted y/yes/true/on (n/no/false/off, in their rcl
spellings) are bools; what C's strtol (base 0) reads whole is an integer (0x10 is 16, 010 is 8);
then what strtod reads whole is a double (1e-3, .5, inf, and .inf/.nan); anything else (quoted
text, null, ~, 1_000) is a string. A sequence takes the type of its first item and must keep it.

Which entries apply to a node is rclpy's rule: the entry's name, made absolute, read as a regular
expression with '/*' -> '(/\w+)' (so '/**' -> '(/\w+)*'), must match the node's fully qualified
name. Entries apply in the order their names first appeared, later ones overriding earlier ones;
entries of the same name are one entry whose later values replace earlier ones in place (so in one
set of arguments ``-p x:=3``, an entry '/**', does not override a file's earlier 'my_node' entry).

Pure Python and middleware-free so that algorithm packages, tests and benchmarks read the same
files the nodes get, typed and flattened the same way.
"""

from __future__ import annotations

import math
from pathlib import Path
import re
from typing import Any

import yaml

PARAMS_KEY = 'ros__parameters'
_TRUE = frozenset('Y y yes Yes YES true True TRUE on On ON'.split())
_FALSE = frozenset('N n no No NO false False FALSE off Off OFF'.split())
_YAML_SPECIAL = {
    **dict.fromkeys(('.nan', '.NaN', '.NAN'), math.nan),
    **{
        s + v: (-math.inf if s == '-' else math.inf)
        for s in ('', '+', '-')
        for v in ('.inf', '.Inf', '.INF')
    },
}
_STRTOL = re.compile(r'([+-]?)(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
_STRTOD = re.compile(
    r'[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?|inf(?:inity)?|nan)', re.I
)
_STRTOD_HEX = re.compile(
    r'[+-]?0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)(?:[pP][+-]?[0-9]+)?'
)
_TYPE_NAMES = {bool: 'bool', int: 'integer', float: 'double', str: 'string'}
_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')


class ParamFileError(ValueError):
    """A parameter file that is missing, malformed or not in ROS 2 format."""


class _Loader(yaml.SafeLoader):
    """Composes YAML nodes (no typing: that is rcl's, below) and refuses aliases, as rcl does."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            raise ParamFileError(
                f'Will not support aliasing at line {self.peek_event().start_mark.line + 1}'
            )
        return super().compose_node(parent, index)


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def rcl_scalar(text: str, quoted: bool = False) -> bool | int | float | str:
    """Return a scalar's value as rcl_yaml_param_parser types it (see the module docstring)."""
    if quoted:
        return text
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    m = _STRTOL.fullmatch(text)
    if m:
        body = m.group(2)
        base = 16 if body[:2] in ('0x', '0X') else 8 if len(body) > 1 and body[0] == '0' else 10
        value: int | float = int(m.group(1) + (body[2:] if base == 16 else body), base)
        if -(2**63) <= value < 2**63:  # else strtol fails with ERANGE and strtod reads it
            return value
    if text in _YAML_SPECIAL:
        return _YAML_SPECIAL[text]
    if _STRTOD.fullmatch(text):
        value = float(text)
        if not math.isinf(value) or 'inf' in text.lower():  # an overflow is ERANGE: a string
            return value
    elif _STRTOD_HEX.fullmatch(text):
        return float.fromhex(text)
    return text


def _scalar(node: yaml.Node) -> bool | int | float | str:
    if not isinstance(node, yaml.ScalarNode):
        raise ParamFileError(f'a mapping is not a parameter value (line {_line(node)})')
    quoted = node.style in ("'", '"')
    if not quoted and node.value == '':
        raise ParamFileError(f'No value at line {_line(node)}')
    return rcl_scalar(node.value, quoted)


def _sequence(node: yaml.SequenceNode) -> list:
    values: list = []
    kind = None
    stack = list(reversed(node.value))
    while stack:  # nested sequences flatten, as in rcl
        item = stack.pop()
        if isinstance(item, yaml.SequenceNode):
            stack.extend(reversed(item.value))
            continue
        value = _scalar(item)
        if kind is None:
            kind = type(value)
        elif type(value) is not kind:
            raise ParamFileError(
                f"Sequence should be of same type. Value type '{_TYPE_NAMES[type(value)]}' "
                f'do not belong at line_num {_line(item)}'
            )
        values.append(value)
    return values


def _value(node: yaml.Node) -> Any:
    return _sequence(node) if isinstance(node, yaml.SequenceNode) else _scalar(node)


def parse_value(text: str) -> Any:
    """Return the value of ``-p name:=text`` as rcl types it (a YAML scalar or sequence)."""
    if text == '':
        return ''
    try:
        node = yaml.compose(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise ParamFileError(
            f"cannot parse '{text}' as YAML: {' '.join(str(exc).split())}"
        ) from None
    return '' if node is None else _value(node)


def _flatten(prefix: str, node: yaml.Node, out: dict[str, Any]) -> None:
    for key, sub in node.value:
        if not isinstance(key, yaml.ScalarNode) or key.value == '':
            raise ParamFileError(f'No key at line {_line(key)}')
        name = f'{prefix}.{key.value}' if prefix else key.value
        if isinstance(sub, yaml.MappingNode):
            _flatten(name, sub, out)
        else:
            out[name] = _value(sub)


def _check_node_name(name: str, line: int) -> None:
    """Rcl's check of an entry's name (namespace/node), which lets '*' and '**' tokens through."""
    if name == '/**':
        return
    namespace, _, node = name.rpartition('/')
    if node not in ('*', '**'):
        if not node:
            why = 'node name must not be empty'
        elif not re.fullmatch(r'\w+', node, re.ASCII):
            why = "node name must not contain characters other than alphanumerics or '_'"
        elif node[0].isdigit():
            why = 'node name must not start with a number'
        else:
            why = None
        if why:
            raise ParamFileError(f'{why} ({name!r}, line {line})')
    tokens = namespace.lstrip('/').split('/') if namespace.lstrip('/') else []
    for token in tokens:
        if token in ('*', '**') or _TOKEN.fullmatch(token):
            continue
        if not token:
            why = 'namespace must not contain repeated forward slashes'
        elif not re.fullmatch(r'\w+', token, re.ASCII):
            why = "namespace must not contain characters other than alphanumerics, '_', or '/'"
        else:
            why = 'namespace must not have a token that starts with a number'
        raise ParamFileError(f'{why} ({name!r}, line {line})')


def _entries(node: yaml.Node, path: list[str], out: dict[str, dict[str, Any]]) -> None:
    for key, sub in node.value:
        if not isinstance(key, yaml.ScalarNode):
            raise ParamFileError(f'Sequences cannot be key at line {_line(key)}')
        if key.value == '':
            raise ParamFileError(f'No key at line {_line(key)}')
        if key.value == PARAMS_KEY:
            if not path:
                raise ParamFileError(
                    f'There are no node names before {PARAMS_KEY} at line {_line(key)}'
                )
            name = '/'.join(path)
            _check_node_name(name, _line(key))
            if not isinstance(sub, yaml.MappingNode):
                raise ParamFileError(
                    f'{name}: {PARAMS_KEY} must be a mapping of parameters (line {_line(sub)})'
                )
            _flatten('', sub, out.setdefault(name, {}))
        elif isinstance(sub, yaml.MappingNode):
            _entries(sub, path + [key.value], out)
        else:
            raise ParamFileError(
                f'Cannot have a value before {PARAMS_KEY} at line {_line(sub)} '
                f"('{'/'.join(path + [key.value])}' has no {PARAMS_KEY})"
            )


def read_param_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """
    Parse a ROS 2 parameter file into {entry node name: {flat_name: value}}.

    Parse a ROS 2 parameter file into {entry node name: {flat_name: value}}, the entries in the
    order their names first appear (the file's YAML documents one after the other).
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ParamFileError(f'cannot read parameter file {path}: {exc.strerror}') from None
    result: dict[str, dict[str, Any]] = {}
    try:
        for doc in yaml.compose_all(text, Loader=_Loader):
            if doc is None:
                continue
            if not isinstance(doc, yaml.MappingNode):
                raise ParamFileError(
                    f"expected a mapping of node names to '{PARAMS_KEY}' (line {_line(doc)})"
                )
            _entries(doc, [], result)
    except yaml.YAMLError as exc:
        raise ParamFileError(f'{path}: malformed YAML: {" ".join(str(exc).split())}') from None
    except ParamFileError as exc:
        raise ParamFileError(f'{path}: {exc}') from None
    return result


def node_name_matches(entry_name: str, fully_qualified_name: str) -> bool:
    """Whether a parameter entry applies to a node (rclpy's regular expression, see above)."""
    pattern = entry_name if entry_name.startswith('/') else '/' + entry_name
    return (
        re.fullmatch(pattern.replace('/*', r'(/\w+)'), fully_qualified_name, re.ASCII) is not None
    )


class ParamOverrides:
    """
    The parameter overrides of one set of ROS arguments (rcl's rcl_params_t).

    Every ``--params-file`` and ``-p`` in order, then ``for_node(fqn)``.
    """

    def __init__(self):
        self._entries: dict[str, dict[str, Any]] = {}

    def add(self, entry_name: str, params: dict[str, Any]) -> None:
        self._entries.setdefault(entry_name, {}).update(params)

    def add_file(self, path: str | Path) -> None:
        for name, params in read_param_file(path).items():
            self.add(name, params)

    def for_node(self, fully_qualified_name: str) -> dict[str, Any]:
        merged: dict[str, Any] = {}
        for name, params in self._entries.items():
            if node_name_matches(name, fully_qualified_name):
                merged.update(params)
        return merged


def params_for_node(path: str | Path, fully_qualified_name: str = '/**') -> dict[str, Any]:
    """
    Return the flat parameters of `path` that apply to a node.

    With the default '/**', those of every entry (a package reading its own configuration).
    """
    if fully_qualified_name == '/**':
        merged: dict[str, Any] = {}
        for params in read_param_file(path).values():
            merged.update(params)
        return merged
    overrides = ParamOverrides()
    overrides.add_file(path)
    return overrides.for_node(fully_qualified_name)


def section(params: dict[str, Any], prefix: str) -> dict[str, Any]:
    """Return the entries of a flat parameter dict under `prefix.`, with the prefix removed."""
    p = prefix + '.'
    return {k[len(p):]: v for k, v in params.items() if k.startswith(p)}
