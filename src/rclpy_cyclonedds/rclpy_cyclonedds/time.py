"""rclpy.time / rclpy.duration / rclpy.clock for the embedded runtime."""

from enum import IntEnum
import threading
import time as _time

S_TO_NS = 1000 * 1000 * 1000


class ClockType(IntEnum):
    UNINITIALIZED = 0
    ROS_TIME = 1
    SYSTEM_TIME = 2
    STEADY_TIME = 3


class Duration:
    def __init__(self, *, seconds=0, nanoseconds=0):
        total = int(seconds * S_TO_NS) + int(nanoseconds)
        if total <= -(2**63) or total >= 2**63:
            raise OverflowError('Total nanoseconds value is too large to store in C duration.')
        self._nanoseconds = total

    @property
    def nanoseconds(self):
        return self._nanoseconds

    def __repr__(self):
        return f'Duration(nanoseconds={self._nanoseconds})'

    def __str__(self):
        if self == Infinite:
            return 'Infinite'
        return f'{self._nanoseconds / 1e9} seconds'

    # rclpy's comparisons: another type gives NotImplemented, so == is False and < raises TypeError
    def __eq__(self, other):
        if isinstance(other, Duration):
            return self._nanoseconds == other._nanoseconds
        return NotImplemented

    def __ne__(self, other):
        if isinstance(other, Duration):
            return self._nanoseconds != other._nanoseconds
        return NotImplemented

    def __lt__(self, other):
        if isinstance(other, Duration):
            return self._nanoseconds < other._nanoseconds
        return NotImplemented

    def __le__(self, other):
        if isinstance(other, Duration):
            return self._nanoseconds <= other._nanoseconds
        return NotImplemented

    def __gt__(self, other):
        if isinstance(other, Duration):
            return self._nanoseconds > other._nanoseconds
        return NotImplemented

    def __ge__(self, other):
        if isinstance(other, Duration):
            return self._nanoseconds >= other._nanoseconds
        return NotImplemented

    def __hash__(self):
        return hash(self._nanoseconds)

    def to_msg(self):
        from .msgs import builtin_interfaces

        seconds, nanoseconds = divmod(self._nanoseconds, S_TO_NS)
        return builtin_interfaces.Duration(sec=seconds, nanosec=nanoseconds)

    @classmethod
    def from_msg(cls, msg):
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec)

    def get_c_duration(self):
        return self._nanoseconds


Infinite = Duration(nanoseconds=2**63 - 1)


class Time:
    def __init__(self, *, seconds=0, nanoseconds=0, clock_type=ClockType.SYSTEM_TIME):
        if not isinstance(clock_type, ClockType):
            raise TypeError('Clock type must be a ClockType enum')
        if seconds < 0:
            raise ValueError('Seconds value must not be negative')
        if nanoseconds < 0:
            raise ValueError('Nanoseconds value must not be negative')
        total = int(seconds * S_TO_NS) + int(nanoseconds)
        if total >= 2**63:
            raise OverflowError('Total nanoseconds value is too large to store in C time point.')
        self._nanoseconds = total
        self._clock_type = clock_type

    @property
    def nanoseconds(self):
        return self._nanoseconds

    def seconds_nanoseconds(self):
        return divmod(self._nanoseconds, S_TO_NS)

    @property
    def clock_type(self):
        return self._clock_type

    def __repr__(self):
        return f'Time(nanoseconds={self._nanoseconds}, clock_type={self._clock_type.name})'

    def __add__(self, other):
        if isinstance(other, Duration):
            return Time(
                nanoseconds=self._nanoseconds + other.nanoseconds, clock_type=self._clock_type
            )
        return NotImplemented

    __radd__ = __add__

    def __sub__(self, other):
        if isinstance(other, Time):
            if other._clock_type != self._clock_type:
                raise TypeError("Can't subtract times with different clock types")
            return Duration(nanoseconds=self._nanoseconds - other._nanoseconds)
        if isinstance(other, Duration):
            return Time(
                nanoseconds=self._nanoseconds - other.nanoseconds, clock_type=self._clock_type
            )
        return NotImplemented

    def _cmp(self, other):
        """Self - other in ns for another Time of the same clock type, else NotImplemented."""
        if not isinstance(other, Time):
            return NotImplemented
        if self._clock_type != other._clock_type:
            raise TypeError("Can't compare times with different clock types")
        return self._nanoseconds - other._nanoseconds

    def __eq__(self, other):
        d = self._cmp(other)
        return d if d is NotImplemented else d == 0

    def __ne__(self, other):
        d = self._cmp(other)
        return d if d is NotImplemented else d != 0

    def __lt__(self, other):
        d = self._cmp(other)
        return d if d is NotImplemented else d < 0

    def __le__(self, other):
        d = self._cmp(other)
        return d if d is NotImplemented else d <= 0

    def __gt__(self, other):
        d = self._cmp(other)
        return d if d is NotImplemented else d > 0

    def __ge__(self, other):
        d = self._cmp(other)
        return d if d is NotImplemented else d >= 0

    def __hash__(self):
        return hash((self._nanoseconds, self._clock_type))

    def to_msg(self):
        from .msgs import builtin_interfaces

        seconds, nanoseconds = self.seconds_nanoseconds()
        return builtin_interfaces.Time(sec=seconds, nanosec=nanoseconds)

    @classmethod
    def from_msg(cls, msg, clock_type=ClockType.ROS_TIME):
        return cls(seconds=msg.sec, nanoseconds=msg.nanosec, clock_type=clock_type)


class Clock:
    """rclpy.clock.Clock; a ROS_TIME clock (ROSClock) can be driven by /clock."""

    def __new__(cls, *, clock_type=ClockType.SYSTEM_TIME):
        if not isinstance(clock_type, ClockType):
            raise TypeError('Clock type must be a ClockType enum')
        if clock_type is ClockType.ROS_TIME and cls is Clock:
            self = super().__new__(ROSClock)
        else:
            self = super().__new__(cls)
        self._clock_type = clock_type
        self._override_ns = None  # ROS time override (sim time) when active
        self._ros_time_active = False
        self._listeners = []  # called (no args) when the override time changes
        self._lock = threading.Lock()
        return self

    @property
    def clock_type(self):
        return self._clock_type

    def __repr__(self):
        return f'Clock(clock_type={self.clock_type.name})'

    def now(self):
        if self._clock_type == ClockType.STEADY_TIME:
            return Time(nanoseconds=_time.monotonic_ns(), clock_type=self._clock_type)
        if self._ros_time_active:
            return Time(nanoseconds=self._override_ns or 0, clock_type=self._clock_type)
        return Time(nanoseconds=_time.time_ns(), clock_type=self._clock_type)

    def _now_ns(self):
        if self._ros_time_active:
            return self._override_ns or 0
        if self._clock_type == ClockType.STEADY_TIME:
            return _time.monotonic_ns()
        return _time.time_ns()

    def sleep_for(self, rel_time, context=None):
        if isinstance(rel_time, Duration):
            rel_time = rel_time.nanoseconds
        return self.sleep_until(
            Time(nanoseconds=self._now_ns() + rel_time, clock_type=self._clock_type), context
        )

    def sleep_until(self, until, context=None):
        from .context import get_default_context

        context = context or get_default_context()
        ev = threading.Event()
        self._listeners.append(ev.set)
        cb = context.on_shutdown(ev.set)
        try:
            while context.ok() and self._now_ns() < until.nanoseconds:
                if self._ros_time_active:
                    ev.wait(0.1)
                else:
                    ev.wait(min(0.1, max(0.0, (until.nanoseconds - self._now_ns()) / 1e9)))
                ev.clear()
        finally:
            self._listeners.remove(ev.set)
            context._remove_on_shutdown(cb)
        return context.ok()


class ROSClock(Clock):
    def __new__(cls):
        return super().__new__(cls, clock_type=ClockType.ROS_TIME)

    @property
    def ros_time_is_active(self):
        return self._ros_time_active

    def _set_ros_time_is_active(self, enabled):
        self._ros_time_active = bool(enabled)
        self._notify()

    def set_ros_time_override(self, time):
        if not isinstance(time, Time):
            raise TypeError('Time must be specified as rclpy.time.Time')
        self._override_ns = time.nanoseconds
        self._notify()

    def _notify(self):
        for cb in list(self._listeners):
            cb()
