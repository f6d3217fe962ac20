"""
Orientation formulas shared by messages, recorded columns and the vehicle driver.

Orientation formulas shared by messages (`convert`), recorded columns (`cdr_columns`, the
recorder) and the vehicle driver: one implementation each. No middleware imports.
"""

import math


def quaternion_yaw(qx: float, qy: float, qz: float, qw: float) -> float:
    """Yaw (about the frame's z axis, ZYX convention) of a quaternion, rad in (-pi, pi]."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def body_to_world_rates(psi: float, u: float, v: float) -> tuple[float, float]:
    """(x_dot, y_dot): the body-frame velocity (u, v) at heading psi in the world frame."""
    c, s = math.cos(psi), math.sin(psi)
    return c * u - s * v, s * u + c * v
