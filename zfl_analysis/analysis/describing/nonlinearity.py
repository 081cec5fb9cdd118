"""Static nonlinearities for describing-function analysis.

:class:`StaticNonlinearity` wraps any scalar function as a
:class:`control.DescribingFunctionNonlinearity` (``_isstatic()`` is True;
python-control computes ``N(A)`` numerically); :class:`FuzzySlice` is
``omega(phi_e)`` of a fuzzy map at a fixed distance ``D``;
:func:`describing_function` evaluates ``N(A)``. Also the angle wrapping the
heading loop uses (:func:`wrap`).

``N(A)`` follows python-control's quadrature rule exactly (the
``num_points`` equally spaced phases of :func:`control.describing_function`,
projected on ``sin`` and ``cos``), but every phase of every amplitude is
evaluated in one array call (:func:`quadrature`): python-control calls the
nonlinearity once per point with a scalar, and a fuzzy map pays a fixed
cost per call. :meth:`StaticNonlinearity.describing_function` is the hook
python-control documents for this, so :func:`control.describing_function`
and :func:`control.describing_function_response` use it.
"""
import math

import control as ct
import numpy as np

from ..._checks import as_finite_array, check_choice
from ..surfaces.grid import _map_label, as_fuzzy_map

__all__ = ["StaticNonlinearity", "FuzzySlice", "fuzzy_slice",
           "describing_function", "quadrature", "wrap"]

#: Points per period of python-control's quadrature (its default), used
#: where python-control calls the ``describing_function`` hook (which it
#: passes no ``num_points``).
NUM_POINTS = 100


def _phases(num_points):
    # the grid of control.describing_function, built the same way so the
    # quadrature agrees with it to rounding
    theta, dtheta = np.linspace(0, 2 * np.pi, num_points, endpoint=False,
                                retstep=True)
    return np.sin(theta), np.cos(theta), dtheta


def quadrature(F, A, num_points=NUM_POINTS):
    """``N(A)`` by python-control's rule, all points in one call of `F`.

    The rule of :func:`control.describing_function`: ``F(a sin theta)``
    at ``num_points`` phases ``theta`` equally spaced over one period
    (endpoint left off), projected on ``sin theta`` (real part) and
    ``cos theta`` (imaginary part) and scaled by ``dtheta / (pi a)``;
    ``N(0) = 1``. Here `F` is called once, with the ``(M, num_points)``
    inputs of all ``M`` positive amplitudes raveled, so it must accept a
    1-D array (a :class:`StaticNonlinearity` does).

    Parameters
    ----------
    F : callable
        Static: ``F(x)`` for a 1-D ndarray, elementwise.
    A : array_like
        Amplitudes (>= 0).
    num_points : int, default 100
        Points per period.

    Returns
    -------
    complex or ndarray of complex
        The shape of `A` (a complex for a scalar `A`).

    Raises
    ------
    ValueError
        If an amplitude is negative (as python-control does).
    """
    A_arr = np.asarray(A, dtype=float)
    a = A_arr.ravel()
    if np.any(a < 0):
        raise ValueError("cannot evaluate describing function for A < 0")
    sin_theta, cos_theta, dtheta = _phases(int(num_points))
    out = np.ones(a.shape, dtype=complex)
    # NaN is "not 0" here, as in python-control: F sees it (and decides)
    pos = np.flatnonzero(a != 0)
    if pos.size:
        x = a[pos, None] * sin_theta[None, :]
        y = np.asarray(F(x.ravel()), dtype=float).reshape(x.shape)
        scale = dtheta / np.pi / a[pos]
        # one dot per amplitude, as python-control sums it (a matrix
        # product may sum in another order: a last-bit difference)
        re = np.array([row @ sin_theta for row in y]) * scale
        im = np.array([row @ cos_theta for row in y]) * scale
        out[pos] = re + 1j * im
    if A_arr.ndim == 0:
        return complex(out[0])
    return out.reshape(A_arr.shape)


def wrap(angle):
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _wrap_scalar(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


class StaticNonlinearity(ct.DescribingFunctionNonlinearity):
    """A memoryless scalar function for describing-function analysis.

    python-control requires ``F(0) == 0``; ``_isstatic()`` is True so it
    skips its warm-up pass. :meth:`describing_function` is python-control's
    quadrature evaluated in one array call (:func:`quadrature`), which
    :func:`control.describing_function` uses in place of its
    point-by-point loop.

    Parameters
    ----------
    func : callable
        ``func(x)`` for a float (and, if `vectorised`, for an ndarray).
    name : str, optional
    vectorised : bool, default False
        `func` accepts arrays (then :meth:`describing_function` calls it
        once per amplitude; otherwise point by point, as python-control).
    """

    def __init__(self, func, name="F", vectorised=False):
        super().__init__()
        self._func, self.name, self._vectorised = func, name, vectorised
        f0 = float(np.squeeze(func(0.0)))
        if f0 != 0.0:
            raise ValueError(f"nonlinearity {name!r} must satisfy F(0) == 0 "
                             f"for describing-function analysis, got {f0!r}")

    def __call__(self, x):
        if np.ndim(x) == 0:
            return float(np.squeeze(self._func(float(x))))
        x = np.asarray(x, dtype=float)
        if self._vectorised:
            return np.asarray(self._func(x), dtype=float)
        return np.array([float(np.squeeze(self._func(v))) for v in x.ravel()]
                        ).reshape(x.shape)

    def _isstatic(self):
        return True

    def describing_function(self, A):
        """``N(A)`` by python-control's 100-point rule (:func:`quadrature`).

        The hook :func:`control.describing_function` calls (once per
        amplitude, through :func:`numpy.vectorize`) instead of its own
        loop; the result is python-control's to rounding.

        Parameters
        ----------
        A : float or array_like
            Amplitude(s), >= 0.

        Returns
        -------
        complex or ndarray of complex
        """
        return quadrature(self, A, NUM_POINTS)

    def __repr__(self):
        return f"<{type(self).__name__} {self.name}>"


class FuzzySlice(StaticNonlinearity):
    """One output of a fuzzy map along ``phi_e`` at a fixed distance.

    ``slice(x) = command(phi0 + x) - command(phi0)``: the deviation of the
    command from its value at the operating point ``phi0`` (0 by default,
    where an odd map gives ``command(0) = 0``).

    Parameters
    ----------
    map_or_name : FuzzyMap, fuzzy controller or str, default "zfl"
    D : float, default 0.6
        Distance, m.
    output : {"omega", "v"}, default "omega"
    phi0 : float, default 0
        Operating heading error, rad.
    wrap_input : bool, default True
        Heading errors are angles: ``command`` wraps its argument to
        [-pi, pi) as the DH block does, so amplitudes above pi are seen
        as the controller sees them.
    **map_options
        For a map name (``omega_max``, ``p``, ``rule_base``, ...).

    Attributes
    ----------
    fmap : FuzzyMap
    offset : float
        ``command(phi0)``.
    """

    def __init__(self, map_or_name="zfl", D=0.6, output="omega", phi0=0.0,
                 wrap_input=True, **map_options):
        fmap = as_fuzzy_map(map_or_name, **map_options)
        check_choice(output, "output", fmap.output_names)
        self.fmap, self.D, self.output = fmap, float(D), output
        self.phi0, self.wrap_input = float(phi0), bool(wrap_input)
        self._col = fmap.output_names.index(output)
        self._evaluate = fmap.evaluate
        self.offset = 0.0
        self.offset = self.command(self.phi0)
        name = (f"{output} of {_map_label(fmap)} at D = {self.D:g} m"
                + (f", phi_e = {math.degrees(self.phi0):g} deg"
                   if self.phi0 else ""))
        super().__init__(self._increment, name, vectorised=True)

    def command(self, phi_e):
        """The map's output at heading error(s) `phi_e` (rad), absolute."""
        if np.ndim(phi_e) == 0:
            p = float(phi_e)
            if self.wrap_input:
                p = _wrap_scalar(p)
            return self._evaluate(self.D, p)[self._col]
        p = np.asarray(phi_e, dtype=float)
        if self.wrap_input:
            p = wrap(p)
        X = np.empty((p.size, 2))       # (D, phi_e) rows, as column_stack
        X[:, 0] = self.D
        X[:, 1] = p.ravel()
        return self.fmap(X)[:, self._col].reshape(p.shape)

    def _increment(self, x):
        if np.ndim(x) == 0:
            return self.command(self.phi0 + x) - self.offset
        return self.command(self.phi0 + np.asarray(x)) - self.offset

    @property
    def bound(self):
        """Largest magnitude of the output, in its unit."""
        return float(np.abs(self.fmap.bounds[self._col]).max())


def fuzzy_slice(map_or_name="zfl", D=0.6, output="omega", **options):
    """Shorthand for :class:`FuzzySlice`."""
    return FuzzySlice(map_or_name, D, output, **options)


def describing_function(nonlinearity, A, num_points=NUM_POINTS):
    """``N(A)`` of a static nonlinearity, by python-control's quadrature rule.

    A :class:`StaticNonlinearity` goes through :func:`quadrature` with
    `num_points` (python-control's hook cannot take a point count), all
    amplitudes in one call; anything else through
    :func:`control.describing_function`.

    Parameters
    ----------
    nonlinearity : StaticNonlinearity or callable
    A : array_like
        Amplitudes (> 0).
    num_points : int, default 100
        Points per period of python-control's quadrature.

    Returns
    -------
    ndarray of complex
    """
    A = np.atleast_1d(as_finite_array(A, "amplitudes A"))
    if np.any(A <= 0):
        raise ValueError("amplitudes must be positive")
    if isinstance(nonlinearity, StaticNonlinearity):
        return quadrature(nonlinearity, A, num_points)
    return ct.describing_function(nonlinearity, A, num_points=num_points)
