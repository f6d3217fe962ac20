"""
One controller step: reference -> backstepping tau -> allocation (4) -> u = u_c + u_aux (5).

`ControllerCore` is what the controller node and the pure-Python closed loop call once per sample.

Auxiliary input (11): u_aux = a n_aux sin(2 pi f (t - t0)) for t0 <= t <= t0 + Delta t, else 0,
with n_aux = W_hat^-1 [1, -1, -1, 1]^T (`rov_model.model.null_space_direction`), so B(psi) W_hat
u_aux = 0.

Saturation policy for u = u_c + u_aux (the injection stays in null(B W_hat) only if no thruster
clips):
 0. the amplitude is fitted to the thrusters' headroom: a_eff = min(a, u_max / max_i |n_aux,i|),
    so the injection's peak a_eff |n_aux,i| never exceeds u_max (n_aux,i = 1 / w_hat_i: w_hat_2 =
    0.1 asks 5000 N of a 3500 N thruster at a = 500 N). A smaller a gives a smaller response at f,
    still in the null space; the isolator and the identification use the recorded u, not a;
 1. during an AFD window, u_c is allocated inside reduced bounds b_i = u_max - a_eff |n_aux,i|:
    the peak of the injection on thruster i is reserved for the whole window (a constant margin,
    not the instantaneous |u_aux,i(t)|, so that u_c itself carries no component at the injection
    frequency f, which would leak into the isolation DFT (15)); the tracking authority lost to
    the reservation is reported in `unattained` like any other;
 2. if u_c + u_aux still exceeds u_max on a thruster (after step 0 only by rounding), u is
    clipped to +-u_max and `injection_saturated` = True: the injection then has a component
    outside the null space and the AFD must not trust that window.

Wrench semantics: `ControlOutput.tau_demand` is the backstepping output; `ControlOutput.tau_c` is
the wrench the allocation commands, B(psi) W_hat u_c, i.e. tau_c of (4). They are equal whenever
the demand is attainable; otherwise `unattained` = tau_demand - tau_c. The detector compares the
estimated force with `tau_c` (8), so saturation alone never looks like a fault.

Safe state (rov_control.safe_state, issue 26 section 4): with a `SafeStateMonitor` every valid
step's demand is tested against A(W_hat); when the mission ends, the decision is kept in
`safe_state_decisions` and applied from the next step: a hold freezes the reference at the pose
of the deciding step for good (release commands are ignored from then on; the FDD's AFD
injections, in null(B W_hat), still run, so the diagnosis can go on), zero thrust gives u = tau_c
= 0 (valid, `unattained` = the demand).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np
from rov_control.allocation import AllocationResult, ControlAllocator, validate_w_hat
from rov_control.allocation_active_set import ActiveSetAllocator
from rov_control.allocation_qpsolvers import QpsolversAllocator
from rov_control.backstepping import BacksteppingController, BacksteppingGains
from rov_control.capability import CapabilityModel, compensation_wrench, ThrustLimits
from rov_control.reference import HoldableReference, make_reference, Reference, ReferenceSample
from rov_control.safe_state import HOLD, SafeStateDecision, SafeStateMonitor, ZERO
from rov_model.model import MarineCurrent, ModelParameters, null_space_direction
from rov_msgs_py.codecs import FddCommand

_ZERO4 = np.zeros(4)
N_AUX_W_FLOOR = 1e-9
"""Numerical floor of w_hat inside n_aux only (keeps a / w_hat finite); not a tuning value."""


@dataclass(frozen=True)
class ControlOutput:
    """
    One step's result.

    u: thruster command (4, N) = u_c + u_aux clipped to +-u_max; tau_c: B(psi) W_hat u_c
    (world, N, N, N m); tau_demand: backstepping output; unattained = tau_demand - tau_c; valid
    False means the law produced a non-finite demand and u = 0 was commanded.
    """

    u: np.ndarray
    u_c: np.ndarray
    u_aux: np.ndarray
    tau_c: np.ndarray
    reference: ReferenceSample
    unattained: np.ndarray
    injection_saturated: bool
    tau_demand: np.ndarray
    afd_window: bool
    valid: bool
    allocation: AllocationResult | None

    def __init__(
        self,
        u: np.ndarray,
        u_c: np.ndarray,
        u_aux: np.ndarray,
        tau_c: np.ndarray,
        reference: ReferenceSample,
        unattained: np.ndarray,
        injection_saturated: bool,
        tau_demand: np.ndarray,
        afd_window: bool,
        valid: bool,
        allocation: AllocationResult | None,
    ) -> None:
        # frozen per-step result: filling the instance dict at once is cheaper than the generated
        # __init__'s object.__setattr__ per field; same signature, instances stay frozen
        self.__dict__.update(
            u=u,
            u_c=u_c,
            u_aux=u_aux,
            tau_c=tau_c,
            reference=reference,
            unattained=unattained,
            injection_saturated=injection_saturated,
            tau_demand=tau_demand,
            afd_window=afd_window,
            valid=valid,
            allocation=allocation,
        )


@dataclass(frozen=True)
class AfdCommand:
    """Parameters of the auxiliary input (11): t0 (s), a (N), f (Hz), Delta t (s)."""

    active: bool
    t0: float
    amplitude: float
    frequency: float
    duration: float

    def window(self, t: float) -> bool:
        return self.active and self.t0 <= t <= self.t0 + self.duration


_AFD_OFF = AfdCommand(False, 0.0, 0.0, 0.0, 0.0)

_CORE_SECTIONS = (
    'gains',
    'current_estimate',
    'reference',
    'hold',
    'allocation',
    'capability',
    'safe_state',
)


def make_allocator(
    settings: dict[str, Any],
    params: ModelParameters,
    u_max: float,
    limits: ThrustLimits | None = None,
) -> ControlAllocator:
    """
    Return the allocator named by the `allocation` section (solver: active_set | qpsolvers).

    limits: the vehicle's per-thruster thrust limits (None: |u_i| <= u_max).
    """
    known = {
        'solver',
        'thrust_weights',
        'moment_error_weight',
        'w_floor',
        'max_iterations',
        'min_load_n',
    }
    unknown = sorted(set(settings) - known)
    if unknown:
        raise ValueError(f'allocation: unknown keys {unknown}; expected some of {sorted(known)}')
    solver = settings.get('solver', 'active_set')
    geometry = params.thrusters(u_max, limits)
    common: dict[str, Any] = {}
    for key in ('thrust_weights', 'moment_error_weight', 'w_floor', 'min_load_n'):
        if key in settings:
            common[key] = settings[key]
    if solver == 'active_set':
        if 'max_iterations' in settings:
            common['max_iterations'] = settings['max_iterations']
        return ActiveSetAllocator(geometry, **common)
    if solver == 'qpsolvers':
        return QpsolversAllocator(geometry, **common)
    raise ValueError(f"allocation.solver must be 'active_set' or 'qpsolvers', got {solver!r}")


def make_safe_state(
    capability: dict[str, Any],
    settings: dict[str, Any],
    params: ModelParameters,
    u_max: float,
    limits: ThrustLimits | None = None,
) -> SafeStateMonitor | None:
    """
    Return the monitor of the `safe_state` section (policy, unattainable_s), None without one.

    capability: the `capability` section's membership_tolerance and rank_tolerance (the others,
    the node's report, are not needed here).
    """
    if not settings:
        return None
    unknown = sorted(set(settings) - {'policy', 'unattainable_s'})
    if unknown:
        raise ValueError(f'safe_state: unknown keys {unknown}')
    try:
        model = CapabilityModel(
            params.thrusters(u_max).matrix,
            limits if limits is not None else ThrustLimits.symmetric(u_max),
            float(capability['membership_tolerance']),
            float(capability['rank_tolerance']),
        )
        return SafeStateMonitor(
            model, str(settings['policy']), float(settings['unattainable_s'])
        )
    except KeyError as exc:
        raise ValueError(
            f'safe_state needs policy, unattainable_s and capability.{exc.args[0]}'
        ) from None


class ControllerCore:
    """Reference (hold/release), backstepping law, allocation and AFD injection, no middleware."""

    def __init__(
        self,
        params: ModelParameters,
        u_max: float,
        gains: BacksteppingGains,
        reference: Reference,
        allocator: ControlAllocator | None = None,
        current_estimate: MarineCurrent = MarineCurrent(0.0, 0.0),
        safe_state: SafeStateMonitor | None = None,
    ) -> None:
        if not (math.isfinite(u_max) and u_max > 0.0):
            raise ValueError(f'u_max must be a finite force > 0 N, got {u_max}')
        if allocator is None:
            allocator = ActiveSetAllocator(params.thrusters(u_max))
        if abs(allocator.u_max - u_max) > 1e-9:
            raise ValueError(
                f"allocator u_max {allocator.u_max} differs from the controller's {u_max}"
            )
        if not (math.isfinite(current_estimate.vx) and math.isfinite(current_estimate.vy)):
            raise ValueError(f'current estimate must be finite, got {current_estimate}')
        self.params = params
        self.u_max = float(u_max)
        self.limits = allocator.limits  # per-thruster bounds on u (ThrusterGeometry.bounds)
        self._symmetric = self.limits.is_symmetric
        self.law = BacksteppingController(params, gains)
        self.reference = (
            reference if isinstance(reference, HoldableReference) else HoldableReference(reference)
        )
        self.allocator = allocator
        self.current_estimate = current_estimate
        self._w_hat = np.ones(4)
        self._w_values = (1.0, 1.0, 1.0, 1.0)
        self._afd = _AFD_OFF
        self._afd_cache_key: tuple | None = None
        self._afd_cache: tuple[tuple, tuple[float, ...]] = ((), ())
        self._origin = 0.0
        self._started = False
        self.safe_state = safe_state
        self._safe_new: list[SafeStateDecision] = []

    @classmethod
    def from_param_dict(
        cls,
        flat_params: dict[str, Any],
        params: ModelParameters,
        u_max: float,
        reference_dict: dict[str, Any] | None = None,
        current_estimate: MarineCurrent | None = None,
        limits: ThrustLimits | None = None,
    ) -> 'ControllerCore':
        """
        Build from the flat parameters of config/controller.yaml (`params_for_node`).

        reference_dict (e.g. a scenario's `reference`) replaces the YAML `reference.*` block;
        current_estimate (e.g. a scenario's nominal current) replaces `current_estimate.*`;
        limits: the vehicle's thrust limits (ThrusterParameters.limits; None: |u_i| <= u_max).
        """

        def sec(name: str) -> dict[str, Any]:
            p = name + '.'
            return {k[len(p):]: v for k, v in flat_params.items() if k.startswith(p)}

        gains = BacksteppingGains.from_dict(sec('gains'))
        if current_estimate is None:
            ce = sec('current_estimate')
            if set(ce) != {'vx', 'vy'}:
                raise ValueError(
                    f'current_estimate needs exactly vx and vy (m/s), got {sorted(ce)}'
                )
            try:
                current_estimate = MarineCurrent(float(ce['vx']), float(ce['vy']))
            except (TypeError, ValueError):
                raise ValueError(
                    f'current_estimate.vx/vy must be numbers (m/s), got {ce}'
                ) from None
        ref_block = dict(reference_dict) if reference_dict is not None else sec('reference')
        base = make_reference(ref_block)
        hold = sec('hold')
        unknown = sorted(set(hold) - {'resume_ramp_s'})
        if unknown:
            raise ValueError(f'hold: unknown keys {unknown}')
        reference = HoldableReference(base, hold.get('resume_ramp_s'))
        allocator = make_allocator(sec('allocation'), params, u_max, limits)
        return cls(
            params,
            u_max,
            gains,
            reference,
            allocator,
            current_estimate,
            make_safe_state(sec('capability'), sec('safe_state'), params, u_max, limits),
        )

    @property
    def time_origin(self) -> float:
        """T at which the reference starts (its t = 0), s; 0 in simulation (scenario time)."""
        return self._origin

    def set_time_origin(self, t0: float) -> None:
        """
        Start the reference at time t0 (e.g. the first odometry stamp on wall time).

        AFD times are not affected (they are absolute stamps from the supervisor).
        """
        if not (isinstance(t0, (int, float)) and math.isfinite(t0)):
            raise ValueError(f'time origin must be a finite time, got {t0!r}')
        self._origin = float(t0)

    @property
    def started(self) -> bool:
        """Return True once the reference has its start pose (the first step's x1)."""
        return self._started

    def set_start_pose(self, t: float, x1: Any) -> None:
        """
        Anchor a reference that starts from the vehicle (`anchor`) at pose x1 at time t, once.

        `step` calls it with the first step's t and x1 (the first odometry taken), so x_d = x1
        there for station keeping, waypoints and an ellipse `from_current_pose`: no step at the
        start, also for a controller restarted with the mission's time origin.
        """
        if self._started:
            return
        anchor = getattr(self.reference.base, 'anchor', None)
        if anchor is not None:
            anchor(x1, self.reference.clock(t - self._origin))
        self._started = True

    def set_target(self, t: float, pose: Any) -> None:
        """Send a setpoint [x, y, psi] at time t (`set_path` with one pose)."""
        self.set_path(t, [pose])

    def set_path(self, t: float, poses: Any) -> None:
        """
        Send poses [[x, y, psi], ...] at time t to a reference that takes them (`set_path`).

        t is converted to the reference's own clock (re-timed after a release, HoldableReference).
        Raises ValueError for a reference without setpoints or before the first step.
        """
        base = self.reference.base
        if not hasattr(base, 'set_path'):
            raise ValueError(f'the reference {type(base).__name__} takes no setpoints')
        if not self._started:
            raise ValueError('a setpoint before the first step: the reference has no start yet')
        base.set_path(self.reference.clock(t - self._origin), poses)

    @property
    def w_hat(self) -> np.ndarray:
        return self._w_hat.copy()

    def set_w_hat(self, w: Any) -> None:
        """
        Use a new health estimate diag(W_hat) (4 values, 0 < w_i <= 1).

        Raises ValueError otherwise.
        """
        self._w_values = validate_w_hat(w)
        self._w_hat = np.array(self._w_values)
        self.allocator.reset()
        if self.safe_state is not None:
            self.safe_state.set_w_hat(self._w_values)

    def hold(self, t: float, x1: Any) -> None:
        """Freeze the reference at the vehicle's pose (Section 4)."""
        self.reference.hold(t - self._origin, x1)

    def release(self, t: float) -> None:
        """Resume the reference from where it stopped (Fig. 8); never after a safe hold."""
        if not self.safe:
            self.reference.release(t - self._origin)

    @property
    def safe(self) -> bool:
        """Return True once the mission ended in a hold or zero thrust (module docstring)."""
        return self.safe_state is not None and self.safe_state.active

    def take_safe_state_decisions(self) -> list[SafeStateDecision]:
        """Return the safe-state decisions since the last call (for the log), oldest first."""
        new, self._safe_new = self._safe_new, []
        return new

    @property
    def held(self) -> bool:
        return self.reference.held

    def set_afd(
        self,
        active: bool,
        t0: float = 0.0,
        amplitude: float = 0.0,
        frequency: float = 0.0,
        duration: float = 0.0,
    ) -> None:
        """Arm (active=True) or stop the input u_aux (11): t0 (s), a (N), f (Hz), Delta t (s)."""
        if not active:
            self._afd = _AFD_OFF
            return
        values = {'t0': t0, 'amplitude': amplitude, 'frequency': frequency, 'duration': duration}
        for name, value in values.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f'AFD {name} must be a finite number, got {value!r}')
        if not 0.0 <= amplitude <= self.u_max or frequency <= 0.0 or duration <= 0.0:
            raise ValueError(
                f'AFD needs 0 <= amplitude <= u_max = {self.u_max:g} N, frequency > 0 Hz, '
                'duration > 0 s,'
                f' got a={amplitude}, f={frequency}, duration={duration}'
            )
        self._afd = AfdCommand(
            True, float(t0), float(amplitude), float(frequency), float(duration)
        )

    @property
    def afd(self) -> AfdCommand:
        return self._afd

    def follow(self, cmd: FddCommand, t: float, x1: Any) -> tuple[list[str], str]:
        """
        Apply the supervisor's command at step t (pose x1).

        Its W_hat, hold / release of the reference and the AFD injection (the one place an
        AfdCommand is built from an FddCommand). Returns (what changed, for the log; why
        the injection was refused, '' if it was not): an invalid injection leaves the one
        in force, W_hat and hold still apply. Raises ValueError for an invalid W_hat
        (nothing applied).
        """
        changes = []
        if tuple(cmd.w_hat) != self._w_values:
            self.set_w_hat(cmd.w_hat)
            changes.append(f'W_hat = {self._w_hat.tolist()}')
        if cmd.hold and not self.held:
            self.hold(t, x1)
            changes.append(f'reference frozen at t = {t:.3f} s')
        elif not cmd.hold and self.held and not self.safe:
            self.release(t)
            changes.append(f'reference released at t = {t:.3f} s')
        if cmd.afd_active:
            wanted = AfdCommand(True, cmd.t0, cmd.amplitude, cmd.frequency, cmd.duration)
            if wanted != self._afd:
                try:
                    self.set_afd(True, cmd.t0, cmd.amplitude, cmd.frequency, cmd.duration)
                except ValueError as exc:
                    return changes, str(exc)
        elif self._afd.active:
            self.set_afd(False)
        return changes, ''

    def set_gains(self, gains: BacksteppingGains) -> None:
        """Use new backstepping gains K1, K2, Lambda from the next step on."""
        self.law.set_gains(gains)

    def u_aux(self, t: float) -> np.ndarray:
        """Return the auxiliary input (11) at t for the current W_hat and AFD command."""
        afd = self._afd
        if not afd.window(t):
            return _ZERO4.copy()
        phase = 2.0 * math.pi * afd.frequency * (t - afd.t0)
        return np.array(self._afd_constants()[1]) * math.sin(phase)

    def afd_amplitude(self) -> float:
        """
        Return a_eff of saturation step 0: the AFD amplitude fitted to the headroom, N.

        min(a, min_i h_i / |n_aux,i|) with h_i = min(u_max_i, -u_min_i), the smaller side of
        thruster i's limits: u_aux,i swings by a_eff |n_aux,i| both ways. Symmetric limits: the
        same float as u_max / max_i |n_aux,i| (division is monotonic).
        """
        n = np.abs(self._n_aux())
        if self._symmetric:
            return min(self._afd.amplitude, self.u_max / float(np.max(n)))
        headroom = np.minimum(np.array(self.limits.upper), -np.array(self.limits.lower))
        return min(self._afd.amplitude, float(np.min(headroom / n)))

    def _n_aux(self) -> np.ndarray:
        """
        Return n_aux of (11).

        w_hat below N_AUX_W_FLOOR is raised to it (the fitted amplitude a_eff then shrinks to
        ~u_max 1e-9 N: no injection), so that u_aux stays finite.
        """
        return null_space_direction(np.maximum(self._w_hat, N_AUX_W_FLOOR))

    def _afd_constants(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """
        Return (bounds, a_eff n_aux) for the current W_hat and AFD command.

        Bounds of u_c: b_i = max(u_max - a_eff |n_aux,i|, 0) (|u_c,i| <= b_i), or with asymmetric
        limits the pair (min(u_min_i + a_eff |n_aux,i|, 0), max(u_max_i - a_eff |n_aux,i|, 0));
        computed once per (W_hat, command): the per-step u_aux is a_eff n_aux sin(2 pi f (t -
        t0)).
        """
        key = (self._w_values, self._afd)
        if self._afd_cache_key != key:
            n_aux = self._n_aux()
            a_eff = self.afd_amplitude()
            swing = a_eff * np.abs(n_aux)
            bounds: tuple = (
                tuple(np.maximum(self.u_max - swing, 0.0).tolist())
                if self._symmetric
                else (
                    tuple(np.minimum(np.array(self.limits.lower) + swing, 0.0).tolist()),
                    tuple(np.maximum(np.array(self.limits.upper) - swing, 0.0).tolist()),
                )
            )
            self._afd_cache = (bounds, tuple((a_eff * n_aux).tolist()))
            self._afd_cache_key = key
        return self._afd_cache

    def _enter_safe_state(
        self, monitor: SafeStateMonitor, code: str, t: float, x1: np.ndarray
    ) -> None:
        """Decide (policy) and apply from the next step: hold at x1 for good, or zero thrust."""
        try:
            compensation = compensation_wrench(self.law, x1, self.current_estimate)
        except ValueError:
            compensation = None
        decision = monitor.decide(t, code, compensation)
        self._safe_new.append(decision)
        if decision.action == HOLD:
            self.reference.release(t - self._origin)  # a freeze in force: hold here instead
            self.reference.hold(t - self._origin, x1)

    def _allocate(
        self, tau: tuple[float, float, float], psi: float, t: float, window: bool
    ) -> tuple[AllocationResult, tuple[float, float, float, float], np.ndarray]:
        """
        Return (allocation, u_aux as 4 floats, u_aux) of a valid step.

        In an AFD window u_c is allocated inside the reduced bounds (saturation step 1).
        """
        if window:
            afd = self._afd
            bounds, a_n_aux = self._afd_constants()
            alloc = self.allocator.allocate(tau, psi, self._w_values, bounds)
            sin_phase = math.sin(2.0 * math.pi * afd.frequency * (t - afd.t0))
            ua = (
                a_n_aux[0] * sin_phase,
                a_n_aux[1] * sin_phase,
                a_n_aux[2] * sin_phase,
                a_n_aux[3] * sin_phase,
            )
            return alloc, ua, np.array(ua)
        alloc = self.allocator.allocate(tau, psi, self._w_values)
        return alloc, (0.0, 0.0, 0.0, 0.0), _ZERO4.copy()

    def step(self, t: float, x1: Any, x2: Any) -> ControlOutput:
        """U for the measured state (x1, x2) at time t (s)."""
        x1 = np.asarray(x1, dtype=float)
        x2 = np.asarray(x2, dtype=float)
        if x1.shape != (3,) or x2.shape != (3,):
            raise ValueError(f'controller step needs finite x1 (3) and x2 (3), got {x1}, {x2}')
        p = x1.tolist()
        v = x2.tolist()
        if not (
            math.isfinite(p[0])
            and math.isfinite(p[1])
            and math.isfinite(p[2])
            and math.isfinite(v[0])
            and math.isfinite(v[1])
            and math.isfinite(v[2])
        ):
            raise ValueError(f'controller step needs finite x1 (3) and x2 (3), got {x1}, {x2}')
        if not math.isfinite(t):
            raise ValueError(f'controller step needs a finite time, got {t}')
        if not self._started:
            self.set_start_pose(t, p)
        pos, vel, acc = self.reference.sample_components(t - self._origin)
        ref = ReferenceSample(np.array(pos), np.array(vel), np.array(acc))
        tau = self.law.wrench_components(p, v, pos, vel, acc, self.current_estimate)
        afd = self._afd
        window = afd.active and afd.t0 <= t <= afd.t0 + afd.duration
        if tau is None:
            return _zero_thrust(ref, np.zeros(3), np.full(3, math.nan), window, valid=False)
        tau_d = np.array(tau)
        psi = p[2]
        monitor = self.safe_state
        if monitor is not None:
            if monitor.mode == ZERO:
                return _zero_thrust(ref, tau_d.copy(), tau_d, False, valid=True)
            code = monitor.observe(t, tau, psi)
            if code is not None:
                self._enter_safe_state(monitor, code, t, x1)
        alloc, ua, u_aux = self._allocate(tau, psi, t, window)
        uc = alloc.u_c.tolist()
        u0, u1, u2, u3 = uc[0] + ua[0], uc[1] + ua[1], uc[2] + ua[2], uc[3] + ua[3]
        if not (
            math.isfinite(u0) and math.isfinite(u1) and math.isfinite(u2) and math.isfinite(u3)
        ):
            # cannot happen with validated inputs; never send it
            return _non_finite(alloc, u_aux, ref, tau_d, window)
        (a0, a1, a2, a3), (b0, b1, b2, b3) = self.limits.lower, self.limits.upper
        saturated = (
            u0 < a0 or u0 > b0 or u1 < a1 or u1 > b1 or u2 < a2 or u2 > b2 or u3 < a3 or u3 > b3
        )
        if saturated:
            u0 = a0 if u0 < a0 else (b0 if u0 > b0 else u0)
            u1 = a1 if u1 < a1 else (b1 if u1 > b1 else u1)
            u2 = a2 if u2 < a2 else (b2 if u2 > b2 else u2)
            u3 = a3 if u3 < a3 else (b3 if u3 > b3 else u3)
        return ControlOutput(
            np.array((u0, u1, u2, u3)),
            alloc.u_c,
            u_aux,
            alloc.attained,
            ref,
            alloc.unattained,
            saturated,
            tau_d,
            window,
            True,
            alloc,
        )


def _non_finite(
    alloc: AllocationResult,
    u_aux: np.ndarray,
    ref: ReferenceSample,
    tau_d: np.ndarray,
    window: bool,
) -> ControlOutput:
    """Return the output of a step whose u came out non-finite: zero thrust, invalid."""
    zero3 = np.zeros(3)
    return ControlOutput(
        np.zeros(4),
        alloc.u_c,
        u_aux,
        zero3,
        ref,
        zero3.copy(),
        True,
        tau_d,
        window,
        False,
        alloc,
    )


def _zero_thrust(
    ref: ReferenceSample,
    unattained: np.ndarray,
    tau_demand: np.ndarray,
    window: bool,
    valid: bool,
) -> ControlOutput:
    """Return a step's output with zero thrust (a non-finite demand, or the safe state's zero)."""
    return ControlOutput(
        np.zeros(4),
        np.zeros(4),
        np.zeros(4),
        np.zeros(3),
        ref,
        unattained,
        False,
        tau_demand,
        window,
        valid,
        None,
    )
