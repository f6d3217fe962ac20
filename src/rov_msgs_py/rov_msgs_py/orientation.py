"""The yaw of a quaternion: the one formula, for messages (`convert`), recorded columns
(`cdr_columns`) and the vehicle driver's navigation frames. No middleware imports."""
import math


def quaternion_yaw(qx: float, qy: float, qz: float, qw: float) -> float:
    """Yaw (rotation about the frame's z axis, ZYX convention) of a quaternion, rad in (-pi, pi]."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
