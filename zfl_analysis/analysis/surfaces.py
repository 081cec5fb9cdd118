"""Control surfaces of fuzzy maps and the features a control engineer reads off.

A control surface is one output of a fuzzy map (``v`` or ``omega``) over a
grid of distance ``D`` (m) and heading error ``phi_e`` (rad), evaluated in
one vectorised call of the map (never a Python double loop). This module
only computes; :mod:`zfl_analysis.analysis.plots` draws.

>>> import zfl_analysis as zfl
>>> s = zfl.analysis.control_surface("zfl", output="omega")
>>> s.values.shape == (s.D.size, s.phi_e.size)
True
>>> d = zfl.analysis.surface_difference(s, zfl.analysis.control_surface("fl1"))
>>> feats = zfl.analysis.surface_features("zfl")
>>> print(feats.summary())                                # doctest: +SKIP

Features (:func:`surface_features`):

* **local gain** ``d omega / d phi_e`` at ``phi_e = 0`` for every ``D``
  (the small-signal gain of the heading loop), and the **largest slope**
  of every ``omega(phi_e)`` slice with where it occurs (a sampled heading
  loop has a period-2 orbit at some operating point exactly when a chord
  of the slice is as steep as ``2 / h``; see
  :mod:`zfl_analysis.analysis.describing`);
* the **dead band** around ``phi_e = 0``: the heading errors that command
  less than 1 % of the largest turn rate;
* **terraces**: along a slice, each rule cell's slope profile normalised
  by the cell's secant (type-1 bilinear interpolation has 1 everywhere;
  Z-FL's inverse-distance weighting has 0 at the rule cores and a steep
  middle);
* **monotonicity violations**: steps of the surface against the direction
  of the rule table (e.g. ``omega`` decreasing while ``phi_e`` increases,
  or ``v`` dipping between two distance cores that both command ``F``).
"""
from dataclasses import dataclass, field, replace

import numpy as np

from .._checks import as_finite_array, check_choice

__all__ = ["ControlSurface", "control_surface", "surface_difference",
           "as_fuzzy_map", "select_rules", "ReliabilityEffect",
           "reliability_effect", "local_gain", "max_slope", "dead_band",
           "terraces", "monotonicity_violations", "SurfaceFeatures",
           "surface_features", "default_grid", "OUTPUT_UNITS"]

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
    from ..maps import FUZZY_MAPS, FuzzyMap, fuzzy_map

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
    Y = fmap(np.column_stack([DD.ravel(), PP.ravel()]))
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


# --------------------------------------------------------- reliability
def select_rules(rule_base, **terms):
    """Indices of the rules whose antecedent terms match.

    Parameters
    ----------
    rule_base : RuleBase
    **terms : str or sequence of str
        Input name -> term name(s), e.g. ``phi_e="OFF"`` or
        ``phi_e=("TVSN", "TVSP"), D="F"``. Inputs not given match any term.

    Returns
    -------
    list of int

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> rb = zfl.fuzzy_map("zfl").rule_base
    >>> len(zfl.analysis.select_rules(rb, phi_e="OFF"))
    9
    """
    names = rule_base.input_names
    mask = np.ones(rule_base.n_rules, dtype=bool)
    for name, wanted in terms.items():
        if name not in names:
            raise ValueError(f"unknown input {name!r}; inputs are "
                             + ", ".join(names))
        var = rule_base.inputs[names.index(name)]
        wanted = (wanted,) if isinstance(wanted, str) else tuple(wanted)
        idx = [var.term_index(t) for t in wanted]
        mask &= np.isin(rule_base.antecedents[:, names.index(name)], idx)
    return [int(i) for i in np.flatnonzero(mask)]


@dataclass(frozen=True, eq=False)
class ReliabilityEffect:
    """The Z-FL surface before and after changing some reliabilities.

    Attributes
    ----------
    base, modified, difference : ControlSurface
        ``difference = modified - base``.
    consequent, antecedent : dict
        The changes (rule index -> reliability name).
    labels : list of str
        Labels of the changed rules.
    """

    base: ControlSurface
    modified: ControlSurface
    difference: ControlSurface
    consequent: dict
    antecedent: dict
    labels: list


def reliability_effect(consequent=None, antecedent=None, *, output="omega",
                       D=None, phi_e=None, rule_base=None, **map_options):
    """How changing rule reliabilities (S, U, A) reshapes the Z-FL surface.

    Parameters
    ----------
    consequent, antecedent : dict, optional
        Rule index -> reliability name (``"S"``, ``"U"``, ``"A"``), as for
        :meth:`~zfl_analysis.fuzzy.RuleBase.with_reliability`; use
        :func:`select_rules` to pick rules by term.
    output : {"omega", "v"}, default "omega"
    D, phi_e : array_like, optional
        Grid (see :func:`control_surface`).
    rule_base : RuleBase, str or Path, optional
        Starting rule base (default the paper's Table 1).
    **map_options
        Other :func:`zfl_analysis.fuzzy_map` options (``p``,
        ``omega_max``, ``observation_reliability``).

    Returns
    -------
    ReliabilityEffect

    Notes
    -----
    Z-FL's output is ``P(B*) * P(R*)`` with ``P(R*)`` the weight-averaged
    GMIR of the consequent reliabilities, so a consequent reliability
    scales the pull of its rule on the output (P(S) = 0.5, P(U) = 0.85,
    P(A) = 0.983); an antecedent reliability other than the observation's
    (U) adds a reliability distance to that rule and weakens it everywhere.
    """
    from ..maps import fuzzy_map

    base_map = fuzzy_map("zfl", rule_base=rule_base, **map_options)
    rb = base_map.rule_base
    consequent, antecedent = dict(consequent or {}), dict(antecedent or {})
    if not consequent and not antecedent:
        raise ValueError("give at least one reliability change "
                         "(consequent= or antecedent=)")
    for i in list(consequent) + list(antecedent):
        if not 0 <= int(i) < rb.n_rules:
            raise ValueError(f"rule index {i} out of range 0..{rb.n_rules - 1}")
    modified_rb = rb.with_reliability(consequent=consequent,
                                      antecedent=antecedent)
    options = {k: v for k, v in map_options.items() if k != "omega_max"}
    mod_map = fuzzy_map("zfl", rule_base=modified_rb,
                        omega_max=base_map.params["omega_max"], **options)
    base = control_surface(base_map, D, phi_e, output)
    mod = control_surface(mod_map, D, phi_e, output)
    mod = replace(mod, name="zfl (modified reliabilities)")
    changed = sorted(set(consequent) | set(antecedent))
    return ReliabilityEffect(
        base, mod, surface_difference(mod, base, "modified - base"),
        consequent, antecedent, [rb.labels[i] for i in changed])


# ------------------------------------------------------------ features
def _phi_grid(fmap, n_per_cell):
    """phi_e points (rad) with `n_per_cell` steps in every rule cell."""
    c = _cores_signal(fmap, "phi_e")
    t = np.linspace(0.0, 1.0, n_per_cell + 1)[:-1]
    pts = (c[:-1, None] + np.diff(c)[:, None] * t[None, :]).ravel()
    return np.append(pts, c[-1])


def _slices(fmap, D, phi_e, output):
    """Output on the (D, phi_e) grid, shape (len(D), len(phi_e))."""
    DD, PP = np.meshgrid(D, phi_e, indexing="ij")
    Y = fmap(np.column_stack([DD.ravel(), PP.ravel()]))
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


def terraces(map_or_name="zfl", along="phi_e", at=None, output=None,
             flat=0.25, n_per_cell=400, **map_options):
    """Slope profile of every rule cell along one input, normalised.

    For a slice along input `along` at a fixed value of the other input,
    each rule cell ``[c_k, c_k+1]`` across which the rule table changes is
    described by the slope of the map normalised by the cell's secant
    ``(y(c_k+1) - y(c_k)) / (c_k+1 - c_k)``: a type-1 (bilinear) map has 1
    everywhere; inverse-distance (Shepard) weighting has ~0 at the cores
    (terraces) and a steep middle.

    Parameters
    ----------
    along : {"phi_e", "D"}, default "phi_e"
    at : float, optional
        Value of the other input (m or rad); default 0.1 m for slices
        along phi_e (a D core) and 0 rad for slices along D.
    output : {"omega", "v"}, optional
        Default ``omega`` along phi_e, ``v`` along D.
    flat : float, default 0.25
        A point is on a terrace where the normalised slope is below this.

    Returns
    -------
    list of dict
        One per non-flat cell: ``lo, hi`` (cell bounds, signal units),
        ``rise`` (output change over the cell), ``min_rel_slope``,
        ``max_rel_slope``, ``argmax`` (where the steepest point is),
        ``terrace_fraction`` (share of the cell below `flat`).
    """
    fmap = as_fuzzy_map(map_or_name, **map_options)
    check_choice(along, "input", fmap.input_names)
    other = [n for n in fmap.input_names if n != along][0]
    if output is None:
        output = "omega" if along == "phi_e" else "v"
    check_choice(output, "output", fmap.output_names)
    if at is None:
        at = 0.1 if other == "D" else 0.0
    c = _cores_signal(fmap, along)
    t = np.linspace(0.0, 1.0, n_per_cell + 1)
    pts = (c[:-1, None] + np.diff(c)[:, None] * t[None, :])  # (cells, n+1)
    flat_pts = pts.ravel()
    other_vals = np.full_like(flat_pts, float(at))
    X = (np.column_stack([other_vals, flat_pts]) if along == "phi_e"
         else np.column_stack([flat_pts, other_vals]))
    if fmap.input_names != ("D", "phi_e"):
        raise ValueError("terraces() expects a map with inputs (D, phi_e)")
    col = fmap.output_names.index(output)
    y = fmap(X)[:, col].reshape(pts.shape)
    table = _table_map(fmap)(X)[:, col].reshape(pts.shape)
    rows = []
    for k in range(pts.shape[0]):
        rise = y[k, -1] - y[k, 0]
        # cells where the rule table itself is flat are not terraced cells
        if abs(table[k, -1] - table[k, 0]) <= 1e-12 or rise == 0:
            continue
        secant = rise / (c[k + 1] - c[k])
        rel = np.diff(y[k]) / np.diff(pts[k]) / secant
        mid = 0.5 * (pts[k, 1:] + pts[k, :-1])
        rows.append({"lo": float(c[k]), "hi": float(c[k + 1]),
                     "rise": float(rise),
                     "min_rel_slope": float(rel.min()),
                     "max_rel_slope": float(rel.max()),
                     "argmax": float(mid[np.argmax(rel)]),
                     "terrace_fraction": float(np.mean(rel < flat))})
    return rows


def _table_map(fmap):
    """The rule table of `fmap` interpolated bilinearly (its type-1 map)."""
    from ..fuzzy import SugenoInference
    from ..maps import FuzzyMap

    return FuzzyMap("table", SugenoInference(fmap.rule_base), fmap.rule_base,
                    fmap.params)


def _table_directions(ref, tol):
    """Allowed direction (+1, -1 or 0 = either) of each step of `ref`.

    `ref` is the rule table interpolated along one axis (piecewise linear);
    a flat step inherits the direction of the nearest non-flat steps if
    they agree on both sides (a plateau inside a monotone run), else 0.
    """
    d = np.sign(np.where(np.abs(np.diff(ref, axis=-1)) > tol,
                         np.diff(ref, axis=-1), 0.0))
    out = d.copy()
    for row, drow in zip(out, d):
        nz = np.flatnonzero(drow)
        if nz.size == 0:
            continue
        # nearest non-flat step before and after each flat step
        idx = np.arange(drow.size)
        before = np.searchsorted(nz, idx, side="right") - 1
        after = np.searchsorted(nz, idx, side="left")
        b = np.where(before >= 0, drow[nz[np.clip(before, 0, nz.size - 1)]], 0)
        a = np.where(after < nz.size, drow[nz[np.clip(after, 0, nz.size - 1)]], 0)
        fill = np.where((a == b) | (a == 0), b, np.where(b == 0, a, 0))
        row[:] = np.where(drow != 0, drow, fill)
    return out


def monotonicity_violations(surface_or_map, output=None, tol=1e-9, D=None,
                            phi_e=None, **map_options):
    """Steps of a surface against the direction of its rule table.

    The reference direction along each axis is that of the rule table
    itself: the consequent values (GMIR) interpolated bilinearly between the
    rule cores (which is exactly the type-1 map of the same rules). A step
    between neighbouring grid points is a violation when the surface moves
    by more than `tol` against the reference's direction (flat stretches
    of the table inherit the direction of the monotone run they lie in).

    Parameters
    ----------
    surface_or_map : FuzzyMap, controller, str or ControlSurface
        A surface must be given with ``output=None``; a map is evaluated
        for `output` (default: both outputs).
    output : {"omega", "v"}, optional
    tol : float, default 1e-9
        Size of a step that counts, in output units.
    D, phi_e : array_like, optional
        Grid for a map (see :func:`control_surface`).

    Returns
    -------
    list of dict
        One per (output, axis): ``output``, ``axis``, ``count`` (violating
        steps), ``steps`` (steps checked), ``max`` (largest violation,
        output units), ``where`` ((D [m], phi_e [rad]) of the largest).
    """
    if isinstance(surface_or_map, ControlSurface):
        raise TypeError("give the map, not a surface: the reference "
                        "direction comes from its rule table")
    fmap = as_fuzzy_map(surface_or_map, **map_options)
    outputs = [output] if output else list(fmap.output_names)
    ref_map = _table_map(fmap)
    results = []
    for out in outputs:
        s = control_surface(fmap, D, phi_e, out)
        r = control_surface(ref_map, s.D, s.phi_e, out)
        for axis, name in ((0, "D"), (1, "phi_e")):
            sv = np.moveaxis(s.values, axis, -1)
            rv = np.moveaxis(r.values, axis, -1)
            allowed = _table_directions(rv, 1e-12)
            step = np.diff(sv, axis=-1)
            against = np.where(allowed != 0, -allowed * step, 0.0)
            bad = against > tol
            k = np.unravel_index(np.argmax(against), against.shape)
            if axis == 0:
                where = (float(0.5 * (s.D[k[1]] + s.D[k[1] + 1])),
                         float(s.phi_e[k[0]]))
            else:
                where = (float(s.D[k[0]]),
                         float(0.5 * (s.phi_e[k[1]] + s.phi_e[k[1] + 1])))
            results.append({"output": out, "axis": name,
                            "count": int(bad.sum()), "steps": int(bad.size),
                            "max": float(max(against.max(), 0.0)),
                            "where": where if bad.any() else None})
    return results


@dataclass(frozen=True, eq=False)
class SurfaceFeatures:
    """What :func:`surface_features` found (see there)."""

    name: str
    params: dict
    D: np.ndarray
    local_gain: np.ndarray
    max_slope: np.ndarray
    max_slope_at: np.ndarray
    dead_band: np.ndarray
    terraces: dict
    monotonicity: list

    def as_dict(self):
        """Plain-Python copy (JSON-friendly)."""
        return {"name": self.name, "D": self.D.tolist(),
                "local_gain": self.local_gain.tolist(),
                "max_slope": self.max_slope.tolist(),
                "max_slope_at": self.max_slope_at.tolist(),
                "dead_band": self.dead_band.tolist(),
                "terraces": {k: v for k, v in self.terraces.items()},
                "monotonicity": self.monotonicity}

    def summary(self, h=None):
        """A text report; with `h` (s), the period-2 slope threshold 2/h."""
        lines = [f"Control-surface features of {self.name}"]
        lines.append("  D (m)   d omega/d phi_e at 0 (1/s)   max slope (1/s) "
                     "at phi_e (deg)   dead band |phi_e| < (deg)")
        for D, g, s, a, db in zip(self.D, self.local_gain, self.max_slope,
                                  self.max_slope_at, self.dead_band):
            lines.append(f"  {D:6.3f}   {g:26.3f}   {s:15.2f} "
                         f"{np.degrees(a):14.2f}   {np.degrees(db):12.3f}")
        if h is not None:
            thr = 2.0 / h
            worst = float(self.max_slope.max())
            lines.append(
                f"  sampled heading loop, h = {h:g} s: a period-2 orbit "
                f"exists at some operating point iff a chord is steeper than "
                f"2/h = {thr:.1f} 1/s; max slope {worst:.1f} 1/s -> "
                + ("period-2 chatter possible" if worst > thr
                   else "no period-2 orbit"))
        for key, rows in self.terraces.items():
            lines.append(f"  terraces, {key}:")
            for r in rows:
                lo, hi = r["lo"], r["hi"]
                unit = "deg" if "phi_e" in key.split(" at ")[0] else "m"
                if unit == "deg":
                    lo, hi, am = np.degrees(lo), np.degrees(hi), np.degrees(
                        r["argmax"])
                else:
                    am = r["argmax"]
                lines.append(
                    f"    [{lo:7.2f}, {hi:7.2f}] {unit}: rise {r['rise']:+.3f}, "
                    f"slope/secant min {r['min_rel_slope']:.2f} max "
                    f"{r['max_rel_slope']:.2f} (at {am:.3f} {unit}), "
                    f"terrace {100 * r['terrace_fraction']:.0f} % of the cell")
        lines.append("  monotonicity against the rule table:")
        for m in self.monotonicity:
            where = ("" if m["where"] is None else
                     f", worst {m['max']:.4f} at D = {m['where'][0]:.3f} m, "
                     f"phi_e = {np.degrees(m['where'][1]):.2f} deg")
            lines.append(f"    {m['output']} along {m['axis']}: "
                         f"{m['count']} of {m['steps']} steps{where}")
        return "\n".join(lines)


def surface_features(map_or_name="zfl", D=None, **map_options):
    """Local gain, dead band, terraces and monotonicity of a fuzzy map.

    Parameters
    ----------
    map_or_name : FuzzyMap, controller or str, default "zfl"
    D : array_like, optional
        Distances of the per-D features, m; default every D core and the
        mid-point of every D cell.

    Returns
    -------
    SurfaceFeatures
        ``summary()`` prints a report.
    """
    fmap = as_fuzzy_map(map_or_name, **map_options)
    D, gain = local_gain(fmap, D)
    _, slope, slope_at = max_slope(fmap, D)
    _, band = dead_band(fmap, D)
    cD = _cores_signal(fmap, "D")
    mid = 0.5 * (cD[3] + cD[4])
    ter = {f"omega along phi_e at D = {cD[2]:g} m (core)":
           terraces(fmap, "phi_e", at=cD[2]),
           f"omega along phi_e at D = {mid:g} m (mid-cell)":
           terraces(fmap, "phi_e", at=mid),
           "v along D at phi_e = 0": terraces(fmap, "D", at=0.0)}
    mono = monotonicity_violations(fmap)
    return SurfaceFeatures(_map_label(fmap), dict(fmap.params), D, gain,
                           slope, slope_at, band, ter, mono)
