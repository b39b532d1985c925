"""Exact unicycle integration of a differential-drive robot."""

from __future__ import annotations

import math


def unicycle_step(x: float, y: float, theta: float, v: float, w: float, dt: float) -> tuple[float, float, float]:
    """Returns the pose (x, y, theta) after holding (v, w) for dt seconds, integrated exactly.

    With w != 0 the robot follows a circular arc of radius v / w; with w == 0 a straight line.
    theta is wrapped to (-pi, pi].
    """
    dtheta = w * dt
    if abs(dtheta) < 1e-9:
        # Second-order midpoint form: exact for w == 0, and continuous as w -> 0.
        heading = theta + 0.5 * dtheta
        x_new = x + v * dt * math.cos(heading)
        y_new = y + v * dt * math.sin(heading)
    else:
        radius = v / w
        x_new = x + radius * (math.sin(theta + dtheta) - math.sin(theta))
        y_new = y - radius * (math.cos(theta + dtheta) - math.cos(theta))
    return x_new, y_new, wrap_angle(theta + dtheta)


def wrap_angle(angle: float) -> float:
    """Returns ``angle`` wrapped to (-pi, pi]."""
    wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi


def wheel_speeds(v: float, w: float, wheel_radius_m: float, wheel_separation_m: float) -> tuple[float, float]:
    """Returns the (left, right) wheel angular velocities in rad/s that realise body velocities (v, w)."""
    half = 0.5 * wheel_separation_m
    return (v - w * half) / wheel_radius_m, (v + w * half) / wheel_radius_m
