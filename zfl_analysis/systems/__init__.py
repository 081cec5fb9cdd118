"""python-control systems: the DH block and the unicycle plant.

Every factory returns a `control.NonlinearIOSystem` whose signals use the
names of :mod:`zfl_analysis.signals`.
"""
from .tracking_error import (D_MIN, tracking_error, tracking_error_paper,
                             tracking_error_scalar, tracking_error_system)
from .p3dx import p3dx_mjcf, p3dx_plant
from .plants import PLANTS, named_plant
from .unicycle import (WheelGeometry, apply_wheel_limits, unicycle,
                       unicycle_continuous, unicycle_step,
                       unicycle_step_scalar, wrap_angle, wrap_angle_scalar)

__all__ = [
    "D_MIN", "tracking_error", "tracking_error_scalar",
    "tracking_error_paper", "tracking_error_system",
    "WheelGeometry", "apply_wheel_limits", "unicycle", "unicycle_continuous",
    "unicycle_step", "unicycle_step_scalar", "wrap_angle",
    "wrap_angle_scalar", "p3dx_plant", "p3dx_mjcf", "PLANTS", "named_plant",
]
