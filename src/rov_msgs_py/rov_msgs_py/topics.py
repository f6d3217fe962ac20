"""
Topic names and Float64MultiArray layouts of the graph, in one place.

The first rows are the public contract of docs/ARCHITECTURE.md (a vehicle driver honours ODOM,
THRUSTER_CMD and CLOCK); the rest are the graph's internal topics under /rov/.
A Float64MultiArray layout below lists the meaning of each element in order; publishers
also put these names in `layout.dim[0].label` (comma separated) for tools.
"""

# --- public contract (docs/ARCHITECTURE.md) ---
ODOM = '/rov/odom'  # nav_msgs/Odometry, 200 Hz, sensor-data QoS
THRUSTER_CMD = '/rov/thrusters/cmd'  # std_msgs/Float64MultiArray, u = u_c + u_aux (4), N
CLOCK = '/clock'  # rosgraph_msgs/Clock, simulator only
WRENCH_CMD = '/rov/wrench/cmd'  # geometry_msgs/WrenchStamped, tau_c in `world`
RESIDUAL = '/rov/fdd/residual'  # std_msgs/Float64MultiArray, RESIDUAL_LAYOUT
W_HAT = '/rov/fdd/w_hat'  # std_msgs/Float64MultiArray, diag(W_hat) (4), transient-local
STATUS = '/rov/fdd/status'  # diagnostic_msgs/DiagnosticArray
DIAGNOSTICS = '/diagnostics'  # diagnostic_msgs/DiagnosticArray of every node (ROS 2 tools)
SUPERVISOR_STATUS = 'rov_fdd: supervisor'
"""The name of the supervisor's statuses on STATUS, the FDD phase among their values; the
controller's ('rov_control: fdd link', 'rov_control: odometry') share the topic."""

# --- internal topics ---
SIM_TRUTH = '/rov/sim/truth'  # std_msgs/Float64MultiArray, TRUTH_LAYOUT
# std_msgs/Float64MultiArray, FAULT_EVENTS_LAYOUT, one per injected fault, qos.FAULT_EVENTS_QOS
# (simulator: the scenario's faults and thruster_efficiency; fault emulator: thruster_efficiency).
# Ground truth like SIM_TRUTH: for the recorder (summary.json injected_faults), never the FDD's.
FAULT_EVENTS = '/rov/faults/injected'
REFERENCE = '/rov/reference'  # geometry_msgs/PoseStamped, current reference pose
REFERENCE_PATH = '/rov/reference/path'  # nav_msgs/Path, the planned path (transient-local)
# std_msgs/Float64MultiArray, FDD_COMMAND_LAYOUT (supervisor -> controller, isolator)
FDD_COMMAND = '/rov/fdd/command'
# the supervisor's services for the mission layer (std_srvs)
RUN_DIAGNOSIS = '/rov/fdd/run_diagnosis'  # Trigger: an AFD phase now (a pre-dive check)
RESET_W_HAT = '/rov/fdd/reset_w_hat'  # Trigger: W_hat = I, the healthy vehicle (after a repair)
PAUSE_MISSION = '/rov/mission/pause'  # SetBool: true freezes the reference, false releases it
ISOLATION = (
    '/rov/fdd/isolation'  # std_msgs/Float64MultiArray, ISOLATION_LAYOUT (isolator -> supervisor)
)
# std_msgs/Float64MultiArray, ALLOCATION_LAYOUT (controller diagnostics)
ALLOCATION = '/rov/control/allocation'
# Float64MultiArray rows, CONTROL_RECORD_LAYOUT (controller -> isolator, rov_msgs_py.records)
CONTROL_RECORD = '/rov/control/afd_record'
# Float64MultiArray rows, RESIDUAL_RECORD_LAYOUT (supervisor -> isolator)
RESIDUAL_RECORD = '/rov/fdd/afd_record'
# Float64MultiArray, the diag(W_hat) in force in the allocation (4), transient-local (controller ->
# a restarted supervisor)
CONTROL_W_HAT = '/rov/control/w_hat'
# diagnostic_msgs/DiagnosticArray, one status CAPABILITY_STATUS (rov_control.capability: what the
# vehicle can still do with the W_hat in force), qos.CAPABILITY_QOS: at start and on every change
CAPABILITY = '/rov/control/capability'
CAPABILITY_STATUS = 'rov_control: capability'
# diagnostic_msgs/DiagnosticArray, one status 'rov_control: safe state' (rov_control.safe_state:
# t, action, code, reason, policy), qos.LATCHED_QOS: when the controller ends the mission
# (controller -> supervisor, which then holds for good; a mission layer)
SAFE_STATE = '/rov/control/safe_state'

FRAME_WORLD = 'world'
FRAME_BODY = 'base_link'

LEGACY_RESIDUAL_LAYOUT = (
    'xi_eq_x',
    'xi_eq_y',
    'xi_eq_psi',
    'norm_Xi_xi_eq',
    'threshold',
    'stamp_s',
)
"""The residual before issue 27's sample fields: codecs.Residual still reads it (the sample's
fields NaN), so older recordings and publishers of 6 values are understood."""

RESIDUAL_LAYOUT = (
    *LEGACY_RESIDUAL_LAYOUT[:5],
    'psi',
    'x_dot',
    'y_dot',
    'psi_dot',
    'u1',
    'u2',
    'u3',
    'u4',
    'stamp_s',
)
"""
xi_eq of (9) (m/s^2, m/s^2, rad/s^2), ||Xi xi_eq|| (N), c1 + c2||tau_c|| of (10) (N); of the same
odometry sample the heading psi (rad), the world-frame rates x2 (m/s, m/s, rad/s) and the thrust u
= u_c + u_aux in force (4, N; NaN unless the detector pairs /rov/control/allocation, which it does
with sequential.test cusum); sample time (s), last as before. The supervisor's sequential test and
steady settle read psi, x2 and u (rov_fdd.sequential_step).
"""

TRUTH_LAYOUT = (
    'x',
    'y',
    'psi',
    'x_dot',
    'y_dot',
    'psi_dot',
    'w1',
    'w2',
    'w3',
    'w4',
    'd_x',
    'd_y',
    'd_psi',
    'current_x',
    'current_y',
    'stamp_s',
)
"""
True state x1, x2 (world), true health W, additive disturbance d (N, N, N m), true current (m/s).
"""

FAULT_EVENTS_LAYOUT = ('stamp_s', 'w1', 'w2', 'w3', 'w4', 'ramp_s', 'source')
"""
An injected fault: the time from which it acts (s), w (4), its ramp time (s, 0 = abrupt),
source 0 = the scenario (w: its W once the fault is complete) or 1 = the thruster_efficiency
parameter (w: the efficiency set, which multiplies the scenario's W in the simulator and the
commands in the fault emulator), or an event applied to ArduSub SITL (rov_driver.sitl_events; w:
the scenario's W once it is complete): 2 = SIM_ENGINE_FAIL + MUL = 0, 3 = SITL's partial MUL,
4 = emulated (the fault emulator's efficiency), 5 = a push (SIM_SHOVE_*; ramp_s: its duration).
"""

FDD_COMMAND_LAYOUT = (
    'stamp_s',
    'hold',
    'afd_active',
    'afd_t0_s',
    'afd_amplitude_n',
    'afd_frequency_hz',
    'afd_duration_s',
    'w1',
    'w2',
    'w3',
    'w4',
)
"""Supervisor's per-step command: the residual sample it answers (s), freeze the reference (0/1),
inject u_aux (0/1), injection start time t0 (t_bar = t - t0), a (N), f (Hz), Delta t (s) of (11),
and the diag(W_hat) in force (as W_HAT): the step that applies the command applies its W_hat, so
when a new W_hat takes effect never depends on the order in which W_HAT and this topic arrive."""

ISOLATION_LAYOUT = (
    'stamp_s',
    'afd_t0_s',
    'decision',
    'r1',
    'r2',
    'r3',
    'isolated_thruster',
    'w1',
    'w2',
    'w3',
    'w4',
    'valid',
)
"""Isolator's result for the AFD phase that started at afd_t0_s: decision 1 = fault, 0 =
disturbance; r of (15) (m/s, m/s, rad/s); isolated thruster 1..4 or 0; identified diag(W_hat);
valid 0/1."""

ALLOCATION_LAYOUT = (
    'u_c1',
    'u_c2',
    'u_c3',
    'u_c4',
    'u_aux1',
    'u_aux2',
    'u_aux3',
    'u_aux4',
    'unattained_x',
    'unattained_y',
    'unattained_psi',
    'injection_saturated',
    'stamp_s',
)
"""Allocation diagnostics: u_c (4) and u_aux (4) in N, the unattainable part of tau_c (N, N, N m),
1 when u_c + u_aux hit a thruster limit (the injection left the null space), sample time (s)."""

CONTROL_RECORD_LAYOUT = (
    'stamp_s',
    'psi',
    'x_dot',
    'y_dot',
    'psi_dot',
    'u_c1',
    'u_c2',
    'u_c3',
    'u_c4',
    'u_aux1',
    'u_aux2',
    'u_aux3',
    'u_aux4',
    'tau_c_x',
    'tau_c_y',
    'tau_c_psi',
)
"""Controller -> isolator while the reference is held: one row per computed step (the odometry it
used, u_c and u_aux of the allocation (N), tau_c of the wrench), stamped with the odometry stamp
(s)."""

RESIDUAL_RECORD_LAYOUT = (
    'stamp_s',
    'xi_eq_x',
    'xi_eq_y',
    'xi_eq_psi',
    'afd_active',
    'afd_t0_s',
    'afd_duration_s',
    'w1',
    'w2',
    'w3',
    'w4',
)
"""Supervisor -> isolator while a phase is not over: one row per residual sample (xi_eq of
/rov/fdd/residual) with the AFD phase and the diag(W_hat) the supervisor commands for it (as
FDD_COMMAND_LAYOUT)."""
