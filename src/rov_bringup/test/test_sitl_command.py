"""run_graph --sitl PATH: the SITL command line (rov_bringup.sitl); SITL is never run here."""

import pytest
from rov_bringup.sitl import find_defaults, sitl_command, sitl_url, SitlSettings

PARM = 'Tools/autotest/default_params/sub-6dof.parm'


def _tree(tmp_path):
    binary = tmp_path / 'ardupilot/build/sitl/bin/ardusub'
    binary.parent.mkdir(parents=True)
    binary.write_text('')
    (tmp_path / 'ardupilot' / PARM).parent.mkdir(parents=True)
    (tmp_path / 'ardupilot' / PARM).write_text('')
    return binary


def test_the_command_is_the_readmes(tmp_path):
    binary = _tree(tmp_path)
    s = SitlSettings.from_yaml()
    defaults = find_defaults(binary, s.defaults)
    assert defaults == (tmp_path / 'ardupilot' / PARM).resolve()
    assert sitl_command(binary, defaults, s) == [
        str(binary), '--model', 'vectored_6dof', '--home', '33.810313,-118.393867,0,185',
        '--defaults', str(defaults), '-w', '--speedup', '1', '-I', '0',
    ]
    assert sitl_url(s) == 'tcp:127.0.0.1:5760'
    fast = s.with_options(4.0, 2)
    assert sitl_command(binary, defaults, fast)[-4:] == ['--speedup', '4', '-I', '2']
    assert sitl_url(fast) == 'tcp:127.0.0.1:5780'


def test_a_missing_parameter_file_or_a_home_under_the_sea_is_refused(tmp_path):
    lone = tmp_path / 'ardusub'
    lone.write_text('')
    with pytest.raises(ValueError, match='--sitl-defaults'):
        find_defaults(lone, PARM)
    s = SitlSettings.from_yaml()
    with pytest.raises(ValueError, match='altitude 0'):
        SitlSettings(**{**s.__dict__, 'home': '33.8,-118.4,584,185'})


def test_run_graph_sitl_builds_the_command_and_points_the_driver_at_it(tmp_path, capsys):
    from rov_bringup.run_graph import parse_args

    binary = _tree(tmp_path)
    a = parse_args(['--driver', 'ardusub', '--sitl', str(binary), '--sitl-speedup', '4'])
    assert a.sitl_command[0] == str(binary.resolve()) and a.sitl_command[-4:-2] == [
        '--speedup', '4'
    ]
    assert a.mavlink == 'tcp:127.0.0.1:5760'
    other = parse_args(['--driver', 'ardusub', '--sitl', str(binary), '--sitl-instance', '2'])
    assert other.sitl_command[-2:] == ['-I', '2'] and other.mavlink == 'tcp:127.0.0.1:5780'
    assert parse_args(['--driver', 'ardusub']).sitl_command is None
    for argv, why in (
        (['--sitl', str(binary)], '--driver ardusub'),
        (['--driver', 'ardusub', '--sitl', str(tmp_path / 'nope')], 'no such file'),
        (['--driver', 'ardusub', '--sitl-speedup', '4'], 'go with --sitl PATH'),
        (['--driver', 'ardusub', '--sitl-instance', '1'], 'go with --sitl PATH'),
        (['--driver', 'ardusub', '--sitl', str(binary), '--sitl-instance', '100'], '0..99'),
    ):
        with pytest.raises(SystemExit):
            parse_args(argv)
        assert why in capsys.readouterr().err


def test_at_a_sitl_speedup_the_graph_runs_on_the_drivers_clock(tmp_path):
    """
    --sitl-speedup N != 1: the driver publishes /clock and the graph takes use_sim_time at once.

    run_graph starts the driver with the graph, so listening for /clock before it heard none.
    """
    from rov_bringup.process_layout import ardusub_clock, ardusub_command
    from rov_bringup.run_graph import parse_args

    binary = _tree(tmp_path)
    fast = parse_args(['--driver', 'ardusub', '--sitl', str(binary), '--sitl-speedup', '4'])
    assert 'publish_clock:=true' in ardusub_command(fast) and ardusub_clock(fast)
    for argv in (['--sitl', str(binary)], ['--sitl', str(binary), '--sitl-speedup', '1'], []):
        assert not ardusub_clock(parse_args(['--driver', 'ardusub', *argv]))
    own = tmp_path / 'clock.yaml'
    own.write_text('rov_ardusub_driver:\n  ros__parameters:\n    publish_clock: true\n')
    assert ardusub_clock(parse_args(['--driver', 'ardusub', '--params', str(own)]))
    assert not ardusub_clock(parse_args([]))  # the simulator: its own /clock
