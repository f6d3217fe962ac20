"""Console scripts: user mistakes at start-up are one line and exit status 2, never a traceback."""

from pathlib import Path
import subprocess
import sys

import pytest

BIN = Path(sys.executable).parent


@pytest.mark.parametrize(
    'executable, args, needle',
    [
        ('controller_node', ['--ros-args', '-p', 'gains.k1:=1'], "parameter 'gains.k1'"),
        ('detector_node', ['--ros-args', '-p'], '-p'),
        ('supervisor_node', ['--ros-args', '--params-file', 'no/such/file.yaml'], 'file.yaml'),
        ('isolator_node', ['--ros-args', '-p', 'mode:=sideways'], 'mode'),
        ('sim_node', ['--ros-args', '-p', 'seed:=1.5'], "parameter 'seed'"),
        (
            'vehicle_driver_node',
            ['--ros-args', '-p', 'nav_frame_convention:=up'],
            'nav_frame_convention',
        ),
    ],
)
def test_bad_start_up_input_is_one_clear_line(executable, args, needle):
    proc = subprocess.run(
        [str(BIN / executable), *args], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 2, proc.stderr
    assert 'Traceback' not in proc.stderr and 'Traceback' not in proc.stdout
    assert needle in proc.stderr
