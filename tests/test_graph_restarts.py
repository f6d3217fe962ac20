"""
Issue 14 on the multi-process graph.

Nodes killed and restarted mid-run (lockstep and real time), the vehicle stand-in
(tests/vehicle_standin.py) started before the graph in both modes, and a SIGKILLed runner leaving
no process behind. Scenario: tests/scenarios/restart_fault.yaml (w3 = 0.7 at 20 s): the fault comes
after the restart and must be diagnosed as in the paper's C2.
"""

import json
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import time

import pytest
from rov_msgs_py.pytest_fixtures import next_domain_id

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'scripts'))
from bench_graph import descendants  # noqa: E402, I100 (after the sys.path entry for bench_graph)
from bench_realtime import start_hogs, stop_hogs  # noqa: E402, I100

SCENARIO = str(ROOT / 'tests' / 'scenarios' / 'restart_fault.yaml')
TIMING_FAULTS = str(ROOT / 'tests' / 'scenarios' / 'realtime_timing_faults.yaml')
HOGS = 4
"""CPU pressure (issue 28): busy-loop processes at the graph's priority, two per CPU here."""
CPU_PRESSURE_GROUP = 'cpu_pressure'
"""The tests under CPU pressure share one xdist worker: in turn, never 8 hogs at once."""
STANDIN = ROOT / 'tests' / 'vehicle_standin.py'
RUN_GRAPH = ROOT / 'scripts' / 'run_graph.py'
pytestmark = pytest.mark.skipif(not sys.platform.startswith('linux'), reason='needs /proc')


def _env(domain):
    return dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(domain))


def _node_pid(runner: int, name: str):
    for pid in descendants(runner):
        try:
            argv = Path(f'/proc/{pid}/cmdline').read_bytes().split(b'\0')
        except OSError:
            continue
        if any(Path(a.decode(errors='replace')).name == name for a in argv):
            return pid
    return None


VEHICLE_NICE = -10
"""Nice value of the vehicle stand-in: it is the vehicle (its own computer and autopilot), which
the graph's CPU pressure does not slow. At the graph's priority, beside the hogs and another test
worker's graph, it fell 11 s behind its own clock at start and 53 s at the end (measured), and no
controller can act on such samples (all dropped as older than odom_max_age_s, rightly)."""


def _vehicle_priority() -> None:
    try:
        os.setpriority(os.PRIO_PROCESS, 0, VEHICLE_NICE)
    except PermissionError:
        pass  # not root: the stand-in runs at the graph's priority


def _wait_for(predicate, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    return None


def _run_graph(tmp_path, domain, *extra, scenario=SCENARIO):
    cmd = [
        sys.executable,
        str(RUN_GRAPH),
        '--scenario',
        scenario,
        '--layout',
        'per-node',  # a process per node, each restarted on its own
        '--no-mcap',
        '--no-figures',
        '--out',
        str(tmp_path),
        '--domain',
        str(domain),
        *extra,
    ]
    return subprocess.Popen(
        cmd, env=_env(domain), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )


FAULT_T = 20.0  # s of mission time: w3 = 0.7 (restart_fault.yaml)
WARMUP_S = 5.0  # s: detection.warmup_s of fdd.yaml, no detection before it


def _assert_c2(tmp_path, out, mission_offset=0.0):
    """
    Assert one phase, thruster 3 at 0.7 +- 0.05 (the paper's C2).

    mission_offset: mission time of the graph's time 0 (summary times count from the first stamp
    the graph saw; a vehicle that was on before the graph is that much further in its mission).
    """
    phases = json.loads((tmp_path / 'summary.json').read_text())['afd_phases']
    assert len(phases) == 1, (phases, out[-4000:])
    ph = phases[0]
    assert ph['decision'] == 'fault' and ph['isolated_thruster'] == 3, (ph, out[-4000:])
    assert abs(ph['w_hat'][2] - 0.7) <= 0.05 and all(
        abs(w - 1.0) < 0.05 for i, w in enumerate(ph['w_hat']) if i != 2
    )
    assert ph['t_detect'] >= WARMUP_S  # warm-up: graph time
    assert ph['t_detect'] + mission_offset >= FAULT_T  # after the fault: mission time


def _stamp(text: str, pattern: str) -> float:
    match = re.search(pattern + r' (-?[0-9.]+) s', text)
    assert match, (pattern, text[-4000:])
    return float(match.group(1))


NODES = ('controller_node', 'detector_node', 'isolator_node', 'supervisor_node')
KILL_ORDER = ('controller_node', 'supervisor_node', 'isolator_node', 'detector_node')
"""Real time: the four nodes killed in one run, 2 s apart, from 2 s after the simulator started;
the detector last (8 s; up again and warmed up, 5 s, well before the fault at 20 s). One run on
the wall clock instead of four (~75 s each) covers each node's restart as the per-node runs do."""


def _kill(proc, node) -> None:
    victim = _node_pid(proc.pid, node)
    assert victim is not None, f'no {node} process'
    os.kill(victim, signal.SIGKILL)


def _run_with_kills(tmp_path, mode, kills, interval_s) -> str:
    """Run the graph, SIGKILL `kills` in turn `interval_s` apart; return its output."""
    proc = _run_graph(tmp_path, next_domain_id(), '--mode', mode)
    try:
        assert _wait_for(lambda: _node_pid(proc.pid, 'sim_node'), 90.0), (
            'the simulator never started'
        )
        for node in kills:
            time.sleep(interval_s)  # a few seconds into the run (lockstep: ~3x real time)
            _kill(proc, node)
        out, _ = proc.communicate(timeout=400)
    finally:
        if proc.poll() is None:
            proc.kill()
    (tmp_path / 'run_graph.log').write_text(out)
    assert proc.returncode == 0, out[-4000:]
    return out


def _restarted(out: str, node: str) -> bool:
    return f'{node} exited with status -9; restart 1 of' in out


@pytest.mark.slow
@pytest.mark.parametrize('node', NODES)
def test_a_node_killed_mid_run_is_restarted_and_the_later_fault_diagnosed(tmp_path, node):
    out = _run_with_kills(tmp_path, 'lockstep', [node], 2.0)
    assert _restarted(out, node), out[-4000:]
    _assert_c2(tmp_path, out)


@pytest.mark.slow
def test_each_node_killed_in_real_time_is_restarted_and_the_later_fault_diagnosed(tmp_path):
    out = _run_with_kills(tmp_path, 'realtime', KILL_ORDER, 2.0)
    assert [n for n in KILL_ORDER if not _restarted(out, n)] == [], out[-4000:]
    _assert_c2(tmp_path, out)


STRESS_DURATION_S = 70.0
"""s of a stand-in run under CPU pressure: restart_fault.yaml's 61 s and one more AFD injection
(10 s; the phase is repeated, supervisor afd_tries, when a starved graph left a gap in its first
window: seen once at 0.565 s), less the stand-in's lead. Not longer: on this ellipse the C2
vehicle's demand is outside its attainable set most of the time from about 64 s of mission time,
and the safe state (controller.yaml safe_state.unattainable_s, 20 s net) ended the mission at 84.1
and 85.3 s of mission time in two 85 s runs (graph time plus a lead of 5.1 and 5.5 s); one CI
run of 85 s ended with a second, undecided phase. 70 s ends by about 76 s of mission time."""


@pytest.fixture
def cpu_pressure(request):
    """HOGS busy-loop processes while the test runs, if its parameter is 'stress'; the load."""
    load = getattr(request, 'param', 'idle')
    hogs = start_hogs(HOGS) if load == 'stress' else []
    yield load
    stop_hogs(hogs)


@pytest.mark.slow
@pytest.mark.parametrize(
    'mode, cpu_pressure',
    [
        pytest.param('lockstep', 'idle', id='lockstep'),
        pytest.param('realtime', 'idle', id='realtime'),
        pytest.param(
            'realtime',
            'stress',
            id='realtime-stress',
            marks=pytest.mark.xdist_group(CPU_PRESSURE_GROUP),
        ),
    ],
    indirect=['cpu_pressure'],
)
def test_the_vehicle_stand_in_started_first_gives_the_paper_decision(
    tmp_path, mode, cpu_pressure
):
    domain = next_domain_id()
    log = tmp_path / 'standin.log'
    with open(log, 'w') as fh:
        standin = subprocess.Popen(
            [sys.executable, str(STANDIN), '--mode', mode, '--scenario', SCENARIO],
            env=_env(domain),
            stdout=fh,
            stderr=subprocess.STDOUT,
            text=True,
            preexec_fn=_vehicle_priority,
        )
    try:
        # the vehicle is powered on, and publishing, before the graph (a loaded host can take
        # seconds to start the stand-in: wait for its first sample, not a fixed time)
        assert _wait_for(lambda: 'mission time 0 at stamp' in log.read_text(), 60.0), (
            log.read_text()[-4000:]
        )
        time.sleep(3.0)
        longer = ['--duration', f'{STRESS_DURATION_S:g}'] if cpu_pressure == 'stress' else []
        proc = _run_graph(tmp_path, domain, '--mode', mode, '--no-sim', *longer)
        try:
            out, _ = proc.communicate(timeout=400)
        finally:
            if proc.poll() is None:
                proc.kill()
    finally:
        standin.send_signal(signal.SIGINT)
        try:
            standin.wait(timeout=10)
        except subprocess.TimeoutExpired:
            standin.kill()
    (tmp_path / 'run_graph.log').write_text(out)
    assert proc.returncode == 0, out[-4000:]
    assert ('/clock found' if mode == 'lockstep' else 'no /clock, nodes on wall time') in out
    assert 'not after the previous one' not in out
    offset = _stamp(out, 'time origin') - _stamp(log.read_text(), 'mission time 0 at stamp')
    if mode == 'lockstep':
        assert offset == 0.0  # /clock: the graph runs on the vehicle's own time
    else:
        assert offset > 1.0  # wall stamps: the graph came up seconds after the vehicle
    _assert_c2(tmp_path, out, offset)


@pytest.mark.slow
@pytest.mark.xdist_group(CPU_PRESSURE_GROUP)
@pytest.mark.parametrize('cpu_pressure', ['stress'], indirect=True)
def test_timing_faults_under_cpu_pressure_give_no_early_decision(tmp_path, cpu_pressure):
    """
    Real time behind a start-up backlog and two outages, under CPU pressure (issue 28).

    The detector restarts after each outage; no decision comes before the fault, the fault's is
    the paper's C2, and the controller dropped the backlog rather than answering it.
    """
    proc = _run_graph(tmp_path, next_domain_id(), '--mode', 'realtime', scenario=TIMING_FAULTS)
    try:
        out, _ = proc.communicate(timeout=400)
    finally:
        if proc.poll() is None:
            proc.kill()
    (tmp_path / 'run_graph.log').write_text(out)
    assert proc.returncode == 0, out[-4000:]
    assert re.search(r'restarted after a 0\.[0-9]+ s gap', out), out[-4000:]
    assert not re.search(r'\]: stale odometry', out)  # no old sample answered with zero thrust
    acted = re.search(r'odometry acted on: ([0-9]+) samples', out)
    assert acted and int(acted.group(1)) > 0.5 * 84 * 200, out[-4000:]
    _assert_c2(tmp_path, out)


@pytest.mark.slow
def test_a_sigkilled_runner_leaves_no_node_process(tmp_path):
    proc = _run_graph(tmp_path, next_domain_id(), '--mode', 'realtime')
    try:
        assert _wait_for(lambda: _node_pid(proc.pid, 'sim_node'), 90.0)
        nodes = descendants(proc.pid)
        assert len(nodes) >= 5
        proc.send_signal(signal.SIGINT)
        time.sleep(0.2)
        proc.kill()
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _wait_for(lambda: not any(_alive(p) for p in nodes), 20.0), [
        p for p in nodes if _alive(p)
    ]


def _alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat') as fh:
            return fh.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False
