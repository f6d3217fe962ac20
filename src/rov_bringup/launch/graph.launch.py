"""ROS 2 launch file for the whole graph, equivalent to scripts/run_graph.sh (multi-process).

    ros2 launch rov_sim graph.launch.py scenario:=paper mode:=lockstep seed:=0 record:=true

Each node gets its package's parameter file, then the launch arguments. With sim:=false the
simulator is left out and a vehicle driver provides /rov/odom (use_sim_time:=false then).
Recording uses `ros2 bag record` (MCAP storage) instead of run_graph's built-in recorder.
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, Shutdown
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def _config(package: str, name: str) -> str:
    return os.path.join(get_package_share_directory(package), 'config', name)


def generate_launch_description() -> LaunchDescription:
    scenario = LaunchConfiguration('scenario')
    mode = LaunchConfiguration('mode')
    seed = LaunchConfiguration('seed')
    use_sim_time = LaunchConfiguration('use_sim_time')
    sim_time = {'use_sim_time': ParameterValue(use_sim_time, value_type=bool),
                'mode': ParameterValue(mode, value_type=str)}
    fdd = _config('rov_fdd', 'fdd.yaml')
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='paper', description='scenario name or YAML path'),
        DeclareLaunchArgument('mode', default_value='lockstep', description='lockstep or realtime'),
        DeclareLaunchArgument('seed', default_value='0', description='noise seed of the simulator'),
        DeclareLaunchArgument('sim', default_value='true', description='start the simulator'),
        DeclareLaunchArgument('use_sim_time', default_value='true', description='follow /clock'),
        DeclareLaunchArgument('record', default_value='false', description='ros2 bag record -a (MCAP)'),
        Node(package='rov_sim', executable='sim_node', name='rov_sim', condition=IfCondition(LaunchConfiguration('sim')),
             parameters=[_config('rov_sim', 'sim.yaml'), {
                 'scenario': ParameterValue(scenario, value_type=str),
                 'mode': ParameterValue(mode, value_type=str),
                 'seed': ParameterValue(seed, value_type=int)}],
             on_exit=Shutdown(reason='scenario complete')),
        Node(package='rov_control', executable='controller_node', name='rov_control',
             parameters=[_config('rov_control', 'controller.yaml'), sim_time, {
                 'scenario': ParameterValue(scenario, value_type=str)}]),
        Node(package='rov_fdd', executable='detector_node', name='rov_detector', parameters=[fdd, sim_time]),
        Node(package='rov_fdd', executable='isolator_node', name='rov_isolator', parameters=[fdd, sim_time]),
        Node(package='rov_fdd', executable='supervisor_node', name='rov_supervisor', parameters=[fdd, sim_time]),
        ExecuteProcess(cmd=['ros2', 'bag', 'record', '-a', '-s', 'mcap'], condition=IfCondition(LaunchConfiguration('record'))),
    ])
