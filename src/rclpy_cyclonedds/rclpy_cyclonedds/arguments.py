"""``--ros-args`` parsing as rcl does it (the subset nodes use).

Supported inside ``--ros-args ... [--]``: ``-p/--param [node:]name:=value`` (the value is YAML,
typed as rcl types it: ``1`` is an integer, ``1.0`` a double, ``true`` a bool, ``[1.0, 2.0]`` a
double array), ``--params-file FILE`` (ROS 2 parameter YAML, see ros_param_file),
``-r/--remap [node:]from:=to`` (topic remaps, ``__ns:=``, ``__node:=``/``__name:=``),
``--log-level [name:=]LEVEL``, ``-e/--enclave X`` and the ``--enable/--disable-*-logs`` flags
(accepted, no effect). Anything else is an error, as in rcl/rclpy.
"""
import yaml

from .exceptions import RCLError, UnknownROSArgsError

_FLAGS_NO_VALUE = {'--enable-rosout-logs', '--disable-rosout-logs', '--enable-stdout-logs',
                   '--disable-stdout-logs', '--enable-external-lib-logs', '--disable-external-lib-logs'}


class RosArguments:
    """The parsed ROS arguments of a context or node, in order of appearance."""

    def __init__(self):
        self.params = []        # ('p', node_or_None, name, value) | ('f', path)
        self.remaps = []        # (node_or_None, from, to)
        self.log_levels = []    # (logger_name_or_'', level)
        self.enclave = None

    def extend(self, other):
        self.params += other.params
        self.remaps += other.remaps
        self.log_levels += other.log_levels
        self.enclave = other.enclave or self.enclave


def to_parameter_value(value, where):
    """A YAML-loaded value -> a parameter value rcl would produce, or RCLError."""
    if isinstance(value, (bool, int, float, str)):
        return value
    if value is None:
        return ''
    if isinstance(value, list):
        if not value:
            return []
        kinds = {bool if isinstance(v, bool) else type(v) for v in value}
        if len(kinds) != 1 or next(iter(kinds)) not in (bool, int, float, str):
            raise RCLError(f'{where}: sequence items must all be of one type (bool, integer, double or string), '
                           f'got {value!r}')
        return list(value)
    raise RCLError(f'{where}: unsupported parameter value {value!r}')


def parse_yaml_value(text, where):
    from ros_param_file import load_yaml      # rcl's typing: 1e-3 is a double
    try:
        v = load_yaml(text) if text != '' else ''
    except yaml.YAMLError as exc:
        raise RCLError(f"{where}: cannot parse value '{text}' as YAML: {exc}".replace('\n', ' ')) from None
    return to_parameter_value(v, where)


def _split_rule(rule, flag):
    if ':=' not in rule:
        raise RCLError(f"Couldn't parse {flag} rule: '{flag} {rule}'. Expected 'name:=value'")
    lhs, value = rule.split(':=', 1)
    node = None
    if ':' in lhs:
        node, lhs = lhs.split(':', 1)
    if not lhs:
        raise RCLError(f"Couldn't parse {flag} rule: '{flag} {rule}'. Empty name")
    return node, lhs, value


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
            if i + 1 >= n or args[i + 1] in ('--', '--ros-args'):
                raise RCLError(f"Couldn't parse trailing {flag} flag. No value found.")
            return args[i + 1]
        if a in ('-p', '--param'):
            rule = value(a)
            node, name, text = _split_rule(rule, a)
            ros.params.append(('p', node, name, parse_yaml_value(text, f"parameter override '{rule}'")))
            i += 2
        elif a == '--params-file':
            ros.params.append(('f', value(a)))
            i += 2
        elif a in ('-r', '--remap'):
            node, src, dst = _split_rule(value(a), a)
            ros.remaps.append((node, src, dst))
            i += 2
        elif a == '--log-level':
            v = value(a)
            from .logging import get_logging_severity_from_string
            name, lvl = (v.split(':=', 1) if ':=' in v else ('', v))
            try:
                ros.log_levels.append((name, get_logging_severity_from_string(lvl)))
            except ValueError as exc:
                raise RCLError(f"Couldn't parse log level '{v}': {exc}") from None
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
