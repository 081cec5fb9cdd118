"""The DH block: distance and signed heading error to the target (eqs. 9-10).

The paper defines, with the position error ``p_e = (X_e, Y_e, 0)``,
``X_e = x_r - x`` and ``Y_e = y_r - y``, the heading unit vector
``u = (cos theta, sin theta, 0)`` and ``q = u x p_e``::

    D     = ||p_e||                                           (eq. 9)
    phi_e = sgn(q_z) * arccos(u . p_e / D)                    (eq. 10)

`phi_e` is the line-of-sight angle of the target seen from the robot,
positive when the target is to the left (counter-clockwise).  This module
computes it as ``atan2(q_z, u . p_e)``, which equals eq. 10 whenever
``q_z != 0`` and is accurate near 0 and pi, where ``arccos`` loses half its
digits.  The degenerate cases follow the design (``zfl-method.md`` section 5):

- ``D < D_MIN`` (robot on the target): eq. 10 is 0/0; ``phi_e = 0`` so the
  rule (OFF, OFF) stops the robot.
- Target exactly behind (``q_z = 0``, ``u . p_e < 0``): eq. 10 gives
  ``sgn(0) * pi = 0``, "aligned", and the robot would drive away; return
  ``+pi`` (turn counter-clockwise).  ``atan2(-0.0, c < 0) = -pi`` is mapped
  to ``+pi`` for the same reason, so the range is ``(-pi, pi]``.
- Target exactly ahead: 0, as eq. 10.

Angles are in radians here; the rule base converts to degrees at its own
boundary.

The distance is ``sqrt(X_e**2 + Y_e**2)`` wherever that sum is a normal,
finite float (every robot-scale input), and an overflow- and
underflow-free scaled hypot elsewhere, with the differences halved when
they could overflow; so ``D`` is right for any finite input (``D =
1e200`` for a robot 1e200 m from its target, not inf). Why not
``math.hypot`` everywhere: it rounds differently from the sum of squares
on 15 % of the paper runs' samples, so every loop result would change in
its last bits, and NumPy's ``hypot`` rounds differently again.

Inside a loop (:func:`tracking_error_in_block`) the signals must also be
physically meaningful: positions within ``POSITION_LIMIT`` and the heading
within ``HEADING_LIMIT`` (:mod:`zfl_analysis._checks`); the error names the
block, the time and the signal that is out of range.

Three evaluations are offered: `tracking_error` (NumPy, broadcasting),
`tracking_error_scalar` (``math``, for the once-per-step simulation path)
and `tracking_error_paper` (the literal eq. 10, for tests and docs).  The
first two are bit-identical: both use the C library's ``atan2`` (NumPy's
own, SIMD ``arctan2`` differs from it by one ulp on some inputs) and the
same sequence of IEEE operations.
"""
import math
from math import atan2, cos, isfinite, sin, sqrt

import control as ct
import numpy as np

from .._checks import HEADING_LIMIT, POSITION_LIMIT, as_finite_array
from ..signals import CONTROLLER_INPUTS, TRACKING_ERROR

__all__ = ["D_MIN", "tracking_error", "tracking_error_scalar",
           "tracking_error_in_block", "tracking_error_paper",
           "tracking_error_system", "check_controller_inputs"]

#: Distance (m) below which the heading error is undefined and set to 0.
D_MIN = 1e-9

_PI = math.pi

# How each argument is named in error messages, in call order, and the
# largest magnitude it may have inside a loop.
_SIGNAL_NAMES = ("reference xr", "reference yr", "pose x", "pose y",
                 "pose theta")
_LIMITS = (POSITION_LIMIT,) * 4 + (HEADING_LIMIT,)
_UNITS = ("m", "m", "m", "m", "rad")
# Sums of squares in [_TINY, inf) give sqrt to full precision; below, the
# squares may have lost bits to underflow; at inf they overflowed.
_TINY = 2.0 ** -960
_INF = math.inf

# Elementwise C-library atan2.  NumPy's arctan2 dispatches to a SIMD
# implementation on AVX-512 machines that differs from libm by one ulp on
# ~8 % of inputs; using libm in both paths keeps the vectorised and the
# scalar results bit-identical, at ~80 ns per element.
_atan2_libm = np.frompyfunc(atan2, 2, 1)


def _checked(values):
    """Validate the five signals (vectorised path) and return float arrays."""
    return [as_finite_array(value, name)
            for value, name in zip(values, _SIGNAL_NAMES)]


def tracking_error(xr, yr, x, y, theta):
    """Distance and signed heading error from robot pose to reference.

    Vectorised over NumPy broadcasting of all five arguments.

    Parameters
    ----------
    xr, yr : array_like
        Reference (target) position, m.
    x, y : array_like
        Robot position, m.
    theta : array_like
        Robot heading, rad (any real value; it enters through cos and sin).

    Returns
    -------
    D : ndarray or float
        Distance to the reference, m (eq. 9), broadcast to the common shape;
        computed as ``sqrt(X_e**2 + Y_e**2)`` where that cannot overflow or
        underflow, and by a scaled hypot elsewhere (right for any finite
        input; inf only for a distance beyond the largest float).
    phi_e : ndarray or float
        Signed line-of-sight heading error, rad, in ``(-pi, pi]``; positive
        when the target lies counter-clockwise of the heading (eq. 10 with
        the degenerate cases of the module docstring).

    Raises
    ------
    ValueError
        If any entry is NaN or infinite; the message names the signal
        (e.g. ``"pose theta must be finite, ..."``).

    See Also
    --------
    tracking_error_scalar : the same values for scalars, without NumPy.
    tracking_error_paper : the literal eq. 10.

    Examples
    --------
    Heading east, target due north: a quarter turn to the left.

    >>> D, phi_e = tracking_error(0.0, 1.0, 0.0, 0.0, 0.0)
    >>> float(D), float(phi_e)
    (1.0, 1.5707963267948966)
    """
    return _error_arrays(*_checked((xr, yr, x, y, theta)))


def _error_rows(xr, yr, x, y, theta):
    """`tracking_error` of 1-D float arrays of one length whose entries are
    within the loop's limits (checked by the caller): the lock-step path.

    The same operations as `_error_arrays` without its broadcasting and
    overflow guards (differences of positions below ``POSITION_LIMIT``
    cannot overflow); a sum of squares that underflowed (a robot within
    1e-144 m of its target) takes `_error_arrays` for the whole call.
    """
    xe = xr - x
    ye = yr - y
    cos_t = np.cos(theta)
    sin_t = np.sin(theta)
    along = cos_t * xe + sin_t * ye
    q_z = cos_t * ye - sin_t * xe
    squares = xe * xe + ye * ye
    if not (squares >= _TINY).all():
        return _error_arrays(xr, yr, x, y, theta)
    dist = np.sqrt(squares)
    # the C library's atan2 row by row (as _atan2_libm), through map over
    # lists: a third cheaper than frompyfunc's object array
    phi = np.fromiter(map(atan2, q_z.tolist(), along.tolist()), float,
                      len(q_z))
    phi[phi == -_PI] = _PI
    phi[dist < D_MIN] = 0.0
    return dist, phi


def _error_arrays(xr, yr, x, y, theta):
    """`tracking_error` of finite float arrays (no checks): the lock-step
    batch path, whose inputs are checked once per step beforehand."""
    shape = np.broadcast_shapes(xr.shape, yr.shape, x.shape, y.shape,
                                theta.shape)
    with np.errstate(over="ignore", invalid="ignore"):
        xe = xr - x
        ye = yr - y
        cos_t = np.cos(theta)
        sin_t = np.sin(theta)
        along = cos_t * xe + sin_t * ye           # u . p_e
        q_z = cos_t * ye - sin_t * xe             # (u x p_e)_z
        # the sum of squares, not hypot (module docstring); the scaled
        # form only where the sum overflowed or underflowed
        squares = xe * xe + ye * ye
    dist = np.sqrt(squares)
    scaled = ~((squares >= _TINY) & (squares < math.inf))
    if np.any(scaled):
        xr, yr, x, y, cos_t, sin_t, dist, along, q_z, scaled = (
            np.array(a, dtype=a.dtype) for a in np.broadcast_arrays(
                xr, yr, x, y, cos_t, sin_t, dist, along, q_z, scaled))
        k = np.where(squares[()] < math.inf, 1.0, 0.5) * np.ones(shape)
        i = scaled
        dist[i], along[i], q_z[i] = _scaled_error(
            xr[i], yr[i], x[i], y[i], cos_t[i], sin_t[i], k[i], np)
    dist = np.broadcast_to(dist, shape)
    phi = np.asarray(_atan2_libm(q_z, along), dtype=float)
    phi = np.where(phi == -_PI, _PI, phi)
    phi = np.where(dist < D_MIN, 0.0, phi)
    return np.array(dist)[()], phi[()]


def _scaled_error(xr, yr, x, y, cos_t, sin_t, k, xp):
    """``(D, along, q_z)`` without overflow or underflow (arrays or floats).

    The differences are taken of ``k``-scaled coordinates (``k = 0.5``
    where they could overflow, an exact scaling) and the distance is the
    scaled hypot ``m sqrt(1 + (n/m)**2) / k``; ``atan2(q_z, along)`` does
    not depend on the scale. `xp` is ``math``-like (``np`` or ``math``), so
    both paths do the same IEEE operations.
    """
    xe = k * xr - k * x
    ye = k * yr - k * y
    ax, ay = abs(xe), abs(ye)
    if xp is math:
        m, n = max(ax, ay), min(ax, ay)
        dist = 0.0 if m == 0.0 else (m * sqrt(1.0 + (n / m) * (n / m))) / k
    else:
        m, n = np.maximum(ax, ay), np.minimum(ax, ay)
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            r = np.where(m > 0.0, n / np.where(m > 0.0, m, 1.0), 0.0)
            dist = (m * np.sqrt(1.0 + r * r)) / k
    return dist, cos_t * xe + sin_t * ye, cos_t * ye - sin_t * xe


def _raise_nonfinite(values, context=""):
    """Raise ValueError naming the first non-finite or out-of-range signal
    of ``(xr, yr, x, y, theta)`` (the loop's limits)."""
    for value, name, limit, unit in zip(values, _SIGNAL_NAMES, _LIMITS,
                                        _UNITS):
        if not isfinite(value):
            raise ValueError(
                f"{context}{name} must be finite, got {float(value)!r}")
        if not -limit < value < limit:
            raise ValueError(
                f"{context}{name} = {float(value)!r} {unit} is out of range:"
                f" |{name.split()[-1]}| must be below {limit:.7g} {unit} "
                "(zfl_analysis._checks: beyond it a float cannot resolve "
                "1e-9 of the unit)")


def tracking_error_scalar(xr, yr, x, y, theta):
    """Scalar `tracking_error` for the per-step simulation path.

    Uses only ``math`` (no array set-up) and returns exactly the same
    floats as `tracking_error` on the same inputs.

    Parameters
    ----------
    xr, yr : float
        Reference position, m.
    x, y : float
        Robot position, m.
    theta : float
        Robot heading, rad.

    Returns
    -------
    D : float
        Distance, m.
    phi_e : float
        Signed heading error, rad, in ``(-pi, pi]``.

    Raises
    ------
    ValueError
        If an argument is NaN or infinite (the message names it).

    Examples
    --------
    >>> tracking_error_scalar(1.0, 1.0, 0.0, 0.0, 0.0)   # 45 deg to the left
    (1.4142135623730951, 0.7853981633974483)
    """
    if not (isfinite(xr) and isfinite(yr) and isfinite(x) and isfinite(y)
            and isfinite(theta)):
        for value, name in zip((xr, yr, x, y, theta), _SIGNAL_NAMES):
            if not isfinite(value):
                raise ValueError(
                    f"{name} must be finite, got {float(value)!r}")
    return _error(xr, yr, x, y, theta)


def _error(xr, yr, x, y, theta):
    """`tracking_error_scalar` of finite floats (no checks)."""
    # Same operation order as tracking_error: this is what makes the two
    # bit-identical.
    xe = xr - x
    ye = yr - y
    cos_t = cos(theta)
    sin_t = sin(theta)
    along = cos_t * xe + sin_t * ye
    q_z = cos_t * ye - sin_t * xe
    squares = xe * xe + ye * ye
    if _TINY <= squares < _INF:
        dist = sqrt(squares)
    else:                           # overflowed or underflowed: rescale
        k = 1.0 if squares < _INF else 0.5
        dist, along, q_z = _scaled_error(xr, yr, x, y, cos_t, sin_t, k,
                                         math)
    if dist < D_MIN:
        return dist, 0.0
    phi = atan2(q_z, along)
    if phi == -_PI:
        phi = _PI
    return dist, phi


def check_controller_inputs(xr, yr, x, y, theta, block, t):
    """Refuse controller inputs (floats) that are non-finite or out of the
    loop's range, with an error naming `block`, the time `t` (s) and the
    signal. Cheap when they are fine: one chained comparison each.
    """
    P, H = POSITION_LIMIT, HEADING_LIMIT
    if not (-P < xr < P and -P < yr < P and -P < x < P and -P < y < P
            and -H < theta < H):
        _raise_nonfinite((xr, yr, x, y, theta),
                         context=f"{block}: at t = {t} s, ")


def tracking_error_in_block(u, block, t):
    """`tracking_error_scalar` of a controller-input vector, inside a block.

    Parameters
    ----------
    u : ndarray, shape (5,)
        ``xr, yr, x, y, theta`` (m, m, m, m, rad), as a python-control
        output function receives them.
    block : str
        Name of the calling system, for the error message.
    t : float
        Simulation time, s, for the error message.

    Returns
    -------
    D, phi_e : float

    Raises
    ------
    ValueError
        Naming the block, the time and the signal that is non-finite or
        out of the loop's range (positions within ``POSITION_LIMIT`` m, the
        heading within ``HEADING_LIMIT`` rad), e.g. ``"zfl: at t = 0.1 s,
        pose theta must be finite, got nan"``.
    """
    xr, yr, x, y, theta = u.tolist()
    # one chained comparison per signal: False for NaN and +-inf too
    P, H = POSITION_LIMIT, HEADING_LIMIT
    if not (-P < xr < P and -P < yr < P and -P < x < P and -P < y < P
            and -H < theta < H):
        _raise_nonfinite((xr, yr, x, y, theta),
                         context=f"{block}: at t = {t} s, ")
    return _error(xr, yr, x, y, theta)


def tracking_error_paper(xr, yr, x, y, theta):
    """The literal eq. 10 of the paper, in radians.

    ``phi_e = sgn(q_z) * arccos(u . p_e / D)`` with the arccos argument
    clipped to ``[-1, 1]`` (rounding can push it to ``1 + 2e-16``).  Kept to
    show, in tests and docs, that `tracking_error` agrees with the paper
    where the paper is well defined; do not use it in a controller.

    Parameters
    ----------
    xr, yr, x, y : array_like
        Reference and robot positions, m.
    theta : array_like
        Robot heading, rad.

    Returns
    -------
    D : ndarray or float
        Distance, m (eq. 9).
    phi_e : ndarray or float
        Eq. 10 in rad, in ``[-pi, pi]``.  Literal, hence 0 when the target
        is exactly behind (``sgn(0) = 0``), NaN when ``D = 0`` (0/0), and
        inaccurate (~1e-8 rad) near 0 and pi.

    Raises
    ------
    ValueError
        If any entry is NaN or infinite.

    Examples
    --------
    >>> D, phi_e = tracking_error_paper(1.0, 1.0, 0.0, 0.0, 0.0)
    >>> round(float(D), 12), round(float(phi_e), 12)     # m, rad
    (1.414213562373, 0.785398163397)
    """
    xr, yr, x, y, theta = _checked((xr, yr, x, y, theta))
    xe = xr - x
    ye = yr - y
    cos_t = np.cos(theta)
    sin_t = np.sin(theta)
    dist = np.hypot(xe, ye)
    q_z = cos_t * ye - sin_t * xe
    with np.errstate(invalid="ignore", divide="ignore"):
        cosine = np.clip((cos_t * xe + sin_t * ye) / dist, -1.0, 1.0)
    phi = np.sign(q_z) * np.arccos(cosine)
    dist, phi = np.broadcast_arrays(dist, phi)
    return np.array(dist)[()], np.array(phi)[()]


def tracking_error_system(name="tracking_error", dt=None):
    """The DH block as a static python-control system.

    Parameters
    ----------
    name : str, optional
        System name, used in interconnections and error messages.
    dt : None, 0, True or float, optional
        Time base.  The default ``None`` lets the block adopt the time base
        of the systems it is connected to (a static block with ``dt=0``
        refuses to join a discrete-time loop).

    Returns
    -------
    control.NonlinearIOSystem
        Static system with inputs ``xr, yr, x, y, theta`` (m, m, m, m, rad)
        and outputs ``D`` (m) and ``phi_e`` (rad), computed by
        `tracking_error_scalar`.  No parameters.

    Notes
    -----
    Inside an interconnect the output function runs several times per step,
    the first time with internal signals at zero; all-zero inputs give
    ``D = 0, phi_e = 0``.  A non-finite input raises ``ValueError`` naming
    the block, the time and the signal.

    Examples
    --------
    >>> dh = tracking_error_system()
    >>> dh([0.0, 1.0, 0.0, 0.0, 0.0])
    array([1.        , 1.57079633])
    """
    def outfcn(t, state, u, params):
        return tracking_error_in_block(u, name, t)

    return ct.nlsys(None, outfcn, inputs=CONTROLLER_INPUTS,
                    outputs=TRACKING_ERROR, name=name, dt=dt)
