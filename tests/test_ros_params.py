"""Parameters (typed as rclpy/rcl type them), --ros-args parsing, remapping."""

import re

import pytest
from rov_msgs_py import msg, ros

PARAMS_YAML = """\
/**:
  ros__parameters:
    shared: 7
/rov/controller:
  ros__parameters:
    gains:
      k1: 2.0
      k2: 0.5
    mode: "lockstep"
    tolerance: 1e-3
    big: 1.0e6
    limits: [1.0, 2.0, 3.0]
    enabled: true
    count: 3
    wrong_double: 1
other_node:
  ros__parameters:
    gains:
      k1: 99.0
"""


def _node(context, args, name='controller', namespace='rov', **kw):
    return ros.create_node(name, namespace=namespace, context=context, cli_args=args, **kw)


def test_p_overrides_typed_like_rcl(context):
    n = _node(
        context,
        [
            '--ros-args',
            '-p',
            'k:=2.5',
            '-p',
            'n:=3',
            '-p',
            'flag:=true',
            '-p',
            'name:=abc',
            '-p',
            'v:=[1.0, 2.0]',
            '-p',
            'iv:=[1, 2]',
            '-p',
            'small:=1e-3',
        ],
    )
    assert n.declare_parameter('k', 1.0).value == 2.5
    assert n.declare_parameter('n', 1).value == 3
    assert n.declare_parameter('flag', False).value is True
    assert n.declare_parameter('name', 'x').value == 'abc'
    assert n.declare_parameter('v', [0.0]).value == [1.0, 2.0]
    assert n.declare_parameter('iv', [0]).value == [1, 2]
    assert n.declare_parameter('small', 1.0).value == 0.001
    assert n.declare_parameter('untouched', 4.5).value == 4.5
    assert n.get_parameter('k').type_ == ros.Parameter.Type.DOUBLE


def test_int_for_double_is_an_error_as_in_rclpy(context):
    n = _node(context, ['--ros-args', '-p', 'gain:=1'])
    with pytest.raises(ros.InvalidParameterTypeException) as exc:
        n.declare_parameter('gain', 1.0)
    assert 'gain' in str(exc.value) and 'DOUBLE' in str(exc.value)
    m = _node(context, ['--ros-args', '-p', 'gain:=abc'], name='other')
    with pytest.raises(ros.InvalidParameterTypeException):
        m.declare_parameter('gain', 1.0)


def test_params_file_typed_and_node_matched(context, tmp_path):
    f = tmp_path / 'controller.yaml'
    f.write_text(PARAMS_YAML)
    n = _node(context, ['--ros-args', '--params-file', str(f)])
    got = n.declare_parameters(
        '',
        [
            ('gains.k1', 0.0),
            ('gains.k2', 0.0),
            ('mode', ''),
            ('limits', [0.0]),
            ('enabled', False),
            ('count', 0),
            ('shared', 0),
            ('tolerance', 1.0),
            ('big', 1.0),
        ],
    )
    assert [p.value for p in got] == [
        2.0,
        0.5,
        'lockstep',
        [1.0, 2.0, 3.0],
        True,
        3,
        7,
        0.001,
        1e6,
    ]
    assert n.get_parameters_by_prefix('gains')['k1'].value == 2.0
    with pytest.raises(ros.InvalidParameterTypeException):
        n.declare_parameter('wrong_double', 0.0)
    # a node the file does not name gets only the wildcard entries
    o = _node(context, ['--ros-args', '--params-file', str(f)], name='sim')
    assert o.declare_parameter('gains.k1', 5.0).value == 5.0
    assert o.declare_parameter('shared', 0).value == 7


def test_p_after_params_file_wins(context, tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text('/**:\n  ros__parameters:\n    a: 1.0\n')
    n = _node(context, ['--ros-args', '--params-file', str(f), '-p', 'a:=2.0'])
    assert n.declare_parameter('a', 0.0).value == 2.0


def test_descriptor_read_only_and_set_parameters(context):
    n = _node(context, [])
    ro = ros.ParameterDescriptor(read_only=True, description='fixed')
    n.declare_parameter('fixed', 1.0, ro)
    n.declare_parameter('free', 1.0)
    r = n.set_parameters([ros.Parameter('fixed', value=2.0)])[0]
    assert not r.successful and 'read-only' in r.reason
    r = n.set_parameters([ros.Parameter('free', value=3)])[0]
    assert not r.successful and n.get_parameter('free').value == 1.0
    assert n.set_parameters([ros.Parameter('free', value=3.0)])[0].successful
    assert n.get_parameter('free').value == 3.0
    with pytest.raises(ros.ParameterNotDeclaredException):
        n.get_parameter('nope')
    with pytest.raises(ros.ParameterAlreadyDeclaredException):
        n.declare_parameter('free', 0.0)
    assert n.describe_parameter('fixed').description == 'fixed'


def test_on_set_parameters_callback(context):
    n = _node(context, [])
    n.declare_parameter('threshold', 1.0)
    seen = []

    def cb(params):
        seen.extend((p.name, p.value) for p in params)
        ok = all(p.value > 0 for p in params)
        return ros.SetParametersResult(successful=ok, reason='' if ok else 'must be positive')

    n.add_on_set_parameters_callback(cb)
    assert n.set_parameters([ros.Parameter('threshold', value=2.0)])[0].successful
    r = n.set_parameters([ros.Parameter('threshold', value=-1.0)])[0]
    assert not r.successful and r.reason == 'must be positive'
    assert n.get_parameter('threshold').value == 2.0
    assert seen == [('threshold', 2.0), ('threshold', -1.0)]


def test_statically_typed_without_default(context):
    n = _node(context, ['--ros-args', '-p', 'mass:=12.5'])
    assert n.declare_parameter('mass', ros.Parameter.Type.DOUBLE).value == 12.5
    n.declare_parameter('inertia', ros.Parameter.Type.DOUBLE)
    with pytest.raises(ros.ParameterUninitializedException):
        n.get_parameter('inertia')


def test_remaps_ns_node_and_topics(context):
    n = ros.create_node(
        'controller',
        context=context,
        cli_args=[
            '--ros-args',
            '-r',
            '__ns:=/vehicle',
            '-r',
            '__node:=ctl',
            '-r',
            'odom:=/rov/odom',
            '-r',
            '/in:=/out',
        ],
    )
    assert n.get_name() == 'ctl' and n.get_namespace() == '/vehicle'
    assert n.create_subscription(msg.Odometry, 'odom', lambda m: None, 1).topic_name == '/rov/odom'
    assert n.create_publisher(msg.String, '/in', 1).topic_name == '/out'
    assert n.create_publisher(msg.String, 'other', 1).topic_name == '/vehicle/other'


def test_global_args_apply_to_nodes(make_context):
    ctx = make_context(
        args=[
            'prog',
            'user_arg',
            '--ros-args',
            '-p',
            'x:=4.0',
            '--log-level',
            'warn',
            '--',
            'tail',
        ]
    )
    n = ros.create_node('g', context=ctx)
    assert n.declare_parameter('x', 0.0).value == 4.0
    assert ros.remove_ros_args(['prog', '--ros-args', '-p', 'a:=1', '--', 'b']) == ['prog', 'b']
    ros.logging.set_logger_level('', ros.logging.LoggingSeverity.INFO)


@pytest.mark.parametrize(
    'args, match',
    [  # rcl's wording, which both backends use
        (['--ros-args', '--bogus'], "'--bogus'"),
        (['--ros-args', '-p', 'novalue'], "Couldn't parse parameter override rule: '-p novalue'"),
        (
            ['--ros-args', '-p'],
            "Couldn't parse trailing -p flag. No parameter override rule found",
        ),
        (
            ['--ros-args', '-p', 'x:=[1, 2.0]'],
            r"parameter override rule: '-p x:=\[1, 2.0\]'.*Sequence should be of same type",
        ),
        (['--ros-args', '-r', 'a'], "Couldn't parse remap rule: '-r a'"),
        (['--ros-args', '-r'], "Couldn't parse trailing -r flag. No remap rule found"),
        (['--ros-args', '--log-level', 'loud'], "Couldn't parse log level: '--log-level loud'"),
        (
            ['--ros-args', '--params-file', '/nonexistent/params.yaml'],
            "Couldn't parse params file: '--params-file /nonexistent/params.yaml'",
        ),
    ],
)
def test_invalid_ros_args_are_clear_errors(context, args, match):
    with pytest.raises((ros.RCLError, ros.UnknownROSArgsError), match=match):
        ros.create_node('bad', context=context, cli_args=args)


def test_invalid_global_args_fail_in_init(ros_domain):
    with pytest.raises(ros.UnknownROSArgsError, match='--nope'):
        ros.init(args=['prog', '--ros-args', '--nope'], context=ros.context.Context())


def test_allow_undeclared_and_auto_declare(context):
    n = ros.create_node(
        'auto',
        context=context,
        cli_args=['--ros-args', '-p', 'a:=1.5'],
        automatically_declare_parameters_from_overrides=True,
    )
    assert n.get_parameter('a').value == 1.5
    u = ros.create_node('undeclared', context=context, allow_undeclared_parameters=True)
    assert u.get_parameter('whatever').type_ == ros.Parameter.Type.NOT_SET


def _ranged_node(context):
    node = ros.create_node('ranged', context=context)
    node.declare_parameter(
        'gain',
        1.0,
        ros.ParameterDescriptor(
            floating_point_range=[ros.FloatingPointRange(from_value=0.0, to_value=2.0, step=0.25)]
        ),
    )
    node.declare_parameter(
        'count',
        4,
        ros.ParameterDescriptor(
            integer_range=[ros.IntegerRange(from_value=10, to_value=0, step=2)]
        ),
    )  # from > to: rclpy swaps them
    return node


@pytest.mark.parametrize(
    'name, value, refusal',
    [
        ('gain', 1.25, None),
        ('gain', 1.3, 'step'),
        ('gain', 2.0, None),
        ('gain', 0.0, None),
        ('gain', 2.1, 'out of range'),
        ('gain', -0.25, 'out of range'),
        ('count', 6, None),
        ('count', 5, 'step'),
        ('count', 10, None),
        ('count', 0, None),
        ('count', 12, 'out of range'),
    ],
)
def test_range_and_step_are_enforced_on_set(context, name, value, refusal):
    node = _ranged_node(context)
    before = node.get_parameter(name).value
    (result,) = node.set_parameters([ros.Parameter(name, value=value)])
    assert result.successful is (refusal is None), result.reason
    assert node.get_parameter(name).value == (before if refusal else value)
    if refusal:
        assert refusal in result.reason
    node.destroy_node()


def test_declaring_off_the_step_is_refused(context):
    node = ros.create_node('off_step', context=context)
    with pytest.raises(ros.InvalidParameterValueException):
        node.declare_parameter(
            'gain',
            0.3,
            ros.ParameterDescriptor(
                floating_point_range=[
                    ros.FloatingPointRange(from_value=0.0, to_value=1.0, step=0.25)
                ]
            ),
        )
    assert not node.has_parameter('gain')
    node.destroy_node()


def test_a_runtime_set_reaches_the_callback_and_a_refusal_keeps_the_value(context):
    node = ros.create_node('runtime', context=context)
    node.declare_parameter('gain', 1.0)
    applied = []

    def on_set(params):
        if any(p.value <= 0.0 for p in params):
            return ros.SetParametersResult(successful=False, reason='gain must be > 0')
        applied.extend(p.value for p in params)
        return ros.SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(on_set)
    assert node.set_parameters([ros.Parameter('gain', value=3.0)])[0].successful
    refused = node.set_parameters([ros.Parameter('gain', value=-1.0)])[0]
    assert (refused.successful, refused.reason) == (False, 'gain must be > 0')
    assert applied == [3.0] and node.get_parameter('gain').value == 3.0
    node.destroy_node()


# --- parameter files in the forms rcl_yaml_param_parser accepts, matched as rclpy matches them ---

FORMS_YAML = """\
/**:
  ros__parameters:
    every: 1
/**:
  ctl:
    ros__parameters:
      any_ns: 2
      gains: {k1: 0.5}
/rov/ctl:
  ros__parameters:
    exact: 3
rov:
  ctl:
    ros__parameters:
      nested: 4
  other:
    ros__parameters:
      for_other: 5
ctl:
  ros__parameters:
    root_only: 6
/rov/*:
  ros__parameters:
    one_token: 7
/**/deep:
  ros__parameters:
    w: 8
/a/deep:
  ros__parameters:
    w: 9
"""
NAMES = (
    'every',
    'any_ns',
    'gains.k1',
    'exact',
    'nested',
    'for_other',
    'root_only',
    'one_token',
    'w',
    'x',
    'q',
)


def _overrides(context, name, namespace, args):
    """Return the parameters a node gets from its --ros-args (declared from the overrides)."""
    n = ros.create_node(
        name,
        namespace=namespace,
        context=context,
        cli_args=args,
        automatically_declare_parameters_from_overrides=True,
    )
    got = {k: n.get_parameter(k).value for k in NAMES if n.has_parameter(k)}
    n.destroy_node()
    return got


@pytest.mark.parametrize(
    'name, namespace, expected',
    [
        (
            'ctl',
            '/rov',
            {'every': 1, 'any_ns': 2, 'gains.k1': 0.5, 'exact': 3, 'nested': 4, 'one_token': 7},
        ),
        ('ctl', None, {'every': 1, 'any_ns': 2, 'gains.k1': 0.5, 'root_only': 6}),
        ('other', '/rov', {'every': 1, 'for_other': 5, 'one_token': 7}),
        ('ctl', '/rov/sub', {'every': 1, 'any_ns': 2, 'gains.k1': 0.5}),  # '*' is one token only
        ('deep', None, {'every': 1, 'w': 8}),  # '/**/' includes none
        ('deep', '/a', {'every': 1, 'w': 9}),  # the later entry wins
        ('deep', '/b/c', {'every': 1, 'w': 8}),
    ],
)
def test_params_file_forms_and_node_matching(context, tmp_path, name, namespace, expected):
    f = tmp_path / 'forms.yaml'
    f.write_text(FORMS_YAML)
    assert (
        _overrides(context, name, namespace, ['--ros-args', '--params-file', str(f)]) == expected
    )


def test_override_order_is_rcls_entry_order(context, tmp_path):
    # one set of arguments is one rcl_params_t: '-p x:=3' updates the '/**' entry in place, and
    # the file's later 'ctl' entry still overrides it for /ctl
    f = tmp_path / 'order.yaml'
    f.write_text('/**:\n  ros__parameters: {x: 1}\nctl:\n  ros__parameters: {x: 2}\n')
    assert _overrides(
        context, 'ctl', None, ['--ros-args', '--params-file', str(f), '-p', 'x:=3']
    ) == {'x': 2}
    assert _overrides(
        context, 'sim', None, ['--ros-args', '--params-file', str(f), '-p', 'x:=3']
    ) == {'x': 3}
    # a node-prefixed -p names a node in the root namespace, as a file's 'ctl:' entry does
    args = ['--ros-args', '-p', 'ctl:q:=1.5']
    assert _overrides(context, 'ctl', None, args) == {'q': 1.5}
    assert _overrides(context, 'ctl', '/rov', args) == {}


def test_node_arguments_override_global_ones(make_context, tmp_path):
    f = tmp_path / 'global.yaml'
    f.write_text('/**:\n  ros__parameters: {x: 1}\nctl:\n  ros__parameters: {x: 2}\n')
    ctx = make_context(args=['prog', '--ros-args', '--params-file', str(f)])
    assert _overrides(ctx, 'ctl', None, None) == {'x': 2}
    assert _overrides(ctx, 'ctl', None, ['--ros-args', '-p', 'x:=3']) == {'x': 3}


def test_params_file_values_typed_as_rcl(context, tmp_path):
    f = tmp_path / 'types.yaml'
    f.write_text(
        '/**:\n  ros__parameters:\n    hex: 0x10\n    octal: 010\n    under: 1_000\n    exp: 1e3\n'
        '    half: .5\n    y: y\n    off: off\n    quoted: "1"\n    nul: null\n    tilde: ~\n'
        '    seq: [1, 2]\n    words: [a, "b"]\n    inf: .inf\n'
    )
    n = ros.create_node(
        'typed',
        context=context,
        cli_args=['--ros-args', '--params-file', str(f)],
        automatically_declare_parameters_from_overrides=True,
    )
    got = {
        k: n.get_parameter(k).value
        for k in (
            'hex',
            'octal',
            'under',
            'exp',
            'half',
            'y',
            'off',
            'quoted',
            'nul',
            'tilde',
            'seq',
            'words',
            'inf',
        )
    }
    assert got == {
        'hex': 16,
        'octal': 8,
        'under': '1_000',
        'exp': 1000.0,
        'half': 0.5,
        'y': True,
        'off': False,
        'quoted': '1',
        'nul': 'null',
        'tilde': '~',
        'seq': [1, 2],
        'words': ['a', 'b'],
        'inf': float('inf'),
    }
    assert type(got['exp']) is float and type(got['hex']) is int


@pytest.mark.parametrize(
    'text, match',
    [
        ('9node:\n  ros__parameters: {x: 1}\n', 'node name must not start with a number'),
        (
            'node-x:\n  ros__parameters: {x: 1}\n',
            'node name must not contain characters other than alphanumerics',
        ),
        ('no_params:\n  x: 1\n', 'Cannot have a value before ros__parameters'),
        ('ros__parameters:\n  x: 1\n', 'There are no node names before ros__parameters'),
        (
            '/**:\n  ros__parameters: {x: [1, 2.0]}\n',
            "Sequence should be of same type. Value type 'double'",
        ),
        ('a: &x\n  ros__parameters: {x: 1}\nb: *x\n', 'Will not support aliasing'),
        ('/**:\n  ros__parameters: [1, 2]\n', 'ros__parameters'),
        ('/**:\n  ros__parameters: {x: 1\n', 'line 2'),
    ],
)
def test_bad_params_files_are_clear_errors(context, tmp_path, text, match):
    f = tmp_path / 'bad.yaml'
    f.write_text(text)
    with pytest.raises(
        ros.RCLError,
        match=f"Couldn't parse params file: '--params-file {re.escape(str(f))}'.*{match}",
    ):
        ros.create_node('bad', context=context, cli_args=['--ros-args', '--params-file', str(f)])
