"""Static nonlinearities for describing-function analysis.

:class:`StaticNonlinearity` wraps any scalar function as a
:class:`control.DescribingFunctionNonlinearity` (``_isstatic()`` is True;
python-control computes ``N(A)`` numerically); :class:`FuzzySlice` is
``omega(phi_e)`` of a fuzzy map at a fixed distance ``D``;
:func:`describing_function` evaluates ``N(A)``. Also the angle wrapping the
heading loop uses (:func:`wrap`).
"""
import math

import control as ct
import numpy as np

from ..._checks import as_finite_array, check_choice
from ..surfaces.grid import _map_label, as_fuzzy_map

__all__ = ["StaticNonlinearity", "FuzzySlice", "fuzzy_slice",
           "describing_function", "wrap"]


def wrap(angle):
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _wrap_scalar(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


class StaticNonlinearity(ct.DescribingFunctionNonlinearity):
    """A memoryless scalar function for describing-function analysis.

    python-control evaluates ``F`` point by point with scalars and requires
    ``F(0) == 0``; ``_isstatic()`` is True so it skips its warm-up pass.

    Parameters
    ----------
    func : callable
        ``func(x)`` for a float (and, if `vectorised`, for an ndarray).
    name : str, optional
    vectorised : bool, default False
        `func` accepts arrays (used for plotting; python-control always
        calls with scalars).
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
        X = np.column_stack([np.full(p.size, self.D), p.ravel()])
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


def describing_function(nonlinearity, A, num_points=100):
    """``N(A)`` of a static nonlinearity, by :func:`control.describing_function`.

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
    return ct.describing_function(nonlinearity, A, num_points=num_points)
