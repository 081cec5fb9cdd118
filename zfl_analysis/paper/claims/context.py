"""What the claims are judged on (:class:`Context`); the names they share."""
from dataclasses import dataclass, field
import math

import numpy as np

from ...scenarios import scenario as make_scenario
from ...statistics import holm, paired_comparisons
from ..catalog import paper_controllers, paper_scenarios

from .rule import MARGIN, tracks

#: The controller the paper's claims are about.
SUBJECT = "zfl"
#: The paper's four controllers (from the specs), and the three rivals of
#: the subject among them.
PAPER_FOUR = paper_controllers()
PAPER_RIVALS = tuple(c for c in PAPER_FOUR if c != SUBJECT)
#: The paper's five scenarios (from the specs).
PAPER_SCENARIOS = paper_scenarios()
TRANSIENT = ("overshoot_x", "overshoot_y", "sse_x", "sse_y")
CONFIG_NAMES = {"sim": "Sec. IV (h = 0.05 s)",
                "real_robot": "Sec. V stand-in (h = 1 s)"}

NOISE_FREE = ("none", "low")       # noise-free claims: exact + low noise
NOISY = ("low", "high")
EVERY_NOISE = ("none", "low", "high")
BOTH = ("sim", "real_robot")


# ------------------------------------------------------------------ data
@dataclass
class Context:
    """What the claims are judged on.

    Attributes
    ----------
    rows : dict of str -> list of dict
        Long-form metric rows per grid (``"sim"``, ``"real_robot"``).
    comparisons : dict of str -> list of dict
        :func:`zfl_analysis.statistics.compare` output per grid (Z-FL as
        ``a``).
    controllers, scenarios : list of str
    seeds : int
    """

    rows: dict
    comparisons: dict
    controllers: list
    scenarios: list
    seeds: int
    _means: dict = field(default=None, repr=False)
    _cmp: dict = field(default=None, repr=False)

    def __post_init__(self):
        values = {}
        for cfg, rows in self.rows.items():
            for r in rows:
                key = (cfg, r["scenario"], r["controller"], str(r["noise"]),
                       r["metric"])
                values.setdefault(key, {})[int(r["seed"])] = float(r["value"])
        self._values = values
        self._means = {k: sum(v.values()) / len(v) for k, v in values.items()}
        self._cmp = {(cfg, c["scenario"], c["noise"], c["metric"], c["b"]): c
                     for cfg, cmps in self.comparisons.items() for c in cmps}
        self._initial, self._paths = _scenario_facts(self.scenarios)

    def values(self, cfg, scenario, controller, noise, metric):
        """{seed: value} of one controller in one cell (empty if none)."""
        return self._values.get((cfg, scenario, controller, noise, metric),
                                {})

    def varied(self, cfg, scenario, noise, metric, *controllers):
        """Whether the cell has variation to test: a noisy level and two
        or more seeds that every one of `controllers` ran."""
        seeds = [set(self.values(cfg, scenario, c, noise, metric))
                 for c in controllers]
        return noise != "none" and len(set.intersection(*seeds)) >= 2

    def tracks(self, cfg, scenario, controller, noise):
        """Whether `controller` tracks in the cell (:func:`.rule.tracks`):
        its mean path over ground — mean ``mean_v_ground`` times the run's
        duration — against the reference's path over the same samples.
        None when the grid has no ``mean_v_ground``."""
        v = self.mean(cfg, scenario, controller, noise, "mean_v_ground")
        facts = self._paths.get((cfg, scenario))
        if v is None or facts is None:
            return None
        duration, length = facts
        return tracks(v * duration, length)

    def pair_comparisons(self, cfg, scenario, noise, metric, pairs):
        """Paired comparisons of arbitrary controller pairs in one cell,
        Holm-adjusted within `pairs` (one family).

        Parameters
        ----------
        pairs : sequence of (str, str)

        Returns
        -------
        list of dict or None
            Per pair ``mean_a, mean_b, p_holm, rank_biserial, n``; None for
            a pair without common seeds. ``p_holm`` is nan in a cell
            without variation.
        """
        out, samples, idx = [], [], []
        for a, b in pairs:
            va = self.values(cfg, scenario, a, noise, metric)
            vb = self.values(cfg, scenario, b, noise, metric)
            seeds = sorted(set(va) & set(vb))
            if not seeds:
                out.append(None)
                continue
            xa = np.array([va[k] for k in seeds])
            xb = np.array([vb[k] for k in seeds])
            out.append({"mean_a": float(xa.mean()), "mean_b": float(xb.mean()),
                        "p_holm": math.nan, "rank_biserial": math.nan,
                        "n": len(seeds)})
            if len(seeds) >= 2 and noise != "none":
                samples.append((xa, xb))
                idx.append(len(out) - 1)
        by_size = {}
        for k, (xa, _) in zip(idx, samples):
            by_size.setdefault(xa.size, []).append(k)
        raw = {}
        for members in by_size.values():
            pos = [idx.index(k) for k in members]
            res = paired_comparisons([samples[j][0] for j in pos],
                                     [samples[j][1] for j in pos],
                                     n_resamples=100)
            for k, r in zip(members, res):
                raw[k] = r
        if raw:
            keys = sorted(raw)
            for k, adj in zip(keys, holm([raw[k].p for k in keys])):
                out[k]["p_holm"] = adj
                out[k]["rank_biserial"] = raw[k].rank_biserial
        return out

    def initial_error(self, cfg, scenario, metric):
        """MAE_xy or max_D of the start pose alone (the same for every
        controller: the error at t = 0), or None for other metrics."""
        return self._initial.get((cfg, scenario, metric))

    def mean(self, cfg, scenario, controller, noise, metric):
        return self._means.get((cfg, scenario, controller, noise, metric))

    def comparison(self, cfg, scenario, noise, metric, rival):
        return self._cmp.get((cfg, scenario, noise, metric, rival))

    def has(self, cfg):
        return cfg in self.rows

    @property
    def rivals(self):
        return [c for c in PAPER_RIVALS if c in self.controllers]

    @property
    def extras(self):
        return [c for c in self.controllers if c not in PAPER_FOUR]

    def scen(self, wanted):
        return [s for s in wanted if s in self.scenarios]


def _scenario_facts(scenarios):
    """The start errors (MAE_xy, max_D at t = 0) and (duration, reference
    path length over the grid's samples) of every scenario in both grids."""
    initial, paths = {}, {}
    for cfg, real in (("sim", False), ("real_robot", True)):
        for s in scenarios:
            try:
                sc = make_scenario(s, real_robot=real)
            except (TypeError, ValueError):
                continue
            xr, yr = sc.reference(0.0)
            x0, y0, _ = sc.initial_pose
            ex, ey = float(xr) - x0, float(yr) - y0
            initial[cfg, s, "max_D"] = math.hypot(ex, ey)
            initial[cfg, s, "MAE_xy"] = max(abs(ex), abs(ey))
            t = np.asarray(sc.timepts, dtype=float)
            xs, ys = sc.reference(t)
            paths[cfg, s] = (float(t[-1] - t[0]), float(
                np.hypot(np.diff(xs), np.diff(ys)).sum()))
    return initial, paths


def is_initial(ctx, cfg, s, metric, *values):
    e0 = ctx.initial_error(cfg, s, metric)
    return e0 is not None and all(
        v is not None and abs(v - e0) <= 1e-9 * max(1.0, e0) for v in values)
