"""Recorder node: every topic of the graph to MCAP (ROS 2 CDR), plus the arrays the report needs.

Thin node: subscriptions append rows to lists; `record()` hands a `report.RunRecord` over.
MCAP messages are the CDR bytes of each message as `ros2 bag` stores them (profile ros2,
encoding cdr, schemas in ros2msg text), written with the `mcap` package, so Foxglove and
`ros2 bag` open the file.
"""
from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from rov_msgs_py import convert, qos, ros, topics
from rov_msgs_py.msg import (Clock, DiagnosticArray, Float64MultiArray, Odometry, Path as PathMsg,
                             PoseStamped, WrenchStamped)
from rov_msgs_py.serialization import message_definition, serialize_message, type_name

from .report import RunRecord, Series


class McapRecording:
    """Raw-CDR MCAP writer (ros2 profile); one channel per topic."""

    def __init__(self, path: Path):
        from mcap.writer import CompressionType, Writer
        self._fh = open(path, 'wb')
        self._writer = Writer(self._fh, compression=CompressionType.ZSTD)
        self._writer.start(profile='ros2', library='rov_aftc recorder')
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}

    def channel(self, topic: str, msg_type: type) -> int:
        if topic not in self._channels:
            name = type_name(msg_type)
            if name not in self._schemas:
                self._schemas[name] = self._writer.register_schema(
                    name=name, encoding='ros2msg', data=message_definition(msg_type).encode())
            self._channels[topic] = self._writer.register_channel(
                topic=topic, message_encoding='cdr', schema_id=self._schemas[name])
        return self._channels[topic]

    def write(self, channel: int, data: bytes, t_ns: int) -> None:
        self._writer.add_message(channel_id=channel, log_time=t_ns, publish_time=t_ns, data=data)

    def close(self) -> None:
        self._writer.finish()
        self._fh.close()


class GraphRecorder(ros.Node):
    """Subscribes every topic of the contract; records arrays and (optionally) MCAP."""

    def __init__(self, mcap_path: Optional[Path] = None,
                 on_status: Optional[Callable[[str], None]] = None, record_truth: bool = True, **kwargs):
        super().__init__('rov_recorder', **kwargs)
        self._mcap = McapRecording(mcap_path) if mcap_path is not None else None
        self._on_status = on_status
        self.rows: dict[str, list] = {k: [] for k in (
            'odom', 'reference', 'thrust', 'residual', 'command', 'isolation', 'w_hat', 'truth')}
        self.sim_time = 0.0
        self.status_log: list[str] = []
        self._last_status = ''
        sensor = qos.sensor_qos(lockstep=True)
        spec = [
            (Clock, topics.CLOCK, qos.CLOCK_QOS, self._on_clock),
            (Odometry, topics.ODOM, sensor, self._on_odom),
            (Float64MultiArray, topics.THRUSTER_CMD, qos.COMMAND_QOS, self._on_thrust),
            (WrenchStamped, topics.WRENCH_CMD, qos.COMMAND_QOS, None),
            (Float64MultiArray, topics.RESIDUAL, qos.COMMAND_QOS, self._on_residual),
            (Float64MultiArray, topics.W_HAT, qos.LATCHED_QOS, self._on_w_hat),
            (DiagnosticArray, topics.STATUS, qos.COMMAND_QOS, self._on_diag),
            (Float64MultiArray, topics.SIM_TRUTH, qos.COMMAND_QOS, self._on_truth if record_truth else None),
            (PoseStamped, topics.REFERENCE, qos.COMMAND_QOS, self._on_reference),
            (PathMsg, topics.REFERENCE_PATH, qos.LATCHED_QOS, None),
            (Float64MultiArray, topics.FDD_COMMAND, qos.LATCHED_QOS, self._on_command),
            (Float64MultiArray, topics.ISOLATION, qos.COMMAND_QOS, self._on_isolation),
            (Float64MultiArray, topics.ALLOCATION, qos.COMMAND_QOS, None),
        ]
        self._subs = [self.create_subscription(mt, name, self._callback(mt, name, handler), profile)
                      for mt, name, profile, handler in spec]

    def _callback(self, msg_type, topic, handler):
        channel = self._mcap.channel(topic, msg_type) if self._mcap is not None else None

        def cb(msg):
            if channel is not None:
                self._mcap.write(channel, serialize_message(msg), int(self.sim_time * 1e9))
            if handler is not None:
                handler(msg)
        return cb

    def _on_clock(self, msg) -> None:
        self.sim_time = convert.stamp_to_sec(msg.clock)

    def _on_odom(self, msg) -> None:
        t, x1, x2 = convert.odometry_to_state(msg)
        self.sim_time = max(self.sim_time, t)
        self.rows['odom'].append([t, *x1, *x2])

    def _on_thrust(self, msg) -> None:
        self.rows['thrust'].append([self.sim_time, *msg.data])

    def _on_residual(self, msg) -> None:
        d = list(msg.data)
        if len(d) == len(topics.RESIDUAL_LAYOUT):
            self.rows['residual'].append([d[-1], *d[:-1]])

    def _on_w_hat(self, msg) -> None:
        self.rows['w_hat'].append([self.sim_time, *msg.data])

    def _on_truth(self, msg) -> None:
        d = list(msg.data)
        if len(d) == len(topics.TRUTH_LAYOUT):
            self.rows['truth'].append([d[-1], *d[:-1]])
            self.sim_time = max(self.sim_time, d[-1])

    def _on_reference(self, msg) -> None:
        self.rows['reference'].append([convert.stamp_to_sec(msg.header.stamp), msg.pose.position.x,
                                       msg.pose.position.y, convert.quaternion_to_yaw(msg.pose.orientation)])

    def _on_command(self, msg) -> None:
        d = list(msg.data)
        if len(d) == len(topics.FDD_COMMAND_LAYOUT):
            self.rows['command'].append(d)

    def _on_isolation(self, msg) -> None:
        d = list(msg.data)
        if len(d) == len(topics.ISOLATION_LAYOUT):
            self.rows['isolation'].append(d)

    def _on_diag(self, msg) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            line = f"{status.message}" + ''.join(f" {k}={v}" for k, v in values.items() if k != 'stamp_s')
            if status.message != self._last_status:
                self._last_status = status.message
                self.status_log.append(f't={self.sim_time:7.2f} s  {line}')
                if self._on_status is not None:
                    self._on_status(self.status_log[-1])

    def record(self, scenario: str, wall_time_s: float, c3: float, mass_diag) -> RunRecord:
        s = self.rows
        truth = Series.from_rows(s['truth'], len(topics.TRUTH_LAYOUT) - 1) if s['truth'] else None
        return RunRecord(
            scenario=scenario, wall_time_s=wall_time_s,
            odom=Series.from_rows(s['odom'], 6), reference=Series.from_rows(s['reference'], 3),
            thrust=Series.from_rows(s['thrust'], 4), residual=Series.from_rows(s['residual'], 5),
            command=Series.from_rows(s['command'], len(topics.FDD_COMMAND_LAYOUT) - 1),
            isolation=Series.from_rows(s['isolation'], len(topics.ISOLATION_LAYOUT) - 1),
            w_hat=Series.from_rows(s['w_hat'], 4), truth=truth, c3=c3, mass_matrix_diag=tuple(mass_diag))

    def close(self) -> None:
        if self._mcap is not None:
            self._mcap.close()
            self._mcap = None
