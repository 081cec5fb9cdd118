"""Every feature of a fuzzy map in one report (:func:`surface_features`)."""
from dataclasses import dataclass

import numpy as np

from .grid import _cores_signal, _map_label, as_fuzzy_map
from .rule_table import monotonicity_violations, terraces
from .slopes import dead_band, local_gain, max_slope

__all__ = ["SurfaceFeatures", "surface_features"]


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
