"""
rov_bringup.run_graph pieces.

--cpu-affinity (which processes share a CPU, and that pinning takes effect) and the end-of-run
drain.
"""

import os
from pathlib import Path
import subprocess
import sys
import time

import pytest
from rov_bringup import run_graph

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'scripts'))  # bench_graph

PROCESSES = {name for names, _ in run_graph.CPU_GROUPS for name in names}
linux_affinity = pytest.mark.skipif(
    not hasattr(os, 'sched_setaffinity'), reason='no sched_setaffinity here'
)


def test_one_cpu_pins_nothing():
    assert run_graph.cpu_layout([0]) == {}
    assert run_graph.cpu_layout([]) == {}


def test_two_cpus_keep_each_hand_off_on_one_cpu():
    layout = run_graph.cpu_layout([0, 1])
    assert set(layout) == PROCESSES
    assert layout['sim_node'] == layout['controller_node'] == frozenset({0})
    assert layout['detector_node'] == layout['supervisor_node'] == frozenset({1})
    # the two light groups go where the heavy ones leave room: recorder with the FDD chain
    assert layout['recorder'] == frozenset({1}) and layout['isolator_node'] == frozenset({0})


def test_enough_cpus_give_every_group_its_own():
    layout = run_graph.cpu_layout([4, 2, 9, 7])  # any CPU numbers, in any order
    cpus = [layout[names[0]] for names, _ in run_graph.CPU_GROUPS]
    assert cpus == [frozenset({2}), frozenset({4}), frozenset({7}), frozenset({9})]
    for names, _ in run_graph.CPU_GROUPS:
        assert len({layout[n] for n in names}) == 1


@linux_affinity
def test_pin_process_restricts_every_thread_of_a_child():
    cpu = min(os.sched_getaffinity(0))
    code = (
        'import threading, time\n'
        'threading.Thread(target=time.sleep, args=(30,), daemon=True).start()\n'
        'print("ready", flush=True)\n'
        'time.sleep(30)\n'
    )
    child = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == 'ready'
        tids = os.listdir(f'/proc/{child.pid}/task')
        assert len(tids) == 2
        assert run_graph.pin_process(child.pid, frozenset({cpu}))
        assert all(os.sched_getaffinity(int(t)) == {cpu} for t in tids)
    finally:
        child.kill()
        child.wait()


@linux_affinity
def test_pin_process_of_a_gone_process_is_false():
    child = subprocess.Popen([sys.executable, '-c', 'pass'])
    child.wait()
    assert run_graph.pin_process(child.pid, frozenset({0})) is False


def test_cpu_affinity_option():
    assert run_graph.parse_args([]).cpu_affinity == 'auto'
    assert run_graph.parse_args(['--cpu-affinity', 'off']).cpu_affinity == 'off'
    with pytest.raises(SystemExit):
        run_graph.parse_args(['--cpu-affinity', 'sometimes'])


@pytest.mark.slow
@linux_affinity
@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason='needs 2 CPUs')
def test_short_lockstep_run_pins_its_nodes_and_stops_at_the_duration(tmp_path):
    """
    A multi-process lockstep run shorter than its scenario.

    The node processes get the CPUs of cpu_layout, and the record ends at --duration (the
    simulator would go on: it is stopped).
    """
    import json

    from bench_graph import descendants
    from rov_msgs_py.pytest_fixtures import next_domain_id

    layout = run_graph.cpu_layout(os.sched_getaffinity(0))
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    cmd = [
        sys.executable,
        '-m',
        'rov_bringup.run_graph',
        '--scenario',
        'nominal',
        '--layout',
        'per-node',  # the layout whose processes are pinned
        '--duration',
        '3',
        '--no-mcap',
        '--no-figures',
        '--out',
        str(tmp_path),
        '--domain',
        str(next_domain_id()),
    ]
    proc = subprocess.Popen(
        cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    seen = {}  # name -> the CPUs its threads may use, at the last look (a child starts on ours)
    try:
        while proc.poll() is None:
            for pid in descendants(proc.pid):
                try:
                    argv = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
                    name = next(
                        (Path(a.decode()).name for a in argv if a.endswith(b'_node')), None
                    )
                    if name in layout:
                        seen[name] = set().union(
                            *(
                                os.sched_getaffinity(int(t))
                                for t in os.listdir(f'/proc/{pid}/task')
                            )
                        )
                except (OSError, StopIteration):
                    continue
            time.sleep(0.05)
        out, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out[-3000:]
    assert 'run_graph: CPUs sim_node' in out
    assert seen == {name: set(layout[name]) for name in seen} and len(seen) == 5, seen
    # samples that came after the cut are not the run's (on rclpy the recorder was once 4 s behind)
    assert json.loads((tmp_path / 'summary.json').read_text())['sim_time_s'] == pytest.approx(
        3.0, abs=1e-6
    )


class _Recorder:
    samples = 0

    @property
    def elapsed(self):
        return 0.005 * self.samples  # one 200 Hz step a sample


class _Executor:
    """spin_once delivers one sample each call while ``live`` (a vehicle that keeps publishing)."""

    def __init__(self, recorder, live_s):
        self.recorder, self.until = recorder, time.monotonic() + live_s

    def spin_once(self, timeout_sec=None):
        if time.monotonic() < self.until:
            self.recorder.samples += 1
            time.sleep(0.001)
        else:
            time.sleep(timeout_sec or 0.0)


def test_drain_stops_at_max_s_when_samples_keep_coming():
    rec = _Recorder()
    t0 = time.monotonic()
    run_graph.drain(_Executor(rec, live_s=60.0), rec, quiet_s=0.1, max_s=0.2)
    assert 0.2 <= time.monotonic() - t0 < 1.0 and rec.samples > 10


def test_drain_stops_once_the_recorder_reaches_until_s():
    rec = _Recorder()
    run_graph.drain(_Executor(rec, live_s=60.0), rec, quiet_s=0.1, max_s=30.0, until_s=0.1)
    assert rec.samples == 20  # 0.1 s of samples, not 30 s of chasing a live graph


def test_drain_returns_once_quiet():
    rec = _Recorder()
    t0 = time.monotonic()
    run_graph.drain(_Executor(rec, live_s=0.3), rec, quiet_s=0.1, max_s=5.0)
    assert 0.4 <= time.monotonic() - t0 < 2.0


@pytest.mark.slow
def test_in_process_run_stops_at_the_duration(tmp_path):
    import json

    from rov_msgs_py.pytest_fixtures import next_domain_id

    env = dict(
        os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(next_domain_id())
    )
    cmd = [
        sys.executable,
        '-m',
        'rov_bringup.run_graph',
        '--scenario',
        'nominal',
        '--duration',
        '2',
        '--in-process',
        '--no-mcap',
        '--no-figures',
        '--quiet',
        '--out',
        str(tmp_path),
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert json.loads((tmp_path / 'summary.json').read_text())['sim_time_s'] == 2.0


@pytest.mark.slow
def test_a_run_without_layout_takes_its_backends_default(tmp_path):
    from rov_bringup.graph import default_layout
    from rov_msgs_py import ros
    from rov_msgs_py.pytest_fixtures import next_domain_id

    assert run_graph.parse_args([]).layout is None  # decided once the backend is known
    env = dict(
        os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(next_domain_id())
    )
    overlay = tmp_path / 'mine.yaml'
    overlay.write_text(OVERLAY)
    cmd = [sys.executable, '-m', 'rov_bringup.run_graph', '--scenario', 'nominal']
    cmd += ['--duration', '1', '--no-mcap', '--no-figures', '--out', str(tmp_path)]
    cmd += ['--vehicle', 'bluerov2_heavy', '--params', str(overlay)]  # also: they start
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f'layout {default_layout(ros.BACKEND)}, backend {ros.BACKEND}' in proc.stdout
    assert 'discovery LOCALHOST (from ROS_AUTOMATIC_DISCOVERY_RANGE)' in proc.stdout
    assert f'bluerov2_heavy.yaml, parameters of {overlay} for rov_sim, rov_control' in proc.stdout


@pytest.mark.parametrize('domain', ['240', 'seven'])
def test_a_bad_ros_domain_id_is_a_clear_error_not_a_traceback(tmp_path, domain):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=domain)
    cmd = [sys.executable, '-m', 'rov_bringup.run_graph', '--duration', '1']
    cmd += ['--out', str(tmp_path)]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert f"ROS_DOMAIN_ID='{domain}' is not a domain id in 0..232" in proc.stderr
    assert 'Traceback' not in proc.stderr + proc.stdout


def test_a_domain_another_process_holds_is_refused_and_a_callers_own_is_taken(tmp_path):
    """A test's (or another run_graph's) claimed domain: exit 2 with the reason; ours: runs."""
    from rov_msgs_py.domain_claims import next_domain_id, release

    holder = subprocess.Popen(
        [sys.executable, '-c', HOLD_A_DOMAIN], stdout=subprocess.PIPE, text=True
    )
    try:
        held = holder.stdout.readline().strip()  # the id the other process now holds
        assert held.isdigit()
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        cmd = [sys.executable, '-m', 'rov_bringup.run_graph', '--duration', '1', '--domain']
        proc = subprocess.run(
            cmd + [held, '--out', str(tmp_path)], env=env, capture_output=True, text=True,
            timeout=120,
        )
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert f'ROS_DOMAIN_ID {held} is in use by another process on this host' in proc.stderr
        assert 'Traceback' not in proc.stderr + proc.stdout
    finally:
        holder.kill()
        holder.wait()
    mine = next_domain_id()  # claimed here: a child run_graph on it is this test's own run
    try:
        proc = subprocess.run(
            cmd + [str(mine), '--out', str(tmp_path / 'own'), '--no-figures', '--no-mcap'],
            env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST'),
            capture_output=True, text=True, timeout=300,
        )
        assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    finally:
        release(mine)


HOLD_A_DOMAIN = """
import sys, time
from rov_msgs_py.domain_claims import next_domain_id
print(next_domain_id(), flush=True)
time.sleep(300)
"""


def test_fifo_priority_of_a_process_is_the_highest_of_its_nodes():
    fifo = run_graph.fifo_priority
    assert fifo(['sim_node'], 50) == 50 and fifo(['detector_node'], 50) == 49
    # composed: run_graph's process with the simulator, the controller and the recorder
    assert fifo(['sim_node', 'controller_node', 'recorder'], 50) == 50
    assert fifo(['detector_node', 'supervisor_node', 'isolator_node'], 50) == 49
    assert fifo(['isolator_node'], 50) == 0 and fifo(['recorder'], 50) == 0
    assert fifo(['sim_node'], 0) == 0 and fifo(['detector_node'], 1) == 1


@pytest.mark.skipif(not hasattr(os, 'sched_setscheduler'), reason='no sched_setscheduler here')
def test_set_fifo_and_back_to_time_shared_on_every_thread():
    import threading

    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        if not run_graph.set_fifo(os.getpid(), 1):
            pytest.skip('SCHED_FIFO not permitted here (needs CAP_SYS_NICE)')
        tids = [int(t) for t in os.listdir(f'/proc/{os.getpid()}/task')]
        assert all(os.sched_getscheduler(t) == os.SCHED_FIFO for t in tids)
        assert run_graph.set_fifo(os.getpid(), 0)
        assert all(os.sched_getscheduler(t) == os.SCHED_OTHER for t in tids)
    finally:
        run_graph.set_fifo(os.getpid(), 0)
        stop.set()
        worker.join()


OVERLAY = """\
/**:
  ros__parameters:
    stale_timeout_s: 0.75        # the FDD nodes
rov_sim:
  ros__parameters:
    lockstep_timeout_s: 7.0
rov_control:
  ros__parameters:
    odom_timeout_s: 0.4
"""
OVERLAID = {  # node name -> (parameter, value) that OVERLAY gives it
    'rov_sim': ('lockstep_timeout_s', 7.0),
    'rov_control': ('odom_timeout_s', 0.4),
    'rov_fdd_detector': ('stale_timeout_s', 0.75),
    'rov_fdd_isolator': ('stale_timeout_s', 0.75),
    'rov_fdd_supervisor': ('stale_timeout_s', 0.75),
}


def _node_args(argv):
    """{node name: its --ros-args} as run_graph builds them for these options."""
    from rov_bringup.graph import NODES, vehicle_profile

    a = run_graph.parse_args(argv)
    a.vehicle_file = vehicle_profile(a.vehicle) if a.vehicle else None
    return {n.name: run_graph.node_arguments(n, a, True, {}) for n in NODES}


def test_params_file_comes_after_each_bundled_file_and_before_the_options(tmp_path):
    from rov_bringup.graph import NODES

    overlay = tmp_path / 'mine.yaml'
    overlay.write_text(OVERLAY)
    for name, args in _node_args(['--params', str(overlay)]).items():
        bundled = str(next(n for n in NODES if n.name == name).params_path())
        files = [v for f, v in zip(args, args[1:]) if f == '--params-file']
        assert files == [bundled, str(overlay)], args
        assert args.index(str(overlay)) < args.index('-p')
    assert all(args.count('--params-file') == 1 for args in _node_args([]).values())


def test_params_overlay_wins_over_the_bundled_values_on_every_node_it_names(tmp_path):
    """The later file wins and /** applies to every node, as rcl and rclpy read them."""
    from rov_bringup.graph import effective_parameters, params_overlay

    overlay = tmp_path / 'mine.yaml'
    overlay.write_text(OVERLAY)
    assert params_overlay(overlay) == list(OVERLAID)
    for name, args in _node_args(['--params', str(overlay)]).items():
        got = effective_parameters(args, name)
        parameter, value = OVERLAID[name]
        assert got[parameter] == value, (name, got)
        assert got['mode'] == 'lockstep'  # run_graph's own -p after it still holds
    plain = _node_args([])
    assert effective_parameters(plain['rov_control'], 'rov_control')['odom_timeout_s'] == 0.5
    assert effective_parameters(plain['rov_fdd_isolator'], 'rov_fdd_isolator')[
        'stale_timeout_s'
    ] == 0.5


@pytest.mark.parametrize(
    'text, why',
    [
        (None, 'cannot read parameter file'),
        ('rov_control: [1, 2\n', 'malformed YAML'),
        ('controller:\n  ros__parameters: {odom_timeout_s: 0.4}\n', "names none of the graph's"),
    ],
)
def test_a_bad_params_file_is_one_line_and_exit_2(tmp_path, capsys, text, why):
    overlay = tmp_path / 'mine.yaml'
    if text is not None:
        overlay.write_text(text)
    assert run_graph.main(['--params', str(overlay), '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and why in err and str(overlay) in err, err


def test_params_and_vehicle_reach_the_running_nodes_through_their_parameter_services(
    tmp_path, context
):
    """The graph's nodes, built in this process from run_graph's --ros-args, asked by a client."""
    from rov_bringup.graph import NODES, VEHICLE_PARAMETER
    from rov_model.model import VEHICLE_PROFILES
    from rov_msgs_py import ros, srv

    overlay = tmp_path / 'mine.yaml'
    overlay.write_text(OVERLAY)
    args = _node_args(['--params', str(overlay), '--vehicle', 'bluerov2_heavy'])
    nodes = [n.load_class()(context=context, cli_args=args[n.name]) for n in NODES]
    asker = ros.create_node('params_asker', context=context)
    executor = ros.SingleThreadedExecutor(context=context)
    for n in nodes + [asker]:
        executor.add_node(n)
    try:
        for name, (parameter, value) in OVERLAID.items():
            client = asker.create_client(srv.GetParameters, f'/{name}/get_parameters')
            assert client.wait_for_service(timeout_sec=10.0), name
            future = client.call_async(
                srv.GetParameters.Request(names=[parameter, VEHICLE_PARAMETER])
            )
            executor.spin_until_future_complete(future, timeout_sec=10.0)
            got = [ros.parameter_value_to_python(v) for v in future.result().values]
            assert got == [value, str(VEHICLE_PROFILES['bluerov2_heavy'])], name
    finally:
        executor.shutdown()
        for n in nodes + [asker]:
            n.destroy_node()


@pytest.mark.parametrize('vehicle', ['bluerov2_heavy', 'ardusub_sitl'])
def test_a_bundled_vehicle_brings_its_calibrated_fdd_numbers_before_params(tmp_path, vehicle):
    """A bundled profile: its fdd_*.yaml on the FDD nodes, its controller_*.yaml (if any) first."""
    from rov_bringup.graph import effective_parameters, NODES
    from rov_control.controller_settings import VEHICLE_CONTROLLER_FILES
    from rov_eval.closed_loop import overlaid_fdd_params
    from rov_fdd.config import load_fdd_params, VEHICLE_FDD_FILES

    calibrated = VEHICLE_FDD_FILES[vehicle]
    assert calibrated.name == f'fdd_{vehicle}.yaml'
    c1 = load_fdd_params(calibrated)['detection.c1']
    assert c1 < 10.0  # N: sized for a 10-20 kg vehicle (Table 1: 300 N)
    overlay = tmp_path / 'mine.yaml'
    overlay.write_text(OVERLAY)
    argv = ['--vehicle', vehicle, '--params', str(overlay)]
    for name, args in _node_args(argv).items():
        n = next(n for n in NODES if n.name == name)
        files = [v for f, v in zip(args, args[1:]) if f == '--params-file']
        if n.package == 'rov_fdd':
            assert files == [str(n.params_path()), str(calibrated), str(overlay)], args
            assert effective_parameters(args, name)['detection.c1'] == c1
        elif n.package == 'rov_control' and vehicle in VEHICLE_CONTROLLER_FILES:
            own = VEHICLE_CONTROLLER_FILES[vehicle]
            assert files == [str(n.params_path()), str(own), str(overlay)], args
            assert effective_parameters(args, name)['allocation.min_load_n'] > 0.0
        else:
            assert files == [str(n.params_path()), str(overlay)], args
    for argv in ([], ['--vehicle', 'paper']):
        assert all(str(calibrated) not in args for args in _node_args(argv).values())
        assert all('controller_' not in ' '.join(args) for args in _node_args(argv).values())
    assert overlaid_fdd_params(vehicle=vehicle)['detection.c1'] == c1
    assert overlaid_fdd_params(vehicle='paper')['detection.c1'] == 300.0


def test_vehicle_names_resolve_and_an_unknown_one_is_exit_2(tmp_path, capsys):
    from rov_bringup.graph import effective_parameters
    from rov_model.model import DEFAULT_VEHICLE_FILE, vehicle_file, VEHICLE_PROFILES

    assert vehicle_file('paper') == DEFAULT_VEHICLE_FILE
    assert vehicle_file('bluerov2_heavy') == DEFAULT_VEHICLE_FILE.with_name('bluerov2_heavy.yaml')
    assert vehicle_file('lab/mine.yaml') == Path('lab/mine.yaml')
    for name, args in _node_args(['--vehicle', 'bluerov2_heavy']).items():
        assert effective_parameters(args, name)['vehicle_file'] == str(
            VEHICLE_PROFILES['bluerov2_heavy']
        )
    assert all('vehicle_file' not in ' '.join(args) for args in _node_args([]).values())
    assert run_graph.main(['--vehicle', 'nautilus', '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and "vehicle 'nautilus': no such bundled profile" in err, err
    assert 'paper, bluerov2_heavy' in err
    broken = tmp_path / 'broken.yaml'
    broken.write_text('/**:\n  ros__parameters:\n    vehicle: {p1: 20.0}\n')
    assert run_graph.main(['--vehicle', str(broken), '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and f'vehicle {broken}: vehicle parameters: missing' in err, err


@pytest.mark.parametrize(
    'option, environment, expected',
    [
        (None, None, ('LOCALHOST', 'default')),
        (None, 'SUBNET', ('SUBNET', 'environment')),
        ('subnet', 'LOCALHOST', ('SUBNET', 'option')),
        ('localhost', 'SUBNET', ('LOCALHOST', 'option')),
    ],
)
def test_discovery_option_then_environment_then_localhost(option, environment, expected):
    from rov_bringup.graph import discovery_range

    environ = {} if environment is None else {'ROS_AUTOMATIC_DISCOVERY_RANGE': environment}
    assert discovery_range(option, environ) == expected
    argv = [] if option is None else ['--discovery', option]
    assert run_graph.parse_args(argv).discovery == option


def test_discovery_option_takes_only_localhost_or_subnet(capsys):
    with pytest.raises(SystemExit) as exc:
        run_graph.parse_args(['--discovery', 'everywhere'])
    assert exc.value.code == 2 and 'localhost' in capsys.readouterr().err


def test_odom_rate_with_the_ardusub_driver_is_the_rate_it_asks_for_and_params_may_name_it(
    tmp_path,
):
    """--odom-rate reaches the ArduSub driver (SET_MESSAGE_INTERVAL); a --params just for it."""
    from rov_bringup.graph import effective_parameters, params_overlay, VEHICLE_DRIVERS
    from rov_bringup.process_layout import ardusub_command

    driver = VEHICLE_DRIVERS['ardusub']
    a = run_graph.parse_args(['--driver', 'ardusub', '--odom-rate', '25'])
    a.vehicle_file = None
    assert effective_parameters(ardusub_command(a), driver.name)['odometry_rate_hz'] == 25.0
    a = run_graph.parse_args(['--driver', 'ardusub'])
    a.vehicle_file = None
    assert not any('odometry_rate_hz' in x for x in ardusub_command(a))  # its file's rate
    own = tmp_path / 'driver.yaml'
    own.write_text(f'{driver.name}:\n  ros__parameters:\n    odometry_rate_hz: 10.0\n')
    assert params_overlay(own) == [driver.name]
    with pytest.raises(SystemExit):
        run_graph.parse_args(['--no-sim', '--odom-rate', '25'])  # a lab's driver: its own rate
