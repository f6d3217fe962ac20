"""
Services, clients and the parameter services through rov_msgs_py.ros.

Services, clients and the parameter services through rov_msgs_py.ros (both backends), the
embedded runtime's wire layout (dds backend), and interoperation with real rclpy (subprocesses
with ROV_ROS_BACKEND=rclpy and =dds; skipped where rclpy cannot be imported).
"""

import json
import os
import signal
import subprocess
import sys
import textwrap
import threading

import pytest
from rov_msgs_py import ros, srv

dds_only = pytest.mark.skipif(
    ros.BACKEND != 'dds', reason="checks the embedded runtime's wire layout"
)
requires_rclpy = pytest.mark.skipif(
    not ros._have_rclpy(), reason='needs rclpy (source ROS 2 Jazzy)'
)

# Read from ROS 2 Jazzy (/opt/ros/jazzy/share/<pkg>/srv/<T>.json); facts, not results of this code.
JAZZY_SERVICE_HASHES = {
    'std_srvs/srv/Trigger_Request': (
        'RIHS01_d010825374ce8918e72bfd826c82603e60f45419e932ea976f807b74a863a199'
    ),
    'std_srvs/srv/Trigger_Response': (
        'RIHS01_2d946c21e2fc3f1e9ca6986a8191d85fcc70097a8bb7771a053564bc47009cdf'
    ),
    'rcl_interfaces/srv/ListParameters_Request': (
        'RIHS01_a1b0b5d6b967a5b8ac5bc8563c3ea678f349e312a6a4967227c5a96bc5ce38df'
    ),
    'rcl_interfaces/srv/ListParameters_Response': (
        'RIHS01_31b937b82de3612426be79f231e386259f97e8dc843e3f2845288b4bfa296bdd'
    ),
    'rcl_interfaces/srv/SetParameters_Request': (
        'RIHS01_130d46386b7e84ea9ecf60608a4d83cbe5e5cb7c6cc5b712b7a4e3a6c254e932'
    ),
    'rcl_interfaces/srv/SetParameters_Response': (
        'RIHS01_7a0e8140a0b8d98308fa81a5403a766e610af29a239caf54b7553227906fc266'
    ),
    'rcl_interfaces/srv/DescribeParameters_Response': (
        'RIHS01_ad6747319613c6131589e062e095b469a46cc764f7d0f12a001a49e6cd893995'
    ),
}
WAIT_S = 10.0  # discovery on loopback takes well under a second; generous for a loaded machine


@pytest.fixture
def node(context):
    n = ros.create_node('srv_test', context=context)
    yield n
    n.destroy_node()


@pytest.fixture
def executor(context, node):
    ex = ros.SingleThreadedExecutor(context=context)
    ex.add_node(node)
    yield ex
    ex.shutdown()


def _call(executor, client, request):
    assert client.wait_for_service(timeout_sec=WAIT_S)
    future = client.call_async(request)
    executor.spin_until_future_complete(future, timeout_sec=WAIT_S)
    assert future.done()
    return future.result()


def test_a_client_calls_a_service_of_its_process(node, executor):
    seen = []

    def negate(request, response):
        seen.append(request.data)
        response.success = not request.data
        response.message = f'got {request.data}'
        return response

    node.create_service(srv.SetBool, 'negate', negate)
    client = node.create_client(srv.SetBool, 'negate')
    assert (client.srv_name, client.service_name) == ('negate', '/negate')
    response = _call(executor, client, srv.SetBool.Request(data=True))
    assert isinstance(response, srv.SetBool.Response)
    assert (response.success, response.message) == (False, 'got True')
    response = _call(executor, client, srv.SetBool.Request(data=False))
    assert (response.success, response.message) == (True, 'got False')
    assert seen == [True, False]


def test_each_client_gets_its_own_replies(node, executor):
    node.create_service(
        srv.SetBool, 'echo', lambda req, resp: srv.SetBool.Response(message=str(req.data))
    )
    first, second = (node.create_client(srv.SetBool, 'echo') for _ in range(2))
    assert first.wait_for_service(timeout_sec=WAIT_S) and second.wait_for_service(
        timeout_sec=WAIT_S
    )
    f1 = first.call_async(srv.SetBool.Request(data=True))
    f2 = second.call_async(srv.SetBool.Request(data=False))
    executor.spin_until_future_complete(f1, timeout_sec=WAIT_S)
    executor.spin_until_future_complete(f2, timeout_sec=WAIT_S)
    assert (f1.result().message, f2.result().message) == ('True', 'False')


def test_call_blocks_until_an_executor_in_another_thread_answers(context, node, executor):
    node.create_service(
        srv.Trigger,
        'trigger',
        lambda req, resp: srv.Trigger.Response(success=True, message='done'),
    )
    client = node.create_client(srv.Trigger, 'trigger')
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        assert client.wait_for_service(timeout_sec=WAIT_S)
        response = client.call(srv.Trigger.Request(), timeout_sec=WAIT_S)
        assert (response.success, response.message) == (True, 'done')
    finally:
        executor.shutdown()
        spinner.join(timeout=WAIT_S)


def test_wrong_request_type_is_refused(node):
    client = node.create_client(srv.Trigger, 'typed')
    with pytest.raises(TypeError):
        client.call_async(srv.SetBool.Request())


def test_service_readiness_follows_the_service(node, executor, spin_until):
    client = node.create_client(srv.Trigger, 'later')
    assert not client.service_is_ready()
    service = node.create_service(srv.Trigger, 'later', lambda req, resp: resp)
    assert client.wait_for_service(timeout_sec=WAIT_S)
    assert service in list(node.services) and client in list(node.clients)
    assert node.destroy_service(service)
    assert service not in list(node.services)
    assert spin_until(executor, lambda: not client.service_is_ready(), timeout=WAIT_S)
    assert node.destroy_client(client) and not node.destroy_client(client)


def test_graph_lists_services_and_clients(node, executor, spin_until):
    node.create_service(srv.Trigger, 'listed', lambda req, resp: resp)
    node.create_client(srv.SetBool, 'used')

    def listed():
        return dict(node.get_service_names_and_types_by_node('srv_test', '/')).get('/listed')

    assert spin_until(executor, listed, timeout=WAIT_S)
    services = dict(node.get_service_names_and_types_by_node('srv_test', '/'))
    assert services['/listed'] == ['std_srvs/srv/Trigger']
    for name in (
        'describe_parameters',
        'get_parameter_types',
        'get_parameters',
        'list_parameters',
        'set_parameters',
        'set_parameters_atomically',
    ):
        assert f'/srv_test/{name}' in services
    clients = dict(node.get_client_names_and_types_by_node('srv_test', '/'))
    assert clients['/used'] == ['std_srvs/srv/SetBool']
    assert '/used' not in services
    assert dict(node.get_service_names_and_types())['/srv_test/list_parameters'] == [
        'rcl_interfaces/srv/ListParameters'
    ]


def _descriptor(lo, hi, step, **kw):
    return ros.ParameterDescriptor(
        floating_point_range=[ros.FloatingPointRange(from_value=lo, to_value=hi, step=step)], **kw
    )


def _double(name, value):
    return ros.Parameter(name, value=value).to_parameter_msg()


def test_parameter_services_answer_as_rclpy(context, node, executor):
    target = ros.create_node('target', namespace='/lab', context=context)
    executor.add_node(target)
    target.declare_parameter('gain', 2.0, _descriptor(0.0, 10.0, 0.5))
    target.declare_parameter('mode', 'afd', ros.ParameterDescriptor(read_only=True))
    target.declare_parameter('limits.depth', 3)

    lister = node.create_client(srv.ListParameters, '/lab/target/list_parameters')
    names = _call(executor, lister, srv.ListParameters.Request()).result
    assert {'gain', 'mode', 'limits.depth', 'use_sim_time'} <= set(names.names)
    assert list(names.prefixes) == ['limits']
    shallow = _call(executor, lister, srv.ListParameters.Request(depth=1)).result
    assert 'limits.depth' not in shallow.names and 'gain' in shallow.names

    getter = node.create_client(srv.GetParameters, '/lab/target/get_parameters')
    values = _call(executor, getter, srv.GetParameters.Request(names=['gain', 'mode'])).values
    assert [ros.parameter_value_to_python(v) for v in values] == [2.0, 'afd']
    assert (
        list(_call(executor, getter, srv.GetParameters.Request(names=['gain', 'nope'])).values)
        == []
    )

    describer = node.create_client(srv.DescribeParameters, '/lab/target/describe_parameters')
    gain, mode = _call(
        executor, describer, srv.DescribeParameters.Request(names=['gain', 'mode'])
    ).descriptors
    assert (gain.name, gain.floating_point_range[0].step, mode.read_only) == ('gain', 0.5, True)

    setter = node.create_client(srv.SetParameters, '/lab/target/set_parameters')
    results = _call(
        executor,
        setter,
        srv.SetParameters.Request(
            parameters=[
                _double('gain', 3.5),
                _double('gain', 3.7),
                _double('gain', 11.0),
                ros.Parameter('mode', value='other').to_parameter_msg(),
                _double('undeclared', 1.0),
            ]
        ),
    ).results
    assert [r.successful for r in results] == [True, False, False, False, False]
    assert 'step' in results[1].reason and 'out of range' in results[2].reason
    assert 'read-only' in results[3].reason
    assert target.get_parameter('gain').value == 3.5
    types = node.create_client(srv.GetParameterTypes, '/lab/target/get_parameter_types')
    assert list(
        _call(executor, types, srv.GetParameterTypes.Request(names=['gain', 'mode'])).types
    ) == [ros.ParameterType.PARAMETER_DOUBLE, ros.ParameterType.PARAMETER_STRING]
    target.destroy_node()


def test_a_set_parameters_callback_sees_service_requests(context, node, executor):
    target = ros.create_node('tuned', context=context)
    executor.add_node(target)
    target.declare_parameter('gain', 1.0)
    applied = []

    def on_set(params):
        for p in params:
            if p.value < 0.0:
                return ros.SetParametersResult(
                    successful=False, reason='gain must not be negative'
                )
        applied.extend(p.value for p in params)
        return ros.SetParametersResult(successful=True)

    target.add_on_set_parameters_callback(on_set)
    atomic = node.create_client(srv.SetParametersAtomically, '/tuned/set_parameters_atomically')
    refused = _call(
        executor, atomic, srv.SetParametersAtomically.Request(parameters=[_double('gain', -1.0)])
    )
    assert (refused.result.successful, refused.result.reason) == (
        False,
        'gain must not be negative',
    )
    accepted = _call(
        executor, atomic, srv.SetParametersAtomically.Request(parameters=[_double('gain', 4.0)])
    )
    assert accepted.result.successful and applied == [4.0]
    assert target.get_parameter('gain').value == 4.0
    target.destroy_node()


def test_parameter_events_report_declared_and_changed_parameters(
    context, node, executor, spin_until
):
    events = []
    node.create_subscription(
        ros.ParameterEvent,
        '/parameter_events',
        events.append,
        ros.qos.qos_profile_parameter_events,
    )
    target = ros.create_node('eventful', context=context)
    executor.add_node(target)
    assert spin_until(
        executor, lambda: target.count_subscribers('/parameter_events') >= 1, timeout=WAIT_S
    )
    target.declare_parameter('gain', 1.0)
    target.set_parameters([ros.Parameter('gain', value=2.0)])

    def changed():
        return [e for e in events if e.node == '/eventful' and e.changed_parameters]

    assert spin_until(executor, changed, timeout=WAIT_S)
    assert any(p.name == 'gain' for e in events if e.node == '/eventful' for p in e.new_parameters)
    (event,) = changed()
    assert event.changed_parameters[0].name == 'gain'
    assert ros.parameter_value_to_python(event.changed_parameters[0].value) == 2.0
    target.destroy_node()


@dds_only
def test_service_endpoints_carry_rmw_cyclonedds_user_data(node):
    from rclpy_cyclonedds.graph import _user_data

    service = node.create_service(srv.Trigger, 'wired', lambda req, resp: resp)
    client = node.create_client(srv.Trigger, 'wired')
    assert service._reader.topic.get_name() == 'rq/wiredRequest'
    assert service._writer.topic.get_name() == 'rr/wiredReply'
    assert service._reader.topic.typename == 'std_srvs::srv::dds_::Trigger_Request_'
    assert client._reader.topic.typename == 'std_srvs::srv::dds_::Trigger_Response_'
    for endpoints, key in ((service, 'serviceid'), (client, 'clientid')):
        reader, writer = (
            _user_data(endpoints._reader.get_qos()),
            _user_data(endpoints._writer.get_qos()),
        )
        assert reader[key] == writer[key]  # one id pairs the endpoints
        octets = reader[key].split('.')
        assert len(octets) == 16 and all(0 <= int(o, 16) <= 255 for o in octets)
    assert (
        _user_data(service._reader.get_qos())['serviceid']
        != _user_data(client._reader.get_qos())['clientid']
    )
    assert (
        _user_data(service._reader.get_qos())['typehash']
        == JAZZY_SERVICE_HASHES['std_srvs/srv/Trigger_Request']
    )
    assert (
        _user_data(service._writer.get_qos())['typehash']
        == JAZZY_SERVICE_HASHES['std_srvs/srv/Trigger_Response']
    )


@dds_only
def test_request_header_precedes_the_fields():
    from rclpy_cyclonedds.service import csid_to_string, pack, unpack

    response = srv.SetBool.Response(success=True, message='ok')
    data = pack((0x1122334455667788, 7), srv.SetBool.Response, response)
    plain = srv.SetBool.Response._cdr_encode(response)
    assert data[:4] == plain[:4] == b'\x00\x01\x00\x00'
    assert data[4:20] == bytes.fromhex('8877665544332211') + (7).to_bytes(8, 'little')
    assert data[20:] == plain[4:]
    assert unpack(srv.SetBool.Response, data) == ((0x1122334455667788, 7), response)
    assert (
        csid_to_string(bytes([1, 0x0F, 0x10, 0xAB] + [0] * 7 + [0xFF, 0, 1, 2, 3]))
        == ' 1.f.10.ab.0.0.0.0.0.0.0.ff.0.1.2.3'
    )


@dds_only
@pytest.mark.parametrize('rosidl_name', sorted(JAZZY_SERVICE_HASHES))
def test_service_message_types_hash_as_jazzy(rosidl_name):
    from rclpy_cyclonedds import type_hash

    package, _, name = rosidl_name.split('/')
    service, part = name.rsplit('_', 1)
    cls = getattr(getattr(getattr(srv, package), service), part)
    assert type_hash.idl_type_hash(cls) == JAZZY_SERVICE_HASHES[rosidl_name]


# --- interoperation with real rclpy: each side in its own process --------------------------

SERVER = textwrap.dedent("""
    import sys
    from rov_msgs_py import ros, srv
    ros.init(args=sys.argv)
    node = ros.create_node('interop_server')
    node.declare_parameter('gain', 2.0, ros.ParameterDescriptor(floating_point_range=[
        ros.FloatingPointRange(from_value=0.0, to_value=10.0, step=0.5)]))
    def negate(request, response):
        response.success = not request.data
        response.message = ros.BACKEND
        return response
    node.create_service(srv.SetBool, '/interop/negate', negate)
    print('ready', flush=True)
    try:
        ros.spin(node)
    except (KeyboardInterrupt, ros.ExternalShutdownException):
        pass
""")

CLIENT = textwrap.dedent("""
    import json
    from rov_msgs_py import ros, srv
    ros.init()
    node = ros.create_node('interop_client')
    def call(srv_type, name, request):
        client = node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=30.0):
            raise SystemExit(f'no service {name}')
        future = client.call_async(request)
        ros.spin_until_future_complete(node, future, timeout_sec=30.0)
        return future.result()
    out = {}
    r = call(srv.SetBool, '/interop/negate', srv.SetBool.Request(data=True))
    out['negate'] = [r.success, r.message]
    names = call(srv.ListParameters, '/interop_server/list_parameters',
                 srv.ListParameters.Request())
    out['names'] = sorted(names.result.names)
    param = lambda v: ros.Parameter('gain', value=v).to_parameter_msg()
    results = call(srv.SetParameters, '/interop_server/set_parameters',
                   srv.SetParameters.Request(parameters=[param(4.5), param(4.6)])).results
    out['set'] = [r.successful for r in results]
    values = call(srv.GetParameters, '/interop_server/get_parameters',
                  srv.GetParameters.Request(names=['gain']))
    out['gain'] = ros.parameter_value_to_python(values.values[0])
    out['backend'] = ros.BACKEND
    print(json.dumps(out), flush=True)
    node.destroy_node()
    ros.try_shutdown()
""")


def _env(backend):
    env = dict(os.environ, PYTHONUNBUFFERED='1', ROV_ROS_BACKEND=backend)
    return env


@requires_rclpy
@pytest.mark.parametrize('server_backend, client_backend', [('dds', 'rclpy'), ('rclpy', 'dds')])
def test_services_interoperate_with_rclpy(server_backend, client_backend):
    server = subprocess.Popen(
        [sys.executable, '-c', SERVER],
        env=_env(server_backend),
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        assert server.stdout.readline().strip() == 'ready', server.stderr.read()
        client = subprocess.run(
            [sys.executable, '-c', CLIENT],
            env=_env(client_backend),
            text=True,
            capture_output=True,
            timeout=120,
        )
        assert client.returncode == 0, client.stderr
        out = json.loads(client.stdout.strip().splitlines()[-1])
    finally:
        server.send_signal(signal.SIGINT)
        try:
            server.wait(timeout=WAIT_S)
        except (
            subprocess.TimeoutExpired
        ):  # rclpy at times hangs in its shutdown; not what is tested
            server.kill()
            server.wait()
    assert out['backend'] == client_backend
    assert out['negate'] == [False, server_backend]
    assert {'gain', 'use_sim_time'} <= set(out['names'])
    assert out['set'] == [True, False]  # 4.6 is off the 0.5 step
    assert out['gain'] == 4.5
