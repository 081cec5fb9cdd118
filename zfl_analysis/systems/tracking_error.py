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

from .._checks import as_finite_array
from ..signals import CONTROLLER_INPUTS, TRACKING_ERROR

__all__ = ["D_MIN", "tracking_error", "tracking_error_scalar",
           "tracking_error_in_block", "tracking_error_paper",
           "tracking_error_system"]

#: Distance (m) below which the heading error is undefined and set to 0.
D_MIN = 1e-9

_PI = math.pi

# How each argument is named in error messages, in call order.
_SIGNAL_NAMES = ("reference xr", "reference yr", "pose x", "pose y",
                 "pose theta")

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
        computed as ``sqrt(X_e**2 + Y_e**2)``, which underflows to 0 below
        ~1e-154 m (harmless: far below `D_MIN`).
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
    xr, yr, x, y, theta = _checked((xr, yr, x, y, theta))
    shape = np.broadcast_shapes(xr.shape, yr.shape, x.shape, y.shape,
                                theta.shape)
    xe = xr - x
    ye = yr - y
    cos_t = np.cos(theta)
    sin_t = np.sin(theta)
    along = cos_t * xe + sin_t * ye           # u . p_e
    q_z = cos_t * ye - sin_t * xe             # (u x p_e)_z
    # sqrt of the sum of squares rather than hypot: math.hypot and np.hypot
    # round differently, and robot-scale coordinates cannot overflow.
    dist = np.broadcast_to(np.sqrt(xe * xe + ye * ye), shape)
    phi = np.asarray(_atan2_libm(q_z, along), dtype=float)
    phi = np.where(phi == -_PI, _PI, phi)
    phi = np.where(dist < D_MIN, 0.0, phi)
    return np.array(dist)[()], phi[()]


def _raise_nonfinite(values, context=""):
    for value, name in zip(values, _SIGNAL_NAMES):
        if not isfinite(value):
            raise ValueError(
                f"{context}{name} must be finite, got {float(value)!r}")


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
    """
    if not (isfinite(xr) and isfinite(yr) and isfinite(x) and isfinite(y)
            and isfinite(theta)):
        _raise_nonfinite((xr, yr, x, y, theta))
    # Same operation order as tracking_error: this is what makes the two
    # bit-identical.
    xe = xr - x
    ye = yr - y
    cos_t = cos(theta)
    sin_t = sin(theta)
    along = cos_t * xe + sin_t * ye
    q_z = cos_t * ye - sin_t * xe
    dist = sqrt(xe * xe + ye * ye)
    if dist < D_MIN:
        return dist, 0.0
    phi = atan2(q_z, along)
    if phi == -_PI:
        phi = _PI
    return dist, phi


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
        Naming the block, the time and the non-finite signal, e.g.
        ``"zfl: at t = 0.1 s, pose theta must be finite, got nan"``.
    """
    xr, yr, x, y, theta = u.tolist()
    try:
        return tracking_error_scalar(xr, yr, x, y, theta)
    except ValueError:
        _raise_nonfinite((xr, yr, x, y, theta),
                         context=f"{block}: at t = {t} s, ")
        raise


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
