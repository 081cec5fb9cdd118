"""Differential-drive robot as a kinematic unicycle (eqs. 1-2).

Eq. 1 of the paper, ``x' = v cos theta, y' = v sin theta, theta' = omega``,
is integrated *exactly* over a sample step ``h`` with ``(v, omega)`` held
(zero-order hold): the robot moves along a circular arc, whose chord is
``v h sinc(omega h / 2)`` long and points along ``theta + omega h / 2``::

    x'     = x + v h sinc(omega h/2) cos(theta + omega h/2)
    y'     = y + v h sinc(omega h/2) sin(theta + omega h/2)
    theta' = wrap(theta + omega h)                  (to (-pi, pi])

with ``sinc(a) = sin(a)/a``: no ``omega = 0`` branch, the straight line is
the continuous limit.  Commands reach the ground through the wheels (eq. 2):
commanded wheel speeds are clipped to ``+-wheel_speed_limit`` (the plant
actuator limit of ``zfl-method.md`` 4.3), the disturbances ``dwr, dwl``
(rad/s, the paper's noise model) are added after the clip and not
re-clipped, and eq. 2 maps back to body velocities.

Array functions broadcast and validate; the ``_scalar`` functions use
``math`` for the once-per-step simulation path and give the same bits on
platforms where NumPy's float64 ``sin``/``cos`` are the C library's (NumPy
2.x on x86-64 Linux; the tests check it).
"""
import math
import numbers
from dataclasses import dataclass
from math import cos, isfinite, sin
from typing import Optional

import control as ct
import numpy as np

from .._angles import wrap_angle_array as _wrap_array
from .._angles import wrap_angle_scalar
from .._checks import as_finite_array, check_positive
from .._params import ParamCheck, RuntimeParams
from ..signals import PLANT_INPUTS, POSE
from .plant_batch import UnicycleBatch

__all__ = ["WheelGeometry", "wrap_angle", "wrap_angle_scalar",
           "unicycle_step", "unicycle_step_scalar", "apply_wheel_limits",
           "wheel_speed_fn",
           "unicycle", "unicycle_continuous", "UnicyclePlant"]

# Below this |a|, sinc(a) = 1 - a^2/6 with truncation error a^4/120 < 1e-26,
# far below one ulp of 1; above it sin(a)/a is accurate to an ulp.  The
# branch exists only to avoid 0/0 at a = 0.
_SINC_SERIES_BELOW = 2.0 ** -20


def _positive_scalar(value, name):
    """Return `value` as a float, refusing non-finite or non-positive."""
    value = float(as_finite_array(value, name, ndim=0))
    if not value > 0.0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return value


@dataclass(frozen=True)
class WheelGeometry:
    """Wheel geometry and actuator limit of a differential-drive robot.

    Parameters
    ----------
    track : float, optional
        Distance L between the wheel contact points, m (paper: 0.39).
    wheel_radius : float, optional
        Wheel radius r_w, m (paper: 0.10).
    wheel_speed_limit : float or None, optional
        Each commanded wheel speed is clipped to ``+-wheel_speed_limit``,
        rad/s, before disturbances are added (default 12, about 1.2 m/s rim
        speed; ``None`` = no clip).

    Examples
    --------
    >>> WheelGeometry()                      # the paper's robot: m, m, rad/s
    WheelGeometry(track=0.39, wheel_radius=0.1, wheel_speed_limit=12.0)

    Raises
    ------
    ValueError
        If a value is not finite and positive.
    """

    track: float = 0.39
    wheel_radius: float = 0.10
    wheel_speed_limit: Optional[float] = 12.0

    def __post_init__(self):
        # object.__setattr__: the dataclass is frozen; store clean floats.
        for field in ("track", "wheel_radius", "wheel_speed_limit"):
            value = getattr(self, field)
            if value is not None or field != "wheel_speed_limit":
                object.__setattr__(self, field, _positive_scalar(
                    value, f"WheelGeometry.{field}"))

    def to_wheels(self, v, omega):
        """Wheel speeds ``(wr, wl) = (v +- omega L/2) / r_w``, rad/s.

        Inverse of eq. 2, no clip; `v` in m/s, `omega` in rad/s (positive
        counter-clockwise), array_like, broadcast.
        """
        v = as_finite_array(v, "command v")
        omega = as_finite_array(omega, "command omega")
        half_track = 0.5 * self.track
        wr = (v + omega * half_track) / self.wheel_radius
        wl = (v - omega * half_track) / self.wheel_radius
        return wr[()], wl[()]

    def to_body(self, wr, wl):
        """Body velocities of eq. 2 from wheel speeds `wr`, `wl` (rad/s).

        Returns ``v = (wr + wl) r_w / 2`` (m/s) and
        ``omega = (wr - wl) r_w / L`` (rad/s), broadcast.
        """
        wr = as_finite_array(wr, "wheel speed wr")
        wl = as_finite_array(wl, "wheel speed wl")
        v = (wr + wl) * (0.5 * self.wheel_radius)
        omega = (wr - wl) * self.wheel_radius / self.track
        return v[()], omega[()]


def wheel_speed_fn(geometry):
    """Scalar wheel speeds reaching the ground: eq. 2 inverted, clip, disturb.

    Returns ``wheels(v, omega, dwr, dwl) -> (wr, wl)`` in rad/s: the
    commanded wheel speeds clipped to the geometry's limit, plus the
    disturbances (not re-clipped). The geometry is folded into constants
    once, so the per-step call does no set-up. Every plant uses it, so all
    see the same actuator.
    """
    half_track = 0.5 * geometry.track
    radius = geometry.wheel_radius
    # No limit = an infinite one: min/max then return finite values as is.
    limit = geometry.wheel_speed_limit
    limit = math.inf if limit is None else limit
    low = -limit

    def wheels(v, omega, dwr, dwl):
        wr = (v + omega * half_track) / radius
        wl = (v - omega * half_track) / radius
        return (min(max(wr, low), limit) + dwr,
                min(max(wl, low), limit) + dwl)
    return wheels


def _body_velocity_fn(geometry):
    """Scalar `apply_wheel_limits` with the geometry folded into constants.

    Same operations in the same order as the array version, so the same
    bits; built once per system so the per-step call does no set-up.
    """
    wheels = wheel_speed_fn(geometry)
    half_radius = 0.5 * geometry.wheel_radius
    radius, track = geometry.wheel_radius, geometry.track

    def actual(v, omega, dwr, dwl):
        wr, wl = wheels(v, omega, dwr, dwl)
        return (wr + wl) * half_radius, (wr - wl) * radius / track
    return actual


def apply_wheel_limits(v, omega, dwr, dwl, geometry=None):
    """Body velocities the robot actually achieves for a command.

    Commanded wheel speeds (eq. 2 inverted) are clipped to
    ``+-geometry.wheel_speed_limit``, the disturbances are added after the
    clip and not re-clipped, and eq. 2 gives back ``(v, omega)``.

    Parameters
    ----------
    v : array_like
        Commanded forward speed, m/s.
    omega : array_like
        Commanded yaw rate, rad/s.
    dwr, dwl : array_like
        Additive right/left wheel-speed disturbances, rad/s.
    geometry : WheelGeometry, optional
        Defaults to the paper's robot, ``WheelGeometry()``.

    Returns
    -------
    v, omega : ndarray or float
        Actual forward speed (m/s) and yaw rate (rad/s), broadcast.

    Examples
    --------
    ``v = 0.5, omega = 6`` asks for wheel speeds 16.7 and -6.7 rad/s; the
    right wheel is clipped to 12 rad/s, which slows and straightens the
    robot:

    >>> v, omega = apply_wheel_limits(0.5, 6.0, 0.0, 0.0)
    >>> round(float(v), 6), round(float(omega), 6)
    (0.265, 4.794872)
    """
    geometry = _check_geometry(geometry)
    dwr = as_finite_array(dwr, "disturbance dwr")
    dwl = as_finite_array(dwl, "disturbance dwl")
    wr, wl = geometry.to_wheels(v, omega)
    limit = geometry.wheel_speed_limit
    if limit is not None:
        wr = np.clip(wr, -limit, limit)
        wl = np.clip(wl, -limit, limit)
    return geometry.to_body(wr + dwr, wl + dwl)


def wrap_angle(angle):
    """Wrap angles (rad, array_like) to ``(-pi, pi]``; ``-pi`` -> ``+pi``.

    No rounding: the result is exactly ``angle - k * (2 * math.pi)`` for an
    integer k, so an angle already in range comes back unchanged.

    Parameters
    ----------
    angle : array_like
        Angles, rad.

    Returns
    -------
    ndarray or float
        The angles in ``(-pi, pi]``, rad.

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2)), float(wrap_angle(-np.pi))
    (-1.5707963267948966, 3.141592653589793)
    """
    return _wrap_array(as_finite_array(angle, "angle"))[()]


_STEP_NAMES = ("pose x", "pose y", "pose theta", "command v",
               "command omega", "step h")


def unicycle_step(x, y, theta, v, omega, h):
    """Exact zero-order-hold step of the unicycle (eq. 1), vectorised.

    Parameters
    ----------
    x, y, theta : array_like
        Pose at the start of the step: position in m, heading in rad.
    v, omega : array_like
        Forward speed (m/s) and yaw rate (rad/s) held over the step.
    h : array_like
        Step length, s (positive).

    Returns
    -------
    x, y, theta : ndarray or float
        Pose after the step (m, m, rad), heading wrapped to ``(-pi, pi]``;
        all broadcast to the common shape.

    Examples
    --------
    >>> [float(v) for v in unicycle_step(0.0, 0.0, 0.0, 0.5, 0.0, 2.0)]  # 2 s at 0.5 m/s
    [1.0, 0.0, 0.0]

    Raises
    ------
    ValueError
        If an input is not finite (the message names it) or ``h <= 0``.
    """
    x, y, theta, v, omega, h = (
        as_finite_array(value, name) for value, name in
        zip((x, y, theta, v, omega, h), _STEP_NAMES))
    if np.any(h <= 0.0):
        raise ValueError(f"step h must be positive, got {h!r}")
    turn = omega * h
    half = 0.5 * turn
    with np.errstate(invalid="ignore", divide="ignore"):
        sinc = np.where(np.abs(half) < _SINC_SERIES_BELOW,
                        1.0 - half * half / 6.0, np.sin(half) / half)
    chord = v * h * sinc
    heading = theta + half
    out = np.broadcast_arrays(x + chord * np.cos(heading),
                              y + chord * np.sin(heading),
                              _wrap_array(theta + turn))
    return tuple(np.array(a)[()] for a in out)


def _step(x, y, theta, v, omega, h):
    """`unicycle_step` on floats, no checks (same operations, same bits)."""
    turn = omega * h
    half = 0.5 * turn
    if -_SINC_SERIES_BELOW < half < _SINC_SERIES_BELOW:
        sinc = 1.0 - half * half / 6.0
    else:
        sinc = sin(half) / half
    chord = v * h * sinc
    heading = theta + half
    return (x + chord * cos(heading), y + chord * sin(heading),
            wrap_angle_scalar(theta + turn))


def unicycle_step_scalar(x, y, theta, v, omega, h):
    """Scalar `unicycle_step` for the per-step simulation path.

    Parameters, units and errors as `unicycle_step`, all floats; returns
    the tuple ``(x, y, theta)`` of floats.
    """
    if not (isfinite(x) and isfinite(y) and isfinite(theta) and isfinite(v)
            and isfinite(omega) and isfinite(h) and h > 0.0):
        for value, name in zip((x, y, theta, v, omega, h), _STEP_NAMES):
            if not isfinite(value):
                raise ValueError(
                    f"{name} must be finite, got {float(value)!r}")
        raise ValueError(f"step h must be positive, got {float(h)!r}")
    return _step(x, y, theta, v, omega, h)


def _check_geometry(geometry):
    # None means the paper's robot; anything else must be a WheelGeometry.
    if geometry is None:
        return WheelGeometry()
    if not isinstance(geometry, WheelGeometry):
        raise TypeError(
            f"geometry must be a WheelGeometry, got {type(geometry).__name__}")
    return geometry


def _plant_signals(name, t, state, u):
    """State and input as Python floats, refusing non-finite values.

    Python floats: cheaper arithmetic than NumPy scalars, same bits.  The
    error names the block, the signal and the time.
    """
    x, y, theta = values = state.tolist()
    v, omega, dwr, dwl = inputs = u.tolist()
    if not (isfinite(x) and isfinite(y) and isfinite(theta) and isfinite(v)
            and isfinite(omega) and isfinite(dwr) and isfinite(dwl)):
        for kind, names, vals in (("state", POSE, values),
                                  ("input", PLANT_INPUTS, inputs)):
            for signal, value in zip(names, vals):
                if not isfinite(value):
                    raise ValueError(
                        f"{name}: {kind} {signal} must be finite at "
                        f"t = {t} s, got {value!r}")
    return x, y, theta, v, omega, dwr, dwl


#: Run-time checks of a plant's wheel parameters (the plants' ``params``).
WHEEL_PARAM_CHECKS = {
    "track": ParamCheck(lambda v: check_positive(v, "track"),
                        "a positive, finite track width L in m"),
    "wheel_radius": ParamCheck(lambda v: check_positive(v, "wheel_radius"),
                               "a positive, finite wheel radius in m"),
    "wheel_speed_limit": ParamCheck(
        lambda v: check_positive(v, "wheel_speed_limit", allow_none=True),
        "a positive, finite wheel-speed limit in rad/s, or None (no clip)"),
}


def _wheel_params(geometry, name):
    """``params`` and ``params -> actual(v, omega, dwr, dwl)`` of a plant."""
    defaults = {"track": geometry.track,
                "wheel_radius": geometry.wheel_radius,
                "wheel_speed_limit": geometry.wheel_speed_limit}
    resolve = RuntimeParams(
        name, defaults, WHEEL_PARAM_CHECKS,
        lambda **g: _body_velocity_fn(WheelGeometry(**g)),
        default_settings=_body_velocity_fn(geometry))
    return defaults, resolve


def unicycle(dt=0.05, geometry=None, name="unicycle"):
    """Discrete-time unicycle plant, integrated exactly under zero-order hold.

    Parameters
    ----------
    dt : float, optional
        Sample time h, s (positive, finite; paper: 0.05, real robot: 1).
    geometry : WheelGeometry, optional
        Wheel geometry and limit; defaults to the paper's robot.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time system (``dt`` = `dt`) with inputs ``v`` (m/s),
        ``omega`` (rad/s), ``dwr``, ``dwl`` (rad/s); states and outputs
        ``x, y`` (m) and ``theta`` (rad).  Outputs equal the state (no
        feedthrough), so the loop through a static controller is algebraic-
        loop free.  The update is `apply_wheel_limits` followed by
        `unicycle_step`.  ``params``: the geometry's ``track`` (m),
        ``wheel_radius`` (m) and ``wheel_speed_limit`` (rad/s or None),
        honoured per call (e.g. ``input_output_response(...,
        params={"wheel_speed_limit": 8.0})``).

    Raises
    ------
    ValueError
        For an invalid `dt`; during simulation, for a non-finite input or
        state, naming the signal and the time.

    Notes
    -----
    Every step wraps the heading to ``(-pi, pi]``; an initial heading such
    as ``-pi`` stays as given until the first step (the output is the state,
    not separately wrapped).

    Examples
    --------
    >>> plant = unicycle(dt=0.05)
    >>> plant.input_labels, plant.output_labels, plant.dt
    (['v', 'omega', 'dwr', 'dwl'], ['x', 'y', 'theta'], 0.05)
    """
    if isinstance(dt, bool) or not isinstance(dt, numbers.Real) \
            or not (isfinite(dt) and dt > 0):
        raise ValueError(
            f"unicycle dt must be a positive, finite sample time in s, "
            f"got {dt!r}")
    h = float(dt)
    defaults, actual_for = _wheel_params(_check_geometry(geometry), name)

    def updfcn(t, state, u, params):
        x, y, theta, v, omega, dwr, dwl = _plant_signals(name, t, state, u)
        v, omega = actual_for(params)(v, omega, dwr, dwl)
        return _step(x, y, theta, v, omega, h)

    # outfcn=None: python-control returns the state as the output.
    return UnicyclePlant(updfcn, h, actual_for, name=name, params=defaults)


class UnicyclePlant(ct.NonlinearIOSystem):
    """The discrete unicycle of :func:`unicycle`, with a lock-step ``batch``
    (:class:`~zfl_analysis.systems.plant_batch.UnicycleBatch`: the wheel
    clip and the exact step on ``(N, 3)`` arrays, bit-identical per row).
    """

    def __init__(self, updfcn, h, actual_for, *, name, params):
        super().__init__(updfcn, None, inputs=PLANT_INPUTS, outputs=POSE,
                         states=POSE, dt=h, name=name, params=params)
        self.h = h
        self._actual_for = actual_for

    def batch(self, n, params):
        """Lock-step evaluator for `n` loops with per-loop `params`."""
        return UnicycleBatch(self.name, self.h, self._actual_for, params,
                             _plant_signals, _SINC_SERIES_BELOW)


def unicycle_continuous(geometry=None, name="unicycle"):
    """Continuous-time unicycle (eq. 1) with the same wheel mapping and clip.

    For analysis (describing functions, phase portraits, linearisation);
    simulations of the paper's experiments use the exact discrete `unicycle`.

    Parameters
    ----------
    geometry : WheelGeometry, optional
        Wheel geometry and limit; defaults to the paper's robot.
    name : str, optional
        System name.

    Returns
    -------
    control.NonlinearIOSystem
        Continuous-time system (``dt = 0``), signals as `unicycle`:
        ``d/dt (x, y, theta) = (v_a cos theta, v_a sin theta, omega_a)``
        with ``(v_a, omega_a) = apply_wheel_limits(v, omega, dwr, dwl)``;
        ``params`` as `unicycle`.

    Notes
    -----
    The heading state is *not* wrapped: a continuous state must not jump
    under an ODE solver.  Wrap it afterwards with `wrap_angle` if needed.
    The wheel clip makes the vector field non-smooth where a wheel command
    crosses the limit.

    Examples
    --------
    >>> sys = unicycle_continuous()
    >>> sys.dt, sys.nstates                  # continuous time, (x, y, theta)
    (0, 3)
    """
    defaults, actual_for = _wheel_params(_check_geometry(geometry), name)

    def updfcn(t, state, u, params):
        x, y, theta, v, omega, dwr, dwl = _plant_signals(name, t, state, u)
        v, omega = actual_for(params)(v, omega, dwr, dwl)
        return (v * cos(theta), v * sin(theta), omega)

    return ct.nlsys(updfcn, None, inputs=PLANT_INPUTS, outputs=POSE,
                    states=POSE, dt=0, name=name, params=defaults)
