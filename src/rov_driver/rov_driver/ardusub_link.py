"""
The ArduSub driver's per-step logic on one autopilot link, without ROS.

`ArduSubLink`, called by the driver node every I/O tick (after ../shared/ardusub/README.md):
* `handle(m, now, ros_now)`: one MAVLink message: HEARTBEAT (armed, mode; the first picks the
  target), COMMAND_ACK (intervals, mode, arming), PARAM_VALUE (the parameter book, pending
  PARAM_SETs), STATUSTEXT, ATTITUDE / LOCAL_POSITION_NED (`OdometryStep`: its `OdomResult`).
* `keep_up(mav, now)`: GCS HEARTBEAT; HEARTBEAT lost for link_timeout_s (on TCP the reason is
  returned and the node closes the link; on UDP the session starts over); the set-up, retried
  every request_retry_s: SET_MESSAGE_INTERVAL, the parameters (confirmed by PARAM_VALUE within
  param_attempts, else ERROR: no mode, no arming, neutral PWM until a new link), the mode, arming;
  neutral MANUAL_CONTROL; the RC override; PARAM_REQUEST_READ of each name in `reads` until its
  PARAM_VALUE (`param_types`: the MAV_PARAM_TYPE of each parameter seen, e.g. SIM_ENGINE_FAIL's).
* `command(forces, now)` -> PWM; `commanded_pwm(now)` is neutral while the command is older than
  command_timeout_s, the link is not live, not configured or disarmed.
* `begin_exit` / `exit_step`: neutral, disarm if the driver armed, each restore confirmed.
`now` is the driver's monotonic clock (s), `ros_now` the node's clock (s).
"""
from typing import Any, Sequence

from rov_driver.ardusub import GCS_SYSID, MODES, rc_override_values, Session
from rov_driver.ardusub_health import COUNTS
from rov_driver.ardusub_mavlink import command_long, Log, MAV, Mav
from rov_driver.ardusub_odometry import OdometryStep, OdomResult
from rov_driver.ardusub_params import Confirmations, ParamBook
from rov_driver.ardusub_settings import DriverConfig
from rov_driver.sitl_events import ParamSet
from rov_driver.vehicle_driver import CommandWatchdog

STREAMS = (MAV.MAVLINK_MSG_ID_LOCAL_POSITION_NED, MAV.MAVLINK_MSG_ID_ATTITUDE)
HEARTBEAT_PERIOD_S = 1.0
"""ArduSub's HEARTBEAT period [README]: one sent before an arming ACK may still come this long."""

class ArduSubLink:
    """The module docstring's step; the node owns the connection and the ROS interfaces."""

    def __init__(self, config: DriverConfig, log: Log) -> None:
        v = self.v = config.values
        self.log = log
        self.url = str(v['mavlink_url'])
        self.pwm_map = config.pwm_map
        self.session = Session(float(v['link_timeout_s']), require_armed=True)
        attempts, retry = int(v['param_attempts']), float(v['request_retry_s'])
        self.book = ParamBook(config.ledger(), attempts, retry)
        self.ledger = self.book.ledger
        self.confirmations = Confirmations(attempts, retry)
        self.restores = Confirmations(attempts, float(v['restore_timeout_s']) / attempts)
        self.odometry = OdometryStep(v)
        self.watchdog = CommandWatchdog(float(v['command_timeout_s']))
        self.mode = MODES.get(str(v['flight_mode']))
        self.counts = dict.fromkeys(COUNTS, 0)
        self.target = (1, 1)
        self._due: dict[str, float] = {}
        self._acked: set[int] = set()
        self.armed_by_us = False
        self._arm_requested = False
        self._arm_ack_t = -1.0e9
        self._disarm_seen = False
        self.pwm = self.pwm_map.neutral()
        self.sent_pwm: dict[int, int] | None = None
        self.reads: list[str] = []
        self.param_types: dict[str, int] = {}

    # ------------------------------------------------------------------ the link
    def opened(self) -> None:
        self.counts['connects'] += 1
        self.session.connected, self.session.connect_error = True, ''
        self.start_session()
        self.log('info', f'link to {self.url} open: waiting for the autopilot HEARTBEAT')

    def start_session(self) -> None:
        """Start the set-up over: a new link, or HEARTBEATs again after a loss."""
        self.session.start()
        self.book.start_link()
        self.odometry.reset()
        self._due.clear()
        self._acked.clear()
        self._disarm_seen = False

    def dropped(self, reason: str) -> None:
        self.counts['links lost'] += 1
        self.log('error', f'MAVLink link lost ({reason}): no odometry; reconnecting')
        self.session.connected = False
        self.session.connect_error = reason
        self.session.start()

    # ------------------------------------------------------------------ messages in
    def handle(self, m: Any, now: float, ros_now: float) -> OdomResult | None:
        """Take one MAVLink message; return the odometry it gives, if any."""
        kind = m.get_type()
        if kind == 'BAD_DATA':
            self.counts['bad MAVLink data'] += 1
            return None
        if kind == 'HEARTBEAT':
            self._on_heartbeat(m, now)
            return None
        if m.get_srcSystem() != self.target[0] or self.session.last_heartbeat is None:
            return None
        may_publish = self.session.may_publish(now)
        if kind == 'ATTITUDE':
            return self.odometry.attitude(m, ros_now, may_publish)
        if kind == 'LOCAL_POSITION_NED':
            if self.session.first_position is None:
                self.session.first_position = now
                self.log('info', 'EKF origin set: LOCAL_POSITION_NED arriving')
            return self.odometry.position(m, ros_now, may_publish)
        if kind == 'COMMAND_ACK':
            self._on_ack(m, now)
        elif kind == 'PARAM_VALUE':
            self._on_param_value(m)
        elif kind == 'STATUSTEXT':
            self.log('info', f'autopilot: {m.text}')
        return None

    def _on_heartbeat(self, m: Any, now: float) -> None:
        if m.get_srcSystem() == GCS_SYSID or m.autopilot == MAV.MAV_AUTOPILOT_INVALID:
            return
        if self.session.last_heartbeat is None:
            self.session.lost_reason = ''
            self.target = (m.get_srcSystem(), m.get_srcComponent())
            self.log(
                'info',
                f'autopilot system {self.target[0]} component {self.target[1]} '
                f'(MAV_TYPE {m.type}): setting up',
            )
        elif m.get_srcSystem() != self.target[0]:
            return
        armed = bool(m.base_mode & MAV.MAV_MODE_FLAG_SAFETY_ARMED)
        if armed != self.session.armed and now - self._arm_ack_t < HEARTBEAT_PERIOD_S:
            armed = self.session.armed  # sent before the arming we were told of
        if self.session.armed and not armed:
            self._disarm_seen = True
            self.log('error', 'autopilot disarmed: neutral PWM, no odometry')
        elif armed and not self.session.armed:
            self.log('info', 'autopilot armed')
        self.session.last_heartbeat = now
        self.session.armed = armed
        self.session.custom_mode = int(m.custom_mode)

    def _on_ack(self, m: Any, now: float) -> None:
        if m.command == MAV.MAV_CMD_SET_MESSAGE_INTERVAL and m.result == MAV.MAV_RESULT_ACCEPTED:
            self._acked.update(i for i in STREAMS if f'interval {i}' in self._due)
            return
        if m.command not in (MAV.MAV_CMD_COMPONENT_ARM_DISARM, MAV.MAV_CMD_DO_SET_MODE):
            return
        key = 'arm' if m.command == MAV.MAV_CMD_COMPONENT_ARM_DISARM else 'mode'
        if m.result == MAV.MAV_RESULT_ACCEPTED:
            # ArduPilot accepts only what it did; the next HEARTBEAT (1 Hz) confirms it
            if key == 'arm':
                self.session.armed = self._arm_requested
                self._arm_ack_t = now
            else:
                self.session.custom_mode = self.mode
            self._due[key] = now + self.session.link_timeout_s
        elif key == 'mode':
            text = f'mode {self.v["flight_mode"]} refused (MAV_RESULT {m.result})'
            self.log('warn', text, 'mode')
        else:
            self.session.arm_refused = f'arming refused (MAV_RESULT {m.result})'
            self.log('warn', self.session.arm_refused, 'arm')

    def _on_param_value(self, m: Any) -> None:
        name = m.param_id if isinstance(m.param_id, str) else m.param_id.decode()
        name, value = name.rstrip('\x00'), float(m.param_value)
        self.param_types[name] = int(m.param_type)
        warning = self.book.observe(name, value, m.param_type)
        if warning:
            self.log('warn', warning)
        self.confirmations.observe(name, value)
        if self.restores.observe(name, value):
            self.counts['parameters restored'] += 1
            self.log('info', f'restored {name} = {value:g}')
        if not self.session.params_applied and not self.book.failure and self.book.applied():
            self.session.params_applied = True
            self.log('info', f'autopilot parameters set and confirmed: {self.ledger.targets}')

    # ------------------------------------------------------------------ messages out
    def _every(self, key: str, now: float, period: float) -> bool:
        """Return True at most once per period (s) for key."""
        if now < self._due.get(key, 0.0):
            return False
        self._due[key] = now + period
        return True

    def keep_up(self, mav: Mav, now: float) -> str | None:
        """Send what is due (module docstring); return why the link is to be closed, or None."""
        if self._every('heartbeat', now, 1.0 / float(self.v['heartbeat_rate_hz'])):
            mav.heartbeat_send(
                MAV.MAV_TYPE_GCS, MAV.MAV_AUTOPILOT_INVALID, 0, 0, MAV.MAV_STATE_ACTIVE
            )
            self.counts['heartbeats sent'] += 1
        age = self.session.heartbeat_age(now)
        if age is not None and age > self.session.link_timeout_s:
            if self.url.startswith('tcp'):
                return f'no HEARTBEAT for {age:.1f} s'
            self.session.lost_reason = f'HEARTBEAT lost for {age:.1f} s'
            self.counts['links lost'] += 1
            self.log('error', f'MAVLink link lost (no HEARTBEAT for {age:.1f} s)')
            self.start_session()
        if self.session.last_heartbeat is not None:
            self._set_up(mav, now)
        rate = float(self.v['manual_control_rate_hz'])
        if rate > 0.0 and self._every('manual control', now, 1.0 / rate):
            mav.manual_control_send(self.target[0], 0, 0, 500, 0, 0)
        self.send_rc(mav, now)
        return None

    def send_params(self, mav: Mav, params: Sequence[ParamSet]) -> None:
        for p in params:
            mav.param_set_send(*self.target, p.name.encode(), p.value, p.param_type)

    def _set_up(self, mav: Mav, now: float) -> None:
        retry = float(self.v['request_retry_s'])
        for msg_id in STREAMS:
            if msg_id not in self._acked and self._every(f'interval {msg_id}', now, retry):
                interval_us = 1e6 / float(self.v['odometry_rate_hz'])
                cmd = MAV.MAV_CMD_SET_MESSAGE_INTERVAL
                command_long(mav, self.target, cmd, msg_id, interval_us)
        self._set_params(mav, now)
        for name in self.reads:
            if name not in self.param_types and self._every(f'read {name}', now, retry):
                mav.param_request_read_send(*self.target, name.encode(), -1)
        if not self.session.params_applied:
            return
        if self.mode is not None and self.session.custom_mode != self.mode:
            if self._every('mode', now, retry):
                self.log('info', f'setting mode {self.v["flight_mode"]} ({self.mode})')
                flag = MAV.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                command_long(mav, self.target, MAV.MAV_CMD_DO_SET_MODE, flag, self.mode)
            return
        if self.v['arm'] and not (self.session.armed or self._disarm_seen):
            if self._every('arm', now, retry):
                self.log('info', 'arming')
                self.armed_by_us = self._arm_requested = True
                command_long(mav, self.target, MAV.MAV_CMD_COMPONENT_ARM_DISARM, 1)

    def _set_params(self, mav: Mav, now: float) -> None:
        """Send the parameter book's reads and sets, SITL's PARAM_SETs; log a failure once."""
        reads, sets = self.book.due(now)
        for name in reads:
            mav.param_request_read_send(*self.target, name.encode(), -1)
        for p in sets:
            was = self.ledger.original.get(p.name, p.value)
            self.log('info', f'setting {p.name} = {p.value:g} (was {was:g})')
        self.send_params(mav, sets)
        self.send_params(mav, self.confirmations.due(now))
        for p in self.confirmations.failed(now):
            self.log('error', f'SITL did not confirm {p.name} = {p.value:g}: event not applied')
        if self.book.failure and not self.session.params_failed:
            self.session.params_failed = self.book.failure
            self.session.params_applied = False
            self.log(
                'error',
                f'autopilot parameters: {self.book.failure}; not setting the mode, not arming, '
                'neutral PWM until a new link',
            )

    # ------------------------------------------------------------------ thrusters
    def command(self, forces: Sequence[float], now: float) -> list[int]:
        """Take a valid command (N); return the thrusters clamped to the thrust curve."""
        self.watchdog.feed(now)
        self.pwm, clamped = self.pwm_map.pwm(forces)
        return clamped

    def commanded_pwm(self, now: float) -> dict[int, int]:
        """Return the PWM to send now: the command's, or neutral (stale, disarmed, not set up)."""
        live = (
            not self.watchdog.expired(now)
            and self.session.alive(now)
            and self.session.params_applied
            and self.session.armed
        )
        return self.pwm if live else self.pwm_map.neutral()

    def send_rc(self, mav: Mav, now: float, force: bool = False) -> None:
        pwm = self.commanded_pwm(now)
        keepalive = float(self.v['rc_keepalive_s'])
        if not force and pwm == self.sent_pwm and not self._every('rc', now, keepalive):
            return
        self._due['rc'] = now + keepalive
        mav.rc_channels_override_send(*self.target, *rc_override_values(pwm))
        self.sent_pwm = dict(pwm)
        self.counts['rc overrides sent'] += 1

    # ------------------------------------------------------------------ exit
    def begin_exit(self, mav: Mav, now: float, sitl_restores: Sequence[ParamSet]) -> bool:
        """Neutral PWM, disarm if we armed; restores requested. Return whether a disarm is sent."""
        self.pwm = self.pwm_map.neutral()
        self.watchdog.last_feed = None
        self.send_rc(mav, now, force=True)
        for p in sitl_restores:
            self.restores.request(p)
        for name, value in self.ledger.to_restore().items():
            self.restores.request(self.ledger.param(name, value))
        if not (self.armed_by_us and self.session.armed):
            return False
        self.log('info', 'disarming')
        self._arm_requested = False
        command_long(mav, self.target, MAV.MAV_CMD_COMPONENT_ARM_DISARM, 0)
        return True

    def exit_step(self, mav: Mav, now: float) -> bool:
        """Send the restores due; return True once each is confirmed or given up (logged)."""
        self.send_params(mav, self.restores.due(now))
        for p in self.restores.failed(now):
            self.log('error', f'could not restore {p.name} = {p.value:g} (no PARAM_VALUE echo)')
        return not self.restores.pending
