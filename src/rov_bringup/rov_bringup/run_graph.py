#!/usr/bin/env python3
"""
Run the whole node graph on a scenario and write summary.json, figures, Table 2 and an MCAP.

The nodes run in the process layout of `--layout` (rov_bringup.graph.LAYOUTS): `composed` (the
default on the embedded runtime: the simulator, the controller and the recorder in this process,
the FDD chain in one `rov_container` process), `per-node` (the default on rclpy: every node its
own process: where ROS 2 is sourced, the executable `ros2 run` would start, the console scripts
otherwise) or `single` (all
nodes in this process on one executor; `--in-process` is an alias). graph.DEFAULT_LAYOUT says why.
`--no-sim` leaves the vehicle side to a real driver (or a simulator started elsewhere) that
honours the topic contract; it runs in realtime mode unless `--mode` says otherwise, and
`--mode lockstep` with it is refused when no /clock is heard (rov_bringup.graph.run_mode).
The recorder runs in this process. The nodes and their parameter files are rov_bringup.graph's.
See README.md.
A node process that crashes is restarted (rov_bringup.restarts.RestartPolicy: --max-restarts per
node, logged); node processes die with the runner, even when it is SIGKILLed (PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys

from rov_bringup.graph import default_layout
from rov_bringup.process_layout import (  # noqa: F401 (run_graph's names before the split)
    ardusub_clock,
    ardusub_command,
    ARDUSUB_DRIVER,
    build_in_process_nodes,
    group_command,
    node_arguments,
    node_command,
    READY_TOPIC,
    restart_command,
    ros2_available,
    START_TIMEOUT_S,
)
from rov_bringup.processes import (  # noqa: F401 (run_graph's names before the split)
    CPU_GROUPS,
    cpu_layout,
    fifo_priority,
    pin_process,
    RT_NODES,
    set_fifo,
    start_sitl,
    stop_processes,
    stop_sitl,
)
from rov_bringup.recorder_drain import (  # noqa: F401 (run_graph's names before the split)
    BACKLOG_DRAIN_S,
    CLOCK_WAIT_S,
    CUT_DRAIN_S,
    CUT_TOLERANCE_S,
    drain,
    DRAIN_MAX_S,
    NO_ODOM_NOTICE_S,
    Progress,
    RECORDER_BATCH_S,
    wait_for_clock,
    wait_for_publisher,
    wait_until,
)
from rov_bringup.run_loop import GraphRun
from rov_bringup.run_options import (  # noqa: F401 (run_graph's names before the split)
    DRIVERS,
    MAX_DOMAIN_ID,
    parse_args,
    scenario_label,
)
from rov_bringup.run_setup import prepare, RunSetup, say_what_runs


def run(a: argparse.Namespace, results: Path = Path('results')) -> int:
    """Run the graph; its outputs go to --out, else to results/<scenario>."""
    from rov_bringup.recorder import GraphRecorder
    from rov_msgs_py import ros

    setup = prepare(a, results)
    if isinstance(setup, int):
        return setup
    a.layout = a.layout or default_layout(ros.BACKEND)
    a.in_process = a.layout == 'single'
    if not a.quiet:
        say_what_runs(a, setup, ros.BACKEND)
    progress = Progress(setup.duration, a.quiet)
    ros.init(args=None)
    recorder = GraphRecorder(
        None if a.no_mcap else setup.out / 'recording.mcap',
        on_status=progress.status,
        record_truth=not a.no_sim,
        origin_at_odometry=ardusub_clock(a),  # SITL's clock starts at boot, the mission later
    )
    executor = ros.executors.SingleThreadedExecutor()
    executor.add_node(recorder)
    cpus = place_on_cpus(a)
    use_sim_time = (
        not a.no_sim or ardusub_clock(a) or wait_for_clock(executor, recorder, CLOCK_WAIT_S)
    )
    if a.no_sim and a.mode == 'lockstep' and not use_sim_time:
        return refuse_lockstep_without_clock(executor, recorder)
    if a.no_sim and not a.quiet:
        say_no_sim_time(a, use_sim_time)
    graph = GraphRun(a, executor, recorder, cpus, use_sim_time, setup.controller)
    graph.run(setup.duration, setup.sim_ends_run, progress, setup.out,
              (setup.domain, setup.discovery))
    record = graph.record(scenario_label(a.scenario), setup.c3, setup.mass, setup.duration)
    summary = write_results(a, record, setup)
    if not a.quiet:
        say_results(summary, recorder, setup.out, graph.total_wall)
    if graph.failed:
        print('run_graph: ' + '; '.join(graph.failed), file=sys.stderr)
        return 1
    return 0


def place_on_cpus(a: argparse.Namespace) -> dict:
    """--cpu-affinity auto (lockstep, per-node): each process's CPUs, this one pinned now."""
    layout = {}
    if (
        a.cpu_affinity == 'auto'
        and a.mode == 'lockstep'
        and a.layout == 'per-node'
        and hasattr(os, 'sched_getaffinity')
    ):
        layout = cpu_layout(os.sched_getaffinity(0))
        if layout and not pin_process(os.getpid(), layout['recorder']):
            layout = {}
        if layout and not a.quiet:
            print(
                'run_graph: CPUs '
                + ', '.join(f'{name} {sorted(c)}' for name, c in layout.items()),
                flush=True,
            )
    return layout


def refuse_lockstep_without_clock(executor, recorder) -> int:
    """--no-sim --mode lockstep with no /clock heard: say why, shut down, 2."""
    from rov_msgs_py import ros

    # lockstep nodes subscribe /rov/odom reliable: a driver's best-effort odometry matches
    # none of them, and the run would record the vehicle and command nothing
    print(
        f'run_graph: --no-sim --mode lockstep needs a lockstep simulator publishing /clock, '
        f'and none was heard within {CLOCK_WAIT_S:g} s; a vehicle driver runs on wall time: '
        'use --mode realtime (the default with --no-sim)',
        file=sys.stderr,
    )
    executor.remove_node(recorder)
    recorder.close()
    recorder.destroy_node()
    ros.try_shutdown()
    return 2


def say_no_sim_time(a: argparse.Namespace, use_sim_time: bool) -> None:
    """--no-sim: say whether the nodes run on a driver's /clock or on wall time."""
    print(
        'run_graph: --no-sim: '
        + (
            (
                "the ArduSub driver's /clock (the autopilot's time), nodes on it"
                if ardusub_clock(a)
                else '/clock found, nodes on its time'
            )
            if use_sim_time
            else 'no /clock, nodes on wall time'
        )
        + (
            ''
            if getattr(a, 'mode_given', True)
            else f', {a.mode} (the default with --no-sim)'
        ),
        flush=True,
    )


def write_results(a: argparse.Namespace, record, setup: RunSetup) -> dict:
    """summary.json, Table 2, the time series and (unless --no-figures) the figures."""
    from rov_bringup.run_report import write_figures, write_summary, write_table2, write_timeseries

    if getattr(a, 'plant_error', None):
        from rov_sim.plant_error import draw_plant_error

        record.extra['plant_error'] = draw_plant_error(a.plant_error, a.seed)  # the sim's draw
    summary = write_summary(record, setup.out)
    write_table2(summary, setup.c3, setup.out)
    write_timeseries(record, setup.out)
    if not a.no_figures:
        write_figures(record, summary, setup.out, setup.vehicle)
    return summary


def say_results(summary: dict, recorder, out: Path, total_wall: float) -> None:
    """Print the closing lines: the numbers, the faults, the AFD phases, what was recorded."""
    print(json.dumps({k: summary[k] for k in ('sim_time_s', 'wall_time_s', 'tracking_rmse_m')}))
    for fault in summary['injected_faults']:
        ramp = f', ramp {fault["ramp_s"]:g} s' if fault['ramp_s'] > 0.0 else ''
        print(f'  fault at {fault["t"]:.3f} s ({fault["source"]}): w = {fault["w"]}{ramp}')
    for i, ph in enumerate(summary['afd_phases'], 1):
        what = ph['decision'] + (
            f' (thruster {ph["isolated_thruster"]})' if ph['isolated_thruster'] else ''
        )
        what += f': {ph["reason"]}' if ph.get('reason') else ''
        print(
            f'  AFD {i}: detect {ph["t_detect"]:.2f} s, {what}, r={ph["r"]}, '
            f'w_hat={ph["w_hat"]}'
        )
    if recorder.time_origin is not None:
        print(
            f'run_graph: time origin {recorder.time_origin:.6f} s (the first stamp; the times '
            'above count from it)'
        )
    print('run_graph: recorded ' + ', '.join(f'{t} {n}' for t, n in recorder.counts.items()))
    print(f'run_graph: results in {out} ({total_wall:.1f} s wall including start-up)')


def main(argv=None, results: Path = Path('results')) -> int:
    """
    Run the graph from the command line.

    results: where --out defaults to (results/<scenario>; scripts/run_graph.py gives the
    repository's).
    """
    return run(parse_args(argv), results)


if __name__ == '__main__':
    sys.exit(main())
