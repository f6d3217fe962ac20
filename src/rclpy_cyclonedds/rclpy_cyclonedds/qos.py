"""
rclpy.qos for the embedded runtime.

QoSProfile, policies, presets, and the ROS -> DDS mapping (the one rmw_cyclonedds_cpp applies).
"""

from enum import IntEnum

from .time import Duration

__all__ = [
    'QoSProfile',
    'HistoryPolicy',
    'ReliabilityPolicy',
    'DurabilityPolicy',
    'LivelinessPolicy',
    'QoSHistoryPolicy',
    'QoSReliabilityPolicy',
    'QoSDurabilityPolicy',
    'QoSLivelinessPolicy',
    'qos_profile_sensor_data',
    'qos_profile_system_default',
    'qos_profile_services_default',
    'qos_profile_parameters',
    'qos_profile_parameter_events',
    'qos_profile_rosout_default',
    'QoSPresetProfiles',
    'InvalidQoSProfileException',
]


class InvalidQoSProfileException(Exception):
    def __init__(self, *args):
        Exception.__init__(self, 'Invalid QoSProfile', *args)


class HistoryPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    KEEP_LAST = 1
    KEEP_ALL = 2
    UNKNOWN = 3


class ReliabilityPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    RELIABLE = 1
    BEST_EFFORT = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class DurabilityPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    TRANSIENT_LOCAL = 1
    VOLATILE = 2
    UNKNOWN = 3
    BEST_AVAILABLE = 4


class LivelinessPolicy(IntEnum):
    SYSTEM_DEFAULT = 0
    AUTOMATIC = 1
    MANUAL_BY_TOPIC = 3
    UNKNOWN = 4
    BEST_AVAILABLE = 5


QoSHistoryPolicy = HistoryPolicy
QoSReliabilityPolicy = ReliabilityPolicy
QoSDurabilityPolicy = DurabilityPolicy
QoSLivelinessPolicy = LivelinessPolicy

_INFINITE = Duration(seconds=0)


class QoSProfile:
    """
    rclpy.qos.QoSProfile.

    ``QoSProfile(depth=10)`` or ``QoSProfile(history=..., depth=..., reliability=...,
    durability=..., ...)``; history or depth is required, as in rclpy.
    """

    __slots__ = [
        '_history',
        '_depth',
        '_reliability',
        '_durability',
        '_lifespan',
        '_deadline',
        '_liveliness',
        '_liveliness_lease_duration',
        '_avoid_ros_namespace_conventions',
    ]

    def __init__(self, **kwargs):
        assert all('_' + key in self.__slots__ for key in kwargs.keys()), (
            'Invalid arguments passed to constructor: %r' % kwargs.keys()
        )
        if 'history' not in kwargs:
            if 'depth' not in kwargs:
                raise InvalidQoSProfileException('History and/or depth settings are required.')
            kwargs['history'] = HistoryPolicy.KEEP_LAST
        self.history = kwargs.get('history')
        if (
            HistoryPolicy.KEEP_LAST == self.history
            and kwargs.get('depth', 0) <= 0
            and 'depth' not in kwargs
        ):
            raise InvalidQoSProfileException('History set to KEEP_LAST without a depth setting.')
        self.depth = kwargs.get('depth', 0)
        self.reliability = kwargs.get('reliability', ReliabilityPolicy.RELIABLE)
        self.durability = kwargs.get('durability', DurabilityPolicy.VOLATILE)
        self.lifespan = kwargs.get('lifespan', Duration())
        self.deadline = kwargs.get('deadline', Duration())
        self.liveliness = kwargs.get('liveliness', LivelinessPolicy.SYSTEM_DEFAULT)
        self.liveliness_lease_duration = kwargs.get('liveliness_lease_duration', Duration())
        self.avoid_ros_namespace_conventions = kwargs.get('avoid_ros_namespace_conventions', False)

    history = property(lambda s: s._history, lambda s, v: setattr(s, '_history', HistoryPolicy(v)))
    reliability = property(
        lambda s: s._reliability, lambda s, v: setattr(s, '_reliability', ReliabilityPolicy(v))
    )
    durability = property(
        lambda s: s._durability, lambda s, v: setattr(s, '_durability', DurabilityPolicy(v))
    )
    liveliness = property(
        lambda s: s._liveliness, lambda s, v: setattr(s, '_liveliness', LivelinessPolicy(v))
    )

    @property
    def depth(self):
        return self._depth

    @depth.setter
    def depth(self, value):
        assert isinstance(value, int)
        self._depth = value

    lifespan = property(lambda s: s._lifespan, lambda s, v: setattr(s, '_lifespan', v))
    deadline = property(lambda s: s._deadline, lambda s, v: setattr(s, '_deadline', v))
    liveliness_lease_duration = property(
        lambda s: s._liveliness_lease_duration,
        lambda s, v: setattr(s, '_liveliness_lease_duration', v),
    )
    avoid_ros_namespace_conventions = property(
        lambda s: s._avoid_ros_namespace_conventions,
        lambda s, v: setattr(s, '_avoid_ros_namespace_conventions', v),
    )

    def __eq__(self, other):
        if not isinstance(other, QoSProfile):
            return False
        return all(getattr(self, s) == getattr(other, s) for s in self.__slots__)

    def __repr__(self):
        return (
            f'QoSProfile(history={self.history!r}, depth={self.depth}, '
            f'reliability={self.reliability!r}, '
            f'durability={self.durability!r})'
        )


def _preset(**kw):
    return QoSProfile(**kw)


qos_profile_system_default = _preset(
    history=HistoryPolicy.SYSTEM_DEFAULT,
    reliability=ReliabilityPolicy.SYSTEM_DEFAULT,
    durability=DurabilityPolicy.SYSTEM_DEFAULT,
    depth=0,
)
qos_profile_sensor_data = _preset(
    history=HistoryPolicy.KEEP_LAST,
    depth=5,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)
qos_profile_services_default = _preset(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
qos_profile_parameters = _preset(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
qos_profile_parameter_events = qos_profile_parameters
qos_profile_rosout_default = _preset(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)


class QoSPresetProfiles:
    SYSTEM_DEFAULT = qos_profile_system_default
    SENSOR_DATA = qos_profile_sensor_data
    SERVICES_DEFAULT = qos_profile_services_default
    PARAMETERS = qos_profile_parameters
    PARAMETER_EVENTS = qos_profile_parameter_events

    @classmethod
    def get_from_short_key(cls, name):
        return getattr(cls, name.upper())


def as_profile(qos_or_depth):
    """Rclpy's handling of the qos_profile argument: a QoSProfile or an int depth."""
    if isinstance(qos_or_depth, QoSProfile):
        return qos_or_depth
    if isinstance(qos_or_depth, int) and not isinstance(qos_or_depth, bool):
        if qos_or_depth < 0:
            raise ValueError('history depth must be greater or equal than 0')
        return QoSProfile(depth=qos_or_depth)
    raise TypeError('Expected QoSProfile or int, but received {!r}'.format(type(qos_or_depth)))


def to_dds_qos(profile, ignore_local=False):
    """
    Map a ROS QoS profile to a cyclonedds Qos as rmw_cyclonedds_cpp does.

    ROS QoS -> a cyclonedds Qos, as rmw_cyclonedds_cpp maps it (reliability with a max
    blocking time of 100 ms, durability, history; system defaults = reliable/volatile/keep last 1
    at depth 0, as rmw's defaults; deadline/lifespan/liveliness are applied when set).
    ignore_local: no DDS matching inside the participant (node endpoints: see intraprocess.py).
    """
    from cyclonedds.core import Policy, Qos
    from cyclonedds.util import duration

    pol = []
    if profile.reliability == ReliabilityPolicy.BEST_EFFORT:
        pol.append(Policy.Reliability.BestEffort)
    else:
        pol.append(Policy.Reliability.Reliable(duration(milliseconds=100)))
    if profile.history == HistoryPolicy.KEEP_ALL:
        history = Policy.History.KeepAll
    else:
        history = Policy.History.KeepLast(max(1, profile.depth))
    pol.append(history)
    if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL:
        # Cyclone keeps for late joiners what the durability service QoS says (default: the last
        # sample); rmw_cyclonedds_cpp sets it from the history, as here
        pol.append(Policy.Durability.TransientLocal)
        pol.append(Policy.DurabilityService(0, history, -1, -1, -1))
    else:
        pol.append(Policy.Durability.Volatile)
    if profile.lifespan.nanoseconds > 0:
        pol.append(Policy.Lifespan(profile.lifespan.nanoseconds))
    if profile.deadline.nanoseconds > 0:
        pol.append(Policy.Deadline(profile.deadline.nanoseconds))
    if ignore_local:
        pol.append(Policy.IgnoreLocal.Participant)
    return Qos(*pol)
