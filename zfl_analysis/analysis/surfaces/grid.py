"""Control surfaces on a (D, phi_e) grid, and their differences.

:func:`as_fuzzy_map` resolves a map, a controller or a name;
:func:`control_surface` evaluates one output on a grid in one vectorised
call; :func:`surface_difference` subtracts two surfaces on the same grid.
"""
from dataclasses import dataclass, field

import numpy as np

from ..._checks import as_finite_array, check_choice

__all__ = ["ControlSurface", "control_surface", "surface_difference",
           "as_fuzzy_map", "default_grid", "OUTPUT_UNITS"]

#: Units of the map outputs, for labels and reports.
OUTPUT_UNITS = {"v": "m/s", "omega": "rad/s"}
_DEFAULT_D_POINTS = 126
_DEFAULT_PHI_POINTS = 361


# ---------------------------------------------------------------- maps
def as_fuzzy_map(map_or_name, **map_options):
    """A :class:`~zfl_analysis.FuzzyMap` from a map, a controller or a name.

    Parameters
    ----------
    map_or_name : FuzzyMap, controller system with ``.fuzzy_map``, or str
        A name is built with :func:`zfl_analysis.fuzzy_map` and
        `map_options` (``omega_max``, ``p``, ``rule_base``, ...).

    Raises
    ------
    ValueError
        For an unknown name or an object without a fuzzy map.
    """
    from ...maps import FUZZY_MAPS, FuzzyMap, fuzzy_map

    if isinstance(map_or_name, str):
        check_choice(map_or_name, "fuzzy map", FUZZY_MAPS)
        return fuzzy_map(map_or_name, **map_options)
    if map_options:
        raise TypeError(f"map options {sorted(map_options)} need a map "
                        "name, not a built map")
    if isinstance(map_or_name, FuzzyMap):
        return map_or_name
    inner = getattr(map_or_name, "fuzzy_map", None)
    if isinstance(inner, FuzzyMap):
        return inner
    raise ValueError(f"{map_or_name!r} is neither a fuzzy map, a fuzzy "
                     "controller nor a map name")


def _map_label(fmap):
    p = fmap.params.get("p")
    return fmap.name + (f" (p = {p:g})" if fmap.name == "zfl" and p not in
                        (None, 4.0) else "")


def _input(fmap, name):
    return fmap.rule_base.inputs[fmap.input_names.index(name)]


def _cores_signal(fmap, name):
    """Cores of input `name` in signal units (m, rad)."""
    var = _input(fmap, name)
    scale = fmap._scale[fmap.input_names.index(name)]
    return np.asarray(var.cores, dtype=float) / scale


def default_grid(fmap, n_D=_DEFAULT_D_POINTS, n_phi=_DEFAULT_PHI_POINTS):
    """The default (D, phi_e) grid of a map: its universes, cores included.

    Returns
    -------
    D : ndarray
        ``n_D`` equally spaced distances over the D universe, m, merged with
        the D cores.
    phi_e : ndarray
        ``n_phi`` equally spaced heading errors over the phi_e universe,
        rad, merged with the phi_e cores.
    """
    grids = []
    for name, n in (("D", n_D), ("phi_e", n_phi)):
        c = _cores_signal(fmap, name)
        grids.append(np.unique(np.round(np.concatenate(
            [np.linspace(c[0], c[-1], n), c]), 12)))
    return tuple(grids)


# ------------------------------------------------------------ surfaces
@dataclass(frozen=True, eq=False)
class ControlSurface:
    """One output of a fuzzy map on a (D, phi_e) grid.

    Attributes
    ----------
    name : str
        Label (the map's name, or ``"zfl - fl1"`` for a difference).
    output : str
        ``"v"`` or ``"omega"``.
    D : ndarray, shape (n_D,)
        Distances, m.
    phi_e : ndarray, shape (n_phi,)
        Heading errors, rad.
    values : ndarray, shape (n_D, n_phi)
        ``values[i, j]`` is the output at ``(D[i], phi_e[j])``.
    unit : str
        Unit of `values`.
    params : dict
        Options of the map(s) (for titles and records).
    kind : str
        ``"surface"`` or ``"difference"``.
    """

    name: str
    output: str
    D: np.ndarray
    phi_e: np.ndarray
    values: np.ndarray
    unit: str
    params: dict = field(default_factory=dict)
    kind: str = "surface"

    @property
    def phi_e_deg(self):
        """Heading errors in degrees."""
        return np.degrees(self.phi_e)

    def at(self, D, phi_e):
        """The grid value nearest to ``(D, phi_e)`` (m, rad)."""
        i = int(np.argmin(np.abs(self.D - D)))
        j = int(np.argmin(np.abs(self.phi_e - phi_e)))
        return float(self.values[i, j])

    def __repr__(self):
        return (f"<ControlSurface {self.output} of {self.name!r}: "
                f"{self.D.size} x {self.phi_e.size} grid, "
                f"[{self.values.min():.4g}, {self.values.max():.4g}] "
                f"{self.unit}>")


def _grid_axis(values, name, default):
    if values is None:
        return default
    arr = as_finite_array(values, name)
    arr = np.atleast_1d(arr).astype(float)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape "
                         f"{arr.shape}")
    if arr.size > 1 and np.any(np.diff(arr) <= 0):
        raise ValueError(f"{name} must be strictly increasing")
    return arr


def control_surface(map_or_name="zfl", D=None, phi_e=None, output="omega",
                    **map_options):
    """Evaluate one output of a fuzzy map on a grid, in one batch call.

    Parameters
    ----------
    map_or_name : FuzzyMap, fuzzy controller or str, default "zfl"
        The map (a name is built with `map_options`).
    D : array_like, optional
        Distances, m, strictly increasing; default the D universe
        (126 points, plus the cores).
    phi_e : array_like, optional
        Heading errors, rad, strictly increasing; default -pi..pi
        (361 points, plus the cores).
    output : {"omega", "v"}, default "omega"
    **map_options
        Passed to :func:`zfl_analysis.fuzzy_map` when a name is given.

    Returns
    -------
    ControlSurface
    """
    fmap = as_fuzzy_map(map_or_name, **map_options)
    check_choice(output, "output", fmap.output_names)
    dD, dphi = default_grid(fmap)
    D = _grid_axis(D, "D", dD)
    phi_e = _grid_axis(phi_e, "phi_e", dphi)
    DD, PP = np.meshgrid(D, phi_e, indexing="ij")
    # on the universe: -pi is the left edge of the rule table, not +pi
    Y = fmap.on_universe(np.column_stack([DD.ravel(), PP.ravel()]))
    values = Y[:, fmap.output_names.index(output)].reshape(DD.shape)
    return ControlSurface(_map_label(fmap), output, D, phi_e, values,
                          OUTPUT_UNITS.get(output, ""), dict(fmap.params))


def surface_difference(a, b, name=None):
    """``a - b`` of two surfaces on the same grid and output.

    Parameters
    ----------
    a, b : ControlSurface
    name : str, optional
        Label; default ``"<a> - <b>"``.

    Returns
    -------
    ControlSurface
        ``kind = "difference"``.
    """
    if a.output != b.output:
        raise ValueError(f"cannot subtract a {b.output!r} surface from a "
                         f"{a.output!r} surface")
    if a.D.shape != b.D.shape or a.phi_e.shape != b.phi_e.shape or not (
            np.allclose(a.D, b.D) and np.allclose(a.phi_e, b.phi_e)):
        raise ValueError("surfaces must share their (D, phi_e) grid; build "
                         "both with the same D= and phi_e=")
    return ControlSurface(name or f"{a.name} - {b.name}", a.output, a.D,
                          a.phi_e, a.values - b.values, a.unit,
                          {"a": a.params, "b": b.params}, kind="difference")
