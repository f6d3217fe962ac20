"""
Without the simulator the graph runs in real time unless told otherwise (issue 22).

A vehicle driver publishes /rov/odom best effort and no /clock. Lockstep nodes subscribe the
odometry reliable, match no such publisher and never answer: `run_graph --no-sim` ran in the
default lockstep mode, recorded the vehicle and commanded nothing, without a word. Now
`--no-sim` and the launch file's `sim:=false` imply realtime mode (and wall time) unless a mode is
given (rov_bringup.graph.run_mode, launch_timing). `--no-sim --mode lockstep` stays for a lockstep
simulator started elsewhere, which publishes /clock (tests/test_scenario_paper.py,
test_no_sim_against_an_external_simulator); without a /clock it is refused with one line.
"""

import importlib.util
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import time
import types

from graph_runs import run_graph_recorded
import pytest
from rov_bringup import graph, run_graph

ROOT = Path(__file__).resolve().parent.parent
RUN_GRAPH = ROOT / 'scripts' / 'run_graph.py'
STANDIN = ROOT / 'tests' / 'vehicle_standin.py'
LAUNCH_FILE = ROOT / 'src' / 'rov_bringup' / 'launch' / 'graph.launch.py'
PAPER = ROOT / 'src' / 'rov_scenario' / 'rov_scenario' / 'scenarios' / 'paper.yaml'


def _env(domain):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(domain))
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


@pytest.mark.parametrize(
    'argv, mode',
    [
        ([], 'lockstep'),
        (['--no-sim'], 'realtime'),
        (['--no-sim', '--mode', 'lockstep'], 'lockstep'),  # an external lockstep simulator
        (['--mode', 'realtime'], 'realtime'),
        (['--no-sim', '--mode', 'realtime'], 'realtime'),
    ],
)
def test_run_graph_mode_follows_the_simulator_unless_given(argv, mode):
    assert run_graph.parse_args(argv).mode == mode


def test_run_mode_rejects_an_unknown_mode():
    assert graph.run_mode(True) == 'lockstep' and graph.run_mode(False) == 'realtime'
    with pytest.raises(ValueError, match='fast'):
        graph.run_mode(False, 'fast')


@pytest.mark.parametrize(
    'sim, mode, use_sim_time, expected',
    [
        ('true', '', '', (True, 'lockstep', True)),  # the launch file's defaults: unchanged
        ('true', 'realtime', '', (True, 'realtime', True)),  # the simulator's /clock
        ('false', '', '', (False, 'realtime', False)),  # a vehicle: wall clock, realtime
        ('False', '', '', (False, 'realtime', False)),
        ('false', 'lockstep', '', (False, 'lockstep', True)),  # an external lockstep simulator
        ('false', '', 'true', (False, 'realtime', True)),  # a driver publishing /clock
        ('true', 'lockstep', 'false', (True, 'lockstep', False)),  # given: kept
    ],
)
def test_launch_timing(sim, mode, use_sim_time, expected):
    assert graph.launch_timing(sim, mode, use_sim_time) == expected


@pytest.mark.parametrize(
    'sim, mode, use_sim_time, name',
    [('maybe', '', '', 'sim:='), ('true', 'fast', '', 'mode:='), ('false', '', 'on?', 'use_sim')],
)
def test_launch_timing_names_a_bad_argument(sim, mode, use_sim_time, name):
    with pytest.raises(ValueError, match=name):
        graph.launch_timing(sim, mode, use_sim_time)


def test_lockstep_without_a_simulator_or_clock_is_refused_in_one_line(tmp_path, ros_domain):
    proc = subprocess.run(
        [
            sys.executable,
            str(RUN_GRAPH),
            '--no-sim',
            '--mode',
            'lockstep',
            '--duration',
            '1',
            '--no-mcap',
            '--no-figures',
            '--out',
            str(tmp_path),
        ],
        env=_env(ros_domain),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and 'Traceback' not in proc.stderr, proc.stderr
    assert lines[0].startswith('run_graph: --no-sim --mode lockstep needs') and (
        '--mode realtime' in lines[0]
    )
    assert not (tmp_path / 'summary.json').exists()


@pytest.mark.slow
def test_no_sim_alone_runs_in_real_time_and_commands_a_best_effort_vehicle(tmp_path, ros_domain):
    """The vehicle stand-in in real time: best-effort odometry, no /clock, as a driver."""
    env = _env(ros_domain)
    with open(tmp_path / 'standin.log', 'w') as log:
        standin = subprocess.Popen(
            [sys.executable, str(STANDIN), '--mode', 'realtime', '--scenario', str(PAPER)],
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
    try:
        time.sleep(2.0)  # the vehicle is on before the graph
        counts = run_graph_recorded(
            [
                sys.executable,
                str(RUN_GRAPH),
                '--no-sim',
                '--duration',
                '10',  # wall s from the first odometry, the 2 s /clock wait and start-up in it
                '--no-mcap',
                '--no-figures',
                '--out',
                str(tmp_path / 'run'),
            ],
            env,
            expect='no /clock, nodes on wall time, realtime (the default with --no-sim)',
        )
    finally:
        standin.send_signal(signal.SIGINT)
        try:
            standin.wait(timeout=10)
        except subprocess.TimeoutExpired:
            standin.kill()
            standin.wait()
    # in lockstep the controller matched no odometry publisher: 0 commands, odometry recorded
    assert counts['/rov/odom'] > 0 and counts['/rov/thrusters/cmd'] > 100, counts


@pytest.mark.slow
def test_no_sim_without_a_vehicle_says_what_it_waits_for(ros_domain):
    env = _env(ros_domain)
    del env['ROS_AUTOMATIC_DISCOVERY_RANGE']  # run_graph's default: this computer only, said so
    proc = subprocess.Popen(
        [sys.executable, str(RUN_GRAPH), '--no-sim', '--duration', '5', '--no-mcap'],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    seen = []
    try:
        deadline = time.monotonic() + 90.0
        for line in proc.stdout:
            seen.append(line)
            if 'no /rov/odom within' in line or time.monotonic() > deadline:
                break
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
    assert seen and seen[-1].startswith('run_graph: --no-sim: no /rov/odom within'), seen
    assert f'ROS_DOMAIN_ID {ros_domain}' in seen[-1]
    told = "LOCALHOST (run_graph's default; --discovery subnet for a vehicle driver"
    assert told in seen[0] and told in seen[-1]  # the start line and the notice, with the way out


class _Action:
    """A launch action or substitution stand-in: keeps what it was built with."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    def __init__(self, name):
        self.name = name

    def perform(self, context):
        return context[self.name]


@pytest.fixture
def launch_file(monkeypatch):
    """
    Return graph.launch.py loaded on stand-ins of launch, launch_ros and ament_index_python.

    ROS 2 is not needed: the file's own logic (which nodes, which parameters) runs as it would
    under `ros2 launch`, with the stand-ins recording the actions it returns.
    """
    modules = {
        'ament_index_python': {},
        'ament_index_python.packages': {
            'get_package_prefix': lambda pkg: f'/prefix/{pkg}',
            'get_package_share_directory': lambda pkg: f'/share/{pkg}',
            'get_packages_with_prefixes': dict,
        },
        'launch': {'LaunchDescription': _Action},
        'launch.actions': {
            name: type(name, (_Action,), {})
            for name in (
                'DeclareLaunchArgument',
                'ExecuteProcess',
                'LogInfo',
                'OpaqueFunction',
                'RegisterEventHandler',
                'SetEnvironmentVariable',
                'Shutdown',
            )
        },
        'launch.conditions': {'IfCondition': _Action},
        'launch.event_handlers': {'OnProcessExit': _Action},
        'launch.substitutions': {'LaunchConfiguration': _LaunchConfiguration},
        'launch_ros': {},
        'launch_ros.actions': {'Node': type('Node', (_Action,), {})},
        'launch_ros.parameter_descriptions': {'ParameterValue': _Action},
    }
    for name, attrs in modules.items():
        monkeypatch.setitem(sys.modules, name, types.SimpleNamespace(**attrs))
    spec = importlib.util.spec_from_file_location('graph_launch_under_test', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _launch(module, **arguments):
    """Return the actions of the graph for these launch arguments (the others: their defaults)."""
    description = module.generate_launch_description()
    (entities,) = description.args
    context = {
        e.args[0]: e.kwargs['default_value']
        for e in entities
        if type(e).__name__ == 'DeclareLaunchArgument'
    }
    unknown = set(arguments) - set(context)
    assert not unknown, unknown
    context.update(arguments)
    (build,) = [
        e.kwargs['function']
        for e in entities
        if type(e).__name__ == 'OpaqueFunction' and e.kwargs['function'] is module._graph
    ]
    return build(context)


def _node_parameters(actions):
    """{node name: its merged parameter dicts} of the launch_ros Node actions."""
    out = {}
    for a in actions:
        if type(a).__name__ == 'Node':
            merged = {}
            for p in a.kwargs['parameters']:
                if isinstance(p, dict):
                    merged.update(p)
            out[a.kwargs['name']] = merged
    return out


def _container_settings(actions):
    """{process name: (modes, use_sim_time values)} of the rov_container processes."""
    out = {}
    for a in actions:
        if type(a).__name__ == 'ExecuteProcess' and a.kwargs.get('name') != 'rov_graph_start':
            cmd = ' '.join(str(c) for c in a.kwargs['cmd'])
            out[a.kwargs['name']] = (
                set(re.findall(r'mode:=(\w+)', cmd)),
                set(re.findall(r'use_sim_time:=(\w+)', cmd)),
            )
    return out


def _started_later(actions):
    """Return what the start-up handler starts once the other nodes are up (the simulator)."""
    handlers = [a for a in actions if type(a).__name__ == 'RegisterEventHandler']
    return [
        started
        for h in handlers
        for started in h.args[0].kwargs['on_exit'](types.SimpleNamespace(returncode=0), None)
    ]


def test_launch_sim_false_runs_the_nodes_in_real_time_on_wall_time(launch_file):
    actions = _launch(launch_file, sim='false')
    params = _node_parameters(actions)
    assert set(params) == {n.name for n in graph.NODES if n.executable != graph.SIMULATOR}
    for name, p in params.items():
        assert p['mode'] == 'realtime' and p['use_sim_time'] is False, (name, p)
    assert not _started_later(actions)  # no simulator to start
    for layout in ('composed', 'single'):
        actions = _launch(launch_file, sim='false', layout=layout)
        settings = _container_settings(actions)
        assert settings and not _started_later(actions)
        assert all(graph.SIMULATOR not in name for name in settings), settings
        assert all(v == ({'realtime'}, {'false'}) for v in settings.values()), settings


def test_launch_keeps_a_mode_given_with_sim_false_and_lockstep_with_the_simulator(launch_file):
    params = _node_parameters(_launch(launch_file, sim='false', mode='lockstep'))
    assert params and all(
        p['mode'] == 'lockstep' and p['use_sim_time'] is True for p in params.values()
    ), params
    actions = _launch(launch_file)  # the defaults: the simulator, lockstep, on its /clock
    params = _node_parameters(actions + _started_later(actions))
    assert set(params) == {n.name for n in graph.NODES}
    assert {p['mode'] for p in params.values()} == {'lockstep'}
    assert all(p['use_sim_time'] is True for n, p in params.items() if n != 'rov_sim')
    actions = _launch(launch_file, layout='composed')
    settings = _container_settings(actions + _started_later(actions))
    sim_group = next(name for name in settings if graph.SIMULATOR in name)
    assert settings[sim_group] == ({'lockstep'}, {'true'})  # the controller beside it
    assert all(v == ({'lockstep'}, {'true'}) for v in settings.values()), settings


def test_launch_params_and_vehicle_reach_every_node_after_the_bundled_files(launch_file, tmp_path):
    from rov_control.controller_settings import VEHICLE_CONTROLLER_FILES
    from rov_fdd.config import VEHICLE_FDD_FILES
    from rov_model.model import VEHICLE_PROFILES

    overlay = tmp_path / 'mine.yaml'
    overlay.write_text('rov_control:\n  ros__parameters:\n    odom_timeout_s: 0.4\n')
    vehicle = str(VEHICLE_PROFILES['bluerov2_heavy'])
    actions = _launch(launch_file, params=str(overlay), vehicle='bluerov2_heavy')
    nodes = [a for a in actions + _started_later(actions) if type(a).__name__ == 'Node']
    assert {a.kwargs['name'] for a in nodes} == {n.name for n in graph.NODES}
    calibrated = str(VEHICLE_FDD_FILES['bluerov2_heavy'])  # the FDD nodes': between the two
    controller = str(VEHICLE_CONTROLLER_FILES['bluerov2_heavy'])  # the controller's
    for a in nodes:
        files = [p for p in a.kwargs['parameters'] if isinstance(p, str)]
        own = {'rov_fdd': [calibrated], 'rov_control': [controller]}.get(a.kwargs['package'], [])
        assert files[1:] == own + [str(overlay)], files
    assert all(p['vehicle_file'] == vehicle for p in _node_parameters(nodes).values())
    actions = _launch(launch_file, params=str(overlay), vehicle='bluerov2_heavy', layout='single')
    (container,) = [a for a in actions + _started_later(actions) if type(a).__name__ != 'Node']
    cmd = ' '.join(container.kwargs['cmd'])
    assert cmd.count(f'--params-file {overlay}') == len(graph.NODES)
    assert cmd.count(f'vehicle_file:="{vehicle}"') == len(graph.NODES)
    assert cmd.count(f'--params-file {calibrated}') == 3  # detector, isolator, supervisor
    assert cmd.count(f'--params-file {controller}') == 1
    with pytest.raises(RuntimeError, match='no such bundled profile'):
        _launch(launch_file, vehicle='nautilus')
    with pytest.raises(RuntimeError, match='cannot read parameter file'):
        _launch(launch_file, params=str(tmp_path / 'missing.yaml'))


@pytest.mark.parametrize(
    'argument, environment, expected',
    [('', None, 'LOCALHOST'), ('subnet', 'LOCALHOST', 'SUBNET'), ('', 'SUBNET', 'SUBNET')],
)
def test_launch_discovery_sets_the_range_of_every_process(
    launch_file, monkeypatch, argument, environment, expected
):
    if environment is None:
        monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)
    else:
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', environment)
    setter, said = launch_file._discovery({'discovery': argument})
    assert setter.args == ('ROS_AUTOMATIC_DISCOVERY_RANGE', expected)
    assert said.kwargs['msg'].startswith(f'rov graph: discovery {expected}')


def test_launch_driver_ardusub_mirrors_run_graph_driver_ardusub_mavlink(launch_file):
    from rov_model.model import VEHICLE_PROFILES

    actions = _launch(
        launch_file, driver='ardusub', mavlink='udpin:0.0.0.0:14550', vehicle='ardusub_sitl',
        scenario='ardusub_fault',
    )
    params = _node_parameters(actions)
    assert 'rov_sim' not in params and not _started_later(actions)  # no simulator
    assert params['rov_ardusub_driver'] == {
        'mavlink_url': 'udpin:0.0.0.0:14550',
        'vehicle_file': str(VEHICLE_PROFILES['ardusub_sitl'].resolve()),
        'sitl_scenario': 'ardusub_fault',
    }
    driver = next(a for a in actions if a.kwargs.get('name') == 'rov_ardusub_driver')
    assert driver.kwargs['executable'] == 'ardusub_driver_node'
    assert driver.kwargs['parameters'][0].endswith('config/ardusub_driver.yaml')
    others = {n: p for n, p in params.items() if n != 'rov_ardusub_driver'}
    assert set(others) == {n.name for n in graph.NODES if n.executable != graph.SIMULATOR}
    assert all(p['mode'] == 'realtime' and p['use_sim_time'] is False for p in others.values())
    # the same parameters as run_graph gives the driver
    from rov_bringup.run_graph import ardusub_command, parse_args

    cmd = ardusub_command(parse_args([
        '--driver', 'ardusub', '--mavlink', 'udpin:0.0.0.0:14550', '--vehicle', 'ardusub_sitl',
        '--scenario', 'ardusub_fault',
    ]))
    given = dict(cmd[i + 1].split(':=', 1) for i, x in enumerate(cmd) if x == '-p')
    assert {k: v.strip('"') for k, v in given.items()} == params['rov_ardusub_driver']
    # composed: the FDD container and the controller's, the driver beside them
    actions = _launch(launch_file, driver='ardusub', layout='composed')
    assert 'rov_ardusub_driver' in _node_parameters(actions)
    assert all(graph.SIMULATOR not in name for name in _container_settings(actions))


def test_launch_driver_vehicle_starts_the_projects_vehicle_driver(launch_file):
    actions = _launch(launch_file, driver='vehicle', vehicle='bluerov2_heavy')
    params = _node_parameters(actions)
    assert set(params) == {'rov_vehicle_driver'} | {
        n.name for n in graph.NODES if n.executable != graph.SIMULATOR
    }
    assert params['rov_vehicle_driver'] == {'vehicle_file': str(graph.vehicle_profile(
        'bluerov2_heavy'))}
    assert 'rov_vehicle_driver' not in _node_parameters(_launch(launch_file, sim='false'))
    actions = _launch(launch_file, driver='sim')
    assert 'rov_sim' in _node_parameters(actions + _started_later(actions))


@pytest.mark.parametrize(
    'arguments, text',
    [
        ({'mavlink': 'tcp:127.0.0.1:5760'}, 'add driver:=ardusub'),
        ({'driver': 'vehicle', 'mavlink': 'tcp:127.0.0.1:5760'}, 'add driver:=ardusub'),
        ({'driver': 'ros'}, 'driver:=ros: expected one of sim, vehicle, ardusub'),
        ({'driver': 'sim', 'sim': 'false'}, 'contradicts'),
    ],
)
def test_launch_driver_arguments_that_do_not_fit_are_one_line(launch_file, arguments, text):
    with pytest.raises(RuntimeError, match=text):
        _launch(launch_file, **arguments)
