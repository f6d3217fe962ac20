"""
Scenario acceptance (issue 6): the paper's C1-C3 through the whole graph.

Runs scripts/run_graph.py in separate processes (each with its own ROS_DOMAIN_ID and
localhost-only discovery) and checks summary.json against the paper's results.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

import pytest
from rov_msgs_py.pytest_fixtures import next_domain_id

ROOT = Path(__file__).resolve().parent.parent
RUN_GRAPH = ROOT / 'scripts' / 'run_graph.py'
TOL = 0.05


def run_graph(tmp_path_factory, *extra: str, name: str) -> dict:
    out = tmp_path_factory.mktemp(name)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.pop('ROS_LOCALHOST_ONLY', None)
    cmd = [
        sys.executable,
        str(RUN_GRAPH),
        '--out',
        str(out),
        '--domain',
        str(next_domain_id()),
        '--quiet',
        '--no-figures',
        *extra,
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f'{cmd} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}'
    summary = json.loads((out / 'summary.json').read_text())
    summary['_out'] = out
    return summary


@pytest.fixture(scope='module')
def paper_in_process(tmp_path_factory):
    return run_graph(
        tmp_path_factory, '--scenario', 'paper', '--in-process', '--seed', '0', name='paper_inproc'
    )


@pytest.fixture(scope='module')
def nominal_in_process(tmp_path_factory):
    return run_graph(
        tmp_path_factory,
        '--scenario',
        'nominal',
        '--in-process',
        '--seed',
        '0',
        '--no-mcap',
        name='nominal_inproc',
    )


@pytest.fixture(scope='module')
def paper_multi_process(tmp_path_factory):
    return run_graph(
        tmp_path_factory, '--scenario', 'paper', '--seed', '0', name='paper_multiproc'
    )


def decisions(summary: dict) -> list:
    return [(p['decision'], p['isolated_thruster']) for p in summary['afd_phases']]


STORED_SUMMARY = Path(__file__).parent / 'data' / 'paper_summary.json'
"""The paper run's summary (seed 0; test_paper_summary_equals_the_stored_copy keeps it equal to
the run's). The runs that only compare decisions with it read it instead of paper_in_process,
so that they need no module fixture and spread over the xdist workers (tests/conftest.py groups
the tests of a module fixture on one worker: the paper group was ~380 s of one worker's time)."""


def stored_decisions() -> list:
    return decisions(json.loads(STORED_SUMMARY.read_text()))


def check_paper(summary: dict) -> None:
    phases = summary['afd_phases']
    assert len(phases) == 3, f'expected 3 AFD phases, got {json.dumps(phases, indent=1)}'
    c1, c2, c3 = phases
    assert 30.0 <= c1['t_start'] <= 60.0
    assert c1['decision'] == 'disturbance' and c1['isolated_thruster'] is None
    assert c1['w_hat'] == pytest.approx([1.0, 1.0, 1.0, 1.0])
    assert c2['decision'] == 'fault' and c2['isolated_thruster'] == 3
    assert c2['t_detect'] >= 70.0 and c3['t_detect'] >= 110.0
    assert abs(c2['w_hat'][2] - 0.7) <= TOL
    assert c3['decision'] == 'fault' and c3['isolated_thruster'] == 2
    final = summary['w_hat_final']
    assert abs(final[1] - 0.4) <= TOL and abs(final[2] - 0.7) <= TOL
    assert abs(final[0] - 1.0) <= TOL and abs(final[3] - 1.0) <= TOL


def check_table2_pattern(summary: dict, c3: float) -> None:
    r1, r2, r3 = (p['r'] for p in summary['afd_phases'])
    assert max(r1) < c3, f'C1 r {r1} must stay under c3 = {c3}'
    assert max(r2) > c3 and max(r3) > c3
    assert max(r3) > max(r2)


def fdd_c3() -> float:
    from ros_param_file import params_for_node

    return float(params_for_node(ROOT / 'src/rov_fdd/rov_fdd/config/fdd.yaml')['isolation.c3'])


@pytest.mark.slow
def test_paper_in_process_reproduces_c1_c2_c3(paper_in_process):
    check_paper(paper_in_process)
    check_table2_pattern(paper_in_process, fdd_c3())
    assert paper_in_process['w_true_final'] == pytest.approx([1.0, 0.4, 0.7, 1.0])


@pytest.mark.slow
def test_paper_multi_process_same_decisions(paper_multi_process, paper_in_process):
    check_paper(paper_multi_process)
    assert decisions(paper_multi_process) == decisions(paper_in_process)


@pytest.mark.slow
def test_paper_multi_process_same_summary(paper_multi_process, paper_in_process):
    """
    Not only the decisions.

    Every number of summary.json but the wall time (the step 0 the simulator repeats while the
    controller starts must not count twice).
    """
    drop = ('wall_time_s', '_out')
    assert {k: v for k, v in paper_multi_process.items() if k not in drop} == {
        k: v for k, v in paper_in_process.items() if k not in drop
    }


@pytest.mark.slow
def test_multi_process_recording_has_the_steps_to_the_end(paper_multi_process):
    """
    The recording has the per-step topics from the start to the last step.

    The runner takes the recorder's samples in batches (RECORDER_BATCH_S) and drains them at the
    end: the per-step topics are in the MCAP from the start to the last step.
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    counts, last = {}, {}
    stamp = {
        '/rov/sim/truth': -1,
        '/rov/fdd/residual': -1,
        '/rov/fdd/command': 0,
    }  # index of the stamp
    with open(paper_multi_process['_out'] / 'recording.mcap', 'rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            topics=[
                '/rov/sim/truth',
                '/rov/thrusters/cmd',
                '/rov/fdd/residual',
                '/rov/fdd/command',
            ]
        ):
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            if topic in stamp:
                last[topic] = max(last.get(topic, 0.0), decoded.data[stamp[topic]])
    steps = 150 * 200
    for topic, n in counts.items():
        assert n >= 0.99 * steps, f'{topic}: {n} of {steps} steps recorded'
    assert len(counts) == 4
    # the last step's residual and command come after the simulator's last truth: the drain got
    # them
    assert last == {topic: pytest.approx(150.0) for topic in stamp}


@pytest.mark.slow
def test_nominal_has_no_afd_phase(nominal_in_process):
    assert nominal_in_process['afd_phases'] == []
    assert nominal_in_process['w_hat_final'] == pytest.approx([1.0] * 4)


def _rms_after(summary: dict, t_from: float) -> float:
    import numpy as np

    data = np.load(summary['_out'] / 'timeseries.npz')
    t, e = data['tracking_t'], data['tracking_error']
    sel = t >= t_from
    assert sel.sum() > 100, 'too few samples after the last identification'
    return float(np.sqrt(np.mean(e[sel, 0] ** 2 + e[sel, 1] ** 2)))


@pytest.mark.slow
def test_tracking_recovers_after_last_identification(paper_in_process, nominal_in_process):
    t_resume = paper_in_process['afd_phases'][-1]['t_end'] + 5.0
    faulty = _rms_after(paper_in_process, t_resume)
    fault_free = _rms_after(nominal_in_process, t_resume)
    assert faulty <= 2.0 * fault_free, (
        f'post-identification RMS {faulty:.4f} m vs fault-free {fault_free:.4f} m'
    )


@pytest.mark.slow
@pytest.mark.parametrize('seed', [1, 2])
def test_decisions_identical_across_seeds(tmp_path_factory, seed):
    other = run_graph(
        tmp_path_factory,
        '--scenario',
        'paper',
        '--in-process',
        '--seed',
        str(seed),
        '--no-mcap',
        name=f'paper_seed{seed}',
    )
    assert decisions(other) == stored_decisions()


@pytest.mark.slow
def test_no_sim_against_an_external_simulator(tmp_path_factory):
    """--no-sim: the simulator runs as a separate process standing in for a vehicle driver."""
    domain = str(next_domain_id())
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=domain)
    env.pop('ROS_LOCALHOST_ONLY', None)
    sim_exe = Path(sys.executable).parent / 'sim_node'
    sim = subprocess.Popen(
        [
            str(sim_exe),
            '--ros-args',
            '-p',
            'scenario:=paper',
            '-p',
            'seed:=0',
            '-p',
            'mode:=lockstep',
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        summary = run_graph(
            tmp_path_factory,
            '--scenario',
            'paper',
            '--no-sim',
            '--mode',
            'lockstep',
            '--domain',
            domain,
            name='paper_nosim',
        )
    finally:
        try:
            sim.wait(timeout=60)
        except subprocess.TimeoutExpired:
            sim.kill()
            sim.wait()
    assert summary['w_true_final'] is None
    assert decisions(summary) == stored_decisions()
    check_paper(summary)


@pytest.mark.slow
def test_mcap_recording_decodes_as_ros2(paper_in_process):
    """
    The recording is a ros2-profile MCAP whose messages decode with their schemas.

    The recording is a ros2-profile MCAP whose CDR messages decode with their ros2msg schemas
    (what Foxglove and `ros2 bag` do).
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    counts, odom_stamps = {}, []
    with open(paper_in_process['_out'] / 'recording.mcap', 'rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        fh.seek(0)
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            topics=['/rov/odom', '/rov/fdd/status', '/rov/fdd/w_hat']
        ):
            if channel.topic == '/rov/odom':
                assert schema.name == 'nav_msgs/msg/Odometry'
                assert decoded.header.frame_id == 'world' and decoded.child_frame_id == 'base_link'
                odom_stamps.append(decoded.header.stamp.sec + 1e-9 * decoded.header.stamp.nanosec)
            elif channel.topic == '/rov/fdd/w_hat':
                assert len(decoded.data) == 4
            else:
                assert decoded.status[0].values
    for topic in (
        '/rov/odom',
        '/rov/thrusters/cmd',
        '/rov/wrench/cmd',
        '/rov/fdd/residual',
        '/rov/fdd/status',
        '/rov/fdd/w_hat',
        '/clock',
        '/rov/reference',
        '/rov/control/afd_record',
        '/rov/fdd/afd_record',
        '/rov/fdd/isolation',
    ):
        assert counts.get(topic, 0) > 0, f'{topic} missing from the recording: {counts}'
    assert counts['/rov/odom'] >= 150 * 200
    assert odom_stamps == sorted(odom_stamps)


def roundoff_differences(got, want, path='summary', rel=1e-9):
    """
    Return where two summary.json trees differ by more than floating-point roundoff.

    Keys, lengths, strings, ints, booleans and None exactly; floats to `rel` relative (1e-15
    absolute near zero): the same code on another CPU (OpenBLAS picks its kernels by CPU) gives
    numbers that differ from the 13th digit on, and issue 13 allows 1e-9 relative.
    """
    if isinstance(want, dict):
        if not isinstance(got, dict) or sorted(got) != sorted(want):
            return [f'{path}: keys differ']
        return [d for k in want for d in roundoff_differences(got[k], want[k], f'{path}.{k}', rel)]
    if isinstance(want, list):
        if not isinstance(got, list) or len(got) != len(want):
            return [f'{path}: lengths differ']
        return [
            d
            for i, (g, w) in enumerate(zip(got, want))
            for d in roundoff_differences(g, w, f'{path}[{i}]', rel)
        ]
    if isinstance(want, float) and not isinstance(got, bool) and isinstance(got, (int, float)):
        return (
            [] if got == pytest.approx(want, rel=rel, abs=1e-15) else [f'{path}: {got} != {want}']
        )
    return [] if type(got) is type(want) and got == want else [f'{path}: {got!r} != {want!r}']


@pytest.mark.slow
def test_paper_summary_equals_the_stored_copy(paper_in_process):
    """
    The paper run's summary.json, but wall_time_s, equals tests/data/paper_summary.json.

    Stored by `scripts/run_graph.sh --scenario paper --in-process --seed 0` at commit 3891ae3,
    before issue 13's package moves (rov_model, rov_bringup, rclpy_cyclonedds, the thin nodes, the
    codecs), to show that they changed no behaviour. Re-stored once since, on purpose: issue 15
    passes the observer's tau_c through the thruster lag (rov_fdd/detector.py), which moved C1 to
    31.59 s, C2 to 71.465 s (w3 0.6944212 -> 0.6947254), C3 to 111.37 s (w2 0.3937612 ->
    0.3940449) and the tracking RMSE from 0.1638421 to 0.1652829 m. Issue 26 added one key,
    `injected_faults` (the scenario's two faults, from the run), every other value unchanged.
    """
    stored = json.loads(STORED_SUMMARY.read_text())
    got = {k: v for k, v in paper_in_process.items() if k not in ('wall_time_s', '_out')}
    assert roundoff_differences(got, stored) == []


def test_roundoff_comparison_catches_a_changed_decision_or_number():
    """The comparison above fails on a changed decision, a 1e-6 change or a missing key."""
    stored = json.loads(STORED_SUMMARY.read_text())
    assert roundoff_differences(json.loads(json.dumps(stored)), stored) == []
    changed = json.loads(json.dumps(stored))
    changed['afd_phases'][0]['decision'] = 'fault'
    assert roundoff_differences(changed, stored) == [
        'summary.afd_phases[0].decision: ' + "'fault' != 'disturbance'"
    ]
    changed = json.loads(json.dumps(stored))
    changed['afd_phases'][1]['w_hat'][2] *= 1.0 + 1e-6
    assert len(roundoff_differences(changed, stored)) == 1
    changed['afd_phases'][1]['w_hat'][2] = stored['afd_phases'][1]['w_hat'][2] * (1.0 + 1e-13)
    assert roundoff_differences(changed, stored) == []
    del changed['afd_phases']
    assert roundoff_differences(changed, stored) == ['summary: keys differ']
