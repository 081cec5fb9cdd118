"""Every claim of the paper's Secs. IV-C, IV-D and V, tested on our runs.

Each :class:`Claim` is a quote of the paper and a *reading*: a set of
comparisons, each between Z-FL and one rival (or between two
controllers) for one metric in one cell (grid, scenario, noise level).
A comparison *holds* or not by these rules:

- **noisy cells** (seeds 0..N-1, paired): "Z-FL better" holds when the
  Holm-adjusted two-sided Wilcoxon signed-rank p < 0.05 and Z-FL's mean is
  the lower (:mod:`zfl_analysis.statistics`);
- **noise-free cells** are deterministic (one run, no sampling variance,
  no test): "better" holds when Z-FL is lower by more than
  :data:`MARGIN` (5 %) of the rival's value;
- "**no significant difference**" holds when the two means differ by at
  most :data:`MARGIN` (an equivalence reading: a non-significant test over
  10 seeds is not evidence of equality);
- rankings ("the minimum", "smoothest") compare the means of the paper's
  four controllers; ties within 1e-9 count for Z-FL.

A claim about noise-free figures (Sec. IV-C, Sec. V) is tested noise-free
*and* at low noise (δ = 0.1 rad/s, the smallest perturbation we run),
which is where "significantly" can be given a p-value. The verdict over
the claim's comparisons, with q the share that hold: "all"-claims are
**reproduced** when every comparison holds, **mixed** when at least half
do, **not reproduced** otherwise; "most"/"overall" claims are reproduced
when more than half hold, mixed from a quarter to a half, not reproduced
below a quarter.

Only the paper's four controllers enter a verdict. NMPC, Kanayama and pure
pursuit (extras) are reported beside it.

Sec. V ran on a real Pioneer 3DX over a 1 s link. Our "real_robot" grid is
a kinematic stand-in (h = 1 s, start heading 0, omega_max = 6 rpm; see
:mod:`zfl_analysis.reproduce`); the paper's Sec. V-A adds the noise to the
robot's velocities, we keep the wheel-speed noise of Sec. IV-D.
"""
from dataclasses import dataclass, field
import math
from pathlib import Path
from statistics import median

from .metrics import PAPER_METRICS
from .statistics import ALPHA

__all__ = ["MARGIN", "Claim", "ClaimResult", "Context", "CLAIMS",
           "evaluate", "write_markdown"]

#: Relative difference below which two means count as equal, and beyond
#: which a deterministic (noise-free) difference counts as a difference.
MARGIN = 0.05

PAPER_RIVALS = ("fl1", "fl2", "flpid")
PAPER_FOUR = ("zfl", "fl1", "fl2", "flpid")
TRANSIENT = ("overshoot_x", "overshoot_y", "sse_x", "sse_y")
ALL_SCENARIOS = ("line", "circle", "lemniscate", "bspline1", "bspline2")
_NAMES = {"zfl": "Z-FL", "fl1": "FL", "fl2": "FL-Type 2", "flpid": "FL-PID",
          "nmpc": "NMPC", "kanayama": "Kanayama",
          "purepursuit": "pure pursuit"}
_CFG_NAMES = {"sim": "Sec. IV (h = 0.05 s)",
              "real_robot": "Sec. V stand-in (h = 1 s)"}


def _name(c):
    return _NAMES.get(c, c)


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
    from .scenarios import scenario as make_scenario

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


def _is_initial(ctx, cfg, s, metric, *values):
    e0 = ctx.initial_error(cfg, s, metric)
    return e0 is not None and all(
        v is not None and abs(v - e0) <= 1e-9 * max(1.0, e0) for v in values)


@dataclass
class Outcome:
    """One comparison of a claim."""

    cfg: str
    scenario: str
    noise: str
    metric: str
    a: str
    b: str
    relation: str          # lower | higher | not_lower | equal | rank
    holds: bool
    status: str
    mean_a: float = math.nan
    mean_b: float = math.nan
    rel: float = math.nan
    p_holm: float = math.nan
    r: float = math.nan


def _compare_outcome(ctx, cfg, s, noise, metric, rival, relation):
    """Z-FL (a) against `rival` (b) for one metric in one cell."""
    c = ctx.comparison(cfg, s, noise, metric, rival)
    if c is None:
        return None
    rel, p = c["rel_diff"], c["p_holm"]
    deterministic = c["n"] < 2 or not math.isfinite(p)
    diff = c["mean_diff"]
    if deterministic:
        lower = (rel < -MARGIN) if math.isfinite(rel) else diff < 0
        higher = (rel > MARGIN) if math.isfinite(rel) else diff > 0
        status = ("Z-FL lower" if lower else "Z-FL higher" if higher
                  else f"within ±{100 * MARGIN:.0f} %")
    else:
        sig = p < ALPHA
        lower, higher = sig and diff < 0, sig and diff > 0
        status = ("Z-FL lower (sig.)" if lower else
                  "Z-FL higher (sig.)" if higher else "n.s.")
    if relation == "lower":
        holds = lower
    elif relation == "higher":
        holds = higher
    elif relation == "not_lower":
        holds = not lower
    elif relation == "equal":
        holds = math.isfinite(rel) and abs(rel) <= MARGIN or diff == 0
        status = (f"within ±{100 * MARGIN:.0f} %" if holds
                  else f"differs by {100 * rel:+.0f} %")
    else:
        raise ValueError(relation)
    if _is_initial(ctx, cfg, s, metric, c["mean_a"], c["mean_b"]):
        status += "; both = the error at t = 0"
    return Outcome(cfg, s, noise, metric, "zfl", rival, relation, bool(holds),
                   status, c["mean_a"], c["mean_b"], rel, p,
                   c["rank_biserial"])


def _versus(ctx, cfg, scenarios, noises, metrics, relation, rivals=None):
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                for b in (ctx.rivals if rivals is None else rivals):
                    o = _compare_outcome(ctx, cfg, s, noise, m, b, relation)
                    if o is not None:
                        out.append(o)
    return out


def _equal_pairs(ctx, cfg, scenarios, noises, metrics, among):
    among = [c for c in among if c in ctx.controllers]
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                for i, a in enumerate(among):
                    for b in among[i + 1:]:
                        ma = ctx.mean(cfg, s, a, noise, m)
                        mb = ctx.mean(cfg, s, b, noise, m)
                        if ma is None or mb is None:
                            continue
                        rel = ma / mb - 1 if mb else (0.0 if ma == mb
                                                      else math.inf)
                        holds = abs(rel) <= MARGIN
                        c = (ctx.comparison(cfg, s, noise, m, b)
                             if a == "zfl" else None)
                        status = (f"within ±{100 * MARGIN:.0f} %" if holds
                                  else f"differs by {100 * rel:+.0f} %")
                        if _is_initial(ctx, cfg, s, m, ma, mb):
                            status += "; both = the error at t = 0"
                        out.append(Outcome(
                            cfg, s, noise, m, a, b, "equal", holds,
                            status, ma, mb, rel,
                            c["p_holm"] if c else math.nan,
                            c["rank_biserial"] if c else math.nan))
    return out


def _rank_min(ctx, cfg, scenarios, noises, metrics):
    """Z-FL has the lowest mean among the paper's four (ties count)."""
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                means = {c: ctx.mean(cfg, s, c, noise, m) for c in four}
                if any(v is None for v in means.values()):
                    continue
                best = min(means.values())
                z = means["zfl"]
                holds = z <= best * (1 + 1e-9) + 1e-12
                tie = holds and sum(abs(v - z) <= 1e-9 * max(abs(z), 1e-12)
                                    for v in means.values()) > 1
                winner = min(means, key=means.get)
                status = ("Z-FL lowest (tie)" if tie else "Z-FL lowest"
                          if holds else f"{_name(winner)} lowest")
                if _is_initial(ctx, cfg, s, m, *means.values()):
                    status += "; all = the error at t = 0"
                out.append(Outcome(cfg, s, noise, m, "zfl", winner, "rank",
                                   holds, status, z, best,
                                   z / best - 1 if best else math.nan))
    return out


def _rank_two_smoothest(ctx, cfg, scenarios, noises, metric, pair):
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    if not all(c in four for c in pair):
        return []
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            means = {c: ctx.mean(cfg, s, c, noise, metric) for c in four}
            if any(v is None for v in means.values()):
                continue
            order = sorted(four, key=means.get)
            holds = set(order[:2]) == set(pair)
            out.append(Outcome(cfg, s, noise, metric, pair[0], pair[1],
                               "rank", holds,
                               "order " + " < ".join(_name(c) for c in order),
                               means[pair[0]], means[pair[1]]))
    return out


def _robustness(ctx, cfg, scenarios, metric="IAE_D"):
    """Z-FL's metric grows least from noise-free to high noise."""
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    out = []
    for s in ctx.scen(scenarios):
        growth = {}
        for c in four:
            a = ctx.mean(cfg, s, c, "none", metric)
            b = ctx.mean(cfg, s, c, "high", metric)
            if a and b is not None:
                growth[c] = b / a
        if "zfl" not in growth or len(growth) < 2:
            continue
        best = min(growth, key=growth.get)
        holds = growth["zfl"] <= growth[best] * (1 + 1e-9)
        out.append(Outcome(cfg, s, "none→high", metric, "zfl", best, "rank",
                           holds, ", ".join(f"{_name(c)} ×{g:.2f}" for c, g in
                                            sorted(growth.items(),
                                                   key=lambda kv: kv[1])),
                           growth["zfl"], growth[best]))
    return out


# ----------------------------------------------------------------- claims
@dataclass(frozen=True)
class Claim:
    """A claim of the paper and how it is read."""

    id: str
    section: str
    text: str
    reading: str
    quantifier: str        # "all" or "most"
    parts: tuple           # (name, grids, fn(ctx, grid) -> [Outcome])
    extras_metric: tuple = ()   # metrics to report the extras on

    def outcomes(self, ctx):
        """[(part name, [Outcome, ...]), ...] over the grids present."""
        return [(name, [o for cfg in cfgs if ctx.has(cfg)
                        for o in fn(ctx, cfg)])
                for name, cfgs, fn in self.parts]


@dataclass
class ClaimResult:
    claim: Claim
    verdict: str
    holds: int
    total: int
    parts: list            # (part name, list of Outcome)
    statistic: str
    extras_note: str = ""


def _verdict(q, quantifier, total):
    if total == 0:
        return "not tested"
    if quantifier == "all":
        return ("reproduced" if q == 1 else "mixed" if q >= 0.5
                else "not reproduced")
    return ("reproduced" if q > 0.5 else "mixed" if q >= 0.25
            else "not reproduced")


NOISE_FREE = ("none", "low")       # noise-free claims: exact + low noise
NOISY = ("low", "high")
EVERY_NOISE = ("none", "low", "high")
BOTH = ("sim", "real_robot")


def _lower(scenarios, noises, metrics, rivals=None):
    return lambda ctx, cfg: _versus(ctx, cfg, scenarios, noises, metrics,
                                    "lower", rivals)


def _higher(scenarios, noises, metrics, rivals=None):
    return lambda ctx, cfg: _versus(ctx, cfg, scenarios, noises, metrics,
                                    "higher", rivals)


def _not_lower(scenarios, noises, metrics):
    return lambda ctx, cfg: _versus(ctx, cfg, scenarios, noises, metrics,
                                    "not_lower")


def _equal(scenarios, noises, metrics, among):
    return lambda ctx, cfg: _equal_pairs(ctx, cfg, scenarios, noises,
                                         metrics, among)


SIM, REAL = ("sim",), ("real_robot",)
LCL = ("line", "circle", "lemniscate")

CLAIMS = [
    # ---------------------------------------------------------- IV-C
    Claim("IV-C.1", "IV-C",
          "In line and circle trajectories, Z-FL is significantly better in "
          "terms of IAE_xy and IAE_D.",
          "Z-FL lower than each of FL, FL-Type 2, FL-PID on IAE_xy and "
          "IAE_D, line and circle; noise-free and low noise.", "all",
          [("Z-FL lower", SIM, _lower(("line", "circle"), NOISE_FREE,
                                      ("IAE_xy", "IAE_D")))],
          ("IAE_xy", "IAE_D")),
    Claim("IV-C.2", "IV-C",
          "There is no significant difference among Z-FL, FL, FL-type2 in "
          "terms of MAE_xy and max_D at line, circle and lemniscate "
          "trajectories.",
          "Every pair of Z-FL, FL, FL-Type 2 within ±5 % on MAE_xy and "
          "max_D, line, circle, lemniscate; noise-free and low noise.", "all",
          [("pairs equal", SIM, _equal(LCL, NOISE_FREE, ("MAE_xy", "max_D"),
                                       ("zfl", "fl1", "fl2")))]),
    Claim("IV-C.3", "IV-C",
          "In lemniscate trajectory, FL-PID is better than Z-FL in terms of "
          "MAE_xy and max_D, however Z-FL is significantly better in terms "
          "of IAE_xy, IAE_D and RMSE_D.",
          "Lemniscate: FL-PID lower than Z-FL on MAE_xy and max_D; Z-FL lower "
          "than each rival on IAE_xy, IAE_D, RMSE_D; noise-free and low "
          "noise.", "all",
          [("FL-PID lower on MAE_xy, max_D", SIM,
            _higher(("lemniscate",), NOISE_FREE, ("MAE_xy", "max_D"),
                    ["flpid"])),
           ("Z-FL lower on IAE_xy, IAE_D, RMSE_D", SIM,
            _lower(("lemniscate",), NOISE_FREE,
                   ("IAE_xy", "IAE_D", "RMSE_D")))],
          ("IAE_xy", "IAE_D", "RMSE_D")),
    Claim("IV-C.4", "IV-C",
          "In circle, lemniscate and B-spline 2 trajectories, Z-FL is "
          "significantly better than other controllers regarding minimum "
          "overshoot and steady state error of X(t) and Y(t) displacement "
          "errors.",
          "Z-FL lower than each rival on overshoot_x, overshoot_y, sse_x, "
          "sse_y (our reading: swing past zero after the initial error; "
          "mean |error| over the last 20 % of the run), circle, lemniscate, "
          "B-spline 2; noise-free and low noise.", "all",
          [("Z-FL lower", SIM, _lower(("circle", "lemniscate", "bspline2"),
                                      NOISE_FREE, TRANSIENT))],
          TRANSIENT),
    Claim("IV-C.5", "IV-C",
          "In all trajectories, although the average speed of Z-FL is lower "
          "than other controllers, the fluctuation amplitude is "
          "comparatively smaller than other controllers, implying the "
          "improved comfortability.",
          "Speed over ground |Δp|/h (what the robot did): Z-FL's mean "
          "lower than each rival's, and its fluctuation smaller — standard "
          "deviation std_v_ground and total variation TV_v_ground = Σ|Δv|; "
          "all five scenarios; noise-free and low noise.", "all",
          [("mean speed lower", SIM, _lower(ALL_SCENARIOS, NOISE_FREE,
                                            ("mean_v_ground",))),
           ("fluctuation std smaller", SIM,
            _lower(ALL_SCENARIOS, NOISE_FREE, ("std_v_ground",))),
           ("fluctuation TV smaller", SIM,
            _lower(ALL_SCENARIOS, NOISE_FREE, ("TV_v_ground",)))],
          ("std_v_ground", "TV_v_ground")),
    Claim("IV-C.6", "IV-C",
          "Overall, Z-FL achieves significantly better trajectory tracking "
          "performance compared to the related approaches.",
          "Z-FL lower than each rival on each of the five metrics in each "
          "scenario, noise-free and low noise; 'overall' read as most "
          "comparisons.", "most",
          [("Z-FL lower", SIM, _lower(ALL_SCENARIOS, NOISE_FREE,
                                      PAPER_METRICS))],
          PAPER_METRICS),
    # ---------------------------------------------------------- IV-D
    Claim("IV-D.1", "IV-D",
          "Z-FL shows the comparatively better performance on all "
          "trajectories with high and low noise level, except w.r.t MAE_xy "
          "under high-noise level.",
          "Low noise: Z-FL lower than each rival on all five metrics; high "
          "noise: on IAE_xy, IAE_D, max_D, RMSE_D; all scenarios, paired "
          "Wilcoxon over seeds, Holm.", "all",
          [("low noise, five metrics", SIM,
            _lower(ALL_SCENARIOS, ("low",), PAPER_METRICS)),
           ("high noise, all but MAE_xy", SIM,
            _lower(ALL_SCENARIOS, ("high",),
                   ("IAE_xy", "IAE_D", "max_D", "RMSE_D")))],
          PAPER_METRICS),
    Claim("IV-D.2", "IV-D",
          "(the exception of IV-D.1) Z-FL is not better w.r.t. MAE_xy under "
          "the high-noise level.",
          "High noise, MAE_xy: Z-FL not significantly lower than a rival.",
          "all",
          [("Z-FL not lower", SIM, _not_lower(ALL_SCENARIOS, ("high",),
                                              ("MAE_xy",)))],
          ("MAE_xy",)),
    # ---------------------------------------------------------- V
    Claim("V.1", "V",
          "Overall trajectories, Z-FL is significantly better than all "
          "related algorithms.",
          "Sec. V stand-in: Z-FL lower than each rival on each of the five "
          "metrics in each scenario, noise-free and low noise; most "
          "comparisons.", "most",
          [("Z-FL lower", REAL, _lower(ALL_SCENARIOS, NOISE_FREE,
                                       PAPER_METRICS))],
          PAPER_METRICS),
    Claim("V.2", "V",
          "There is no significant difference among controllers in terms of "
          "max_D and MAE_xy at line, circle and lemniscate trajectories.",
          "Sec. V stand-in: every pair of the paper's four within ±5 % on "
          "max_D and MAE_xy, line, circle, lemniscate; noise-free and low "
          "noise.", "all",
          [("pairs equal", REAL, _equal(LCL, NOISE_FREE, ("MAE_xy", "max_D"),
                                        PAPER_FOUR))]),
    Claim("V.3", "V",
          "In all trajectories, Z-FL is significantly better than other "
          "controllers regarding minimum overshoot and steady state error of "
          "X(t) and Y(t) displacement errors.",
          "Sec. V stand-in: Z-FL lower than each rival on overshoot_x/y, "
          "sse_x/y, all scenarios; noise-free and low noise.", "all",
          [("Z-FL lower", REAL, _lower(ALL_SCENARIOS, NOISE_FREE,
                                       TRANSIENT))],
          TRANSIENT),
    Claim("V.4", "V",
          "The smooth paths are obtained by both FL-PID and Z-FL.",
          "Sec. V stand-in: Z-FL and FL-PID have the two smallest total "
          "variations of the turn-rate command TV_omega among the paper's "
          "four, per scenario; noise-free and low noise.", "all",
          [("Z-FL and FL-PID smoothest", REAL,
            lambda ctx, cfg: _rank_two_smoothest(
                ctx, cfg, ALL_SCENARIOS, NOISE_FREE, "TV_omega",
                ("zfl", "flpid")))]),
    Claim("V-A.1", "V-A",
          "In all trajectories with high and low level of noise, Z-FL is "
          "significantly better than other controllers.",
          "Sec. V stand-in, low and high noise: Z-FL lower than each rival "
          "on all five metrics, all scenarios (paired Wilcoxon, Holm).",
          "all",
          [("Z-FL lower", REAL, _lower(ALL_SCENARIOS, NOISY,
                                       PAPER_METRICS))],
          PAPER_METRICS),
    Claim("V-A.2", "V-A",
          "There is no significant difference among controllers in terms of "
          "max_D and MAE_xy at line, circle and lemniscate trajectories "
          "(with noise).",
          "Sec. V stand-in, low and high noise: every pair of the paper's "
          "four within ±5 % on max_D and MAE_xy, line, circle, lemniscate.",
          "all",
          [("pairs equal", REAL, _equal(LCL, NOISY, ("MAE_xy", "max_D"),
                                        PAPER_FOUR))]),
    Claim("V-A.3", "V-A",
          "In all scenarios, Z-FL outperforms other controllers on IAE_xy "
          "and IAE_D, implying Z-FL demonstrates the unique advantage of "
          "minimizing the error over a sustained period of time.",
          "Both grids (Sec. IV and the Sec. V stand-in), every noise level: "
          "Z-FL lower than each rival on IAE_xy and IAE_D.", "all",
          [("Z-FL lower", BOTH, _lower(ALL_SCENARIOS, EVERY_NOISE,
                                       ("IAE_xy", "IAE_D")))],
          ("IAE_xy", "IAE_D")),
    Claim("V-A.4", "V-A",
          "In all scenarios, Z-FL outperforms other controllers on RMSE_D "
          "which implies Z-FL is able to eliminate small and large errors.",
          "Both grids, every noise level: Z-FL lower than each rival on "
          "RMSE_D.", "all",
          [("Z-FL lower", BOTH, _lower(ALL_SCENARIOS, EVERY_NOISE,
                                       ("RMSE_D",)))],
          ("RMSE_D",)),
    Claim("V-A.5", "V-A",
          "Z-FL has the minimum MAE_xy and max_D in most of scenarios which "
          "implies that Z-FL is suitable for narrow environments.",
          "Both grids, every noise level: Z-FL's mean MAE_xy and max_D the "
          "lowest of the paper's four (ties count); most cells.", "most",
          [("Z-FL lowest", BOTH, lambda ctx, cfg: _rank_min(
              ctx, cfg, ALL_SCENARIOS, EVERY_NOISE, ("MAE_xy", "max_D")))],
          ("MAE_xy", "max_D")),
    Claim("V-A.6", "V-A",
          "Z-FL shows the utmost attractive performance from the viewpoint "
          "of accuracy under diverse levels of noise, implying the improved "
          "level of robustness.",
          "Both grids: Z-FL's IAE_D grows least, of the paper's four, from "
          "noise-free to high noise (ratio of means), per scenario.", "all",
          [("Z-FL degrades least", BOTH,
            lambda ctx, cfg: _robustness(ctx, cfg, ALL_SCENARIOS))]),
    Claim("V-A.7", "V-A",
          "In all trajectories, although the average speed of the robot "
          "using Z-FL is slower than other controllers, the fluctuation "
          "amplitude is smaller compared to other controllers, which implies "
          "the improved driving comfortability.",
          "Both grids, every noise level, speed over ground: Z-FL's mean "
          "lower than each rival's; its std_v_ground and TV_v_ground "
          "smaller.", "all",
          [("mean speed lower", BOTH, _lower(ALL_SCENARIOS, EVERY_NOISE,
                                             ("mean_v_ground",))),
           ("fluctuation std smaller", BOTH,
            _lower(ALL_SCENARIOS, EVERY_NOISE, ("std_v_ground",))),
           ("fluctuation TV smaller", BOTH,
            _lower(ALL_SCENARIOS, EVERY_NOISE, ("TV_v_ground",)))],
          ("std_v_ground", "TV_v_ground")),
]


# --------------------------------------------------------------- summary
def _part_summary(name, outs):
    n = len(outs)
    k = sum(o.holds for o in outs)
    text = f"{name}: {k}/{n}"
    against = [o for o in outs if not o.holds]
    if outs and outs[0].relation in ("lower", "not_lower", "higher"):
        opp = sum(o.status.startswith("Z-FL higher") for o in outs) if \
            outs[0].relation == "lower" else sum(
                o.status.startswith("Z-FL lower") for o in outs)
        if against:
            text += f" ({opp} of the {len(against)} failures significantly " \
                    f"or by >{100 * MARGIN:.0f} % the other way)"
        ratios = {}
        for o in outs:
            if o.mean_b and math.isfinite(o.mean_a / o.mean_b):
                ratios.setdefault(o.b, []).append(o.mean_a / o.mean_b)
        if ratios:
            text += "; median Z-FL/rival " + ", ".join(
                f"{_name(b)} {median(v):.2f}×" for b, v in ratios.items())
    return text


def _extras_note(ctx, claim):
    if not claim.extras_metric or not ctx.extras:
        return ""
    bits = []
    for cfg in BOTH:
        if not ctx.has(cfg):
            continue
        outs = _versus(ctx, cfg, ALL_SCENARIOS, EVERY_NOISE,
                       claim.extras_metric, "lower", rivals=ctx.extras)
        by = {}
        for o in outs:
            by.setdefault(o.b, []).append(o)
        for b, os_ in by.items():
            better = sum(o.status.startswith("Z-FL higher") for o in os_)
            ratios = [o.mean_a / o.mean_b for o in os_
                      if o.mean_b and math.isfinite(o.mean_a / o.mean_b)]
            bits.append(f"{_name(b)}, {_CFG_NAMES[cfg]}: median Z-FL/"
                        f"{_name(b)} {median(ratios):.2f}×, {_name(b)} "
                        f"better in {better}/{len(os_)} cells"
                        if ratios else "")
    bits = [b for b in bits if b]
    return ("Extras (not in the paper) on " + ", ".join(claim.extras_metric)
            + ": " + "; ".join(bits) + ".") if bits else ""


def evaluate(ctx, claims=CLAIMS):
    """Judge every claim on `ctx`; a list of :class:`ClaimResult`."""
    results = []
    for claim in claims:
        parts = claim.outcomes(ctx)
        outs = [o for _, os_ in parts for o in os_]
        total, k = len(outs), sum(o.holds for o in outs)
        q = k / total if total else 0.0
        verdict = _verdict(q, claim.quantifier, total)
        statistic = (f"holds in {k}/{total} comparisons. " + "; ".join(
            _part_summary(name, os_) for name, os_ in parts if os_) + "."
                     if total else "no data (controllers or scenarios "
                     "missing from the run).")
        trivial = sum("the error at t = 0" in o.status for o in outs)
        if trivial:
            statistic += (
                f" Caution: in {trivial} of the {total} comparisons the "
                "maximum is the start error itself (D and |X_e|, |Y_e| are "
                "largest at t = 0, the same for every controller), so they "
                "say nothing about the controllers.")
        results.append(ClaimResult(claim, verdict, k, total, parts,
                                   statistic, _extras_note(ctx, claim)))
    return results


def _fmt(v):
    if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
        return "–"
    if v == 0:
        return "0"
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def _headline(ctx, metrics=("IAE_D", "IAE_xy", "RMSE_D")):
    """Where Z-FL wins and where it does not, per rival, on the error
    integrals: the table at the top of claims.md."""
    rivals = [c for c in ctx.controllers if c != "zfl"]
    cols = [(cfg, n) for cfg in BOTH if ctx.has(cfg) for n in EVERY_NOISE]
    if not rivals or not cols:
        return []
    lines = ["## Where Z-FL wins and where it does not", "",
             "Per rival and condition, over the five scenarios and "
             f"{', '.join(metrics)}: in how many cells the rival is "
             "better than Z-FL (noisy: Holm p < 0.05; noise-free: by more "
             f"than {100 * MARGIN:.0f} %) / Z-FL is better / neither, and "
             "the median ratio of means Z-FL / rival (> 1: Z-FL worse).",
             "", "| rival | " + " | ".join(
                 f"{'Sec. IV' if cfg == 'sim' else 'Sec. V stand-in'}, "
                 f"{n}" for cfg, n in cols) + " |",
             "|---|" + "---:|" * len(cols)]
    for b in rivals:
        cells = []
        for cfg, n in cols:
            outs = _versus(ctx, cfg, ALL_SCENARIOS, (n,), metrics, "lower",
                           rivals=[b])
            if not outs:
                cells.append("–")
                continue
            z_better = sum(o.holds for o in outs)
            r_better = sum(o.status.startswith("Z-FL higher") for o in outs)
            ratios = [o.mean_a / o.mean_b for o in outs if o.mean_b]
            cells.append(f"{r_better}/{z_better}/"
                         f"{len(outs) - r_better - z_better}, "
                         f"{median(ratios):.2f}×")
        name = _name(b) + ("" if b in PAPER_FOUR else " (extra)")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def write_markdown(path, results, ctx):
    """``claims.md``: a verdict table, then every claim with its statistic."""
    missing = [c for c in PAPER_FOUR if c not in ctx.controllers]
    counts = {}
    for r in results:
        counts[r.verdict] = counts.get(r.verdict, 0) + 1
    lines = [
        "# The paper's claims, tested", "",
        "Abdelwahab et al. (IEEE Access 8, 2020), Secs. IV-C, IV-D and V. "
        f"Our runs: {', '.join(ctx.scenarios)}; controllers "
        f"{', '.join(_name(c) for c in ctx.controllers)}; noise-free "
        f"(deterministic, one run) and low/high noise with {ctx.seeds} "
        "paired seeds.", "",
        "**How a claim is judged** (`zfl_analysis/claims.py`): a noisy "
        "comparison holds when the Holm-adjusted two-sided Wilcoxon "
        "signed-rank p < 0.05 in the claimed direction; a noise-free one "
        f"(deterministic — no test exists) when the difference exceeds "
        f"{100 * MARGIN:.0f} %; \"no significant difference\" when the means "
        f"are within ±{100 * MARGIN:.0f} %. Claims about the noise-free "
        "figures are also tested at low noise, where a p-value exists. "
        "\"All\"-claims: reproduced if every comparison holds, mixed if at "
        "least half do, else not reproduced; \"overall/most\"-claims: "
        "reproduced above half, mixed from a quarter. Only the paper's four "
        "controllers enter a verdict; the extras are reported beside it. "
        "Sec. V is a kinematic stand-in for the real robot (h = 1 s, start "
        "heading 0, ω_max = 6 rpm, wheel-speed noise), not a Pioneer 3DX.",
        ""]
    if missing:
        lines += [f"**Missing from this run:** {', '.join(map(_name, missing))}"
                  " — claims are judged against the controllers present.", ""]
    lines += _headline(ctx)
    lines += ["Verdicts: " + ", ".join(f"{v} {n}" for v, n in
                                       sorted(counts.items())) + ".", "",
              "| claim | paper says | verdict | holds |",
              "|---|---|---|---:|"]
    for r in results:
        quote = r.claim.text if len(r.claim.text) < 110 else (
            r.claim.text[:107].rsplit(" ", 1)[0] + " …")
        lines.append(f"| [{r.claim.id}](#{r.claim.id.lower().replace('.', '')})"
                     f" | {quote} | **{r.verdict}** | {r.holds}/{r.total} |")
    lines.append("")
    for r in results:
        c = r.claim
        lines += [f"## {c.id}", "", f"> {c.text}", "",
                  f"**Verdict: {r.verdict}** — {r.statistic}", "",
                  f"*Reading:* {c.reading}", ""]
        if r.extras_note:
            lines += [r.extras_note, ""]
        outs = [o for _, os_ in r.parts for o in os_]
        if not outs:
            continue
        lines += ["<details><summary>every comparison</summary>", "",
                  "| grid | scenario | noise | metric | A | B | mean A | "
                  "mean B | A/B − 1 | p (Holm) | r | result |",
                  "|---|---|---|---|---|---|---:|---:|---:|---:|---:|---|"]
        for o in outs:
            rel = (f"{100 * o.rel:+.1f} %" if isinstance(o.rel, float)
                   and math.isfinite(o.rel) else "–")
            mark = "✓" if o.holds else "✗"
            lines.append(
                f"| {o.cfg} | {o.scenario} | {o.noise} | {o.metric} | "
                f"{_name(o.a)} | {_name(o.b)} | {_fmt(o.mean_a)} | "
                f"{_fmt(o.mean_b)} | {rel} | {_fmt(o.p_holm)} | "
                f"{_fmt(o.r)} | {mark} {o.status} |")
        lines += ["", "</details>", ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    return Path(path)
