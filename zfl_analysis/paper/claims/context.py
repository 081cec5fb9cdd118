"""What the claims are judged on (:class:`Context`); the names they share."""
from dataclasses import dataclass, field
import math

from ...scenarios import scenario as make_scenario
from ..catalog import display_name, paper_controllers, paper_scenarios

#: Relative difference below which two means count as equal, and beyond
#: which a deterministic (noise-free) difference counts as a difference.
MARGIN = 0.05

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
        sums = {}
        for cfg, rows in self.rows.items():
            for r in rows:
                key = (cfg, r["scenario"], r["controller"], str(r["noise"]),
                       r["metric"])
                s = sums.setdefault(key, [0.0, 0])
                s[0] += float(r["value"])
                s[1] += 1
        self._means = {k: v[0] / v[1] for k, v in sums.items()}
        self._cmp = {(cfg, c["scenario"], c["noise"], c["metric"], c["b"]): c
                     for cfg, cmps in self.comparisons.items() for c in cmps}
        self._initial = _initial_errors(self.scenarios)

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


def _initial_errors(scenarios):
    out = {}
    for cfg, real in (("sim", False), ("real_robot", True)):
        for s in scenarios:
            try:
                sc = make_scenario(s, real_robot=real)
            except (TypeError, ValueError):
                continue
            xr, yr = sc.reference(0.0)
            x0, y0, _ = sc.initial_pose
            ex, ey = float(xr) - x0, float(yr) - y0
            out[cfg, s, "max_D"] = math.hypot(ex, ey)
            out[cfg, s, "MAE_xy"] = max(abs(ex), abs(ey))
    return out


def is_initial(ctx, cfg, s, metric, *values):
    e0 = ctx.initial_error(cfg, s, metric)
    return e0 is not None and all(
        v is not None and abs(v - e0) <= 1e-9 * max(1.0, e0) for v in values)
