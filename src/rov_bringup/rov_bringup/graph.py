"""
The node graph of the ROV, written once: its nodes, and the parameters whoever starts them passes.

`run_graph` (one process per node, or all in one process) and `launch/graph.launch.py` both read
`NODES` and `controller_parameters`. The simulator gets the scenario; the controller gets only the
scenario's reference and nominal current, as its `reference.*` and `current_estimate.*` parameters:
it never reads a scenario file, so the code that must not know the fault schedule cannot see it.
No middleware here (the launch file and run_graph each start the nodes their own way;
rov_msgs_py.topics is only names).
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib
import json
import math
from pathlib import Path
from typing import Any

from ros_param_file import ParamOverrides, params_for_node, parse_value, read_param_file
from rov_msgs_py import topics


@dataclass(frozen=True)
class GraphNode:
    """
    One node of the graph.

    Its ament package and console script, its node name (the name the node gives itself, so
    that `ros2 node list` shows the same names however the graph was started), its parameter
    file in the package's config/ folder, its class as 'module:Class' (for all nodes in one
    process), and the topic whose discovered publisher says it is up (the simulator, started
    last, has none).
    """

    package: str
    executable: str
    name: str
    params_file: str
    node_class: str
    ready_topic: str | None = None

    def params_path(self) -> Path:
        """Return the parameter file next to the package's modules (source tree or installed)."""
        return (
            Path(importlib.import_module(self.package).__file__).resolve().parent
            / 'config'
            / self.params_file
        )

    def load_class(self) -> type:
        module, _, cls = self.node_class.partition(':')
        return getattr(importlib.import_module(module), cls)


NODES = (
    GraphNode('rov_sim', 'sim_node', 'rov_sim', 'sim.yaml', 'rov_sim.sim_node:SimNode'),
    GraphNode(
        'rov_control',
        'controller_node',
        'rov_control',
        'controller.yaml',
        'rov_control.controller_node:ControllerNode',
        topics.THRUSTER_CMD,
    ),
    GraphNode(
        'rov_fdd',
        'detector_node',
        'rov_fdd_detector',
        'fdd.yaml',
        'rov_fdd.detector_node:DetectorNode',
        topics.RESIDUAL,
    ),
    GraphNode(
        'rov_fdd',
        'isolator_node',
        'rov_fdd_isolator',
        'fdd.yaml',
        'rov_fdd.isolator_node:IsolatorNode',
        topics.ISOLATION,
    ),
    GraphNode(
        'rov_fdd',
        'supervisor_node',
        'rov_fdd_supervisor',
        'fdd.yaml',
        'rov_fdd.supervisor_node:SupervisorNode',
        topics.FDD_COMMAND,
    ),
)
"""
The simulator first: the one that starts last (once every other node's ready_topic has a
publisher).
"""
SIMULATOR = 'sim_node'
"""
The executable left out when a vehicle driver provides /rov/odom (run_graph --no-sim, launch
sim:=false).
"""
CONTROLLER = 'controller_node'


def node(executable: str) -> GraphNode:
    return next(n for n in NODES if n.executable == executable)


def controller_parameters(scenario) -> dict[str, Any]:
    """
    Return the controller's `reference.*` and `current_estimate.*` parameters for a scenario.

    Return the controller's `reference.*` and `current_estimate.*` parameters for a scenario
    (`rov_scenario.scenario.Scenario`): each key of its `reference` block (keys it leaves out keep
    controller.yaml's values) and its nominal current. Numbers are given as doubles, the type the
    controller declares them with. A reference key the controller does not declare is an error
    (ValueError), as the controller itself would reject it.
    """
    declared = {
        k for k in params_for_node(node(CONTROLLER).params_path()) if k.startswith('reference.')
    }
    out: dict[str, Any] = {}
    for key, value in scenario.reference.items():
        name = f'reference.{key}'
        if name not in declared:
            raise ValueError(
                f'scenario {scenario.name!r}: reference key {key!r} is not a controller parameter '
                f'(expected some of {sorted(k.split(".", 1)[1] for k in declared)})'
            )
        out[name] = (
            float(value) if isinstance(value, int) and not isinstance(value, bool) else value
        )
    out['current_estimate.vx'] = float(scenario.nominal_current.vx)
    out['current_estimate.vy'] = float(scenario.nominal_current.vy)
    return out


VEHICLE_PARAMETER = 'vehicle_file'
"""The parameter through which a node reads the vehicle profile (run_graph --vehicle, launch
vehicle:=): every node whose bundled file has it gets it."""


def reads_vehicle(n: GraphNode) -> bool:
    return VEHICLE_PARAMETER in params_for_node(n.params_path())


def vehicle_profile(name_or_path: str) -> Path:
    """
    Return the absolute file of run_graph --vehicle / launch vehicle:= (rov_model.vehicle_file).

    ValueError in one line for an unknown name or a file that is not a vehicle profile.
    """
    from rov_model.model import ModelParameters, ThrusterParameters, vehicle_file

    path = vehicle_file(name_or_path).resolve()
    try:
        ModelParameters.from_yaml(path)
        ThrusterParameters.from_yaml(path)
    except ValueError as exc:
        raise ValueError(f'vehicle {name_or_path}: {exc}') from None
    return path


def profile_params(n: GraphNode, vehicle: str | Path | None) -> list[str]:
    """
    Return the parameter files --vehicle adds to node n after its own, before --params.

    A bundled profile's calibrated FDD numbers for the FDD nodes (rov_fdd.config
    VEHICLE_FDD_FILES: `--vehicle bluerov2_heavy` runs with fdd_bluerov2_heavy.yaml) and its
    controller values for the controller (rov_control.controller_settings
    VEHICLE_CONTROLLER_FILES); none for the others, for `paper` and for a lab's own file (its
    calibration comes with --params).
    """
    if not vehicle or n.package not in ('rov_fdd', 'rov_control'):
        return []
    if n.package == 'rov_fdd':
        from rov_fdd.config import vehicle_fdd_file as profile_file
    else:
        from rov_control.controller_settings import vehicle_controller_file as profile_file
    path = profile_file(vehicle)
    return [str(path)] if path is not None else []


def params_overlay(path: str | Path) -> list[str]:
    """
    Check a user's parameter file (run_graph --params, launch params:=).

    Return the names of the graph's nodes it has values for; ValueError in one line when the file
    cannot be read, is not a ROS 2 parameter file or names none of them.
    """
    overrides = ParamOverrides()
    for name, params in read_param_file(path).items():  # ParamFileError (a ValueError): why
        overrides.add(name, params)
    named = [n.name for n in NODES if overrides.for_node('/' + n.name)]
    # a file for a vehicle driver alone (its node takes it when run_graph --driver starts it)
    drivers = [n.name for n in VEHICLE_DRIVERS.values() if overrides.for_node('/' + n.name)]
    if not (named or drivers):
        nodes = [*NODES, *VEHICLE_DRIVERS.values()]
        raise ValueError(
            f"{path}: names none of the graph's nodes ({', '.join(n.name for n in nodes)}, "
            "or '/**' for all)"
        )
    return named or drivers


def effective_parameters(ros_args: list[str], node_name: str) -> dict[str, Any]:
    """
    Return the parameter overrides a node named ``node_name`` gets from its ``--ros-args``.

    Their --params-file and -p in order, by rcl's rules (ros_param_file.ParamOverrides): what
    run_graph itself reads of the parameters it passes (the report's c3, the vehicle).
    """
    overrides = ParamOverrides()
    args = iter(ros_args)
    for flag in args:
        if flag == '--params-file':
            overrides.add_file(next(args))
        elif flag in ('-p', '--param'):
            name, _, text = next(args).partition(':=')
            node, _, name = name.rpartition(':')
            overrides.add(node or '/**', {name: parse_value(text)})
    return overrides.for_node('/' + node_name)


ODOM_RATE_PARAMETERS = {
    SIMULATOR: 'odom_rate_hz',
    CONTROLLER: 'realtime_rate_hz',
    'ardusub_driver_node': 'odometry_rate_hz',
}
"""run_graph --odom-rate, launch odom_rate:=: the simulator's /rov/odom rate (sim.yaml
odom_rate_hz), the rate the ArduSub driver asks the autopilot for (SET_MESSAGE_INTERVAL,
ardusub_driver.yaml odometry_rate_hz) and the rate the controller expects (controller.yaml
realtime_rate_hz, its gap statistic). The FDD nodes take no rate: they work on the stamps that
arrive (rov_fdd.sampling). A lab's own driver publishes at its source's rate."""


def odom_rate(option: str | float | None) -> float | None:
    """
    Return the rate of run_graph --odom-rate / launch odom_rate:= in Hz (None or '': not given).

    ValueError in one line unless it is a finite number > 0 (the simulator checks that it divides
    its physics rate_hz).
    """
    return _number_option(
        option, 'odometry rate', 'a rate in Hz', 'a rate > 0 Hz', lambda rate: rate > 0.0
    )


def _number_option(option, what: str, expected: str, in_range: str, ok) -> float | None:
    """Return an option's finite number with ok(number) (None or '': None); else ValueError."""
    if option is None or option == '':
        return None
    try:
        value = float(option)
    except (TypeError, ValueError):
        raise ValueError(f'{what} {option!r}: expected {expected}') from None
    if not (math.isfinite(value) and ok(value)):
        raise ValueError(f'{what} {option!r}: expected {in_range}')
    return value


def odom_rate_parameters(n: GraphNode, rate: float | None) -> dict[str, float]:
    """Return the parameters --odom-rate sets on node `n` ({} without a rate or for the others)."""
    name = ODOM_RATE_PARAMETERS.get(n.executable)
    return {name: float(rate)} if name and rate is not None else {}


PLANT_ERROR_PARAMETER = 'plant_error'
"""run_graph --plant-error, launch plant_error:=: the simulator's plant/model error bound (sim.yaml
plant_error; rov_sim.plant_error). The other nodes keep the profile: the model."""


def plant_error(option: str | float | None) -> float | None:
    """
    Return the bound of run_graph --plant-error / launch plant_error:= (None or '': not given).

    ValueError in one line unless it is a fraction in [0, 1).
    """
    return _number_option(
        option,
        'plant error',
        'a fraction, e.g. 0.15',
        'a fraction in [0, 1)',
        lambda bound: 0.0 <= bound < 1.0,
    )


def plant_error_parameters(n: GraphNode, bound: float | None) -> dict[str, float]:
    """Return the parameter --plant-error sets on node `n` (the simulator's; {} otherwise)."""
    return {PLANT_ERROR_PARAMETER: bound} if n.executable == SIMULATOR and bound else {}


DISCOVERY_VARIABLE = 'ROS_AUTOMATIC_DISCOVERY_RANGE'
DISCOVERY = {'localhost': 'LOCALHOST', 'subnet': 'SUBNET'}
"""run_graph --discovery, launch discovery:=: the ROS_AUTOMATIC_DISCOVERY_RANGE of the graph."""


def discovery_range(option: str | None, environ) -> tuple[str, str]:
    """
    Return (ROS_AUTOMATIC_DISCOVERY_RANGE of the graph, where it comes from).

    The option (a key of DISCOVERY; None or '': not given) first ('option'), then the range the
    environment sets ('environment'), else LOCALHOST ('default'): a graph never joins a network's
    by chance; a vehicle driver on another computer needs SUBNET. ValueError for another option.
    """
    if option:
        if option not in DISCOVERY:
            raise ValueError(f'discovery {option!r}: expected one of {", ".join(DISCOVERY)}')
        return DISCOVERY[option], 'option'
    if environ.get(DISCOVERY_VARIABLE):
        return environ[DISCOVERY_VARIABLE], 'environment'
    return DISCOVERY['localhost'], 'default'


def ros_argument(name: str, value: Any) -> str:
    """
    Return `name:=value` for `--ros-args -p`, typed as rcl's YAML reads it back.

    `name:=value` for `--ros-args -p`, the value written so that rcl's YAML reads it back as the
    same type and number (JSON: strings quoted, floats in their shortest exact form; a NaN or
    infinity as YAML's .nan / .inf, which JSON lacks: a waypoint's psi NaN = along the leg).
    """
    return f'{name}:={_yaml_value(value)}'


def _yaml_value(value: Any) -> str:
    """JSON of value, with non-finite floats (also in a list) written as YAML's .nan / .inf."""
    if isinstance(value, float) and not math.isfinite(value):
        return '.nan' if math.isnan(value) else ('.inf' if value > 0 else '-.inf')
    if isinstance(value, (list, tuple)):
        return '[' + ', '.join(_yaml_value(v) for v in value) + ']'
    return json.dumps(value)


RUNNER = 'recorder'
"""In a layout, the process of whoever starts the graph (run_graph: its recorder and the nodes
grouped with it)."""

LAYOUTS = {
    'per-node': tuple((n.executable,) for n in NODES) + ((RUNNER,),),
    'composed': (
        (SIMULATOR, CONTROLLER, RUNNER),
        ('detector_node', 'supervisor_node', 'isolator_node'),
    ),
    'single': (tuple(n.executable for n in NODES) + (RUNNER,),),
}
"""The process layouts: each a tuple of process groups, each group the executables of the nodes
that share one process and one executor (each still its own node, with its own name,
parameters and topics), RUNNER marking run_graph's own process.

composed: the lockstep pair (simulator -> controller -> simulator, every step) and the recorder
in one process, so the pair's hand-offs and the recorder's samples of them never leave the
process; the FDD chain (detector -> supervisor every step, the isolator in AFD phases) in a
second process, on the other CPU, up to `supervisor_lag_steps` behind (lockstep protocol 2), so
the two CPUs work in parallel: on the embedded runtime the fastest of the three on the 2-core
machine (scripts/bench_graph.py; the README's speed table, docs/PERFORMANCE.md);
docs/ARCHITECTURE.md, Process layouts."""

DEFAULT_LAYOUT = {'dds': 'composed', 'rclpy': 'per-node'}
"""The default layout on each backend (rov_msgs_py.ros.BACKEND), the fastest of the paper run on
the 2-core machine (scripts/bench_graph.py, README's speed table). Embedded runtime: composed
(above). rclpy: per-node: rclpy's executor costs more per callback than a hop between processes
costs, so several nodes on one executor are slower than the same nodes on two CPUs."""


def default_layout(backend: str) -> str:
    """Return the default layout for a backend ('dds' or 'rclpy': DEFAULT_LAYOUT)."""
    try:
        return DEFAULT_LAYOUT[backend]
    except KeyError:
        raise ValueError(
            f'unknown backend {backend!r} (expected one of {", ".join(DEFAULT_LAYOUT)})'
        ) from None


def layout_groups(layout: str, no_sim: bool = False) -> list[tuple[str, ...]]:
    """
    Return the process groups of a layout (LAYOUTS).

    Without the simulator when a vehicle driver provides /rov/odom (``no_sim``), and without
    groups left empty.
    """
    if layout not in LAYOUTS:
        raise ValueError(f'unknown layout {layout!r} (expected one of {", ".join(LAYOUTS)})')
    groups = []
    for group in LAYOUTS[layout]:
        kept = tuple(e for e in group if not (no_sim and e == SIMULATOR))
        if kept:
            groups.append(kept)
    return groups


MODES = ('lockstep', 'realtime')
"""The run modes: lockstep (the simulator steps when the controller answered, on its /clock) and
realtime (every node on the samples' own stamps; a vehicle driver's wall clock)."""


def run_mode(sim: bool, mode: str | None = None) -> str:
    """
    Return ``mode`` when it is given, else lockstep with the simulator and realtime without.

    Without the simulator (run_graph --no-sim, launch sim:=false) the vehicle side is a driver on
    wall time that publishes /rov/odom best effort and no /clock: lockstep nodes would subscribe it
    reliable, match no publisher and never answer. Lockstep without the simulator is still
    legitimate when given explicitly: a lockstep simulator started elsewhere, publishing /clock.
    """
    if mode is None or mode == '':
        return 'lockstep' if sim else 'realtime'
    if mode not in MODES:
        raise ValueError(f'mode {mode!r}: expected one of {", ".join(MODES)}')
    return mode


VEHICLE_DRIVERS = {
    'vehicle': GraphNode(
        'rov_driver',
        'vehicle_driver_node',
        'rov_vehicle_driver',
        'vehicle_driver.yaml',
        'rov_driver.vehicle_driver_node:VehicleDriverNode',
    ),
    'ardusub': GraphNode(
        'rov_driver',
        'ardusub_driver_node',
        'rov_ardusub_driver',
        'ardusub_driver.yaml',
        'rov_driver.ardusub_driver_node:ArduSubDriverNode',
    ),
}
"""The vehicle drivers that run in place of the simulator: the project's own (a lab's navigation
and thruster outputs: rov_driver vehicle_driver_node) and the ArduSub one (MAVLink); started by
run_graph --driver ardusub and launch driver:=vehicle | ardusub."""
LAUNCH_DRIVERS = ('sim', *VEHICLE_DRIVERS)
SITL_VEHICLE = 'ardusub_sitl'
"""The vehicle profile of ArduSub SITL: with it the ArduSub driver applies the scenario's events
to SITL (rov_driver.sitl_events)."""


def driver_parameters(
    driver: str, mavlink: str | None, vehicle: Path | None, scenario: str
) -> dict[str, str]:
    """
    Return the parameters a vehicle driver gets from run_graph's options / the launch arguments.

    The ArduSub driver: `mavlink_url` (--mavlink, mavlink:=) when given; with a vehicle profile,
    `vehicle_file`, and with ardusub_sitl's also `sitl_scenario` (the scenario's faults and pushes
    go to SITL at their times). The project's vehicle driver: `vehicle_file` (its thrusters.u_max).
    """
    out: dict[str, str] = {}
    if driver == 'ardusub' and mavlink:
        out['mavlink_url'] = mavlink
    if vehicle is not None:
        out[VEHICLE_PARAMETER] = str(vehicle)
        if driver == 'ardusub' and Path(vehicle).stem == SITL_VEHICLE:
            out['sitl_scenario'] = str(scenario)
    return out


def launch_driver(sim: str, driver: str, mavlink: str) -> str | None:
    """
    Return graph.launch.py's vehicle side: 'sim', 'vehicle', 'ardusub', or None (sim:=false).

    driver:= decides when given (sim:= then only may not contradict it); '' follows sim:= (true:
    the simulator; false: a driver started elsewhere). mavlink:= needs driver:=ardusub, as
    run_graph's --mavlink needs --driver ardusub. ValueError names the launch argument.
    """
    driver = driver.strip()
    if driver and driver not in LAUNCH_DRIVERS:
        raise ValueError(f'driver:={driver}: expected one of {", ".join(LAUNCH_DRIVERS)}')
    if mavlink.strip() and driver != 'ardusub':
        raise ValueError("mavlink:= is the ArduSub driver's link: add driver:=ardusub")
    with_sim = launch_timing(sim, '', '')[0]
    if driver == 'sim' and not with_sim:
        raise ValueError('sim:=false contradicts driver:=sim')
    if driver:
        return driver
    return 'sim' if with_sim else None


def launch_timing(sim: str, mode: str, use_sim_time: str) -> tuple[bool, str, bool]:
    """
    Return (simulator started, mode, use_sim_time) from graph.launch.py's launch arguments.

    The launch file's rule, as run_graph's: ``mode`` '' is run_mode's default (sim:=false:
    realtime); ``use_sim_time`` '' follows a /clock that exists: true with the simulator or with
    an explicit lockstep (an external lockstep simulator), false otherwise (a vehicle's wall
    clock). ValueError names a launch argument that is not a boolean or a mode.
    """

    def boolean(name: str, text: str) -> bool:
        value = text.strip().lower()
        if value in ('true', '1', 'yes'):
            return True
        if value in ('false', '0', 'no'):
            return False
        raise ValueError(f'{name}:={text}: expected true or false')

    with_sim = boolean('sim', sim)
    try:
        resolved = run_mode(with_sim, mode.strip())
    except ValueError:
        raise ValueError(f'mode:={mode}: expected one of {", ".join(MODES)}') from None
    if use_sim_time.strip() == '':
        sim_time = with_sim or resolved == 'lockstep'
    else:
        sim_time = boolean('use_sim_time', use_sim_time)
    return with_sim, resolved, sim_time
