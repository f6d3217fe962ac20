"""
``--ros-args`` parsing as rcl does it (the subset nodes use).

Supported inside ``--ros-args ... [--]``: ``-p/--param [node:]name:=value`` (the value is YAML,
typed as rcl types it: ``1`` is an integer, ``1.0`` a double, ``true`` a bool, ``[1.0, 2.0]`` a
double array), ``--params-file FILE`` (ROS 2 parameter YAML, see ros_param_file),
``-r/--remap [node:]from:=to`` (topic remaps, ``__ns:=``, ``__node:=``/``__name:=``),
``--log-level [name:=]LEVEL``, ``-e/--enclave X`` and the ``--enable/--disable-*-logs`` flags
(accepted, no effect). Anything else is an error, as in rcl/rclpy.
"""

import re

from .exceptions import RCLError, UnknownROSArgsError

_FLAGS_NO_VALUE = {
    '--enable-rosout-logs',
    '--disable-rosout-logs',
    '--enable-stdout-logs',
    '--disable-stdout-logs',
    '--enable-external-lib-logs',
    '--disable-external-lib-logs',
}


class RosArguments:
    """The parsed ROS arguments of a context or node, in order of appearance."""

    def __init__(self):
        self.params = []  # ('p', node_or_None, name, value) | ('f', path)
        self.remaps = []  # (node_or_None, from, to)
        self.log_levels = []  # (logger_name_or_'', level)
        self.enclave = None

    def extend(self, other):
        self.params += other.params
        self.remaps += other.remaps
        self.log_levels += other.log_levels
        self.enclave = other.enclave or self.enclave


def to_parameter_value(value, where):
    """Convert a YAML-loaded value to a parameter value rcl would produce, or RCLError."""
    if isinstance(value, (bool, int, float, str)):
        return value
    if value is None:
        return ''
    if isinstance(value, list):
        if not value:
            return []
        kinds = {bool if isinstance(v, bool) else type(v) for v in value}
        if len(kinds) != 1 or next(iter(kinds)) not in (bool, int, float, str):
            raise RCLError(
                f'{where}: Sequence should be of same type (bool, integer, double or string), '
                f'got {value!r}'
            )
        return list(value)
    raise RCLError(f'{where}: unsupported parameter value {value!r}')


def parse_yaml_value(text, where):
    """Return a -p value typed as rcl types it (ros_param_file: 1e-3 is a double, 0x10 is 16)."""
    from ros_param_file import ParamFileError, parse_value

    try:
        return to_parameter_value(parse_value(text), where)
    except ParamFileError as exc:
        raise RCLError(f'{where}: {exc}') from None


_RULE_KIND = {
    '-p': 'parameter override',
    '--param': 'parameter override',
    '-r': 'remap',
    '--remap': 'remap',
}


def _rule_error(flag, rule, why):
    return RCLError(f"Couldn't parse {_RULE_KIND[flag]} rule: '{flag} {rule}'. Error: {why}")


def _split_rule(flag, rule):
    """(node or None, lhs, value) of a ``[node:]lhs:=value`` rule; errors worded as rcl's."""
    if ':=' not in rule:
        raise _rule_error(flag, rule, "expected 'name:=value'")
    lhs, value = rule.split(':=', 1)
    node = None
    if ':' in lhs:
        node, lhs = lhs.split(':', 1)
        if '*' in node:
            raise _rule_error(flag, rule, "Wildcard '*' is not implemented")
        if not re.fullmatch(r'[A-Za-z_][A-Za-z0-9_]*', node):
            raise _rule_error(flag, rule, f"the node name prefix '{node}' is not a node name")
    if not lhs:
        raise _rule_error(flag, rule, 'empty name')
    return node, lhs, value


# rcl's message for a flag at the end of the arguments, by flag
_TRAILING = {
    '-p': 'No parameter override rule found.',
    '--param': 'No parameter override rule found.',
    '-r': 'No remap rule found.',
    '--remap': 'No remap rule found.',
    '--params-file': 'No file path provided.',
    '--log-config-file': 'No file path provided.',
    '-e': 'No enclave path provided.',
    '--enclave': 'No enclave path provided.',
}


def parse_ros_args(args):
    """Split ``args`` into (RosArguments, non-ROS args). Raises RCLError / UnknownROSArgsError."""
    ros = RosArguments()
    rest, unknown = [], []
    i, n = 0, len(args)
    in_ros = False
    while i < n:
        a = args[i]
        if not in_ros:
            if a == '--ros-args':
                in_ros = True
            else:
                rest.append(a)
            i += 1
            continue
        if a == '--':
            in_ros = False
            i += 1
            continue
        if a == '--ros-args':
            i += 1
            continue

        def value(flag):
            if i + 1 >= n:  # rcl takes the next argument, whatever it is, as the flag's value
                if flag == '--log-level':
                    raise RCLError(
                        f"Couldn't parse trailing log level flag: '{flag}'. No log level provided."
                    )
                raise RCLError(f"Couldn't parse trailing {flag} flag. {_TRAILING[flag]}")
            return args[i + 1]

        if a in ('-p', '--param', '-r', '--remap'):
            rule = value(a)
            node, lhs, text = _split_rule(a, rule)
            if a in ('-p', '--param'):
                try:
                    ros.params.append(('p', node, lhs, parse_yaml_value(text, 'value')))
                except RCLError as exc:
                    raise _rule_error(a, rule, exc) from None
            else:
                ros.remaps.append((node, lhs, text))
            i += 2
        elif a == '--params-file':
            ros.params.append(('f', value(a)))
            i += 2
        elif a == '--log-level':
            v = value(a)
            from .logging import get_logging_severity_from_string

            name, lvl = v.split(':=', 1) if ':=' in v else ('', v)
            try:
                ros.log_levels.append((name, get_logging_severity_from_string(lvl)))
            except ValueError as exc:
                raise RCLError(f"Couldn't parse log level: '{a} {v}'. Error: {exc}") from None
            i += 2
        elif a in ('-e', '--enclave'):
            ros.enclave = value(a)
            i += 2
        elif a in _FLAGS_NO_VALUE:
            i += 1
        elif a.startswith('--log-file-name') or a == '--log-config-file':
            i += 2
        else:
            unknown.append(a)
            i += 1
    if unknown:
        raise UnknownROSArgsError(unknown)
    return ros, rest


def remove_ros_args(args):
    """rclpy.utilities.remove_ros_args."""
    return parse_ros_args(list(args))[1]
