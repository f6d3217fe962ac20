"""ROS 2 launch file for the whole graph, equivalent to scripts/run_graph.sh (multi-process).

    ros2 launch rov_sim graph.launch.py scenario:=paper mode:=lockstep seed:=0

Each node gets its package's parameter file, then the launch arguments. As in run_graph, the
simulator starts only once the other nodes are discovered (their first publishers), so that none
misses the first lockstep steps, and the launch ends when the simulator has finished the scenario.
With sim:=false the simulator is left out and a vehicle driver provides /rov/odom (use_sim_time:=false
then). record:=true records every topic with `ros2 bag record` (MCAP) where rosbag2 is installed, and
is refused with a clear error where it is not; scripts/run_graph.sh writes its own MCAP recording.
"""
import os
import sys

from ament_index_python.packages import get_package_share_directory, get_packages_with_prefixes
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction, RegisterEventHandler, Shutdown
from launch.conditions import IfCondition
from launch.event_handlers import OnProcessExit
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

from rov_msgs_py import topics

READY_TOPICS = (topics.FDD_COMMAND, topics.ISOLATION, topics.RESIDUAL, topics.THRUSTER_CMD)
"""A node is up once its publisher on one of these is discovered (supervisor, isolator, detector,
controller: run_graph's READY_TOPIC)."""


def _config(package: str, name: str) -> str:
    return os.path.join(get_package_share_directory(package), 'config', name)


def _start_simulator(sim_node):
    def on_exit(event, context):
        if event.returncode != 0:
            raise RuntimeError('the graph did not come up (see the output of rov_graph_start); '
                               'the simulator is not started')
        return [sim_node]
    return on_exit


def _recording(context):
    if LaunchConfiguration('record').perform(context).lower() not in ('true', '1', 'yes'):
        return []
    if 'rosbag2' not in get_packages_with_prefixes():
        raise RuntimeError('record:=true needs rosbag2 (ros2 bag), which this ROS 2 install does not have; '
                           'scripts/run_graph.sh --scenario ... writes an MCAP recording of every topic itself')
    return [ExecuteProcess(cmd=['ros2', 'bag', 'record', '-a', '-s', 'mcap'], output='screen')]


def generate_launch_description() -> LaunchDescription:
    scenario = LaunchConfiguration('scenario')
    mode = LaunchConfiguration('mode')
    seed = LaunchConfiguration('seed')
    use_sim_time = LaunchConfiguration('use_sim_time')
    with_sim = IfCondition(LaunchConfiguration('sim'))
    sim_time = {'use_sim_time': ParameterValue(use_sim_time, value_type=bool),
                'mode': ParameterValue(mode, value_type=str)}
    fdd = _config('rov_fdd', 'fdd.yaml')
    sim_node = Node(package='rov_sim', executable='sim_node', name='rov_sim', output='screen',
                    parameters=[_config('rov_sim', 'sim.yaml'), {
                        'scenario': ParameterValue(scenario, value_type=str),
                        'mode': ParameterValue(mode, value_type=str),
                        'seed': ParameterValue(seed, value_type=int)}],
                    on_exit=Shutdown(reason='scenario complete'))
    wait = ExecuteProcess(cmd=[sys.executable, __file__, LaunchConfiguration('start_timeout_s'), *READY_TOPICS],
                          name='rov_graph_start', output='screen', condition=with_sim)
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='paper', description='scenario name or YAML path'),
        DeclareLaunchArgument('mode', default_value='lockstep', description='lockstep or realtime'),
        DeclareLaunchArgument('seed', default_value='0', description='noise seed of the simulator'),
        DeclareLaunchArgument('sim', default_value='true', description='start the simulator'),
        DeclareLaunchArgument('use_sim_time', default_value='true', description='follow /clock'),
        DeclareLaunchArgument('record', default_value='false',
                              description='ros2 bag record -a (MCAP); needs rosbag2'),
        DeclareLaunchArgument('start_timeout_s', default_value='60.0',
                              description='s wall; how long the other nodes may take to come up before the '
                                          'simulator starts (run_graph START_TIMEOUT_S; chosen)'),
        OpaqueFunction(function=_recording),
        Node(package='rov_control', executable='controller_node', name='rov_control', output='screen',
             parameters=[_config('rov_control', 'controller.yaml'), sim_time, {
                 'scenario': ParameterValue(scenario, value_type=str)}]),
        Node(package='rov_fdd', executable='detector_node', name='rov_detector', output='screen',
             parameters=[fdd, sim_time]),
        Node(package='rov_fdd', executable='isolator_node', name='rov_isolator', output='screen',
             parameters=[fdd, sim_time]),
        Node(package='rov_fdd', executable='supervisor_node', name='rov_supervisor', output='screen',
             parameters=[fdd, sim_time]),
        wait,
        RegisterEventHandler(OnProcessExit(target_action=wait, on_exit=_start_simulator(sim_node))),
    ])


def wait_for_publishers(timeout_s: str, *names: str) -> int:
    """This file run as a script: exit 0 once every topic has a publisher, 1 after timeout_s."""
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
                print(f"no publisher on {', '.join(missing)} within {timeout_s} s", file=sys.stderr)
                return 1
            time.sleep(0.1)
    finally:
        node.destroy_node()
        ros.try_shutdown()


if __name__ == '__main__':
    sys.exit(wait_for_publishers(*sys.argv[1:]))
