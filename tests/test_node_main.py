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
        (
            'fault_emulator_node',
            ['--ros-args', '-p', 'thruster_efficiency:=[1.0, 1.0, 1.5, 1.0]'],
            'thruster 3: 1.5 is outside',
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


class _Executor:
    def __init__(self, log):
        self.log = log

    def shutdown(self):
        self.log.append('executor')
        raise KeyboardInterrupt  # the tail of the Ctrl-C that ended the spin


class _Node:
    def __init__(self, name, log):
        self.name, self.log = name, log

    def destroy_node(self):
        import os
        import signal

        os.kill(os.getpid(), signal.SIGINT)  # a Ctrl-C that comes during the clean-up
        self.log.append(self.name)


def test_the_clean_up_runs_to_its_end_through_a_ctrl_c_and_gives_sigint_back():
    import signal

    from rov_msgs_py.node_main import shut_down

    before = signal.getsignal(signal.SIGINT)
    log = []
    shut_down(_Executor(log), [_Node('a', log), _Node('b', log)])  # raises nothing
    assert log == ['executor', 'a', 'b']
    assert signal.getsignal(signal.SIGINT) is before
