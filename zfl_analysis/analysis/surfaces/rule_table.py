"""A surface against its rule table: terraces and monotonicity violations.

The reference is the rule table interpolated bilinearly between the rule
cores (the type-1 map of the same rules).
"""
import numpy as np

from ..._checks import check_choice
from .grid import ControlSurface, _cores_signal, as_fuzzy_map, control_surface

__all__ = ["terraces", "monotonicity_violations"]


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
    # on the universe: -pi is the left edge of the rule table, not +pi
    y = fmap.on_universe(X)[:, col].reshape(pts.shape)
    table = _table_map(fmap).on_universe(X)[:, col].reshape(pts.shape)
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
    from ...fuzzy import SugenoInference
    from ...maps import FuzzyMap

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
