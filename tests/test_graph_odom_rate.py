"""
The whole graph at a low odometry rate: run_graph --odom-rate 25 in lockstep on a short fault.

The simulator integrates at 200 Hz and publishes every 8th step; the controller answers each
sample and the plant holds its command in between; the FDD chain works on the 25 Hz stamps
(window rules in seconds, rov_fdd.sampling). tests/scenarios/odom_rate_fault.yaml: w3 = 0.6 at
12 s, 48 s.
"""

import json
import os
from pathlib import Path
import subprocess
import sys

import pytest
from rov_msgs_py.pytest_fixtures import next_domain_id

SCENARIO = Path(__file__).parent / 'scenarios' / 'odom_rate_fault.yaml'
RATE_HZ = 25.0


@pytest.mark.slow
def test_a_fault_is_isolated_and_identified_at_25_hz_odometry(tmp_path):
    env = dict(
        os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(next_domain_id())
    )
    cmd = [
        sys.executable,
        '-m',
        'rov_bringup.run_graph',
        '--scenario',
        str(SCENARIO),
        '--odom-rate',
        f'{RATE_HZ:g}',
        '--no-mcap',
        '--no-figures',
        '--out',
        str(tmp_path),
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert 'odometry 25 Hz (every 8 physics steps' in proc.stdout
    summary = json.loads((tmp_path / 'summary.json').read_text())
    # /rov/odom at 25 Hz: 48 s * 25 + step 0 (and its start-up re-publications, a few)
    recorded = next(line for line in proc.stdout.splitlines() if 'recorded' in line)
    odom = int(recorded.split('/rov/odom ')[1].split(',')[0])
    assert 48 * 25 + 1 <= odom <= 48 * 25 + 10, recorded
    phases = summary['afd_phases']
    assert [p['decision'] for p in phases] == ['fault'], json.dumps(phases, indent=1)
    assert phases[0]['isolated_thruster'] == 3
    w_hat = summary['w_hat_final']
    assert abs(w_hat[2] - 0.6) <= 0.05, w_hat
    assert all(abs(w_hat[i] - 1.0) <= 0.05 for i in (0, 1, 3)), w_hat
    assert summary['w_true_final'] == [1.0, 1.0, 0.6, 1.0]
