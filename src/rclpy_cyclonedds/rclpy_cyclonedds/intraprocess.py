"""
Intra-process delivery between the publishers and subscriptions of one Context.

With rmw_cyclonedds_cpp, a sample from a publisher to a subscription of the same participant is
delivered inside Cyclone DDS (no socket). Here it goes straight from ``publish()`` to the
subscription's queue, without encoding: ``publish()`` puts into each matched local
subscription's queue its own deep copy of the message (msgdef.copy_message: nested messages and
arrays copied, no CDR), so a publisher may reuse and change its message object after publishing
and a callback that changes its message changes nobody else's (rclpy's semantics: each take
decodes its own message). A raw subscription (``raw=True``, e.g. a recorder) gets the CDR bytes,
encoded once per publish and shared (bytes cannot change). The message is encoded at all only for
a raw subscription, a transient-local history or DDS; it is written to DDS only while a DDS reader
(another process or Context) is matched with the writer (node.RemoteMatches: the writer's
publication-matched listener), or always for a transient-local writer, whose DDS history must
serve readers that join later. The DDS endpoints of nodes are created with
IgnoreLocal(participant), so Cyclone does not deliver the same sample a second time; endpoints in
other processes or other Contexts still get it through DDS.

Matching follows DDS's requested/offered rules as Cyclone applies them: same type, and a reliable
subscription does not match a best-effort publisher, a transient-local subscription does not match
a volatile publisher. A transient-local publisher keeps its last ``depth`` samples for
transient-local subscriptions that join later (DDS durability). A KEEP_LAST subscription keeps
its newest ``depth`` samples, as a DDS reader history does.

Written by hand because no library provides this for a Python DDS binding: Cyclone's own local
delivery still costs a write, a take and a wait-set round per sample (measured: intra-process
publish-to-callback 14 us through Cyclone), which is most of an in-process graph's time.
"""

from collections import deque
import threading
import time

from .qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

__all__ = ['LocalBus', 'compatible']


def compatible(pub_profile, sub_profile) -> bool:
    """DDS request/offered compatibility of reliability and durability."""
    if (
        sub_profile.reliability == ReliabilityPolicy.RELIABLE
        and pub_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    ):
        return False
    if (
        sub_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        and pub_profile.durability != DurabilityPolicy.TRANSIENT_LOCAL
    ):
        return False
    return True


def history_depth(profile):
    """Return the number of samples a KEEP_LAST endpoint keeps (None: KEEP_ALL, unbounded)."""
    if profile.history == HistoryPolicy.KEEP_ALL:
        return None
    return max(1, int(profile.depth))


class LocalBus:
    """The local publishers and subscriptions of one participant, by topic name."""

    def __init__(self):
        self._topics = {}  # topic -> ([publishers], [subscriptions])
        self._lock = threading.Lock()

    def _entry(self, topic):
        entry = self._topics.get(topic)
        if entry is None:
            entry = self._topics[topic] = ([], [])
        return entry

    @staticmethod
    def _matches(pub, sub):
        return pub.msg_type is sub.msg_type and compatible(pub.qos_profile, sub.qos_profile)

    def _rematch(self, entry):
        pubs, subs = entry
        for p in pubs:
            p._local_subs = tuple(s for s in subs if self._matches(p, s))

    def add_publisher(self, pub):
        with self._lock:
            entry = self._entry(pub.topic)
            entry[0].append(pub)
            self._rematch(entry)

    def remove_publisher(self, pub):
        with self._lock:
            entry = self._topics.get(pub.topic)
            if entry is not None and pub in entry[0]:
                entry[0].remove(pub)
                pub._local_subs = ()
                self._drop_if_empty(pub.topic, entry)

    def add_subscription(self, sub):
        """Register ``sub``; a transient-local one gets the kept samples of matching publishers."""
        with self._lock:
            entry = self._entry(sub.topic)
            entry[1].append(sub)
            self._rematch(entry)
            late = []
            if sub.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
                for p in entry[0]:
                    if p._history is not None and self._matches(p, sub):
                        late.extend(p._history)
        late.sort(key=lambda item: item[0])
        for stamp, data in late:
            sub._push(stamp, data if sub.raw else sub._decode(data))

    def remove_subscription(self, sub):
        with self._lock:
            entry = self._topics.get(sub.topic)
            if entry is not None and sub in entry[1]:
                entry[1].remove(sub)
                self._rematch(entry)
                self._drop_if_empty(sub.topic, entry)

    def _drop_if_empty(self, topic, entry):
        if not entry[0] and not entry[1]:
            del self._topics[topic]

    def publisher_count(self, sub):
        """Local publishers matched with ``sub``."""
        with self._lock:
            entry = self._topics.get(sub.topic)
            return 0 if entry is None else sum(1 for p in entry[0] if sub in p._local_subs)


now_ns = time.time_ns
"""Source timestamp of a local sample: the wall clock, as Cyclone stamps DDS samples (an alias, not
a wrapper: it is called on every publish)."""


def new_queue(profile):
    """Return a subscription's local sample queue, bounded as its DDS reader history."""
    return deque(maxlen=history_depth(profile))
