"""
The console script `ardusub_driver_node` in a subprocess, against the autopilot stand-in.

Bad parameters are one line and exit status 2; SIGTERM (run_graph's stop) sends neutral PWM,
disarms and restores every autopilot parameter the driver changed before it exits 0.
"""

import os
import signal
import subprocess
import sys
import time

from ardusub_standin import StandIn
import pytest


def driver_process(*params):
    args = [sys.executable, '-m', 'rov_driver.ardusub_driver_node', '--ros-args']
    for p in params:
        args += ['-p', p]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.mark.parametrize(
    'override, text',
    [
        ('thrusters.t2.motor:=2', 'motor: each must be different'),
        ("mavlink_url:=''", 'mavlink_url'),
        ('flight_mode:=AUTO', 'flight_mode'),
    ],
)
def test_bad_parameters_are_one_line_without_traceback(override, text):
    proc = driver_process(override)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2, out + err
    assert text in out + err and 'Traceback' not in out + err


def test_sigterm_restores_the_autopilot_and_exits_zero():
    ap = StandIn().start()
    proc = driver_process(f'mavlink_url:={ap.url}', 'request_retry_s:=0.3')
    try:
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and not (
            ap.armed and ap.param('SERVO1_FUNCTION') == 62 and len(ap.rc_overrides) > 3
        ):
            time.sleep(0.05)
        assert ap.armed and ap.param('SERVO1_FUNCTION') == 62, ap.events
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) == 0
        out, err = proc.communicate()
        assert 'Traceback' not in out + err
        assert [ap.param(f'SERVO{n}_FUNCTION') for n in range(1, 5)] == [33, 34, 35, 36]
        assert ap.param('RC_OVERRIDE_TIME') == 3.0 and not ap.armed
        assert ap.rc_overrides[-1][11:15] == [1500] * 4
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        proc.stdout.close()
        proc.stderr.close()
        ap.stop()
