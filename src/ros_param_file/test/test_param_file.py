"""ros_param_file without middleware: rcl's entry names, scalar typing and rclpy's matching."""

import math

import pytest
from ros_param_file import (
    node_name_matches,
    ParamFileError,
    params_for_node,
    rcl_scalar,
    read_param_file,
)


def test_entries_are_named_by_their_keys_in_first_appearance_order(tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text(
        '/**:\n  a:\n    ros__parameters: {x: 1}\n  ros__parameters: {y: 2}\n'
        'ns:\n  b:\n    ros__parameters: {g: {k: 1.5}}\n'
        '---\n/**:\n  ros__parameters: {z: 3}\n'
    )
    entries = read_param_file(f)
    assert list(entries) == ['/**/a', '/**', 'ns/b']
    assert entries['/**'] == {'y': 2, 'z': 3} and entries['ns/b'] == {'g.k': 1.5}
    assert params_for_node(f) == {'x': 1, 'y': 2, 'z': 3, 'g.k': 1.5}  # '/**': every entry
    assert params_for_node(f, '/ns/b') == {'y': 2, 'z': 3, 'g.k': 1.5}
    assert params_for_node(f, '/a') == {'x': 1, 'y': 2, 'z': 3}


@pytest.mark.parametrize(
    'entry, fqn, matches',
    [
        ('/**', '/a/b/c', True),
        ('**', '/n', True),
        ('/*', '/n', True),
        ('/*', '/ns/n', False),
        ('*', '/n', True),
        ('/ns/*', '/ns/n', True),
        ('ns/*', '/ns/a/n', False),
        ('/**/n', '/n', True),
        ('/**/n', '/a/b/n', True),
        ('/**/n', '/a/nn', False),
        ('n', '/n', True),
        ('n', '/ns/n', False),
        ('/ns/**', '/ns/a/n', True),
        ('/ns/**', '/other/n', False),
        ('/*/n', '/a/n', True),
    ],
)
def test_node_name_matching_is_rclpys(entry, fqn, matches):
    assert node_name_matches(entry, fqn) is matches


@pytest.mark.parametrize(
    'text, value',
    [
        ('1', 1),
        ('-0x1f', -31),
        ('010', 8),
        ('08', 8.0),
        ('9223372036854775808', 9223372036854775808.0),
        ('1e-3', 0.001),
        ('5E+2', 500.0),
        ('.5', 0.5),
        ('1.', 1.0),
        ('-.inf', -math.inf),
        ('inf', math.inf),
        ('1e400', '1e400'),
        ('1_000', '1_000'),
        ('0o7', '0o7'),
        ('1:30', '1:30'),
        ('null', 'null'),
        ('Y', True),
        ('on', True),
        ('OFF', False),
        ('n', False),
        ('TRUE', True),
        ('tRUE', 'tRUE'),
    ],
)
def test_scalars_typed_as_rcl(text, value):
    got = rcl_scalar(text)
    assert got == value and type(got) is type(value)
    assert rcl_scalar(text, quoted=True) == text


def test_nan_and_quoted_values():
    assert math.isnan(rcl_scalar('.NaN')) and rcl_scalar('true', quoted=True) == 'true'


@pytest.mark.parametrize(
    'text, match',
    [
        ('/**:\n  ros__parameters: {x: }\n', 'No value at line 2'),
        ('/ns//n:\n  ros__parameters: {x: 1}\n', 'repeated forward slashes'),
        ('9ns/n:\n  ros__parameters: {x: 1}\n', 'token that starts with a number'),
        (
            '/**:\n  ros__parameters: {x: [true, 1]}\n',
            "Value type 'integer' do not belong at line_num 2",
        ),
        ('[1, 2]\n', 'expected a mapping'),
    ],
)
def test_bad_files(tmp_path, text, match):
    f = tmp_path / 'bad.yaml'
    f.write_text(text)
    with pytest.raises(ParamFileError, match=match):
        read_param_file(f)


def test_missing_file(tmp_path):
    with pytest.raises(ParamFileError, match='cannot read parameter file'):
        read_param_file(tmp_path / 'none.yaml')
