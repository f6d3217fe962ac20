"""
Supervisor node (console script `supervisor_node`): the FDD state machine on the graph.

Subscribes /rov/fdd/residual and /rov/fdd/isolation. Publishes /rov/fdd/residual's xi_eq to the
isolator as /rov/fdd/afd_record (RESIDUAL_RECORD_LAYOUT, rov_msgs_py.topics) while a phase is not
over: at the detection its ring buffer of the last `record_samples` residual samples (the
identification record reaches back before the detection), then the rows in batches of
RECORD_BATCH_ROWS, and each sample from RECORD_LIVE_S before the end of the injection on, after the
command answering it; nothing in the nominal phase. Publishes /rov/fdd/command (FDD_COMMAND_LAYOUT,
stamped with the residual sample it answers, with the W_hat in force: one per residual sample, plus
one at start-up with stamp -1; reliable, transient local, so late joiners get the last ones),
/rov/fdd/w_hat (LATCHED_QOS: at start-up and after each identification) and /rov/fdd/status
(DiagnosticArray: phase, decision, r, isolated thruster; on every transition and every
`status_period_s` of residual time; level WARN on invalid input, ERROR on stale input or a failed
phase). In the deciding phase the residual samples are deferred until the isolation result for the
phase arrives (lockstep step 5); `isolation_timeout_wall_s` of wall time without it abandons the
phase (no decision, W_hat unchanged). /diagnostics (rov_msgs_py.diagnostics, every
`diagnostic_updater.period` and at once on a transition or a change of level): 'fdd' (phase, the
reason of the last transition, the residual input's rate and age) and 'thruster 1'..'thruster 4'
(w_hat, healthy OK / degraded WARN / failed ERROR, since which residual stamp). Parameters:
config/fdd.yaml (+ `vehicle_file`, for the sequential test's B_alpha and thrust limits). With
`sequential.test` cusum it runs the CUSUM on each residual sample's Xi xi_eq, heading and thrust u,
and with `afd_timing.settle` steady the settle on its velocity (rov_fdd.sequential_step); a valid
residual without them is logged (throttled).

Services for the mission layer (std_srvs, rov_msgs_py.topics; each call logged, a refusal with
its reason): RUN_DIAGNOSIS (Trigger: an AFD phase from the next residual sample, between phases
only), RESET_W_HAT (Trigger: W_hat = I after a repair, between phases), PAUSE_MISSION (SetBool:
true freezes the reference as a phase does, detection goes on; false releases it). The
controller's safe state (SAFE_STATE, latched) ends the mission for good: held, no new phase, no
resume (Supervisor.end_mission).

Restarts: at start the node waits up to `w_hat_restore_wall_s` for the controller's W_hat in force
(/rov/control/w_hat, transient local) and starts from it (else from supervisor.w_hat_initial); its
start-up command and /rov/fdd/w_hat go out then, and the residual samples of the wait are answered
afterwards, in order. Residual stamps go through rov_msgs_py.stamp_order: a sample not after the
newest is dropped (counted, no per-sample log), one more than `stamp_resync_s` behind is a new time
base: the state machine starts again (nominal, warm-up) with the W_hat in force, logged as a
warning.
"""

import time

from rov_fdd.config import build_sequential_step, build_supervisor
from rov_fdd.node_common import (
    declare_parameters,
    input_qos,
    record_samples,
    SEQUENTIAL_PARAMETERS,
    vehicle_model,
)
from rov_fdd.supervisor_io import (
    ERROR,
    fdd_report,
    OK,
    on_safe_state,
    operator,
    STALE_RESIDUAL,
    StatusReport,
    StepSettings,
    thruster_report,
    WARN,
)
from rov_fdd.supervisor_step import SupervisorStep
from rov_msgs_py import diagnostics, ros, srv
from rov_msgs_py.codecs import FddCommand
from rov_msgs_py.convert import array_msg, ArrayPublisher, sec_to_stamp
from rov_msgs_py.msg import DiagnosticArray, DiagnosticStatus, Float64MultiArray, KeyValue
from rov_msgs_py.node_main import log_at, run_node
from rov_msgs_py.qos import COMMAND_QOS, FDD_COMMAND_QOS, LATCHED_QOS
from rov_msgs_py.records import record_qos, rows_msgs
from rov_msgs_py.topics import (
    CONTROL_W_HAT,
    FDD_COMMAND,
    FDD_COMMAND_LAYOUT,
    ISOLATION,
    PAUSE_MISSION,
    RESET_W_HAT,
    RESIDUAL,
    RESIDUAL_RECORD,
    RESIDUAL_RECORD_LAYOUT,
    RUN_DIAGNOSIS,
    SAFE_STATE,
    STATUS,
    SUPERVISOR_STATUS,
    W_HAT,
)

PARAMETERS = (
    'afd.amplitude_n',
    'afd.frequency_hz',
    'afd.duration_s',
    'supervisor.w_hat_initial',
    'supervisor.settle_s',
    'supervisor.identify_hold_s',
    'supervisor.persistence_s',
    'supervisor.rearm_s',
    'supervisor.rearm_delay_s',
    'supervisor.rearm_rise_n',
    'supervisor.decision_timeout_s',
    'fdd.rate_hz',
    'identification.preroll_s',
    'detection.warmup_s',
    'detection.max_gap_s',
    'detection.max_gap_periods',
    'supervisor.afd_tries',
    'supervisor.rearm_max_s',
    'supervisor.scheduled_s',
    'supervisor.rearm_rise_window_s',
    'identification.skip_s',
    'afd_timing.window',
    'afd_timing.agree_tol',
    'afd_timing.quiet_ratio',
    'afd_timing.skip_s',
    'afd_timing.settle',
    'afd_timing.min_settle_s',
    'afd_timing.steady_hold_s',
    'afd_timing.steady_speed_mps',
    'afd_timing.steady_yaw_rate',
    *SEQUENTIAL_PARAMETERS,
)
__all__ = ['main', 'STALE_RESIDUAL', 'SupervisorNode']
W_HAT_LABELS = ('w1', 'w2', 'w3', 'w4')
STATUS_NAME = SUPERVISOR_STATUS
LEVELS = {OK: DiagnosticStatus.OK, WARN: DiagnosticStatus.WARN, ERROR: DiagnosticStatus.ERROR}
"""The step's levels (rov_fdd.supervisor_io) as DiagnosticStatus has them."""


class _Outbox:
    """The step's outbox (rov_fdd.supervisor_io.Outbox): the node's publishers and logger."""

    def __init__(self, node: 'SupervisorNode') -> None:
        self.node = node

    def command(self, cmd: FddCommand) -> None:
        self.node._cmd_pub.publish(cmd.to_values())

    def w_hat(self, w_hat: tuple[float, ...]) -> None:
        self.node._w_pub.publish(array_msg(w_hat, W_HAT_LABELS))

    def record_rows(self, rows: list) -> None:
        for m in rows_msgs(rows, RESIDUAL_RECORD_LAYOUT):
            self.node._record_pub.publish(m)

    def diagnostics(self) -> None:
        self.node.diagnostics.force_update()

    def log(self, level: str, text: str) -> None:
        log_at(self.node, level, text)

    def status(self, report: StatusReport) -> None:
        st = DiagnosticStatus()
        st.level = LEVELS[report.level]
        st.name = STATUS_NAME
        st.hardware_id = 'rov'
        st.message = report.message
        st.values = [KeyValue(key=k, value=v) for k, v in report.values.items()]
        arr = DiagnosticArray()
        arr.header.stamp = sec_to_stamp(report.stamp)
        arr.status = [st]
        self.node._status_pub.publish(arr)


def _builder(p: dict, vehicle_file: str):
    """Return the supervisor's builder: fdd.yaml's machine, with the sequential test if set."""
    vehicle, thrusters = vehicle_model(vehicle_file)
    bounds = thrusters.bounds

    def build():
        sup = build_supervisor(p)
        sup.sequential = build_sequential_step(p, vehicle, (bounds.lower, bounds.upper))
        return sup

    return build


class SupervisorNode(ros.Node):
    """Thin node around `rov_fdd.supervisor_step.SupervisorStep`; see the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__('rov_fdd_supervisor', **kwargs)
        settings = declare_parameters(self, PARAMETERS, 'SupervisorSettings')
        d = diagnostics.settings()
        limits = (d['diagnostics.healthy_w_min'], d['diagnostics.failed_w_max'])
        self.step = SupervisorStep(
            _builder(settings.as_dict(), settings.vehicle_file),
            StepSettings(
                settings.w_hat_restore_wall_s,
                settings.stale_timeout_s,
                settings.log_throttle_s,
                settings.status_period_s,
                settings.isolation_timeout_wall_s,
                settings.stamp_resync_s,
                record_samples(settings),
            ),
            lambda w: diagnostics.thruster_state(w, *limits),
            _Outbox(self),
            time.monotonic(),
        )
        self._cmd_pub = ArrayPublisher(
            self.create_publisher(Float64MultiArray, FDD_COMMAND, FDD_COMMAND_QOS),
            FDD_COMMAND_LAYOUT,
        )
        self._record_pub = self.create_publisher(
            Float64MultiArray, RESIDUAL_RECORD, record_qos(settings.queue_depth_isolator)
        )
        self._w_pub = self.create_publisher(Float64MultiArray, W_HAT, LATCHED_QOS)
        self._status_pub = self.create_publisher(DiagnosticArray, STATUS, COMMAND_QOS)
        residual_qos = input_qos(settings.mode, settings.queue_depth)
        self.create_subscription(Float64MultiArray, RESIDUAL, self._on_residual, residual_qos)
        self.create_subscription(Float64MultiArray, ISOLATION, self._on_isolation, COMMAND_QOS)
        self.create_subscription(
            Float64MultiArray, CONTROL_W_HAT, self._on_control_w_hat, LATCHED_QOS
        )
        self.create_subscription(DiagnosticArray, SAFE_STATE, self._on_safe_state, LATCHED_QOS)
        steady = ros.Clock(clock_type=ros.ClockType.STEADY_TIME)
        self.create_timer(0.25, lambda: self.step.on_tick(time.monotonic()), clock=steady)
        self._residual_in = diagnostics.InputMonitor('residual')
        self.diagnostics = diagnostics.Updater(self)
        self.diagnostics.add('fdd', self._fdd_diagnostics)
        for i in range(4):
            self.diagnostics.add(f'thruster {i + 1}', self._thruster_task(i))
        self.create_service(srv.Trigger, RUN_DIAGNOSIS, self._on_run_diagnosis)
        self.create_service(srv.Trigger, RESET_W_HAT, self._on_reset_w_hat)
        self.create_service(srv.SetBool, PAUSE_MISSION, self._on_pause)

    @property
    def supervisor(self):
        """The FDD state machine (rov_fdd.supervisor.Supervisor) of the step."""
        return self.step.supervisor

    @property
    def record(self):
        """The isolator's residual record (rov_fdd.residual_record.ResidualRecord)."""
        return self.step.record

    # ------------------------------------------------------------------ inputs
    def _on_residual(self, msg) -> None:
        self._residual_in.tick()
        self.step.on_residual(msg.data, time.monotonic())

    def _on_isolation(self, msg) -> None:
        self.step.on_isolation(msg.data, time.monotonic())

    def _on_control_w_hat(self, msg) -> None:
        self.step.on_control_w_hat(msg.data, time.monotonic())

    def _on_safe_state(self, msg) -> None:
        """Take the controller's safe state (SAFE_STATE, latched): the mission ends for good."""
        on_safe_state(self.step, [{kv.key: kv.value for kv in st.values} for st in msg.status])

    def _answer(self, response, name: str, request: str, paused: bool = False):
        response.success, response.message = operator(self.step, name, request, paused)
        return response

    def _on_run_diagnosis(self, request, response):
        return self._answer(response, RUN_DIAGNOSIS, 'diagnosis')

    def _on_reset_w_hat(self, request, response):
        return self._answer(response, RESET_W_HAT, 'reset')

    def _on_pause(self, request, response):
        return self._answer(response, PAUSE_MISSION, 'pause', bool(request.data))

    # ------------------------------------------------------------------ /diagnostics
    def _fdd_diagnostics(self, st: diagnostics.Status) -> None:
        level, message, items = fdd_report(self.step, self._residual_in.fill(st))
        st.summary(LEVELS[level], message)
        for key, value in items:
            st.add(key, value)

    def _thruster_task(self, i: int):
        def fill(st: diagnostics.Status) -> None:
            state, message, items = thruster_report(self.step, i)
            st.summary(diagnostics.THRUSTER_LEVELS[state], message)
            for key, value in items:
                st.add(key, value)

        return fill


def main(args=None) -> int:
    """Console script `supervisor_node`: spin until interrupted."""
    return run_node(SupervisorNode, 'supervisor_node', args)


if __name__ == '__main__':
    raise SystemExit(main())
