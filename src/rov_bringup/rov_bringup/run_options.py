"""
run_graph's command line: the options and their checks.

`parse_args` is rov_bringup.run_graph's; the process layout and the run loop take the namespace
it returns (run_graph.py says what each option does to a run).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rov_bringup.graph import (
    DISCOVERY,
    DISCOVERY_VARIABLE,
    LAYOUTS,
    MODES,
    odom_rate,
    plant_error,
    run_mode,
)

MAX_DOMAIN_ID = 232
"""The largest ROS_DOMAIN_ID whose DDS ports fit in 16 bits (ROS 2 docs, "The ROS_DOMAIN_ID")."""
DRIVERS = ('sim', 'ardusub')


def parse_args(argv=None) -> argparse.Namespace:
    """Parse and check run_graph's options."""
    # no description: --help has always printed none (it was the first line of a docstring that
    # opens with a newline)
    p = argparse.ArgumentParser(prog='run_graph.sh')
    _run_options(p)
    _driver_options(p)
    _output_options(p)
    _process_options(p)
    return _checked(p, p.parse_args(argv))


def _run_options(p: argparse.ArgumentParser) -> None:
    """Add the scenario, mode, vehicle, parameters, odometry rate and discovery options."""
    p.add_argument(
        '--scenario', default='paper', help='bundled scenario name or a YAML path (default: paper)'
    )
    p.add_argument(
        '--mode',
        choices=MODES,
        default=None,
        help='lockstep (the default with the simulator) or realtime (the default with --no-sim: '
        'a vehicle driver runs on wall time); --no-sim --mode lockstep needs a lockstep '
        'simulator started elsewhere that publishes /clock',
    )
    p.add_argument(
        '--vehicle',
        default=None,
        help='vehicle profile, the vehicle_file of every node: a bundled name (paper, the '
        'default; bluerov2_heavy) or a YAML path',
    )
    p.add_argument(
        '--params',
        type=Path,
        default=None,
        help='a ROS 2 parameter file (node-name keys, /** for all) over the bundled ones: '
        '--params-file after theirs',
    )
    p.add_argument(
        '--odom-rate',
        type=float,
        default=None,
        metavar='HZ',
        help="the simulator's /rov/odom rate, Hz (default: sim.yaml odom_rate_hz, 200): every "
        'n-th physics step, n = rate_hz / HZ whole (10, 25, 50, 100, 200); with --driver '
        'ardusub the rate it asks the autopilot for (SET_MESSAGE_INTERVAL); the controller and '
        'the FDD chain follow the rate that arrives',
    )
    p.add_argument(
        '--plant-error',
        default=None,
        metavar='BOUND',
        help="plant/model error: the simulated plant's parameters times factors in "
        '[1 - BOUND, 1 + BOUND] drawn from --seed (e.g. 0.15; the closed loop draws the same); '
        'the controller and the FDD keep the profile',
    )
    p.add_argument(
        '--discovery',
        choices=tuple(DISCOVERY),
        default=None,
        help=f'{DISCOVERY_VARIABLE}: localhost (the default unless the environment sets it) or '
        'subnet (a vehicle driver on another computer)',
    )


def _driver_options(p: argparse.ArgumentParser) -> None:
    """Add the vehicle side's options: the simulator or the ArduSub driver, and SITL."""
    p.add_argument(
        '--driver',
        choices=DRIVERS,
        default='sim',
        help='sim (the simulator, the default) or ardusub: the ArduSub driver (rov_sim '
        'ardusub_driver_node, MAVLink on --mavlink) in place of the simulator, realtime',
    )
    p.add_argument(
        '--mavlink',
        default=None,
        help="--driver ardusub: the pymavlink URL (default: ardusub_driver.yaml's "
        'tcp:127.0.0.1:5760, SITL; udpin:0.0.0.0:14550 for a BlueROV2 behind BlueOS)',
    )
    p.add_argument(
        '--sitl',
        type=Path,
        default=None,
        help='--driver ardusub: start this ArduSub SITL binary too, as the ArduSub README says '
        '(rov_bringup config/sitl.yaml: frame, home, parameter file; --mavlink defaults to its '
        'SERIAL0); stopped after the driver. Never built or shipped here',
    )
    p.add_argument(
        '--sitl-defaults',
        type=Path,
        default=None,
        help="--sitl: SITL's parameter file (default: Tools/autotest/default_params/"
        'sub-6dof.parm in the ArduPilot tree above the binary)',
    )
    p.add_argument(
        '--sitl-speedup', type=float, default=None, help='--sitl: --speedup N (default 1)'
    )
    p.add_argument(
        '--sitl-instance',
        type=int,
        default=None,
        help="--sitl: -I N, SITL's ports move by 10 per instance (default: sitl.yaml's 0)",
    )


def _output_options(p: argparse.ArgumentParser) -> None:
    """Add the seed, output, domain, layout, --no-sim and duration options."""
    p.add_argument('--seed', type=int, default=0)
    p.add_argument(
        '--out', type=Path, default=None, help='output folder (default: results/<scenario>)'
    )
    p.add_argument(
        '--domain', type=int, default=None, help='ROS_DOMAIN_ID (default: inherited, else 0)'
    )
    p.add_argument(
        '--layout',
        choices=tuple(LAYOUTS),
        default=None,
        help='process layout (default: composed on the embedded runtime, per-node on rclpy: '
        'rov_bringup.graph.DEFAULT_LAYOUT)',
    )
    p.add_argument(
        '--in-process', action='store_true', help='all nodes in one process: --layout single'
    )
    p.add_argument(
        '--no-sim',
        action='store_true',
        help='no simulator: a vehicle driver provides /rov/odom (realtime unless --mode is given)',
    )
    p.add_argument(
        '--duration',
        type=float,
        default=None,
        help='stop after this much time (default: scenario)',
    )
    p.add_argument('--no-mcap', action='store_true', help='do not write the MCAP recording')
    p.add_argument('--no-figures', action='store_true', help='do not draw the PNG figures')


def _process_options(p: argparse.ArgumentParser) -> None:
    """Add the CPU placement, real-time priority, restart and quiet options."""
    p.add_argument(
        '--cpu-affinity',
        choices=('auto', 'off'),
        default='auto',
        help='lockstep, multi-process: processes that hand each step to each other share a CPU '
        '(auto, the default; see CPU_GROUPS) or the kernel places them (off)',
    )
    p.add_argument(
        '--rt-priority',
        type=int,
        default=0,
        help='realtime: run the processes of the 200 Hz loop (simulator, controller; detector and '
        'supervisor one below) under SCHED_FIFO at this priority, 1..99 (default 0: off; needs '
        'CAP_SYS_NICE; see RT_NODES)',
    )
    p.add_argument(
        '--max-restarts',
        type=int,
        default=3,
        help='restarts of a crashed node process before the run fails (default: 3)',
    )
    p.add_argument('--quiet', action='store_true')


def _checked(p: argparse.ArgumentParser, a: argparse.Namespace) -> argparse.Namespace:
    """Check the options against one another and fill in what follows from them."""
    if not 0 <= a.rt_priority <= 99:
        p.error(f'--rt-priority must be in 0..99, got {a.rt_priority}')
    if a.in_process and a.layout not in (None, 'single'):
        p.error(f'--in-process is --layout single, not {a.layout}')
    if a.in_process:
        a.layout = 'single'
    if a.domain is not None and not 0 <= a.domain <= MAX_DOMAIN_ID:
        p.error(f'--domain must be in 0..{MAX_DOMAIN_ID}, got {a.domain}')
    if a.mavlink is not None and a.driver != 'ardusub':
        p.error("--mavlink is the ArduSub driver's link: add --driver ardusub")
    if a.driver == 'ardusub':
        a.no_sim = True  # the driver is the vehicle side, on wall time
    if a.odom_rate is not None:
        try:
            a.odom_rate = odom_rate(a.odom_rate)
        except ValueError as exc:
            p.error(f'--odom-rate: {exc}')
        if a.no_sim and a.driver != 'ardusub':
            p.error("--odom-rate is the simulator's or the ArduSub driver's odometry rate: not "
                    "with --no-sim (the vehicle driver's rate is what arrives)")
    if a.plant_error is not None:
        try:
            a.plant_error = plant_error(a.plant_error)
        except ValueError as exc:
            p.error(f'--plant-error: {exc}')
        if a.no_sim:
            p.error("--plant-error is the simulated plant's: not with --no-sim")
    a.sitl_command = None
    if any(x is not None for x in (a.sitl, a.sitl_defaults, a.sitl_speedup, a.sitl_instance)):
        a.sitl_command = _sitl_options(p, a)
    a.mode_given = a.mode is not None
    a.mode = run_mode(sim=not a.no_sim, mode=a.mode)
    a.vehicle_file = None  # run(): the file of --vehicle
    return a


def _sitl_options(p: argparse.ArgumentParser, a: argparse.Namespace) -> list[str]:
    """Check --sitl*; return SITL's command line and default --mavlink to its SERIAL0."""
    from rov_bringup.sitl import find_defaults, sitl_command, sitl_url, SitlSettings

    if a.sitl is None:
        p.error('--sitl-defaults, --sitl-speedup and --sitl-instance go with --sitl PATH')
    if a.driver != 'ardusub':
        p.error('--sitl starts ArduSub SITL for the ArduSub driver: add --driver ardusub')
    if not a.sitl.is_file():
        p.error(f'--sitl {a.sitl}: no such file (an ArduSub SITL binary, e.g. build/sitl/bin/'
                'ardusub)')
    try:
        settings = SitlSettings.from_yaml().with_options(a.sitl_speedup, a.sitl_instance)
        defaults = a.sitl_defaults or find_defaults(a.sitl, settings.defaults)
    except ValueError as exc:
        p.error(str(exc))
    if not Path(defaults).is_file():
        p.error(f'--sitl-defaults {defaults}: no such file')
    if a.mavlink is None:
        a.mavlink = sitl_url(settings)
    return sitl_command(a.sitl.resolve(), Path(defaults).resolve(), settings)


def scenario_label(scenario: str) -> str:
    return Path(scenario).stem if scenario.endswith(('.yaml', '.yml')) else scenario
