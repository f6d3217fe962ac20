"""
A small MAVLink autopilot stand-in for the ArduSub driver's tests: pymavlink on loopback TCP.

It behaves as ../shared/ardusub/README.md measured ArduSub 4.5.0 SITL (vehicle system 1,
component 1, a TCP server like SITL's SERIAL0):
* HEARTBEAT at 1 Hz (MAV_TYPE_SUBMARINE, ArduPilot, armed flag, custom_mode);
* GCS failsafe: armed, a HEARTBEAT from system 255 seen, none for `failsafe_s` (2.5 s) -> disarm,
  STATUSTEXT 'MYGCS: 255, heartbeat lost';
* SET_MESSAGE_INTERVAL (us) streams ATTITUDE at once and LOCAL_POSITION_NED only `ekf_delay_s`
  after boot (the EKF origin), both stamped with time_boot_ms;
* RC_CHANNELS_OVERRIDE from system 255 only (ch1..8 65535 = ignore, ch9..18 0 = ignore), each value
  lapsing after RC_OVERRIDE_TIME (3 s): an output SERVOn_FUNCTION = 50 + k follows RC channel k and
  is 0 once it lapsed, armed or not; motor functions (32 + n) give 1500 (no pilot input);
* PARAM_REQUEST_READ / PARAM_SET -> PARAM_VALUE, COMMAND_LONG ARM_DISARM and DO_SET_MODE acked;
  `ignore_param_set(name, times)` drops the next `times` PARAM_SETs of name (no change, no
  PARAM_VALUE: a lost message or a vehicle that does not take it); `param_sets` lists every
  PARAM_SET received (name, value), dropped or not;
* SITL's fault and push parameters (SIM_ENGINE_FAIL/MUL, SIM_SHOVE_*, SIM_TWIST_*): each PARAM_SET
  of one is recorded in `sim_sets` (time_boot s, name, value); output SIM_ENGINE_FAIL + 1 gives
  (pwm - 1000) * SIM_ENGINE_MUL + 1000 (MUL 1: unchanged), as SITL 4.5 does; `engine_fail='mask'`:
  SIM_ENGINE_FAIL is an INT32 bitmask of outputs (bit n - 1 = output n), as ArduPilot 4.6+ has it.
On TCP its clock (time_boot_ms, the EKF delay) starts when the first client connects, as SITL's
simulation waits for a client on SERIAL0 [README]. `drop(seconds)` closes the link and refuses
connections that long, then boots again at the next connection (time_boot_ms from 0, disarmed,
parameters kept as saved). The servo outputs are logged for the tests.
`udp_peer=PORT`: datagrams to the driver's udpin port instead, as BlueOS sends them.

`Rig` / `rigs`: the driver node in-process on a stand-in's URL, with a peer node for the
controller's /rov/thrusters/cmd, /rov/odom and /diagnostics, all on one executor.
"""

import math
import os
import select
import socket
import threading
import time

os.environ.setdefault('MAVLINK20', '1')
from pymavlink import mavutil  # noqa: E402,I100
from rov_driver.ardusub_driver_node import ArduSubDriverNode  # noqa: E402
from rov_msgs_py import msg, qos, ros  # noqa: E402
from rov_msgs_py.topics import DIAGNOSTICS, ODOM, THRUSTER_CMD  # noqa: E402

MAV = mavutil.mavlink
DEFAULT_PARAMS = {
    **{f'SERVO{n}_FUNCTION': (32.0 + n, MAV.MAV_PARAM_TYPE_INT16) for n in range(1, 9)},
    'RC_OVERRIDE_TIME': (3.0, MAV.MAV_PARAM_TYPE_REAL32),
    'SYSID_MYGCS': (255.0, MAV.MAV_PARAM_TYPE_INT16),
    'SIM_ENGINE_FAIL': (0.0, MAV.MAV_PARAM_TYPE_INT8),
    'SIM_ENGINE_MUL': (1.0, MAV.MAV_PARAM_TYPE_REAL32),
    **{f'SIM_SHOVE_{a}': (0.0, MAV.MAV_PARAM_TYPE_REAL32) for a in 'XYZ'},
    **{f'SIM_TWIST_{a}': (0.0, MAV.MAV_PARAM_TYPE_REAL32) for a in 'XYZ'},
    'SIM_SHOVE_TIME': (0.0, MAV.MAV_PARAM_TYPE_INT32),
    'SIM_TWIST_TIME': (0.0, MAV.MAV_PARAM_TYPE_INT32),
}


class _Writer:
    def __init__(self) -> None:
        self.sock: socket.socket | None = None

    def write(self, buf: bytes) -> None:
        if self.sock is not None:
            try:
                self.sock.sendall(buf)
            except OSError:
                pass


class StandIn:
    """The autopilot of the module docstring; `start()`, then `stop()`."""

    def __init__(
        self,
        ekf_delay_s: float = 0.0,
        failsafe_s: float = 2.5,
        udp_peer: int | None = None,
        engine_fail: str = 'index',
    ) -> None:
        self.udp_peer = udp_peer
        self.ekf_delay_s = ekf_delay_s
        self.failsafe_s = failsafe_s
        self.params = {k: list(v) for k, v in DEFAULT_PARAMS.items()}
        self.engine_fail = engine_fail
        if engine_fail == 'mask':
            self.params['SIM_ENGINE_FAIL'][1] = MAV.MAV_PARAM_TYPE_INT32
        self.position = (3.0, -2.0, 0.5, 0.0, 1.0, 0.0)  # NED: x north, y east, z down; m/s
        self.attitude = (0.0, 0.0, math.pi / 2, 0.0, 0.0, 0.1)  # heading east, turning clockwise
        self.lock = threading.Lock()
        self.events: list[tuple] = []
        self.outputs: list[tuple[float, list[int]]] = []
        self.gcs_heartbeats: list[float] = []
        self.rc_overrides: list[list[int]] = []
        self.sim_sets: list[tuple[float, str, float]] = []
        self.manual_controls = 0
        self.param_sets: list[tuple[str, float]] = []
        self._ignored: dict[str, float] = {}
        self._writer = _Writer()
        self.mav = MAV.MAVLink(self._writer, srcSystem=1, srcComponent=1)
        self.mav.robust_parsing = True
        self._listen = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._listen.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._listen.bind(('127.0.0.1', 0))
        self.port = self._listen.getsockname()[1]
        self._listen.listen(1)
        self._client: socket.socket | None = None
        self._stop = threading.Event()
        self._down_until = 0.0
        self._boot()
        self._boot_at_connect = udp_peer is None
        self._thread = threading.Thread(target=self._run, name='ardusub-standin', daemon=True)

    @property
    def url(self) -> str:
        """Return the driver's URL: our TCP server, or udpin on the peer port we send to."""
        if self.udp_peer is not None:
            return f'udpin:127.0.0.1:{self.udp_peer}'
        return f'tcp:127.0.0.1:{self.port}'

    def _boot(self) -> None:
        now = time.monotonic()
        self.boot_t = now
        self.armed = False
        self.mode = 19  # MANUAL
        self.intervals: dict[int, float] = {}
        self._next_send: dict[int, float] = {}
        self._next_hb = now
        self.rc: dict[int, tuple[int, float]] = {}
        self._last_gcs: float | None = None

    def start(self) -> 'StandIn':
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self._close_client()
        self._listen.close()

    def drop(self, seconds: float) -> None:
        """Close the link, refuse connections for `seconds`, then boot again."""
        with self.lock:
            self._down_until = time.monotonic() + seconds
            self.events.append(('drop', seconds))

    def garbage(self, data: bytes) -> None:
        """Send bytes that are no MAVLink message."""
        with self.lock:
            self._writer.write(data)

    def param(self, name: str) -> float:
        return self.params[name][0]

    def ignore_param_set(self, name: str, times: float = math.inf) -> None:
        """Drop the next `times` PARAM_SETs of name: unchanged, no PARAM_VALUE echo."""
        with self.lock:
            self._ignored[name] = times

    def sets_of(self, name: str) -> list[float]:
        """Return the values of every PARAM_SET of name received so far."""
        with self.lock:
            return [v for n, v in self.param_sets if n == name]

    def servo(self, n: int, now: float) -> int:
        func = int(self.params[f'SERVO{n}_FUNCTION'][0])
        value = 1500
        if 51 <= func <= 66:
            value, t = self.rc.get(func - 50, (0, -math.inf))
            value = value if now - t <= self.param('RC_OVERRIDE_TIME') else 0
        fail = int(self.param('SIM_ENGINE_FAIL'))
        if (fail >> (n - 1)) & 1 if self.engine_fail == 'mask' else n - 1 == fail:
            value = int(round((value - 1000) * self.param('SIM_ENGINE_MUL') + 1000))
        return value

    # ------------------------------------------------------------------ loop
    def _close_client(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
            self._writer.sock = None

    def _run_udp(self) -> None:
        # as BlueOS's router: datagrams to the GCS port, replies on our own socket
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        sock.bind(('127.0.0.1', 0))
        sock.connect(('127.0.0.1', self.udp_peer))
        self._writer.sock = sock
        down = False
        while not self._stop.is_set():
            now = time.monotonic()
            with self.lock:
                if now < self._down_until:
                    self._writer.sock, down = None, True
                elif down:
                    self._boot()
                    self._writer.sock, down = sock, False
            readable, _, _ = select.select([sock], [], [], 0.002)
            with self.lock:
                if readable:
                    try:
                        data = sock.recv(65535)
                    except OSError:  # nobody on the peer port yet (ICMP refused)
                        data = b''
                    if not down:
                        for m in self.mav.parse_buffer(data) or []:
                            self._handle(m, now)
                if not down:
                    self._periodic(now)
        sock.close()

    def _run(self) -> None:
        if self.udp_peer is not None:
            self._run_udp()
            return
        while not self._stop.is_set():
            now = time.monotonic()
            with self.lock:
                if now < self._down_until:
                    if self._client is not None:
                        self._close_client()
                        self._listen.close()
                    time.sleep(0.01)
                    continue
                if self._listen.fileno() < 0:
                    self._listen = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
                    self._listen.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                    self._listen.bind(('127.0.0.1', self.port))
                    self._listen.listen(1)
                    self._boot_at_connect = True
            socks = [self._listen] + ([self._client] if self._client else [])
            readable, _, _ = select.select(socks, [], [], 0.002)
            with self.lock:
                for s in readable:
                    if s is self._listen:
                        client, _ = self._listen.accept()
                        if self._boot_at_connect:
                            self._boot()
                            self._boot_at_connect = False
                        self._close_client()
                        self._client = client
                        self._writer.sock = client
                        self.events.append(('connect',))
                        continue
                    try:
                        data = s.recv(4096)
                    except OSError:
                        data = b''
                    if not data:
                        self._close_client()
                        continue
                    for m in self.mav.parse_buffer(data) or []:
                        self._handle(m, now)
                if self._client is not None:
                    self._periodic(now)

    def _boot_ms(self, now: float) -> int:
        return int(1000.0 * (now - self.boot_t))

    def _handle(self, m, now: float) -> None:
        kind, src = m.get_type(), m.get_srcSystem()
        if kind == 'HEARTBEAT' and src == 255:
            self._last_gcs = now
            self.gcs_heartbeats.append(now)
        elif kind == 'RC_CHANNELS_OVERRIDE' and src == 255:
            values = [getattr(m, f'chan{i}_raw') for i in range(1, 19)]
            self.rc_overrides.append(values)
            for ch, v in enumerate(values, 1):
                if (ch <= 8 and v != 65535) or (ch > 8 and v not in (0, 65535)):
                    self.rc[ch] = (v, now)
        elif kind == 'MANUAL_CONTROL' and src == 255:
            self.manual_controls += 1
        elif kind == 'COMMAND_LONG':
            self._command(m)
        elif kind == 'PARAM_REQUEST_READ':
            self._param_value(m.param_id)
        elif kind == 'PARAM_SET':
            self.param_sets.append((m.param_id, float(m.param_value)))
            if self._ignored.get(m.param_id, 0) > 0:
                self._ignored[m.param_id] -= 1
                self.events.append(('param ignored', m.param_id, float(m.param_value)))
                return
            if m.param_id in self.params:
                self.params[m.param_id][0] = float(m.param_value)
                self.events.append(('param', m.param_id, float(m.param_value)))
                if m.param_id.startswith('SIM_'):
                    self.sim_sets.append((now - self.boot_t, m.param_id, float(m.param_value)))
            self._param_value(m.param_id)

    def _command(self, m) -> None:
        result = MAV.MAV_RESULT_ACCEPTED
        if m.command == MAV.MAV_CMD_SET_MESSAGE_INTERVAL:
            self.intervals[int(m.param1)] = m.param2 * 1e-6
            self.events.append(('interval', int(m.param1), m.param2))
        elif m.command == MAV.MAV_CMD_COMPONENT_ARM_DISARM:
            self.armed = m.param1 == 1
            self.events.append(('arm' if self.armed else 'disarm', 'command'))
        elif m.command == MAV.MAV_CMD_DO_SET_MODE:
            self.mode = int(m.param2)
            self.events.append(('mode', self.mode))
        else:
            result = MAV.MAV_RESULT_UNSUPPORTED
        self.mav.command_ack_send(m.command, result)

    def _param_value(self, name: str) -> None:
        if name in self.params:
            value, kind = self.params[name]
            index = list(self.params).index(name)
            self.mav.param_value_send(name.encode(), value, kind, len(self.params), index)

    def _periodic(self, now: float) -> None:
        if self.armed and self._last_gcs is not None and now - self._last_gcs > self.failsafe_s:
            self.armed = False
            self.events.append(('disarm', 'failsafe'))
            self.mav.statustext_send(MAV.MAV_SEVERITY_CRITICAL, b'MYGCS: 255, heartbeat lost')
        if now >= self._next_hb:
            self._next_hb = now + 1.0
            base = MAV.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (
                MAV.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0
            )
            self.mav.heartbeat_send(
                MAV.MAV_TYPE_SUBMARINE,
                MAV.MAV_AUTOPILOT_ARDUPILOTMEGA,
                base,
                self.mode,
                MAV.MAV_STATE_ACTIVE if self.armed else MAV.MAV_STATE_STANDBY,
            )
        boot_ms = self._boot_ms(now)
        for msg_id, interval in self.intervals.items():
            if interval <= 0.0 or now < self._next_send.get(msg_id, 0.0):
                continue
            self._next_send[msg_id] = max(self._next_send.get(msg_id, now) + interval, now)
            if msg_id == MAV.MAVLINK_MSG_ID_ATTITUDE:
                self.mav.attitude_send(boot_ms, *self.attitude)
            elif msg_id == MAV.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
                if now - self.boot_t >= self.ekf_delay_s:
                    self.mav.local_position_ned_send(boot_ms, *self.position)
        if not self.outputs or now - self.outputs[-1][0] >= 0.01:
            self.outputs.append((now, [self.servo(n, now) for n in range(1, 5)]))


# ---------------------------------------------------------------------- the driver under test
AUTOPILOT = 'rov_ardusub_driver: autopilot'
FAST = (
    'reconnect_interval_s:=0.2',
    'request_retry_s:=0.3',
    'link_timeout_s:=1.5',
)


class Rig:
    """The driver on the stand-in's URL, a peer node, one executor."""

    def __init__(self, context, spin_until, autopilot, *params):
        args = ['--ros-args', '-p', f'mavlink_url:={autopilot.url}']
        for p in FAST + params:
            args += ['-p', p]
        self.autopilot = autopilot
        self.driver = ArduSubDriverNode(context=context, cli_args=args)
        self.peer = ros.create_node('controller_peer', context=context)
        self.odom, self.status = [], {}
        self.cmd = self.peer.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
        self.peer.create_subscription(msg.Odometry, ODOM, self.odom.append, qos.ODOM_QOS)
        self.peer.create_subscription(
            msg.DiagnosticArray, DIAGNOSTICS, self._on_diagnostics, qos.COMMAND_QOS
        )
        self.ex = ros.executors.SingleThreadedExecutor(context=context)
        self.ex.add_node(self.driver)
        self.ex.add_node(self.peer)
        self.spin_until = spin_until

    def _on_diagnostics(self, m) -> None:
        for st in m.status:
            self.status[st.name] = (st.level, st.message)

    def wait(self, predicate, timeout=5.0) -> bool:
        return self.spin_until(self.ex, predicate, timeout=timeout)

    def spin(self, seconds: float) -> None:
        self.spin_until(self.ex, lambda: False, timeout=seconds)

    def send(self, forces) -> None:
        self.cmd.publish(msg.Float64MultiArray(data=[float(f) for f in forces]))

    def level(self) -> tuple[str, str]:
        """Return the driver's own 'autopilot' health now."""
        return self.driver.session.status(time.monotonic())

    def running(self) -> bool:
        return len(self.odom) > 0 and self.autopilot.armed and self.driver.session.armed

    def close(self) -> None:
        self.ex.shutdown()
        if self.driver is not None:
            self.driver.destroy_node()
        self.peer.destroy_node()


def rigs(context, spin_until):
    """Yield a factory Rig(*params, **StandIn kwargs); close them all after the test."""
    made, autopilots = [], []

    def factory(*params, **standin):
        autopilot = StandIn(**standin).start()
        autopilots.append(autopilot)
        rig = Rig(context, spin_until, autopilot, *params)
        made.append(rig)
        return rig

    yield factory
    for rig in made:
        rig.close()
    for autopilot in autopilots:
        autopilot.stop()
