"""
Every process layout of run_graph gives the same run (issue 16).

One short lockstep scenario (a thruster fault detected, isolated and identified) through
scripts/run_graph.py in each layout of rov_bringup.graph.LAYOUTS (per-node, composed, single),
on the backend of the environment. Their summary.json must be bit-identical but wall_time_s; the
MCAPs must hold the same topics and, per topic, the same CDR bytes in the same order (odometry,
truth and clock once the first command came: before it the simulator repeats step 0, as often as
start-up timing makes it; the status per publisher, without the wall-clock watchdogs' statuses,
the controller's FDD link and the supervisor's stale residual, which a busy host can add at the
end of a run; the supervisor's AFD records without their W_hat columns, see without_w_hat)
and the MCAP every sample the recorder counted. How samples of different
topics interleave in the file follows arrival, which the layout changes.
"""

from pathlib import Path

from graph_runs import run_graph_lockstep, summary_but_wall_time
import pytest
from rov_bringup.container import parse_command_line
from rov_bringup.graph import default_layout, layout_groups, LAYOUTS, NODES, RUNNER, SIMULATOR
from rov_fdd.supervisor_node import STALE_RESIDUAL
from rov_msgs_py import topics
import yaml

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent
DURATION_S = 30.0
WALL_CLOCK_STATUS = b'rov_control: fdd link'
"""The controller's FDD-link diagnostics on /rov/fdd/status: a wall-clock watchdog (no FDD command
for 2 s of wall time), so how often it reports depends on the machine's load, not the layout."""
SUPERVISOR_STATUS = b'rov_fdd: supervisor'
"""The supervisor's samples on /rov/fdd/status; the controller publishes the others: how the two
interleave depends on the process layout, each one's sequence does not. A status sample's stamp
is that of the last FDD command the supervisor sent with it, and how many commands it sends at
once after waiting for the isolator follows arrival (rov_fdd.supervisor_step's `flush`), so the
stamps are left out of the comparison."""
WALL_CLOCK_TOPICS = ('/diagnostics',)
"""Published on the steady clock (diagnostic_updater.period, 1 s of wall time), so how many a run
has depends on the machine's load and the layout's speed, not on what the graph computed."""
REPEATED_AT_START = ('/rov/odom', '/rov/sim/truth', '/clock')
"""Topics the simulator repeats for step 0 until the controller answers (lockstep protocol 1)."""


def test_every_layout_holds_every_node_once():
    for name, groups in LAYOUTS.items():
        members = [e for g in groups for e in g]
        assert sorted(members) == sorted([n.executable for n in NODES] + [RUNNER]), name
    assert all(SIMULATOR not in g for g in layout_groups('composed', no_sim=True))


def test_the_default_layout_is_the_fastest_measured_on_each_backend():
    assert default_layout('dds') == 'composed'
    assert default_layout('rclpy') == 'per-node'
    with pytest.raises(ValueError, match='unknown backend'):
        default_layout('fastrtps')


def test_container_command_line_keeps_each_nodes_arguments():
    spec = parse_command_line(
        ['--node', 'detector_node', '--ros-args', '-p', 'a:=1', '--node', 'isolator_node']
    )
    assert spec == [('detector_node', ['--ros-args', '-p', 'a:=1']), ('isolator_node', [])]
    for bad in ([], ['detector_node'], ['--node', 'nope'], ['--node', 'x_node', '--node']):
        with pytest.raises(ValueError):
            parse_command_line(bad)
    with pytest.raises(ValueError):
        parse_command_line(['--node', 'detector_node', '--node', 'detector_node'])


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """{layout: (output folder, {topic: samples recorded})}."""
    base = tmp_path_factory.mktemp('layouts')
    scenario = yaml.safe_load(
        (ROOT / 'src/rov_scenario/rov_scenario/scenarios/fault_only.yaml').read_text()
    )
    scenario.update(
        name='layouts',
        duration_s=DURATION_S,
        faults=[{'thruster': 3, 't': 8.0, 'kind': 'abrupt', 'w': 0.7}],
    )
    path = base / 'layouts.yaml'
    path.write_text(yaml.safe_dump(scenario))
    out = {}
    for layout in LAYOUTS:
        folder = base / layout
        recorded = run_graph_lockstep(path, folder, '--layout', layout, expect=f'layout {layout}')
        out[layout] = (folder, recorded)
    return out


def test_summary_is_bit_identical_in_every_layout(runs):
    reference = summary_but_wall_time(runs['single'][0])
    (phase,) = reference['afd_phases']  # the run reaches a decision
    assert phase['decision'] == 'fault' and phase['isolated_thruster'] == 3
    for layout in LAYOUTS:
        # json floats: equal is bit-identical
        assert summary_but_wall_time(runs[layout][0]) == reference, layout


def mcap_messages(path: Path) -> dict:
    """{topic: [CDR bytes]} in file order."""
    from mcap.reader import make_reader

    out = {}
    with open(path, 'rb') as fh:
        for _, channel, message in make_reader(fh).iter_messages(log_time_order=False):
            if WALL_CLOCK_STATUS in message.data or STALE_RESIDUAL.encode() in message.data:
                continue
            topic = channel.topic
            if topic in WALL_CLOCK_TOPICS:
                continue
            data = message.data
            if topic == '/rov/fdd/status':  # two publishers: compared one by one, without stamps
                topic += ' supervisor' if SUPERVISOR_STATUS in data else ' controller'
                data = data[:4] + data[12:]  # CDR header, then header.stamp sec, nanosec
            elif topic == topics.RESIDUAL_RECORD:
                data = without_w_hat(data)
            out.setdefault(topic, []).append(data)
    return out


def without_w_hat(data: bytes) -> list:
    """
    Return the rows of a supervisor AFD record without their W_hat columns.

    Each row carries the supervisor's W_hat at the time it sends the row; after an identification
    that is the new W_hat from the row the isolator's result arrived at, which follows arrival
    (supervisor_node), while the W_hat in force in every FDD command is the same in every layout.
    """
    from rov_msgs_py.msg import Float64MultiArray
    from rov_msgs_py.serialization import deserialize_message

    width = len(topics.RESIDUAL_RECORD_LAYOUT)
    w = topics.RESIDUAL_RECORD_LAYOUT.index('w1')
    values = list(deserialize_message(data, Float64MultiArray).data)
    return [values[i:i + w] for i in range(0, len(values), width)]


def without_start_repeats(samples: list) -> list:
    """Return the samples from the last copy of the first one on (step 0 repeated at start)."""
    i = 0
    while i + 1 < len(samples) and samples[i + 1] == samples[0]:
        i += 1
    return samples[i:]


def test_mcap_holds_the_same_messages_in_every_layout(runs):
    contents = {
        layout: mcap_messages(folder / 'recording.mcap') for layout, (folder, _) in runs.items()
    }
    reference = contents['single']
    for layout, messages in contents.items():
        assert set(messages) == set(reference), layout
        counts = {
            t: n
            for t, n in runs[layout][1].items()
            if t != '/rov/fdd/status' and t not in WALL_CLOCK_TOPICS
        }
        assert {t: len(messages[t]) for t in counts} == counts, layout
        for topic, samples in reference.items():
            if topic in REPEATED_AT_START:
                assert without_start_repeats(messages[topic]) == without_start_repeats(samples)
            else:
                assert messages[topic] == samples, (layout, topic)
