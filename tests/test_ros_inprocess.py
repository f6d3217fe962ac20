"""
rov_msgs_py.ros in one process.

pub/sub through one executor, timers, sim time, transient local, isolation of contexts/domains, bad
input.
"""

import operator

import pytest
from rov_msgs_py import convert, msg, qos, ros

embedded_only = pytest.mark.skipif(ros.BACKEND != 'dds', reason='checks the embedded runtime')


def test_two_nodes_exchange_odometry_and_arrays(context, spin_until):
    a = ros.create_node('producer', context=context)
    b = ros.create_node('consumer', context=context)
    odoms, arrays = [], []
    b.create_subscription(msg.Odometry, '/rov/odom', odoms.append, qos.sensor_qos(lockstep=True))
    b.create_subscription(
        msg.Float64MultiArray, 'rov/residual', arrays.append, 10
    )  # relative name
    p_odom = a.create_publisher(msg.Odometry, '/rov/odom', qos.sensor_qos(lockstep=True))
    p_arr = a.create_publisher(msg.Float64MultiArray, '/rov/residual', qos.COMMAND_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(a)
    ex.add_node(b)
    for i in range(5):
        p_odom.publish(convert.state_to_odometry(0.1 * i, [float(i), 2.0, 0.5], [0.1, 0.2, 0.3]))
        p_arr.publish(convert.array_msg([float(i), 1.0], labels=['k', 'one']))
    assert spin_until(ex, lambda: len(odoms) == 5 and len(arrays) == 5)
    assert [convert.odometry_to_state(m)[1][0] for m in odoms] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert [convert.array_values(m, 2)[0] for m in arrays] == [0.0, 1.0, 2.0, 3.0, 4.0]
    assert isinstance(odoms[0], msg.Odometry) and odoms[0].child_frame_id == 'base_link'
    assert arrays[0].layout.dim[0].label == 'k,one'
    assert p_odom.get_subscription_count() == 1
    ex.shutdown()
    a.destroy_node()
    b.destroy_node()


def _interleaved_on_two_topics(context, spin_until):
    """Publish 0..5 alternately on 'b' and 'a' before spinning; the (topic, data) seen."""
    n = ros.create_node('order', context=context)
    seen = []
    n.create_subscription(msg.String, 'a', lambda m: seen.append(('a', m.data)), 10)
    n.create_subscription(msg.String, 'b', lambda m: seen.append(('b', m.data)), 10)
    pa = n.create_publisher(msg.String, 'a', 10)
    pb = n.create_publisher(msg.String, 'b', 10)
    for i in range(6):
        (pa if i % 2 else pb).publish(msg.String(data=str(i)))
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(n)
    assert spin_until(ex, lambda: len(seen) == 6)
    return seen


def test_every_sample_once_and_in_order_per_topic(context, spin_until):
    # rclpy takes one ready subscription after another (in the node's order), so the order
    # across topics is not arrival order there; per topic it is
    seen = _interleaved_on_two_topics(context, spin_until)
    assert [d for t, d in seen if t == 'a'] == ['1', '3', '5']
    assert [d for t, d in seen if t == 'b'] == ['0', '2', '4']


@embedded_only
def test_embedded_executor_runs_callbacks_in_arrival_order_across_topics(context, spin_until):
    seen = _interleaved_on_two_topics(context, spin_until)
    assert seen == [('a' if i % 2 else 'b', str(i)) for i in range(6)]


def test_wall_timer_and_spin_until_future_complete(context):
    n = ros.create_node('timer', context=context)
    fut = ros.task.Future()
    ticks = []

    def tick():
        ticks.append(n.get_clock().now())
        if len(ticks) == 3:
            fut.set_result(len(ticks))

    t = n.create_timer(0.02, tick)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(n)
    ex.spin_until_future_complete(fut, timeout_sec=5.0)
    assert fut.done() and fut.result() == 3
    assert (ticks[2] - ticks[0]).nanoseconds >= 0.03e9
    t.cancel()
    assert t.is_canceled()


def test_sim_time_timer_fires_from_clock_only(context, spin_until, spin_for):
    sim = ros.create_node(
        'sim', context=context, parameter_overrides=[ros.Parameter('use_sim_time', value=True)]
    )
    driver = ros.create_node('clock_driver', context=context)
    assert sim.get_parameter('use_sim_time').value is True
    assert sim.get_clock().ros_time_is_active
    fired = []
    sim.create_timer(0.1, lambda: fired.append(sim.get_clock().now().nanoseconds))
    clock_pub = driver.create_publisher(msg.Clock, '/clock', qos.CLOCK_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(sim)
    ex.add_node(driver)
    spin_for(ex, 0.3)  # 0.3 s of wall time, no /clock: no tick
    assert fired == []

    def publish_clock(t):
        clock_pub.publish(msg.Clock(clock=convert.sec_to_stamp(t)))

    publish_clock(0.05)
    assert spin_until(ex, lambda: sim.get_clock().now().nanoseconds == 50_000_000)
    assert fired == []
    publish_clock(0.1)
    assert spin_until(ex, lambda: len(fired) == 1)
    assert fired == [100_000_000]
    publish_clock(1.0)  # a jump fires once (missed periods are skipped)
    assert spin_until(ex, lambda: len(fired) == 2)
    publish_clock(1.05)
    assert spin_until(ex, lambda: sim.get_clock().now().nanoseconds == 1_050_000_000)
    spin_for(ex, 0.05)
    assert len(fired) == 2
    publish_clock(1.1)
    assert spin_until(ex, lambda: len(fired) == 3)


def test_transient_local_reaches_late_subscriber(context, spin_until):
    pub_node = ros.create_node('supervisor', context=context)
    pub = pub_node.create_publisher(msg.Float64MultiArray, '/rov/fdd/w_hat', qos.LATCHED_QOS)
    pub.publish(convert.array_msg([1.0, 0.5, 1.0, 1.0]))
    pub.publish(convert.array_msg([1.0, 0.25, 1.0, 1.0]))  # keep last 1: only this one
    late = ros.create_node('late', context=context)
    got = []
    late.create_subscription(msg.Float64MultiArray, '/rov/fdd/w_hat', got.append, qos.LATCHED_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(late)
    assert spin_until(ex, lambda: len(got) == 1)
    assert list(got[0].data) == [1.0, 0.25, 1.0, 1.0]


def test_two_domains_do_not_see_each_other(make_context, ros_domain, spin_until, spin_for):
    ctx_a = make_context()  # this test's domain
    ctx_b = make_context(domain_id=(ros_domain % 230) + 1)  # a neighbour domain
    assert ctx_a.get_domain_id() != ctx_b.get_domain_id()
    a = ros.create_node('a', context=ctx_a)
    a2 = ros.create_node('a2', context=ctx_a)
    b = ros.create_node('b', context=ctx_b)
    same, other = [], []
    a2.create_subscription(msg.String, '/chatter', same.append, 10)
    b.create_subscription(msg.String, '/chatter', other.append, 10)
    pub = a.create_publisher(msg.String, '/chatter', 10)
    ex_a = ros.executors.SingleThreadedExecutor(context=ctx_a)
    ex_a.add_node(a2)
    ex_b = ros.executors.SingleThreadedExecutor(context=ctx_b)
    ex_b.add_node(b)
    for i in range(3):
        pub.publish(msg.String(data=f'hello {i}'))
    assert spin_until(ex_a, lambda: len(same) == 3)
    spin_for(ex_b, 0.3)
    assert other == []
    assert pub.get_subscription_count() == 1


def test_two_contexts_same_domain_are_separate_participants(make_context, spin_until):
    # as with rclpy: two contexts on one domain are two participants that DO talk over DDS
    c1, c2 = make_context(), make_context()
    n1, n2 = ros.create_node('n1', context=c1), ros.create_node('n2', context=c2)
    got = []
    n2.create_subscription(msg.String, 'x', got.append, 10)
    pub = n1.create_publisher(msg.String, 'x', 10)
    ex = ros.executors.SingleThreadedExecutor(context=c2)
    ex.add_node(n2)
    assert spin_until(ex, lambda: pub.get_subscription_count() == 1)
    pub.publish(msg.String(data='across'))
    assert spin_until(ex, lambda: got)
    assert got[0].data == 'across'


def test_publishing_wrong_type_raises_typeerror_naming_both(context):
    n = ros.create_node('wrong', context=context)
    pub = n.create_publisher(msg.Odometry, '/rov/odom', 10)
    with pytest.raises(TypeError) as exc:
        pub.publish(msg.Float64MultiArray())
    text = str(exc.value)
    assert 'Odometry' in text and 'Float64MultiArray' in text


def test_depth_as_qos_and_bad_qos(context):
    n = ros.create_node('q', context=context)
    sub = n.create_subscription(msg.String, 's', lambda m: None, 7)
    assert sub.qos_profile.depth == 7
    with pytest.raises(TypeError):
        n.create_publisher(msg.String, 's', 'reliable')
    with pytest.raises(ros.qos.InvalidQoSProfileException):
        ros.QoSProfile()


def test_names_namespaces_and_topic_resolution(context):
    n = ros.create_node('ctl', namespace='rov', context=context)
    assert n.get_name() == 'ctl' and n.get_namespace() == '/rov'
    assert n.get_fully_qualified_name() == '/rov/ctl'
    assert n.create_publisher(msg.String, 'cmd', 1).topic_name == '/rov/cmd'
    assert n.create_publisher(msg.String, '~/diag', 1).topic_name == '/rov/ctl/diag'
    assert n.create_publisher(msg.String, '/abs', 1).topic_name == '/abs'
    with pytest.raises(ros.exceptions.InvalidNodeNameException):
        ros.create_node('bad-name', context=context)
    with pytest.raises(ros.exceptions.InvalidTopicNameException):
        n.create_publisher(msg.String, 'bad topic', 1)


def test_logger_format(context, capfd):
    n = ros.create_node('talker', context=context)
    n.get_logger().info('hello')
    for _ in range(3):
        n.get_logger().warn('once only', once=True)
    for _ in range(3):
        n.get_logger().info('throttled', throttle_duration_sec=10.0)
    err = capfd.readouterr().err.splitlines()
    assert len(err) == 3
    assert err[0].startswith('[INFO] [') and err[0].endswith('] [talker]: hello')
    stamp = err[0].split('] [')[1]
    sec, nsec = stamp.split('.')
    assert sec.isdigit() and len(nsec) == 9
    assert err[1].startswith('[WARN]') and err[1].endswith('once only')


def test_spin_raises_external_shutdown(make_context):
    import threading

    ctx = make_context()
    n = ros.create_node('spinner', context=ctx)
    ex = ros.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(n)
    threading.Timer(0.2, ctx.try_shutdown).start()
    with pytest.raises(ros.ExternalShutdownException):
        while True:
            ex.spin_once(timeout_sec=5.0)
    assert not ctx.ok()


def test_init_is_once_and_returns_none(ros_domain):
    ctx = ros.context.Context()
    assert ros.init(args=[], context=ctx) is None
    assert ros.ok(context=ctx)
    with pytest.raises(RuntimeError):
        ros.init(args=[], context=ctx)
    ros.shutdown(context=ctx)
    assert not ros.ok(context=ctx)
    ros.try_shutdown(context=ctx)
    with pytest.raises(RuntimeError):
        ros.shutdown(context=ctx)


def test_default_context_can_be_initialized_again_after_shutdown(ros_domain):
    ros.init(args=[])
    first = ros.get_default_context()
    try:
        ros.create_node('first').destroy_node()
    finally:
        ros.shutdown()
    assert not first.ok()
    ros.init(args=[])  # rclpy gives the default context a fresh start
    try:
        assert ros.ok() and ros.get_default_context() is not first
        node = ros.create_node('second')
        assert node.get_name() == 'second'
        node.destroy_node()
    finally:
        ros.try_shutdown()
    assert not ros.ok()
    ros.try_shutdown()  # nothing running: no error
    ros.init(args=[])
    ros.shutdown()
    with pytest.raises(RuntimeError):  # an explicit context is still initialized only once
        ros.init(args=[], context=first)


def test_duration_and_time_compare_with_other_types_like_rclpy():
    d = ros.Duration(seconds=1)
    assert (d == 1) is False and d != 1 and d != 'x' and d not in (1, None)
    assert d == ros.Duration(nanoseconds=10**9) and not d != ros.Duration(nanoseconds=10**9)
    assert ros.Duration(seconds=0.5) < d <= d and d > ros.Duration() and d >= d
    t = ros.Time(seconds=1)
    assert (t == 1) is False and t != 1.0 and t != d
    assert t < ros.Time(seconds=2) and t == ros.Time(nanoseconds=10**9)
    for op in (operator.lt, operator.le, operator.gt, operator.ge):
        with pytest.raises(TypeError):
            op(d, 1)
        with pytest.raises(TypeError):
            op(t, d)
    with pytest.raises(TypeError, match='clock types'):
        assert t == ros.Time(seconds=1, clock_type=ros.ClockType.ROS_TIME)


def test_module_spin_once_loses_no_messages(context):
    # rclpy.spin_once(node) adds the node to the global executor and removes it again each call
    n = ros.create_node('burst', context=context)
    got = []
    n.create_subscription(msg.String, 'burst', got.append, 50)
    pub = n.create_publisher(msg.String, 'burst', 50)
    for i in range(20):
        pub.publish(msg.String(data=str(i)))
    ex = ros.executors.SingleThreadedExecutor(context=context)
    for _ in range(200):
        if len(got) == 20:
            break
        ex.add_node(n)
        ex.spin_once(timeout_sec=0.5)
        ex.remove_node(n)
    assert [m.data for m in got] == [str(i) for i in range(20)]


def test_node_moves_between_executors(context, spin_until):
    n = ros.create_node('mover', context=context)
    got = []
    n.create_subscription(msg.String, 'm', got.append, 10)
    pub = n.create_publisher(msg.String, 'm', 10)
    ex1 = ros.executors.SingleThreadedExecutor(context=context)
    ex2 = ros.executors.MultiThreadedExecutor(context=context)
    ex1.add_node(n)
    ex2.add_node(n)  # as rclpy: the node leaves ex1
    assert n.executor is ex2 and ex1.get_nodes() == [] and ex2.get_nodes() == [n]
    pub.publish(msg.String(data='x'))
    assert spin_until(ex2, lambda: got)


def test_use_sim_time_from_ros_args_and_at_runtime(context, spin_until):
    sim = ros.create_node(
        'argsim', context=context, cli_args=['--ros-args', '-p', 'use_sim_time:=true']
    )
    assert sim.get_clock().ros_time_is_active and sim.get_clock().now().nanoseconds == 0
    wall = ros.create_node('wallnode', context=context)
    assert not wall.get_clock().ros_time_is_active
    assert wall.set_parameters([ros.Parameter('use_sim_time', value=True)])[0].successful
    assert wall.get_clock().ros_time_is_active
    pub = sim.create_publisher(msg.Clock, '/clock', qos.CLOCK_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(sim)
    ex.add_node(wall)
    pub.publish(msg.Clock(clock=msg.Time(sec=12, nanosec=5)))
    assert spin_until(
        ex,
        lambda: (
            wall.get_clock().now().nanoseconds == 12_000_000_005
            and sim.get_clock().now().nanoseconds == 12_000_000_005
        ),
    )
    assert wall.set_parameters([ros.Parameter('use_sim_time', value=False)])[0].successful
    assert abs(wall.get_clock().now().nanoseconds / 1e9 - __import__('time').time()) < 5
    with pytest.raises(ros.InvalidParameterTypeException):
        ros.create_node(
            'badsim', context=context, cli_args=['--ros-args', '-p', 'use_sim_time:=1']
        )


def test_executor_spin_in_thread_and_shutdown(context, spin_until):
    import threading

    n = ros.create_node('threaded', context=context)
    got = []
    n.create_subscription(msg.String, 't', got.append, 10)
    pub = n.create_publisher(msg.String, 't', 10)
    ex = ros.executors.MultiThreadedExecutor(num_threads=2, context=context)
    ex.add_node(n)
    th = threading.Thread(target=ex.spin, daemon=True)
    th.start()
    pub.publish(msg.String(data='from main'))
    end = __import__('time').monotonic() + 5
    while not got and __import__('time').monotonic() < end:
        th.join(0.01)
    assert got and got[0].data == 'from main'
    assert ex.shutdown()
    th.join(5)
    assert not th.is_alive()


def test_graph_counts(context, spin_until):
    n = ros.create_node('graph', context=context)
    assert n.count_publishers('/g') == 0 and n.count_subscribers('g') == 0
    p1 = n.create_publisher(msg.String, '/g', 1)
    n.create_publisher(msg.String, 'g', 1)
    n.create_subscription(msg.String, '/g', lambda m: None, 1)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(n)
    assert spin_until(ex, lambda: n.count_publishers('/g') == 2 and n.count_subscribers('/g') == 1)
    n.destroy_publisher(p1)
    assert spin_until(ex, lambda: n.count_publishers('/g') == 1)


@embedded_only
def test_dds_hooks_see_nodes_and_endpoints(context):
    from rclpy_cyclonedds import dds

    events = []

    def qos_hook(kind, topic, msg_type, dds_qos):
        events.append(('qos', kind, topic))
        return dds_qos

    def ep_hook(event, kind, participant, topic, msg_type, entity, owner):
        events.append((event, kind, topic, msg_type._ROSIDL_NAME, owner.get_name()))

    def node_hook(event, participant, node):
        events.append((event, 'node', node.get_fully_qualified_name()))

    dds.QOS_HOOKS.append(qos_hook)
    dds.ENDPOINT_HOOKS.append(ep_hook)
    dds.NODE_HOOKS.append(node_hook)
    try:
        n = ros.create_node('hooked', context=context)
        p = n.create_publisher(msg.String, 'out', 1)
        n.create_subscription(msg.Bool, 'in', lambda m: None, 1)
        n.destroy_publisher(p)
        n.destroy_node()
    finally:
        dds.QOS_HOOKS.remove(qos_hook)
        dds.ENDPOINT_HOOKS.remove(ep_hook)
        dds.NODE_HOOKS.remove(node_hook)
    assert ('created', 'node', '/hooked') in events and ('destroyed', 'node', '/hooked') in events
    assert ('qos', 'writer', '/out') in events
    assert ('created', 'writer', '/out', 'std_msgs/msg/String', 'hooked') in events
    assert ('created', 'reader', '/in', 'std_msgs/msg/Bool', 'hooked') in events
    assert ('deleted', 'writer', '/out', 'std_msgs/msg/String', 'hooked') in events
    assert ('deleted', 'reader', '/in', 'std_msgs/msg/Bool', 'hooked') in events
