"""
ROS 2 graph participation of the embedded runtime, as rmw_cyclonedds_cpp (Jazzy) does it.

What a Jazzy rmw_cyclonedds_cpp participant does, and what this module gives the runtime:

- The participant's USER_DATA is ``enclave=/;`` (:func:`participant_qos`). Jazzy only adds remote
  participants carrying an ``enclave`` key to its graph cache.
- Every publisher/subscription endpoint carries ``typehash=RIHS01_<hex>;`` in USER_DATA
  (:func:`endpoint_qos`), the REP 2011 hash of its message type
  (:mod:`rclpy_cyclonedds.type_hash`).
- A gid is the 16-byte DDS GUID of the entity (``dds_get_guid``, copied into ``rmw_gid_t``), here
  ``entity.guid.bytes`` (:func:`entity_gid`).
- Each participant publishes its nodes on the DDS topic ``ros_discovery_info`` (no ``rt/`` prefix),
  type ``rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_`` (Jazzy: ``Gid`` is ``char[16]
  data``, i.e. uint8[16] in IDL), reliable, transient-local, keep-last 1, and republishes the whole
  sample whenever a node, publisher or subscription is created or destroyed. Its reader is
  reliable, transient-local, keep-all and ignores the local participant (:class:`RosGraph`).
- Graph queries (node names, topic names and types, publisher/subscriber counts) are answered from
  ``ros_discovery_info`` and the DDS builtin DCPSParticipant/DCPSPublication/DCPSSubscription
  topics, like rmw_dds_common's GraphCache, so real ROS 2 nodes are seen as well.

Nothing here polls: :meth:`RosGraph.refresh` takes whatever the builtin and discovery readers hold
when a query is made.
"""

from dataclasses import dataclass, field
import threading
from typing import Dict, List, Optional, Set, Tuple

from cyclonedds.builtin import (
    BuiltinDataReader,
    BuiltinTopicDcpsParticipant,
    BuiltinTopicDcpsPublication,
    BuiltinTopicDcpsSubscription,
)
from cyclonedds.core import InstanceState, Policy, Qos
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from . import type_hash
from .exceptions import RCLError

__all__ = [
    'DISCOVERY_TOPIC',
    'Gid',
    'GraphQueries',
    'NodeEntitiesInfo',
    'NodeNameNonExistentError',
    'ParticipantEntitiesInfo',
    'RosGraph',
    'demangle_service',
    'demangle_service_type',
    'demangle_topic',
    'demangle_type',
    'endpoint_qos',
    'entity_gid',
    'install',
    'participant_qos',
    'type_hash_qos_hook',
]

DISCOVERY_TOPIC = 'ros_discovery_info'
DEFAULT_ENCLAVE = '/'
GID_SIZE = 16
ROS_TOPIC_PREFIX = 'rt'
SERVICE_REQUEST_PREFIX = 'rq'
SERVICE_REPLY_PREFIX = 'rr'
# Max blocking time of the reliable discovery writer: writer-local (not part of QoS matching);
# Cyclone DDS's default, chosen, not from rmw.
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
class ParticipantEntitiesInfo(
    IdlStruct, typename='rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_'
):
    """rmw_dds_common/msg/ParticipantEntitiesInfo: the participant gid and its nodes."""

    gid: Gid
    node_entities_info_seq: t.sequence[NodeEntitiesInfo]


def participant_qos(enclave: str = DEFAULT_ENCLAVE) -> Qos:
    """Participant QoS with rmw_cyclonedds_cpp's USER_DATA ``enclave=<enclave>;``."""
    return Qos(Policy.Userdata(f'enclave={enclave};'.encode('utf-8')))


def endpoint_qos(qos: Qos, msg_type: type) -> Qos:
    """
    Return ``qos`` plus the USER_DATA ``typehash=RIHS01_<hex>;`` of ``msg_type``.

    ``qos`` plus USER_DATA ``typehash=RIHS01_<hex>;`` for endpoints of ``msg_type``, after the
    USER_DATA ``qos`` already has (a service endpoint's ``serviceid=...;``, as rmw_cyclonedds_cpp
    writes ``serviceid=<id>;typehash=RIHS01_<hex>;``).

    ``msg_type`` is a Cyclone DDS IdlStruct named ``pkg::msg::dds_::T_`` (the embedded message
    classes are; a service's request/response ``pkg::srv::dds_::T_Request_``, whose hash is the
    request/response message's, as in Jazzy); its hash is computed from its field annotations and
    cached.
    """
    entry = type_hash.user_data_entry(type_hash.idl_type_hash(msg_type))
    prefix = b''.join(p.data for p in qos if isinstance(p, Policy.Userdata))
    return Qos(
        *[p for p in qos if not isinstance(p, Policy.Userdata)], Policy.Userdata(prefix + entry)
    )


def type_hash_qos_hook(kind: str, ros_topic: str, msg_type: type, dds_qos: Qos) -> Qos:
    """
    dds.QOS_HOOKS entry.

    Every runtime reader/writer gets its ``typehash=`` USER_DATA (a service endpoint's type is
    msgdef.service_wire_type: the hash is its message's).
    """
    return endpoint_qos(dds_qos, getattr(msg_type, '_ROS_MESSAGE', msg_type))


class NodeNameNonExistentError(RCLError):
    """rclpy's error for a by-node graph query naming a node that is not in the graph."""


def entity_gid(entity) -> bytes:
    """Rmw gid of a Cyclone DDS entity: its 16-byte GUID (rmw_cyclonedds_cpp's get_entity_gid)."""
    return entity.guid.bytes


def demangle_topic(dds_topic: str) -> Optional[str]:
    """ROS topic of a DDS topic name (``rt/a/b`` -> ``/a/b``); None if not a ROS topic."""
    prefix = ROS_TOPIC_PREFIX + '/'
    if dds_topic.startswith(prefix):
        return dds_topic[len(ROS_TOPIC_PREFIX):]
    return None


def demangle_service(dds_topic: str, prefix: Optional[str] = None) -> Optional[str]:
    """
    ROS service of a service DDS topic (``rq/a/bRequest``, ``rr/a/bReply`` -> ``/a/b``).

    None if not one (or not of ``prefix`` 'rq' / 'rr'), as rmw_dds_common's
    _demangle_service_from_topic.
    """
    for pre, suffix in ((SERVICE_REQUEST_PREFIX, 'Request'), (SERVICE_REPLY_PREFIX, 'Reply')):
        if (
            prefix in (None, pre)
            and dds_topic.startswith(pre + '/')
            and dds_topic.endswith(suffix)
        ):
            return dds_topic[len(pre):-len(suffix)]
    return None


def demangle_service_type(dds_type: str) -> Optional[str]:
    """``pkg::srv::dds_::T_Request_`` / ``T_Response_`` -> ``pkg/srv/T``; else None."""
    for suffix in ('_Request_', '_Response_'):
        if '::srv::dds_::' in dds_type and dds_type.endswith(suffix):
            return dds_type[: -len(suffix)].replace('::dds_::', '::').replace('::', '/')
    return None


def demangle_type(dds_type: str) -> str:
    """ROS type of a DDS type name (``pkg::msg::dds_::T_`` -> ``pkg/msg/T``), else unchanged."""
    try:
        return type_hash.rosidl_name_from_dds_typename(dds_type)
    except ValueError:
        return dds_type


@dataclass
class _Endpoint:
    topic: str
    type_name: str
    participant: bytes
    is_reader: bool
    typehash: str


@dataclass
class _LocalNode:
    name: str
    namespace: str
    readers: List[bytes] = field(default_factory=list)
    writers: List[bytes] = field(default_factory=list)


class RosGraph:
    """
    The ROS 2 graph as seen from one Cyclone DDS participant (one runtime context).

    Owns the ``ros_discovery_info`` writer/reader and builtin-topic readers on ``participant``,
    publishes the local nodes and their endpoint gids, and answers graph queries. Thread-safe.
    The participant should have been created with :func:`participant_qos`.
    """

    def __init__(self, participant, enclave: str = DEFAULT_ENCLAVE):
        self._participant = participant
        self._gid = entity_gid(participant)
        self._enclave = enclave
        self._lock = threading.RLock()
        self._local: List[_LocalNode] = []  # in creation order; duplicates allowed, as in rmw
        self._alive: Set[bytes] = set()  # remote participants DCPSParticipant reports alive
        self._participants: Dict[bytes, str] = {}  # their enclaves (ROS 2 participants only)
        self._remote_nodes: Dict[bytes, List[NodeEntitiesInfo]] = {}
        self._endpoints: Dict[bytes, _Endpoint] = {}
        self._closed = False
        topic = Topic(participant, DISCOVERY_TOPIC, ParticipantEntitiesInfo)
        common = [
            Policy.Reliability.Reliable(_RELIABLE_MAX_BLOCKING),
            Policy.Durability.TransientLocal,
        ]
        self._writer = DataWriter(
            participant,
            topic,
            qos=endpoint_qos(
                Qos(
                    *common,
                    Policy.History.KeepLast(1),
                    Policy.WriterDataLifecycle(autodispose=False),
                    Policy.DataRepresentation(use_cdrv0_representation=True),
                ),
                ParticipantEntitiesInfo,
            ),
        )
        self._reader = DataReader(
            participant,
            topic,
            qos=endpoint_qos(
                Qos(*common, Policy.History.KeepAll, Policy.IgnoreLocal.Participant),
                ParticipantEntitiesInfo,
            ),
        )
        self._rd_participant = BuiltinDataReader(participant, BuiltinTopicDcpsParticipant)
        self._rd_publication = BuiltinDataReader(participant, BuiltinTopicDcpsPublication)
        self._rd_subscription = BuiltinDataReader(participant, BuiltinTopicDcpsSubscription)
        self._publish()

    @property
    def gid(self) -> bytes:
        """Return the participant gid: 16 bytes."""
        return self._gid

    # --- local graph changes (each republishes ros_discovery_info) ------------------------

    def add_node(self, name: str, namespace: str) -> None:
        with self._lock:
            self._local.append(_LocalNode(name, namespace))
            self._publish()

    def remove_node(self, name: str, namespace: str) -> None:
        """Remove the first node of that name (rmw_dds_common's GraphCache does the same)."""
        with self._lock:
            node = self._find_local(name, namespace)
            if node is not None:
                self._local.remove(node)
                self._publish()

    def _find_local(self, name, namespace) -> Optional[_LocalNode]:
        return next((n for n in self._local if n.name == name and n.namespace == namespace), None)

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
            node = self._find_local(name, namespace)
            if node is None:
                if not add:
                    return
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
        """Return the sample this participant publishes on ``ros_discovery_info``."""
        with self._lock:
            return ParticipantEntitiesInfo(
                gid=Gid(data=list(self._gid)),
                node_entities_info_seq=[
                    NodeEntitiesInfo(
                        node_namespace=n.namespace,
                        node_name=n.name,
                        reader_gid_seq=[Gid(data=list(g)) for g in n.readers],
                        writer_gid_seq=[Gid(data=list(g)) for g in n.writers],
                    )
                    for n in self._local
                ],
            )

    def _publish(self):
        if not self._closed:
            self._writer.write(self.participant_entities_info())

    # --- remote graph -----------------------------------------------------------------

    def refresh(self) -> None:
        """Take all pending discovery data (builtin topics and ``ros_discovery_info``)."""
        with self._lock:
            if self._closed:
                return
            # A participant's data is delivered only after its DCPSParticipant sample, so taking
            # ros_discovery_info first and participants second, a discovery sample whose
            # participant is not alive afterwards is stale: that participant left meanwhile.
            infos = [s for s in _take_all(self._reader) if s.sample_info.valid_data]
            for sample in _take_all(self._rd_participant):
                gid = sample.key.bytes
                if gid == self._gid:
                    continue
                if sample.sample_info.instance_state != InstanceState.Alive:
                    self._alive.discard(gid)
                    self._participants.pop(gid, None)
                    self._remote_nodes.pop(gid, None)
                    for key in [k for k, e in self._endpoints.items() if e.participant == gid]:
                        del self._endpoints[key]
                elif sample.sample_info.valid_data:
                    self._alive.add(gid)
                    user_data = _user_data(sample.qos)
                    if 'enclave' in user_data:
                        self._participants[gid] = user_data['enclave']
            for reader, is_reader in (
                (self._rd_publication, False),
                (self._rd_subscription, True),
            ):
                for sample in _take_all(reader):
                    gid = sample.key.bytes
                    if sample.sample_info.instance_state != InstanceState.Alive:
                        self._endpoints.pop(gid, None)
                    elif sample.sample_info.valid_data and not sample.topic_name.startswith(
                        'DCPS'
                    ):
                        self._endpoints[gid] = _Endpoint(
                            sample.topic_name,
                            sample.type_name,
                            sample.participant_key.bytes,
                            is_reader,
                            _user_data(sample.qos).get('typehash', ''),
                        )
            for sample in infos:
                gid = bytes(sample.gid.data)
                if gid in self._alive:
                    self._remote_nodes[gid] = list(sample.node_entities_info_seq)

    def node_names_and_namespaces_with_enclaves(self) -> List[Tuple[str, str, str]]:
        """(name, namespace, enclave) of every node in the graph, this participant's first."""
        with self._lock:
            self.refresh()
            result = [(n.name, n.namespace, self._enclave) for n in self._local]
            for gid in sorted(self._remote_nodes):
                enclave = self._participants.get(gid, '')
                result.extend(
                    (n.node_name, n.node_namespace, enclave) for n in self._remote_nodes[gid]
                )
            return result

    def node_names_and_namespaces(self) -> List[Tuple[str, str]]:
        """(name, namespace) of every node in the graph, this participant's first."""
        return [(name, ns) for name, ns, _ in self.node_names_and_namespaces_with_enclaves()]

    def topic_names_and_types(self, no_demangle: bool = False) -> List[Tuple[str, List[str]]]:
        """
        (topic, sorted type names) of every topic with an endpoint, sorted by topic.

        ROS names (``/a/b``, ``pkg/msg/T``) of ROS topics only, or with ``no_demangle`` the DDS
        names of all non-builtin topics (``rt/a/b``, ``pkg::msg::dds_::T_``,
        ``ros_discovery_info``).
        """
        with self._lock:
            self.refresh()
            return _names_and_types(self._endpoints.values(), no_demangle)

    def names_and_types_by_node(
        self, name: str, namespace: str, readers: bool, no_demangle: bool = False
    ) -> List[Tuple[str, List[str]]]:
        """
        Topics and types of a node's subscriptions (``readers``) or publishers.

        Raises NodeNameNonExistentError if no such node is in the graph.
        """
        with self._lock:
            self.refresh()
            local = self._find_local(name, namespace)
            if local is not None:
                gids = local.readers if readers else local.writers
            else:
                found = [
                    n
                    for nodes in self._remote_nodes.values()
                    for n in nodes
                    if n.node_name == name and n.node_namespace == namespace
                ]
                if not found:
                    raise NodeNameNonExistentError(
                        f"Node name not found: ns='{namespace}', name='{name}'"
                    )
                gids = [
                    bytes(g.data)
                    for g in (found[0].reader_gid_seq if readers else found[0].writer_gid_seq)
                ]
            endpoints = [self._endpoints[g] for g in gids if g in self._endpoints]
            return _names_and_types(endpoints, no_demangle)

    def service_names_and_types(self) -> List[Tuple[str, List[str]]]:
        """(service, sorted types) of every service with a request or reply endpoint, sorted."""
        with self._lock:
            self.refresh()
            return _service_names_and_types(self._endpoints.values())

    def service_names_and_types_by_node(
        self, name: str, namespace: str, clients: bool
    ) -> List[Tuple[str, List[str]]]:
        """
        Return a node's services (request readers) or, with ``clients``, its clients.

        Return a node's services (its request readers) or, with ``clients``, its clients (its reply
        readers), as rmw_cyclonedds_cpp answers get_service/client_names_and_types_by_node.
        """
        with self._lock:
            self.refresh()
            local = self._find_local(name, namespace)
            if local is not None:
                gids = local.readers
            else:
                found = [
                    n
                    for nodes in self._remote_nodes.values()
                    for n in nodes
                    if n.node_name == name and n.node_namespace == namespace
                ]
                if not found:
                    raise NodeNameNonExistentError(
                        f"Node name not found: ns='{namespace}', name='{name}'"
                    )
                gids = [bytes(g.data) for g in found[0].reader_gid_seq]
            endpoints = [self._endpoints[g] for g in gids if g in self._endpoints]
            return _service_names_and_types(
                endpoints, SERVICE_REPLY_PREFIX if clients else SERVICE_REQUEST_PREFIX
            )

    def count_publishers(self, fq_topic: str) -> int:
        """
        Return the number of DDS writers on ROS topic ``fq_topic``.

        Writers of any participant, this one included.
        """
        return self._count(fq_topic, is_reader=False)

    def count_subscribers(self, fq_topic: str) -> int:
        """
        Return the number of DDS readers on ROS topic ``fq_topic``.

        Readers of any participant, this one included.
        """
        return self._count(fq_topic, is_reader=True)

    def _count(self, fq_topic, is_reader):
        dds_topic = ROS_TOPIC_PREFIX + fq_topic
        with self._lock:
            self.refresh()
            return sum(
                1
                for e in self._endpoints.values()
                if e.is_reader == is_reader and e.topic == dds_topic
            )

    def endpoint_type_hash(self, gid: bytes) -> str:
        """Return the ``typehash`` USER_DATA value of a discovered endpoint ('' if none)."""
        with self._lock:
            self.refresh()
            endpoint = self._endpoints.get(gid)
            return endpoint.typehash if endpoint else ''

    def close(self) -> None:
        """Delete the discovery entities (the participant's deletion would do it as well)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            for entity in (
                self._writer,
                self._reader,
                self._rd_participant,
                self._rd_publication,
                self._rd_subscription,
            ):
                entity.__del__()


def install() -> None:
    """
    Register the graph hooks with the runtime's DDS layer (``dds``); idempotent.

    participant QoS -> ``enclave=/;`` USER_DATA; participant created/closing ->
    ``participant.graph`` (a :class:`RosGraph`) made/closed; node created/destroyed -> added
    to/removed from ``ros_discovery_info``; endpoint created/deleted -> its gid (dis)associated
    with its owner node; every endpoint's QoS -> ``typehash=`` USER_DATA.
    """
    from . import dds

    for hooks, hook in (
        (dds.PARTICIPANT_QOS_HOOKS, _participant_qos_hook),
        (dds.QOS_HOOKS, type_hash_qos_hook),
        (dds.PARTICIPANT_HOOKS, _participant_hook),
        (dds.NODE_HOOKS, _node_hook),
        (dds.ENDPOINT_HOOKS, _endpoint_hook),
    ):
        if hook not in hooks:
            hooks.append(hook)


def _participant_qos_hook(dds_qos: Optional[Qos]) -> Qos:
    policies = [p for p in (dds_qos or ()) if not isinstance(p, Policy.Userdata)]
    return Qos(*policies, *participant_qos())


def _participant_hook(event, participant):
    if event == 'created':
        participant.graph = RosGraph(participant.dp)
    elif event == 'closing':
        participant.graph.close()


def _node_hook(event, participant, node):
    if event == 'created':
        participant.graph.add_node(node.get_name(), node.get_namespace())
    elif event == 'destroyed':
        participant.graph.remove_node(node.get_name(), node.get_namespace())


def _endpoint_hook(event, kind, participant, ros_topic, msg_type, entity, owner):
    if owner is None:
        return
    graph, gid = participant.graph, entity_gid(entity)
    name, namespace = owner.get_name(), owner.get_namespace()
    if kind == 'writer':
        (graph.associate_writer if event == 'created' else graph.dissociate_writer)(
            name, namespace, gid
        )
    else:
        (graph.associate_reader if event == 'created' else graph.dissociate_reader)(
            name, namespace, gid
        )


class GraphQueries:
    """
    rclpy.node.Node's graph queries, answered by the context participant's :class:`RosGraph`.

    Mixed into the embedded Node, which provides ``_participant.graph``, ``get_name()``,
    ``get_namespace()`` and ``resolve_topic_name(topic, only_expand=True)``.
    """

    def get_node_names(self) -> List[str]:
        return [name for name, _ in self._participant.graph.node_names_and_namespaces()]

    def get_node_names_and_namespaces(self) -> List[Tuple[str, str]]:
        return self._participant.graph.node_names_and_namespaces()

    def get_node_names_and_namespaces_with_enclaves(self) -> List[Tuple[str, str, str]]:
        return self._participant.graph.node_names_and_namespaces_with_enclaves()

    def get_topic_names_and_types(self, no_demangle: bool = False) -> List[Tuple[str, List[str]]]:
        return self._participant.graph.topic_names_and_types(no_demangle)

    def get_publisher_names_and_types_by_node(
        self, node_name: str, node_namespace: str, no_demangle: bool = False
    ):
        return self._participant.graph.names_and_types_by_node(
            node_name, node_namespace, readers=False, no_demangle=no_demangle
        )

    def get_subscriber_names_and_types_by_node(
        self, node_name: str, node_namespace: str, no_demangle: bool = False
    ):
        return self._participant.graph.names_and_types_by_node(
            node_name, node_namespace, readers=True, no_demangle=no_demangle
        )

    def get_service_names_and_types(self) -> List[Tuple[str, List[str]]]:
        return self._participant.graph.service_names_and_types()

    def get_service_names_and_types_by_node(self, node_name: str, node_namespace: str):
        return self._participant.graph.service_names_and_types_by_node(
            node_name, node_namespace, clients=False
        )

    def get_client_names_and_types_by_node(self, node_name: str, node_namespace: str):
        return self._participant.graph.service_names_and_types_by_node(
            node_name, node_namespace, clients=True
        )

    def count_publishers(self, topic_name: str) -> int:
        """
        Return the number of publishers on ``topic_name`` in the graph.

        The name is expanded, not remapped, as rclpy does.
        """
        return self._participant.graph.count_publishers(
            self.resolve_topic_name(topic_name, only_expand=True)
        )

    def count_subscribers(self, topic_name: str) -> int:
        """Subscriptions on ``topic_name`` (expanded, not remapped, as rclpy does) in the graph."""
        return self._participant.graph.count_subscribers(
            self.resolve_topic_name(topic_name, only_expand=True)
        )


def _names_and_types(endpoints, no_demangle):
    topics: Dict[str, Set[str]] = {}
    for endpoint in endpoints:
        if no_demangle:
            topics.setdefault(endpoint.topic, set()).add(endpoint.type_name)
            continue
        name = demangle_topic(endpoint.topic)
        if name is not None:
            topics.setdefault(name, set()).add(demangle_type(endpoint.type_name))
    return [(name, sorted(types)) for name, types in sorted(topics.items())]


def _service_names_and_types(endpoints, prefix=None):
    services: Dict[str, Set[str]] = {}
    for endpoint in endpoints:
        name = demangle_service(endpoint.topic, prefix)
        srv_type = demangle_service_type(endpoint.type_name)
        if name is not None and srv_type is not None:
            services.setdefault(name, set()).add(srv_type)
    return [(name, sorted(types)) for name, types in sorted(services.items())]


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
