#!/usr/bin/env python3
"""
A second, independent vehicle for tests.

Model (1)-(3) integrated by scipy's solve_ivp, on the wire.

Written apart from rov_sim (its plant, model and scenario code are not used): the equations are
typed in again from the paper, the vehicle and the scenario are read from their YAML files with
PyYAML. It honours only the topic contract of docs/ARCHITECTURE.md, like a real vehicle driver:
publishes /rov/odom (and /clock in lockstep), subscribes /rov/thrusters/cmd.

  (1)/(2)  p1 xdd   = (p2|c| + p3|s|)(V_cx - xd)|V_r| - p4 x + p5 V_cx |V_c| + T_x
           p1 ydd   = (p2|s| + p3|c|)(V_cy - yd)|V_r| - p4 y + p5 V_cy |V_c| + T_y
           p6 psidd = -p7 psid|psid| - p8 |V_c|^2 sin((psi - psi_c)/2) - p9 + M_z
  (3)      tau = R(psi) B_alpha W f,
           B_alpha = [[ca, ca, ca, ca], [-sa, -sa, sa, sa], [-l, l, -l, l]],
           l = l_x sa + l_y ca; thrust f_i: T f_i' = sat(u_i) - f_i (paper 5.1, first-order
           thrusters)

with c, s = cos psi, sin psi, V_r = V_c - (xd, yd) and psi_c = atan2(V_cy, V_cx). The state
[x, y, psi, xd, yd, psid, f1..f4] is integrated over each 1/rate step with the thruster command
held (zero-order hold). Scenario keys used: initial_state, current (nominal, changes), faults
(abrupt), noise, duration_s. Sensor noise: white, the sigmas of rov_sim's sim.yaml (the MPU-9250
class of the paper's 5.1).

--mode realtime: a wall-clock 200 Hz loop, odometry stamped with wall time (time.time()), no
  /clock, best-effort sensor-data QoS; scenario time counts from the process start.
--mode lockstep: /clock and odometry of step k (sim time k / rate), the step k -> k+1 when a
  thruster command arrives after odom_k; step 0 is re-published every 0.5 s until the first
  command, and `--timeout` wall seconds without one steps with the command held (a restarted
  controller, a graph that is not up yet).
Runs on past the scenario's end (the last conditions hold) until SIGINT/SIGTERM, as a vehicle does;
--exit-at-end stops it at duration_s.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import signal
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
import yaml

ROOT = Path(__file__).resolve().parent.parent
VEHICLE_FILE = ROOT / 'src/rov_model/rov_model/config/vehicle.yaml'
SCENARIO_DIR = ROOT / 'src/rov_scenario/rov_scenario/scenarios'
SIGMA = np.array(
    [0.01, 0.01, 1.0e-3, 1.0e-3, 1.0e-3, 1.745e-3]
)  # x, y m; psi rad; xd, yd m/s; psid rad/s (sim.yaml)


class Vehicle:
    """The plant of the module docstring (pure)."""

    def __init__(self, vehicle_file: Path, scenario: dict, seed: int, rate_hz: float) -> None:
        doc = yaml.safe_load(Path(vehicle_file).read_text())['/**']['ros__parameters']
        v, th = doc['vehicle'], doc['thrusters']
        self.p = [float(v[f'p{i}']) for i in range(1, 10)]
        a, lx, ly = float(v['alpha']), float(v['l_x']), float(v['l_y'])
        ca, sa, arm = math.cos(a), math.sin(a), lx * math.sin(a) + ly * math.cos(a)
        self.b_alpha = np.array([[ca, ca, ca, ca], [-sa, -sa, sa, sa], [-arm, arm, -arm, arm]])
        self.u_max, self.tc = float(th['u_max']), float(th['time_constant'])
        self.dt = 1.0 / rate_hz
        cur = scenario.get('current', {})
        self.nominal = [float(c) for c in cur.get('nominal', [0.0, 0.0])]
        self.changes = [
            (float(c['t_start']), float(c['t_end']), [float(x) for x in c['value']])
            for c in cur.get('changes', [])
        ]
        self.faults = [
            (float(f['t']), int(f['thruster']) - 1, float(f['w']))
            for f in scenario.get('faults', [])
        ]
        self.noise = bool(scenario.get('noise', False))
        self.duration = float(scenario['duration_s'])
        ini = scenario['initial_state']
        self.state = np.array([*ini['x1'], *ini['x2'], 0.0, 0.0, 0.0, 0.0], dtype=float)
        self.k = 0
        self.rng = np.random.default_rng(seed)

    @property
    def t(self) -> float:
        return self.k * self.dt

    def current(self, t: float):
        for t0, t1, value in self.changes:
            if t0 <= t < t1:
                return value
        return self.nominal

    def health(self, t: float) -> np.ndarray:
        w = np.ones(4)
        for tf, i, wi in self.faults:
            if t >= tf:
                w[i] = wi
        return w

    def _rhs(self, _t, s, u, vc, w):
        p1, p2, p3, p4, p5, p6, p7, p8, p9 = self.p
        x, y, psi, xd, yd, psid = s[:6]
        f = s[6:]
        c, sn = math.cos(psi), math.sin(psi)
        b = np.array([[c, -sn, 0.0], [sn, c, 0.0], [0.0, 0.0, 1.0]]) @ self.b_alpha
        tx, ty, mz = b @ (w * f)
        vcx, vcy = vc
        rx, ry = vcx - xd, vcy - yd
        vr, vcn = math.hypot(rx, ry), math.hypot(vcx, vcy)
        xdd = ((p2 * abs(c) + p3 * abs(sn)) * rx * vr - p4 * x + p5 * vcx * vcn + tx) / p1
        ydd = ((p2 * abs(sn) + p3 * abs(c)) * ry * vr - p4 * y + p5 * vcy * vcn + ty) / p1
        psidd = (
            -p7 * psid * abs(psid)
            - p8 * vcn * vcn * math.sin((psi - math.atan2(vcy, vcx)) / 2.0)
            - p9
            + mz
        ) / p6
        fd = (u - f) / self.tc if self.tc > 0.0 else np.zeros(4)
        return [xd, yd, psid, xdd, ydd, psidd, *fd]

    def step(self, u) -> None:
        t = self.t
        u = np.clip(np.asarray(u, dtype=float), -self.u_max, self.u_max)
        sol = solve_ivp(
            self._rhs,
            (t, t + self.dt),
            self.state,
            method='RK45',
            rtol=1e-8,
            atol=1e-6,
            args=(u, self.current(t), self.health(t)),
        )
        self.state = sol.y[:, -1]
        self.k += 1

    def measure(self) -> np.ndarray:
        m = self.state[:6].copy()
        if self.noise:
            m += SIGMA * self.rng.standard_normal(6)
        return m


def scenario_doc(name: str) -> dict:
    path = Path(name) if name.endswith(('.yaml', '.yml')) else SCENARIO_DIR / f'{name}.yaml'
    return yaml.safe_load(path.read_text())


def odometry(msg_cls, t: float, m: np.ndarray):
    """nav_msgs/Odometry of the contract: pose in world, twist in base_link (REP 105)."""
    o = msg_cls()
    sec = math.floor(t)
    o.header.stamp.sec, o.header.stamp.nanosec = (
        int(sec),
        int(round((t - sec) * 1e9)) % 1_000_000_000,
    )
    o.header.frame_id, o.child_frame_id = 'world', 'base_link'
    x, y, psi, xd, yd, psid = m.tolist()
    o.pose.pose.position.x, o.pose.pose.position.y = x, y
    o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(psi / 2.0), math.cos(psi / 2.0)
    c, s = math.cos(psi), math.sin(psi)
    o.twist.twist.linear.x, o.twist.twist.linear.y = c * xd + s * yd, -s * xd + c * yd
    o.twist.twist.angular.z = psid
    return o


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='realtime')
    ap.add_argument('--scenario', default='paper')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--rate', type=float, default=200.0)
    ap.add_argument(
        '--timeout',
        type=float,
        default=1.0,
        help='lockstep: wall s without a command before stepping',
    )
    ap.add_argument('--exit-at-end', action='store_true', help="stop at the scenario's duration_s")
    a = ap.parse_args(argv)

    from rov_msgs_py import ros
    from rov_msgs_py.msg import Clock, Float64MultiArray, Odometry

    veh = Vehicle(VEHICLE_FILE, scenario_doc(a.scenario), a.seed, a.rate)
    ros.init(args=None)
    node = ros.Node('vehicle_standin')
    reliable = ros.ReliabilityPolicy.RELIABLE
    if a.mode == 'lockstep':
        odom_qos = ros.QoSProfile(
            history=ros.HistoryPolicy.KEEP_LAST,
            depth=400,
            reliability=reliable,
            durability=ros.DurabilityPolicy.VOLATILE,
        )
    else:
        odom_qos = ros.QoSProfile(
            history=ros.HistoryPolicy.KEEP_LAST,
            depth=5,
            reliability=ros.ReliabilityPolicy.BEST_EFFORT,
            durability=ros.DurabilityPolicy.VOLATILE,
        )
    cmd_qos = ros.QoSProfile(
        history=ros.HistoryPolicy.KEEP_LAST,
        depth=10,
        reliability=reliable,
        durability=ros.DurabilityPolicy.VOLATILE,
    )
    odom_pub = node.create_publisher(Odometry, '/rov/odom', odom_qos)
    clock_pub = node.create_publisher(Clock, '/clock', cmd_qos) if a.mode == 'lockstep' else None
    state = {
        'u': np.zeros(4),
        'commands': 0,
        'published_wall': time.monotonic(),
        'done': False,
        'start_wall': time.time(),
    }

    def publish() -> None:
        t = veh.t if a.mode == 'lockstep' else state['start_wall'] + veh.t
        if clock_pub is not None:
            c = Clock()
            c.clock.sec, c.clock.nanosec = (
                int(math.floor(t)),
                int(round((t - math.floor(t)) * 1e9)) % 1_000_000_000,
            )
            clock_pub.publish(c)
        odom_pub.publish(odometry(Odometry, t, veh.measure()))
        state['published_wall'] = time.monotonic()
        if a.exit_at_end and veh.t >= veh.duration - 1e-9:
            state['done'] = True

    def advance() -> None:
        if not state['done']:
            veh.step(state['u'])
            publish()

    def on_command(msg) -> None:
        try:
            u = np.array([float(v) for v in msg.data])
        except (TypeError, ValueError):
            return
        if u.shape != (4,) or not np.all(np.isfinite(u)):
            node.get_logger().warn(f'ignored thruster command {list(msg.data)!r}')
            return
        state['u'] = u
        state['commands'] += 1
        if a.mode == 'lockstep':
            advance()

    node.create_subscription(Float64MultiArray, '/rov/thrusters/cmd', on_command, cmd_qos)
    steady = ros.Clock(clock_type=ros.ClockType.STEADY_TIME)
    if a.mode == 'lockstep':

        def watchdog() -> None:
            idle = time.monotonic() - state['published_wall']
            if state['commands'] == 0 and idle >= 0.5:
                publish()  # step 0 again until someone answers
            elif state['commands'] > 0 and idle >= a.timeout:
                advance()

        node.create_timer(0.05, watchdog, clock=steady)
        publish()
    else:
        # the step whose wall time has come (catches up after a late wake-up instead of drifting)
        def tick() -> None:
            while not state['done'] and time.time() - state['start_wall'] >= veh.t + veh.dt:
                advance()

        node.create_timer(1.0 / a.rate / 2.0, tick, clock=steady)
        publish()
    node.get_logger().info(
        f'vehicle stand-in: {a.mode}, scenario {a.scenario}, {a.rate:g} Hz, seed {a.seed}; '
        f'mission time 0 at stamp {0.0 if a.mode == "lockstep" else state["start_wall"]:.6f} s'
    )

    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    executor = ros.executors.SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while ros.ok() and not state['done']:
            executor.spin_once(timeout_sec=0.05)
        node.get_logger().info(f'stopped at t = {veh.t:.3f} s ({state["commands"]} commands)')
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        ros.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
