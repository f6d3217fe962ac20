"""ROS 2 launch file for the whole graph, equivalent to scripts/run_graph.sh (multi-process).

    ros2 launch rov_bringup graph.launch.py scenario:=paper mode:=lockstep seed:=0 record:=true

The nodes are rov_bringup.graph's (NODES: package, executable, node name, parameter file). Each node
gets its package's parameter file, then the launch arguments; the controller gets the scenario's
reference and nominal current as parameters (rov_bringup.graph.controller_parameters), the simulator
the scenario itself. With sim:=false the simulator is left out and a vehicle driver provides
/rov/odom (use_sim_time:=false then). Recording uses `ros2 bag record` (MCAP storage) instead of
run_graph's built-in recorder.
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction, Shutdown
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

from rov_bringup.graph import CONTROLLER, NODES, SIMULATOR, controller_parameters
from rov_sim.scenario import load_scenario


def _config(package: str, name: str) -> str:
    return os.path.join(get_package_share_directory(package), 'config', name)


def _nodes(context) -> list:
    scenario = LaunchConfiguration('scenario')
    mode = ParameterValue(LaunchConfiguration('mode'), value_type=str)
    sim_time = {'use_sim_time': ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool), 'mode': mode}
    controller = controller_parameters(load_scenario(scenario.perform(context)))
    actions = []
    for n in NODES:
        parameters = [_config(n.package, n.params_file)]
        extra = {}
        if n.executable == SIMULATOR:
            parameters.append({'scenario': ParameterValue(scenario, value_type=str), 'mode': mode,
                               'seed': ParameterValue(LaunchConfiguration('seed'), value_type=int)})
            extra = {'condition': IfCondition(LaunchConfiguration('sim')),
                     'on_exit': Shutdown(reason='scenario complete')}
        else:
            parameters.append(sim_time)
        if n.executable == CONTROLLER:
            parameters.append(controller)
        actions.append(Node(package=n.package, executable=n.executable, name=n.name, parameters=parameters,
                            **extra))
    return actions


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='paper', description='scenario name or YAML path'),
        DeclareLaunchArgument('mode', default_value='lockstep', description='lockstep or realtime'),
        DeclareLaunchArgument('seed', default_value='0', description='noise seed of the simulator'),
        DeclareLaunchArgument('sim', default_value='true', description='start the simulator'),
        DeclareLaunchArgument('use_sim_time', default_value='true', description='follow /clock'),
        DeclareLaunchArgument('record', default_value='false', description='ros2 bag record -a (MCAP)'),
        OpaqueFunction(function=_nodes),
        ExecuteProcess(cmd=['ros2', 'bag', 'record', '-a', '-s', 'mcap'], condition=IfCondition(LaunchConfiguration('record'))),
    ])
