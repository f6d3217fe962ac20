"""
rclpy.node.Node and its entities for the embedded runtime.

rclpy.node.Node and its entities (Publisher, Subscription, Timer; Service and Client in
service.py) for the embedded runtime. Every node has rclpy's parameter services
(parameter_service.py) unless ``start_parameter_services=False``, and publishes
``/parameter_events`` as rclpy does.
"""

from collections import deque
import math
import re
import threading

from . import qos as _qos
from .arguments import parse_ros_args, RosArguments, to_parameter_value
from .context import get_default_context
from .dds import ddspy_write
from .exceptions import (
    InvalidNamespaceException,
    InvalidNodeNameException,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    InvalidTopicNameException,
    NotInitializedException,
    ParameterAlreadyDeclaredException,
    ParameterImmutableException,
    ParameterNotDeclaredException,
    ParameterUninitializedException,
    RCLError,
)
from .graph import GraphQueries
from .intraprocess import history_depth, new_queue, now_ns
from .logging import RcutilsLogger, set_logger_level
from .msgdef import copy_message, service_wire_type
from .parameter import (
    ListParametersResult,
    Parameter,
    ParameterDescriptor,
    ParameterEvent,
    SetParametersResult,
)
from .service import Client, reply_topic, request_topic, Service
from .time import ClockType, Duration, ROSClock

USE_SIM_TIME_NAME = 'use_sim_time'
_NAME_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')
_TOKEN_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$|^\{[a-z]+\}$')


def _validate_node_name(name):
    if not name:
        raise InvalidNodeNameException(name, 'node name must not be empty', 0)
    if not _NAME_RE.match(name):
        bad = next((i for i, c in enumerate(name) if not (c.isalnum() or c == '_')), 0)
        raise InvalidNodeNameException(
            name,
            "node name must not contain characters other than alphanumerics or '_'"
            if not name[0].isdigit()
            else 'node name must not start with a number',
            bad,
        )


def _normalize_namespace(ns):
    if not ns:
        return '/'
    if not ns.startswith('/'):
        ns = '/' + ns
    if ns != '/' and ns.endswith('/'):
        raise InvalidNamespaceException(ns, "namespace must not end with a '/'", len(ns) - 1)
    for tok in ns.split('/')[1:]:
        if ns != '/' and not _NAME_RE.match(tok):
            raise InvalidNamespaceException(
                ns,
                "namespace tokens must be alphanumerics or '_' and not start with a number",
                ns.find(tok),
            )
    return ns


def _type_repr(t):
    mod = getattr(t, '__module__', '')
    return f"<class '{mod + '.' if mod else ''}{getattr(t, '__qualname__', t)}'>"


class RemoteMatches:
    """
    The number of DDS readers a writer is matched with.

    Readers of other processes or other Contexts (node endpoints ignore their own participant),
    kept by the writer's publication-matched listener (Cyclone's DDS_PUBLICATION_MATCHED_STATUS,
    current_count).
    """

    __slots__ = ('count',)

    def __init__(self):
        self.count = 0

    def listener(self):
        from cyclonedds.core import Listener

        def on_publication_matched(writer, status):
            self.count = status.current_count

        return Listener(on_publication_matched=on_publication_matched)


class Publisher:
    """
    rclpy.publisher.Publisher.

    publish() hands each matched subscription of this Context its own deep copy of the message
    (msgdef.copy_message; the CDR bytes for a raw subscription), made at publish time, so
    neither the publisher reusing its message nor a callback changing its copy can change what
    another subscription sees, as with rclpy's per-take decode. The message is encoded only if a
    raw subscription, a transient-local history or a DDS reader needs the bytes, and written to
    DDS only when a DDS reader is matched (RemoteMatches) or the publisher is transient-local
    (DDS keeps its history for readers that join later).
    """

    def __init__(self, node, msg_type, topic, qos_profile, writer, remote=None):
        self._node = node
        self.msg_type = msg_type
        self._encode = msg_type._cdr_encode
        self._decode = msg_type._cdr_decode
        self.topic = topic
        self.qos_profile = qos_profile
        self._writer = writer
        self._ref = writer._ref
        self._local_subs = ()  # matched subscriptions of this Context (intraprocess.LocalBus)
        durable = qos_profile.durability == _qos.DurabilityPolicy.TRANSIENT_LOCAL
        self._history = deque(maxlen=history_depth(qos_profile)) if durable else None
        if remote is None or durable:
            remote = RemoteMatches()
            remote.count = 1  # always written
        self._remote = remote

    @property
    def topic_name(self):
        return self.topic

    def publish(self, msg):
        if type(msg) is self.msg_type:
            data = None
        elif isinstance(msg, bytes):
            data = msg
        elif isinstance(msg, self.msg_type):
            data = None
        else:
            raise TypeError(f'Expected {_type_repr(self.msg_type)}, got {_type_repr(type(msg))}')
        if self._ref is None:
            raise RuntimeError('publisher was destroyed')
        if self._remote.count:
            if data is None:
                data = self._encode(msg)
            ret = ddspy_write(self._ref, data)
            if ret < 0:
                from cyclonedds.core import DDSException

                raise DDSException(ret, f'Occurred while publishing on {self.topic}')
        subs = self._local_subs
        if subs or self._history is not None:
            stamp = now_ns()
            if self._history is not None:
                if data is None:
                    data = self._encode(msg)
                self._history.append((stamp, data))
            for sub in subs:
                if sub.raw:
                    if data is None:
                        data = self._encode(msg)
                    sub._push(stamp, data)
                elif data is msg:  # published as bytes
                    sub._push(stamp, self._decode(data))
                else:
                    sub._push(stamp, copy_message(msg))

    def get_subscription_count(self):
        if self._writer is None:
            return 0
        return self._writer.get_publication_matched_status().current_count + len(self._local_subs)

    def wait_for_all_acked(self, timeout=Duration(seconds=-1)):
        ns = timeout.nanoseconds
        try:
            self._writer.wait_for_acks(ns if ns >= 0 else 2**63 - 1)
            return True
        except Exception:
            return False

    def assert_liveliness(self):
        pass

    @property
    def handle(self):
        return self

    def destroy(self):
        w, self._writer, self._ref = self._writer, None, None
        if w is not None:
            self._node._participant.local.remove_publisher(self)
            self._node._participant.delete('writer', w, self._node)


class Subscription:
    _kind = 's'  # the executor's dispatch kind

    def __init__(self, node, msg_type, topic, callback, qos_profile, reader, condition, raw=False):
        self._node = node
        self.msg_type = msg_type
        self._decode = msg_type._cdr_decode
        self.topic = topic
        self.callback = callback
        self.qos_profile = qos_profile
        self._reader = reader
        self._ref = reader._ref
        self._condition = condition
        self.raw = raw
        # (source timestamp ns, message or, raw, CDR bytes) from this Context, each its own
        self._local = new_queue(qos_profile)

    @property
    def topic_name(self):
        return self.topic

    def get_publisher_count(self):
        if self._reader is None:
            return 0
        return (
            self._reader.get_subscription_matched_status().current_count
            + self._node._participant.local.publisher_count(self)
        )

    @property
    def handle(self):
        return self

    def _push(self, stamp, data):
        """Queue a sample from a publisher of this Context (intraprocess.LocalBus) as delivered."""
        self._local.append((stamp, data))
        ex = self._node._executor
        if ex is not None:
            ex._local_ready(self)

    def destroy(self):
        r, self._reader, self._ref = self._reader, None, None
        c, self._condition = self._condition, None
        if r is not None:
            self._node._participant.local.remove_subscription(self)
            self._local.clear()
            self._node._participant.delete('reader', r, self._node, condition=c)


class Timer:
    """rclpy.timer.Timer: fires on its clock (ROS time follows /clock when use_sim_time)."""

    def __init__(
        self, callback, callback_group, timer_period_ns, clock, *, context=None, autostart=True
    ):
        self._clock = clock
        self.callback = callback
        self.callback_group = callback_group
        self._period_ns = int(timer_period_ns)
        self._canceled = not autostart
        self._last_call_ns = clock._now_ns()
        self._next_ns = self._last_call_ns + self._period_ns
        self._wakers = []
        self._executor_wake = None

    @property
    def clock(self):
        return self._clock

    @property
    def timer_period_ns(self):
        return self._period_ns

    @timer_period_ns.setter
    def timer_period_ns(self, value):
        self._period_ns = int(value)
        self.reset()

    @property
    def handle(self):
        return self

    def is_ready(self):
        return not self._canceled and self._clock._now_ns() >= self._next_ns

    def is_canceled(self):
        return self._canceled

    def cancel(self):
        self._canceled = True

    def reset(self):
        self._canceled = False
        self._last_call_ns = self._clock._now_ns()
        self._next_ns = self._last_call_ns + self._period_ns
        if self._executor_wake:
            self._executor_wake()

    def time_since_last_call(self):
        return self._clock._now_ns() - self._last_call_ns

    def time_until_next_call(self):
        if self._canceled:
            return None
        return self._next_ns - self._clock._now_ns()

    def _call_begin(self):
        """rcl_timer_call: advance the deadline, skipping missed periods."""
        now = self._clock._now_ns()
        self._last_call_ns = now
        nxt = self._next_ns + self._period_ns
        if nxt <= now and self._period_ns > 0:
            nxt = now + self._period_ns - ((now - self._next_ns) % self._period_ns)
        elif self._period_ns == 0:
            nxt = now
        self._next_ns = nxt

    def _on_clock_change(self, activated):
        if activated:
            self.reset()
        elif self._executor_wake:
            self._executor_wake()

    def destroy(self):
        self._canceled = True


class Node(GraphQueries):
    """rclpy.node.Node (Jazzy signature and semantics, the subset the graph uses)."""

    PARAM_REL_TOL = 1e-6

    def __init__(
        self,
        node_name,
        *,
        context=None,
        cli_args=None,
        namespace=None,
        use_global_arguments=True,
        enable_rosout=True,
        start_parameter_services=True,
        parameter_overrides=None,
        allow_undeclared_parameters=False,
        automatically_declare_parameters_from_overrides=False,
        enable_logger_service=False,
    ):
        self._context = get_default_context() if context is None else context
        if not self._context.ok():
            raise NotInitializedException('cannot create node')
        args = RosArguments()
        arg_sets = []  # global, then the node's: rclpy reads the overrides of each in turn
        if use_global_arguments and self._context.ros_arguments is not None:
            args.extend(self._context.ros_arguments)
            arg_sets.append(self._context.ros_arguments)
        if cli_args is not None:
            local, _rest = parse_ros_args(list(cli_args))
            args.extend(local)
            arg_sets.append(local)
            for name, lvl in local.log_levels:
                set_logger_level(name, lvl)
        self._args = args
        _validate_node_name(node_name)
        ns = namespace or ''
        orig_name = node_name
        for rnode, src, dst in args.remaps:
            if rnode not in (None, orig_name):
                continue
            if src in ('__node', '__name'):
                node_name = dst
            elif src == '__ns':
                ns = dst
        _validate_node_name(node_name)
        self._name = node_name
        self._namespace = _normalize_namespace(ns)
        self._fqn = self._namespace.rstrip('/') + '/' + self._name
        self._logger = RcutilsLogger(
            (self._namespace.strip('/').replace('/', '.') + '.' if self._namespace != '/' else '')
            + self._name
        )
        self._publishers, self._subscriptions, self._timers = [], [], []
        self._services, self._clients = [], []
        self._guards = []
        self._executor = None
        self._orphaned_work = []  # taken samples kept while the node is in no executor
        self._destroyed = False
        self._lock = threading.RLock()
        self._allow_undeclared = allow_undeclared_parameters
        self._parameters = {}
        self._descriptors = {}
        self._on_set_callbacks = []
        self._pre_set_callbacks = []
        self._post_set_callbacks = []
        self._parameter_overrides = self._collect_overrides(arg_sets)
        if parameter_overrides is not None:
            for p in parameter_overrides:
                if not isinstance(p, Parameter):
                    raise TypeError(
                        'parameter_overrides must be a list of rclpy.parameter.Parameter'
                    )
                self._parameter_overrides[p.name] = p
        self._participant = self._context.participant
        self._participant.node_event('created', self)
        self._parameter_event_publisher = self.create_publisher(
            ParameterEvent, '/parameter_events', _qos.qos_profile_parameter_events
        )
        # clock and time source (rclpy's TimeSource: use_sim_time -> ROS time follows /clock)
        self._clock = ROSClock()
        self._clock_sub = None
        if automatically_declare_parameters_from_overrides:
            self.declare_parameters(
                '',
                [
                    (name, p.value)
                    for name, p in self._parameter_overrides.items()
                    if name not in self._parameters
                ],
            )
        if not self.has_parameter(USE_SIM_TIME_NAME):
            self.declare_parameter(USE_SIM_TIME_NAME, False)
        self._apply_use_sim_time(self.get_parameter(USE_SIM_TIME_NAME))
        if start_parameter_services:
            from .parameter_service import ParameterService

            self._parameter_service = ParameterService(self)

    # --- names ------------------------------------------------------------------------
    def get_name(self):
        return self._name

    def get_namespace(self):
        return self._namespace

    def get_fully_qualified_name(self):
        return self._fqn

    @property
    def context(self):
        return self._context

    @property
    def executor(self):
        return self._executor

    @executor.setter
    def executor(self, new_executor):
        if new_executor is self._executor:
            return
        if self._executor is not None:
            self._executor.remove_node(self)
        if new_executor is not None:
            new_executor.add_node(self)
        self._executor = new_executor

    @property
    def handle(self):
        return self

    @property
    def publishers(self):
        return iter(self._publishers)

    @property
    def subscriptions(self):
        return iter(self._subscriptions)

    @property
    def timers(self):
        return iter(self._timers)

    @property
    def guards(self):
        return iter(self._guards)

    @property
    def clients(self):
        return iter(self._clients)

    @property
    def services(self):
        return iter(self._services)

    @property
    def waitables(self):
        return iter(())

    def get_logger(self):
        return self._logger

    def get_clock(self):
        return self._clock

    def resolve_topic_name(self, topic, *, only_expand=False):
        if not topic:
            raise InvalidTopicNameException(topic, 'topic name must not be empty', 0)
        if topic.startswith('~'):
            name = self._fqn + topic[1:]
        elif topic.startswith('/'):
            name = topic
        else:
            name = self._namespace.rstrip('/') + '/' + topic
        name = name.replace('{node}', self._name).replace('{ns}', self._namespace.rstrip('/'))
        if name.endswith('/') or '//' in name:
            raise InvalidTopicNameException(
                topic, "topic name must not end with '/' or contain '//'", max(0, len(topic) - 1)
            )
        for tok in name.split('/')[1:]:
            if not _NAME_RE.match(tok):
                raise InvalidTopicNameException(
                    topic,
                    "topic name tokens must be alphanumerics or '_' and not start with a number",
                    max(0, topic.find(tok)),
                )
        if only_expand:
            return name
        for rnode, src, dst in self._args.remaps:
            if src.startswith('__') or rnode not in (None, self._name):
                continue
            try:
                if self.resolve_topic_name(src, only_expand=True) == name:
                    return self.resolve_topic_name(dst, only_expand=True)
            except InvalidTopicNameException:
                continue
        return name

    # --- entities -----------------------------------------------------------------------
    def _changed(self):
        ex = self._executor
        if ex is not None:
            ex._synced = False  # the executor re-reads this node's entities (Executor._sync)
            ex.wake()

    def _check_type(self, msg_type):
        if not hasattr(msg_type, '_cdr_encode'):
            raise TypeError(
                f'{msg_type!r} is not a message class of rclpy_cyclonedds.msgs '
                '(the embedded runtime only knows its own message classes)'
            )

    def create_publisher(
        self,
        msg_type,
        topic,
        qos_profile,
        *,
        callback_group=None,
        event_callbacks=None,
        qos_overriding_options=None,
        publisher_class=Publisher,
    ):
        self._check_type(msg_type)
        profile = _qos.as_profile(qos_profile)
        name = self.resolve_topic_name(topic)
        remote = RemoteMatches()
        writer = self._participant.writer(
            name,
            msg_type,
            _qos.to_dds_qos(profile, ignore_local=True),
            owner=self,
            listener=remote.listener(),
        )
        # a reader matched before the listener was attached (none can be: it is given at creation)
        remote.count = max(remote.count, writer.get_publication_matched_status().current_count)
        pub = publisher_class(self, msg_type, name, profile, writer, remote)
        with self._lock:
            self._publishers.append(pub)
        self._participant.local.add_publisher(pub)
        return pub

    def create_subscription(
        self,
        msg_type,
        topic,
        callback,
        qos_profile,
        *,
        callback_group=None,
        event_callbacks=None,
        qos_overriding_options=None,
        raw=False,
    ):
        self._check_type(msg_type)
        profile = _qos.as_profile(qos_profile)
        name = self.resolve_topic_name(topic)
        reader, cond = self._participant.reader(
            name, msg_type, _qos.to_dds_qos(profile, ignore_local=True), owner=self
        )
        sub = Subscription(self, msg_type, name, callback, profile, reader, cond, raw=bool(raw))
        with self._lock:
            self._subscriptions.append(sub)
        self._participant.local.add_subscription(sub)
        self._changed()
        return sub

    def create_timer(
        self, timer_period_sec, callback, callback_group=None, clock=None, autostart=True
    ):
        timer_period_nsec = int(float(timer_period_sec) * 1e9)
        clock = self._clock if clock is None else clock
        timer = Timer(
            callback,
            callback_group,
            timer_period_nsec,
            clock,
            context=self._context,
            autostart=autostart,
        )
        timer._executor_wake = self._wake_executor
        clock._listeners.append(self._wake_executor)
        with self._lock:
            self._timers.append(timer)
        self._changed()
        return timer

    def _wake_executor(self):
        ex = self._executor
        if ex is not None:
            ex.wake()

    def _service_endpoints(self, srv_type, srv_name, qos_profile, is_service):
        """
        Return (resolved name, profile, reader, read condition, writer) of a service or client.

        Return (resolved name, profile, reader, read condition, writer) of a service or client,
        with rmw_cyclonedds_cpp's ``serviceid=`` / ``clientid=`` USER_DATA on both endpoints.
        """
        for part in ('Request', 'Response'):
            self._check_type(getattr(srv_type, part, None))
        profile = _qos.as_profile(qos_profile)
        name = self.resolve_topic_name(srv_name)
        from cyclonedds.core import Policy, Qos

        from .service import csid_to_string

        key = 'serviceid' if is_service else 'clientid'
        user_data = Policy.Userdata(
            f'{key}={csid_to_string(self._participant.next_client_service_id())};'.encode()
        )
        dds_qos = Qos(*_qos.to_dds_qos(profile), user_data)
        req_topic, rep_topic = request_topic(name), reply_topic(name)
        request, response = (
            service_wire_type(srv_type.Request),
            service_wire_type(srv_type.Response),
        )
        if is_service:
            reader, cond = self._participant.reader(
                name, request, dds_qos, owner=self, dds_topic=req_topic
            )
            writer = self._participant.writer(
                name, response, dds_qos, owner=self, dds_topic=rep_topic
            )
        else:
            writer = self._participant.writer(
                name, request, dds_qos, owner=self, dds_topic=req_topic
            )
            reader, cond = self._participant.reader(
                name, response, dds_qos, owner=self, dds_topic=rep_topic
            )
        return name, profile, reader, cond, writer

    def create_service(
        self,
        srv_type,
        srv_name,
        callback,
        *,
        qos_profile=_qos.qos_profile_services_default,
        callback_group=None,
    ):
        name, profile, reader, cond, writer = self._service_endpoints(
            srv_type, srv_name, qos_profile, True
        )
        service = Service(self, srv_type, srv_name, callback, profile, reader, cond, writer, name)
        with self._lock:
            self._services.append(service)
        self._changed()
        return service

    def create_client(
        self,
        srv_type,
        srv_name,
        *,
        qos_profile=_qos.qos_profile_services_default,
        callback_group=None,
    ):
        name, profile, reader, cond, writer = self._service_endpoints(
            srv_type, srv_name, qos_profile, False
        )
        client = Client(self, srv_type, srv_name, profile, reader, cond, writer, name)
        with self._lock:
            self._clients.append(client)
        self._changed()
        return client

    def _destroy_endpoints(self, entity, entities):
        with self._lock:
            if entity not in entities:
                return False
            entities.remove(entity)
        self._orphaned_work = [w for w in self._orphaned_work if w[1] is not entity]
        self._changed()
        ex = self._executor
        if ex is not None:
            ex._forget(entity)
        entity.destroy()
        return True

    def destroy_service(self, service):
        return self._destroy_endpoints(service, self._services)

    def destroy_client(self, client):
        return self._destroy_endpoints(client, self._clients)

    def create_guard_condition(self, callback, callback_group=None):
        raise NotImplementedError('guard conditions are not supported by the embedded runtime')

    def destroy_publisher(self, publisher):
        with self._lock:
            if publisher in self._publishers:
                self._publishers.remove(publisher)
                publisher.destroy()
                return True
        return False

    def destroy_subscription(self, subscription):
        with self._lock:
            if subscription in self._subscriptions:
                self._subscriptions.remove(subscription)
                removed = True
            else:
                removed = False
        if removed:
            self._orphaned_work = [w for w in self._orphaned_work if w[1] is not subscription]
            self._changed()
            ex = self._executor
            if ex is not None:
                ex._forget(subscription)
            subscription.destroy()
        return removed

    def destroy_timer(self, timer):
        with self._lock:
            if timer in self._timers:
                self._timers.remove(timer)
                timer.destroy()
                try:
                    timer.clock._listeners.remove(self._wake_executor)
                except ValueError:
                    pass
                self._changed()
                return True
        return False

    def destroy_node(self):
        if self._destroyed:
            return
        self._destroyed = True
        ex = self._executor
        if ex is not None:
            ex.remove_node(self)
        for s in list(self._subscriptions):
            self.destroy_subscription(s)
        for p in list(self._publishers):
            self.destroy_publisher(p)
        for t in list(self._timers):
            self.destroy_timer(t)
        for service in list(self._services):
            self.destroy_service(service)
        for client in list(self._clients):
            self.destroy_client(client)
        if self._participant.dp is not None:
            self._participant.node_event('destroyed', self)

    # --- parameters -----------------------------------------------------------------------
    def _collect_overrides(self, arg_sets):
        """
        Rclpy's parameter overrides.

        Each set of arguments' --params-file and -p entries as rcl collects them
        (ros_param_file.ParamOverrides), the later set overriding.
        """
        from ros_param_file import ParamFileError, ParamOverrides

        out = {}
        for args in arg_sets:
            overrides = ParamOverrides()
            for entry in args.params:
                if entry[0] == 'f':
                    path = entry[1]
                    try:
                        overrides.add_file(path)
                    except ParamFileError as exc:
                        raise RCLError(
                            f"Couldn't parse params file: '--params-file {path}'. Error: {exc}"
                        ) from None
                else:
                    _, node, name, value = entry
                    overrides.add('/**' if node is None else node, {name: value})
            for name, value in overrides.for_node(self._fqn).items():
                out[name] = Parameter(name, value=to_parameter_value(value, name))
        return out

    def declare_parameter(self, name, value=None, descriptor=None, ignore_override=False):
        if value is None and descriptor is None:
            args = (name,)
        else:
            descriptor = ParameterDescriptor() if descriptor is None else descriptor
            args = (name, value, descriptor)
        return self.declare_parameters('', [args], ignore_override)[0]

    def declare_parameters(self, namespace, parameters, ignore_override=False):
        parameter_list = []
        descriptors = {}
        for index, parameter_tuple in enumerate(parameters):
            if len(parameter_tuple) < 1 or len(parameter_tuple) > 3:
                raise TypeError(
                    'Invalid parameter tuple length at index {index} in parameters list: '
                    '{parameter_tuple}; expecting length between 1 and 3'.format_map(locals())
                )
            value = None
            param_type = None
            descriptor = ParameterDescriptor()
            name = parameter_tuple[0]
            if not isinstance(name, str):
                raise TypeError(
                    'First element {name} at index {index} in parameters list '
                    'is not a str.'.format_map(locals())
                )
            if namespace:
                name = f'{namespace}.{name}'
            if len(parameter_tuple) == 1:
                self._logger.warning(
                    f"when declaring parameter named '{name}', declaring a parameter only "
                    'providing its name '
                    'is deprecated. You have to either:\n\t- Pass a name and a default value '
                    'different to '
                    '"PARAMETER_NOT_SET" (and optionally a descriptor).\n\t- Pass a name and a '
                    'parameter type.\n'
                    '\t- Pass a name and a descriptor with `dynamic_typing=True'
                )
                descriptor.dynamic_typing = True
            if len(parameter_tuple) > 1:
                second_arg = parameter_tuple[1]
                if isinstance(second_arg, Parameter.Type):
                    if second_arg == Parameter.Type.NOT_SET:
                        raise ValueError(
                            f'Cannot declare parameter {{{name}}} as statically typed of type '
                            'NOT_SET'
                        )
                    param_type = second_arg
                else:
                    value = second_arg
                if len(parameter_tuple) > 2:
                    descriptor = parameter_tuple[2]
                    if not isinstance(descriptor, ParameterDescriptor):
                        raise TypeError(
                            'Third element {descriptor} at index {index} in parameters list '
                            'is not a ParameterDescriptor.'.format_map(locals())
                        )
            if not ignore_override and name in self._parameter_overrides:
                value = self._parameter_overrides[name].value
            if value is None and param_type is None and not descriptor.dynamic_typing:
                raise ValueError(
                    f"Cannot declare parameter '{name}' without a value, a type or "
                    'dynamic_typing=True'
                )
            if not descriptor.dynamic_typing:
                if param_type is None:
                    # the declared type comes from the default value, as in rclpy
                    default = parameter_tuple[1] if len(parameter_tuple) > 1 else None
                    param_type = Parameter.Type.from_parameter_value(
                        default if default is not None else value
                    )
                descriptor.type = param_type.value
            else:
                descriptor.type = Parameter.Type.from_parameter_value(value).value
            descriptor.name = name
            parameter_list.append(
                Parameter(name, value=value)
                if value is not None
                else _Uninitialized(name, param_type)
            )
            descriptors[name] = descriptor

        already = [p.name for p in parameter_list if p.name in self._parameters]
        if already:
            raise ParameterAlreadyDeclaredException(already)
        for p in parameter_list:
            d = descriptors[p.name]
            if isinstance(p, _Uninitialized):
                continue
            if not d.dynamic_typing and d.type != p.type_.value:
                raise InvalidParameterTypeException(p, Parameter.Type(d.type).name)
            reason = self._check_range(p, d)
            if reason:
                raise InvalidParameterValueException(p.name, p.value, reason)
        initialized = [p for p in parameter_list if not isinstance(p, _Uninitialized)]
        result = self._call_set_callbacks(initialized)
        if not result.successful:
            raise InvalidParameterValueException(
                initialized[0].name if initialized else '',
                initialized[0].value if initialized else None,
                result.reason,
            )
        for p in parameter_list:
            self._descriptors[p.name] = descriptors[p.name]
            self._parameters[p.name] = p
        self._publish_parameter_event(new=initialized)
        for cb in self._post_set_callbacks:
            cb(initialized)
        return [self._parameters[p.name] for p in parameter_list]

    def _check_range(self, p, d):
        """
        Return the reason ``p`` is outside ``d``'s range or off its step (None if it is not).

        Return the reason ``p`` is outside ``d``'s range or off its step (None if it is not), as
        rclpy's _apply_integer_range / _apply_floating_point_range decide it.
        """
        if d.floating_point_range and p.type_ == Parameter.Type.DOUBLE:
            r = d.floating_point_range[0]
            lo, hi = min(r.from_value, r.to_value), max(r.from_value, r.to_value)
            if math.isclose(p.value, lo, rel_tol=self.PARAM_REL_TOL) or math.isclose(
                p.value, hi, rel_tol=self.PARAM_REL_TOL
            ):
                return None
            if not lo < p.value < hi:
                return f'Parameter {p.name} out of range Min: {lo}, Max: {hi}, value: {p.value}'
            if r.step != 0.0 and not math.isclose(
                lo + round((p.value - lo) / r.step) * r.step, p.value, rel_tol=self.PARAM_REL_TOL
            ):
                return (
                    f'The parameter value for {p.name} is not close enough to a valid step. '
                    f'Min: {lo}, max: {hi}, value: {p.value}, step: {r.step}'
                )
        if d.integer_range and p.type_ == Parameter.Type.INTEGER:
            r = d.integer_range[0]
            lo, hi = min(r.from_value, r.to_value), max(r.from_value, r.to_value)
            if p.value in (lo, hi):
                return None
            if not lo < p.value < hi:
                return f'Parameter {p.name} out of range. Min: {lo}, Max: {hi}, value: {p.value}'
            if r.step != 0 and (p.value - lo) % r.step != 0:
                return (
                    f'The parameter value for {p.name} is not a valid step. '
                    f'Min: {lo}, max: {hi}, value: {p.value}, step: {r.step}'
                )
        return None

    def _publish_parameter_event(self, new=(), changed=(), deleted=()):
        """Rclpy's ParameterEvent for declared / set / undeclared parameters."""
        if not (new or changed or deleted):
            return
        event = ParameterEvent(stamp=self._clock.now().to_msg(), node=self._fqn)
        event.new_parameters = [p.to_parameter_msg() for p in new]
        event.changed_parameters = [p.to_parameter_msg() for p in changed]
        event.deleted_parameters = [p.to_parameter_msg() for p in deleted]
        self._parameter_event_publisher.publish(event)

    def _call_set_callbacks(self, parameter_list):
        for cb in self._on_set_callbacks:
            result = cb(parameter_list)
            if not isinstance(result, SetParametersResult) or not result.successful:
                return (
                    result
                    if isinstance(result, SetParametersResult)
                    else SetParametersResult(
                        successful=False,
                        reason='on_set_parameters callback returned no SetParametersResult',
                    )
                )
        return SetParametersResult(successful=True)

    def undeclare_parameter(self, name):
        if self.has_parameter(name):
            if self._descriptors[name].read_only:
                raise ParameterImmutableException(name)
            deleted = self._parameters.pop(name)
            del self._descriptors[name]
            if not isinstance(deleted, _Uninitialized):
                self._publish_parameter_event(deleted=[deleted])
        else:
            raise ParameterNotDeclaredException(name)

    def has_parameter(self, name):
        return name in self._parameters

    def get_parameter_type(self, name):
        """Rclpy (Jazzy): the type's value (an int) of a declared parameter."""
        if self.has_parameter(name):
            return self._parameters[name].type_.value
        if self._allow_undeclared:
            return Parameter.Type.NOT_SET
        raise ParameterNotDeclaredException(name)

    def list_parameters(self, prefixes, depth):
        """
        List the parameters under ``prefixes`` as rclpy does.

        Names (and their prefixes) under ``prefixes`` down to ``depth`` separators (0 =
        all).
        """
        if not isinstance(prefixes, list):
            raise TypeError('The prefixes argument must be a list')
        if not all(isinstance(prefix, str) for prefix in prefixes):
            raise TypeError('All prefixes must be instances of type str')
        if not isinstance(depth, int):
            raise TypeError('The depth must be instance of type int')
        if depth < 0:
            raise ValueError('The depth must be greater than or equal to zero')
        result = ListParametersResult()
        recursive = not prefixes and depth == 0

        def shallow(name):
            return name.count('.') < depth

        for name in self._parameters:
            if not recursive and not (not prefixes and shallow(name)):
                if not any(
                    name == prefix
                    or (
                        name.startswith(prefix + '.')
                        and (depth == 0 or shallow(name[len(prefix) + 1:]))
                    )
                    for prefix in prefixes
                ):
                    continue
            result.names.append(name)
            last = name.rfind('.')
            if last != -1 and name[:last] not in result.prefixes:
                result.prefixes.append(name[:last])
        return result

    def get_parameter_types(self, names):
        return [
            self._parameters[n].type_ if n in self._parameters else Parameter.Type.NOT_SET
            for n in names
        ]

    def get_parameters(self, names):
        if not all(isinstance(n, str) for n in names):
            raise TypeError('All names must be instances of type str')
        return [self.get_parameter(n) for n in names]

    def get_parameter(self, name):
        if name in self._parameters:
            p = self._parameters[name]
            if isinstance(p, _Uninitialized):
                raise ParameterUninitializedException(name)
            return p
        if self._allow_undeclared:
            return Parameter(name, Parameter.Type.NOT_SET, None)
        raise ParameterNotDeclaredException(name)

    def get_parameter_or(self, name, alternative_value=None):
        if alternative_value is None:
            alternative_value = Parameter(name, Parameter.Type.NOT_SET)
        p = self._parameters.get(name)
        if p is None or isinstance(p, _Uninitialized):
            return alternative_value
        return p

    def get_parameters_by_prefix(self, prefix):
        pre = prefix + '.' if prefix else ''
        return {
            k[len(pre):]: v
            for k, v in self._parameters.items()
            if k.startswith(pre) and not isinstance(v, _Uninitialized)
        }

    def describe_parameter(self, name):
        try:
            return self._descriptors[name]
        except KeyError:
            if self._allow_undeclared:
                return ParameterDescriptor()
            raise ParameterNotDeclaredException(name) from None

    def describe_parameters(self, names):
        return [self.describe_parameter(n) for n in names]

    def set_parameters(self, parameter_list):
        return [self.set_parameters_atomically([p]) for p in parameter_list]

    def set_parameters_atomically(self, parameter_list):
        for p in parameter_list:
            if p.name not in self._parameters and not self._allow_undeclared:
                raise ParameterNotDeclaredException(p.name)
        for cb in self._pre_set_callbacks:
            parameter_list = cb(parameter_list)
        for p in parameter_list:
            d = self._descriptors.get(p.name)
            if d is None:
                continue
            if d.read_only:
                return SetParametersResult(
                    successful=False,
                    reason='Trying to set a read-only parameter: {}.'.format(p.name),
                )
            if (
                not d.dynamic_typing
                and p.type_ != Parameter.Type.NOT_SET
                and d.type != p.type_.value
            ):
                return SetParametersResult(
                    successful=False,
                    reason=f"Wrong parameter type, expected '{Parameter.Type(d.type)}' got "
                    f"'{p.type_}'",
                )
            reason = self._check_range(p, d)
            if reason:
                return SetParametersResult(successful=False, reason=reason)
        result = self._call_set_callbacks(parameter_list)
        if not result.successful:
            return result
        new, changed, deleted = [], [], []
        for p in parameter_list:
            if p.type_ == Parameter.Type.NOT_SET:
                if self._parameters.pop(p.name, None) is not None:
                    deleted.append(p)
                self._descriptors.pop(p.name, None)
                continue
            (changed if p.name in self._parameters else new).append(p)
            if p.name not in self._descriptors:
                self._descriptors[p.name] = ParameterDescriptor(name=p.name, type=p.type_.value)
            self._parameters[p.name] = p
            if p.name == USE_SIM_TIME_NAME:
                self._apply_use_sim_time(p)
        self._publish_parameter_event(new, changed, deleted)
        for cb in self._post_set_callbacks:
            cb(parameter_list)
        return result

    def add_on_set_parameters_callback(self, callback):
        self._on_set_callbacks.insert(0, callback)
        return callback

    def remove_on_set_parameters_callback(self, callback):
        self._on_set_callbacks.remove(callback)

    def add_pre_set_parameters_callback(self, callback):
        self._pre_set_callbacks.insert(0, callback)
        return callback

    def add_post_set_parameters_callback(self, callback):
        self._post_set_callbacks.insert(0, callback)
        return callback

    # --- time source ----------------------------------------------------------------------
    def _apply_use_sim_time(self, param):
        if param.type_ != Parameter.Type.BOOL:
            self._logger.error(
                "Invalid type for parameter 'use_sim_time' {!r} should be bool".format(param.type_)
            )
            return
        active = bool(param.value)
        if active and self._clock_sub is None:
            from .msgs import rosgraph_msgs
            from .qos import QoSProfile, ReliabilityPolicy

            self._clock_sub = self.create_subscription(
                rosgraph_msgs.Clock,
                '/clock',
                self._on_clock,
                QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT),
            )
        elif not active and self._clock_sub is not None:
            self.destroy_subscription(self._clock_sub)
            self._clock_sub = None
        if self._clock.ros_time_is_active != active:
            self._clock._set_ros_time_is_active(active)
            for t in self._timers:
                if t.clock is self._clock:
                    t._on_clock_change(active)

    def _on_clock(self, msg):
        from .time import Time

        self._clock.set_ros_time_override(Time.from_msg(msg.clock, clock_type=ClockType.ROS_TIME))


class _Uninitialized(Parameter):
    """A statically typed parameter declared without a value (get_parameter raises)."""

    def __init__(self, name, type_):
        self._name, self._type_, self._value = name, type_, None
