"""
ROS 2 launch file for the whole graph: the nodes of scripts/run_graph.sh, without its report.

    ros2 launch rov_bringup graph.launch.py scenario:=paper mode:=lockstep layout:=composed

It starts the same nodes with the same parameters as run_graph, but it has no recorder: it writes
no summary.json, Table 2, figures, timeseries.npz or MCAP of its own (record:=true: `ros2 bag
record -a`), restarts no crashed node and pins no CPU. The nodes are rov_bringup.graph's (NODES:
package, executable, node name, parameter file). Each node gets its package's parameter file, then
params:= (a user's file over it), then the launch arguments (vehicle:= as `vehicle_file`;
odom_rate:= as the simulator's `odom_rate_hz` and the controller's `realtime_rate_hz`;
plant_error:= as the simulator's `plant_error`;
discovery:= sets ROS_AUTOMATIC_DISCOVERY_RANGE: run_graph's options); the controller gets the
scenario's reference and nominal current as parameters (rov_bringup.graph.controller_parameters),
the simulator the scenario itself. As in
run_graph, the simulator starts only once the other nodes are discovered (their first publishers),
so that none misses the first lockstep steps, and the launch ends when the simulator has finished
the scenario. With sim:=false the simulator is left out and a vehicle driver provides /rov/odom;
as run_graph --no-sim, that implies realtime mode and use_sim_time false unless mode:= or
use_sim_time:= is given (rov_bringup.graph.launch_timing; mode:=lockstep with sim:=false is for a
lockstep simulator started elsewhere that publishes /clock), and the launch runs until Ctrl-C.
driver:= picks the vehicle side as run_graph --driver does: sim (the simulator), vehicle
(rov_driver vehicle_driver_node) or ardusub (rov_driver ardusub_driver_node on mavlink:=, as
run_graph --driver ardusub --mavlink URL; with vehicle:=ardusub_sitl it applies the scenario's
events to SITL), each driver with its package's parameter file, params:= and vehicle:=, realtime
and wall time like sim:=false (rov_bringup.graph.launch_driver, driver_parameters).
record:=true records every topic with `ros2 bag record` (MCAP) where rosbag2 is installed, and is
refused with a clear error where it is not; scripts/run_graph.sh writes its own MCAP recording.

layout:= is the process layout of rov_bringup.graph.LAYOUTS, as run_graph's --layout (there is no
recorder process here): per-node (the default here: every node its own `Node` action), composed
(the simulator with the controller, the FDD chain together) or single (every node in one
process). A group of several nodes runs in one `rov_container` (rov_bringup.container), started
as an ExecuteProcess action with each node's own `--ros-args` (a launch_ros `Node` action would
append its own `--ros-args` to the last node's): launch_ros'
ComposableNodeContainer loads rclcpp components through rclcpp_components' LoadNode service, which
rclpy has no counterpart of, so the Python container takes its nodes on its command line. Each
node keeps its name, parameters and topics in every layout.
"""

import os
from pathlib import Path
import sys

from ament_index_python.packages import (
    get_package_prefix,
    get_package_share_directory,
    get_packages_with_prefixes,
)
from launch import LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    ExecuteProcess,
    LogInfo,
    OpaqueFunction,
    RegisterEventHandler,
    SetEnvironmentVariable,
    Shutdown,
)
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from rov_bringup.graph import (
    CONTROLLER,
    controller_parameters,
    DISCOVERY,
    discovery_range,
    DISCOVERY_VARIABLE,
    driver_parameters,
    launch_driver,
    launch_timing,
    layout_groups,
    LAYOUTS,
    node,
    NODES,
    odom_rate,
    odom_rate_parameters,
    params_overlay,
    plant_error,
    plant_error_parameters,
    profile_params,
    reads_vehicle,
    ros_argument,
    RUNNER,
    SIMULATOR,
    VEHICLE_DRIVERS,
    VEHICLE_PARAMETER,
    vehicle_profile,
)
from rov_scenario.scenario import load_scenario


def _config(package: str, name: str) -> str:
    return os.path.join(get_package_share_directory(package), 'config', name)


def _start_simulator(sim_node):
    def on_exit(event, context):
        if event.returncode != 0:
            raise RuntimeError(
                'the graph did not come up (see the output of rov_graph_start); '
                'the simulator is not started'
            )
        return [sim_node]

    return on_exit


def _recording(context):
    if LaunchConfiguration('record').perform(context).lower() not in ('true', '1', 'yes'):
        return []
    if 'rosbag2' not in get_packages_with_prefixes():
        raise RuntimeError(
            'record:=true needs rosbag2 (ros2 bag), which this ROS 2 install does not have; '
            'scripts/run_graph.sh --scenario ... writes an MCAP recording of every topic itself'
        )
    return [ExecuteProcess(cmd=['ros2', 'bag', 'record', '-a', '-s', 'mcap'], output='screen')]


def _discovery(context):
    """Set ROS_AUTOMATIC_DISCOVERY_RANGE for the graph's processes (discovery_range) and say it."""
    try:
        value, source = discovery_range(
            LaunchConfiguration('discovery').perform(context), os.environ
        )
    except ValueError as exc:
        raise RuntimeError(f'discovery:=: {exc}') from None
    return [
        SetEnvironmentVariable(DISCOVERY_VARIABLE, value),
        LogInfo(msg=f'rov graph: discovery {value} ({source})'),
    ]


def _overlay(context) -> tuple:
    """
    Return (params:= file or None, {'vehicle_file': file} or {}) of the launch arguments.

    Both checked as run_graph checks --params and --vehicle: RuntimeError in one line.
    """
    params = LaunchConfiguration('params').perform(context)
    vehicle = LaunchConfiguration('vehicle').perform(context)
    try:
        if params:
            params_overlay(params)
        path = vehicle_profile(vehicle) if vehicle else None
    except ValueError as exc:
        raise RuntimeError(str(exc)) from None
    return (
        os.path.abspath(params) if params else None,
        {VEHICLE_PARAMETER: str(path)} if path else {},
    )


def _profile(context, n) -> list:
    """Return the files vehicle:= adds to node n after its own (graph.profile_params)."""
    return profile_params(n, LaunchConfiguration('vehicle').perform(context))


def _driver(context) -> str | None:
    """Return the vehicle side (sim, vehicle, ardusub or None): rov_bringup.graph.launch_driver."""
    try:
        return launch_driver(
            LaunchConfiguration('sim').perform(context),
            LaunchConfiguration('driver').perform(context),
            LaunchConfiguration('mavlink').perform(context),
        )
    except ValueError as exc:
        raise RuntimeError(str(exc)) from None


def _rates(context, n) -> dict:
    """
    Return the parameters odom_rate:= and plant_error:= set on node `n` (rov_bringup.graph).

    Checked as run_graph checks --odom-rate and --plant-error: RuntimeError in one line.
    """
    try:
        rate = odom_rate(LaunchConfiguration('odom_rate').perform(context))
        bound = plant_error(LaunchConfiguration('plant_error').perform(context))
    except ValueError as exc:
        raise RuntimeError(f'odom_rate:= / plant_error:= {exc}') from None
    sim = _timing(context)[0]
    ardusub = _driver(context) == 'ardusub'  # odom_rate:= is the rate it asks the autopilot for
    if not sim and (bound is not None or (rate is not None and not ardusub)):
        raise RuntimeError(
            "plant_error:= is the simulator's, odom_rate:= the simulator's or the ArduSub "
            "driver's: not with sim:=false otherwise"
        )
    return {**odom_rate_parameters(n, rate), **plant_error_parameters(n, bound)}


def _timing(context) -> tuple:
    """Return (simulator started, mode, use_sim_time) of the launch arguments: launch_timing."""
    try:
        return launch_timing(
            'true' if _driver(context) == 'sim' else 'false',
            LaunchConfiguration('mode').perform(context),
            LaunchConfiguration('use_sim_time').perform(context),
        )
    except ValueError as exc:
        raise RuntimeError(str(exc)) from None


def _vehicle_driver(context) -> list:
    """Return the driver started in place of the simulator (driver:=vehicle | ardusub), if any."""
    driver = _driver(context)
    if driver not in VEHICLE_DRIVERS:
        return []
    n = VEHICLE_DRIVERS[driver]
    params, vehicle = _overlay(context)
    overrides = driver_parameters(
        driver,
        LaunchConfiguration('mavlink').perform(context),
        Path(vehicle[VEHICLE_PARAMETER]) if vehicle else None,
        LaunchConfiguration('scenario').perform(context),
    )
    overrides.update(_rates(context, n))  # odom_rate:= is the ArduSub driver's requested rate
    return [
        Node(
            package=n.package,
            executable=n.executable,
            name=n.name,
            output='screen',
            parameters=[_config(n.package, n.params_file)]
            + ([params] if params else [])
            + [overrides],
        )
    ]


def _container_arguments(context, n, controller) -> list:
    """Return one node's `--node ... --ros-args ...` for a rov_container (as run_graph's)."""
    _, mode, sim_time = _timing(context)
    params, vehicle = _overlay(context)
    args = [
        '--node',
        n.executable,
        '--ros-args',
        '--params-file',
        _config(n.package, n.params_file),
    ]
    for path in _profile(context, n):
        args += ['--params-file', path]
    if params:
        args += ['--params-file', params]
    args += ['-p', f'mode:={mode}']
    for name, value in vehicle.items() if reads_vehicle(n) else ():
        args += ['-p', ros_argument(name, value)]
    for name, value in _rates(context, n).items():
        args += ['-p', ros_argument(name, value)]
    if n.executable == SIMULATOR:
        args += ['-p', f'scenario:={LaunchConfiguration("scenario").perform(context)}']
        args += ['-p', f'seed:={int(LaunchConfiguration("seed").perform(context))}']
    else:
        args += ['-p', f'use_sim_time:={"true" if sim_time else "false"}']
    if n.executable == CONTROLLER:
        for name, value in controller.items():
            args += ['-p', ros_argument(name, value)]
    return args


def _graph(context):
    """Start the graph's nodes in the layout's processes, the simulator's last (sim:=true)."""
    layout = LaunchConfiguration('layout').perform(context)
    if layout not in LAYOUTS:
        raise RuntimeError(f'layout:={layout}: expected one of {", ".join(LAYOUTS)}')
    if layout != 'per-node':
        return _composed_graph(context, layout)
    scenario = LaunchConfiguration('scenario')
    with_sim, mode, use_sim_time = _timing(context)
    sim_time = {'use_sim_time': use_sim_time, 'mode': mode}
    controller = controller_parameters(load_scenario(scenario.perform(context)))
    params, vehicle = _overlay(context)
    actions, sim_node = [], None
    for n in NODES:
        parameters = (
            [_config(n.package, n.params_file)]
            + _profile(context, n)
            + ([params] if params else [])
        )
        if vehicle and reads_vehicle(n):
            parameters.append(vehicle)
        rates = _rates(context, n)
        if rates:
            parameters.append(rates)
        if n.executable == SIMULATOR:
            sim_node = Node(
                package=n.package,
                executable=n.executable,
                name=n.name,
                output='screen',
                parameters=parameters
                + [
                    {
                        'scenario': ParameterValue(scenario, value_type=str),
                        'mode': mode,
                        'seed': ParameterValue(LaunchConfiguration('seed'), value_type=int),
                    }
                ],
                on_exit=Shutdown(reason='scenario complete'),
            )
            continue
        parameters.append(sim_time)
        if n.executable == CONTROLLER:
            parameters.append(controller)
        actions.append(
            Node(
                package=n.package,
                executable=n.executable,
                name=n.name,
                output='screen',
                parameters=parameters,
            )
        )
    if not with_sim:  # a vehicle driver's graph: the launch runs until Ctrl-C
        return _vehicle_driver(context) + actions
    ready = [n.ready_topic for n in NODES if n.ready_topic]
    wait = ExecuteProcess(
        cmd=[sys.executable, __file__, LaunchConfiguration('start_timeout_s'), *ready],
        name='rov_graph_start',
        output='screen',
    )
    return actions + [
        wait,
        RegisterEventHandler(
            OnProcessExit(target_action=wait, on_exit=_start_simulator(sim_node))
        ),
    ]


def _composed_graph(context, layout):
    """Start each process group in a rov_container, the simulator's once the others are up."""
    with_sim, _, _ = _timing(context)
    controller = controller_parameters(
        load_scenario(LaunchConfiguration('scenario').perform(context))
    )
    actions, sim_group, others = [], None, []
    for group in layout_groups(layout, no_sim=not with_sim):
        members = [node(e) for e in group if e != RUNNER]
        if not members:
            continue
        arguments = [a for n in members for a in _container_arguments(context, n, controller)]
        is_sim = any(n.executable == SIMULATOR for n in members)
        action = ExecuteProcess(
            cmd=[
                os.path.join(
                    get_package_prefix('rov_bringup'), 'lib', 'rov_bringup', 'rov_container'
                )
            ]
            + arguments,
            name='+'.join(n.executable for n in members),
            output='screen',
            on_exit=Shutdown(reason='scenario complete') if is_sim else None,
        )
        if is_sim:
            sim_group = action
        else:
            actions.append(action)
            others += [n.ready_topic for n in members if n.ready_topic]
    if sim_group is None:
        return _vehicle_driver(context) + actions
    if not others:
        return actions + [sim_group]
    wait = ExecuteProcess(
        cmd=[sys.executable, __file__, LaunchConfiguration('start_timeout_s'), *others],
        name='rov_graph_start',
        output='screen',
    )
    return actions + [
        wait,
        RegisterEventHandler(
            OnProcessExit(target_action=wait, on_exit=_start_simulator(sim_group))
        ),
    ]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription(
        [
            *_run_arguments(),
            *_vehicle_side_arguments(),
            OpaqueFunction(function=_discovery),
            OpaqueFunction(function=_recording),
            OpaqueFunction(function=_graph),
        ]
    )


def _run_arguments() -> list:
    """Return the arguments scenario, mode, seed, vehicle, params, odom_rate, plant_error, ..."""
    return [
        DeclareLaunchArgument(
            'scenario', default_value='paper', description='scenario name or YAML path'
        ),
        DeclareLaunchArgument(
            'mode',
            default_value='',
            description='lockstep or realtime (default: lockstep with sim:=true, realtime '
            'with sim:=false)',
        ),
        DeclareLaunchArgument(
            'seed', default_value='0', description='noise seed of the simulator'
        ),
        DeclareLaunchArgument(
            'vehicle',
            default_value='',
            description="vehicle profile: a bundled name (paper, bluerov2_heavy, "
            "ardusub_sitl) or a YAML path, every node's vehicle_file ('': the nodes' own, "
            "paper)",
        ),
        DeclareLaunchArgument(
            'params',
            default_value='',
            description='a ROS 2 parameter file over the bundled ones (node names, /**)',
        ),
        DeclareLaunchArgument(
            'odom_rate',
            default_value='',
            description="the simulator's /rov/odom rate, Hz, as run_graph --odom-rate "
            "(10, 25, 50, 100, 200: it must divide sim.yaml rate_hz; '': odom_rate_hz, 200)",
        ),
        DeclareLaunchArgument(
            'plant_error',
            default_value='',
            description="the simulated plant's plant/model error bound, as run_graph "
            "--plant-error (e.g. 0.15; '': the profile exactly)",
        ),
        DeclareLaunchArgument(
            'discovery',
            default_value='',
            description=f'{DISCOVERY_VARIABLE}: ' + ' or '.join(DISCOVERY)
            + " ('': the environment's, else localhost)",
        ),
    ]


def _vehicle_side_arguments() -> list:
    """Return the vehicle side's and the processes' launch arguments (sim:= to start_timeout_s)."""
    return [
        DeclareLaunchArgument(
            'sim',
            default_value='true',
            description='start the simulator (false: a vehicle driver started elsewhere; '
            'driver:= decides when given)',
        ),
        DeclareLaunchArgument(
            'driver',
            default_value='',
            description='the vehicle side, as run_graph --driver: sim (the simulator), '
            'vehicle (rov_driver vehicle_driver_node) or ardusub (rov_driver ardusub_driver_node, '
            "MAVLink on mavlink:=), realtime unless mode:= says otherwise ('': follows sim:=)",
        ),
        DeclareLaunchArgument(
            'mavlink',
            default_value='',
            description="driver:=ardusub: the pymavlink URL ('': ardusub_driver.yaml's "
            'tcp:127.0.0.1:5760, SITL; udpin:0.0.0.0:14550 for a BlueROV2 behind BlueOS)',
        ),
        DeclareLaunchArgument(
            'layout',
            default_value='per-node',
            description='process layout: '
            + ', '.join(LAYOUTS)
            + ' (rov_bringup.graph.LAYOUTS)',
        ),
        DeclareLaunchArgument(
            'use_sim_time',
            default_value='',
            description='follow /clock (default: true with sim:=true or mode:=lockstep, '
            'false otherwise)',
        ),
        DeclareLaunchArgument(
            'record',
            default_value='false',
            description='ros2 bag record -a (MCAP); needs rosbag2',
        ),
        DeclareLaunchArgument(
            'start_timeout_s',
            default_value='60.0',
            description='s wall; how long the other nodes may take to come up before the '
            'simulator starts (run_graph START_TIMEOUT_S; chosen)',
        ),
    ]


def wait_for_publishers(timeout_s: str, *names: str) -> int:
    """Run this file as a script: exit 0 once every topic has a publisher, 1 after timeout_s."""
    import time

    from rov_msgs_py import ros

    ros.init(args=[])
    node = ros.create_node('rov_graph_start')
    deadline = time.monotonic() + float(timeout_s)
    try:
        while True:
            missing = [t for t in names if node.count_publishers(t) < 1]
            if not missing:
                return 0
            if time.monotonic() > deadline:
                print(
                    f'no publisher on {", ".join(missing)} within {timeout_s} s', file=sys.stderr
                )
                return 1
            time.sleep(0.1)
    finally:
        node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    sys.exit(wait_for_publishers(*sys.argv[1:]))
