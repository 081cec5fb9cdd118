"""The ``omega(phi_e)`` slices: local gain, largest slope, dead band.

A sampled heading loop has a period-2 orbit at some operating point
exactly when a chord of the slice is as steep as ``2 / h`` (see
:mod:`zfl_analysis.analysis.describing`).
"""
import numpy as np

from ..._checks import as_finite_array
from .grid import _cores_signal, as_fuzzy_map

__all__ = ["local_gain", "max_slope", "dead_band"]


def _phi_grid(fmap, n_per_cell):
    """phi_e points (rad) with `n_per_cell` steps in every rule cell."""
    c = _cores_signal(fmap, "phi_e")
    t = np.linspace(0.0, 1.0, n_per_cell + 1)[:-1]
    pts = (c[:-1, None] + np.diff(c)[:, None] * t[None, :]).ravel()
    return np.append(pts, c[-1])


def _slices(fmap, D, phi_e, output):
    """Output on the (D, phi_e) grid, shape (len(D), len(phi_e))."""
    DD, PP = np.meshgrid(D, phi_e, indexing="ij")
    # on the universe: -pi is the left edge of the rule table, not +pi
    Y = fmap.on_universe(np.column_stack([DD.ravel(), PP.ravel()]))
    return Y[:, fmap.output_names.index(output)].reshape(DD.shape)


def local_gain(map_or_name="zfl", D=None, phi_e0=0.0, step=1e-6,
               **map_options):
    """Small-signal gain ``d omega / d phi_e`` at ``phi_e0`` for every D.

    Central differences of one batch evaluation.

    Parameters
    ----------
    map_or_name : FuzzyMap, controller or str
    D : array_like, optional
        Distances, m; default the D cores and the mid-points between them.
    phi_e0 : float, default 0
        Operating heading error, rad.
    step : float, default 1e-6
        Half-width of the difference, rad.

    Returns
    -------
    D : ndarray
        m.
    gain : ndarray
        rad/s per rad (1/s).
    """
    fmap = as_fuzzy_map(map_or_name, **map_options)
    if D is None:
        c = _cores_signal(fmap, "D")
        D = np.sort(np.concatenate([c, 0.5 * (c[1:] + c[:-1])]))
    D = np.atleast_1d(as_finite_array(D, "D"))
    w = _slices(fmap, D, np.array([phi_e0 - step, phi_e0 + step]), "omega")
    return D, (w[:, 1] - w[:, 0]) / (2 * step)


def max_slope(map_or_name="zfl", D=None, n_per_cell=400, **map_options):
    """Largest slope of ``omega(phi_e)`` at every D, and where it occurs.

    Parameters
    ----------
    D : array_like, optional
        Default as :func:`local_gain`.
    n_per_cell : int, default 400
        Evaluation steps per phi_e rule cell.

    Returns
    -------
    D : ndarray
        m.
    slope : ndarray
        Largest ``d omega / d phi_e``, 1/s.
    at : ndarray
        Heading error where it occurs, rad (the positive one of a
        symmetric pair).
    """
    fmap = as_fuzzy_map(map_or_name, **map_options)
    if D is None:
        D, _ = local_gain(fmap)
    D = np.atleast_1d(as_finite_array(D, "D"))
    phi = _phi_grid(fmap, n_per_cell)
    w = _slices(fmap, D, phi, "omega")
    s = np.diff(w, axis=1) / np.diff(phi)
    mid = 0.5 * (phi[1:] + phi[:-1])
    # prefer phi_e >= 0 on ties (symmetric maps)
    order = np.argsort(-mid, kind="stable")
    k = order[np.argmax(s[:, order], axis=1)]
    return D, s[np.arange(D.size), k], np.abs(mid[k])


def dead_band(map_or_name="zfl", D=None, fraction=0.01, n_per_cell=400,
              **map_options):
    """Half-width of the dead band of ``omega`` around ``phi_e = 0``.

    The dead band is the largest ``delta`` such that
    ``|omega(phi_e)| < fraction * max |omega|`` for all ``|phi_e| < delta``.

    Returns
    -------
    D : ndarray
        m.
    half_width : ndarray
        rad.
    """
    fmap = as_fuzzy_map(map_or_name, **map_options)
    if D is None:
        D, _ = local_gain(fmap)
    D = np.atleast_1d(as_finite_array(D, "D"))
    phi = _phi_grid(fmap, n_per_cell)
    phi = phi[phi >= 0]
    w = np.abs(_slices(fmap, D, phi, "omega"))
    w_neg = np.abs(_slices(fmap, D, -phi, "omega"))
    w = np.maximum(w, w_neg)
    limit = fraction * fmap.bounds[fmap.output_names.index("omega")].max()
    above = w >= limit
    first = np.where(above.any(axis=1), above.argmax(axis=1), phi.size - 1)
    return D, phi[first]
