"""
The lockstep graph gives the same run on real rclpy and on the embedded runtime.

One short lockstep scenario (a thruster fault detected, isolated and identified, then the new
W_hat in the allocation) run three times through scripts/run_graph.py, each in its own process
with ROV_ROS_BACKEND set: embedded multi-process, rclpy multi-process and rclpy in one process.
Their summary.json must be bit-identical but wall_time_s; the recorder must keep every step of
every per-step topic; the MCAP of each must open in mcap_ros2 with every topic, the schema
rosbag2 would write and the same messages. Skipped where rclpy (ROS 2 Jazzy) is not importable.
"""

import importlib.util
import os
from pathlib import Path
import sys

from graph_runs import summary_but_wall_time
import pytest
import yaml

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        importlib.util.find_spec('rclpy') is None,
        reason='rclpy (ROS 2 Jazzy) is not importable: nothing to compare with',
    ),
]

ROOT = Path(__file__).resolve().parent.parent
RATE_HZ = 200.0
DURATION_S = 34.0
STEPS = int(round(DURATION_S * RATE_HZ))
RUNS = {'dds': ('dds', False), 'rclpy': ('rclpy', False), 'rclpy_in_process': ('rclpy', True)}
PER_STEP_TOPICS = (
    '/rov/thrusters/cmd',
    '/rov/wrench/cmd',
    '/rov/fdd/residual',
    '/rov/reference',
    '/rov/control/allocation',
)
"""One sample for each of the steps 0..STEPS (/rov/fdd/command has one more: the start-up one)."""
TOPIC_TYPES = {
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/rov/odom': 'nav_msgs/msg/Odometry',
    '/rov/thrusters/cmd': 'std_msgs/msg/Float64MultiArray',
    '/rov/wrench/cmd': 'geometry_msgs/msg/WrenchStamped',
    '/rov/fdd/residual': 'std_msgs/msg/Float64MultiArray',
    '/rov/fdd/w_hat': 'std_msgs/msg/Float64MultiArray',
    '/rov/fdd/status': 'diagnostic_msgs/msg/DiagnosticArray',
    '/rov/sim/truth': 'std_msgs/msg/Float64MultiArray',
    '/rov/reference': 'geometry_msgs/msg/PoseStamped',
    '/rov/reference/path': 'nav_msgs/msg/Path',
    '/rov/fdd/command': 'std_msgs/msg/Float64MultiArray',
    '/rov/fdd/isolation': 'std_msgs/msg/Float64MultiArray',
    '/rov/control/allocation': 'std_msgs/msg/Float64MultiArray',
    '/rov/control/afd_record': 'std_msgs/msg/Float64MultiArray',
    '/rov/fdd/afd_record': 'std_msgs/msg/Float64MultiArray',
}


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """{run name: (output folder, {topic: samples recorded})} of the three runs."""
    from graph_runs import run_graph_recorded
    from rov_msgs_py.pytest_fixtures import next_domain_id

    base = tmp_path_factory.mktemp('equivalence')
    scenario = yaml.safe_load(
        (ROOT / 'src/rov_scenario/rov_scenario/scenarios/fault_only.yaml').read_text()
    )
    scenario.update(
        name='equivalence',
        duration_s=DURATION_S,
        faults=[{'thruster': 3, 't': 12.0, 'kind': 'abrupt', 'w': 0.7}],
    )
    path = base / 'equivalence.yaml'
    path.write_text(yaml.safe_dump(scenario))
    out = {}
    for name, (backend, in_process) in RUNS.items():
        folder = base / name
        env = dict(os.environ, ROV_ROS_BACKEND=backend, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        cmd = [
            sys.executable,
            str(ROOT / 'scripts/run_graph.py'),
            '--scenario',
            str(path),
            '--out',
            str(folder),
            '--no-figures',
            '--domain',
            str(next_domain_id()),
        ] + (['--in-process'] if in_process else [])
        out[name] = (folder, run_graph_recorded(cmd, env, f'backend {backend}'))
    return out


def test_summary_is_bit_identical_on_both_backends_and_both_run_modes(runs):
    reference = summary_but_wall_time(runs['dds'][0])
    (phase,) = reference['afd_phases']  # the run exercises the W_hat hand-over
    assert (
        phase['decision'] == 'fault'
        and phase['isolated_thruster'] == 3
        and phase['w_hat'][2] < 0.8
    )
    assert reference['sim_time_s'] == DURATION_S
    for name in ('rclpy', 'rclpy_in_process'):
        # json floats: equal means bit-identical
        assert summary_but_wall_time(runs[name][0]) == reference, name


def test_recorder_keeps_every_step_on_both_backends(runs):
    for name, (_, counts) in runs.items():
        assert set(counts) == set(TOPIC_TYPES), name
        for topic in PER_STEP_TOPICS:
            assert counts[topic] == STEPS + 1, (name, topic)
        assert counts['/rov/fdd/command'] == STEPS + 2, name
        # step 0 is re-published until the controller answers (start-up timing): at least every
        # step
        assert counts['/rov/odom'] >= STEPS + 1 and counts['/rov/sim/truth'] >= STEPS + 1, name
        assert counts['/rov/fdd/isolation'] == 1, name


def mcap_contents(path: Path):
    """({topic: (schema name, schema text)}, {topic: [(log time, CDR bytes, decoded message)]})."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(path, 'rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        schemas, messages = {}, {}
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            schemas[channel.topic] = (schema.name, schema.data.decode())
            messages.setdefault(channel.topic, []).append(
                (message.log_time, message.data, decoded)
            )
    return schemas, messages


def test_mcap_opens_in_mcap_ros2_with_every_topic_and_the_same_messages(runs):
    contents = {
        name: mcap_contents(folder / 'recording.mcap') for name, (folder, _) in runs.items()
    }
    for name, (schemas, messages) in contents.items():
        assert {t: s[0] for t, s in schemas.items()} == TOPIC_TYPES, name
        assert {t: len(m) for t, m in messages.items()} == runs[name][1], name
        for text in (s[1] for s in schemas.values()):
            blocks = text.split('\n' + '=' * 80 + '\n')
            assert all(b.startswith('MSG: ') for b in blocks[1:]), name  # rosbag2's ros2msg layout
    # rclpy stores the installed .msg files, as `ros2 bag record` does
    odom_schema = contents['rclpy'][0]['/rov/odom'][1]
    from ament_index_python.packages import get_package_share_directory

    assert odom_schema.startswith(
        (Path(get_package_share_directory('nav_msgs')) / 'msg' / 'Odometry.msg').read_text()
    )
    assert 'MSG: geometry_msgs/Quaternion\n' in odom_schema
    # the same bytes on the wire for every step (deterministic, same CDR), decoded alike by both
    # schemas
    for topic in PER_STEP_TOPICS + ('/rov/fdd/command',):
        sent = {name: [m[1] for m in c[1][topic]] for name, c in contents.items()}
        assert sent['dds'] == sent['rclpy'] == sent['rclpy_in_process'], topic
    a, b = contents['dds'][1]['/rov/odom'][-1][2], contents['rclpy'][1]['/rov/odom'][-1][2]
    assert (
        a.pose.pose.orientation.w == b.pose.pose.orientation.w
        and a.twist.twist.linear.x == b.twist.twist.linear.x
    )
    assert a.header.stamp.sec == 34 and a.child_frame_id == b.child_frame_id == 'base_link'
