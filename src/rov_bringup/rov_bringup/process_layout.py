"""
run_graph's process layout: which nodes run in which process, and each process's command.

The layouts themselves are rov_bringup.graph's (LAYOUTS, layout_groups); here the --ros-args of
each node, the command of a node alone or of a `rov_container`, the ArduSub driver's and a
restarted node's, and the nodes that run in run_graph's own process.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import shutil
import sys

from rov_bringup.graph import (
    CONTROLLER,
    driver_parameters,
    effective_parameters,
    GraphNode,
    NODES,
    odom_rate_parameters,
    plant_error_parameters,
    profile_params,
    reads_vehicle,
    ros_argument,
    SIMULATOR,
    VEHICLE_DRIVERS,
    VEHICLE_PARAMETER,
    vehicle_profile,
)

ARDUSUB_DRIVER = VEHICLE_DRIVERS['ardusub']
"""--driver ardusub: started first, restarted if it crashes, stopped (SIGINT: neutral PWM, the
autopilot's parameters restored) with the other node processes."""


def node_arguments(
    n: GraphNode, a: argparse.Namespace, use_sim_time: bool, controller: dict
) -> list[str]:
    """
    --ros-args of one node.

    Its parameter file, a bundled --vehicle's calibrated FDD file (graph.profile_params), then
    --params; the mode, --vehicle (`vehicle_file`); the simulator the scenario and seed, the
    others use_sim_time; the controller its reference and current estimate (`controller`, from
    rov_bringup.graph.controller_parameters).
    """
    args = ['--ros-args', '--params-file', str(n.params_path())]
    for path in profile_params(n, a.vehicle):
        args += ['--params-file', path]
    if a.params:
        args += ['--params-file', str(a.params)]
    args += ['-p', f'mode:={a.mode}']
    if a.vehicle_file and reads_vehicle(n):
        args += ['-p', ros_argument(VEHICLE_PARAMETER, str(a.vehicle_file))]
    for name, value in odom_rate_parameters(n, getattr(a, 'odom_rate', None)).items():
        args += ['-p', ros_argument(name, value)]
    for name, value in plant_error_parameters(n, getattr(a, 'plant_error', None)).items():
        args += ['-p', ros_argument(name, value)]
    if n.executable == SIMULATOR:
        args += ['-p', f'scenario:={a.scenario}', '-p', f'seed:={a.seed}']
    else:
        args += ['-p', f'use_sim_time:={"true" if use_sim_time else "false"}']
    if n.executable == CONTROLLER:
        for name, value in controller.items():
            args += ['-p', ros_argument(name, value)]
    return args


def ros2_available() -> bool:
    """ROS 2 is sourced, rclpy is the backend, and the colcon workspace is sourced."""
    if (
        not os.environ.get('ROS_DISTRO')
        or shutil.which('ros2') is None
        or os.environ.get('ROV_ROS_BACKEND', 'auto') == 'dds'
    ):
        return False
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    marker = Path('share', 'ament_index', 'resource_index', 'packages')
    return all(
        any((Path(p) / marker / pkg).exists() for p in prefixes)
        for pkg in {n.package for n in NODES}
    )


def node_command(package: str, executable: str, args: list[str]) -> list[str]:
    if ros2_available():
        # the installed executable itself (what `ros2 run` would exec), so that it is our child:
        # PR_SET_PDEATHSIG reaches a child, not the grandchild that `ros2 run` would start
        for prefix in filter(None, os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)):
            exe = Path(prefix) / 'lib' / package / executable
            if exe.exists():
                return [str(exe), *args]
        return ['ros2', 'run', package, executable, *args]
    exe = Path(sys.executable).parent / executable
    if not exe.exists():
        raise SystemExit(
            f'run_graph: {executable} not found next to {sys.executable}; run scripts/setup.sh'
        )
    return [str(exe), *args]


def group_command(
    members: list[GraphNode], a: argparse.Namespace, use_sim_time: bool, controller: dict
) -> tuple[str, list[str]]:
    """
    Return (process name, command) of one process group.

    A node alone runs its own executable, several nodes one `rov_container`
    (rov_bringup.container) with each node's own arguments.
    """
    if len(members) == 1:
        n = members[0]
        return n.executable, node_command(
            n.package, n.executable, node_arguments(n, a, use_sim_time, controller)
        )
    args: list[str] = []
    for n in members:
        args += ['--node', n.executable, *node_arguments(n, a, use_sim_time, controller)]
    return '+'.join(n.executable for n in members), node_command(
        'rov_bringup', 'rov_container', args
    )


def ardusub_command(a: argparse.Namespace) -> list[str]:
    """
    Return the ArduSub driver's command: its parameter file, --params, --mavlink, --vehicle.

    With --vehicle ardusub_sitl (or a file of that name) also sitl_scenario = --scenario: its
    faults and pushes go to SITL (SIM_* parameters, emulated losses) at their times.
    """
    args = ['--ros-args', '--params-file', str(ARDUSUB_DRIVER.params_path())]
    if a.params:
        args += ['--params-file', str(a.params)]
    profile = (a.vehicle_file or vehicle_profile(a.vehicle)) if a.vehicle else None
    for name, value in driver_parameters('ardusub', a.mavlink, profile, a.scenario).items():
        args += ['-p', ros_argument(name, value)]
    for name, value in odom_rate_parameters(ARDUSUB_DRIVER, getattr(a, 'odom_rate', None)).items():
        args += ['-p', ros_argument(name, value)]  # the rate it asks ArduSub for
    speedup = getattr(a, 'sitl_speedup', None)
    if speedup is not None and speedup != 1.0:  # SITL's time is not the wall's: /clock is it
        args += ['-p', 'publish_clock:=true']
    return node_command(ARDUSUB_DRIVER.package, ARDUSUB_DRIVER.executable, args)


def ardusub_clock(a: argparse.Namespace) -> bool:
    """
    Return True if --driver ardusub publishes /clock (publish_clock; true at --sitl-speedup N).

    The graph then runs on the autopilot's time (use_sim_time) from the start: the driver is
    started with the graph, so no /clock can be heard before it.
    """
    if getattr(a, 'driver', None) != 'ardusub':
        return False
    own = effective_parameters(ardusub_command(a), ARDUSUB_DRIVER.name)
    return bool(own.get('publish_clock', False))


def restart_command(name: str, cmd: list[str], a: argparse.Namespace, recorder) -> list[str]:
    """
    Return the command of a restarted node.

    The first one, and for a real-time controller the run's reference origin (the first stamp
    the recorder saw) so the mission's reference continues.
    """
    if name == CONTROLLER and a.mode == 'realtime' and recorder.time_origin is not None:
        return [*cmd, '-p', f'reference_origin_s:={float(recorder.time_origin)!r}']
    return list(cmd)


READY_TOPIC = {n.executable: n.ready_topic for n in NODES if n.ready_topic}
"""A node is up once its publisher on this topic is discovered (rov_bringup.graph)."""
START_TIMEOUT_S = 60.0


def build_in_process_nodes(
    selected, a: argparse.Namespace, use_sim_time: bool, controller: dict
) -> list:
    """Instantiate the graph's node classes with the same arguments the processes get."""
    return [
        n.load_class()(cli_args=node_arguments(n, a, use_sim_time, controller)) for n in selected
    ]
