"""
What a run of run_graph is, decided before anything starts.

The scenario and its duration, the output folder, the ROS domain and discovery range, the numbers
the report needs (c3, the vehicle, its mass) and the simulator's odometry rate; `say_what_runs`
prints the first two lines of a run.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import os
from pathlib import Path
import sys

from rov_bringup.graph import (
    CONTROLLER,
    controller_parameters,
    discovery_range,
    DISCOVERY_VARIABLE,
    effective_parameters,
    node,
    params_overlay,
    SIMULATOR,
    VEHICLE_PARAMETER,
    vehicle_profile,
)
from rov_bringup.process_layout import node_arguments
from rov_bringup.run_options import MAX_DOMAIN_ID, scenario_label


@dataclass
class RunSetup:
    """What a run is, decided before anything starts."""

    controller: dict
    overlaid: list
    duration: float
    sim_ends_run: bool  # the simulator ends the run (exits at the scenario's end)
    out: Path
    discovery: str  # the range and where it came from, as said
    domain: str
    c3: float
    vehicle: str | None
    mass: object
    odometry: str  # a note on the simulator's odometry rate ('' at every step)


def prepare(a: argparse.Namespace, results: Path) -> RunSetup | int:
    """Load the scenario and decide the run's numbers; an exit status if they are wrong."""
    from rov_scenario.scenario import load_scenario, ScenarioError

    try:
        scenario = load_scenario(a.scenario)
        controller = controller_parameters(scenario)
        overlaid = params_overlay(a.params) if a.params else []
        a.vehicle_file = vehicle_profile(a.vehicle) if a.vehicle else None
    except (ScenarioError, ValueError) as exc:
        print(f'run_graph: {exc}', file=sys.stderr)
        return 2
    duration = a.duration if a.duration is not None else scenario.duration_s
    # the simulator ends the run (exits at the scenario's end), or the run is cut at --duration
    sim_ends_run = not a.no_sim and duration >= scenario.duration_s - 1e-9
    out = a.out or results / scenario_label(a.scenario)
    out.mkdir(parents=True, exist_ok=True)
    network = network_settings(a)
    if isinstance(network, int):
        return network
    c3, vehicle, mass = model_numbers(a)
    odometry = odometry_note(a)
    if isinstance(odometry, int):
        return odometry
    return RunSetup(
        controller, overlaid, duration, sim_ends_run, out, network[1], network[0], c3, vehicle,
        mass, odometry,
    )


def network_settings(a: argparse.Namespace) -> tuple[str, str] | int:
    """Set ROS_DOMAIN_ID (--domain) and the discovery range; (domain, discovery) or 2."""
    if a.domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(a.domain)
    # said at start and while --no-sim waits for a driver
    discovery, source = discovery_range(a.discovery, os.environ)
    os.environ[DISCOVERY_VARIABLE] = discovery
    discovery += {
        'default': " (run_graph's default; --discovery subnet for a vehicle driver on another "
        'computer)',
        'environment': f' (from {DISCOVERY_VARIABLE})',
        'option': '',
    }[source]
    domain = os.environ.get('ROS_DOMAIN_ID', '') or '0'
    if not (domain.isdigit() and 0 <= int(domain) <= MAX_DOMAIN_ID):
        print(
            f'run_graph: ROS_DOMAIN_ID={domain!r} is not a domain id in 0..{MAX_DOMAIN_ID} (use '
            '--domain N or set ROS_DOMAIN_ID)',
            file=sys.stderr,
        )
        return 2
    from rov_msgs_py.domain_claims import claim, CLAIMS, held_by_caller

    if not (held_by_caller(int(domain)) or claim(int(domain))):
        # a test's or another run_graph's domain on this host: their traffic would mix with ours
        print(
            f'run_graph: ROS_DOMAIN_ID {domain} is in use by another process on this host (a test '
            f'or another run_graph holds {CLAIMS / domain}); choose another with --domain N',
            file=sys.stderr,
        )
        return 2
    return domain, discovery


def model_numbers(a: argparse.Namespace) -> tuple[float, str | None, object]:
    """Return the isolator's c3, the controller's vehicle file and the mass diagonal."""
    from rov_model.model import DEFAULT_VEHICLE_FILE, inertia_matrix, ModelParameters

    isolator, ctrl = node('isolator_node'), node(CONTROLLER)
    c3 = float(
        effective_parameters(node_arguments(isolator, a, True, {}), isolator.name).get(
            'isolation.c3', float('nan')
        )
    )
    vehicle = effective_parameters(node_arguments(ctrl, a, True, {}), ctrl.name).get(
        VEHICLE_PARAMETER
    )
    mass = inertia_matrix(ModelParameters.from_yaml(vehicle or DEFAULT_VEHICLE_FILE)).diagonal()
    return c3, vehicle, mass


def odometry_note(a: argparse.Namespace) -> str | int:
    """Return the odometry rate's note said at start ('' at every step); 2 if it is wrong."""
    from ros_param_file import params_for_node
    from rov_sim.link_schedule import odometry_decimation

    if a.no_sim:
        return ''
    sim = node(SIMULATOR)
    sim_values = {
        **params_for_node(sim.params_path()),
        **effective_parameters(node_arguments(sim, a, True, {}), sim.name),
    }
    try:
        every = odometry_decimation(
            float(sim_values['rate_hz']), float(sim_values['odom_rate_hz'])
        )
    except ValueError as exc:
        print(f'run_graph: {exc}', file=sys.stderr)
        return 2
    if every > 1 or a.odom_rate is not None:
        return (
            f', odometry {float(sim_values["odom_rate_hz"]):g} Hz (every {every} physics '
            'steps; the command held between samples)'
        )
    return ''


def say_what_runs(a: argparse.Namespace, setup: RunSetup, backend: str) -> None:
    """Print the first two lines: scenario, mode, layout, network; vehicle and parameters."""
    from rov_model.model import DEFAULT_VEHICLE_FILE

    print(
        f'run_graph: scenario {scenario_label(a.scenario)} ({setup.duration:.0f} s), {a.mode}, '
        f'seed {a.seed}, '
        f'layout {a.layout}, backend {backend}, domain {os.environ.get("ROS_DOMAIN_ID", "0")}, '
        f'discovery {setup.discovery}',
        flush=True,
    )
    print(
        f'run_graph: vehicle {setup.vehicle or DEFAULT_VEHICLE_FILE}{setup.odometry}'
        + (f', parameters of {a.params} for {", ".join(setup.overlaid)}' if a.params else ''),
        flush=True,
    )
