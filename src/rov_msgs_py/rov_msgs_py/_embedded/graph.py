"""ROS 2 graph participation of the embedded runtime, as rmw_cyclonedds_cpp (Jazzy) does it.

What a Jazzy rmw_cyclonedds_cpp participant does, and what this module gives the runtime:

- The participant's USER_DATA is ``enclave=/;`` (:func:`participant_qos`). Jazzy only adds remote
  participants carrying an ``enclave`` key to its graph cache.
- Every publisher/subscription endpoint carries ``typehash=RIHS01_<hex>;`` in USER_DATA
  (:func:`endpoint_qos`), the REP 2011 hash of its message type (:mod:`rov_msgs_py.type_hash`).
- A gid is the 16-byte DDS GUID of the entity (``dds_get_guid``, copied into ``rmw_gid_t``), here
  ``entity.guid.bytes`` (:func:`entity_gid`).
- Each participant publishes its nodes on the DDS topic ``ros_discovery_info`` (no ``rt/`` prefix),
  type ``rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_`` (Jazzy: ``Gid`` is ``char[16] data``,
  i.e. uint8[16] in IDL), reliable, transient-local, keep-last 1, and republishes the whole sample
  whenever a node, publisher or subscription is created or destroyed. Its reader is reliable,
  transient-local, keep-all and ignores the local participant (:class:`RosGraph`).
- Graph queries (node names, topic names and types, publisher/subscriber counts) are answered from
  ``ros_discovery_info`` and the DDS builtin DCPSParticipant/DCPSPublication/DCPSSubscription topics,
  like rmw_dds_common's GraphCache, so real ROS 2 nodes are seen as well.

Nothing here polls: :meth:`RosGraph.refresh` takes whatever the builtin and discovery readers hold
when a query is made.
"""
import threading
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Set, Tuple

from cyclonedds.builtin import (BuiltinDataReader, BuiltinTopicDcpsParticipant,
                                BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription)
from cyclonedds.core import InstanceState, Policy, Qos
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from .. import type_hash

__all__ = ['DISCOVERY_TOPIC', 'Gid', 'NodeEntitiesInfo', 'ParticipantEntitiesInfo', 'RosGraph',
           'endpoint_qos', 'entity_gid', 'expand_topic_name', 'participant_qos',
           'demangle_topic', 'demangle_type']

DISCOVERY_TOPIC = 'ros_discovery_info'
DEFAULT_ENCLAVE = '/'
GID_SIZE = 16
ROS_TOPIC_PREFIX = 'rt'
# rmw_cyclonedds_cpp's max blocking time for reliable writers is the DDS default of 100 ms.
_RELIABLE_MAX_BLOCKING = duration(milliseconds=100)


@dataclass
class Gid(IdlStruct, typename='rmw_dds_common::msg::dds_::Gid_'):
    """rmw_dds_common/msg/Gid (Jazzy): ``char[16] data`` (.msg char is uint8)."""
    data: t.array[t.uint8, GID_SIZE]


@dataclass
class NodeEntitiesInfo(IdlStruct, typename='rmw_dds_common::msg::dds_::NodeEntitiesInfo_'):
    """rmw_dds_common/msg/NodeEntitiesInfo (Jazzy field order)."""
    node_namespace: t.bounded_str[256]
    node_name: t.bounded_str[256]
    reader_gid_seq: t.sequence[Gid]
    writer_gid_seq: t.sequence[Gid]


@dataclass
class ParticipantEntitiesInfo(IdlStruct,
                              typename='rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_'):
    """rmw_dds_common/msg/ParticipantEntitiesInfo: the participant gid and its nodes."""
    gid: Gid
    node_entities_info_seq: t.sequence[NodeEntitiesInfo]


def participant_qos(enclave: str = DEFAULT_ENCLAVE) -> Qos:
    """Participant QoS with rmw_cyclonedds_cpp's USER_DATA ``enclave=<enclave>;``."""
    return Qos(Policy.Userdata(f'enclave={enclave};'.encode('utf-8')))


def endpoint_qos(qos: Qos, msg_type: type) -> Qos:
    """``qos`` plus USER_DATA ``typehash=RIHS01_<hex>;`` for endpoints of ``msg_type``.

    ``msg_type`` is a Cyclone DDS IdlStruct named ``pkg::msg::dds_::T_`` (the embedded message
    classes are); its hash is computed from its field annotations and cached.
    """
    entry = type_hash.user_data_entry(type_hash.idl_type_hash(msg_type))
    return Qos(*[p for p in qos if not isinstance(p, Policy.Userdata)], Policy.Userdata(entry))


def entity_gid(entity) -> bytes:
    """rmw gid of a Cyclone DDS entity: its 16-byte GUID, as rmw_cyclonedds_cpp's get_entity_gid."""
    return entity.guid.bytes


def demangle_topic(dds_topic: str) -> Optional[str]:
    """ROS topic of a DDS topic name (``rt/a/b`` -> ``/a/b``); None if not a ROS topic."""
    prefix = ROS_TOPIC_PREFIX + '/'
    if dds_topic.startswith(prefix):
        return dds_topic[len(ROS_TOPIC_PREFIX):]
    return None


def demangle_type(dds_type: str) -> str:
    """ROS type of a DDS type name (``pkg::msg::dds_::T_`` -> ``pkg/msg/T``), else unchanged."""
    try:
        return type_hash.rosidl_name_from_dds_typename(dds_type)
    except ValueError:
        return dds_type


def expand_topic_name(topic: str, node_name: str, namespace: str) -> str:
    """rcl's topic name expansion (no remapping): ``~`` and ``{node}``/``{ns}`` substitutions and
    relative names; raises ValueError for an empty or malformed result."""
    ns = namespace if namespace.startswith('/') else '/' + namespace
    ns = ns.rstrip('/') or '/'
    node_fq = (ns.rstrip('/') + '/' + node_name)
    name = topic.replace('{node}', node_name).replace('{ns}', ns).replace('{namespace}', ns)
    if name.startswith('~'):
        name = node_fq + name[1:]
    elif not name.startswith('/'):
        name = ns.rstrip('/') + '/' + name
    if not name or name == '/' or name.endswith('/') or '//' in name or '~' in name:
        raise ValueError(f'invalid topic name {topic!r} (expanded to {name!r})')
    return name


@dataclass
class _Endpoint:
    topic: str
    type_name: str
    participant: bytes
    is_reader: bool
    type_hash: str


@dataclass
class _LocalNode:
    name: str
    namespace: str
    readers: List[bytes] = field(default_factory=list)
    writers: List[bytes] = field(default_factory=list)


class RosGraph:
    """The ROS 2 graph as seen from one Cyclone DDS participant (one runtime context).

    Owns the ``ros_discovery_info`` writer/reader and builtin-topic readers on ``participant``,
    publishes the local nodes and their endpoint gids, and answers graph queries. Thread-safe.
    The participant should have been created with :func:`participant_qos`.
    """

    def __init__(self, participant, enclave: str = DEFAULT_ENCLAVE):
        self._participant = participant
        self._gid = entity_gid(participant)
        self._enclave = enclave
        self._lock = threading.RLock()
        self._local: Dict[Tuple[str, str], _LocalNode] = {}
        self._participants: Dict[bytes, str] = {}
        self._remote_nodes: Dict[bytes, List[NodeEntitiesInfo]] = {}
        self._endpoints: Dict[bytes, _Endpoint] = {}
        self._closed = False
        topic = Topic(participant, DISCOVERY_TOPIC, ParticipantEntitiesInfo)
        common = [Policy.Reliability.Reliable(_RELIABLE_MAX_BLOCKING),
                  Policy.Durability.TransientLocal]
        self._writer = DataWriter(participant, topic, qos=endpoint_qos(Qos(
            *common, Policy.History.KeepLast(1), Policy.WriterDataLifecycle(autodispose=False)),
            ParticipantEntitiesInfo))
        self._reader = DataReader(participant, topic, qos=endpoint_qos(Qos(
            *common, Policy.History.KeepAll, Policy.IgnoreLocal.Participant),
            ParticipantEntitiesInfo))
        self._rd_participant = BuiltinDataReader(participant, BuiltinTopicDcpsParticipant)
        self._rd_publication = BuiltinDataReader(participant, BuiltinTopicDcpsPublication)
        self._rd_subscription = BuiltinDataReader(participant, BuiltinTopicDcpsSubscription)
        self._publish()

    @property
    def gid(self) -> bytes:
        """The participant gid (16 bytes)."""
        return self._gid

    # --- local graph changes (each republishes ros_discovery_info) ------------------------

    def add_node(self, name: str, namespace: str) -> None:
        with self._lock:
            self._local.setdefault((namespace, name), _LocalNode(name, namespace))
            self._publish()

    def remove_node(self, name: str, namespace: str) -> None:
        with self._lock:
            if self._local.pop((namespace, name), None) is not None:
                self._publish()

    def associate_writer(self, name: str, namespace: str, gid: bytes) -> None:
        self._associate(name, namespace, gid, writer=True, add=True)

    def dissociate_writer(self, name: str, namespace: str, gid: bytes) -> None:
        self._associate(name, namespace, gid, writer=True, add=False)

    def associate_reader(self, name: str, namespace: str, gid: bytes) -> None:
        self._associate(name, namespace, gid, writer=False, add=True)

    def dissociate_reader(self, name: str, namespace: str, gid: bytes) -> None:
        self._associate(name, namespace, gid, writer=False, add=False)

    def _associate(self, name, namespace, gid, writer, add):
        if len(gid) != GID_SIZE:
            raise ValueError(f'a gid has {GID_SIZE} bytes, got {len(gid)}')
        with self._lock:
            node = self._local.get((namespace, name))
            if node is None:
                raise KeyError(f'node {namespace!r}/{name!r} is not registered with the graph')
            gids = node.writers if writer else node.readers
            if add and gid not in gids:
                gids.append(gid)
            elif not add and gid in gids:
                gids.remove(gid)
            else:
                return
            self._publish()

    def participant_entities_info(self) -> ParticipantEntitiesInfo:
        """The sample this participant publishes on ``ros_discovery_info``."""
        with self._lock:
            return ParticipantEntitiesInfo(
                gid=Gid(data=list(self._gid)),
                node_entities_info_seq=[
                    NodeEntitiesInfo(node_namespace=n.namespace, node_name=n.name,
                                     reader_gid_seq=[Gid(data=list(g)) for g in n.readers],
                                     writer_gid_seq=[Gid(data=list(g)) for g in n.writers])
                    for n in self._local.values()])

    def _publish(self):
        if not self._closed:
            self._writer.write(self.participant_entities_info())

    # --- remote graph -----------------------------------------------------------------

    def refresh(self) -> None:
        """Take all pending discovery data (builtin topics and ``ros_discovery_info``)."""
        with self._lock:
            if self._closed:
                return
            for sample in _take_all(self._rd_participant):
                gid = sample.key.bytes
                if gid == self._gid:
                    continue
                if sample.sample_info.instance_state != InstanceState.Alive:
                    self._participants.pop(gid, None)
                    self._remote_nodes.pop(gid, None)
                    for key in [k for k, e in self._endpoints.items() if e.participant == gid]:
                        del self._endpoints[key]
                elif sample.sample_info.valid_data:
                    user_data = _user_data(sample.qos)
                    if 'enclave' in user_data:
                        self._participants[gid] = user_data['enclave']
            for reader, is_reader in ((self._rd_publication, False), (self._rd_subscription, True)):
                for sample in _take_all(reader):
                    gid = sample.key.bytes
                    if sample.sample_info.instance_state != InstanceState.Alive:
                        self._endpoints.pop(gid, None)
                    elif sample.sample_info.valid_data and not sample.topic_name.startswith('DCPS'):
                        self._endpoints[gid] = _Endpoint(
                            sample.topic_name, sample.type_name, sample.participant_key.bytes,
                            is_reader, _user_data(sample.qos).get('typehash', ''))
            for sample in _take_all(self._reader):
                if sample.sample_info.valid_data:
                    gid = bytes(sample.gid.data)
                    if gid != self._gid:
                        self._remote_nodes[gid] = list(sample.node_entities_info_seq)

    def node_names_and_namespaces(self) -> List[Tuple[str, str]]:
        """(name, namespace) of every node in the graph, this participant's first."""
        with self._lock:
            self.refresh()
            result = [(n.name, n.namespace) for n in self._local.values()]
            for gid in sorted(self._remote_nodes):
                result.extend((n.node_name, n.node_namespace) for n in self._remote_nodes[gid])
            return result

    def topic_names_and_types(self) -> List[Tuple[str, List[str]]]:
        """(ROS topic, sorted ROS type names) of every ROS topic with an endpoint, sorted by name."""
        with self._lock:
            self.refresh()
            topics: Dict[str, Set[str]] = {}
            for endpoint in self._endpoints.values():
                name = demangle_topic(endpoint.topic)
                if name is not None:
                    topics.setdefault(name, set()).add(demangle_type(endpoint.type_name))
            return [(name, sorted(types)) for name, types in sorted(topics.items())]

    def count_publishers(self, fq_topic: str) -> int:
        """Number of DDS writers (any participant, this one included) on ROS topic ``fq_topic``."""
        return self._count(fq_topic, is_reader=False)

    def count_subscribers(self, fq_topic: str) -> int:
        """Number of DDS readers (any participant, this one included) on ROS topic ``fq_topic``."""
        return self._count(fq_topic, is_reader=True)

    def _count(self, fq_topic, is_reader):
        dds_topic = ROS_TOPIC_PREFIX + fq_topic
        with self._lock:
            self.refresh()
            return sum(1 for e in self._endpoints.values()
                       if e.is_reader == is_reader and e.topic == dds_topic)

    def endpoint_type_hash(self, gid: bytes) -> str:
        """The ``typehash`` USER_DATA value of a discovered endpoint ('' if none)."""
        with self._lock:
            self.refresh()
            endpoint = self._endpoints.get(gid)
            return endpoint.type_hash if endpoint else ''

    def close(self) -> None:
        """Delete the discovery entities (the participant's deletion would do it as well)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            for entity in (self._writer, self._reader, self._rd_participant,
                           self._rd_publication, self._rd_subscription):
                entity._delete()


def _take_all(reader):
    while True:
        samples = reader.take(N=256)
        if not samples:
            return
        yield from samples


def _user_data(qos) -> Dict[str, str]:
    for policy in qos:
        if isinstance(policy, Policy.Userdata):
            return type_hash.parse_user_data(policy.data)
    return {}
