"""
The ArduSub driver on a real ArduSub SITL binary, only when one is named.

ARDUSUB_SITL=/path/to/ardusub (ArduSub 4.5 SITL, not shipped: ../shared/ardusub/README.md) and
optionally ARDUSUB_SITL_DEFAULTS (default: <prefix>/params/sub-6dof.parm beside bin/). SITL is
started as the README says (vectored_6dof, home altitude 0, wiped EEPROM) on its own instance;
the driver in-process must set it up, publish odometry once the EKF has its origin (~40 s), move
the vehicle forward for a forward thrust and report ERROR when
SITL is killed.
"""

import math
import os
from pathlib import Path
import random
import shutil
import subprocess
import tempfile
import time

import pytest
from rov_msgs_py import convert, msg, qos, ros
from rov_msgs_py.topics import ODOM, THRUSTER_CMD

BINARY = os.environ.get('ARDUSUB_SITL', '')
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        not BINARY,
        reason='no ArduSub SITL binary: set ARDUSUB_SITL=/path/to/ardusub (not shipped, see '
        '../shared/ardusub/README.md)',
    ),
]
HOME = '33.810313,-118.393867,0,185'


@pytest.fixture
def sitl():
    binary = Path(BINARY)
    assert binary.is_file(), f'ARDUSUB_SITL={BINARY}: no such file'
    defaults = os.environ.get(
        'ARDUSUB_SITL_DEFAULTS', str(binary.parent.parent / 'params' / 'sub-6dof.parm')
    )
    instance = random.randrange(1, 20)
    workdir = tempfile.mkdtemp(prefix='ardusub-sitl-')
    log = open(Path(workdir) / 'sitl.log', 'w')
    proc = subprocess.Popen(
        [
            str(binary),
            '-w',
            '--model',
            'vectored_6dof',
            '--home',
            HOME,
            '--defaults',
            defaults,
            f'-I{instance}',
        ],
        cwd=workdir,
        stdout=log,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
    )
    yield proc, f'tcp:127.0.0.1:{5760 + 10 * instance}'
    if proc.poll() is None:
        proc.terminate()
        proc.wait(10)
    log.close()
    shutil.rmtree(workdir, ignore_errors=True)


def test_driver_flies_sitl_forward_and_reports_a_killed_sitl(context, spin_until, sitl):
    from rov_driver.ardusub_driver_node import ArduSubDriverNode

    proc, url = sitl
    time.sleep(0.5)
    driver = ArduSubDriverNode(
        context=context, cli_args=['--ros-args', '-p', f'mavlink_url:={url}']
    )
    peer = ros.create_node('controller_peer', context=context)
    odom = []
    peer.create_subscription(msg.Odometry, ODOM, odom.append, qos.ODOM_QOS)
    cmd = peer.create_publisher(msg.Float64MultiArray, THRUSTER_CMD, qos.COMMAND_QOS)
    ex = ros.executors.SingleThreadedExecutor(context=context)
    ex.add_node(driver)
    ex.add_node(peer)
    try:
        assert spin_until(ex, lambda: len(odom) > 50, timeout=120.0), driver.session.status(
            time.monotonic()
        )
        _, x0, _ = convert.odometry_to_state(odom[-1])
        end = time.monotonic() + 5.0
        while time.monotonic() < end:
            cmd.publish(msg.Float64MultiArray(data=[20.0] * 4))
            spin_until(ex, lambda: False, timeout=0.02)
        _, x1, _ = convert.odometry_to_state(odom[-1])
        forward = (x1[0] - x0[0]) * math.cos(x0[2]) + (x1[1] - x0[1]) * math.sin(x0[2])
        assert forward > 1.0, (x0, x1)
        proc.kill()
        proc.wait()
        assert spin_until(
            ex, lambda: driver.session.status(time.monotonic())[0] == 'error', timeout=10.0
        )
    finally:
        ex.shutdown()
        driver.destroy_node()
        peer.destroy_node()
