"""
The one place where the embedded runtime creates Cyclone DDS entities.

Every domain, participant, topic, reader, writer, guard condition and wait set of the runtime
is made here, so that ROS graph features can hook in at one point:

* ``PARTICIPANT_QOS_HOOKS``: callables ``hook(dds_qos_or_None) -> dds_qos_or_None`` applied before
  a participant is created (e.g. USER_DATA ``enclave=/;`` as rmw_cyclonedds sets it);
* ``QOS_HOOKS``: callables ``hook(kind, ros_topic, msg_type, dds_qos) -> dds_qos`` applied
  before a reader ('reader') or writer ('writer') is created (e.g. to put the RIHS01 type hash
  into USER_DATA as rmw_cyclonedds does);
* ``ENDPOINT_HOOKS``: callables ``hook(event, kind, participant, ros_topic, msg_type, entity,
  owner)`` with event 'created' (after the endpoint exists) or 'deleted' (before it is deleted);
  ``owner`` is the runtime Node (or None) — e.g. to publish ``ros_discovery_info``;
* ``NODE_HOOKS``: callables ``hook(event, participant, node)``, event 'created' / 'destroyed';
* ``PARTICIPANT_HOOKS``: callables ``hook(event, participant)``, event 'created' (after the
  DomainParticipant exists) / 'closing' (before it is deleted).

``participant.dp`` is the cyclonedds DomainParticipant (``dp.guid`` its GUID).

Discovery follows ROS 2 Jazzy's environment: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE
(LOCALHOST: loopback only, unicast peers on 127.0.0.1, no multicast; SUBNET: Cyclone's default
multicast discovery; OFF: loopback, no peers, so only this process), ROS_STATIC_PEERS and the
deprecated ROS_LOCALHOST_ONLY=1 (= LOCALHOST when the range is unset).
"""

import os
import threading

from cyclonedds._clayer import ddspy_take, ddspy_write
from cyclonedds.core import (
    GuardCondition,
    InstanceState,
    ReadCondition,
    SampleState,
    ViewState,
    WaitSet,
)
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic

from .intraprocess import LocalBus

__all__ = [
    'PARTICIPANT_QOS_HOOKS',
    'QOS_HOOKS',
    'ENDPOINT_HOOKS',
    'NODE_HOOKS',
    'PARTICIPANT_HOOKS',
    'DdsParticipant',
    'discovery_settings',
    'cyclone_config',
    'ros_topic_to_dds',
    'ddspy_take',
    'ddspy_write',
    'TAKE_MASK',
]

PARTICIPANT_QOS_HOOKS = []
QOS_HOOKS = []
ENDPOINT_HOOKS = []
NODE_HOOKS = []
PARTICIPANT_HOOKS = []

TAKE_MASK = SampleState.Any | ViewState.Any | InstanceState.Any
# domain id -> [Domain, config, users]: a Cyclone domain is configured once per process
_domains = {}
_domains_lock = threading.Lock()


def discovery_settings(env=None):
    """(range, static_peers) from the ROS 2 Jazzy environment variables."""
    env = os.environ if env is None else env
    rng = env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '').strip().upper()
    if rng in ('', 'SYSTEM_DEFAULT'):
        rng = 'LOCALHOST' if env.get('ROS_LOCALHOST_ONLY', '').strip() == '1' else 'SUBNET'
    if rng not in ('LOCALHOST', 'SUBNET', 'OFF'):
        raise ValueError(
            f'ROS_AUTOMATIC_DISCOVERY_RANGE={rng!r}: expected LOCALHOST, SUBNET, OFF or '
            'SYSTEM_DEFAULT'
        )
    peers = [
        p.strip()
        for p in env.get('ROS_STATIC_PEERS', '').replace(',', ';').split(';')
        if p.strip()
    ]
    return rng, peers


def cyclone_config(rng, peers):
    """Return the Cyclone DDS XML for a discovery range (None = Cyclone's defaults)."""
    if rng == 'SUBNET' and not peers:
        return None
    parts = ['<CycloneDDS><Domain Id="any">']
    if rng in ('LOCALHOST', 'OFF'):
        parts.append(
            '<General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>'
            '<AllowMulticast>false</AllowMulticast></General>'
        )
    all_peers = list(peers)
    if rng == 'LOCALHOST':
        all_peers = ['127.0.0.1'] + all_peers
    parts.append(
        '<Discovery><ParticipantIndex>auto</ParticipantIndex>'
        '<MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>'
    )
    if all_peers:
        parts.append('<Peers>' + ''.join(f'<Peer address="{p}"/>' for p in all_peers) + '</Peers>')
    parts.append('</Discovery></Domain></CycloneDDS>')
    return ''.join(parts)


def ros_topic_to_dds(name):
    """ROS 2's topic mapping: '/a/b' -> 'rt/a/b'."""
    return 'rt' + name


def _acquire_domain(domain_id, config):
    """
    Configure the Cyclone domain once per process while participants use it.

    Configure the Cyclone domain once per process while participants use it (reference counted:
    a configured domain keeps its threads and sockets until released).
    """
    with _domains_lock:
        entry = _domains.get(domain_id)
        if entry is None:
            dom = Domain(domain_id, config) if config is not None else None
            entry = _domains[domain_id] = [dom, config, 0]
        entry[2] += 1
        return entry


def _release_domain(domain_id):
    with _domains_lock:
        entry = _domains.get(domain_id)
        if entry is None:
            return
        entry[2] -= 1
        if entry[2] <= 0:
            del _domains[domain_id]
            dom = entry[0]
            if dom is not None:
                try:
                    dom.__del__()
                except Exception:
                    pass


class DdsParticipant:
    """One DDS participant (one per Context, as rmw does)."""

    def __init__(self, domain_id, env=None):
        rng, peers = discovery_settings(env)
        self.domain_id = domain_id
        self.discovery_range = rng
        self.config = cyclone_config(rng, peers)
        _acquire_domain(domain_id, self.config)
        pqos = None
        for hook in PARTICIPANT_QOS_HOOKS:
            pqos = hook(pqos)
        try:
            self.dp = (
                DomainParticipant(domain_id, qos=pqos)
                if pqos is not None
                else DomainParticipant(domain_id)
            )
        except Exception:
            _release_domain(domain_id)
            raise
        self._topics = {}
        self._lock = threading.Lock()
        self._csid = 0
        self.local = LocalBus()  # intra-process delivery between this participant's nodes
        for hook in PARTICIPANT_HOOKS:
            hook('created', self)

    def topic(self, ros_topic, msg_type, dds_topic=None):
        """
        Return the DDS topic of a ROS topic.

        ``rt/<name>``, or ``dds_topic``: a service's ``rq/...Request``.
        """
        dds_topic = ros_topic_to_dds(ros_topic) if dds_topic is None else dds_topic
        key = (dds_topic, msg_type)
        with self._lock:
            t = self._topics.get(key)
            if t is None:
                t = self._topics[key] = Topic(self.dp, dds_topic, msg_type)
            return t

    def next_client_service_id(self):
        """
        rmw_cyclonedds_cpp's get_unique_csid.

        The participant's GUID prefix (12 bytes) and a big-endian per-participant counter
        (4 bytes).
        """
        with self._lock:
            self._csid += 1
            return self.dp.guid.bytes[:12] + self._csid.to_bytes(4, 'big')

    def writer(self, ros_topic, msg_type, dds_qos, owner=None, dds_topic=None, listener=None):
        for hook in QOS_HOOKS:
            dds_qos = hook('writer', ros_topic, msg_type, dds_qos)
        w = DataWriter(
            self.dp, self.topic(ros_topic, msg_type, dds_topic), dds_qos, listener=listener
        )
        w._rov_ros_topic, w._rov_msg_type = ros_topic, msg_type
        for hook in ENDPOINT_HOOKS:
            hook('created', 'writer', self, ros_topic, msg_type, w, owner)
        return w

    def reader(self, ros_topic, msg_type, dds_qos, owner=None, dds_topic=None):
        """(DataReader, ReadCondition on not-yet-read samples)."""
        for hook in QOS_HOOKS:
            dds_qos = hook('reader', ros_topic, msg_type, dds_qos)
        r = DataReader(self.dp, self.topic(ros_topic, msg_type, dds_topic), dds_qos)
        r._rov_ros_topic, r._rov_msg_type = ros_topic, msg_type
        rc = ReadCondition(r, SampleState.NotRead | ViewState.Any | InstanceState.Any)
        for hook in ENDPOINT_HOOKS:
            hook('created', 'reader', self, ros_topic, msg_type, r, owner)
        return r, rc

    def delete(self, kind, entity, owner=None, condition=None):
        """Delete a reader ('reader', with its read condition) or writer ('writer') now."""
        if self.dp is not None:
            for hook in ENDPOINT_HOOKS:
                hook(
                    'deleted',
                    kind,
                    self,
                    getattr(entity, '_rov_ros_topic', None),
                    getattr(entity, '_rov_msg_type', None),
                    entity,
                    owner,
                )
        for e in (condition, entity):
            if e is not None:
                try:
                    e.__del__()
                except Exception:
                    pass

    def node_event(self, event, node):
        for hook in NODE_HOOKS:
            hook(event, self, node)

    def guard_condition(self):
        return GuardCondition(self.dp)

    def waitset(self):
        return WaitSet(self.dp)

    def close(self):
        if self.dp is not None:
            for hook in PARTICIPANT_HOOKS:
                try:
                    hook('closing', self)
                except Exception:
                    pass
        dp, self.dp = self.dp, None
        self._topics.clear()
        if dp is not None:
            try:
                dp.__del__()  # delete the participant and all its children now
            except Exception:
                pass
            _release_domain(self.domain_id)
