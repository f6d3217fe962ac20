"""
ROS 2 graph visibility of embedded nodes, checked as a Jazzy rmw_cyclonedds_cpp peer sees it.

A raw ``cyclonedds`` participant with type definitions of its own (not rov_msgs_py's) reads the
DDS builtin topics and ``ros_discovery_info`` and plays a foreign ROS 2 node; a second runtime
process checks that two embedded processes list each other's nodes.
"""

from dataclasses import dataclass
import os
import subprocess
import sys
import textwrap
import time

from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsParticipant,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import (
    InstanceState,
    Policy,
    Qos,
    ReadCondition,
    SampleState,
    ViewState,
    WaitSet,
)
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
import pytest
from rov_msgs_py import ros
from rov_msgs_py.msg import (
    Bool,
    Clock,
    DiagnosticArray,
    Float64MultiArray,
    Odometry,
    Path,
    PoseStamped,
    WrenchStamped,
)
from test_graph_type_hash import JAZZY_HASHES

pytestmark = pytest.mark.skipif(ros.BACKEND != 'dds', reason='checks the embedded runtime')
# rcl_interfaces/msg/ParameterEvent, read from ROS 2 Jazzy (a /parameter_events writer's USER_DATA)
PARAMETER_EVENT_HASH = 'RIHS01_043e627780fcad87a22d225bc2a037361dba713fca6a6b9f4b869a5aa0393204'

# Read from rmw_dds_common's rosidl-generated type description (Jazzy, Gid = char[16]).
PARTICIPANT_ENTITIES_INFO_HASH = (
    'RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e'
)
TIMEOUT = 10.0


# --- the test's own definitions of rmw_dds_common's discovery types (Jazzy .msg files) ---------


@dataclass
class PeerGid(IdlStruct, typename='rmw_dds_common::msg::dds_::Gid_'):
    data: t.array[t.uint8, 16]


@dataclass
class PeerNode(IdlStruct, typename='rmw_dds_common::msg::dds_::NodeEntitiesInfo_'):
    node_namespace: t.bounded_str[256]
    node_name: t.bounded_str[256]
    reader_gid_seq: t.sequence[PeerGid]
    writer_gid_seq: t.sequence[PeerGid]


@dataclass
class PeerParticipant(IdlStruct, typename='rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_'):
    gid: PeerGid
    node_entities_info_seq: t.sequence[PeerNode]


@dataclass
class PeerString(IdlStruct, typename='std_msgs::msg::dds_::String_'):
    data: str


class Peer:
    """A raw Cyclone DDS participant that watches the ROS graph as rmw_cyclonedds_cpp does."""

    def __init__(self, domain_id, enclave=True):
        qos = Qos(Policy.Userdata(b'enclave=/;')) if enclave else None
        self.dp = DomainParticipant(domain_id, qos=qos)
        self.gid = self.dp.guid.bytes
        self.endpoints = {}  # gid -> (is_reader, topic, type, participant gid, user data)
        self.participants = {}  # gid -> user data
        self.discovery = {}  # participant gid -> latest PeerParticipant
        self.waitset = WaitSet(self.dp)
        self._readers = []
        for topic, handler in (
            (BuiltinTopicDcpsParticipant, self._on_participant),
            (BuiltinTopicDcpsPublication, self._on_endpoint(False)),
            (BuiltinTopicDcpsSubscription, self._on_endpoint(True)),
        ):
            self._add(BuiltinDataReader(self.dp, topic), handler)
        self.info_topic = Topic(self.dp, 'ros_discovery_info', PeerParticipant)
        self._add(
            DataReader(
                self.dp,
                self.info_topic,
                qos=Qos(
                    Policy.Reliability.Reliable(10**8),
                    Policy.Durability.TransientLocal,
                    Policy.History.KeepAll,
                ),
            ),
            self._on_info,
        )

    def _add(self, reader, handler):
        condition = ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        self.waitset.attach(condition)
        self._readers.append((reader, handler))

    def _on_participant(self, s):
        if s.sample_info.instance_state != InstanceState.Alive:
            self.participants.pop(s.key.bytes, None)
        elif s.sample_info.valid_data:
            self.participants[s.key.bytes] = _user_data(s.qos)

    def _on_endpoint(self, is_reader):
        def handle(s):
            if s.sample_info.instance_state != InstanceState.Alive:
                self.endpoints.pop(s.key.bytes, None)
            elif s.sample_info.valid_data:
                self.endpoints[s.key.bytes] = (
                    is_reader,
                    s.topic_name,
                    s.type_name,
                    s.participant_key.bytes,
                    _user_data(s.qos),
                )

        return handle

    def _on_info(self, s):
        if s.sample_info.valid_data:
            self.discovery[bytes(s.gid.data)] = s

    def poll(self):
        for reader, handler in self._readers:
            for sample in reader.take(N=1000):
                handler(sample)

    def wait_until(self, predicate, timeout=TIMEOUT):
        """Process discovery data until predicate() holds; returns its last value."""
        end = time.monotonic() + timeout
        while True:
            self.poll()
            value = predicate()
            left = end - time.monotonic()
            if value or left <= 0:
                return value
            self.waitset.wait(int(min(left, 0.5) * 1e9))

    def ros_endpoints(self, participant=None):
        return {
            gid: e
            for gid, e in self.endpoints.items()
            if e[1].startswith('rt/') and (participant is None or e[3] == participant)
        }

    def nodes_of(self, participant):
        """
        Return (reader gids, writer gids) per node, without the built-in endpoints.

        (reader gids, writer gids) per node, without the built-in endpoints every node has, as
        rclpy's do (/parameter_events, the parameter services: tests/test_ros_services.py).
        """
        info = self.discovery.get(participant)
        if info is None:
            return {}
        builtin = {
            gid
            for gid, e in self.endpoints.items()
            if e[1] == 'rt/parameter_events' or e[1].startswith(('rq/', 'rr/'))
        }
        return {
            (n.node_namespace, n.node_name): (
                {bytes(g.data) for g in n.reader_gid_seq} - builtin,
                {bytes(g.data) for g in n.writer_gid_seq} - builtin,
            )
            for n in info.node_entities_info_seq
        }

    def close(self):
        self.dp.__del__()


def _user_data(qos):
    return qos[Policy.Userdata].data if Policy.Userdata in qos else b''


def _runtime_participant(peer, topic):
    """Return the participant gid of the (single) non-peer endpoint on DDS topic ``topic``."""
    peer.wait_until(
        lambda: any(e[1] == topic and e[3] != peer.gid for e in peer.endpoints.values())
    )
    return next(e[3] for e in peer.endpoints.values() if e[1] == topic and e[3] != peer.gid)


def _gid_of(peer, participant, topic, is_reader):
    matches = [
        g
        for g, e in peer.endpoints.items()
        if e[3] == participant and e[1] == topic and e[0] == is_reader
    ]
    assert len(matches) == 1, (topic, matches)
    return matches[0]


@pytest.fixture
def make_peer(ros_domain):
    """
    Peer factory.

    Make peers after the runtime's first node: the runtime configures the DDS domain of the
    process (localhost-only discovery) when it creates its participant.
    """
    made = []

    def make():
        made.append(Peer(ros_domain))
        return made[-1]

    yield make
    for p in made:
        p.close()


def test_every_runtime_endpoint_carries_its_jazzy_type_hash(context, make_peer):
    node = ros.create_node('hash_probe', namespace='/rov', context=context)
    peer = make_peer()
    publishers = [
        (Odometry, '/rov/odom'),
        (Float64MultiArray, 'thrusters/cmd'),
        (Clock, '/clock'),
        (WrenchStamped, 'wrench/cmd'),
        (DiagnosticArray, 'fdd/status'),
        (Path, 'path'),
        (PoseStamped, 'reference'),
        (Bool, 'flag'),
    ]
    subscriptions = [
        (Odometry, 'odom_in'),
        (Float64MultiArray, 'fdd/residual'),
        (WrenchStamped, '/wrench_in'),
    ]
    for msg_type, topic in publishers:
        node.create_publisher(msg_type, topic, 10)
    for msg_type, topic in subscriptions:
        node.create_subscription(msg_type, topic, lambda msg: None, 10)
    expected = len(publishers) + len(subscriptions) + 1  # and the node's /parameter_events writer
    assert peer.wait_until(lambda: len(peer.ros_endpoints()) >= expected)
    endpoints = peer.ros_endpoints()
    assert len(endpoints) == expected
    assert {e[1] for e in endpoints.values() if not e[0]} >= {
        'rt/rov/odom',
        'rt/rov/thrusters/cmd',
        'rt/clock',
        'rt/rov/fdd/status',
    }
    for is_reader, topic, type_name, participant, user_data in endpoints.values():
        package, kind, _, name = type_name.split('::')
        rosidl = f'{package}/{kind}/{name[:-1]}'
        jazzy = (
            JAZZY_HASHES.get(rosidl)
            or {'rcl_interfaces/msg/ParameterEvent': PARAMETER_EVENT_HASH}[rosidl]
        )
        assert user_data == f'typehash={jazzy};'.encode(), (topic, user_data)
    (participant,) = {e[3] for e in endpoints.values()}
    assert peer.wait_until(lambda: participant in peer.participants)
    assert peer.participants[participant] == b'enclave=/;'
    discovery_writers = [
        e
        for e in peer.endpoints.values()
        if e[1] == 'ros_discovery_info' and e[3] == participant and not e[0]
    ]
    assert [e[4] for e in discovery_writers] == [
        f'typehash={PARTICIPANT_ENTITIES_INFO_HASH};'.encode()
    ]
    assert discovery_writers[0][2] == 'rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_'
    node.destroy_node()


def test_ros_discovery_info_names_the_node_and_its_endpoint_gids(context, make_peer):
    node = ros.create_node('talker', namespace='/rov', context=context)
    peer = make_peer()
    odom = node.create_publisher(Odometry, 'odom', 10)
    cmd = node.create_publisher(Float64MultiArray, 'thrusters/cmd', 10)
    node.create_subscription(WrenchStamped, 'wrench/cmd', lambda msg: None, 10)
    other = ros.create_node('listener', context=context)
    other.create_subscription(Odometry, '/rov/odom', lambda msg: None, 10)
    participant = _runtime_participant(peer, 'rt/rov/thrusters/cmd')
    peer.wait_until(
        lambda: len(peer.ros_endpoints(participant)) == 6
    )  # and two /parameter_events writers
    odom_gid = _gid_of(peer, participant, 'rt/rov/odom', False)
    cmd_gid = _gid_of(peer, participant, 'rt/rov/thrusters/cmd', False)
    wrench_gid = _gid_of(peer, participant, 'rt/rov/wrench/cmd', True)
    listener_gid = _gid_of(peer, participant, 'rt/rov/odom', True)

    expected = {
        ('/rov', 'talker'): ({wrench_gid}, {odom_gid, cmd_gid}),
        ('/', 'listener'): ({listener_gid}, set()),
    }
    assert peer.wait_until(lambda: peer.nodes_of(participant) == expected), peer.nodes_of(
        participant
    )
    assert bytes(peer.discovery[participant].gid.data) == participant

    node.destroy_publisher(cmd)
    expected[('/rov', 'talker')] = ({wrench_gid}, {odom_gid})
    assert peer.wait_until(lambda: peer.nodes_of(participant) == expected), peer.nodes_of(
        participant
    )
    assert peer.wait_until(lambda: cmd_gid not in peer.endpoints)
    assert odom.topic_name == '/rov/odom'

    node.destroy_node()
    assert peer.wait_until(lambda: set(peer.nodes_of(participant)) == {('/', 'listener')})


def test_runtime_graph_queries_see_a_foreign_ros_node(context, ros_domain):
    node = ros.create_node('observer', namespace='/rov', context=context)
    node.create_publisher(Odometry, 'odom', 10)
    foreign = Peer(ros_domain)
    try:
        chatter = DataWriter(foreign.dp, Topic(foreign.dp, 'rt/lab/chatter', PeerString))
        odom_in = DataReader(foreign.dp, Topic(foreign.dp, 'rt/rov/odom', Odometry))
        info = PeerParticipant(
            gid=PeerGid(data=list(foreign.gid)),
            node_entities_info_seq=[
                PeerNode(
                    node_namespace='/lab',
                    node_name='driver',
                    reader_gid_seq=[PeerGid(data=list(odom_in.guid.bytes))],
                    writer_gid_seq=[PeerGid(data=list(chatter.guid.bytes))],
                )
            ],
        )
        DataWriter(
            foreign.dp,
            foreign.info_topic,
            qos=Qos(
                Policy.Reliability.Reliable(10**8),
                Policy.Durability.TransientLocal,
                Policy.History.KeepLast(1),
            ),
        ).write(info)

        def graph_complete():
            return (
                ('driver', '/lab') in node.get_node_names_and_namespaces()
                and node.count_publishers('/lab/chatter') == 1
                and node.count_subscribers('odom') == 1
            )

        assert _wait(graph_complete), node.get_node_names_and_namespaces()
        assert ('observer', '/rov') in node.get_node_names_and_namespaces()
        assert ('driver', '/lab', '/') in node.get_node_names_and_namespaces_with_enclaves()
        topics = dict(node.get_topic_names_and_types())
        assert topics['/lab/chatter'] == ['std_msgs/msg/String']
        assert topics['/rov/odom'] == ['nav_msgs/msg/Odometry']
        assert node.count_publishers('/rov/odom') == 1
        assert node.count_subscribers('/lab/chatter') == 0
        assert node.get_publisher_names_and_types_by_node('driver', '/lab') == [
            ('/lab/chatter', ['std_msgs/msg/String'])
        ]
        assert node.get_subscriber_names_and_types_by_node('driver', '/lab') == [
            ('/rov/odom', ['nav_msgs/msg/Odometry'])
        ]
        assert node.get_publisher_names_and_types_by_node('observer', '/rov') == [
            ('/parameter_events', ['rcl_interfaces/msg/ParameterEvent']),
            ('/rov/odom', ['nav_msgs/msg/Odometry']),
        ]
        with pytest.raises(ros.exceptions.RCLError, match='not found'):
            node.get_publisher_names_and_types_by_node('nobody', '/lab')
    finally:
        foreign.close()
    assert _wait(lambda: ('driver', '/lab') not in node.get_node_names_and_namespaces())
    assert node.count_publishers('/lab/chatter') == 0


_CHILD = textwrap.dedent("""
    import sys, time
    from rov_msgs_py import ros
    ros.init(args=[])
    node = ros.create_node('peer_node', namespace='/proc_b')
    end = time.monotonic() + float(sys.argv[1])
    while ('main_node', '/proc_a') not in node.get_node_names_and_namespaces():
        if time.monotonic() > end:
            print('TIMEOUT', node.get_node_names_and_namespaces(), flush=True)
            sys.exit(1)
        time.sleep(0.05)
    print('SEEN', flush=True)
    sys.stdin.readline()
    node.destroy_node()
    ros.try_shutdown()
""")


def test_two_runtime_processes_see_each_others_nodes(context):
    node = ros.create_node('main_node', namespace='/proc_a', context=context)
    env = dict(os.environ, ROV_ROS_BACKEND='dds')
    child = subprocess.Popen(
        [sys.executable, '-c', _CHILD, str(TIMEOUT)],
        env=env,
        text=True,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
    )
    try:
        assert _wait(lambda: ('peer_node', '/proc_b') in node.get_node_names_and_namespaces()), (
            node.get_node_names_and_namespaces()
        )
        assert child.stdout.readline().strip() == 'SEEN'
        child.stdin.write('done\n')
        child.stdin.flush()
        assert child.wait(timeout=TIMEOUT) == 0
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert _wait(lambda: ('peer_node', '/proc_b') not in node.get_node_names_and_namespaces())


def _wait(predicate, timeout=TIMEOUT):
    """Wait for a graph condition of the runtime (which has no graph-event API to block on)."""
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            return False
        time.sleep(0.02)
    return True
