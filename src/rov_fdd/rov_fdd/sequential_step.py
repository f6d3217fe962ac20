"""
The sequential test (rov_fdd.sequential_test) on the supervisor's residual samples.

One rule for the supervisor node and the closed loop (issue 23): `Supervisor.step(...,
sample=Residual)` hands each sample, as it answers it, to `SequentialStep.step` with its own
state, and uses the alarm as (10)'s detection beside it. What the step wires:
- the test's residual is Xi xi_eq of (10), the detector's xi_eq scaled by Xi = diag(xi_gain) M
  (`rov_fdd.config.xi_scale`, the detector's own scale);
- the heading psi and the thrust u in force come with the sample (/rov/fdd/residual: the detector
  pairs the odometry, tau_c and the controller's allocation by stamp);
- the command in force is the supervisor's last command (hold, u_aux on), W_hat the supervisor's:
  a sample the supervisor defers while deciding is stepped when it is answered, after the decision,
  so a graph whose isolation result comes samples later takes the closed loop's decisions;
- `peak` is the largest statistic where an alarm counts (not in the settle or the injection,
  where the phase under way covers a new fault): the closed loop's summary `sequential`.
A sample without a finite heading, thrust or residual restarts the test (it never alarms then).
"""

from typing import Sequence

import numpy as np
from rov_fdd.sequential_test import SequentialTest
from rov_msgs_py.codecs import Residual


class SequentialStep:
    """The sequential test beside (10); see the module docstring."""

    def __init__(self, test: SequentialTest, xi_scale: Sequence[float] | np.ndarray) -> None:
        """test: the CUSUM (rov_fdd.config.build_sequential_test); xi_scale: diag(Xi) of (10)."""
        scale = [float(v) for v in xi_scale]
        if len(scale) != 3:
            raise ValueError(f'sequential step: Xi needs 3 values, got {scale}')
        self.test = test
        self.xi_scale = (scale[0], scale[1], scale[2])
        self.peak = 0.0

    @property
    def statistic(self) -> float:
        """Return max_i C_i now (N s)."""
        return self.test.statistic

    def step(
        self,
        t: float,
        sample: Residual | None,
        valid: bool,
        in_force: tuple[bool, bool],
        w_hat: Sequence[float] | np.ndarray,
        counts: bool,
    ) -> bool:
        """
        One residual sample at t (s); return whether the test alarms.

        in_force: (hold, u_aux on) of the supervisor's last command; counts: the supervisor is in
        none of the settle and the injection (the alarm counts: it updates `peak`).
        """
        test = self.test
        if sample is None:
            test.reset()
            return False
        a, b, c = self.xi_scale
        x = sample.xi_eq
        hold, injecting = in_force
        alarm = test.step(
            t, [a * x[0], b * x[1], c * x[2]], sample.psi, sample.u, w_hat, hold, injecting, valid
        )
        if counts and test.statistic > self.peak:
            self.peak = test.statistic
        return alarm
