"""Angle wrapping to ``(-pi, pi]``, exact, for every layer.

Angles are periodic: a heading error of ``2 pi + 0.1`` rad *is* 0.1 rad.
The fuzzy maps (layer 2), the plants and the classic controllers (layer 4)
all wrap with these functions, so they agree to the bit.

No rounding: the result is exactly ``angle - k * (2 * math.pi)`` for an
integer k (``fmod`` is exact and the shifts by ``2 pi`` are exact too, by
Sterbenz's lemma), so an angle already in range comes back unchanged and
nothing drifts over many steps.
"""
import math
from math import fmod

import numpy as np

__all__ = ["wrap_angle_scalar", "wrap_angle_array"]

_PI = math.pi
_TWO_PI = 2.0 * math.pi


def wrap_angle_scalar(angle):
    """`angle` (rad, a finite float) wrapped to ``(-pi, pi]``; ``-pi`` ->
    ``+pi``."""
    if -_PI < angle <= _PI:
        return angle
    angle = fmod(angle, _TWO_PI)
    if angle > _PI:
        return angle - _TWO_PI
    if angle <= -_PI:
        return angle + _TWO_PI
    return angle


def wrap_angle_array(angle):
    """Elementwise :func:`wrap_angle_scalar` of a finite float array (the
    same bits)."""
    angle = np.fmod(angle, _TWO_PI)
    angle = np.where(angle > _PI, angle - _TWO_PI, angle)
    return np.where(angle <= -_PI, angle + _TWO_PI, angle)
